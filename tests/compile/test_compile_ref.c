/* test_compile_ref.c — the fast plan compiler builds the very program the straightforward
 * one did. (1) Scans from gn_scan_build equal the pre-optimisation builder's (scan_ref.c)
 * bit for bit — waypoints, tracks, skipped counts — over incident directions, both
 * hemispheres and several patterns and instruments; gn_scan_order equals the old O(n²)
 * greedy + 2-opt, reversals included, also past 1024 tracks (no move-time table).
 * (2) The shortcut reachability test equals gn_sim_reach on random directions and on
 * directions placed on its boundaries.
 * (3) Golden digests: the example plans compile to the program digests the compiler of
 * commit 9abc224 produced (`bench_plan --compile-only PLAN` before the optimisation,
 * default instrument; recorded in commit aa727b4), re-recorded when the program changed
 * on purpose (issue 9: a reference scans the beam, a dark reads every gain range — only
 * those steps' durations and the timing after them moved; (1) checks the optimisation).
 * The digest covers every step and waypoint bit: a libm that rounds differently changes
 * it, and then (1) still holds. */
#include "check.h"
#include "daemon.h"
#include "sim.h"
#include "scan_ref.h"
#include "instrument_int.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define DEG (M_PI / 180.0)

static int same_scan(const gn_scan *a, const gn_scan *b)
{
    if (a->nway != b->nway || a->ntrack != b->ntrack ||
        memcmp(a->skipped, b->skipped, sizeof a->skipped))
        return 0;
    if (a->nway && memcmp(a->way, b->way, a->nway * sizeof *a->way))
        return 0;
    for (size_t k = 0; k < a->ntrack; k++)
        if (a->track[k].first != b->track[k].first || a->track[k].n != b->track[k].n ||
            memcmp(&a->track[k].dt, &b->track[k].dt, sizeof(double)) ||
            a->track[k].peak != b->track[k].peak)
            return 0;
    return 1;
}

static void check_scans(const gn_scan_cfg *sc, const gn_sim_config *sim, const char *what)
{
    static const double dirs[][2] = {{0, 0},    {3, 0},  {30, 0},   {45, 90},
                                     {60, 210}, {81, 0}, {75, 330}, {89, 0}};
    gn_err e;
    gn_err_clear(&e);
    double start[GN_NAXES];
    for (int k = 0; k < GN_NAXES; k++)
        start[k] = sim->model.axis[k].start_pos;
    for (size_t d = 0; d < sizeof dirs / sizeof dirs[0]; d++)
        for (int h = 0; h < 2; h++) {
            int hemi = h ? 't' : 'r';
            gn_scan a, b;
            CHECK(gn_scan_build(&a, sc, &sim->model, dirs[d][0], dirs[d][1], hemi, &e) == 0);
            CHECK(ref_scan_build(&b, sc, sim, dirs[d][0], dirs[d][1], hemi, &e) == 0);
            CHECK_MSG(same_scan(&a, &b), "%s: built scan %g,%g %c differs", what, dirs[d][0],
                      dirs[d][1], hemi);
            CHECK(gn_scan_order(&a, sim->model.axis, start, &e) == 0);
            CHECK(ref_scan_order(&b, sim->model.axis, start, &e) == 0);
            CHECK_MSG(same_scan(&a, &b), "%s: ordered scan %g,%g %c differs", what, dirs[d][0],
                      dirs[d][1], hemi);
            /* From somewhere else, as the compiler starts each scan where the last ended. */
            if (a.ntrack) {
                double from[GN_NAXES];
                memcpy(from, a.way[a.track[a.ntrack / 2].first], sizeof from);
                from[GN_AX_SAMPLE_THETA] += 7;
                CHECK(gn_scan_order(&a, sim->model.axis, from, &e) == 0);
                CHECK(ref_scan_order(&b, sim->model.axis, from, &e) == 0);
                CHECK_MSG(same_scan(&a, &b), "%s: reordered scan %g,%g %c differs", what,
                          dirs[d][0], dirs[d][1], hemi);
            }
            gn_scan_free(&a);
            gn_scan_free(&b);
        }
}

static uint64_t rng_next(uint64_t *s)
{
    *s ^= *s << 13, *s ^= *s >> 7, *s ^= *s << 17;
    return *s;
}

static double rng_uniform(uint64_t *s)
{
    return (double)(rng_next(s) >> 11) / 9007199254740992.0;
}

/* Axes and lab direction of sample-frame (θo, φo) at incident (θi, φi), as the builder. */
static void axes_of(double ti, double pi, double to, double po, double ax[4], double d[3])
{
    gn_geom_frame f;
    gn_geom_frame_init(&f, ti, pi);
    gn_geom_frame_to_axes(&f, sin(to * DEG), cos(to * DEG), sin(po * DEG), cos(po * DEG), 180, ax,
                          d);
}

