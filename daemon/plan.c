/* plan.c — measurement plans: strict JSON (unknown keys are errors, every problem names
 * its JSON path), symmetry-aware incident defaults (an isotropic sample needs one φi),
 * and the defaults a lab would expect for everything a plan leaves out. Names (sample
 * name and label, the instrument path) are shown on terminals, so control characters in
 * them are refused; start_at is read by the protocol's UTC parser (proto/utc.c), the one
 * date parser goniod has. */
#include "daemon_int.h"
#include "proto.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *const sym_names[] = {"isotropic", "bilateral", "quadrilateral",
                                        "anisotropic", NULL};
static const char *const act_names[] = {"suspend", "fail", "flag", "skip", NULL};

/* Copy the name src (at JSON path) into dst[n]: too long or holding a control character
 * is an error naming the path. */
static int copy_str(gn_jv *v, char *dst, size_t n, const char *src, const char *path)
{
    size_t len = strlen(src);
    if (len >= n)
        return gn_jv_fail(v, path, "string too long%s", NULL);
    long at = gn_text_control_at(src, len);
    if (at >= 0) {
        unsigned cp = (unsigned char)src[at];
        if (cp == 0xc2) /* a C1 control, U+0080-U+009F */
            cp = (unsigned char)src[at + 1];
        char what[48];
        snprintf(what, sizeof what, "U+%04X at byte %ld", cp, at);
        return gn_jv_fail(v, path, "control character %s (not allowed in a name)", what);
    }
    memcpy(dst, src, len + 1);
    return 0;
}

static int add_incident(gn_plan *p, double th, double ph, const char *path, gn_jv *v)
{
    if (!(th >= 0 && th <= 180))
        return gn_jv_fail(v, path, "theta_i must be within 0-180%s", NULL);
    if (!isfinite(ph))
        return gn_jv_fail(v, path, "phi_i must be finite%s", NULL);
    if (p->nincident % 64 == 0) {
        size_t cap = p->nincident + 64;
        double(*a)[2] = realloc(p->incident, cap * sizeof *a);
        char(*ap)[48] = realloc(p->incident_path, cap * sizeof *ap);
        if (a)
            p->incident = a;
        if (ap)
            p->incident_path = ap;
        if (!a || !ap)
            return gn_err_set(v->e, GN_ENOMEM, "%s: out of memory", v->name);
    }
    p->incident[p->nincident][0] = th;
    p->incident[p->nincident][1] = ph;
    snprintf(p->incident_path[p->nincident], 48, "%s", path);
    p->nincident++;
    return 0;
}

/* A range {"from", "to", "step"} expanded into values; absent → *n = 0. */
static int range(gn_jv *v, json_t *obj, const char *path, const char *key, double lo,
                 double hi, double *vals, int max, int *n)
{
    json_t *r = json_object_get(obj, key);
    char sub[128];
    gn_jv_path(sub, sizeof sub, path, key);
    *n = 0;
    if (!r)
        return 0;
    static const char *const keys[] = {"from", "to", "step", NULL};
    double from, to, step = 0;
    int rc;
    if ((rc = gn_jv_known(v, r, sub, keys)) || (rc = gn_jv_num(v, r, sub, "from", lo, hi, NAN, &from)) ||
        (rc = gn_jv_num(v, r, sub, "to", lo, hi, from, &to)) ||
        (rc = gn_jv_num(v, r, sub, "step", 1e-3, 360, to == from ? 1 : NAN, &step)))
        return rc;
    if (to < from)
        return gn_jv_fail(v, sub, "expected \"to\" >= \"from\"%s", NULL);
    for (double x = from; x <= to + 1e-9; x += step) {
        if (*n >= max)
            return gn_jv_fail(v, sub, "too many values (at most 512)%s", NULL);
        vals[(*n)++] = x;
    }
    return 0;
}

