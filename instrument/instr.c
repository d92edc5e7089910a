/* instr.c — the instrument: four axes, lamp, shutter, detector and an optional monitor
 * opened together, with the operations a sequencer composes (home, point-to-point move,
 * on-the-fly track with tagged readings, stop-and-go read, safe state). Backend-neutral:
 * it only speaks the device API, so the simulator and real drivers run the same code. */
#include "instrument.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static const gn_dev_config *find_cfg(const gn_dev_config *cfgs, size_t n, const char *name)
{
    for (size_t k = 0; k < n; k++)
        if (strcmp(cfgs[k].name, name) == 0)
            return &cfgs[k];
    return NULL;
}

static int open_one(gn_dev *d, const gn_registry *r, gn_dev_class cls, const gn_dev_config *cfgs,
                    size_t n, const char *name, gn_clock *clk, void *env, gn_err *e)
{
    const gn_dev_config *c = find_cfg(cfgs, n, name);
    if (!c)
        return gn_err_set(e, GN_ENOTFOUND, "instrument: no device '%s' configured", name);
    return gn_dev_open(d, r, cls, c, clk, env, e);
}

int gn_instr_open(gn_instr *in, const gn_registry *r, const gn_dev_config *cfgs, size_t n,
                  gn_clock *clk, void *env, gn_err *e)
{
    memset(in, 0, sizeof *in);
    in->clk = clk;
    in->poll = 0.01;
    in->standby = 0.3;
    in->move_timeout = 300;
    in->home_timeout = 900;
    int rc = 0;
    for (int k = 0; k < GN_NAXES && !rc; k++)
        rc = open_one(&in->axis[k], r, GN_DEV_AXIS, cfgs, n, gn_axis_names[k], clk, env, e);
    if (!rc)
        rc = open_one(&in->source, r, GN_DEV_SOURCE, cfgs, n, GN_INSTR_SOURCE, clk, env, e);
    if (!rc)
        rc = open_one(&in->shutter, r, GN_DEV_SHUTTER, cfgs, n, GN_INSTR_SHUTTER, clk, env, e);
    if (!rc)
        rc = open_one(&in->detector, r, GN_DEV_DETECTOR, cfgs, n, GN_INSTR_DETECTOR, clk, env,
                      e);
    if (!rc && find_cfg(cfgs, n, GN_INSTR_MONITOR)) {
        rc = open_one(&in->monitor, r, GN_DEV_MONITOR, cfgs, n, GN_INSTR_MONITOR, clk, env, e);
        in->has_monitor = !rc;
    }
    if (rc) {
        gn_instr_close(in);
        return rc;
    }
    for (int k = 0; k < GN_NAXES; k++) {
        gn_axis_status st;
        if ((rc = gn_axis_status_get(&in->axis[k], &st, e))) {
            gn_instr_close(in);
            return rc;
        }
        in->last[k] = st.position;
    }
    return 0;
}

void gn_instr_close(gn_instr *in)
{
    for (int k = 0; k < GN_NAXES; k++)
        gn_dev_close(&in->axis[k]);
    gn_dev_close(&in->source);
    gn_dev_close(&in->shutter);
    gn_dev_close(&in->detector);
    gn_dev_close(&in->monitor);
    in->has_monitor = 0;
}

static void stop_all(gn_instr *in)
{
    for (int j = 0; j < GN_NAXES; j++)
        gn_axis_stop(&in->axis[j], NULL);
}

/* Wait until no axis in mask is moving (and every one shows need_flags), at most
 * `timeout` seconds of the clock. Sleeps straight to the latest done_at when the drivers
 * know it (the simulator), else polls every in->poll seconds; with a cancel callback the
 * sleeps are cut into slices of at most 0.25 s so a request is seen at once. A FAULT or
 * limit flag, the deadline or a cancel stop all axes; each fails naming the axis. */
