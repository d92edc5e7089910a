/* replay.c — the replay drivers: devices that answer from a recorded transcript instead
 * of hardware. The gn_replay holds the records in call order (every device interleaved);
 * each replay device takes the next unused record of its own name, in order. A call
 * matches when the op and the request (xjson.h shapes, compared as values: gn_xj_same)
 * equal the record's; it then returns the recorded rc and error text, or decodes the
 * recorded response into the op's outputs (bit for bit the recorded numbers).
 *
 * The first call that does not match, or finds no record left, is the divergence: it is
 * kept in words for gn_replay_divergence, and that call and every later one on any replay
 * device of the transcript fail GN_ESTATE "replay diverged: ...". A recorded response
 * that does not decode (bad JSON, a missing field) fails the call GN_EFORMAT naming the
 * record and is kept as the divergence too.
 *
 * Time: on a virtual clock, a matched call first jumps the clock to the record's time if
 * it is behind (sleep_until), so the clock advances as it did in the recorded session
 * — time a driver spent inside a call (a timeout, an integration) is restored at the
 * next replayed call of any device, not when the call returns. A wall clock is never
 * touched. One gn_replay serves one thread at a time (no lock). */
#include "xjson.h"

#include <stdarg.h>
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct rrec {
    double t, t_end;
    char *device, *op, *request, *response;
    int rc;
    int used;
} rrec;

struct gn_replay {
    rrec *v;
    size_t n, cap;
    size_t used;
    int diverged;
    int held; /* 1: the replayed core is still opening (calls before the run) */
    double time_tol; /* clock s a request's "t0" may differ by (wall-clock recordings) */
    char div[1024];
    /* The replayed sequencer's thread makes the calls while another (gonio replay's)
     * watches the divergence and holds or releases the replay: everything above is
     * guarded by mu. */
    pthread_mutex_t mu;
};

static void lock(const gn_replay *r)
{
    pthread_mutex_lock(&((gn_replay *)r)->mu);
}

static void unlock(const gn_replay *r)
{
    pthread_mutex_unlock(&((gn_replay *)r)->mu);
}

typedef struct rdev {
    gn_replay *rp;
    gn_clock *clk;
    char name[48];
    size_t next; /* no unused record of this device before index next */
} rdev;

int gn_replay_new(gn_replay **r, gn_err *e)
{
    *r = calloc(1, sizeof **r);
    if (!*r)
        return gn_err_set(e, GN_ENOMEM, "replay: out of memory");
    pthread_mutex_init(&(*r)->mu, NULL);
    return 0;
}

static char *dup_str(const char *s)
{
    size_t n = strlen(s) + 1;
    char *d = malloc(n);
    if (d)
        memcpy(d, s, n);
    return d;
}

/* 1 if text parses as a JSON object. */
static int is_object_text(const char *text)
{
    json_t *j = json_loads(text, JSON_REJECT_DUPLICATES, NULL);
    int ok = json_is_object(j);
    json_decref(j);
    return ok;
}

int gn_replay_add(gn_replay *r, const gn_xrec *x, gn_err *e)
{
    if (!x->device || !x->op || !x->request || !x->response)
        return gn_err_set(e, GN_EINVAL, "replay: record %zu: a field is missing", r->n);
    if (!is_object_text(x->request) || !is_object_text(x->response))
        return gn_err_set(e, GN_EFORMAT,
                          "replay: record %zu (device %s, op %s): %s is not a JSON object", r->n,
                          x->device, x->op, is_object_text(x->request) ? "response" : "request");
    if (r->n == r->cap) {
        size_t cap = r->cap ? 2 * r->cap : 64;
        rrec *v = realloc(r->v, cap * sizeof *v);
        if (!v)
            return gn_err_set(e, GN_ENOMEM, "replay: out of memory");
        r->v = v;
        r->cap = cap;
    }
    rrec *d = &r->v[r->n];
    memset(d, 0, sizeof *d);
    d->t = x->t;
    d->t_end = x->t_end;
    d->rc = x->rc;
    d->device = dup_str(x->device);
    d->op = dup_str(x->op);
    d->request = dup_str(x->request);
    d->response = dup_str(x->response);
    if (!d->device || !d->op || !d->request || !d->response) {
        free(d->device);
        free(d->op);
        free(d->request);
        free(d->response);
        return gn_err_set(e, GN_ENOMEM, "replay: out of memory");
    }
    r->n++;
    return 0;
}

void gn_replay_free(gn_replay *r)
{
    if (!r)
        return;
    for (size_t k = 0; k < r->n; k++) {
        free(r->v[k].device);
        free(r->v[k].op);
        free(r->v[k].request);
        free(r->v[k].response);
    }
    free(r->v);
    pthread_mutex_destroy(&r->mu);
    free(r);
}

