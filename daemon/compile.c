/* compile.c — the plan compiler: plan → scans (one per incident direction and
 * hemisphere) → an ordered list of small steps (warm-up, home, dark, reference, tracks),
 * timed with the kinematic model. Order: scans by nearest sample-axis move (the slow
 * axes outermost), tracks inside each scan by gn_scan_order; darks and references
 * inserted on the plan's time and step cadence. Deterministic; the resume hash
 * (phash.c) covers the result. Problems (limits, unreachable directions, blocked moves,
 * over-long plans) are collected with their JSON path, not returned as errors. */
#include "daemon_int.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

const char *gn_step_kind_name(gn_step_kind k)
{
    static const char *const names[] = {"warmup", "home", "dark", "reference", "track"};
    return k <= GN_STEP_TRACK ? names[k] : "?";
}

int gn_program_problem(gn_program *g, int fatal, const char *path, const char *fmt, ...)
{
    if (g->nproblem % 16 == 0) {
        gn_problem *p = realloc(g->problem, (g->nproblem + 16) * sizeof *p);
        if (!p)
            return GN_ENOMEM;
        g->problem = p;
    }
    gn_problem *p = &g->problem[g->nproblem++];
    snprintf(p->path, sizeof p->path, "%s", path);
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(p->what, sizeof p->what, fmt, ap);
    va_end(ap);
    p->fatal = fatal;
    g->fatal += fatal;
    return 0;
}

static int push_step(gn_program *g, gn_step s)
{
    if (g->nstep % 256 == 0) {
        gn_step *n = realloc(g->step, (g->nstep + 256) * sizeof *n);
        if (!n)
            return GN_ENOMEM;
        g->step = n;
    }
    g->step[g->nstep++] = s;
    return 0;
}

void gn_program_free(gn_program *g)
{
    for (size_t k = 0; k < g->nscan; k++)
        gn_scan_free(&g->scan[k].scan);
    free(g->scan);
    free(g->step);
    free(g->problem);
    memset(g, 0, sizeof *g);
}

/* Time for a track's readings: waypoints at dt each. */
static double track_time(const gn_scan_track *t)
{
    return t->dt * (double)(t->n - 1);
}

/* Duration of the scans in the given order, tracks as stored, from start; adds travel
 * and counts blocked moves when asked. */
static double scans_time(const gn_program *g, const size_t *order, const gn_instr_model *c,
                         const double start[GN_NAXES], double travel[GN_NAXES], int *blocked)
{
    double t = 0, pos[GN_NAXES];
    memcpy(pos, start, sizeof pos);
    for (size_t q = 0; q < g->nscan; q++) {
        const gn_scan *s = &g->scan[order[q]].scan;
        for (size_t k = 0; k < s->ntrack; k++) {
            const double *a = s->way[s->track[k].first];
            int b = 0;
            t += gn_route_time(c, pos, a, &b) + track_time(&s->track[k]);
            if (blocked)
                *blocked += b;
            if (travel) {
                for (int j = 0; j < GN_NAXES; j++)
                    travel[j] += fabs(a[j] - pos[j]);
                for (size_t w = s->track[k].first + 1; w < s->track[k].first + s->track[k].n; w++)
                    for (int j = 0; j < GN_NAXES; j++)
                        travel[j] += fabs(s->way[w][j] - s->way[w - 1][j]);
            }
            memcpy(pos, s->way[s->track[k].first + s->track[k].n - 1], sizeof pos);
        }
    }
    return t;
}

static double warm_time(const gn_plan *p, const gn_instr_model *c)
{
    double band = c->lamp.warm_band > 0 ? c->lamp.warm_band : 0.005;
    return fmax(p->warmup_s, c->lamp.warmup_tau * log(1.0 / band));
}

