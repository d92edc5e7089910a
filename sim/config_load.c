/* config_load.c — the simulator's ini file read over a config (usually the defaults)
 * with inih. inih reads through our own line reader, which counts lines (so every error
 * names path:line), left-trims them (so indentation is never taken for a continued
 * value) and checks section headers as they come (so even an empty unknown section is
 * an error). Keys are table-driven; values must parse completely as numbers and lie in
 * their range. The result is committed only when the whole file and the final
 * consistency check pass. */
#include "sim_int.h"

#include <ini.h>

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum sect { S_NONE, S_SIM, S_AXIS, S_LAMP, S_DETECTOR, S_REACH, S_ZONE, S_FAULT, S_SAMPLE, S_BAD };

typedef struct pending_zone {
    char name[32];
    double az_lo, az_hi, el_lo, el_hi;
    int has_lo, has_hi, enabled, line;
} pending_zone;

typedef struct loader {
    gn_sim_config c; /* working copy, committed on success */
    const char *path;
    FILE *f;
    char *buf;
    size_t bufsz;
    int line;
    gn_err err;
    enum sect kind;
    int idx; /* axis role, zone or fault index */
    pending_zone zones[GN_MAX_ZONES];
    int nzones;
    char flabel[GN_SIM_MAX_FAULTS][32];
    int fline[GN_SIM_MAX_FAULTS], fkind_set[GN_SIM_MAX_FAULTS];
    int fault_base;
    int nfs, nnf, nf_line; /* counts given for full_scale and noise_floor */
    int (*sample_kv)(void *ctx, const char *key, const char *value, gn_err *e);
    void *sample_ctx;
} loader;

typedef struct key_spec {
    const char *key;
    size_t off;
    double lo, hi;
    unsigned excl; /* 1: lo excluded, 2: hi excluded */
} key_spec;

#define ANY (-INFINITY), INFINITY, 0

static const key_spec axis_keys[] = {
    {"vmax", offsetof(gn_axis_model, vmax), 0, INFINITY, 1},
    {"amax", offsetof(gn_axis_model, amax), 0, INFINITY, 1},
    {"settle", offsetof(gn_axis_model, settle), 0, INFINITY, 0},
    {"soft_lo", offsetof(gn_axis_model, soft_lo), ANY},
    {"soft_hi", offsetof(gn_axis_model, soft_hi), ANY},
    {"hard_lo", offsetof(gn_axis_model, hard_lo), ANY},
    {"hard_hi", offsetof(gn_axis_model, hard_hi), ANY},
    {"home_time", offsetof(gn_axis_model, home_time), 0, INFINITY, 0},
    {"start_pos", offsetof(gn_axis_model, start_pos), ANY},
    {"home_pos", offsetof(gn_axis_model, home_pos), ANY},
    {NULL, 0, 0, 0, 0}};

static const key_spec lamp_keys[] = {
    {"warmup_tau", offsetof(gn_sim_config, model.lamp.warmup_tau), 0, INFINITY, 0},
    {"warm_band", offsetof(gn_sim_config, model.lamp.warm_band), 0, 1, 3},
    {"drift_per_h", offsetof(gn_sim_config, lamp.drift_per_h), -1, 1, 3},
    {"noise", offsetof(gn_sim_config, lamp.noise), 0, 0.5, 2},
    {"standby", offsetof(gn_sim_config, model.lamp.standby), 0, 1, 3},
    {"beam_sigma", offsetof(gn_sim_config, model.lamp.beam_sigma), 0, 10, 1},
    {NULL, 0, 0, 0, 0}};

static const key_spec det_keys[] = {
    {"dark_offset", offsetof(gn_sim_config, det.dark_offset), ANY},
    {"shot", offsetof(gn_sim_config, det.shot), 0, INFINITY, 0},
    {"scale", offsetof(gn_sim_config, det.scale), 0, INFINITY, 1},
    {"rate_hz", offsetof(gn_sim_config, model.det.rate_hz), 0, 1e6, 1},
    {"aperture_sr", offsetof(gn_sim_config, model.det.aperture_sr), 0, 0.1, 1},
    {NULL, 0, 0, 0, 0}};