int gn_replay_divergence(const gn_replay *r, char *buf, size_t n)
{
    lock(r);
    int d = r->diverged;
    if (n)
        snprintf(buf, n, "%s", d ? r->div : "");
    unlock(r);
    return d;
}

void gn_replay_time_tolerance(gn_replay *r, double s)
{
    lock(r);
    r->time_tol = s > 0 ? s : 0;
    unlock(r);
}

void gn_replay_hold(gn_replay *r, int hold)
{
    lock(r);
    r->held = hold != 0;
    unlock(r);
}

size_t gn_replay_left(const gn_replay *r)
{
    lock(r);
    size_t left = r->n - r->used;
    unlock(r);
    return left;
}

/* Keep the first divergence and fail the call with it. */
static int diverge(rdev *d, int code, gn_err *e, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));

static int diverge(rdev *d, int code, gn_err *e, const char *fmt, ...)
{
    gn_replay *rp = d->rp;
    if (!rp->diverged) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(rp->div, sizeof rp->div, fmt, ap);
        va_end(ap);
        rp->diverged = 1;
    }
    return gn_err_set(e, code, "replay diverged: %s", rp->div);
}

/* Requests are equal, number for number — except a start time "t0" (a track's contour),
 * which may differ by tol: a sequencer on a wall clock reads the time between calls. */
static int same_request(const json_t *rec, const json_t *got, double tol)
{
    if (gn_xj_same(rec, got))
        return 1;
    if (!(tol > 0) || !json_is_object(rec) || !json_is_object(got))
        return 0;
    const json_t *a = json_object_get(rec, "t0"), *b = json_object_get(got, "t0");
    if (!json_is_number(a) || !json_is_number(b) ||
        !(fabs(json_number_value(a) - json_number_value(b)) <= tol))
        return 0;
    json_t *ca = json_copy((json_t *)rec), *cb = json_copy((json_t *)got);
    int same = 0;
    if (ca && cb) {
        json_object_del(ca, "t0");
        json_object_del(cb, "t0");
        same = gn_xj_same(ca, cb);
    }
    json_decref(ca);
    json_decref(cb);
    return same;
}

/* Match one call: op and request against the device's next record. On a match the
 * record is consumed and returned in *out with its response parsed into *resp (the
 * caller releases it; NULL when the record's rc is non-zero, which has been returned
 * with its text already). Returns 0 (match, rc 0), the recorded rc (match, recorded
 * failure) or a divergence code. req is consumed. */
static int take(rdev *d, const char *op, json_t *req, json_t **resp, gn_err *e)
{
    gn_replay *rp = d->rp;
    *resp = NULL;
    if (!req)
        return gn_err_set(e, GN_ENOMEM, "replay: out of memory");
    char *got = gn_xj_dump(req);
    int rc = 0;
    lock(rp);
    if (rp->held) {
        /* Before the run: the calls a core makes while it opens (status for the axes'
         * positions, the safe state) are not in the run's transcript. A status gets the
         * device's first recorded status; everything else succeeds with {}. Nothing is
         * consumed or checked. */
        const char *text = "{}";
        if (strcmp(op, "status") == 0)
            for (size_t j = 0; j < rp->n; j++)
                if (!strcmp(rp->v[j].device, d->name) && !strcmp(rp->v[j].op, op) &&
                    !rp->v[j].rc) {
                    text = rp->v[j].response;
                    break;
                }
        *resp = json_loads(text, 0, NULL);
        if (!json_is_object(*resp)) {
            json_decref(*resp);
            *resp = json_object();
        }
        goto out;
    }
    if (rp->diverged) {
        rc = gn_err_set(e, GN_ESTATE, "replay diverged: %s", rp->div);
        goto out;
    }
    size_t k = d->next;
    while (k < rp->n && (rp->v[k].used || strcmp(rp->v[k].device, d->name) != 0))
        k++;
    d->next = k;
    if (k == rp->n) {
        rc = diverge(d, GN_ESTATE, e, "device %s: op %s %s: no record left for the device", d->name,
                     op, got ? got : "?");
        goto out;
    }
    rrec *x = &rp->v[k];
    json_t *rec_req = json_loads(x->request, 0, NULL);
    int same = strcmp(x->op, op) == 0 && same_request(rec_req, req, rp->time_tol);
    json_decref(rec_req);
    if (!same) {
        rc = diverge(d, GN_ESTATE, e,
                     "device %s: record %zu at t=%.17g: recorded op %s %s, got op %s %s", d->name,
                     k, x->t, x->op, x->request, op, got ? got : "?");
        goto out;
    }
    x->used = 1;
    rp->used++;
    d->next = k + 1;
    /* The call takes as long as it did: the clock goes to when it returned. */
    double t_back = x->t_end > x->t ? x->t_end : x->t;
    if (d->clk && gn_clock_is_virtual(d->clk) && gn_clock_now(d->clk) < t_back)
        gn_clock_sleep_until(d->clk, t_back);
    json_error_t jerr;
    json_t *rs = json_loads(x->response, JSON_REJECT_DUPLICATES, &jerr);
    if (!json_is_object(rs)) {
        json_decref(rs);
        rc = diverge(d, GN_EFORMAT, e,
                     "device %s: op %s: record %zu at t=%.17g: response is not a JSON object",
                     d->name, op, k, x->t);
        goto out;
    }
    if (x->rc) {
        const json_t *m = json_object_get(rs, "error");
        rc = gn_err_set(e, x->rc, "%s",
                        json_is_string(m) ? json_string_value(m) : gn_strerror(x->rc));
        json_decref(rs);
        goto out;
    }
    *resp = rs;
out:
    unlock(rp);
    free(got);
    json_decref(req);
    return rc;
}