static int parse_incident(gn_plan *p, json_t *root, gn_jv *v)
{
    json_t *inc = json_object_get(root, "incident");
    if (!inc)
        return gn_jv_fail(v, "$.incident", "required object missing%s", NULL);
    static const char *const keys[] = {"list", "grid", NULL};
    int rc = gn_jv_known(v, inc, "$.incident", keys);
    if (rc)
        return rc;
    json_t *list = json_object_get(inc, "list"), *grid = json_object_get(inc, "grid");
    if (!!list == !!grid)
        return gn_jv_fail(v, "$.incident", "expected exactly one of \"list\" or \"grid\"%s", NULL);
    if (list) {
        if (!json_is_array(list) || json_array_size(list) == 0)
            return gn_jv_fail(v, "$.incident.list", "expected a non-empty array of [theta, phi]%s",
                              NULL);
        size_t k;
        json_t *pair;
        json_array_foreach(list, k, pair)
        {
            char path[48];
            snprintf(path, sizeof path, "$.incident.list[%zu]", k);
            if (!json_is_array(pair) || json_array_size(pair) != 2 ||
                !json_is_number(json_array_get(pair, 0)) || !json_is_number(json_array_get(pair, 1)))
                return gn_jv_fail(v, path, "expected [theta_i, phi_i] in degrees%s", NULL);
            if ((rc = add_incident(p, json_number_value(json_array_get(pair, 0)),
                                   json_number_value(json_array_get(pair, 1)), path, v)))
                return rc;
        }
        return 0;
    }
    static const char *const gkeys[] = {"theta", "phi", NULL};
    if ((rc = gn_jv_known(v, grid, "$.incident.grid", gkeys)))
        return rc;
    double th[512], ph[512];
    int nth, nph;
    if ((rc = range(v, grid, "$.incident.grid", "theta", 0, 180, th, 512, &nth)) ||
        (rc = range(v, grid, "$.incident.grid", "phi", -360, 720, ph, 512, &nph)))
        return rc;
    if (nth == 0)
        return gn_jv_fail(v, "$.incident.grid.theta", "required range missing%s", NULL);
    if (nph == 0) { /* symmetry-aware default */
        ph[0] = 0;
        nph = 1;
        if (p->symmetry != GN_SYM_ISOTROPIC) {
            int per = p->symmetry == GN_SYM_BILATERAL ? 180 : p->symmetry == GN_SYM_QUADRILATERAL ? 90 : 360;
            nph = 0;
            for (int a = 0; a < per; a += 30)
                ph[nph++] = a;
        }
    }
    for (int a = 0; a < nth; a++)
        for (int b = 0; b < nph; b++) {
            char path[48];
            snprintf(path, sizeof path, "$.incident.grid[%d,%d]", a % 1000, b % 1000);
            /* At normal incidence φi is meaningless unless the sample is anisotropic. */
            if (th[a] == 0 && b > 0 && p->symmetry == GN_SYM_ISOTROPIC)
                continue;
            if ((rc = add_incident(p, th[a], ph[b], path, v)))
                return rc;
        }
    return 0;
}

static int parse_cadence(gn_jv *v, json_t *root, const char *key, gn_cadence *c, double every_s,
                         long every_steps, long reads)
{
    char path[64];
    gn_jv_path(path, sizeof path, "$", key);
    c->every_s = every_s, c->every_steps = every_steps, c->reads = reads;
    json_t *o = json_object_get(root, key);
    if (!o)
        return 0;
    static const char *const keys[] = {"every_s", "every_steps", "reads", NULL};
    int rc;
    if ((rc = gn_jv_known(v, o, path, keys)) ||
        (rc = gn_jv_num(v, o, path, "every_s", 0, 7 * 86400, every_s, &c->every_s)) ||
        (rc = gn_jv_int(v, o, path, "every_steps", 0, 1000000, every_steps, 0, &c->every_steps)) ||
        (rc = gn_jv_int(v, o, path, "reads", 1, 100000, reads, 0, &c->reads)))
        return rc;
    return 0;
}

