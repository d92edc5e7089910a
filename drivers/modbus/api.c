/* api.c — the Modbus axis drivers "modbus-tcp" and "modbus-rtu": one motion controller
 * axis behind a register map (modbus_map.h), spoken to through libmodbus with the retry
 * policy of protocol.c. Positions are counts (counts_per_deg, default 100000: 10 µdeg);
 * soft limits are enforced here before any bus traffic; a status word with the fault bit
 * set is reported as GN_AXIS_FAULT and refuses the next move with the controller's fault
 * code until a homing run. Options: README.md in this folder. */
#include "families.h"
#include "modbus_int.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct mb_axis {
    gn_mbi_link link;
    gn_modbus_map map;
    gn_clock *clk;
    double cpd; /* counts per degree */
    double soft_lo, soft_hi;
    int faulted;         /* the last status had the fault bit */
    unsigned fault_code; /* and this code */
} mb_axis;

static const char *const common_opts[] = {"unit",    "timeout", "retries", "counts_per_deg",
                                          "soft_lo", "soft_hi", NULL};
static const char *const tcp_opts[] = {"host", "port", NULL};
static const char *const rtu_opts[] = {"device", "baud", "parity", "data_bits", "stop_bits", NULL};

static int in_list(const char *const *l, const char *k)
{
    for (; *l; l++)
        if (strcmp(*l, k) == 0)
            return 1;
    return 0;
}

static const char *where_of(const gn_dev_config *cfg)
{
    return cfg->where ? cfg->where : cfg->name;
}

/* Integer option in [lo, hi] with a default; errors name the section and key. */
static int opt_int(const gn_dev_config *cfg, const char *key, long dflt, long lo, long hi,
                   long *out, gn_err *e)
{
    double v = 0;
    int rc = gn_dev_opt_double(cfg, key, (double)dflt, &v, e);
    if (rc)
        return rc;
    if (v != floor(v) || v < lo || v > hi)
        return gn_err_set(e, GN_ERANGE, "%s: %s = %g: expected an integer in %ld..%ld",
                          where_of(cfg), key, v, lo, hi);
    *out = (long)v;
    return 0;
}

/* Degrees → int32 counts, or GN_ERANGE. */
static int to_counts(const mb_axis *d, double deg, const char *what, int32_t *out, gn_err *e)
{
    double c = nearbyint(deg * d->cpd);
    if (!(c >= INT32_MIN && c <= INT32_MAX))
        return gn_err_set(e, GN_ERANGE, "%s %g deg is %g counts: outside int32", what, deg, c);
    *out = (int32_t)c;
    return 0;
}

static int soft_check(const mb_axis *d, double p, const char *what, gn_err *e)
{
    if (!isfinite(p))
        return gn_err_set(e, GN_EINVAL, "%s is not a finite number", what);
    if (p > d->soft_hi)
        return gn_err_set(e, GN_ERANGE, "%s %g is beyond the soft limit soft_hi = %g", what, p,
                          d->soft_hi);
    if (p < d->soft_lo)
        return gn_err_set(e, GN_ERANGE, "%s %g is beyond the soft limit soft_lo = %g", what, p,
                          d->soft_lo);
    return 0;
}

static int command(mb_axis *d, int code, gn_err *e)
{
    uint16_t v = (uint16_t)code;
    return gn_mbi_write(&d->link, d->map.reg_command, 1, &v, e);
}

static int mb_home(void *dev, gn_err *e)
{
    mb_axis *d = dev;
    int rc = command(d, d->map.cmd_home, e);
    if (!rc)
        d->faulted = 0; /* homing clears a drive fault and the controller's fault latch */
    return rc;
}

static int fault_check(const mb_axis *d, gn_err *e)
{
    if (d->faulted)
        return gn_err_set(e, GN_ESTATE, "controller fault code %u: home the axis first",
                          d->fault_code);
    return 0;
}

static int mb_move(void *dev, double target, gn_err *e)
{
    mb_axis *d = dev;
    int32_t c = 0;
    int rc;
    if ((rc = soft_check(d, target, "target", e)) || (rc = fault_check(d, e)) ||
        (rc = to_counts(d, target, "target", &c, e)))
        return rc;
    uint16_t r[2];
    gn_mbi_put32(r, (uint32_t)c);
    if ((rc = gn_mbi_write(&d->link, d->map.reg_target, 2, r, e)))
        return rc;
    return command(d, d->map.cmd_move, e);
}

