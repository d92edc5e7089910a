/* bench_export.c — the cost of each renderer export of a Walter fit: wall time and bytes
 * per target, the RADIANCE one dominated by its tensor tree (export_radiance_tree.c), whose
 * per-component sizes, build times and measured accuracy the notes carry (printed).
 *   bench_export [alpha_r alpha_t [DIR [MAX_LG [MAX_BYTES [BUDGET [PARTS]]]]]]
 * (default 0.15 0.25, DIR /tmp/gonio-bench-export, MAX_LG the export's default, MAX_BYTES
 * 440000 per component, BUDGET 0.05, PARTS the components as bits rf 1, rb 2, tf 4, tb 8:
 * default 15). The verdict line of the tree (budget met or missed) is printed too. */
#include "export.h"
#include "fit.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

int main(int argc, char **argv)
{
    double ar = argc > 1 ? atof(argv[1]) : 0.15, at = argc > 2 ? atof(argv[2]) : 0.25;
    const char *dir = argc > 3 ? argv[3] : "/tmp/gonio-bench-export";
    gn_export_opts eo;
    gn_export_opts_default(&eo);
    if (argc > 4)
        eo.tree_max_lg = atoi(argv[4]);
    if (argc > 5)
        eo.tree_max_bytes = (size_t)atoll(argv[5]);
    if (argc > 6)
        eo.tree_budget = atof(argv[6]);
    if (argc > 7)
        eo.parts = (unsigned)atoi(argv[7]);
    mkdir(dir, 0777);
    gn_fit_result r;
    memset(&r, 0, sizeof r);
    gn_walter_params *p = &r.params;
    p->model = GN_MODEL_WALTER;
    p->kd = 0.05, p->ksr = 0.2, p->f0r = 0.04, p->alpha_r = p->alpha_rx = p->alpha_ry = ar;
    p->kst = 0.5, p->f0t = 0.04, p->alpha_t = at, p->eta_i = 1, p->eta_o = 1.5, p->kdt = 0.01;
    gn_err e;
    gn_err_clear(&e);
    if (gn_walter_init(&r.model, p, &e)) {
        fprintf(stderr, "bench_export: %s\n", e.msg);
        return 1;
    }
    r.variant = GN_FIT_PHYSICAL;
    for (int k = 0; k < GN_FP_N; k++)
        r.active[k] = 1;
    r.halfwidth_r_deg = 2 * 0.644 * ar * 180 / 3.14159265358979;
    r.halfwidth_t_deg = 0.644 * at * 180 / 3.14159265358979;
    printf("Walter fit alpha_r %g alpha_t %g eta 1.5 -> %s\n", ar, at, dir);
    gn_export_repr rep = {GN_EXPORT_FIT, &r, NULL};
    for (int t = 0; t < GN_EXPORT_NTARGETS; t++) {
        gn_export_files fl;
        char *notes = NULL;
        double t0 = now();
        int rc =
            gn_export_repr_write(&rep, (gn_export_target)t, dir, "walter", &eo, &fl, &notes, &e);
        double dt = now() - t0;
        if (rc) {
            fprintf(stderr, "bench_export: %s\n", e.msg);
            free(notes);
            return 1;
        }
        long long bytes = 0;
        for (int k = 0; k < fl.n; k++) {
            char path[4400];
            struct stat st;
            snprintf(path, sizeof path, "%s/%s", dir, fl.name[k]);
            if (stat(path, &st) == 0)
                bytes += st.st_size;
        }
        printf("%-8s %6.2f s %9lld bytes in %d file%s\n",
               gn_export_target_name((gn_export_target)t), dt, bytes, fl.n, fl.n == 1 ? "" : "s");
        for (const char *q = notes; q && *q;) {
            const char *n = strchr(q, '\n');
            int len = n ? (int)(n - q) : (int)strlen(q);
            if (strstr(q, "tensor tree") && strstr(q, "tensor tree") < q + len)
                printf("         %.*s\n", len, q);
            q = n ? n + 1 : q + len;
        }
        free(notes);
    }
    return 0;
}