/* "reference": its cadence and the beam scan (radius, step, dwell per step). */
static int parse_reference(gn_jv *v, json_t *root, gn_plan *p)
{
    p->reference.every_s = 1800, p->reference.every_steps = 0, p->reference.reads = 0;
    p->beam.radius = 4.5, p->beam.step = 0.25, p->beam.dwell = 0.01;
    json_t *o = json_object_get(root, "reference");
    if (!o)
        return 0;
    static const char *const keys[] = {"every_s", "every_steps", "scan_radius", "scan_step",
                                       "dwell_s", NULL};
    int rc;
    if ((rc = gn_jv_known(v, o, "$.reference", keys)) ||
        (rc = gn_jv_num(v, o, "$.reference", "every_s", 0, 7 * 86400, 1800,
                        &p->reference.every_s)) ||
        (rc = gn_jv_int(v, o, "$.reference", "every_steps", 0, 1000000, 0, 0,
                        &p->reference.every_steps)) ||
        (rc = gn_jv_num(v, o, "$.reference", "scan_radius", 0.5, 20, 4.5, &p->beam.radius)) ||
        (rc = gn_jv_num(v, o, "$.reference", "scan_step", 0.01, 2, 0.25, &p->beam.step)) ||
        (rc = gn_jv_num(v, o, "$.reference", "dwell_s", 0.001, 1, 0.01, &p->beam.dwell)))
        return rc;
    if (p->beam.step > p->beam.radius / 2)
        return gn_jv_fail(v, "$.reference.scan_step", "%s",
                          "at most half of scan_radius (at least 5 rows across the beam)");
    return 0;
}