static const key_spec reach_keys[] = {
    {"shadow_cone", offsetof(gn_reach_cfg, shadow_cone), 0, 90, 2},
    {"max_theta_o", offsetof(gn_reach_cfg, max_theta_o), 0, 90, 1},
    {"column_cone", offsetof(gn_reach_cfg, column_cone), 0, 90, 2},
    {NULL, 0, 0, 0, 0}};

static const key_spec sim_keys[] = {
    {"shutter_time", offsetof(gn_sim_config, model.shutter_time), 0, INFINITY, 0}, {NULL, 0, 0, 0, 0}};

static const key_spec zone_keys[] = {{"az_lo", offsetof(pending_zone, az_lo), -360, 720, 0},
                                     {"az_hi", offsetof(pending_zone, az_hi), -360, 720, 0},
                                     {"el_lo", offsetof(pending_zone, el_lo), -90, 90, 0},
                                     {"el_hi", offsetof(pending_zone, el_hi), -90, 90, 0},
                                     {NULL, 0, 0, 0, 0}};

static const key_spec fault_keys[] = {{"at", offsetof(gn_sim_fault, at), ANY},
                                      {"prob", offsetof(gn_sim_fault, prob), 0, 1, 1},
                                      {NULL, 0, 0, 0, 0}};

static const char *const fault_kinds[] = {"none",     "stall",   "timeout", "lamp",
                                          "saturate", "garbage", "gone",     "wedge"};

/* Record the first error as "path:line: message"; returns 0 (inih: handler failed). */
__attribute__((format(printf, 3, 4))) static int fail(loader *L, int code, const char *fmt, ...)
{
    char msg[400];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    gn_err_set(&L->err, code, "%s:%d: %s", L->path, L->line, msg);
    return 0;
}

/* A whole-string finite number. */
static int parse_num(const char *v, double *out)
{
    char *end;
    errno = 0;
    double x = strtod(v, &end);
    while (*end == ' ' || *end == '\t')
        end++;
    if (end == v || *end || !isfinite(x))
        return -1;
    *out = x;
    return 0;
}

static int parse_flag(const char *v, int *out)
{
    if (strcmp(v, "0") == 0 || strcmp(v, "1") == 0) {
        *out = v[0] == '1';
        return 0;
    }
    return -1;
}

/* Set key from table into base; 1 handled, 0 error recorded, -1 not a key of the table. */
static int set_table(loader *L, const key_spec *t, void *base, const char *key, const char *value)
{
    for (; t->key; t++) {
        if (strcmp(t->key, key) != 0)
            continue;
        double x;
        if (parse_num(value, &x))
            return fail(L, GN_EFORMAT, "%s = '%s': expected a number", key, value);
        int below = (t->excl & 1) ? !(x > t->lo) : !(x >= t->lo);
        int above = (t->excl & 2) ? !(x < t->hi) : !(x <= t->hi);
        if (below || above) {
            return fail(L, GN_ERANGE, "%s = %s: outside %s%g, %g%s", key, value,
                        (t->excl & 1) ? "(" : "[", t->lo, t->hi, (t->excl & 2) ? ")" : "]");
        }
        *(double *)((char *)base + t->off) = x;
        return 1;
    }
    return -1;
}

