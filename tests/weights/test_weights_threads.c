/* test_weights_threads.c — gn_fit_data_weights_threads: groups weighed on several threads
 * give the one-thread values bit for bit (weights and nearest neighbours), and each
 * weight equals a brute-force reference computed here: per group, π × the squared chord
 * to the k-th nearest other sample / k, capped at 4× the group's median (the sorted
 * weights' element n/2), the nearest neighbour's distance the brute-force minimum. */
#include "check.h"
#include "fit.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int cmp_d(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double chord2(const double a[3], const double b[3])
{
    double s = 0;
    for (int j = 0; j < 3; j++)
        s += (a[j] - b[j]) * (a[j] - b[j]);
    return s;
}

int main(void)
{
    gn_walter_params p = {
        GN_MODEL_WALTER, 0.05, 0.6, 0.04, 0.1, 0.1, 0.1, 0.3, 0.04, 0.2, 1, 1.5, 0};
    gn_walter m;
    gn_err e;
    gn_err_clear(&e);
    CHECK(gn_walter_init(&m, &p, &e) == 0);
    const double th[] = {0, 20, 40, 60, 75};
    gn_fit_data d;
    gn_fit_data_init(&d);
    gn_fit_synth_spec sp = {th, NULL, 5, 1500, 700, 15, 3, 88, 0.01, 0, 0, 5};
    CHECK(gn_fit_synth(&d, &m, &sp, &e) == 0);
    CHECK(d.ngroups >= 5);
    const int k = 8;
    CHECK(gn_fit_data_weights_threads(&d, k, 1, &e) == 0);
    double *w1 = malloc(d.n * sizeof *w1);
    int32_t *nn1 = malloc(d.n * sizeof *nn1);
    CHECK(w1 && nn1);
    for (size_t j = 0; j < d.n; j++)
        w1[j] = d.s[j].w, nn1[j] = d.s[j].nn;
    for (int nt = 2; nt <= 5; nt += 3) {
        for (size_t j = 0; j < d.n; j++)
            d.s[j].w = -1, d.s[j].nn = -7;
        CHECK(gn_fit_data_weights_threads(&d, k, nt, &e) == 0);
        int bad = 0;
        for (size_t j = 0; j < d.n; j++)
            bad += memcmp(&w1[j], &d.s[j].w, sizeof w1[j]) != 0 || nn1[j] != d.s[j].nn;
        CHECK_MSG(bad == 0, "%d threads: %d of %zu samples differ from one thread", nt, bad, d.n);
    }
    /* brute force per group */
    double worst = 0;
    int nnbad = 0;
    size_t checked = 0;
    for (size_t g = 0; g < d.ngroups; g++) {
        size_t n = 0;
        for (size_t j = 0; j < d.n; j++)
            n += d.s[j].group == (int32_t)g;
        if (n < (size_t)k + 1)
            continue;
        size_t *id = malloc(n * sizeof *id);
        double *dist = malloc(n * sizeof *dist), *w = malloc(n * sizeof *w);
        double *ws = malloc(n * sizeof *ws);
        CHECK(id && dist && w && ws);
        n = 0;
        for (size_t j = 0; j < d.n; j++)
            if (d.s[j].group == (int32_t)g)
                id[n++] = j;
        for (size_t a = 0; a < n; a++) {
            size_t c = 0;
            for (size_t b = 0; b < n; b++)
                if (b != a)
                    dist[c++] = chord2(d.s[id[a]].o, d.s[id[b]].o);
            qsort(dist, c, sizeof *dist, cmp_d);
            w[a] = M_PI * dist[k - 1] / k;
            int32_t got = nn1[id[a]];
            /* the nearest neighbour: the same distance as the brute-force minimum */
            if (got < 0 || fabs(chord2(d.s[id[a]].o, d.s[got].o) - dist[0]) > 1e-15)
                nnbad++;
        }
        memcpy(ws, w, n * sizeof *w);
        qsort(ws, n, sizeof *ws, cmp_d);
        double cap = 4 * ws[n / 2];
        for (size_t a = 0; a < n; a++) {
            double ref = w[a] > cap ? cap : w[a];
            if (ref > 0) {
                worst = fmax(worst, fabs(w1[id[a]] - ref) / ref);
                checked++;
            }
        }
        free(id);
        free(dist);
        free(w);
        free(ws);
    }
    printf("%zu weights against brute force: worst relative %.3g, %d nearest-neighbour "
           "mismatches\n",
           checked, worst, nnbad);
    CHECK(checked > 5000);
    CHECK_MSG(worst < 1e-12, "weights vs brute force: worst relative %.3g", worst);
    CHECK_MSG(nnbad == 0, "%d nearest neighbours are not the nearest", nnbad);
    free(w1);
    free(nn1);
    gn_fit_data_free(&d);
    return check_done("test_weights_threads");
}