static int parse_root(gn_plan *p, json_t *root, gn_jv *v)
{
    static const char *const keys[] = {"sample", "instrument", "incident", "hemispheres",
                                       "scan", "detector", "dark", "reference", "lamp",
                                       "start_at", "limits", "on_fault", "comment", NULL};
    int rc = gn_jv_known(v, root, "$", keys);
    if (rc)
        return rc;
    /* sample */
    json_t *s = json_object_get(root, "sample");
    if (!s)
        return gn_jv_fail(v, "$.sample", "required object missing%s", NULL);
    static const char *const skeys[] = {"name", "label", "symmetry", NULL};
    const char *name, *label;
    int sym;
    if ((rc = gn_jv_known(v, s, "$.sample", skeys)) ||
        (rc = gn_jv_str(v, s, "$.sample", "name", 1, &name)) ||
        (rc = gn_jv_str(v, s, "$.sample", "label", 0, &label)) ||
        (rc = gn_jv_enum(v, s, "$.sample", "symmetry", sym_names, GN_SYM_ISOTROPIC, &sym)) ||
        (rc = copy_str(v, p->sample_name, sizeof p->sample_name, name, "$.sample.name")) ||
        (label && (rc = copy_str(v, p->sample_label, sizeof p->sample_label, label,
                                 "$.sample.label"))))
        return rc;
    if (!*name)
        return gn_jv_fail(v, "$.sample.name", "must not be empty%s", NULL);
    p->symmetry = (gn_symmetry)sym;
    const char *instr;
    if ((rc = gn_jv_str(v, root, "$", "instrument", 0, &instr)) ||
        (instr && (rc = copy_str(v, p->instrument, sizeof p->instrument, instr, "$.instrument"))))
        return rc;
    if ((rc = parse_incident(p, root, v)) || (rc = gn_plan_check_duplicates(p, v)))
        return rc;
    /* hemispheres */
    json_t *h = json_object_get(root, "hemispheres");
    p->nhemis = 0;
    if (!h) {
        p->hemis[p->nhemis++] = 'r';
    } else {
        if (!json_is_array(h) || json_array_size(h) < 1 || json_array_size(h) > 2)
            return gn_jv_fail(v, "$.hemispheres", "expected [\"r\"], [\"t\"] or [\"r\", \"t\"]%s", NULL);
        size_t k;
        json_t *x;
        json_array_foreach(h, k, x)
        {
            char path[48];
            snprintf(path, sizeof path, "$.hemispheres[%zu]", k);
            const char *t = json_string_value(x);
            if (!t || (strcmp(t, "r") && strcmp(t, "t")))
                return gn_jv_fail(v, path, "expected \"r\" or \"t\"%s", NULL);
            if (p->nhemis == 1 && p->hemis[0] == t[0])
                return gn_jv_fail(v, path, "hemisphere listed twice%s", NULL);
            p->hemis[p->nhemis++] = t[0];
        }
    }
    /* scan */
    gn_scan_cfg_default(&p->scan);
    json_t *sc = json_object_get(root, "scan");
    if (sc) {
        static const char *const sckeys[] = {"track_step", "theta_first", "along_step", "peak",
                                             "peak_radius", "peak_step", NULL};
        if ((rc = gn_jv_known(v, sc, "$.scan", sckeys)) ||
            (rc = gn_jv_num(v, sc, "$.scan", "track_step", 0.05, 45, p->scan.track_step, &p->scan.track_step)) ||
            (rc = gn_jv_num(v, sc, "$.scan", "theta_first", 0, 90, p->scan.track_step / 2, &p->scan.theta_first)) ||
            (rc = gn_jv_num(v, sc, "$.scan", "along_step", 0.01, 45, p->scan.along_step, &p->scan.along_step)) ||
            (rc = gn_jv_bool(v, sc, "$.scan", "peak", p->scan.peak, &p->scan.peak)) ||
            (rc = gn_jv_num(v, sc, "$.scan", "peak_radius", 0.1, 45, p->scan.peak_radius, &p->scan.peak_radius)) ||
            (rc = gn_jv_num(v, sc, "$.scan", "peak_step", 0.01, 10, p->scan.peak_step, &p->scan.peak_step)))
            return rc;
    }
    /* detector */
    p->detector = (gn_detector_cfg){.gain = -1, .integ = 1e-3, .rate_hz = 1000};
    json_t *d = json_object_get(root, "detector");
    if (d) {
        static const char *const dkeys[] = {"gain", "integration_s", "rate_hz", NULL};
        if ((rc = gn_jv_known(v, d, "$.detector", dkeys)))
            return rc;
        json_t *g = json_object_get(d, "gain");
        if (g && !(json_is_string(g) && strcmp(json_string_value(g), "auto") == 0)) {
            if (!json_is_integer(g) || json_integer_value(g) < 0 ||
                json_integer_value(g) >= GN_MAX_GAINS)
                return gn_jv_fail(v, "$.detector.gain",
                                  "expected \"auto\" or a gain range index 0-7%s", NULL);
            p->detector.gain = (int)json_integer_value(g);
        }
        if ((rc = gn_jv_num(v, d, "$.detector", "integration_s", 1e-5, 10, 1e-3, &p->detector.integ)) ||
            (rc = gn_jv_num(v, d, "$.detector", "rate_hz", 1, 100000, 1000, &p->detector.rate_hz)))
            return rc;
    }
    p->scan.rate_hz = p->detector.rate_hz;
    if ((rc = parse_cadence(v, root, "dark", &p->dark, 3600, 0, 200)) ||
        (rc = parse_reference(v, root, p)))
        return rc;
    /* lamp */
    p->warmup_s = 900;
    json_t *l = json_object_get(root, "lamp");
    if (l) {
        static const char *const lkeys[] = {"warmup_s", NULL};
        if ((rc = gn_jv_known(v, l, "$.lamp", lkeys)) ||
            (rc = gn_jv_num(v, l, "$.lamp", "warmup_s", 0, 86400, 900, &p->warmup_s)))
            return rc;
    }
    const char *start;
    p->start_at = NAN;
    if ((rc = gn_jv_str(v, root, "$", "start_at", 0, &start)))
        return rc;
    if (start) {
        long long t;
        gn_err te;
        gn_err_clear(&te);
        if (gn_proto_parse_utc(start, &t, &te))
            return gn_jv_fail(v, "$.start_at", "%s", te.msg);
        p->start_at = (double)t;
    }
    /* limits */
    p->max_hours = 0, p->lamp_band = 0.05, p->monitor_drift = 0.02;
    json_t *lim = json_object_get(root, "limits");
    if (lim) {
        static const char *const likeys[] = {"max_hours", "lamp_band", "monitor_drift", NULL};
        if ((rc = gn_jv_known(v, lim, "$.limits", likeys)) ||
            (rc = gn_jv_num(v, lim, "$.limits", "max_hours", 0, 24 * 30, 0, &p->max_hours)) ||
            (rc = gn_jv_num(v, lim, "$.limits", "lamp_band", 1e-4, 1, 0.05, &p->lamp_band)) ||
            (rc = gn_jv_num(v, lim, "$.limits", "monitor_drift", 1e-4, 1, 0.02, &p->monitor_drift)))
            return rc;
    }
    /* on_fault */
    p->on_fault[GN_FC_LAMP] = GN_ACT_SUSPEND;
    p->on_fault[GN_FC_DRIFT] = GN_ACT_SUSPEND;
    p->on_fault[GN_FC_SATURATION] = GN_ACT_FLAG;
    p->on_fault[GN_FC_DEVICE] = GN_ACT_SUSPEND;
    json_t *of = json_object_get(root, "on_fault");
    if (of) {
        static const char *const okeys[] = {"lamp", "drift", "saturation", "device", NULL};
        if ((rc = gn_jv_known(v, of, "$.on_fault", okeys)))
            return rc;
        for (int k = 0; k < GN_FC_N; k++)
            if ((rc = gn_jv_enum(v, of, "$.on_fault", okeys[k], act_names, p->on_fault[k],
                                 &p->on_fault[k])))
                return rc;
    }
    const char *comment;
    return gn_jv_str(v, root, "$", "comment", 0, &comment);
}

