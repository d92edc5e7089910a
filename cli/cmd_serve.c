/* cmd_serve.c — `gonio sim --serve`: the whole simulated instrument behind real protocols,
 * so goniod runs a plan through the real drivers on one machine. One world (the hub) and
 * one wire-level simulator per device, at fixed loopback ports and pty symlinks that
 * etc/goniod-wire.ini names:
 *
 *   sample_theta  Modbus TCP  127.0.0.1:BASE+1      det_axis1  Modbus TCP  BASE+3
 *   sample_phi    Modbus RTU  DIR/sample_phi (pty)   det_axis2  Modbus TCP  BASE+4
 *   source        SCPI lamp supply, TCP BASE+5       shutter    line protocol, DIR/shutter
 *   detector      USB head (bulk-frame tunnel), TCP BASE+7
 *   monitor       SR830-style lock-in, TCP BASE+8
 *
 * It prints each endpoint (or one JSON object) and serves until SIGINT or SIGTERM. */
#include "cli.h"
#include "input.h"
#include "sim.h"

#include <errno.h>
#include <jansson.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#define SERVE_BASE_PORT 15020
#define SERVE_PTY_DIR "/tmp/gonio-wire"

static const char usage_text[] =
    "usage: gonio sim --serve [--config SIM.INI] [--speed X] [--base-port N] [--pty-dir DIR]\n"
    "                         [--json]\n"
    "  Serve the simulated instrument over the real protocols until interrupted: the four\n"
    "  axes as Modbus controllers (TCP on 127.0.0.1:N+1, N+3, N+4; sample_phi as RTU on\n"
    "  the pty DIR/sample_phi), the lamp supply (SCPI, TCP N+5), the shutter controller\n"
    "  (line protocol on the pty DIR/shutter), the USB detector head (its bulk frames\n"
    "  tunnelled over TCP N+7) and the monitor lock-in (TCP N+8). Defaults: N = 15020,\n"
    "  DIR = /tmp/gonio-wire, the built-in instrument and sample; etc/goniod-wire.ini\n"
    "  drives exactly these endpoints with the real drivers.\n"
    "  --speed X      run the simulated world X times faster than real time (goniod's\n"
    "                 [goniod] speed must be the same; default 1)\n"
    "  --base-port N  N = 0: every TCP port chosen by the system (printed)\n"
    "  --json         print the endpoints as one JSON object\n";

static volatile sig_atomic_t stop_flag;

static void on_signal(int sig)
{
    (void)sig;
    stop_flag = 1;
}

typedef struct serve {
    gn_wire *hub;
    gn_wire_modbus *mb[4];
    gn_wire_line *ln[3];
    gn_wire_usb *usb;
} serve;

static void serve_stop(serve *s)
{
    for (int k = 0; k < 4; k++)
        if (s->mb[k])
            gn_wire_modbus_stop(s->mb[k]);
    for (int k = 0; k < 3; k++)
        if (s->ln[k])
            gn_wire_line_stop(s->ln[k]);
    if (s->usb)
        gn_wire_usb_stop(s->usb);
    gn_wire_free(s->hub);
}

static int port_of(int base, int k)
{
    return base ? base + k : 0;
}