static int wait_axes_for(gn_instr *in, unsigned mask, unsigned need_flags, double timeout,
                         int cancellable, gn_err *e)
{
    double deadline = gn_clock_now(in->clk) + timeout;
    for (;;) {
        int moving = 0, which = -1;
        double until = -INFINITY;
        for (int k = 0; k < GN_NAXES; k++) {
            if (!(mask & (1u << k)))
                continue;
            gn_axis_status st;
            int rc = gn_axis_status_get(&in->axis[k], &st, e);
            if (rc)
                return rc;
            if (st.flags & (GN_AXIS_FAULT | GN_AXIS_LIMIT_LOW | GN_AXIS_LIMIT_HIGH)) {
                stop_all(in);
                return gn_err_set(e, GN_EIO, "device %s: %s at %.4f deg", in->axis[k].name,
                                  (st.flags & GN_AXIS_FAULT) ? "drive fault"
                                  : (st.flags & GN_AXIS_LIMIT_LOW) ? "low limit switch"
                                                                   : "high limit switch",
                                  st.position);
            }
            if ((st.flags & GN_AXIS_MOVING) || (st.flags & need_flags) != need_flags) {
                moving = 1;
                if (which < 0)
                    which = k;
                if (isfinite(st.done_at))
                    until = fmax(until, st.done_at);
            } else {
                in->last[k] = st.position;
            }
        }
        if (!moving)
            return 0;
        if (cancellable && in->cancel && in->cancel(in->cancel_ctx)) {
            stop_all(in);
            return gn_err_set(e, GN_ECANCELED, "device %s: move interrupted", in->axis[which].name);
        }
        double now = gn_clock_now(in->clk);
        if (now >= deadline) {
            stop_all(in);
            return gn_err_set(e, GN_EIO, "device %s: still moving %.0f s after the command "
                              "(deadline): all axes stopped", in->axis[which].name, timeout);
        }
        double t = isfinite(until) && until > now ? until : now + in->poll;
        if (cancellable && in->cancel)
            t = fmin(t, now + 0.25);
        gn_clock_sleep_until(in->clk, fmin(t, deadline));
    }
}

static int wait_axes(gn_instr *in, unsigned mask, unsigned need_flags, gn_err *e)
{
    return wait_axes_for(in, mask, need_flags, in->move_timeout, 1, e);
}

int gn_instr_home(gn_instr *in, gn_err *e)
{
    for (int k = 0; k < GN_NAXES; k++) {
        int rc = gn_axis_home(&in->axis[k], e);
        if (rc)
            return rc;
    }
    return wait_axes_for(in, 0xfu, GN_AXIS_HOMED, in->home_timeout, 1, e);
}

int gn_instr_move(gn_instr *in, const double target[4], gn_err *e)
{
    unsigned mask = 0;
    for (int k = 0; k < GN_NAXES; k++) {
        if (target[k] == in->last[k])
            continue;
        int rc = gn_axis_move(&in->axis[k], target[k], e);
        if (rc) {
            for (int j = 0; j < GN_NAXES; j++)
                gn_axis_stop(&in->axis[j], NULL);
            return rc;
        }
        in->travel[k] += fabs(target[k] - in->last[k]);
        mask |= 1u << k;
    }
    int rc = mask ? wait_axes(in, mask, 0, e) : 0;
    if (!rc)
        for (int k = 0; k < GN_NAXES; k++)
            in->last[k] = target[k];
    return rc;
}

/* Commanded position of axis k at time t on a profile way[0..n) starting at t0. */
static double profile_at(const double (*way)[4], size_t n, double t0, double dt, int k,
                         double t)
{
    double u = (t - t0) / dt;
    if (u <= 0)
        return way[0][k];
    size_t j = (size_t)u;
    if (j + 1 >= n)
        return way[n - 1][k];
    double f = u - (double)j;
    return way[j][k] + f * (way[j + 1][k] - way[j][k]);
}

