/* bench_report.c — how long `gonio report` takes on a processed run, part by part (the
 * stage check and loading, hemisphere plots, R/T curves, the error-against-time re-runs,
 * the acquisition plans measured on the simulator, the window render), e.g. on the main
 * job's run:
 *   scripts/run main && build/bench/bench_report out/session.db 1 /tmp/report-bench
 * Prints the total wall time, the per-part split, CPU seconds and the load average, and per
 * acquisition plan its samples, instrument duration, wall time and samples per wall second. */
#include "report.h"

#include <stdio.h>
#include <stdlib.h>
#include <sys/resource.h>

int main(int argc, char **argv)
{
    if (argc < 3) {
        fprintf(stderr, "usage: bench_report DB RUN [OUT] [--quick]\n");
        return 2;
    }
    gn_report_opts o = {.out_dir = argc > 3 ? argv[3] : "bench_report.out",
                        .quick = argc > 4};
    gn_report_result r;
    gn_err e;
    gn_err_clear(&e);
    if (gn_report(argv[1], atoll(argv[2]), &o, &r, &e)) {
        fprintf(stderr, "bench_report: %s\n", e.msg);
        return 1;
    }
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    double cpu = (double)ru.ru_utime.tv_sec + 1e-6 * (double)ru.ru_utime.tv_usec +
                 (double)ru.ru_stime.tv_sec + 1e-6 * (double)ru.ru_stime.tv_usec;
    double load[3] = {0, 0, 0};
    FILE *f = fopen("/proc/loadavg", "r");
    if (f) {
        if (fscanf(f, "%lf %lf %lf", &load[0], &load[1], &load[2]) != 3)
            load[0] = -1;
        fclose(f);
    }
    printf("report of run %s: %.2f s wall, %.2f s CPU, %d images, load average %.2f\n",
           argv[2], r.seconds, cpu, r.nimages, load[0]);
    printf("  %s\n", r.timing);
    for (int k = 0; k < r.nacq; k++)
        printf("  acquisition %s: %lld samples, %.0f s instrument, %.2f s wall (%.0f samples/s "
               "measured, normalised, interpolated and scored)\n",
               r.acq[k].plan, r.acq[k].samples, r.acq[k].duration_s, r.acq[k].wall_s,
               r.acq[k].wall_s > 0 ? (double)r.acq[k].samples / r.acq[k].wall_s : 0.0);
    return 0;
}
