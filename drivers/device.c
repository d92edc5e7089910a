/* device.c — opening devices through a registry, option lookup, and the class wrappers
 * that give every driver error the same shape: "device NAME (DRIVER): OP: message". */
#include "drivers.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *const class_names[GN_DEV_NCLASSES] = {"axis", "source", "shutter",
                                                         "detector", "monitor"};

const gn_driver *gn_registry_find(const gn_registry *r, const char *name, gn_dev_class cls)
{
    for (size_t k = 0; k < r->n; k++)
        if (strcmp(r->drivers[k]->name, name) == 0 && r->drivers[k]->cls == cls)
            return r->drivers[k];
    return NULL;
}

/* Any driver of that name, whatever its class (for the "makes a X, not a Y" message). */
static const gn_driver *find_any(const gn_registry *r, const char *name)
{
    for (size_t k = 0; k < r->n; k++)
        if (strcmp(r->drivers[k]->name, name) == 0)
            return r->drivers[k];
    return NULL;
}

int gn_registry_join(gn_registry *out, const gn_driver **storage, size_t cap,
                     const gn_registry *a, const gn_registry *b, gn_err *e)
{
    size_t n = (a ? a->n : 0) + (b ? b->n : 0);
    if (n > cap)
        return gn_err_set(e, GN_ERANGE, "registry: %zu drivers, room for %zu", n, cap);
    size_t k = 0;
    for (size_t j = 0; a && j < a->n; j++)
        storage[k++] = a->drivers[j];
    for (size_t j = 0; b && j < b->n; j++)
        storage[k++] = b->drivers[j];
    out->drivers = storage;
    out->n = k;
    return 0;
}

int gn_dev_open(gn_dev *d, const gn_registry *r, gn_dev_class want, const gn_dev_config *cfg,
                gn_clock *clk, void *env, gn_err *e)
{
    memset(d, 0, sizeof *d);
    const char *where = cfg->where ? cfg->where : cfg->name;
    const gn_driver *drv = cfg->driver ? gn_registry_find(r, cfg->driver, want) : NULL;
    if (!drv && cfg->driver)
        drv = find_any(r, cfg->driver);
    if (!drv)
        return gn_err_set(e, GN_ENOTFOUND, "%s: device %s: unknown driver '%s'", where,
                          cfg->name, cfg->driver ? cfg->driver : "(none)");
    if (drv->cls != want)
        return gn_err_set(e, GN_EINVAL, "%s: device %s: driver '%s' makes %s %s, not %s %s",
                          where, cfg->name, drv->name, drv->cls == GN_DEV_AXIS ? "an" : "a",
                          class_names[drv->cls], want == GN_DEV_AXIS ? "an" : "a",
                          class_names[want]);
    if (drv->api_version != GN_DRV_API_VERSION ||
        *(const int *)drv->ops != GN_DRV_API_VERSION)
        return gn_err_set(e, GN_EINVAL, "%s: device %s: driver '%s' speaks API %d, need %d",
                          where, cfg->name, drv->name, drv->api_version, GN_DRV_API_VERSION);
    snprintf(d->name, sizeof d->name, "%s", cfg->name);
    gn_err in;
    gn_err_clear(&in);
    int rc = drv->open(cfg, clk, env, &d->dev, &in);
    if (rc)
        return gn_err_set(e, rc, "device %s (%s): open: %s", cfg->name, drv->name, in.msg);
    d->drv = drv;
    return 0;
}

void gn_dev_close(gn_dev *d)
{
    if (!d || !d->drv)
        return;
    /* Every ops table starts with api_version and ends with close; find close per class. */
    switch (d->drv->cls) {
    case GN_DEV_AXIS: ((const gn_axis_ops *)d->drv->ops)->close(d->dev); break;
    case GN_DEV_SOURCE: ((const gn_source_ops *)d->drv->ops)->close(d->dev); break;
    case GN_DEV_SHUTTER: ((const gn_shutter_ops *)d->drv->ops)->close(d->dev); break;
    case GN_DEV_DETECTOR: ((const gn_detector_ops *)d->drv->ops)->close(d->dev); break;
    case GN_DEV_MONITOR: ((const gn_monitor_ops *)d->drv->ops)->close(d->dev); break;
    default: break;
    }
    d->drv = NULL;
    d->dev = NULL;
}

const char *gn_dev_opt_get(const gn_dev_config *cfg, const char *key)
{
    for (size_t k = 0; k < cfg->nopts; k++)
        if (strcmp(cfg->opts[k].key, key) == 0)
            return cfg->opts[k].value;
    return NULL;
}

int gn_dev_opt_double(const gn_dev_config *cfg, const char *key, double dflt, double *out,
                      gn_err *e)
{
    const char *v = gn_dev_opt_get(cfg, key);
    if (!v) {
        *out = dflt;
        return 0;
    }
    char *end;
    double x = strtod(v, &end);
    while (*end == ' ' || *end == '\t')
        end++;
    if (end == v || *end || !isfinite(x))
        return gn_err_set(e, GN_EINVAL, "%s: %s = '%s': expected a number",
                          cfg->where ? cfg->where : cfg->name, key, v);
    *out = x;
    return 0;
}

