/* bench_serial.c — the serial transport's overhead: µs per query round trip (*IDN? to
 * the SCPI line simulator) over TCP loopback and over a pty (tty transport), and µs per
 * lock-in buffer block of 256 readings (TRCA? 1,0,256 plus parsing the values) from the
 * SR830 simulator streaming at 512 Hz. Usage: bench_serial [queries] [blocks]. */
#include "drivers.h"
#include "sim.h"
#include "../drivers/serial/serial_int.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

static double mono(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int die(const gn_err *e)
{
    fprintf(stderr, "bench_serial: %s\n", e->msg);
    return 1;
}

/* µs per query of cmd over t (n round trips, after 10 warm-up ones). */
static double per_query(gn_tr *t, const char *cmd, int n, char *reply, size_t cap, gn_err *e)
{
    for (int k = 0; k < 10; k++)
        if (gn_tr_query(t, cmd, reply, cap, e))
            return -1;
    double t0 = mono();
    for (int k = 0; k < n; k++)
        if (gn_tr_query(t, cmd, reply, cap, e))
            return -1;
    return (mono() - t0) / n * 1e6;
}

int main(int argc, char **argv)
{
    int nq = argc > 1 ? atoi(argv[1]) : 5000, nb = argc > 2 ? atoi(argv[2]) : 500;
    if (nq < 1 || nb < 1) {
        fprintf(stderr, "usage: bench_serial [queries] [blocks]\n");
        return 2;
    }
    gn_sim_config c;
    gn_sim_config_default(&c);
    gn_clock *clk = gn_clock_wall_scaled_new(0, 20);
    gn_wire *w = NULL;
    gn_wire_line *tcp = NULL, *pty = NULL, *li = NULL;
    gn_err e;
    gn_err_clear(&e);
    char link[64], reply[16384];
    snprintf(link, sizeof link, "/tmp/bench_serial.%d.pty", (int)getpid());
    if (gn_wire_new(&w, &c, NULL, clk, &e) ||
        gn_wire_line_tcp(&tcp, w, "source", "scpi-lamp", "127.0.0.1", 0, &e) ||
        gn_wire_line_pty(&pty, w, "source", "scpi-lamp", link, &e) ||
        gn_wire_line_tcp(&li, w, "detector", "sr830", "127.0.0.1", 0, &e))
        return die(&e);

    gn_tr_cfg tc = {.kind = GN_TR_TCP, .port = gn_wire_line_port(tcp), .timeout = 1};
    snprintf(tc.host, sizeof tc.host, "127.0.0.1");
    gn_tr *t = NULL;
    if (gn_tr_open(&t, &tc, "tcp", &e))
        return die(&e);
    double us_tcp = per_query(t, "*IDN?", nq, reply, sizeof reply, &e);
    gn_tr_close(t);
    if (us_tcp < 0)
        return die(&e);

    gn_tr_cfg yc = {.kind = GN_TR_TTY, .baud = 115200, .timeout = 1};
    snprintf(yc.path, sizeof yc.path, "%s", link);
    if (gn_tr_open(&t, &yc, "pty", &e))
        return die(&e);
    double us_pty = per_query(t, "*IDN?", nq, reply, sizeof reply, &e);
    gn_tr_close(t);
    if (us_pty < 0)
        return die(&e);

    /* Lock-in: stream at 512 Hz until 256 points are buffered, then read blocks. */
    tc.port = gn_wire_line_port(li);
    if (gn_tr_open(&t, &tc, "lockin", &e))
        return die(&e);
    double pts = 0, v[256];
    size_t m = 0;
    if (gn_tr_send_line(t, "OFLT 0", &e) || gn_tr_send_line(t, "SRAT 13", &e) ||
        gn_tr_send_line(t, "REST", &e) || gn_tr_send_line(t, "STRT", &e))
        return die(&e);
    for (int k = 0; k < 200 && pts < 256; k++) {
        gn_clock_sleep_until(clk, gn_clock_now(clk) + 0.1);
        if (gn_tr_query(t, "SPTS?", reply, sizeof reply, &e) || gn_serp_number(reply, &pts))
            return die(&e);
    }
    if (pts < 256) {
        fprintf(stderr, "bench_serial: the lock-in buffered only %g points\n", pts);
        return 1;
    }
    unsigned long long rd0, rd1;
    gn_tr_counts(t, NULL, &rd0);
    double t0 = mono();
    for (int k = 0; k < nb; k++) {
        if (gn_tr_query(t, "TRCA? 1,0,256", reply, sizeof reply, &e))
            return die(&e);
        if (gn_serp_sr830_values(reply, v, 256, &m) || m != 256) {
            fprintf(stderr, "bench_serial: TRCA? gave %zu values\n", m);
            return 1;
        }
    }
    double us_block = (mono() - t0) / nb * 1e6;
    gn_tr_counts(t, NULL, &rd1);
    gn_tr_send_line(t, "PAUS", &e);
    gn_tr_close(t);

    printf("query round trip, TCP loopback (*IDN?):   %8.1f us  (%d queries)\n", us_tcp, nq);
    printf("query round trip, pty / tty transport:    %8.1f us  (%d queries)\n", us_pty, nq);
    printf("lock-in block, 256 readings (TRCA?):      %8.1f us  (%d blocks, %.0f B each)\n",
           us_block, nb, (double)(rd1 - rd0) / nb);
    gn_wire_line_stop(li);
    gn_wire_line_stop(pty);
    gn_wire_line_stop(tcp);
    gn_wire_free(w);
    gn_clock_free(clk);
    return 0;
}