static int mb_set_limits(void *dev, double vmax, double amax, gn_err *e)
{
    mb_axis *d = dev;
    if (!(vmax > 0) || !(amax > 0) || !isfinite(vmax) || !isfinite(amax))
        return gn_err_set(e, GN_EINVAL, "limits vmax = %g, amax = %g: need positive numbers", vmax,
                          amax);
    int32_t cv = 0, ca = 0;
    int rc;
    if ((rc = to_counts(d, vmax, "vmax", &cv, e)) || (rc = to_counts(d, amax, "amax", &ca, e)))
        return rc;
    if (cv < 1 || ca < 1)
        return gn_err_set(e, GN_ERANGE, "limits vmax = %g, amax = %g: below one count", vmax, amax);
    uint16_t r[4];
    gn_mbi_put32(r, (uint32_t)cv);
    gn_mbi_put32(r + 2, (uint32_t)ca);
    if (d->map.reg_amax == d->map.reg_vmax + 2)
        return gn_mbi_write(&d->link, d->map.reg_vmax, 4, r, e);
    if ((rc = gn_mbi_write(&d->link, d->map.reg_vmax, 2, r, e)))
        return rc;
    return gn_mbi_write(&d->link, d->map.reg_amax, 2, r + 2, e);
}

/* Position, velocity, status and fault code: one read when they fit in 125 registers. */
static int mb_status(void *dev, gn_axis_status *st, gn_err *e)
{
    mb_axis *d = dev;
    const gn_modbus_map *m = &d->map;
    int at[4] = {m->reg_position, m->reg_velocity, m->reg_status, m->reg_fault};
    int w[4] = {2, 2, 1, 1};
    int lo = at[0], hi = at[0] + 1;
    for (int k = 0; k < 4; k++) {
        lo = at[k] < lo ? at[k] : lo;
        hi = at[k] + w[k] - 1 > hi ? at[k] + w[k] - 1 : hi;
    }
    uint16_t v[4][2];
    int rc;
    if (hi - lo + 1 <= MODBUS_MAX_READ_REGISTERS) {
        uint16_t buf[MODBUS_MAX_READ_REGISTERS];
        if ((rc = gn_mbi_read_inputs(&d->link, lo, hi - lo + 1, buf, e)))
            return rc;
        for (int k = 0; k < 4; k++)
            memcpy(v[k], buf + (at[k] - lo), (size_t)w[k] * sizeof(uint16_t));
    } else {
        for (int k = 0; k < 4; k++)
            if ((rc = gn_mbi_read_inputs(&d->link, at[k], w[k], v[k], e)))
                return rc;
    }
    int32_t pos = (int32_t)gn_mbi_get32(v[0]), vel = (int32_t)gn_mbi_get32(v[1]);
    unsigned sw = v[2][0];
    st->position = pos / d->cpd;
    st->velocity = vel / d->cpd;
    st->done_at = NAN; /* a real controller does not know it */
    unsigned f = 0;
    if (sw >> m->bit_moving & 1u)
        f |= GN_AXIS_MOVING;
    if (sw >> m->bit_homed & 1u)
        f |= GN_AXIS_HOMED;
    if (sw >> m->bit_limit_low & 1u)
        f |= GN_AXIS_LIMIT_LOW;
    if (sw >> m->bit_limit_high & 1u)
        f |= GN_AXIS_LIMIT_HIGH;
    if (sw >> m->bit_fault & 1u)
        f |= GN_AXIS_FAULT;
    st->flags = f;
    d->faulted = (f & GN_AXIS_FAULT) != 0;
    d->fault_code = v[3][0];
    return 0;
}

static int mb_stop(void *dev, gn_err *e)
{
    mb_axis *d = dev;
    return command(d, d->map.cmd_stop, e);
}

/* Points in chunks of ≤ 60 (120 registers) per write-multiple, then dt, n, the start delay
 * (t0 − now, measured last so the bus time before it does not shift the start) and the
 * command — delay and command in one write when they are adjacent. */
