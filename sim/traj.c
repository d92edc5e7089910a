/* traj.c — an axis motion as piecewise-quadratic position in time: trapezoidal and
 * triangular point-to-point profiles, deceleration to a stop, linear PVT contours; exact
 * position and velocity at any time, the first crossing of a limit, and early ends
 * (limit switch, stall). No time stepping anywhere. */
#include "sim_int.h"

#include <math.h>
#include <stdlib.h>

void gn_simi_traj_free(gn_simi_traj *tr)
{
    free(tr->s);
    tr->s = NULL;
    tr->n = tr->cap = 0;
}

void gn_simi_traj_rest(gn_simi_traj *tr, double t, double p)
{
    tr->n = 0;
    tr->t_start = tr->t_end = t;
    tr->p_end = p;
}

static int reserve(gn_simi_traj *tr, size_t n)
{
    if (n <= tr->cap)
        return 0;
    gn_simi_seg *s = realloc(tr->s, n * sizeof *s);
    if (!s)
        return GN_ENOMEM;
    tr->s = s;
    tr->cap = n;
    return 0;
}

static void push(gn_simi_traj *tr, double t, double p, double v, double a)
{
    tr->s[tr->n++] = (gn_simi_seg){t, p, v, a};
}

int gn_simi_traj_trapezoid(gn_simi_traj *tr, double t0, double p0, double p1, double vmax,
                           double amax)
{
    if (reserve(tr, 3))
        return GN_ENOMEM;
    gn_simi_traj_rest(tr, t0, p1);
    double d = fabs(p1 - p0), s = p1 >= p0 ? 1.0 : -1.0;
    if (d == 0)
        return 0;
    double ta, tc, vp;
    if (d >= vmax * vmax / amax) { /* trapezoid: accelerate, cruise at vmax, decelerate */
        ta = vmax / amax;
        tc = (d - vmax * vmax / amax) / vmax;
        vp = vmax;
    } else { /* triangle: vmax is never reached */
        ta = sqrt(d / amax);
        tc = 0;
        vp = amax * ta;
    }
    double da = 0.5 * amax * ta * ta;
    push(tr, t0, p0, 0, s * amax);
    if (tc > 0)
        push(tr, t0 + ta, p0 + s * da, s * vp, 0);
    push(tr, t0 + ta + tc, p1 - s * da, s * vp, -s * amax);
    tr->t_end = t0 + 2 * ta + tc;
    return 0;
}

int gn_simi_traj_decel(gn_simi_traj *tr, double t0, double p0, double v0, double amax)
{
    if (reserve(tr, 1))
        return GN_ENOMEM;
    gn_simi_traj_rest(tr, t0, p0);
    if (v0 == 0)
        return 0;
    double tau = fabs(v0) / amax;
    push(tr, t0, p0, v0, v0 > 0 ? -amax : amax);
    tr->t_end = t0 + tau;
    tr->p_end = p0 + 0.5 * v0 * tau;
    return 0;
}

int gn_simi_traj_pvt(gn_simi_traj *tr, double from, double t0, double dt, const double *pos,
                     size_t n)
{
    if (reserve(tr, n + 1))
        return GN_ENOMEM;
    gn_simi_traj_rest(tr, from, pos[n - 1]);
    if (t0 > from)
        push(tr, from, pos[0], 0, 0);
    for (size_t k = 0; k + 1 < n; k++)
        push(tr, t0 + (double)k * dt, pos[k], (pos[k + 1] - pos[k]) / dt, 0);
    tr->t_end = t0 + (double)(n - 1) * dt;
    return 0;
}

/* Index of the segment active at t (t inside [s[0].t, t_end)). */
static size_t seg_at(const gn_simi_traj *tr, double t)
{
    size_t lo = 0, hi = tr->n - 1;
    while (lo < hi) {
        size_t mid = (lo + hi + 1) / 2;
        if (tr->s[mid].t <= t)
            lo = mid;
        else
            hi = mid - 1;
    }
    return lo;
}

double gn_simi_traj_pos(const gn_simi_traj *tr, double t)
{
    if (tr->n == 0 || t >= tr->t_end)
        return tr->p_end;
    if (t <= tr->s[0].t)
        return tr->s[0].p;
    const gn_simi_seg *g = &tr->s[seg_at(tr, t)];
    double tau = t - g->t;
    return g->p + g->v * tau + 0.5 * g->a * tau * tau;
}

double gn_simi_traj_vel(const gn_simi_traj *tr, double t)
{
    if (tr->n == 0 || t >= tr->t_end || t < tr->s[0].t)
        return 0;
    const gn_simi_seg *g = &tr->s[seg_at(tr, t)];
    return g->v + g->a * (t - g->t);
}

/* Smallest τ in [ta, tb] where p + vτ + aτ²/2 = level while moving outward (dir = +1:
 * upward through level, −1: downward); -1 if none. */
static double seg_root(const gn_simi_seg *g, double ta, double tb, double level, int dir)
{
    double c = g->p - level, r[2];
    int nr = 0;
    if (g->a == 0) {
        if (g->v != 0)
            r[nr++] = -c / g->v;
    } else {
        double disc = g->v * g->v - 2 * g->a * c;
        if (disc < 0)
            return -1;
        double q = sqrt(disc);
        double r1 = (-g->v - q) / g->a, r2 = (-g->v + q) / g->a;
        r[nr++] = fmin(r1, r2);
        r[nr++] = fmax(r1, r2);
    }
    for (int k = 0; k < nr; k++) {
        double vel = g->v + g->a * r[k];
        if (r[k] >= ta && r[k] <= tb && dir * vel > 1e-9)
            return r[k];
    }
    return -1;
}

int gn_simi_traj_cross(const gn_simi_traj *tr, double t_from, double lo, double hi, double *t_hit,
                       double *p_hit)
{
    for (size_t k = 0; k < tr->n; k++) {
        const gn_simi_seg *g = &tr->s[k];
        double end = k + 1 < tr->n ? tr->s[k + 1].t : tr->t_end;
        if (end <= t_from)
            continue;
        double ta = fmax(0, t_from - g->t), tb = end - g->t;
        double up = seg_root(g, ta, tb, hi, +1), dn = seg_root(g, ta, tb, lo, -1);
        if (up < 0 && dn < 0)
            continue;
        int use_up = up >= 0 && (dn < 0 || up <= dn);
        *t_hit = g->t + (use_up ? up : dn);
        *p_hit = use_up ? hi : lo;
        return 1;
    }
    return 0;
}

void gn_simi_traj_cut(gn_simi_traj *tr, double t, double p)
{
    if (t < tr->t_end) {
        tr->t_end = t;
        tr->p_end = p;
    }
}
