/* scan.c — scan patterns: the standard pgII scan of one incident direction and hemisphere
 * (tracks of constant θo plus an optional fine patch around the peak), cut where the head
 * cannot measure, timed with the kinematic model, and ordered to minimise travel time. */
#include "instrument_int.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define DEG (M_PI / 180.0)

void gn_scan_cfg_default(gn_scan_cfg *c)
{
    c->track_step = 3.0;
    c->theta_first = 1.5;
    c->along_step = 0.2;
    c->peak = 1;
    c->peak_radius = 10.0;
    c->peak_step = 0.1;
    c->rate_hz = 1000.0;
}

void gn_scan_free(gn_scan *s)
{
    free(s->way);
    free(s->track);
    memset(s, 0, sizeof *s);
}

static int push_way(gn_scan *s, const double ax[4], gn_err *e)
{
    if (s->nway == s->cap_way) {
        size_t cap = s->cap_way ? 2 * s->cap_way : 4096;
        double(*w)[4] = realloc(s->way, cap * sizeof *w);
        if (!w)
            return gn_err_set(e, GN_ENOMEM, "scan: out of memory (%zu waypoints)", cap);
        s->way = w, s->cap_way = cap;
    }
    memcpy(s->way[s->nway++], ax, sizeof(double[4]));
    return 0;
}

/* Close the run of waypoints [first, nway) as a track (if it has any points). */
static int end_run(gn_scan *s, size_t first, int peak, const gn_instr_model *sim,
                   double rate_hz, gn_err *e)
{
    size_t n = s->nway - first;
    if (n == 0)
        return 0;
    if (s->ntrack == s->cap_track) {
        size_t cap = s->cap_track ? 2 * s->cap_track : 64;
        gn_scan_track *t = realloc(s->track, cap * sizeof *t);
        if (!t)
            return gn_err_set(e, GN_ENOMEM, "scan: out of memory (%zu tracks)", cap);
        s->track = t, s->cap_track = cap;
    }
    /* One waypoint per reading unless a head axis would have to exceed its vmax. */
    double dt = 1.0 / rate_hz;
    for (size_t j = first + 1; j < s->nway; j++)
        for (int k = GN_AX_DET1; k <= GN_AX_DET2; k++) {
            double need = fabs(s->way[j][k] - s->way[j - 1][k]) / sim->axis[k].vmax;
            if (need > dt)
                dt = need;
        }
    s->track[s->ntrack++] = (gn_scan_track){first, n, dt, peak};
    return 0;
}

/* A scan direction is added to the current run if reachable; otherwise it is counted as
 * skipped and cuts the run. A head-azimuth jump of more than 90° (the wrap at the lamp)
 * also cuts it. The incident frame is computed once per scan and reachability decided
 * from the direction where it can be (gn_insti_reach_hinted): the same axes and the same
 * answers as gn_geom_to_axes + gn_sim_reach, without their per-point trigonometry. */
typedef struct builder {
    gn_scan *s;
    const gn_instr_model *sim;
    double rate_hz;
    size_t run_first;
    int peak;
    double prev_det1;
    gn_geom_frame frame;
    gn_insti_reach_hint reach;
} builder;

/* Outgoing direction θo (st, ct: its sine and cosine), φo (sp, cp: its sine and cosine). */
static int add_dir(builder *b, double theta_o, double st, double ct, double sp, double cp,
                   gn_err *e)
{
    double ax[4], d[3];
    gn_geom_frame_to_axes(&b->frame, st, ct, sp, cp, b->prev_det1, ax, d);
    int code = gn_insti_reach_hinted(&b->reach, ax, d, theta_o);
    int rc = 0;
    if (code != GN_REACH_OK) {
        b->s->skipped[code]++;
        rc = end_run(b->s, b->run_first, b->peak, b->sim, b->rate_hz, e);
        b->run_first = b->s->nway;
        return rc;
    }
    /* Cut the run where the head azimuth wraps, or where the straight joint segment from
     * the previous waypoint would graze an obstacle (a corner between two free points). */
    if (b->s->nway > b->run_first &&
        (fabs(ax[GN_AX_DET1] - b->prev_det1) > 90.0 ||
         !gn_box_free(&b->sim->reach, b->s->way[b->s->nway - 1], ax))) {
        rc = end_run(b->s, b->run_first, b->peak, b->sim, b->rate_hz, e);
        b->run_first = b->s->nway;
    }
    b->prev_det1 = ax[GN_AX_DET1];
    return rc ? rc : push_way(b->s, ax, e);
}

static int close_run(builder *b, gn_err *e)
{
    int rc = end_run(b->s, b->run_first, b->peak, b->sim, b->rate_hz, e);
    b->run_first = b->s->nway;
    return rc;
}