int gn_plan_parse(gn_plan *p, const char *text, size_t len, const char *name, gn_err *e)
{
    memset(p, 0, sizeof *p);
    gn_jv v = {name, e};
    json_error_t je;
    json_t *root = json_loadb(text, len, JSON_REJECT_DUPLICATES, &je);
    if (!root)
        return gn_err_set(e, GN_EFORMAT, "%s:%d:%d: %s", name, je.line, je.column, je.text);
    int rc = json_is_object(root) ? parse_root(p, root, &v)
                                  : gn_jv_fail(&v, "$", "expected a JSON object%s", NULL);
    if (!rc && !(p->json = json_dumps(root, JSON_COMPACT | JSON_SORT_KEYS)))
        rc = gn_err_set(e, GN_ENOMEM, "%s: out of memory", name);
    json_decref(root);
    if (rc)
        gn_plan_free(p);
    return rc;
}

int gn_plan_load(gn_plan *p, const char *path, gn_err *e)
{
    memset(p, 0, sizeof *p);
    gn_err oe;
    gn_err_clear(&oe);
    FILE *f = gn_fopen_regular(path, &oe);
    if (!f)
        return gn_err_set(e, oe.code, "plan %s", oe.msg);
    char *buf = NULL;
    size_t len = 0, cap = 0;
    for (;;) {
        if (len + 65536 > cap) {
            cap = cap ? 2 * cap : 65536 * 2;
            if (cap > (16u << 20)) {
                free(buf);
                fclose(f);
                return gn_err_set(e, GN_EFORMAT, "%s: plan larger than 16 MiB", path);
            }
            char *nb = realloc(buf, cap);
            if (!nb) {
                free(buf);
                fclose(f);
                return gn_err_set(e, GN_ENOMEM, "%s: out of memory", path);
            }
            buf = nb;
        }
        size_t got = fread(buf + len, 1, cap - len, f);
        len += got;
        if (got == 0)
            break;
    }
    int err = ferror(f);
    fclose(f);
    int rc = err ? gn_err_set(e, GN_EIO, "%s: read error", path) : gn_plan_parse(p, buf, len, path, e);
    free(buf);
    return rc;
}

void gn_plan_free(gn_plan *p)
{
    free(p->incident);
    free(p->incident_path);
    free(p->json);
    memset(p, 0, sizeof *p);
}