int cmd_sim_serve(int argc, char **argv)
{
    const char *config = NULL, *speed_s = NULL, *base_s = NULL, *dir = SERVE_PTY_DIR;
    int json = 0, serve_flag = 0;
    cli_opt opts[] = {CLI_FLAG("serve", &serve_flag), CLI_VAL("config", &config),
                      CLI_VAL("speed", &speed_s),     CLI_VAL("base-port", &base_s),
                      CLI_VAL("pty-dir", &dir),       CLI_FLAG("json", &json)};
    int npos = 0;
    const char *pos[1];
    int rc =
        cli_parse(argc, argv, 2, opts, sizeof opts / sizeof opts[0], pos, 0, &npos, usage_text);
    if (rc)
        return rc;
    double speed = 1, base = SERVE_BASE_PORT;
    if (speed_s && (cli_num(speed_s, 1e-3, 1e4, &speed)))
        return cli_usage("sim", usage_text, "--speed: expected a number in [0.001, 10000]");
    if (base_s && (cli_num(base_s, 0, 65000, &base) || base != floor(base)))
        return cli_usage("sim", usage_text, "--base-port: expected an integer in [0, 65000]");
    gn_err e;
    gn_err_clear(&e);
    if (mkdir(dir, 0755) != 0 && errno != EEXIST) {
        gn_err_set(&e, GN_EIO, "--pty-dir %s: %s", dir, strerror(errno));
        return cli_fail("sim", &e);
    }
    gn_sim_config cfg;
    gn_sim_config_default(&cfg);
    gn_sim_sample *sample = gn_sim_sample_new();
    gn_clock *clk = gn_clock_wall_scaled_new(0, speed);
    serve s = {0};
    if (!sample || !clk)
        rc = gn_err_set(&e, GN_ENOMEM, "out of memory");
    if (!rc && config)
        rc = gn_sim_config_load(&cfg, config, gn_sim_sample_kv, sample, &e);
    if (!rc)
        rc = gn_sim_sample_ready(sample, &e);
    if (!rc)
        rc = gn_wire_new(&s.hub, &cfg, sample, clk, &e);
    int bp = (int)base;
    char link_phi[600], link_sh[600];
    snprintf(link_phi, sizeof link_phi, "%s/sample_phi", dir);
    snprintf(link_sh, sizeof link_sh, "%s/shutter", dir);
    if (!rc)
        rc =
            gn_wire_modbus_tcp(&s.mb[0], s.hub, "sample_theta", 1, "127.0.0.1", port_of(bp, 1), &e);
    if (!rc)
        rc = gn_wire_modbus_rtu(&s.mb[1], s.hub, "sample_phi", 1, link_phi, &e);
    if (!rc)
        rc = gn_wire_modbus_tcp(&s.mb[2], s.hub, "det_axis1", 1, "127.0.0.1", port_of(bp, 3), &e);
    if (!rc)
        rc = gn_wire_modbus_tcp(&s.mb[3], s.hub, "det_axis2", 1, "127.0.0.1", port_of(bp, 4), &e);
    if (!rc)
        rc = gn_wire_line_tcp(&s.ln[0], s.hub, "source", "scpi-lamp", "127.0.0.1", port_of(bp, 5),
                              &e);
    if (!rc)
        rc = gn_wire_line_pty(&s.ln[1], s.hub, "shutter", "shutter", link_sh, &e);
    if (!rc)
        rc = gn_wire_usb_tcp(&s.usb, s.hub, "detector", "127.0.0.1", port_of(bp, 7), &e);
    if (!rc)
        rc = gn_wire_line_tcp(&s.ln[2], s.hub, "monitor", "sr830", "127.0.0.1", port_of(bp, 8), &e);
    if (rc) {
        serve_stop(&s);
        gn_sim_sample_free(sample);
        gn_clock_free(clk);
        return cli_fail("sim", &e);
    }
    if (json) {
        json_t *o = json_pack(
            "{s:f,s:{s:s,s:i},s:{s:s,s:s},s:{s:s,s:i},s:{s:s,s:i},s:{s:s,s:i},s:{s:s,s:s},"
            "s:{s:s,s:i},s:{s:s,s:i}}",
            "speed", speed, "sample_theta", "modbus-tcp", "port", gn_wire_modbus_port(s.mb[0]),
            "sample_phi", "modbus-rtu", "device", link_phi, "det_axis1", "modbus-tcp", "port",
            gn_wire_modbus_port(s.mb[2]), "det_axis2", "modbus-tcp", "port",
            gn_wire_modbus_port(s.mb[3]), "source", "scpi-lamp", "port", gn_wire_line_port(s.ln[0]),
            "shutter", "shutter", "device", link_sh, "detector", "usb-tunnel", "port",
            gn_wire_usb_port(s.usb), "monitor", "sr830", "port", gn_wire_line_port(s.ln[2]));
        char *t = json_dumps(o, JSON_COMPACT);
        puts(t ? t : "{}");
        free(t);
        json_decref(o);
    } else {
        printf("sample_theta  modbus-tcp  127.0.0.1:%d\n", gn_wire_modbus_port(s.mb[0]));
        printf("sample_phi    modbus-rtu  %s -> %s\n", link_phi, gn_wire_modbus_path(s.mb[1]));
        printf("det_axis1     modbus-tcp  127.0.0.1:%d\n", gn_wire_modbus_port(s.mb[2]));
        printf("det_axis2     modbus-tcp  127.0.0.1:%d\n", gn_wire_modbus_port(s.mb[3]));
        printf("source        scpi-lamp   127.0.0.1:%d\n", gn_wire_line_port(s.ln[0]));
        printf("shutter       shutter     %s -> %s\n", link_sh, gn_wire_line_path(s.ln[1]));
        printf("detector      usb tunnel  127.0.0.1:%d\n", gn_wire_usb_port(s.usb));
        printf("monitor       sr830       127.0.0.1:%d\n", gn_wire_line_port(s.ln[2]));
        printf("serving at %g x real time; Ctrl-C stops\n", speed);
    }
    fflush(stdout);
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    while (!stop_flag) {
        struct timespec ts = {0, 50 * 1000 * 1000};
        nanosleep(&ts, NULL);
    }
    unsigned long req = 0;
    for (int k = 0; k < 4; k++)
        req += gn_wire_modbus_requests(s.mb[k]);
    for (int k = 0; k < 3; k++)
        req += gn_wire_line_requests(s.ln[k]);
    req += gn_wire_usb_requests(s.usb);
    serve_stop(&s);
    gn_sim_sample_free(sample);
    gn_clock_free(clk);
    fprintf(stderr, "gonio sim --serve: stopped after %lu requests\n", req);
    return CLI_OK;
}
