/* scan_ref.c — test-only reference: the scan builder and track ordering exactly as they
 * were before the compiler was made fast (sim/scan.c as of commit 9abc224): every
 * waypoint through gn_geom_to_axes and gn_sim_reach, the greedy nearest-track order and
 * 2-opt evaluating gn_scan_move_time afresh for every pair. The optimised versions must
 * produce the same waypoints, tracks and order bit for bit (test_compile_ref). */
#include "scan_ref.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define DEG (M_PI / 180.0)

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
static int end_run(gn_scan *s, size_t first, int peak, const gn_sim_config *sim, double rate_hz,
                   gn_err *e)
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
            double need = fabs(s->way[j][k] - s->way[j - 1][k]) / sim->model.axis[k].vmax;
            if (need > dt)
                dt = need;
        }
    s->track[s->ntrack++] = (gn_scan_track){first, n, dt, peak};
    return 0;
}

/* A scan direction is added to the current run if reachable; otherwise it is counted as
 * skipped and cuts the run. A head-azimuth jump of more than 90° (the wrap at the lamp)
 * also cuts it. */
typedef struct builder {
    gn_scan *s;
    const gn_sim_config *sim;
    double rate_hz;
    size_t run_first;
    int peak;
    double prev_det1;
} builder;

static int add_dir(builder *b, const gn_angles *a, gn_err *e)
{
    double ax[4];
    gn_geom_to_axes(a, b->prev_det1, ax);
    int code = gn_reach(&b->sim->model.reach, ax);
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
         !gn_box_free(&b->sim->model.reach, b->s->way[b->s->nway - 1], ax))) {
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

int ref_scan_build(gn_scan *s, const gn_scan_cfg *c, const gn_sim_config *sim, double theta_i,
                   double phi_i, int hemisphere, gn_err *e)
{
    memset(s, 0, sizeof *s);
    if (hemisphere != 'r' && hemisphere != 't')
        return gn_err_set(e, GN_EINVAL, "scan: hemisphere must be 'r' or 't'");
    if (!(c->track_step > 0) || !(c->along_step > 0) || !(c->rate_hz > 0) ||
        (c->peak && (!(c->peak_step > 0) || !(c->peak_radius > 0))))
        return gn_err_set(e, GN_EINVAL, "scan: steps, peak radius and rate must be > 0");
    if (!(theta_i >= 0 && theta_i <= 180))
        return gn_err_set(e, GN_ERANGE, "scan: theta_i %g outside 0-180", theta_i);
    /* Outputs on the incident side for 'r'; the front is θ ≤ 90. */
    int front_in = theta_i <= 90;
    int front_out = hemisphere == 'r' ? front_in : !front_in;
    builder b = {s, sim, c->rate_hz, 0, 0, 180.0};
    int rc = 0;
    for (double th = c->theta_first; th <= sim->model.reach.max_theta_o + 1e-9 && !rc;
         th += c->track_step) {
        int m = (int)ceil(360.0 * sin(th * DEG) / c->along_step);
        if (m < 1)
            m = 1;
        gn_angles a = {theta_i, phi_i, front_out ? th : 180.0 - th, 0};
        for (int j = 0; j < m && !rc; j++) {
            a.phi_o = 360.0 * j / m;
            rc = add_dir(&b, &a, e);
        }
        if (!rc)
            rc = close_run(&b, e);
    }
    if (rc || !c->peak)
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
    double v[3] = {p[1] * u[2] - p[2] * u[1], p[2] * u[0] - p[0] * u[2], p[0] * u[1] - p[1] * u[0]};
    b.peak = 1;
    double R = c->peak_radius, h = c->peak_step;
    int nrows = (int)floor(2 * R / h + 1e-9) + 1;
    for (int r = 0; r < nrows && !rc; r++) {
        double y = -R + r * h, half = sqrt(fmax(0, R * R - y * y));
        int npts = (int)floor(2 * half / h + 1e-9) + 1;
        for (int q = 0; q < npts && !rc; q++) {
            double x = -half + q * h;
            double tx = tan(x * DEG), ty = tan(y * DEG), d[3];
            for (int k = 0; k < 3; k++)
                d[k] = p[k] + tx * u[k] + ty * v[k];
            double dn = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
            for (int k = 0; k < 3; k++)
                d[k] /= dn;
            gn_angles a = {theta_i, phi_i, 0, 0};
            to_angles(d, &a.theta_o, &a.phi_o);
            if ((a.theta_o <= 90) != front_out) { /* patch crosses the horizon */
                rc = close_run(&b, e);
                continue;
            }
            rc = add_dir(&b, &a, e);
        }
        if (!rc)
            rc = close_run(&b, e);
    }
    return rc;
}

static const double *track_start(const gn_scan *s, const gn_scan_track *t)
{
    return s->way[t->first];
}

static const double *track_end(const gn_scan *s, const gn_scan_track *t)
{
    return s->way[t->first + t->n - 1];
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

int ref_scan_order(gn_scan *s, const gn_axis_model ax[GN_NAXES], const double start[GN_NAXES],
                   gn_err *e)
{
    size_t n = s->ntrack;
    if (n < 2)
        return 0;
    gn_scan_track *out = malloc(n * sizeof *out);
    char *used = calloc(n, 1);
    if (!out || !used) {
        free(out), free(used);
        return gn_err_set(e, GN_ENOMEM, "scan: out of memory ordering %zu tracks", n);
    }
    /* Greedy: always go to the nearest free track end (in move time). */
    const double *pos = start;
    for (size_t k = 0; k < n; k++) {
        size_t best = 0;
        int rev = 0;
        double bt = INFINITY;
        for (size_t j = 0; j < n; j++) {
            if (used[j])
                continue;
            double ts = gn_scan_move_time(ax, pos, track_start(s, &s->track[j]));
            double te = gn_scan_move_time(ax, pos, track_end(s, &s->track[j]));
            if (ts < bt)
                bt = ts, best = j, rev = 0;
            if (te < bt)
                bt = te, best = j, rev = 1;
        }
        used[best] = 1;
        if (rev)
            reverse_track(s, &s->track[best]);
        out[k] = s->track[best];
        pos = track_end(s, &out[k]);
    }
    /* 2-opt: reversing out[i..j] (and each track in it) changes only the two joining
     * moves, since the move-time metric is symmetric. */
    for (int pass = 0, improved = 1; improved && pass < 8; pass++) {
        improved = 0;
        for (size_t i = 0; i + 1 < n; i++) {
            const double *before = i ? track_end(s, &out[i - 1]) : start;
            for (size_t j = i + 1; j < n; j++) {
                const double *after = j + 1 < n ? track_start(s, &out[j + 1]) : NULL;
                double old_c = gn_scan_move_time(ax, before, track_start(s, &out[i])) +
                               (after ? gn_scan_move_time(ax, track_end(s, &out[j]), after) : 0);
                double new_c = gn_scan_move_time(ax, before, track_end(s, &out[j])) +
                               (after ? gn_scan_move_time(ax, track_start(s, &out[i]), after) : 0);
                if (new_c < old_c - 1e-9) {
                    for (size_t a = i, b2 = j; a < b2; a++, b2--) {
                        gn_scan_track t = out[a];
                        out[a] = out[b2];
                        out[b2] = t;
                    }
                    for (size_t a = i; a <= j; a++)
                        reverse_track(s, &out[a]);
                    improved = 1;
                    before = i ? track_end(s, &out[i - 1]) : start;
                }
            }
        }
    }
    memcpy(s->track, out, n * sizeof *out);
    free(out);
    free(used);
    return 0;
}