/* A list of up to GN_MAX_GAINS positive numbers separated by commas or blanks. */
static int parse_list(loader *L, const char *key, const char *value, double *out, int *n)
{
    const char *p = value;
    int k = 0;
    for (;;) {
        while (*p == ' ' || *p == '\t' || *p == ',')
            p++;
        if (!*p)
            break;
        if (k == GN_MAX_GAINS)
            return fail(L, GN_ERANGE, "%s: more than %d values", key, GN_MAX_GAINS);
        char *end;
        double x = strtod(p, &end);
        if (end == p || !isfinite(x) || (*end && !strchr(" \t,", *end)))
            return fail(L, GN_EFORMAT, "%s = '%s': expected numbers", key, value);
        if (!(x >= 0))
            return fail(L, GN_ERANGE, "%s = '%s': values must be >= 0", key, value);
        out[k++] = x;
        p = end;
    }
    if (k == 0)
        return fail(L, GN_EFORMAT, "%s = '%s': expected numbers", key, value);
    *n = k;
    return 1;
}

static int key_detector(loader *L, const char *key, const char *value)
{
    double v[GN_MAX_GAINS];
    int n;
    if (strcmp(key, "full_scale") == 0) {
        if (!parse_list(L, key, value, v, &n))
            return 0;
        L->c.model.det.ngains = n;
        memcpy(L->c.model.det.full_scale, v, (size_t)n * sizeof v[0]);
        L->nfs = n;
        return 1;
    }
    if (strcmp(key, "noise_floor") == 0) {
        if (!parse_list(L, key, value, v, &n))
            return 0;
        memcpy(L->c.det.noise_floor, v, (size_t)n * sizeof v[0]);
        L->nnf = n;
        L->nf_line = L->line;
        return 1;
    }
    int r = set_table(L, det_keys, &L->c, key, value);
    return r >= 0 ? r : fail(L, GN_ENOTFOUND, "unknown key '%s' in [%s]", key, "detector");
}

static int key_fault(loader *L, const char *key, const char *value)
{
    gn_sim_fault *f = &L->c.faults[L->idx];
    if (strcmp(key, "kind") == 0) {
        for (int k = 1; k < (int)(sizeof fault_kinds / sizeof fault_kinds[0]); k++)
            if (strcmp(value, fault_kinds[k]) == 0) {
                f->kind = (gn_fault_kind)k;
                L->fkind_set[L->idx - L->fault_base] = 1;
                return 1;
            }
        return fail(L, GN_EINVAL, "kind = '%s': not a fault kind (%s)", value,
                    "stall, timeout, lamp, saturate, garbage, gone, wedge");
    }
    if (strcmp(key, "device") == 0) {
        if (strlen(value) >= sizeof f->device || !value[0])
            return fail(L, GN_EINVAL, "device = '%s': empty or longer than %d characters", value,
                        (int)sizeof f->device - 1);
        snprintf(f->device, sizeof f->device, "%s", value);
        return 1;
    }
    if (strcmp(key, "once") == 0) {
        if (parse_flag(value, &f->once))
            return fail(L, GN_EFORMAT, "once = '%s': expected 0 or 1", value);
        return 1;
    }
    int r = set_table(L, fault_keys, f, key, value);
    return r >= 0 ? r : fail(L, GN_ENOTFOUND, "unknown key '%s' in [%s]", key, "fault.*");
}

static int key_zone(loader *L, const char *key, const char *value)
{
    pending_zone *z = &L->zones[L->idx];
    if (strcmp(key, "enabled") == 0) {
        if (parse_flag(value, &z->enabled))
            return fail(L, GN_EFORMAT, "enabled = '%s': expected 0 or 1", value);
        return 1;
    }
    int r = set_table(L, zone_keys, z, key, value);
    if (r == 1 && strcmp(key, "az_lo") == 0)
        z->has_lo = 1;
    if (r == 1 && strcmp(key, "az_hi") == 0)
        z->has_hi = 1;
    return r >= 0 ? r : fail(L, GN_ENOTFOUND, "unknown key '%s' in [%s]", key, "zone.*");
}