/* A decoding failure of a matched record's response. */
static int bad_response(rdev *d, const char *op, const gn_err *in, gn_err *e)
{
    gn_replay *rp = d->rp;
    size_t k = d->next - 1;
    lock(rp);
    int rc = diverge(d, GN_EFORMAT, e, "device %s: op %s: record %zu at t=%.17g: response %s",
                     d->name, op, k, rp->v[k].t, in->msg);
    unlock(rp);
    return rc;
}

/* Ops whose response is {} (nothing to decode). */
static int plain(void *dev, const char *op, json_t *req, gn_err *e)
{
    json_t *resp;
    int rc = take(dev, op, req, &resp, e);
    json_decref(resp);
    return rc;
}

#define EMPTY() json_object()

/* ---- axis ---- */

static int ax_home(void *dev, gn_err *e)
{
    return plain(dev, "home", EMPTY(), e);
}

static int ax_move_abs(void *dev, double target, gn_err *e)
{
    return plain(dev, "move_abs", gn_xj_obj1("target", gn_xj_num(target)), e);
}

static int ax_set_limits(void *dev, double vmax, double amax, gn_err *e)
{
    return plain(dev, "set_limits", gn_xj_req_limits(vmax, amax), e);
}

static int ax_status(void *dev, gn_axis_status *st, gn_err *e)
{
    json_t *resp;
    int rc = take(dev, "status", EMPTY(), &resp, e);
    if (rc)
        return rc;
    gn_err in;
    gn_err_clear(&in);
    if ((rc = gn_xj_get_axis_status(resp, st, &in)))
        rc = bad_response(dev, "status", &in, e);
    json_decref(resp);
    return rc;
}

static int ax_stop(void *dev, gn_err *e)
{
    return plain(dev, "stop", EMPTY(), e);
}

static int ax_move_profile(void *dev, double t0, double dt, const double *pos, size_t n, gn_err *e)
{
    return plain(dev, "move_profile", gn_xj_req_profile(t0, dt, pos, n), e);
}

static void rdev_close(void *dev)
{
    free(dev);
}

static const gn_axis_ops axis_ops = {GN_DRV_API_VERSION, ax_home, ax_move_abs,     ax_set_limits,
                                     ax_status,          ax_stop, ax_move_profile, rdev_close};

/* ---- source ---- */

static int src_set_on(void *dev, int on, gn_err *e)
{
    return plain(dev, "set_on", gn_xj_obj1("on", json_integer(on)), e);
}

static int src_set_power(void *dev, double p, gn_err *e)
{
    return plain(dev, "set_power", gn_xj_obj1("power", gn_xj_num(p)), e);
}

static int src_status(void *dev, gn_source_status *st, gn_err *e)
{
    json_t *resp;
    int rc = take(dev, "status", EMPTY(), &resp, e);
    if (rc)
        return rc;
    gn_err in;
    gn_err_clear(&in);
    if ((rc = gn_xj_get_source_status(resp, st, &in)))
        rc = bad_response(dev, "status", &in, e);
    json_decref(resp);
    return rc;
}

static const gn_source_ops source_ops = {GN_DRV_API_VERSION, src_set_on, src_set_power, src_status,
                                         rdev_close};

/* ---- shutter ---- */

static int sh_set_open(void *dev, int open, gn_err *e)
{
    return plain(dev, "set_open", gn_xj_obj1("open", json_integer(open)), e);
}