/* A failed op: "device NAME (DRIVER): OP: message", and the device named in e. */
static int dev_fail(const gn_dev *d, gn_err *e, int rc, const char *op, const gn_err *in)
{
    if (e && !e->code)
        snprintf(e->device, sizeof e->device, "%s", d->name);
    return gn_err_set(e, rc, "device %s (%s): %s: %s", d->name, d->drv->name, op,
                      in->msg[0] ? in->msg : gn_strerror(rc));
}

/* Run one op of class TYPE with a private error context, then report it with the
 * device's name, driver and the operation. An absent optional op is GN_ESTATE. */
#define DEV_CALL(d, TYPE, OP, ...)                                                          \
    do {                                                                                    \
        if (!(d)->drv)                                                                      \
            return gn_err_set(e, GN_ESTATE, "device %s: %s: not open", (d)->name, #OP);     \
        const TYPE *ops_ = (d)->drv->ops;                                                   \
        if (!ops_->OP)                                                                      \
            return gn_err_set(e, GN_ESTATE, "device %s (%s): %s: not supported", (d)->name, \
                              (d)->drv->name, #OP);                                         \
        gn_err in_;                                                                         \
        gn_err_clear(&in_);                                                                 \
        int rc_ = ops_->OP((d)->dev, __VA_ARGS__, &in_);                                    \
        if (rc_)                                                                            \
            return dev_fail(d, e, rc_, #OP, &in_);                                          \
        return 0;                                                                           \
    } while (0)

/* The same for ops that take no argument besides the device. */
#define DEV_CALL0(d, TYPE, OP)                                                              \
    do {                                                                                    \
        if (!(d)->drv)                                                                      \
            return gn_err_set(e, GN_ESTATE, "device %s: %s: not open", (d)->name, #OP);     \
        const TYPE *ops_ = (d)->drv->ops;                                                   \
        gn_err in_;                                                                         \
        gn_err_clear(&in_);                                                                 \
        int rc_ = ops_->OP((d)->dev, &in_);                                                 \
        if (rc_)                                                                            \
            return dev_fail(d, e, rc_, #OP, &in_);                                          \
        return 0;                                                                           \
    } while (0)

int gn_axis_home(gn_dev *d, gn_err *e) { DEV_CALL0(d, gn_axis_ops, home); }
int gn_axis_move(gn_dev *d, double target, gn_err *e) { DEV_CALL(d, gn_axis_ops, move_abs, target); }
int gn_axis_set_limits(gn_dev *d, double vmax, double amax, gn_err *e)
{
    DEV_CALL(d, gn_axis_ops, set_limits, vmax, amax);
}
int gn_axis_status_get(gn_dev *d, gn_axis_status *st, gn_err *e)
{
    DEV_CALL(d, gn_axis_ops, status, st);
}
int gn_axis_stop(gn_dev *d, gn_err *e) { DEV_CALL0(d, gn_axis_ops, stop); }
int gn_axis_move_profile(gn_dev *d, double t0, double dt, const double *pos, size_t n,
                         gn_err *e)
{
    DEV_CALL(d, gn_axis_ops, move_profile, t0, dt, pos, n);
}
int gn_source_on(gn_dev *d, int on, gn_err *e) { DEV_CALL(d, gn_source_ops, set_on, on); }
int gn_source_power(gn_dev *d, double p, gn_err *e) { DEV_CALL(d, gn_source_ops, set_power, p); }
int gn_source_status_get(gn_dev *d, gn_source_status *st, gn_err *e)
{
    DEV_CALL(d, gn_source_ops, status, st);
}
int gn_shutter_open(gn_dev *d, int open, gn_err *e) { DEV_CALL(d, gn_shutter_ops, set_open, open); }
int gn_shutter_state(gn_dev *d, int *open, gn_err *e) { DEV_CALL(d, gn_shutter_ops, state, open); }
int gn_detector_configure(gn_dev *d, const gn_detector_cfg *cfg, gn_err *e)
{
    DEV_CALL(d, gn_detector_ops, configure, cfg);
}
int gn_detector_read(gn_dev *d, gn_reading *r, gn_err *e) { DEV_CALL(d, gn_detector_ops, read, r); }
int gn_detector_stream_start(gn_dev *d, gn_err *e) { DEV_CALL0(d, gn_detector_ops, stream_start); }
int gn_detector_stream_read(gn_dev *d, gn_reading *buf, size_t cap, size_t *n, gn_err *e)
{
    DEV_CALL(d, gn_detector_ops, stream_read, buf, cap, n);
}
int gn_detector_stream_stop(gn_dev *d, gn_err *e) { DEV_CALL0(d, gn_detector_ops, stream_stop); }
int gn_monitor_read(gn_dev *d, double *v, gn_err *e) { DEV_CALL(d, gn_monitor_ops, read, v); }