static int key_sim(loader *L, const char *key, const char *value)
{
    if (strcmp(key, "seed") == 0) {
        char *end;
        errno = 0;
        unsigned long long s = strtoull(value, &end, 0);
        if (end == value || *end || errno || value[0] == '-')
            return fail(L, GN_EFORMAT, "seed = '%s': expected an unsigned integer", value);
        L->c.seed = (uint64_t)s;
        return 1;
    }
    int r = set_table(L, sim_keys, &L->c, key, value);
    return r >= 0 ? r : fail(L, GN_ENOTFOUND, "unknown key '%s' in [%s]", key, "sim");
}

static int handler(void *user, const char *section, const char *name, const char *value)
{
    loader *L = user;
    (void)section; /* the reader tracked the section (L->kind, L->idx) */
    if (!name)
        return 1; /* a bare section notification */
    int r;
    switch (L->kind) {
    case S_NONE: return fail(L, GN_EFORMAT, "'%s = %s' outside any section", name, value);
    case S_BAD: return 0; /* the section header already failed */
    case S_SIM: return key_sim(L, name, value);
    case S_AXIS:
        r = set_table(L, axis_keys, &L->c.model.axis[L->idx], name, value);
        return r >= 0 ? r
                      : fail(L, GN_ENOTFOUND, "unknown key '%s' in [axis.%s]", name,
                             gn_axis_names[L->idx]);
    case S_LAMP:
        r = set_table(L, lamp_keys, &L->c, name, value);
        return r >= 0 ? r : fail(L, GN_ENOTFOUND, "unknown key '%s' in [%s]", name, "lamp");
    case S_DETECTOR: return key_detector(L, name, value);
    case S_REACH:
        r = set_table(L, reach_keys, &L->c.model.reach, name, value);
        return r >= 0 ? r : fail(L, GN_ENOTFOUND, "unknown key '%s' in [%s]", name, "reach");
    case S_ZONE: return key_zone(L, name, value);
    case S_FAULT: return key_fault(L, name, value);
    case S_SAMPLE: {
        if (!L->sample_kv)
            return fail(L, GN_EINVAL, "[sample] %s: no sample model takes options here", name);
        gn_err in;
        gn_err_clear(&in);
        int rc = L->sample_kv(L->sample_ctx, name, value, &in);
        if (rc)
            return fail(L, rc, "[sample] %s: %s", name, in.msg[0] ? in.msg : gn_strerror(rc));
        return 1;
    }
    }
    return 0;
}

/* Start a [zone.NAME]: it replaces any zone of that name (the default source_optics is
 * two boxes across the azimuth wrap; both go). */
static void begin_zone(loader *L, const char *name)
{
    for (int k = 0; k < L->nzones; k++)
        if (strcmp(L->zones[k].name, name) == 0) {
            L->idx = k;
            return;
        }
    gn_reach_cfg *r = &L->c.model.reach;
    int out = 0;
    for (int k = 0; k < r->nzones; k++)
        if (strcmp(r->zones[k].name, name) != 0)
            r->zones[out++] = r->zones[k];
    r->nzones = out;
    if (L->nzones == GN_MAX_ZONES) {
        fail(L, GN_ERANGE, "[zone.%s]: more than %d zones", name, GN_MAX_ZONES);
        L->kind = S_BAD;
        return;
    }
    pending_zone *z = &L->zones[L->nzones];
    memset(z, 0, sizeof *z);
    snprintf(z->name, sizeof z->name, "%s", name);
    z->el_lo = -90;
    z->el_hi = 90;
    z->enabled = 1;
    z->line = L->line;
    L->idx = L->nzones++;
}

static void begin_fault(loader *L, const char *label)
{
    int nf = L->c.nfaults - L->fault_base;
    for (int k = 0; k < nf; k++)
        if (strcmp(L->flabel[k], label) == 0) {
            L->idx = L->fault_base + k;
            return;
        }
    if (L->c.nfaults == GN_SIM_MAX_FAULTS) {
        fail(L, GN_ERANGE, "[fault.%s]: more than %d faults", label, GN_SIM_MAX_FAULTS);
        L->kind = S_BAD;
        return;
    }
    gn_sim_fault *f = &L->c.faults[L->c.nfaults];
    memset(f, 0, sizeof *f);
    f->prob = 1;
    f->once = 1;
    snprintf(L->flabel[nf], sizeof L->flabel[nf], "%s", label);
    L->fline[nf] = L->line;
    L->fkind_set[nf] = 0;
    L->idx = L->c.nfaults++;
}