static int mb_profile(void *dev, double t0, double dt, const double *pos, size_t n, gn_err *e)
{
    mb_axis *d = dev;
    const gn_modbus_map *m = &d->map;
    int rc;
    if (!pos || n < 2)
        return gn_err_set(e, GN_EINVAL, "a profile needs at least 2 points (got %zu)", n);
    if (n > (size_t)m->profile_cap)
        return gn_err_set(e, GN_ERANGE,
                          "profile of %zu points exceeds the controller's buffer (profile_cap "
                          "= %d)",
                          n, m->profile_cap);
    if (!(dt > 0) || !isfinite(dt) || !isfinite(t0) || dt * 1e6 > UINT32_MAX || dt < 1e-6)
        return gn_err_set(e, GN_EINVAL, "bad timing t0 = %g, dt = %g", t0, dt);
    if ((rc = fault_check(d, e)))
        return rc;
    for (size_t k = 0; k < n; k++) {
        char what[48];
        snprintf(what, sizeof what, "profile point %zu", k);
        int32_t c = 0;
        if ((rc = soft_check(d, pos[k], what, e)) || (rc = to_counts(d, pos[k], what, &c, e)))
            return rc;
    }
    double now = gn_clock_now(d->clk);
    if (t0 < now - dt)
        return gn_err_set(e, GN_EINVAL, "profile start t0 = %.6f s is in the past (now %.6f s)", t0,
                          now);
    /* Whole counts can make a segment up to one count longer than commanded: at the
     * profile's peak speed (the instrument plans its fastest segment at the axis' vmax)
     * that would ask the controller for more than its limit. The segment time is
     * stretched just enough that no quantised segment is faster than the profile's own
     * peak, and rounded up to whole µs. */
    double peak = 0, need = dt;
    for (size_t k = 1; k < n; k++)
        peak = fmax(peak, fabs(pos[k] - pos[k - 1]) / dt);
    for (size_t k = 1; peak > 0 && k < n; k++) {
        int32_t a = 0, b = 0;
        to_counts(d, pos[k - 1], "point", &a, e);
        to_counts(d, pos[k], "point", &b, e);
        need = fmax(need, fabs((double)b - (double)a) / d->cpd / peak);
    }
    enum { CHUNK = 60 };
    for (size_t k = 0; k < n; k += CHUNK) {
        size_t len = n - k < CHUNK ? n - k : CHUNK;
        uint16_t r[2 * CHUNK];
        for (size_t j = 0; j < len; j++) {
            int32_t c = 0;
            to_counts(d, pos[k + j], "point", &c, e);
            gn_mbi_put32(r + 2 * j, (uint32_t)c);
        }
        if ((rc = gn_mbi_write(&d->link, m->reg_profile_base + 2 * (int)k, 2 * (int)len, r, e)))
            return rc;
    }
    uint16_t r[3];
    gn_mbi_put32(r, (uint32_t)ceil(need * 1e6 - 1e-6));
    if ((rc = gn_mbi_write(&d->link, m->reg_profile_dt, 2, r, e)))
        return rc;
    r[0] = (uint16_t)n;
    if ((rc = gn_mbi_write(&d->link, m->reg_profile_n, 1, r, e)))
        return rc;
    double delay = t0 - gn_clock_now(d->clk);
    if (delay < 0)
        delay = 0; /* late by less than one dt: start now */
    if (delay * 1e6 > UINT32_MAX)
        return gn_err_set(e, GN_ERANGE, "profile starts %g s from now: beyond the delay register",
                          delay);
    gn_mbi_put32(r, (uint32_t)llround(delay * 1e6));
    r[2] = (uint16_t)m->cmd_profile;
    if (m->reg_command == m->reg_profile_delay + 2)
        return gn_mbi_write(&d->link, m->reg_profile_delay, 3, r, e);
    if ((rc = gn_mbi_write(&d->link, m->reg_profile_delay, 2, r, e)))
        return rc;
    return command(d, m->cmd_profile, e);
}

static void mb_close(void *dev)
{
    mb_axis *d = dev;
    if (!d)
        return;
    if (d->link.ctx) {
        if (d->link.up)
            modbus_close(d->link.ctx);
        modbus_free(d->link.ctx);
    }
    free(d);
}

/* Every key of the section must be known to this driver (a typo is an error). */
static int opts_known(const gn_dev_config *cfg, int tcp, gn_err *e)
{
    for (size_t k = 0; k < cfg->nopts; k++) {
        const char *key = cfg->opts[k].key;
        if (in_list(common_opts, key) || in_list(tcp ? tcp_opts : rtu_opts, key) ||
            gn_modbus_map_is_key(key))
            continue;
        return gn_err_set(e, GN_EINVAL, "%s: unknown option '%s' for driver %s", where_of(cfg), key,
                          tcp ? "modbus-tcp" : "modbus-rtu");
    }
    return 0;
}

/* The context of the link from the transport options (not connected yet). */
static int new_ctx(mb_axis *d, const gn_dev_config *cfg, int tcp, gn_err *e)
{
    int rc;
    if (tcp) {
        const char *host = gn_dev_opt_get(cfg, "host");
        long port = 0;
        if (!host || !*host)
            return gn_err_set(e, GN_EINVAL, "%s: host: missing", where_of(cfg));
        if ((rc = opt_int(cfg, "port", 502, 1, 65535, &port, e)))
            return rc;
        char service[16];
        snprintf(service, sizeof service, "%ld", port);
        snprintf(d->link.peer, sizeof d->link.peer, "tcp %s:%ld", host, port);
        d->link.ctx = modbus_new_tcp_pi(host, service);
    } else {
        const char *dev = gn_dev_opt_get(cfg, "device");
        const char *par = gn_dev_opt_get(cfg, "parity");
        long baud = 0, bits = 0, stop = 0;
        if (!dev || !*dev)
            return gn_err_set(e, GN_EINVAL, "%s: device: missing (a serial port path)",
                              where_of(cfg));
        if (!par)
            par = "N";
        if (strcmp(par, "N") && strcmp(par, "E") && strcmp(par, "O"))
            return gn_err_set(e, GN_EINVAL, "%s: parity = '%s': expected N, E or O", where_of(cfg),
                              par);
        if ((rc = opt_int(cfg, "baud", 19200, 50, 4000000, &baud, e)) ||
            (rc = opt_int(cfg, "data_bits", 8, 5, 8, &bits, e)) ||
            (rc = opt_int(cfg, "stop_bits", 1, 1, 2, &stop, e)))
            return rc;
        snprintf(d->link.peer, sizeof d->link.peer, "rtu %s", dev);
        d->link.ctx = modbus_new_rtu(dev, (int)baud, par[0], (int)bits, (int)stop);
    }
    if (!d->link.ctx)
        return gn_err_set(e, GN_EIO, "%s: %s: %s", where_of(cfg), d->link.peer,
                          modbus_strerror(errno));
    return 0;
}

