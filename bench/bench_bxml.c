/* bench_bxml.c — Klems and BSDF XML figures: building Klems Full (4 components, 256
 * stratified pairs per patch pair) from the exact Walter model on the online cores, writing
 * it as XML (bytes), reading it back, and RADIANCE-query throughput; with a directory of
 * real files (e.g. /work/shared/data/xml), the read time of each; a TT3 of the same model
 * (gn_ttree_build) written and read back. Peak RSS at the end.
 * usage: bench_bxml [OUT.xml [XMLDIR [NSAMPLES=256]]]  (OUT.xml is kept: scripts/xml-check
 * validates it against the LBNL XSD) */
#include "bsdf.h"

#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <time.h>
#include <unistd.h>

static double wall(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int main(int argc, char **argv)
{
    const char *out = argc > 1 ? argv[1] : "bench_bxml.xml";
    const char *xdir = argc > 2 ? argv[2] : NULL;
    int ns = argc > 3 ? atoi(argv[3]) : 256;
    gn_walter_params P = {.model = GN_MODEL_WALTER,
                          .kd = 0.1,
                          .ksr = 1,
                          .f0r = 0.04,
                          .alpha_r = 0.2,
                          .kst = 1,
                          .f0t = 0.04,
                          .alpha_t = 0.25,
                          .eta_i = 1,
                          .eta_o = 1.5,
                          .kdt = 0.05};
    gn_walter m;
    gn_err e;
    gn_err_clear(&e);
    if (gn_walter_init(&m, &P, &e)) {
        fprintf(stderr, "bench_bxml: %s\n", e.msg);
        return 1;
    }
    gn_bsdf_src src;
    gn_walter_src(&m, &src);
    gn_klems_basis b;
    gn_klems_basis_named("LBNL/Klems Full", &b, NULL);
    gn_bxml x;
    gn_bxml_init(&x, GN_BXML_KLEMS);
    snprintf(x.name, sizeof x.name, "gonio bench_bxml Walter");
    snprintf(x.manufacturer, sizeof x.manufacturer, "gonio");
    x.thickness_mm = 3;
    double t0 = wall();
    for (int p = 0; p < 4; p++) {
        if (gn_klems_build(&x.kl[p], (gn_part)p, &src, &b, ns, 0, &e)) {
            fprintf(stderr, "bench_bxml: %s\n", e.msg);
            return 1;
        }
        x.has[p] = 1;
    }
    double t1 = wall();
    printf("klems build: 4 x 145x145 patch pairs, %d pairs each: %.3f s (%ld cores)\n", ns, t1 - t0,
           sysconf(_SC_NPROCESSORS_ONLN));
    long long bytes = 0;
    if (gn_bxml_write(&x, out, &bytes, &e)) {
        fprintf(stderr, "bench_bxml: %s\n", e.msg);
        return 1;
    }
    double t2 = wall();
    printf("klems write: %s, %lld bytes, %.3f s\n", out, bytes, t2 - t1);
    gn_bxml y;
    if (gn_bxml_read(out, &y, &e)) {
        fprintf(stderr, "bench_bxml: %s\n", e.msg);
        return 1;
    }
    double t3 = wall();
    printf("klems read: %.3f s\n", t3 - t2);
    const int nq = 200000;
    double sum = 0;
    unsigned s = 12345;
    for (int k = 0; k < nq; k++) {
        double v[6];
        for (int j = 0; j < 6; j++) {
            s = s * 1103515245u + 12345u;
            v[j] = (double)(s >> 8) / 8388608.0 - 1.0;
        }
        sum += gn_bxml_eval(&y, v, v + 3);
    }
    double t4 = wall();
    printf("klems query: %.0f ns per query (%d queries, checksum %.6g)\n", 1e9 * (t4 - t3) / nq, nq,
           sum);
    gn_bxml_free(&x);
    gn_bxml_free(&y);
    /* a TT3 of the same model (rf and tf, gn_ttree_build with its own choice of depth and
     * tolerance) written next to OUT.xml as OUT.xml.tt3.xml */
    gn_bxml_init(&x, GN_BXML_TT3);
    snprintf(x.name, sizeof x.name, "gonio bench_bxml Walter TT3");
    gn_ttree_opts to;
    gn_ttree_opts_default(&to);
    to.rank = 3;
    const gn_part tparts[2] = {GN_PART_RF, GN_PART_TF};
    for (int k = 0; k < 2; k++) {
        gn_ttree_stats st;
        double a = wall();
        if (gn_ttree_build(&x.tt[tparts[k]], tparts[k], &src, &to, &st, &e)) {
            fprintf(stderr, "bench_bxml: %s\n", e.msg);
            return 1;
        }
        x.has[tparts[k]] = 1;
        printf("tt3 build %s: %.3f s, %zu leaves, text %zu bytes\n", gn_part_name(tparts[k]),
               wall() - a, st.leaves, st.text_bytes);
    }
    char tpath[4200];
    snprintf(tpath, sizeof tpath, "%s.tt3.xml", out);
    double a = wall();
    if (gn_bxml_write(&x, tpath, &bytes, &e) || gn_bxml_read(tpath, &y, &e)) {
        fprintf(stderr, "bench_bxml: %s\n", e.msg);
        return 1;
    }
    printf("tt3 write + read: %s, %lld bytes, %.3f s\n", tpath, bytes, wall() - a);
    gn_bxml_free(&x);
    gn_bxml_free(&y);
    if (xdir) {
        DIR *d = opendir(xdir);
        struct dirent *de;
        while (d && (de = readdir(d))) {
            size_t l = strlen(de->d_name);
            if (l < 4 || strcasecmp(de->d_name + l - 4, ".xml") != 0)
                continue;
            char path[4096];
            snprintf(path, sizeof path, "%s/%s", xdir, de->d_name);
            gn_err_clear(&e);
            double a = wall();
            int rc = gn_bxml_read(path, &y, &e);
            double dt = wall() - a;
            if (rc)
                printf("read %-40s %.4f s  rejected: %s\n", de->d_name, dt, e.msg);
            else {
                printf("read %-40s %.4f s  kind %d parts %d%d%d%d\n", de->d_name, dt, (int)y.kind,
                       y.has[0], y.has[1], y.has[2], y.has[3]);
                gn_bxml_free(&y);
            }
        }
        if (d)
            closedir(d);
    }
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    printf("peak RSS %ld MB\n", ru.ru_maxrss / 1024);
    return 0;
}