/* A section header line (left-trimmed, starting with '['): set the current section. A
 * header without ']' is left to inih, which reports it as a syntax error. */
static void section(loader *L, const char *s)
{
    const char *close = strchr(s, ']');
    if (!close)
        return;
    char name[128];
    size_t n = (size_t)(close - s - 1);
    if (n >= sizeof name)
        n = sizeof name - 1;
    memcpy(name, s + 1, n);
    name[n] = '\0';
    char *b = name, *end = name + strlen(name);
    while (*b == ' ' || *b == '\t')
        b++;
    while (end > b && (end[-1] == ' ' || end[-1] == '\t'))
        *--end = '\0';
    static const struct {
        const char *name;
        enum sect kind;
    } plain[] = {{"sim", S_SIM},
                 {"lamp", S_LAMP},
                 {"detector", S_DETECTOR},
                 {"reach", S_REACH},
                 {"sample", S_SAMPLE}};
    for (size_t k = 0; k < sizeof plain / sizeof plain[0]; k++)
        if (strcmp(b, plain[k].name) == 0) {
            L->kind = plain[k].kind;
            return;
        }
    L->kind = S_BAD;
    if (strncmp(b, "axis.", 5) == 0) {
        for (int k = 0; k < GN_NAXES; k++)
            if (strcmp(b + 5, gn_axis_names[k]) == 0) {
                L->kind = S_AXIS;
                L->idx = k;
                return;
            }
        fail(L, GN_ENOTFOUND, "unknown axis [%s] (axes: %s)", b,
             "sample_theta, sample_phi, det_axis1, det_axis2");
        return;
    }
    if (strncmp(b, "zone.", 5) == 0 && b[5] && strlen(b + 5) < 32) {
        L->kind = S_ZONE;
        begin_zone(L, b + 5);
        return;
    }
    if (strncmp(b, "fault.", 6) == 0 && b[6] && strlen(b + 6) < 32) {
        L->kind = S_FAULT;
        begin_fault(L, b + 6);
        return;
    }
    fail(L, GN_ENOTFOUND,
         "unknown section [%s] (sections: sim, axis.NAME, lamp, detector, reach, "
         "zone.NAME, fault.N, sample)",
         b);
}

/* inih's line source: one physical line per call, counted, left-trimmed, section
 * headers noted. A line too long for inih is an error (and handed on empty). */
static char *reader(char *str, int num, void *stream)
{
    loader *L = stream;
    ssize_t got = getline(&L->buf, &L->bufsz, L->f);
    if (got < 0)
        return NULL;
    L->line++;
    char *s = L->buf;
    while (*s == ' ' || *s == '\t')
        s++;
    if (strlen(s) + 1 > (size_t)num) {
        fail(L, GN_EFORMAT, "line longer than %d characters", num - 4);
        snprintf(str, (size_t)num, "\n");
        return str;
    }
    if (*s == '[')
        section(L, s);
    snprintf(str, (size_t)num, "%s", s);
    return str;
}

/* After the file: zones into the config (boxes across the azimuth wrap split in two),
 * required fault keys, gain-list lengths. */