/* θ, φ (deg) of a sample-frame unit vector. */
static void to_angles(const double v[3], double *theta, double *phi)
{
    *theta = atan2(hypot(v[0], v[1]), v[2]) / DEG;
    double p = atan2(v[1], v[0]) / DEG;
    *phi = p < 0 ? p + 360 : p;
}

int gn_scan_build(gn_scan *s, const gn_scan_cfg *c, const gn_instr_model *sim, double theta_i,
                  double phi_i, int hemisphere, gn_err *e)
{
    memset(s, 0, sizeof *s);
    gn_scan_pattern *p;
    int rc = gn_scan_pattern_new(&p, c, sim, e);
    if (!rc)
        rc = gn_scan_build_from(s, p, c, sim, theta_i, phi_i, hemisphere, e);
    gn_scan_pattern_free(p);
    return rc;
}

int gn_scan_build_from(gn_scan *s, const gn_scan_pattern *pat, const gn_scan_cfg *c,
                       const gn_instr_model *sim, double theta_i, double phi_i, int hemisphere,
                       gn_err *e)
{
    memset(s, 0, sizeof *s);
    if (hemisphere != 'r' && hemisphere != 't')
        return gn_err_set(e, GN_EINVAL, "scan: hemisphere must be 'r' or 't'");
    int rc = gn_insti_scan_cfg_check(c, e);
    if (rc)
        return rc;
    if (!(theta_i >= 0 && theta_i <= 180))
        return gn_err_set(e, GN_ERANGE, "scan: theta_i %g outside 0-180", theta_i);
    /* Every candidate may be reachable: one allocation instead of a growing array. */
    if (!(s->way = malloc((pat->npoints ? pat->npoints : 1) * sizeof *s->way)))
        return gn_err_set(e, GN_ENOMEM, "scan: out of memory (%zu waypoints)", pat->npoints);
    s->cap_way = pat->npoints ? pat->npoints : 1;
    /* Outputs on the incident side for 'r'; the front is θ ≤ 90. */
    int front_in = theta_i <= 90;
    int front_out = hemisphere == 'r' ? front_in : !front_in;
    builder b = {.s = s, .sim = sim, .rate_hz = c->rate_hz, .prev_det1 = 180.0};
    gn_geom_frame_init(&b.frame, theta_i, phi_i);
    gn_insti_reach_hint_init(&b.reach, &sim->reach);
    for (size_t t = 0; t < pat->ntrack && !rc; t++) {
        const gn_insti_ptrack *tr = &pat->track[t];
        double theta_o = front_out ? tr->th : 180.0 - tr->th;
        double st = sin(theta_o * DEG), ct = cos(theta_o * DEG);
        for (int j = 0; j < tr->m && !rc; j++) {
            const double *sc = pat->trig[tr->first + (size_t)j];
            rc = add_dir(&b, theta_o, st, ct, sc[0], sc[1], e);
        }
        if (!rc)
            rc = close_run(&b, e);
    }
    if (rc || !pat->peak)
        return rc;

    /* Peak patch: rows in a tangent frame (u, v) around the peak direction p. */
    double in[3], p[3];
    double st = sin(theta_i * DEG), ct = cos(theta_i * DEG);
    in[0] = st * cos(phi_i * DEG), in[1] = st * sin(phi_i * DEG), in[2] = ct;
    if (hemisphere == 'r')
        p[0] = -in[0], p[1] = -in[1], p[2] = in[2]; /* mirror */
    else
        p[0] = -in[0], p[1] = -in[1], p[2] = -in[2]; /* undeviated */
    double u[3] = {-p[1], p[0], 0};
    double un = hypot(u[0], u[1]);
    if (un < 1e-9)
        u[0] = 1, u[1] = 0, un = 1;
    u[0] /= un, u[1] /= un;
    double v[3] = {p[1] * u[2] - p[2] * u[1], p[2] * u[0] - p[0] * u[2],
                   p[0] * u[1] - p[1] * u[0]};
    b.peak = 1;
    for (size_t r = 0; r < pat->nrow && !rc; r++) {
        const gn_insti_prow *row = &pat->row[r];
        double ty = row->ty;
        for (int q = 0; q < row->npts && !rc; q++) {
            double tx = pat->tx[row->first + (size_t)q], d[3];
            for (int k = 0; k < 3; k++)
                d[k] = p[k] + tx * u[k] + ty * v[k];
            double dn = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
            for (int k = 0; k < 3; k++)
                d[k] /= dn;
            double to, po;
            to_angles(d, &to, &po);
            if ((to <= 90) != front_out) { /* patch crosses the horizon */
                rc = close_run(&b, e);
                continue;
            }
            rc = add_dir(&b, to, sin(to * DEG), cos(to * DEG), sin(po * DEG), cos(po * DEG), e);
        }
        if (!rc)
            rc = close_run(&b, e);
    }
    return rc;
}

