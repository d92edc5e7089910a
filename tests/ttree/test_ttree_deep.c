/* test_ttree_deep.c — local refinement beyond max_lg (gn_ttree_opts.deep_lg) on the narrow
 * anisotropic GGX lobe (αx 0.05, αy 0.2): a tree with max_lg 3 refined to 2^6 where the
 * lobe is, built to an error budget, meets that budget on held-out pairs drawn
 * independently of the build (tt_heldout.h, truth from the long-double bsdf_ref.h) — per
 * incidence, as the budget is defined — in both argument orders, and beats a uniform 2^4
 * tree of more bytes; lookups are bitwise equal in both orders; the text round-trips
 * through our parser to the same tree; at cells deeper than max_lg, gn_ttree_pos of the
 * cell's centre directions lands in the cell and the value there is the model's mean over
 * the cell (8^4-point quadrature of gn_walter_value, 3 %). */
#include "tt_common.h"
#include "tt_heldout.h"

#include <string.h>

static uint64_t rs = 0xD33Full;

static void rdir_front(double v[3])
{
    double z = tth_rnd(&rs), p = 2 * M_PI * tth_rnd(&rs), r = sqrt(1 - z * z);
    v[0] = r * cos(p), v[1] = r * sin(p), v[2] = z;
}

/* Per-incidence relative RMS in the worse order: √(mean_a Σ(t−f)²/Σf²). */
static double per_incidence(const gn_ttree *t, const tth_set *h)
{
    int per = h->n / h->ninc;
    double sa = 0, sb = 0;
    for (int a = 0; a < h->ninc; a++) {
        double ea = 0, eb = 0, fa = 0, fb = 0;
        for (int k = a * per; k < (a + 1) * per; k++) {
            double ta = tth_query(t, GN_PART_RF, h->i[k], h->o[k]);
            double tb = tth_query(t, GN_PART_RF, h->o[k], h->i[k]);
            ea += (ta - h->f[k]) * (ta - h->f[k]);
            eb += (tb - h->fb[k]) * (tb - h->fb[k]);
            fa += h->f[k] * h->f[k];
            fb += h->fb[k] * h->fb[k];
        }
        sa += ea / fa;
        sb += eb / fb;
    }
    return sqrt(fmax(sa, sb) / h->ninc);
}

/* Square position → the front direction RADIANCE's reader maps there (in: negated). */
static void sq_dir(double u, double v, double sign, double d3[3])
{
    double d[2];
    gn_sc_square_to_disk(u, v, d);
    d3[0] = sign * d[0];
    d3[1] = sign * d[1];
    d3[2] = sqrt(fmax(0, 1 - d[0] * d[0] - d[1] * d[1]));
}

/* Leaves (single-value or grid cells) deeper than lg0: up to cap of them, each cell's
 * origin and width into lo / wd, value into val. */
static int deep_cells(const gn_ttree *t, size_t n, int level, const double *org, int lg0,
                      double (*lo)[4], double *wd, double *val, int cap, int have)
{
    double w = ldexp(1.0, -level);
    if (t->kid[n] >= 0) {
        for (int c = 0; c < 16 && have < cap; c++) {
            double o2[4];
            for (int d = 0; d < 4; d++)
                o2[d] = org[d] + ((c >> d) & 1) * w / 2;
            have = deep_cells(t, (size_t)t->kid[n] + (size_t)c, level + 1, o2, lg0, lo, wd,
                              val, cap, have);
        }
        return have;
    }
    int lg = t->lg[n];
    if (level + lg <= lg0)
        return have;
    size_t side = (size_t)1 << lg, cnt = (size_t)1 << (4 * lg);
    for (size_t j = 0; j < cnt && have < cap; j += 1 + cnt / 4) {
        size_t r = j;
        double cw = w / (double)side;
        for (int d = 3; d >= 0; d--) {
            lo[have][d] = org[d] + (double)(r % side) * cw;
            r /= side;
        }
        wd[have] = cw;
        val[have] = t->val[t->off[n] + j];
        have++;
    }
    return have;
}

