/* config.c — goniod.ini (inih): [goniod] socket, database, tcp_port, clock, speed,
 * commit_interval, suspend_retry_s, max_retries; [instrument] backend (sim) and config
 * (the simulator's INI); [device.NAME] driver = ... for each of the eight devices. Unknown
 * sections and keys and bad values are errors "path:line: ...". Command-line flags
 * override socket and database afterwards. */
#include "daemon_int.h"

#include <ini.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct cfg_ctx {
    gn_goniod_cfg *c;
    char msg[256];
} cfg_ctx;

static int fail(cfg_ctx *x, const char *fmt, const char *a, const char *b)
{
    snprintf(x->msg, sizeof x->msg, fmt, a, b);
    return 0;
}

/* A decimal number in [lo, hi], the whole value (no hexadecimal, nan or inf). */
static int num(cfg_ctx *x, const char *name, const char *v, double lo, double hi, double *out)
{
    char *end;
    double d = strtod(v, &end);
    if (end == v || *end || strpbrk(v, "xX") || !(d >= lo && d <= hi))
        return fail(x, "%s = '%s': expected a number in range", name, v);
    *out = d;
    return 1;
}

/* The same for a count or a port: an integer ("80.5" is not a port). */
static int whole(cfg_ctx *x, const char *name, const char *v, double lo, double hi, int *out)
{
    double d;
    if (!num(x, name, v, lo, hi, &d))
        return 0;
    if (d != floor(d))
        return fail(x, "%s = '%s': expected an integer", name, v);
    *out = (int)d;
    return 1;
}

static int copy(cfg_ctx *x, char *dst, size_t n, const char *name, const char *v)
{
    if (strlen(v) >= n || !*v)
        return fail(x, "%s = '%s': empty or too long", name, v);
    memcpy(dst, v, strlen(v) + 1);
    return 1;
}

static const char *const devices[] = {"sample_theta", "sample_phi", "det_axis1", "det_axis2",
                                      "source", "shutter", "detector", "monitor", NULL};
static const char *const drivers[] = {"sim-axis", "sim-axis", "sim-axis", "sim-axis",
                                      "sim-source", "sim-shutter", "sim-detector", "sim-monitor"};

static int handler(void *user, const char *section, const char *name, const char *value)
{
    cfg_ctx *x = user;
    gn_goniod_cfg *c = x->c;
    if (strcmp(section, "goniod") == 0) {
        if (!strcmp(name, "socket"))
            return copy(x, c->socket, sizeof c->socket, name, value);
        if (!strcmp(name, "database"))
            return copy(x, c->db, sizeof c->db, name, value);
        if (!strcmp(name, "tcp_port"))
            return whole(x, name, value, 0, 65535, &c->tcp_port);
        if (!strcmp(name, "clock")) {
            if (strcmp(value, "wall") && strcmp(value, "virtual"))
                return fail(x, "%s = '%s': expected wall or virtual", name, value);
            c->clock_virtual = strcmp(value, "virtual") == 0;
            return 1;
        }
        if (!strcmp(name, "speed"))
            return num(x, name, value, 0, 1e9, &c->speed);
        if (!strcmp(name, "commit_interval"))
            return num(x, name, value, 0.05, 5, &c->commit_interval);
        if (!strcmp(name, "suspend_retry_s"))
            return num(x, name, value, 0, 86400, &c->suspend_retry_s);
        if (!strcmp(name, "max_retries"))
            return whole(x, name, value, 0, 1000, &c->max_retries);
        return fail(x, "unknown key '%s' in [%s]", name, section);
    }
    if (strcmp(section, "instrument") == 0) {
        if (!strcmp(name, "backend")) {
            if (strcmp(value, "sim"))
                return fail(x, "%s = '%s': only the sim backend exists so far", name, value);
            return 1;
        }
        if (!strcmp(name, "config"))
            return copy(x, c->sim_config, sizeof c->sim_config, name, value);
        return fail(x, "unknown key '%s' in [%s]", name, section);
    }
    if (strncmp(section, "device.", 7) == 0) {
        int k = 0;
        while (devices[k] && strcmp(devices[k], section + 7))
            k++;
        if (!devices[k])
            return fail(x, "unknown device [%s]%s", section, "");
        if (strcmp(name, "driver"))
            return fail(x, "unknown key '%s' in [%s]", name, section);
        if (strcmp(value, drivers[k]))
            return fail(x, "driver = '%s': device needs %s", value, drivers[k]);
        return 1;
    }
    return fail(x, "unknown section [%s]%s", section, "");
}

void gn_goniod_cfg_default(gn_goniod_cfg *c)
{
    memset(c, 0, sizeof *c);
    c->commit_interval = 0.5;
    c->suspend_retry_s = 30;
    c->max_retries = 3;
}

int gn_goniod_cfg_load(gn_goniod_cfg *c, const char *path, gn_err *e)
{
    cfg_ctx x = {c, ""};
    gn_err oe;
    gn_err_clear(&oe);
    FILE *f = gn_fopen_regular(path, &oe);
    if (!f)
        return gn_err_set(e, oe.code, "%s", oe.msg);
    int line = ini_parse_file(f, handler, &x);
    fclose(f);
    if (line < 0)
        return gn_err_set(e, GN_EIO, "%s: cannot open", path);
    if (line > 0)
        return gn_err_set(e, GN_EFORMAT, "%s:%d: %s", path, line,
                          x.msg[0] ? x.msg : "syntax error");
    return 0;
}