static void check_reach(const gn_reach_cfg *r)
{
    gn_insti_reach_hint h;
    gn_insti_reach_hint_init(&h, r);
    uint64_t seed = 0x9e3779b97f4a7c15ull;
    long n = 0, bad = 0;
    for (int k = 0; k < 200000; k++) {
        double ti = 90 * rng_uniform(&seed), pi = 360 * rng_uniform(&seed);
        double to = 180 * rng_uniform(&seed), po = 360 * rng_uniform(&seed);
        /* Every fourth on a boundary: exactly at the grazing limit, or at the shadow cone. */
        if (k % 4 == 1)
            to = rng_next(&seed) & 1 ? r->max_theta_o : 180 - r->max_theta_o;
        double ax[4], d[3];
        axes_of(ti, pi, to, po, ax, d);
        if (k % 4 == 3) { /* a head direction at exactly the shadow-cone angle from the lamp */
            double a = r->shadow_cone * DEG, rot = 2 * M_PI * rng_uniform(&seed);
            d[0] = cos(a), d[1] = sin(a) * cos(rot), d[2] = sin(a) * sin(rot);
            ax[GN_AX_DET2] = atan2(d[2], hypot(d[0], d[1])) / DEG;
            double az = atan2(d[1], d[0]) / DEG;
            ax[GN_AX_DET1] = az < 0 ? az + 360 : az;
            gn_angles g;
            gn_geom_to_sample(ax, &g);
            to = g.theta_o;
        }
        n++;
        bad += gn_insti_reach_hinted(&h, ax, d, to) != gn_reach(r, ax);
    }
    CHECK_MSG(bad == 0, "%ld of %ld reach answers differ", bad, n);
}

static uint64_t plan_digest(const char *name, char hash[17])
{
    char path[512];
    snprintf(path, sizeof path, "%s/etc/plans/%s", GN_SOURCE_DIR, name);
    gn_plan p;
    gn_program g;
    gn_sim_config sc;
    gn_sim_config_default(&sc);
    gn_err e;
    gn_err_clear(&e);
    if (gn_plan_load(&p, path, &e) || gn_plan_compile(&p, &sc.model, &g, &e)) {
        fprintf(stderr, "%s: %s\n", name, e.msg);
        return 0;
    }
    uint64_t d = gn_program_digest(&g);
    CHECK_MSG(g.fatal == 0, "%s: %zu problems", name, g.nproblem);
    snprintf(hash, 17, "%s", g.hash);
    gn_program_free(&g);
    gn_plan_free(&p);
    return d;
}

int main(void)
{
    gn_sim_config sim;
    gn_sim_config_default(&sim);
    gn_scan_cfg sc;
    gn_scan_cfg_default(&sc);

    /* (1) The two-day pattern, a coarse one, and other instruments. */
    check_scans(&sc, &sim, "default");
    gn_scan_cfg coarse = sc;
    coarse.track_step = 10, coarse.theta_first = 5, coarse.along_step = 1, coarse.peak = 0;
    check_scans(&coarse, &sim, "coarse");
    gn_scan_cfg fine = sc;
    fine.peak_radius = 20, fine.peak_step = 0.5, fine.along_step = 0.7, fine.rate_hz = 20;
    gn_sim_config odd = sim;
    odd.model.reach.shadow_cone = 15, odd.model.reach.max_theta_o = 70, odd.model.reach.column_cone = 25;
    odd.model.axis[GN_AX_DET1].vmax = 40, odd.model.axis[GN_AX_DET2].amax = 30;
    check_scans(&fine, &odd, "wide cone, slow head");
    gn_sim_config none = sim;
    none.model.reach.shadow_cone = 0, none.model.reach.column_cone = 0, none.model.reach.nzones = 0;
    check_scans(&coarse, &none, "no obstacles");

    /* Over 1024 tracks the order computes move times as it needs them (no table). */
    gn_scan_cfg many = coarse;
    many.track_step = 0.08, many.theta_first = 0.04, many.along_step = 45;
    gn_scan a, b;
    gn_err e;
    gn_err_clear(&e);
    double start[GN_NAXES] = {0, 0, 180, 0};
    CHECK(gn_scan_build(&a, &many, &sim.model, 30, 0, 'r', &e) == 0);
    CHECK(ref_scan_build(&b, &many, &sim, 30, 0, 'r', &e) == 0);
    CHECK_MSG(a.ntrack > 1024, "%zu tracks", a.ntrack);
    CHECK(gn_scan_order(&a, sim.model.axis, start, &e) == 0);
    CHECK(ref_scan_order(&b, sim.model.axis, start, &e) == 0);
    CHECK_MSG(same_scan(&a, &b), "%zu tracks: order differs", a.ntrack);
    gn_scan_free(&a);
    gn_scan_free(&b);

    /* (2) Reachability shortcut against the exact test. */
    check_reach(&sim.model.reach);
    check_reach(&odd.model.reach);
    check_reach(&none.model.reach);

    /* (3) Golden program digests of the pre-optimisation compiler. */
    char hash[17];
    CHECK(plan_digest("quick.json", hash) == 0x42f07bf01002b60eull);
#ifndef __SANITIZE_ADDRESS__ /* ~2 s each here, much slower under ASan; (1) covers it there */
    CHECK(plan_digest("two-day-transmitting.json", hash) == 0x0ad7f94197fce4efull);
    CHECK(plan_digest("two-day-anisotropic.json", hash) == 0x2b4161fe6c183728ull);
#endif
    return check_done("test_compile_ref");
}