/* An axis' constants for move times: vv = vmax², va = vmax / amax (computed once, the
 * same values the expressions give each time). */
typedef struct axis_k {
    double vmax, amax, settle, vv, va;
} axis_k;

static axis_k axis_consts(const gn_axis_model *c)
{
    return (axis_k){c->vmax, c->amax, c->settle, c->vmax * c->vmax, c->vmax / c->amax};
}

/* Time of a move over distance d on one axis: trapezoid or triangle, plus settle. */
static double axis_time(const axis_k *c, double d)
{
    d = fabs(d);
    if (d == 0)
        return 0;
    double t = d * c->amax >= c->vv ? d / c->vmax + c->va : 2 * sqrt(d / c->amax);
    return t + c->settle;
}

static double move_time(const axis_k k[GN_NAXES], const double *a, const double *b)
{
    double t = 0;
    for (int j = 0; j < GN_NAXES; j++) {
        double tj = axis_time(&k[j], b[j] - a[j]);
        t = tj > t ? tj : t; /* fmax without the call: no NaN ever reaches it first */
    }
    return t;
}

double gn_scan_move_time(const gn_axis_model ax[GN_NAXES], const double a[GN_NAXES],
                         const double b[GN_NAXES])
{
    axis_k k[GN_NAXES];
    for (int j = 0; j < GN_NAXES; j++)
        k[j] = axis_consts(&ax[j]);
    return move_time(k, a, b);
}

static const double *track_start(const gn_scan *s, const gn_scan_track *t)
{
    return s->way[t->first];
}

static const double *track_end(const gn_scan *s, const gn_scan_track *t)
{
    return s->way[t->first + t->n - 1];
}

double gn_scan_duration(const gn_scan *s, const gn_axis_model ax[GN_NAXES],
                        const double start[GN_NAXES])
{
    double t = 0;
    const double *pos = start;
    for (size_t k = 0; k < s->ntrack; k++) {
        const gn_scan_track *tr = &s->track[k];
        t += gn_scan_move_time(ax, pos, track_start(s, tr));
        t += tr->dt * (double)(tr->n - 1);
        pos = track_end(s, tr);
    }
    return t;
}

/* Reverse the waypoints of one track in place. */
static void reverse_track(gn_scan *s, gn_scan_track *t)
{
    for (size_t a = t->first, b = t->first + t->n - 1; a < b; a++, b--) {
        double tmp[4];
        memcpy(tmp, s->way[a], sizeof tmp);
        memcpy(s->way[a], s->way[b], sizeof tmp);
        memcpy(s->way[b], tmp, sizeof tmp);
    }
}

/* Move times between track ends, each computed once. Point 0 is the start position,
 * 1 + 2t and 2 + 2t the first and last waypoint of track t as built (before any
 * reversal). The move-time metric is symmetric bit for bit (|b − a| = |a − b| in IEEE
 * arithmetic), so one computation fills both entries. The table is (2n + 1)² doubles;
 * beyond ORDER_TABLE_MAX_POINTS points every time is computed when asked: the same
 * values, only slower. */
typedef struct endpoints {
    const gn_axis_model *ax;
    const double **pt; /* 2n + 1 points */
    double *tab;       /* np × np, or NULL */
    size_t np;
} endpoints;

#define ORDER_TABLE_MAX_POINTS 2049 /* 32 MiB of table at most */

static int ep_init(endpoints *ep, const gn_scan *s, const gn_axis_model *ax, const double *start)
{
    size_t n = s->ntrack;
    ep->ax = ax;
    ep->np = 2 * n + 1;
    ep->tab = NULL;
    if (!(ep->pt = malloc(ep->np * sizeof *ep->pt)))
        return -1;
    ep->pt[0] = start;
    for (size_t t = 0; t < n; t++) {
        ep->pt[1 + 2 * t] = track_start(s, &s->track[t]);
        ep->pt[2 + 2 * t] = track_end(s, &s->track[t]);
    }
    if (ep->np > ORDER_TABLE_MAX_POINTS || !(ep->tab = malloc(ep->np * ep->np * sizeof *ep->tab)))
        return 0;
    axis_k k[GN_NAXES];
    for (int j = 0; j < GN_NAXES; j++)
        k[j] = axis_consts(&ax[j]);
    /* In tiles, so that the mirrored writes stay in cache. */
    const size_t T = 32, np = ep->np;
    for (size_t a0 = 0; a0 < np; a0 += T)
        for (size_t b0 = a0; b0 < np; b0 += T)
            for (size_t a = a0; a < a0 + T && a < np; a++) {
                ep->tab[a * np + a] = 0;
                for (size_t b = b0 > a + 1 ? b0 : a + 1; b < b0 + T && b < np; b++)
                    ep->tab[a * np + b] = ep->tab[b * np + a] = move_time(k, ep->pt[a], ep->pt[b]);
            }
    return 0;
}

