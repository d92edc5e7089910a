/* test_heldout.c — the error figures every representation is scored with (post/heldout.c):
 * the truth-list reader (values and file:line errors), rel-RMS and log-RMS of sources
 * whose errors are known by construction (a scaled truth gives rel-RMS = the scale − 1
 * exactly; log-RMS by the formula evaluated here), the reversed argument order on a
 * deliberately non-reciprocal source, and the quadrature albedo against a constant (exact)
 * and against bsdf/'s independent visible-normal quadrature (gn_walter_albedo); and the
 * threaded scoring of many points (post/heldout.c's chunks on all cores) against sums
 * written here in long double, with every point evaluated exactly once per order. */
#include "check.h"
#include "post.h"

#include <math.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

/* A source returning scale × the truth model f(i, o) = 0.1 + 0.05·(iz + 2·oz) (not
 * reciprocal: f(o, i) = 0.1 + 0.05·(oz + 2·iz)). */
typedef struct scaled {
    double scale;
} scaled;

static double model(const double i[3], const double o[3])
{
    return 0.1 + 0.05 * (fabs(i[2]) + 2 * fabs(o[2]));
}

static double scaled_eval(void *ctx, const double i[3], const double o[3])
{
    return ((scaled *)ctx)->scale * model(i, o);
}

static double const_eval(void *ctx, const double i[3], const double o[3])
{
    (void)i, (void)o;
    return *(double *)ctx;
}

static void truth_file(void)
{
    char path[] = "/tmp/gn_heldout_XXXXXX";
    int fd = mkstemp(path);
    CHECK(fd >= 0);
    FILE *f = fdopen(fd, "w");
    /* three points: two reflection, one transmission, with the model's exact values */
    double pts[3][4] = {{10, 0, 30, 180}, {40, 90, 60, 200}, {20, 0, 150, 10}};
    fprintf(f, "# theta_i phi_i theta_o phi_o bsdf\n\n");
    for (int k = 0; k < 3; k++) {
        double i[3], o[3];
        gn_dir_from_pab(pts[k][0], pts[k][1], i);
        gn_dir_from_pab(pts[k][2], pts[k][3], o);
        fprintf(f, "%g %g %g %g %.17g\n", pts[k][0], pts[k][1], pts[k][2], pts[k][3], model(i, o));
    }
    fclose(f);
    gn_err e;
    gn_err_clear(&e);
    gn_truth t;
    CHECK(gn_truth_load(path, &t, &e) == 0);
    CHECK(t.n == 3);

    /* scale 1.1: every point off by 10 %: rel-RMS 0.1 exactly; log-RMS by its formula */
    scaled sc = {1.1};
    gn_bsdf_src src = {.ctx = &sc, .eval = scaled_eval};
    gn_herr2 h;
    gn_truth_errors(&t, &src, 'r', 1, &h);
    CHECK(h.fwd.n == 2);
    CHECK_NEAR(h.fwd.rel_rms, 0.1, 1e-12, 0);
    double sl = 0, se = 0, ss = 0;
    for (int k = 0; k < 2; k++) {
        double i[3], o[3];
        gn_dir_from_pab(t.v[5 * k], t.v[5 * k + 1], i);
        gn_dir_from_pab(t.v[5 * k + 2], t.v[5 * k + 3], o);
        double y = t.v[5 * k + 4];
        double l = log((1.1 * y + 1e-3) / (y + 1e-3));
        sl += l * l;
        double r = 1.1 * model(o, i) - y; /* the reversed query */
        se += r * r;
        ss += y * y;
    }
    CHECK_NEAR(h.fwd.log_rms, sqrt(sl / 2), 1e-12, 0);
    CHECK_NEAR(h.rev.rel_rms, sqrt(se / ss), 1e-12, 0);
    CHECK(h.recip_gap > 0.05); /* the model is not reciprocal */
    gn_truth_errors(&t, &src, 't', 0, &h);
    CHECK(h.fwd.n == 1);
    CHECK_NEAR(h.fwd.rel_rms, 0.1, 1e-12, 0);
    CHECK(h.rev.rel_rms == h.fwd.rel_rms && h.recip_gap == 0);
    gn_truth_errors(&t, &src, 0, 0, &h);
    CHECK(h.fwd.n == 3);
    gn_truth_free(&t);

    /* a bad line names file:line */
    f = fopen(path, "a");
    fprintf(f, "1 2 3 oops 5\n");
    fclose(f);
    CHECK(gn_truth_load(path, &t, &e) == GN_EFORMAT);
    char want[4200];
    snprintf(want, sizeof want, "%s:6:", path);
    CHECK_MSG(strstr(e.msg, want) != NULL, "%s", e.msg);
    unlink(path);
    CHECK(gn_truth_load(path, &t, &e) == GN_EIO);
}