static int mb_open(const gn_dev_config *cfg, gn_clock *clk, int tcp, void **dev, gn_err *e)
{
    *dev = NULL;
    int rc = opts_known(cfg, tcp, e);
    if (rc)
        return rc;
    mb_axis *d = calloc(1, sizeof *d);
    if (!d)
        return gn_err_set(e, GN_ENOMEM, "out of memory");
    d->clk = clk;
    d->link.tcp = tcp;
    long unit = 0, retries = 0;
    double timeout = 0;
    gn_modbus_map_default(&d->map);
    if ((rc = opt_int(cfg, "unit", 1, tcp ? 0 : 1, tcp ? 255 : 247, &unit, e)) ||
        (rc = opt_int(cfg, "retries", 2, 0, 100, &retries, e)) ||
        (rc = gn_dev_opt_double(cfg, "timeout", 0.5, &timeout, e)) ||
        (rc = gn_dev_opt_double(cfg, "counts_per_deg", 100000, &d->cpd, e)) ||
        (rc = gn_dev_opt_double(cfg, "soft_lo", -INFINITY, &d->soft_lo, e)) ||
        (rc = gn_dev_opt_double(cfg, "soft_hi", INFINITY, &d->soft_hi, e)) ||
        (rc = gn_modbus_map_from_opts(&d->map, cfg, e)))
        goto fail;
    if (!(timeout > 0 && timeout <= 60)) {
        rc = gn_err_set(e, GN_ERANGE, "%s: timeout = %g: expected 0 < timeout <= 60 s",
                        where_of(cfg), timeout);
        goto fail;
    }
    if (!(d->cpd > 0)) {
        rc = gn_err_set(e, GN_ERANGE, "%s: counts_per_deg = %g: must be positive", where_of(cfg),
                        d->cpd);
        goto fail;
    }
    if (!(d->soft_lo < d->soft_hi)) {
        rc = gn_err_set(e, GN_ERANGE, "%s: soft_lo = %g is not below soft_hi = %g", where_of(cfg),
                        d->soft_lo, d->soft_hi);
        goto fail;
    }
    d->link.retries = (int)retries;
    if ((rc = new_ctx(d, cfg, tcp, e)))
        goto fail;
    if (modbus_set_slave(d->link.ctx, (int)unit) == -1) {
        rc = gn_err_set(e, GN_EINVAL, "%s: unit = %ld: %s", where_of(cfg), unit,
                        modbus_strerror(errno));
        goto fail;
    }
    gn_mbi_set_timeout(&d->link, timeout);
    if ((rc = gn_mbi_connect(&d->link, e)))
        goto fail;
    *dev = d;
    return 0;
fail:
    mb_close(d);
    return rc;
}

static int open_tcp(const gn_dev_config *cfg, gn_clock *clk, void *env, void **dev, gn_err *e)
{
    (void)env;
    return mb_open(cfg, clk, 1, dev, e);
}

static int open_rtu(const gn_dev_config *cfg, gn_clock *clk, void *env, void **dev, gn_err *e)
{
    (void)env;
    return mb_open(cfg, clk, 0, dev, e);
}

static const gn_axis_ops ops = {
    .api_version = GN_DRV_API_VERSION,
    .home = mb_home,
    .move_abs = mb_move,
    .set_limits = mb_set_limits,
    .status = mb_status,
    .stop = mb_stop,
    .move_profile = mb_profile,
    .close = mb_close,
};

const gn_driver gn_modbus_tcp_driver = {"modbus-tcp", GN_DEV_AXIS, GN_DRV_API_VERSION, open_tcp,
                                        &ops};
const gn_driver gn_modbus_rtu_driver = {"modbus-rtu", GN_DEV_AXIS, GN_DRV_API_VERSION, open_rtu,
                                        &ops};
