/* test_pab_stream.c — bounded memory and parse speed: a forked child writes a generated
 * file of PAB_STREAM_MB megabytes into a pipe, gn_pab_open_fp reads it to the end, and the
 * peak RSS of this process may grow by less than 16 MB while every sample is checked
 * against strtod of its text. Prints the measured throughput to stderr. */
#include "pabopto.h"
#include "check.h"

#include <string.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#ifndef PAB_STREAM_MB
#define PAB_STREAM_MB 300
#endif

#define NLINES 4096 /* distinct lines in the repeated block */

static char block[NLINES * 48];
static size_t block_len;
static double want[NLINES][3];

/* Lines shaped like the instrument's exports: "%.4f\t%.4f\t%.6g". */
static void make_block(void)
{
    unsigned s = 12345;
    char *p = block;
    for (int i = 0; i < NLINES; i++) {
        s = s * 1103515245u + 12345u;
        double th = (double)(s % 900000) / 10000.0;
        s = s * 1103515245u + 12345u;
        double ph = (double)(s % 3600000) / 10000.0;
        s = s * 1103515245u + 12345u;
        double v = ldexp((double)(s >> 8), -(int)(s % 40) - 10);
        char *line = p;
        p += sprintf(p, "%.4f\t%.4f\t%.6g\n", th, ph, v);
        char *q;
        want[i][0] = strtod(line, &q);
        want[i][1] = strtod(q, &q);
        want[i][2] = strtod(q, &q);
    }
    block_len = (size_t)(p - block);
}

static int write_all(int fd, const char *b, size_t n)
{
    while (n > 0) {
        ssize_t w = write(fd, b, n);
        if (w <= 0)
            return -1;
        b += w;
        n -= (size_t)w;
    }
    return 0;
}

static long max_rss_kb(void)
{
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    return ru.ru_maxrss;
}

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int main(void)
{
    make_block();
    long nblocks =
        (long)(((double)PAB_STREAM_MB * 1e6 + (double)block_len - 1) / (double)block_len);
    long nsamples = nblocks * NLINES;
    char header[256];
    int hlen = snprintf(header, sizeof header,
                        "#pgII [BSDF] data, stream test\n#format: theta\tphi\tBSDF\n"
                        "#intheta\t30\n#inphi\t0\n#datapoints_in_file\t%ld\n",
                        nsamples);
    double total_mb = ((double)hlen + (double)nblocks * (double)block_len) / 1e6;

    int fds[2];
    if (pipe(fds) != 0) {
        perror("pipe");
        return 1;
    }
    fflush(NULL);
    pid_t pid = fork();
    if (pid < 0) {
        perror("fork");
        return 1;
    }
    if (pid == 0) {
        close(fds[0]);
        int bad = write_all(fds[1], header, (size_t)hlen);
        for (long b = 0; b < nblocks && !bad; b++)
            bad = write_all(fds[1], block, block_len);
        close(fds[1]);
        _exit(bad ? 1 : 0);
    }
    close(fds[1]);
    FILE *fp = fdopen(fds[0], "r");
    CHECK(fp != NULL);
    if (!fp)
        return check_done("test_pab_stream");

    long rss0 = max_rss_kb();
    double t0 = now();
    gn_err e;
    gn_err_clear(&e);
    gn_pab_reader *r = NULL;
    int rc = gn_pab_open_fp(&r, fp, "pipe", &e);
    CHECK_MSG(rc == 0, "%s", e.msg);
    long n = 0, wrong = 0;
    if (r) {
        CHECK(gn_pab_header_get(r)->datapoints == nsamples);
        gn_pab_sample s;
        while ((rc = gn_pab_next(r, &s, &e)) == 1) {
            const double *w = want[n % NLINES];
            if (s.theta != w[0] || s.phi != w[1] || s.v[0] != w[2] || s.line != n + 6)
                wrong++;
            n++;
        }
        CHECK_MSG(rc == 0, "%s", e.msg);
        CHECK(gn_pab_hemisphere(r) == 'r');
        gn_pab_close(r);
    }
    double dt = now() - t0;
    long rss1 = max_rss_kb();
    fclose(fp);
    int status = 0;
    CHECK(waitpid(pid, &status, 0) == pid && WIFEXITED(status) && WEXITSTATUS(status) == 0);

    CHECK_MSG(n == nsamples, "read %ld samples, wrote %ld", n, nsamples);
    CHECK_MSG(wrong == 0, "%ld samples differ from strtod of their text", wrong);
    CHECK_MSG(rss1 - rss0 < 16 * 1024, "peak RSS grew by %ld KB", rss1 - rss0);
    fprintf(stderr,
            "test_pab_stream: %ld samples, %.1f MB through a pipe in %.3f s = %.0f MB/s "
            "(%.1f M samples/s); peak RSS %ld KB -> %ld KB (+%ld KB)\n",
            n, total_mb, dt, total_mb / dt, (double)n / dt / 1e6, rss0, rss1, rss1 - rss0);
    return check_done("test_pab_stream");
}