int gn_instr_track(gn_instr *in, const double (*way)[4], size_t n, double dt, gn_reading_fn fn,
                   void *ctx, gn_err *e)
{
    if (n == 0)
        return 0;
    int rc = gn_instr_move(in, way[0], e);
    if (rc)
        return rc;
    if (n == 1) {
        gn_reading r;
        if ((rc = gn_instr_read(in, &r, e)))
            return rc;
        return fn(ctx, &r, 1, e);
    }
    double *p1 = malloc(n * sizeof *p1), *p2 = malloc(n * sizeof *p2);
    if (!p1 || !p2) {
        free(p1), free(p2);
        return gn_err_set(e, GN_ENOMEM, "instrument: track of %zu points: out of memory", n);
    }
    for (size_t j = 0; j < n; j++) {
        p1[j] = way[j][GN_AX_DET1];
        p2[j] = way[j][GN_AX_DET2];
        if (j) {
            in->travel[GN_AX_DET1] += fabs(p1[j] - p1[j - 1]);
            in->travel[GN_AX_DET2] += fabs(p2[j] - p2[j - 1]);
        }
    }
    double t0 = gn_clock_now(in->clk) + (in->track_lead > 0 ? in->track_lead : 0);
    if (in->track_lead > 0 && in->rate_hz > 0) {
        t0 = ceil(t0 * in->rate_hz) / in->rate_hz; /* a tick of the detector's grid */
    } else if (in->rate_hz > 0) { /* next tick of the detector's grid, never in the past */
        double k = ceil(t0 * in->rate_hz);
        while (k / in->rate_hz < t0)
            k += 1;
        gn_clock_sleep_until(in->clk, k / in->rate_hz);
        t0 = k / in->rate_hz;
    }
    double t_end = t0 + dt * (double)(n - 1);
    if (!(rc = gn_axis_move_profile(&in->axis[GN_AX_DET1], t0, dt, p1, n, e)))
        rc = gn_axis_move_profile(&in->axis[GN_AX_DET2], t0, dt, p2, n, e);
    free(p1);
    free(p2);
    if (!rc)
        rc = gn_detector_stream_start(&in->detector, e);
    if (rc) {
        gn_axis_stop(&in->axis[GN_AX_DET1], NULL);
        gn_axis_stop(&in->axis[GN_AX_DET2], NULL);
        return rc;
    }
    enum { BATCH = 256 };
    gn_reading buf[BATCH];
    double monitor = NAN;
    int done = 0;
    /* Run the stream up to t_end plus the tolerance of the filter below: the last grid tick
     * k / rate can round above t0 + dt·(n − 1), and stopping at t_end lost its reading. */
    double t_stop = t_end + 1e-9;
    while (!rc && !done) {
        double now = gn_clock_now(in->clk);
        if (now >= t_stop)
            done = 1;
        else
            gn_clock_sleep_until(in->clk, fmin(t_stop, now + 0.05));
        if (in->has_monitor && (rc = gn_monitor_read(&in->monitor, &monitor, e)))
            break;
        size_t got;
        do {
            if ((rc = gn_detector_stream_read(&in->detector, buf, BATCH, &got, e)))
                break;
            size_t keep = 0;
            for (size_t j = 0; j < got; j++) {
                if (buf[j].t < t0 - 1e-9 || buf[j].t > t_end + 1e-9)
                    continue;
                gn_reading r = buf[j];
                for (int k = 0; k < GN_NAXES; k++)
                    r.ax[k] = profile_at(way, n, t0, dt, k, r.t);
                r.monitor = monitor;
                buf[keep++] = r;
            }
            if (keep && (rc = fn(ctx, buf, keep, e)))
                break;
        } while (got == BATCH);
    }
    gn_err ign;
    gn_err_clear(&ign);
    int src = gn_detector_stream_stop(&in->detector, rc ? &ign : e);
    if (!rc)
        rc = src;
    if (rc)
        return rc;
    /* Let the contour finish (settle) before the next command. */
    rc = wait_axes(in, (1u << GN_AX_DET1) | (1u << GN_AX_DET2), 0, e);
    if (!rc) {
        in->last[GN_AX_DET1] = way[n - 1][GN_AX_DET1];
        in->last[GN_AX_DET2] = way[n - 1][GN_AX_DET2];
    }
    return rc;
}

int gn_instr_read(gn_instr *in, gn_reading *r, gn_err *e)
{
    int rc = gn_detector_read(&in->detector, r, e);
    if (rc)
        return rc;
    for (int k = 0; k < GN_NAXES; k++)
        r->ax[k] = in->last[k];
    r->monitor = NAN;
    if (in->has_monitor)
        rc = gn_monitor_read(&in->monitor, &r->monitor, e);
    return rc;
}

int gn_instr_safe(gn_instr *in, gn_err *e)
{
    int first = 0, rc;
    for (int k = 0; k < GN_NAXES; k++)
        if (in->axis[k].drv && (rc = gn_axis_stop(&in->axis[k], e)) && !first)
            first = rc;
    if (in->shutter.drv && (rc = gn_shutter_open(&in->shutter, 0, e)) && !first)
        first = rc;
    if (in->source.drv && (rc = gn_source_power(&in->source, in->standby, e)) && !first)
        first = rc;
    return first;
}

int gn_instr_halt(gn_instr *in, gn_err *e)
{
    int first = 0, rc;
    for (int k = 0; k < GN_NAXES; k++)
        if (in->axis[k].drv && (rc = gn_axis_stop(&in->axis[k], e)) && !first)
            first = rc;
    if (first)
        return first;
    return wait_axes_for(in, 0xfu, 0, in->move_timeout, 0, e);
}