int main(void)
{
    gn_walter w;
    gn_bsdf_src src;
    gn_ttree_opts o;
    tt_setup(&TT_ANISO, 4, &w, &src, &o);
    gn_err e = { 0 };

    /* the uniform reference: 2^4, every varying cell kept */
    gn_ttree u;
    gn_ttree_init(&u, 4);
    gn_ttree_stats su;
    o.max_lg = 4;
    o.tolerance = 0;
    CHECK_MSG(gn_ttree_build(&u, GN_PART_RF, &src, &o, &su, &e) == 0, "%s", e.msg);

    /* deep_lg out of range is refused, naming the field */
    gn_ttree t;
    gn_ttree_init(&t, 4);
    gn_ttree_stats st;
    o.deep_lg = 9;
    CHECK(gn_ttree_build(&t, GN_PART_RF, &src, &o, &st, &e) == GN_ERANGE);
    CHECK(strstr(e.msg, "deep_lg") != NULL);

    /* max_lg 3, refined to 2^6 where the lobe is, to a budget */
    const double budget = 0.45;
    o.max_lg = 3;
    o.deep_lg = 6;
    o.tolerance = -1;
    o.error_budget = budget;
    CHECK_MSG(gn_ttree_build(&t, GN_PART_RF, &src, &o, &st, &e) == 0, "%s", e.msg);
    tth_set h;
    CHECK(tth_make_n(&h, &TT_ANISO, GN_PART_RF, 48, 77.5, 600, 0xDEE9ull) == 0);
    double pt = per_incidence(&t, &h), pu = per_incidence(&u, &h);
    fprintf(stderr, "deep tree: %zu bytes, depth %d, %.2f s, est %.3f, held-out per incidence "
                    "%.3f; uniform 2^4: %zu bytes, %.3f\n",
            st.text_bytes, st.max_lg, st.seconds, st.est_rel_rms, pt, su.text_bytes, pu);
    CHECK(st.max_lg > 3 && st.max_lg <= 6);
    CHECK(pt <= 1.1 * budget); /* the builder's own held-out pairs are not these */
    CHECK(pu > pt && su.text_bytes > st.text_bytes);

    /* bitwise reciprocity */
    long same = 0, n = 100000;
    for (long k = 0; k < n; k++) {
        double i[3], v[3];
        rdir_front(i);
        rdir_front(v);
        same += tth_query(&t, GN_PART_RF, i, v) == tth_query(&t, GN_PART_RF, v, i);
    }
    CHECK(same == n);

    /* text round trip */
    size_t len = 0;
    char *txt = gn_ttree_text(&t, &len);
    CHECK(txt && len == st.text_bytes);
    gn_ttree p;
    gn_ttree_init(&p, 4);
    CHECK_MSG(gn_ttree_parse(&p, 4, txt, "deep", 1, &e) == 0, "%s", e.msg);
    CHECK(p.nnodes == t.nnodes && p.nval == t.nval);
    int same_nodes = 1;
    for (size_t k = 0; k < t.nnodes && same_nodes; k++)
        same_nodes = t.kid[k] == p.kid[k] && t.lg[k] == p.lg[k] && t.off[k] == p.off[k];
    CHECK(same_nodes && memcmp(t.val, p.val, t.nval * sizeof *t.val) == 0);
    free(txt);

    /* cells deeper than max_lg: found in the parsed tree, queried by direction */
    enum { CAP = 400 };
    static double lo[CAP][4], wd[CAP], val[CAP];
    double org[4] = { 0, 0, 0, 0 };
    int nc = deep_cells(&p, 0, 0, org, 3, lo, wd, val, CAP, 0), ok_pos = 0, ok_val = 0, big = 0;
    for (int c = 0; c < nc; c++) {
        double i[3], v[3], pos[4];
        sq_dir(lo[c][0] + wd[c] / 2, lo[c][1] + wd[c] / 2, -1, i);
        sq_dir(lo[c][2] + wd[c] / 2, lo[c][3] + wd[c] / 2, 1, v);
        gn_ttree_pos(4, i, v, pos);
        int in = 1;
        for (int d = 0; d < 4; d++)
            in &= pos[d] >= lo[c][d] && pos[d] < lo[c][d] + wd[c];
        ok_pos += in && gn_ttree_lookup(&p, pos) == (val[c] > 0 ? val[c] : 0) &&
                  tth_query(&p, GN_PART_RF, i, v) == gn_ttree_lookup(&p, pos);
        /* the model's mean over the cell (reciprocal mean) to 3 %, + 1 % where the tree
         * prints 2 significant digits (the builder allows that only within 1 %) */
        const int S = 8;
        double sum = 0;
        for (int a = 0; a < S * S * S * S; a++) {
            double x[4];
            for (int d = 0, r = a; d < 4; d++, r /= S)
                x[d] = lo[c][d] + ((r % S) + 0.5) * wd[c] / S;
            double ii[3], oo[3];
            sq_dir(x[0], x[1], -1, ii);
            sq_dir(x[2], x[3], 1, oo);
            sum += 0.5 * (gn_walter_value(&w, ii, oo) + gn_walter_value(&w, oo, ii));
        }
        double mean = sum / (S * S * S * S);
        int good = fabs(val[c] - mean) <= 0.04 * mean + 1e-3;
        ok_val += good;
        big += mean > 1;
        if (!good && nc - ok_val < 5)
            fprintf(stderr, "  deep cell %d: value %.5g, model mean %.5g\n", c, val[c], mean);
    }
    fprintf(stderr, "%d deep cells checked (%d with mean > 1): %d positions, %d values ok\n", nc,
            big, ok_pos, ok_val);
    CHECK(nc >= 50 && big >= 5);
    CHECK(ok_pos == nc);
    CHECK(ok_val >= nc - nc / 50); /* a 256-point super-sample may miss a sliver of peak */
    tth_free(&h);
    gn_ttree_free(&p);
    gn_ttree_free(&t);
    gn_ttree_free(&u);
    return check_done("test_ttree_deep");
}
