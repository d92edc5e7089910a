/* record.c — the recording wrapper (gn_record_wrap): a driver per device class whose ops
 * pass every call to the wrapped driver unchanged and then hand the exchange — clock time
 * of the call, device, op, request and response JSON (xjson.h), rc — to the caller's
 * gn_xrec_fn. The transcript a session stores and a replay (replay.c) plays back.
 *
 * close is not recorded: it returns nothing and a replay device has nothing to check on
 * it. Recording never changes what the driver does: a record that cannot be built (out
 * of memory) is dropped, and the callback's return value is ignored. */
#include "xjson.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct rec {
    gn_driver self; /* what d->drv points to: name "record(INNER)", our ops */
    char drv_name[64];
    const gn_driver *inner_drv;
    void *inner;
    gn_clock *clk;
    gn_xrec_fn fn;
    void *ctx;
    char name[48]; /* the device's name, for the records */
} rec;

#define OPS(r, TYPE) ((const TYPE *)(r)->inner_drv->ops)

/* The error text as a JSON string; a text that is not valid UTF-8 (a driver quoting a
 * garbled reply) gets its bytes ≥ 0x80 written as \xNN. */
static json_t *error_text(const char *msg)
{
    json_t *j = json_string(msg);
    if (j)
        return j;
    char buf[4 * GN_ERR_MSG_MAX + 1];
    size_t o = 0;
    for (const unsigned char *p = (const unsigned char *)msg; *p && o + 5 < sizeof buf; p++) {
        if (*p < 0x80)
            buf[o++] = (char)*p;
        else
            o += (size_t)snprintf(buf + o, sizeof buf - o, "\\x%02x", *p);
    }
    buf[o] = '\0';
    return json_string(buf);
}

/* Hand one exchange to the callback. req and resp are consumed (either may be NULL after
 * an allocation failure: then nothing is recorded). On rc != 0 the response is
 * {"error": msg} instead of resp. Copies the inner message into e. */
static void emit(rec *r, double t, const char *op, json_t *req, json_t *resp, int rc,
                 const gn_err *in, gn_err *e)
{
    if (rc) {
        const char *msg = in->msg[0] ? in->msg : gn_strerror(rc);
        gn_err_set(e, rc, "%s", msg);
        json_decref(resp);
        resp = gn_xj_obj1("error", error_text(msg));
    }
    char *rq = req ? gn_xj_dump(req) : NULL;
    char *rs = resp ? gn_xj_dump(resp) : NULL;
    if (rq && rs) {
        gn_xrec x = {t, r->name, op, rq, rs, rc, gn_clock_now(r->clk)};
        r->fn(r->ctx, &x);
    }
    free(rq);
    free(rs);
    json_decref(req);
    json_decref(resp);
}

/* The common shape of an op: time, inner call with a private error, record. */
#define BEGIN_CALL(dev)                                                                            \
    rec *r = (dev);                                                                                \
    double t_ = gn_clock_now(r->clk);                                                              \
    gn_err in_;                                                                                    \
    gn_err_clear(&in_)

#define EMPTY() json_object()

/* ---- axis ---- */

static int ax_home(void *dev, gn_err *e)
{
    BEGIN_CALL(dev);
    int rc = OPS(r, gn_axis_ops)->home(r->inner, &in_);
    emit(r, t_, "home", EMPTY(), EMPTY(), rc, &in_, e);
    return rc;
}

static int ax_move_abs(void *dev, double target, gn_err *e)
{
    BEGIN_CALL(dev);
    int rc = OPS(r, gn_axis_ops)->move_abs(r->inner, target, &in_);
    emit(r, t_, "move_abs", gn_xj_obj1("target", gn_xj_num(target)), EMPTY(), rc, &in_, e);
    return rc;
}

static int ax_set_limits(void *dev, double vmax, double amax, gn_err *e)
{
    BEGIN_CALL(dev);
    int rc = OPS(r, gn_axis_ops)->set_limits(r->inner, vmax, amax, &in_);
    emit(r, t_, "set_limits", gn_xj_req_limits(vmax, amax), EMPTY(), rc, &in_, e);
    return rc;
}

static int ax_status(void *dev, gn_axis_status *st, gn_err *e)
{
    BEGIN_CALL(dev);
    int rc = OPS(r, gn_axis_ops)->status(r->inner, st, &in_);
    emit(r, t_, "status", EMPTY(), rc ? NULL : gn_xj_axis_status(st), rc, &in_, e);
    return rc;
}