static int sh_state(void *dev, int *open, gn_err *e)
{
    json_t *resp;
    int rc = take(dev, "state", EMPTY(), &resp, e);
    if (rc)
        return rc;
    gn_err in;
    gn_err_clear(&in);
    long long v = 0;
    if ((rc = gn_xj_get_int(resp, "open", &v, &in)))
        rc = bad_response(dev, "state", &in, e);
    else
        *open = v != 0;
    json_decref(resp);
    return rc;
}

static const gn_shutter_ops shutter_ops = {GN_DRV_API_VERSION, sh_set_open, sh_state, rdev_close};

/* ---- detector ---- */

static int det_configure(void *dev, const gn_detector_cfg *cfg, gn_err *e)
{
    return plain(dev, "configure", gn_xj_req_cfg(cfg), e);
}

static int det_read(void *dev, gn_reading *r, gn_err *e)
{
    json_t *resp;
    int rc = take(dev, "read", EMPTY(), &resp, e);
    if (rc)
        return rc;
    gn_err in;
    gn_err_clear(&in);
    if ((rc = gn_xj_get_reading(resp, r, &in)))
        rc = bad_response(dev, "read", &in, e);
    json_decref(resp);
    return rc;
}

static int det_stream_start(void *dev, gn_err *e)
{
    return plain(dev, "stream_start", EMPTY(), e);
}

static int det_stream_read(void *dev, gn_reading *buf, size_t cap, size_t *n, gn_err *e)
{
    *n = 0;
    json_t *resp;
    int rc = take(dev, "stream_read", gn_xj_obj1("cap", json_integer((json_int_t)cap)), &resp, e);
    if (rc)
        return rc;
    gn_err in;
    gn_err_clear(&in);
    if ((rc = gn_xj_get_readings(resp, buf, cap, n, &in))) {
        *n = 0;
        rc = bad_response(dev, "stream_read", &in, e);
    }
    json_decref(resp);
    return rc;
}

static int det_stream_stop(void *dev, gn_err *e)
{
    return plain(dev, "stream_stop", EMPTY(), e);
}

static const gn_detector_ops detector_ops = {GN_DRV_API_VERSION, det_configure,   det_read,
                                             det_stream_start,   det_stream_read, det_stream_stop,
                                             rdev_close};

/* ---- monitor ---- */

static int mon_read(void *dev, double *v, gn_err *e)
{
    json_t *resp;
    int rc = take(dev, "read", EMPTY(), &resp, e);
    if (rc)
        return rc;
    gn_err in;
    gn_err_clear(&in);
    if ((rc = gn_xj_get_real(resp, "value", v, &in)))
        rc = bad_response(dev, "read", &in, e);
    json_decref(resp);
    return rc;
}

static const gn_monitor_ops monitor_ops = {GN_DRV_API_VERSION, mon_read, rdev_close};

/* ---- the drivers ---- */

static int rdev_open(const gn_dev_config *cfg, gn_clock *clk, void *env, void **dev, gn_err *e)
{
    if (!env)
        return gn_err_set(e, GN_EINVAL, "replay driver needs the gn_replay as env");
    rdev *d = calloc(1, sizeof *d);
    if (!d)
        return gn_err_set(e, GN_ENOMEM, "out of memory");
    d->rp = env;
    d->clk = clk;
    snprintf(d->name, sizeof d->name, "%s", cfg->name);
    *dev = d;
    return 0;
}

static const gn_driver drv_axis = {"replay-axis", GN_DEV_AXIS, GN_DRV_API_VERSION, rdev_open,
                                   &axis_ops};
static const gn_driver drv_source = {"replay-source", GN_DEV_SOURCE, GN_DRV_API_VERSION, rdev_open,
                                     &source_ops};
static const gn_driver drv_shutter = {"replay-shutter", GN_DEV_SHUTTER, GN_DRV_API_VERSION,
                                      rdev_open, &shutter_ops};
static const gn_driver drv_detector = {"replay-detector", GN_DEV_DETECTOR, GN_DRV_API_VERSION,
                                       rdev_open, &detector_ops};
static const gn_driver drv_monitor = {"replay-monitor", GN_DEV_MONITOR, GN_DRV_API_VERSION,
                                      rdev_open, &monitor_ops};

static const gn_driver *const table[] = {&drv_axis, &drv_source, &drv_shutter, &drv_detector,
                                         &drv_monitor};
static const gn_registry reg = {table, sizeof table / sizeof table[0]};

const gn_registry *gn_replay_registry(void)
{
    return &reg;
}