static void albedo(void)
{
    /* a constant BSDF c: ∫ c cos dω = πc on each side, exactly under the midpoint rule */
    double c = 0.2;
    gn_bsdf_src k = {.ctx = &c, .eval = const_eval};
    double i[3], R, T;
    gn_dir_from_pab(35, 0, i);
    gn_src_albedo(&k, i, 64, &R, &T);
    CHECK_NEAR(R, M_PI * c, 1e-12, 0);
    CHECK_NEAR(T, M_PI * c, 1e-12, 0);

    /* a rough Walter model against bsdf/'s visible-normal quadrature */
    gn_walter_params p = {
        GN_MODEL_WALTER, 0.1, 0.8, 0.04, 0.3, 0.3, 0.3, 0.6, 0.04, 0.35, 1, 1.5, 0};
    gn_walter m;
    gn_err e;
    CHECK(gn_walter_init(&m, &p, &e) == 0);
    gn_bsdf_src ws;
    gn_walter_src(&m, &ws);
    for (double th = 0; th <= 70; th += 35) {
        gn_dir_from_pab(th, 0, i);
        double Rr, Tr;
        gn_walter_albedo(&m, i, 0, &Rr, &Tr);
        gn_src_albedo(&ws, i, 512, &R, &T);
        CHECK_NEAR(R, Rr, 2e-3, 0);
        CHECK_NEAR(T, Tr, 5e-3, 0);
    }
}

/* A non-reciprocal source that counts its calls (from any thread). */
typedef struct counted {
    atomic_long calls;
} counted;

static double counted_eval(void *ctx, const double i[3], const double o[3])
{
    atomic_fetch_add(&((counted *)ctx)->calls, 1);
    return 1.05 * model(i, o) + 0.01 * i[0];
}

/* A reflection-reciprocal source (the model symmetrised), counting its calls. */
static double recip_eval(void *ctx, const double i[3], const double o[3])
{
    atomic_fetch_add(&((counted *)ctx)->calls, 1);
    double a = model(i, o), b = model(o, i);
    return i[2] * o[2] > 0 ? 0.5 * (a + b) : a;
}

/* recip_refl: a true promise is probed at every 16th reflection pair and gives the full
 * figures; a false one (counted_eval is not reciprocal) is caught by a probe and the job
 * is scored again with both orders everywhere. */
static void recip_probe(const gn_fit_data *d)
{
    for (int lie = 0; lie < 2; lie++)
        for (int h = 0; h < 2; h++) {
            int hemi = h ? 0 : 'r';
            counted c;
            atomic_init(&c.calls, 0);
            gn_bsdf_src full = {.ctx = &c, .eval = lie ? counted_eval : recip_eval};
            gn_herr2 ef, ep;
            gn_data_errors(d, -1, &full, hemi, 1, &ef);
            long nfull = (long)atomic_load(&c.calls);
            CHECK(nfull == 2 * (long)ef.fwd.n && ef.recip_pairs == ef.fwd.n);
            gn_bsdf_src pr = full;
            pr.recip_refl = 1;
            atomic_store(&c.calls, 0);
            gn_data_errors(d, -1, &pr, hemi, 1, &ep);
            long np = (long)atomic_load(&c.calls);
            CHECK(ep.fwd.n == ef.fwd.n && ep.rev.n == ef.rev.n);
            CHECK(ep.fwd.rel_rms == ef.fwd.rel_rms && ep.fwd.log_rms == ef.fwd.log_rms);
            CHECK(ep.rev.rel_rms == ef.rev.rel_rms && ep.rev.log_rms == ef.rev.log_rms);
            CHECK(ep.recip_gap == ef.recip_gap);
            if (lie) {
                CHECK(ef.recip_gap > 0.01);
                CHECK(ep.recip_pairs == ef.fwd.n); /* the second pass: all pairs */
                CHECK(np > nfull);
            } else {
                CHECK(ef.recip_gap == 0 || hemi == 0);
                /* reflection points: every 16th index reversed; transmission all */
                size_t nr = 0, nt = 0, probes = 0;
                for (size_t k = 0; k < d->n; k++) {
                    int refl = d->s[k].i[2] * d->s[k].o[2] > 0;
                    if (hemi == 'r' && !refl)
                        continue;
                    if (refl) {
                        nr++;
                        probes += k % 16 == 0;
                    } else {
                        nt++;
                    }
                }
                CHECK_MSG(ep.recip_pairs == probes + nt, "%zu pairs, %zu probes + %zu",
                          ep.recip_pairs, probes, nt);
                CHECK(np == (long)(nr + nt + probes + nt));
            }
        }
}