static int ax_stop(void *dev, gn_err *e)
{
    BEGIN_CALL(dev);
    int rc = OPS(r, gn_axis_ops)->stop(r->inner, &in_);
    emit(r, t_, "stop", EMPTY(), EMPTY(), rc, &in_, e);
    return rc;
}

static int ax_move_profile(void *dev, double t0, double dt, const double *pos, size_t n, gn_err *e)
{
    BEGIN_CALL(dev);
    int rc = OPS(r, gn_axis_ops)->move_profile(r->inner, t0, dt, pos, n, &in_);
    emit(r, t_, "move_profile", gn_xj_req_profile(t0, dt, pos, n), EMPTY(), rc, &in_, e);
    return rc;
}

static void ax_close(void *dev)
{
    rec *r = dev;
    OPS(r, gn_axis_ops)->close(r->inner);
    free(r);
}

static const gn_axis_ops axis_ops = {GN_DRV_API_VERSION, ax_home, ax_move_abs,     ax_set_limits,
                                     ax_status,          ax_stop, ax_move_profile, ax_close};
/* For a controller without contoured moves: move_profile stays absent. */
static const gn_axis_ops axis_ops_noprofile = {
    GN_DRV_API_VERSION, ax_home, ax_move_abs, ax_set_limits, ax_status, ax_stop, NULL, ax_close};

/* ---- source ---- */

static int src_set_on(void *dev, int on, gn_err *e)
{
    BEGIN_CALL(dev);
    int rc = OPS(r, gn_source_ops)->set_on(r->inner, on, &in_);
    emit(r, t_, "set_on", gn_xj_obj1("on", json_integer(on)), EMPTY(), rc, &in_, e);
    return rc;
}

static int src_set_power(void *dev, double p, gn_err *e)
{
    BEGIN_CALL(dev);
    int rc = OPS(r, gn_source_ops)->set_power(r->inner, p, &in_);
    emit(r, t_, "set_power", gn_xj_obj1("power", gn_xj_num(p)), EMPTY(), rc, &in_, e);
    return rc;
}

static int src_status(void *dev, gn_source_status *st, gn_err *e)
{
    BEGIN_CALL(dev);
    int rc = OPS(r, gn_source_ops)->status(r->inner, st, &in_);
    emit(r, t_, "status", EMPTY(), rc ? NULL : gn_xj_source_status(st), rc, &in_, e);
    return rc;
}

static void src_close(void *dev)
{
    rec *r = dev;
    OPS(r, gn_source_ops)->close(r->inner);
    free(r);
}

static const gn_source_ops source_ops = {GN_DRV_API_VERSION, src_set_on, src_set_power, src_status,
                                         src_close};

/* ---- shutter ---- */

static int sh_set_open(void *dev, int open, gn_err *e)
{
    BEGIN_CALL(dev);
    int rc = OPS(r, gn_shutter_ops)->set_open(r->inner, open, &in_);
    emit(r, t_, "set_open", gn_xj_obj1("open", json_integer(open)), EMPTY(), rc, &in_, e);
    return rc;
}

static int sh_state(void *dev, int *open, gn_err *e)
{
    BEGIN_CALL(dev);
    int rc = OPS(r, gn_shutter_ops)->state(r->inner, open, &in_);
    emit(r, t_, "state", EMPTY(), rc ? NULL : gn_xj_obj1("open", json_integer(*open)), rc, &in_, e);
    return rc;
}

static void sh_close(void *dev)
{
    rec *r = dev;
    OPS(r, gn_shutter_ops)->close(r->inner);
    free(r);
}

static const gn_shutter_ops shutter_ops = {GN_DRV_API_VERSION, sh_set_open, sh_state, sh_close};

/* ---- detector ---- */

static int det_configure(void *dev, const gn_detector_cfg *cfg, gn_err *e)
{
    BEGIN_CALL(dev);
    int rc = OPS(r, gn_detector_ops)->configure(r->inner, cfg, &in_);
    emit(r, t_, "configure", gn_xj_req_cfg(cfg), EMPTY(), rc, &in_, e);
    return rc;
}