int gn_plan_compile(const gn_plan *p, const gn_instr_model *c, gn_program *g, gn_err *e)
{
    memset(g, 0, sizeof *g);
    int rc = gn_compile_limits(p, c, g);
    if (rc)
        return gn_err_set(e, rc, "plan: out of memory");
    if (g->fatal) { /* too large to compile: the problem says why */
        gn_program_hash(g, p, c, g->hash);
        return 0;
    }
    size_t nscan = p->nincident * (size_t)p->nhemis;
    g->scan = calloc(nscan ? nscan : 1, sizeof *g->scan);
    size_t *order = calloc(nscan ? nscan : 1, sizeof *order);
    gn_scan_pattern *pat = NULL;
    if (!g->scan || !order) {
        free(order);
        free(g->scan);
        g->scan = NULL;
        return gn_err_set(e, GN_ENOMEM, "plan: out of memory");
    }
    if ((rc = gn_scan_pattern_new(&pat, &p->scan, c, e))) {
        free(order);
        gn_program_free(g);
        return rc;
    }
    /* Scans in plan order, built a chunk at a time: a plan whose tracks alone are too
     * many steps stops at the first chunk past the limit. */
    for (size_t k = 0; k < p->nincident; k++)
        for (int h = 0; h < p->nhemis; h++, g->nscan++) {
            g->scan[g->nscan].incident = k;
            g->scan[g->nscan].hemisphere = p->hemis[h];
            order[g->nscan] = g->nscan;
        }
    for (size_t from = 0; from < g->nscan; from += 16) {
        size_t to = from + 16 < g->nscan ? from + 16 : g->nscan;
        if ((rc = gn_compile_build_scans(g, from, to, p, c, pat, e))) {
            gn_scan_pattern_free(pat);
            goto fail;
        }
        for (size_t q = from; q < to; q++)
            g->ntrack += g->scan[q].scan.ntrack;
        if (g->ntrack > GN_PLAN_MAX_STEPS) {
            char what[64];
            snprintf(what, sizeof what, "tracks of the first %zu of %zu scans", to, g->nscan);
            rc = gn_compile_limit_steps(g, g->ntrack, what);
            gn_scan_pattern_free(pat);
            free(order);
            if (rc) {
                gn_program_free(g);
                return gn_err_set(e, rc, "plan: out of memory");
            }
            gn_program_hash(g, p, c, g->hash);
            return 0;
        }
    }
    /* Problems by direction, in plan order. */
    size_t isotropic_phis = 0;
    for (size_t k = 0, q = 0; k < p->nincident && !rc; k++) {
        double th = p->incident[k][0], ph = p->incident[k][1];
        const char *path = p->incident_path[k];
        if (k && ph != p->incident[0][1] && th != 0)
            isotropic_phis++;
        const gn_axis_model *st = &c->axis[GN_AX_SAMPLE_THETA];
        const gn_axis_model *sp = &c->axis[GN_AX_SAMPLE_PHI];
        if (th < st->soft_lo || th > st->soft_hi)
            rc = gn_program_problem(g, 1, path,
                                    "theta_i %g outside sample_theta soft limits [%g, %g]", th,
                                    st->soft_lo, st->soft_hi);
        if (!rc && (ph < sp->soft_lo || ph > sp->soft_hi))
            rc = gn_program_problem(g, 1, path, "phi_i %g outside sample_phi soft limits [%g, %g]",
                                    ph, sp->soft_lo, sp->soft_hi);
        for (int h = 0; h < p->nhemis && !rc; h++, q++)
            if (g->scan[q].scan.ntrack == 0)
                rc = gn_program_problem(g, 1, path, "no reachable point in the %s hemisphere",
                                        p->hemis[h] == 'r' ? "reflection" : "transmission");
    }
    gn_scan_pattern_free(pat);
    g->ntrack = 0; /* counted again with the steps */
    if (!rc && p->symmetry == GN_SYM_ISOTROPIC && isotropic_phis)
        rc = gn_program_problem(
            g, 0, "$.incident",
            "isotropic sample measured at more than one phi_i (%zu extra directions)",
            isotropic_phis);
    double start[GN_NAXES];
    for (int k = 0; k < GN_NAXES; k++)
        start[k] = c->axis[k].start_pos;
    if (rc)
        goto fail;

    /* The literal order: plan order, tracks as generated. */
    g->literal_duration = scans_time(g, order, c, start, NULL, NULL);

    /* Optimised: greedy nearest scan on the slow sample axes, then each scan's tracks. */
    char *used = calloc(g->nscan ? g->nscan : 1, 1);
    if (!used) {
        rc = gn_err_set(e, GN_ENOMEM, "plan: out of memory");
        goto fail;
    }
    double pos[GN_NAXES];
    memcpy(pos, start, sizeof pos);
    for (size_t q = 0; q < g->nscan; q++) {
        size_t best = 0;
        double bt = INFINITY;
        for (size_t j = 0; j < g->nscan; j++) {
            if (used[j] || g->scan[j].scan.ntrack == 0)
                continue;
            const gn_scan *s = &g->scan[j].scan;
            double t = gn_scan_move_time(c->axis, pos, s->way[s->track[0].first]);
            if (t < bt - 1e-12)
                bt = t, best = j;
        }
        if (!isfinite(bt)) { /* only empty scans left */
            for (size_t j = 0; j < g->nscan; j++)
                if (!used[j]) {
                    best = j;
                    break;
                }
        }
        used[best] = 1;
        order[q] = best;
        gn_scan *s = &g->scan[best].scan;
        if (s->ntrack && (rc = gn_scan_order(s, c->axis, pos, e)))
            break;
        if (s->ntrack)
            memcpy(pos, s->way[s->track[s->ntrack - 1].first + s->track[s->ntrack - 1].n - 1],
                   sizeof pos);
    }
    free(used);
    if (rc)
        goto fail;
    int blocked = 0;
    double scan_t = scans_time(g, order, c, start, g->travel, &blocked);
    if (blocked)
        rc = gn_program_problem(g, 1, "$.scan",
                                "%d moves between tracks cross an obstacle and have no "
                                "free route",
                                blocked);
    /* Reorder the scan array itself so step.scan indexes the execution order. */
    gn_prog_scan *sorted = malloc((g->nscan ? g->nscan : 1) * sizeof *sorted);
    if (!sorted) {
        rc = gn_err_set(e, GN_ENOMEM, "plan: out of memory");
        goto fail;
    }
    for (size_t q = 0; q < g->nscan; q++)
        sorted[q] = g->scan[order[q]];
    memcpy(g->scan, sorted, g->nscan * sizeof *sorted);
    free(sorted);

    /* Steps, timed; darks and references on their cadence. */
    /* A dark reads every gain range; a reference scans the beam (beamscan.c), from
     * wherever the head is then and ending beside the beam. */
    int ngains = c->det.ngains > 0 ? c->det.ngains : 1;
    double dark_t = (double)ngains * (double)p->dark.reads * p->detector.integ +
                    2 * c->shutter_time;
    double home_t = 0;
    for (int k = 0; k < GN_NAXES; k++)
        home_t = fmax(home_t, c->axis[k].home_time);
    double t = 0;
    gn_step s0 = {.kind = GN_STEP_WARMUP, .t_start = 0, .t_dur = warm_time(p, c)};
    gn_step s1 = {.kind = GN_STEP_HOME, .t_start = 0, .t_dur = home_t}; /* during warm-up */
    if (push_step(g, s0) || push_step(g, s1))
        goto nomem;
    t = fmax(s0.t_dur, s1.t_dur);
    double last_dark = -INFINITY, last_ref = -INFINITY;
    long since_dark = 0, since_ref = 0;
    int first = 1;
    memcpy(pos, start, sizeof pos);
    for (size_t q = 0; q < g->nscan; q++) {
        const gn_scan *s = &g->scan[q].scan;
        for (size_t k = 0; k < s->ntrack; k++) {
            int need_dark = first || (p->dark.every_s > 0 && t - last_dark >= p->dark.every_s) ||
                            (p->dark.every_steps > 0 && since_dark >= p->dark.every_steps);
            int need_ref = first || (p->reference.every_s > 0 && t - last_ref >= p->reference.every_s) ||
                           (p->reference.every_steps > 0 && since_ref >= p->reference.every_steps);
            first = 0;
            if (need_dark) {
                if (push_step(g, (gn_step){.kind = GN_STEP_DARK, .t_start = t, .t_dur = dark_t}))
                    goto nomem;
                t += dark_t, last_dark = t, since_dark = 0, g->ndark++;
            }
            if (need_ref) {
                double end[GN_NAXES];
                double ref_t = gn_beam_scan_time(p, c, pos, end);
                if (!isfinite(ref_t) ||
                    push_step(g, (gn_step){.kind = GN_STEP_REFERENCE, .t_start = t, .t_dur = ref_t}))
                    goto nomem;
                t += ref_t, last_ref = t, since_ref = 0, g->nref++;
                memcpy(pos, end, sizeof pos);
            }
            const gn_scan_track *tr = &s->track[k];
            int b;
            double dur = gn_route_time(c, pos, s->way[tr->first], &b) + track_time(tr);
            if (push_step(g, (gn_step){.kind = GN_STEP_TRACK, .scan = (int)q, .track = k,
                                       .t_start = t, .t_dur = dur}))
                goto nomem;
            t += dur;
            since_dark++, since_ref++;
            g->ntrack++;
            g->samples += (long long)floor(track_time(tr) * p->detector.rate_hz + 1e-9) + 1;
            memcpy(pos, s->way[tr->first + tr->n - 1], sizeof pos);
        }
    }
    g->duration = t;
    /* Literal: same overheads, literal scan order. */
    g->literal_duration += t - scan_t;
    if (!rc)
        rc = gn_compile_limit_steps(g, g->nstep, "with darks and references");
    if (!rc && p->max_hours > 0 && t > p->max_hours * 3600)
        rc = gn_program_problem(g, 1, "$.limits.max_hours", "plan takes %.2f h, limit %.2f h",
                                t / 3600, p->max_hours);
    if (rc)
        goto fail;
    free(order);
    gn_program_hash(g, p, c, g->hash);
    return 0;
nomem:
    rc = gn_err_set(e, GN_ENOMEM, "plan: out of memory");
fail:
    free(order);
    if (rc == GN_ENOMEM && !e->code)
        gn_err_set(e, GN_ENOMEM, "plan: out of memory");
    if (rc)
        gn_program_free(g);
    return rc;
}