static int finish(loader *L)
{
    gn_reach_cfg *r = &L->c.model.reach;
    for (int k = 0; k < L->nzones; k++) {
        pending_zone *z = &L->zones[k];
        L->line = z->line;
        if (!z->enabled)
            continue;
        if (!z->has_lo || !z->has_hi)
            return fail(L, GN_EINVAL, "[zone.%s]: needs az_lo and az_hi", z->name);
        if (z->el_lo > z->el_hi)
            return fail(L, GN_ERANGE, "[zone.%s]: el_lo above el_hi", z->name);
        /* az_lo > az_hi, or either beyond 0..360, means the box crosses the wrap at 0. */
        double width = z->az_hi - z->az_lo;
        if (width < 0)
            width += 360;
        double lo = fmod(z->az_lo, 360.0);
        if (lo < 0)
            lo += 360;
        if (width >= 360) {
            lo = 0;
            width = 360;
        }
        double hi = lo + width;
        int split = hi > 360;
        if (r->nzones + 1 + split > GN_MAX_ZONES)
            return fail(L, GN_ERANGE, "[zone.%s]: more than %d zone boxes", z->name,
                        GN_MAX_ZONES);
        gn_zone *o = &r->zones[r->nzones++];
        *o = (gn_zone){lo, split ? 360 : hi, z->el_lo, z->el_hi, ""};
        snprintf(o->name, sizeof o->name, "%s", z->name);
        if (split) {
            o = &r->zones[r->nzones++];
            *o = (gn_zone){0, hi - 360, z->el_lo, z->el_hi, ""};
            snprintf(o->name, sizeof o->name, "%s", z->name);
        }
    }
    for (int k = L->fault_base; k < L->c.nfaults; k++) {
        int j = k - L->fault_base;
        L->line = L->fline[j];
        if (!L->fkind_set[j])
            return fail(L, GN_EINVAL, "[fault.%s]: needs kind = %s", L->flabel[j],
                        "stall|timeout|lamp|saturate|garbage|gone|wedge");
        if (!L->c.faults[k].device[0] && L->c.faults[k].kind != GN_FAULT_LAMP)
            return fail(L, GN_EINVAL, "[fault.%s]: needs device = NAME", L->flabel[j]);
    }
    if (L->nnf) {
        L->line = L->nf_line;
        if (L->nnf != L->c.model.det.ngains) {
            return fail(L, GN_EINVAL, "noise_floor has %d values for %d gain ranges", L->nnf,
                        L->c.model.det.ngains);
        }
    } else if (L->nfs) {
        for (int g = 0; g < L->nfs; g++)
            L->c.det.noise_floor[g] = 1e-4 * L->c.model.det.full_scale[g];
    }
    return 1;
}

int gn_sim_config_load(gn_sim_config *c, const char *path,
                       int (*sample_kv)(void *ctx, const char *key, const char *value, gn_err *e),
                       void *ctx, gn_err *e)
{
    loader *L = calloc(1, sizeof *L);
    if (!L)
        return gn_err_set(e, GN_ENOMEM, "%s: out of memory", path);
    L->c = *c;
    L->path = path;
    L->fault_base = c->nfaults;
    L->sample_kv = sample_kv;
    L->sample_ctx = ctx;
    gn_err_clear(&L->err);
    int rc = 0;
    gn_err oe;
    gn_err_clear(&oe);
    L->f = gn_fopen_regular(path, &oe);
    if (!L->f) {
        rc = gn_err_set(e, oe.code, "%s", oe.msg);
        goto out;
    }
    int ir = ini_parse_stream(reader, L, handler, L);
    if (ir == -2)
        gn_err_set(&L->err, GN_ENOMEM, "%s: out of memory", path);
    else if (ir > 0 && !L->err.code)
        gn_err_set(&L->err, GN_EFORMAT, "%s:%d: syntax error (expected [section] or key = value)",
                   path, ir);
    if (!L->err.code)
        finish(L);
    if (!L->err.code) {
        gn_err in;
        gn_err_clear(&in);
        if (gn_sim_config_check(&L->c, &in))
            gn_err_set(&L->err, in.code, "%s: %s", path, in.msg);
    }
    if (L->err.code) {
        rc = gn_err_set(e, L->err.code, "%s", L->err.msg);
        goto out;
    }
    *c = L->c;
out:
    if (L->f)
        fclose(L->f);
    free(L->buf);
    free(L);
    return rc;
}