static int det_read(void *dev, gn_reading *rd, gn_err *e)
{
    BEGIN_CALL(dev);
    int rc = OPS(r, gn_detector_ops)->read(r->inner, rd, &in_);
    emit(r, t_, "read", EMPTY(), rc ? NULL : gn_xj_reading(rd), rc, &in_, e);
    return rc;
}

static int det_stream_start(void *dev, gn_err *e)
{
    BEGIN_CALL(dev);
    int rc = OPS(r, gn_detector_ops)->stream_start(r->inner, &in_);
    emit(r, t_, "stream_start", EMPTY(), EMPTY(), rc, &in_, e);
    return rc;
}

static int det_stream_read(void *dev, gn_reading *buf, size_t cap, size_t *n, gn_err *e)
{
    BEGIN_CALL(dev);
    *n = 0;
    int rc = OPS(r, gn_detector_ops)->stream_read(r->inner, buf, cap, n, &in_);
    emit(r, t_, "stream_read", gn_xj_obj1("cap", json_integer((json_int_t)cap)),
         rc ? NULL : gn_xj_readings(buf, *n), rc, &in_, e);
    return rc;
}

static int det_stream_stop(void *dev, gn_err *e)
{
    BEGIN_CALL(dev);
    int rc = OPS(r, gn_detector_ops)->stream_stop(r->inner, &in_);
    emit(r, t_, "stream_stop", EMPTY(), EMPTY(), rc, &in_, e);
    return rc;
}

static void det_close(void *dev)
{
    rec *r = dev;
    OPS(r, gn_detector_ops)->close(r->inner);
    free(r);
}

static const gn_detector_ops detector_ops = {GN_DRV_API_VERSION, det_configure,   det_read,
                                             det_stream_start,   det_stream_read, det_stream_stop,
                                             det_close};

/* ---- monitor ---- */

static int mon_read(void *dev, double *v, gn_err *e)
{
    BEGIN_CALL(dev);
    int rc = OPS(r, gn_monitor_ops)->read(r->inner, v, &in_);
    emit(r, t_, "read", EMPTY(), rc ? NULL : gn_xj_obj1("value", gn_xj_num(*v)), rc, &in_, e);
    return rc;
}

static void mon_close(void *dev)
{
    rec *r = dev;
    OPS(r, gn_monitor_ops)->close(r->inner);
    free(r);
}

static const gn_monitor_ops monitor_ops = {GN_DRV_API_VERSION, mon_read, mon_close};

/* ---- wrapping ---- */

int gn_record_wrap(gn_dev *d, gn_clock *clk, gn_xrec_fn fn, void *ctx, gn_err *e)
{
    if (!d || !d->drv)
        return gn_err_set(e, GN_ESTATE, "record: device %s is not open", d ? d->name : "?");
    if (!clk || !fn)
        return gn_err_set(e, GN_EINVAL, "record: device %s: no clock or no callback", d->name);
    const void *ops = NULL;
    switch (d->drv->cls) {
    case GN_DEV_AXIS:
        ops = ((const gn_axis_ops *)d->drv->ops)->move_profile ? &axis_ops : &axis_ops_noprofile;
        break;
    case GN_DEV_SOURCE: ops = &source_ops; break;
    case GN_DEV_SHUTTER: ops = &shutter_ops; break;
    case GN_DEV_DETECTOR: ops = &detector_ops; break;
    case GN_DEV_MONITOR: ops = &monitor_ops; break;
    default:
        return gn_err_set(e, GN_EINVAL, "record: device %s: unknown class %d", d->name,
                          (int)d->drv->cls);
    }
    rec *r = calloc(1, sizeof *r);
    if (!r)
        return gn_err_set(e, GN_ENOMEM, "record: device %s: out of memory", d->name);
    snprintf(r->drv_name, sizeof r->drv_name, "record(%s)", d->drv->name);
    r->self.name = r->drv_name;
    r->self.cls = d->drv->cls;
    r->self.api_version = GN_DRV_API_VERSION;
    r->self.open = NULL; /* made only by gn_record_wrap, never from a registry */
    r->self.ops = ops;
    r->inner_drv = d->drv;
    r->inner = d->dev;
    r->clk = clk;
    r->fn = fn;
    r->ctx = ctx;
    snprintf(r->name, sizeof r->name, "%s", d->name);
    d->drv = &r->self;
    d->dev = r;
    return 0;
}