static void many_points(void)
{
    /* 20 011 samples (not a multiple of the chunk size), a third held out, both sides. */
    enum { N = 20011 };
    gn_fit_data d;
    memset(&d, 0, sizeof d);
    d.s = calloc(N, sizeof *d.s);
    CHECK(d.s != NULL);
    if (!d.s)
        return;
    d.n = N;
    unsigned long long x = 88172645463325252ull;
    for (size_t k = 0; k < N; k++) {
        gn_fit_sample *q = &d.s[k];
        double v[6];
        for (int c = 0; c < 6; c++) {
            x ^= x << 13, x ^= x >> 7, x ^= x << 17;
            v[c] = (double)(x >> 11) / 9007199254740992.0;
        }
        double ti = 1.5 * v[0], pi_ = 6.28 * v[1], to = 1.5 * v[2], po = 6.28 * v[3];
        q->i[0] = sin(ti) * cos(pi_), q->i[1] = sin(ti) * sin(pi_), q->i[2] = cos(ti);
        q->o[0] = sin(to) * cos(po), q->o[1] = sin(to) * sin(po), q->o[2] = cos(to);
        if (v[4] < 0.4)
            q->o[2] = -q->o[2];
        q->y = model(q->i, q->o) * (0.9 + 0.2 * v[5]);
        q->held = k % 3 == 1;
    }
    const int hemis[3] = {'r', 't', 0};
    for (int h = 0; h < 3; h++)
        for (int held = -1; held <= 1; held++) {
            long double se = 0, ss = 0, sl = 0, ser = 0, slr = 0;
            long n = 0;
            double gap = 0;
            for (size_t k = 0; k < N; k++) {
                const gn_fit_sample *q = &d.s[k];
                int refl = q->i[2] * q->o[2] > 0;
                if ((held >= 0 && q->held != held) || (hemis[h] == 'r' && !refl) ||
                    (hemis[h] == 't' && refl))
                    continue;
                long double a = 1.05L * model(q->i, q->o) + 0.01L * q->i[0];
                long double b = 1.05L * model(q->o, q->i) + 0.01L * q->o[0];
                n++;
                se += (a - q->y) * (a - q->y);
                ser += (b - q->y) * (b - q->y);
                ss += (long double)q->y * q->y;
                long double la = logl((fmaxl(a, 0) + 1e-3L) / (q->y + 1e-3L));
                long double lb = logl((fmaxl(b, 0) + 1e-3L) / (q->y + 1e-3L));
                sl += la * la;
                slr += lb * lb;
                double m = fmax(fabs((double)a), fabs((double)b));
                if (fabs((double)(a - b)) / m > gap)
                    gap = fabs((double)(a - b)) / m;
            }
            counted c;
            atomic_init(&c.calls, 0);
            gn_bsdf_src src = {.ctx = &c, .eval = counted_eval};
            gn_herr2 e;
            gn_data_errors(&d, held, &src, hemis[h], 1, &e);
            CHECK(e.fwd.n == (size_t)n && e.rev.n == (size_t)n);
            CHECK_MSG(atomic_load(&c.calls) == 2 * n, "%ld calls for %ld points",
                      (long)atomic_load(&c.calls), n);
            CHECK_NEAR(e.fwd.rel_rms, (double)sqrtl(se / ss), 1e-12, 1e-10);
            CHECK_NEAR(e.rev.rel_rms, (double)sqrtl(ser / ss), 1e-12, 1e-10);
            CHECK_NEAR(e.fwd.log_rms, (double)sqrtl(sl / n), 1e-12, 1e-10);
            CHECK_NEAR(e.rev.log_rms, (double)sqrtl(slr / n), 1e-12, 1e-10);
            CHECK_NEAR(e.recip_gap, gap, 1e-12, 1e-9);
            atomic_store(&c.calls, 0);
            gn_data_errors(&d, held, &src, hemis[h], 0, &e);
            CHECK(atomic_load(&c.calls) == n);
            CHECK(e.rev.rel_rms == e.fwd.rel_rms && e.recip_gap == 0);
        }
    recip_probe(&d);
    free(d.s);
}

int main(void)
{
    truth_file();
    albedo();
    many_points();
    return check_done("test_heldout");
}