static double ep_time(const endpoints *ep, size_t a, size_t b)
{
    return ep->tab ? ep->tab[a * ep->np + b] : gn_scan_move_time(ep->ax, ep->pt[a], ep->pt[b]);
}

/* A track in the order being built: which track as built, and whether it runs reversed. */
typedef struct otrack {
    size_t t;
    int rev;
} otrack;

static size_t o_start(const otrack *o)
{
    return 1 + 2 * o->t + (size_t)o->rev;
}

static size_t o_end(const otrack *o)
{
    return 2 + 2 * o->t - (size_t)o->rev;
}

int gn_scan_order(gn_scan *s, const gn_axis_model ax[GN_NAXES], const double start[GN_NAXES],
                  gn_err *e)
{
    size_t n = s->ntrack;
    if (n < 2)
        return 0;
    endpoints ep;
    otrack *out = malloc(n * sizeof *out);
    gn_scan_track *sorted = malloc(n * sizeof *sorted);
    char *used = calloc(n, 1);
    if (ep_init(&ep, s, ax, start) || !out || !sorted || !used) {
        free(out), free(sorted), free(used), free(ep.pt), free(ep.tab);
        return gn_err_set(e, GN_ENOMEM, "scan: out of memory ordering %zu tracks", n);
    }
    /* Greedy: always go to the nearest free track end (in move time). */
    size_t pos = 0;
    for (size_t k = 0; k < n; k++) {
        size_t best = 0;
        int rev = 0;
        double bt = INFINITY;
        for (size_t j = 0; j < n; j++) {
            if (used[j])
                continue;
            double ts = ep_time(&ep, pos, 1 + 2 * j);
            double te = ep_time(&ep, pos, 2 + 2 * j);
            if (ts < bt)
                bt = ts, best = j, rev = 0;
            if (te < bt)
                bt = te, best = j, rev = 1;
        }
        used[best] = 1;
        out[k] = (otrack){best, rev};
        pos = o_end(&out[k]);
    }
    /* 2-opt: reversing out[i..j] (and each track in it) changes only the two joining
     * moves, since the move-time metric is symmetric. First improvement, in this order.
     * S, E: the start and end point of each track in the current order; link[k]: the
     * move from track k to track k + 1 (kept up to date, so the cost of the current
     * joins is never recomputed). */
    size_t *S = malloc(n * sizeof *S), *E = malloc(n * sizeof *E);
    double *link = malloc(n * sizeof *link);
    if (!S || !E || !link) {
        free(S), free(E), free(link);
        free(out), free(sorted), free(used), free(ep.pt), free(ep.tab);
        return gn_err_set(e, GN_ENOMEM, "scan: out of memory ordering %zu tracks", n);
    }
    for (size_t k = 0; k < n; k++)
        S[k] = o_start(&out[k]), E[k] = o_end(&out[k]);
    for (size_t k = 0; k + 1 < n; k++)
        link[k] = ep_time(&ep, E[k], S[k + 1]);
    for (int pass = 0, improved = 1; improved && pass < 8; pass++) {
        improved = 0;
        for (size_t i = 0; i + 1 < n; i++) {
            size_t before = i ? E[i - 1] : 0;
            double head = ep_time(&ep, before, S[i]);
            for (size_t j = i + 1; j < n; j++) {
                int has_after = j + 1 < n;
                double old_c = head + (has_after ? link[j] : 0);
                double new_c =
                    ep_time(&ep, before, E[j]) + (has_after ? ep_time(&ep, S[i], S[j + 1]) : 0);
                if (new_c < old_c - 1e-9) {
                    for (size_t a = i, b2 = j; a < b2; a++, b2--) {
                        otrack t = out[a];
                        out[a] = out[b2];
                        out[b2] = t;
                    }
                    for (size_t a = i; a <= j; a++) {
                        out[a].rev = !out[a].rev;
                        S[a] = o_start(&out[a]), E[a] = o_end(&out[a]);
                    }
                    for (size_t k = i ? i - 1 : 0; k <= j && k + 1 < n; k++)
                        link[k] = ep_time(&ep, E[k], S[k + 1]);
                    head = ep_time(&ep, before, S[i]);
                    improved = 1;
                }
            }
        }
    }
    free(S), free(E), free(link);
    /* Apply: reverse the waypoints of the tracks that run backwards, then reorder. */
    for (size_t k = 0; k < n; k++) {
        sorted[k] = s->track[out[k].t];
        if (out[k].rev)
            reverse_track(s, &sorted[k]);
    }
    memcpy(s->track, sorted, n * sizeof *sorted);
    free(out), free(sorted), free(used), free(ep.pt), free(ep.tab);
    return 0;
}
