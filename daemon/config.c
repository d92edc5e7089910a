/* config.c — goniod.ini (inih): [goniod] socket, database, tcp_port, clock, speed,
 * commit_interval, suspend_retry_s, max_retries; [instrument] backend (sim) and config
 * (the simulator's INI); [device.NAME] driver = ... for each of the eight devices. Unknown
 * sections and keys and bad values are errors "path:line: ...". Command-line flags
 * override socket and database afterwards. [instrument] config names the instrument
 * ini (model + simulation) and record = 1 keeps device transcripts; each [device.NAME]
 * has driver = (sim-*, modbus-tcp, modbus-rtu, serial, usb) and the driver's options,
 * which the driver itself checks when goniod opens it (naming "path [device.NAME]"). */
#include "daemon_int.h"

#include <ini.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct cfg_ctx {
    gn_goniod_cfg *c;
    char msg[256];
    const char *path;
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
        if (!strcmp(name, "config"))
            return copy(x, c->sim_config, sizeof c->sim_config, name, value);
        if (!strcmp(name, "track_lead"))
            return num(x, name, value, 0, 60, &c->track_lead);
        if (!strcmp(name, "record")) {
            if (strcmp(value, "0") && strcmp(value, "1"))
                return fail(x, "%s = '%s': expected 0 or 1", name, value);
            c->record = value[0] == '1';
            return 1;
        }
        return fail(x, "unknown key '%s' in [%s]", name, section);
    }
    if (strncmp(section, "device.", 7) == 0) {
        const gn_instr_device *d = gn_instr_device_find(section + 7);
        if (!d)
            return fail(x, "unknown device [%s]%s", section, "");
        gn_goniod_dev *g = &c->dev[d - gn_instr_devices];
        if (!g->where[0])
            snprintf(g->where, sizeof g->where, "%s [%s]", x->path, section);
        if (!strcmp(name, "driver"))
            return copy(x, g->driver, sizeof g->driver, name, value);
        /* Anything else is an option of the driver, checked when the driver opens. */
        if (g->nopts == GN_GONIOD_MAX_OPTS)
            return fail(x, "[%s]: more than 40 options%s", section, "");
        for (size_t k = 0; k < g->nopts; k++)
            if (!strcmp(g->key[k], name))
                return fail(x, "key '%s' given twice in [%s]", name, section);
        if (!copy(x, g->key[g->nopts], sizeof g->key[0], name, name) ||
            !copy(x, g->value[g->nopts], sizeof g->value[0], name, value))
            return 0;
        g->nopts++;
        return 1;
    }
    return fail(x, "unknown section [%s]%s", section, "");
}

void gn_goniod_cfg_default(gn_goniod_cfg *c)
{
    memset(c, 0, sizeof *c);
    for (int k = 0; k < GN_INSTR_NDEVICES; k++)
        snprintf(c->dev[k].name, sizeof c->dev[k].name, "%s", gn_instr_devices[k].name);
    c->commit_interval = 0.5;
    c->suspend_retry_s = 30;
    c->max_retries = 3;
}

void gn_goniod_cfg_devices(gn_goniod_cfg *c, gn_dev_config out[GN_INSTR_NDEVICES])
{
    for (int k = 0; k < GN_INSTR_NDEVICES; k++) {
        gn_goniod_dev *g = &c->dev[k];
        for (size_t j = 0; j < g->nopts; j++)
            g->opt[j] = (gn_dev_opt){g->key[j], g->value[j]};
        if (!g->where[0])
            snprintf(g->where, sizeof g->where, "[device.%s]", gn_instr_devices[k].name);
        out[k] = (gn_dev_config){.name = g->name,
                                 .driver = g->driver[0] ? g->driver
                                                        : gn_instr_devices[k].sim_driver,
                                 .opts = g->opt,
                                 .nopts = g->nopts,
                                 .where = g->where};
    }
}

int gn_goniod_cfg_load(gn_goniod_cfg *c, const char *path, gn_err *e)
{
    cfg_ctx x = {c, "", path};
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
