/* scene.c — the scene spec (post.h): SCENE.json names what a scene uses of a material —
 * its components, colour, the held-out error the representation must reach and the
 * renderers it is exported to — so that `gonio process --scene` computes and keeps only
 * that. Read strictly like the plans: duplicate keys, unknown keys, wrong types, empty or
 * repeated lists are errors naming the file and the JSON path ("window.json:
 * $.components[1]: expected one of r_front, r_back, t_front, t_back, found \"tf\""). */
#include "post.h"

#include <errno.h>
#include <jansson.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *const comp_names[4] = {"r_front", "r_back", "t_front", "t_back"};
static const char *const renderer_names[4] = {"radiance", "mitsuba", "pbrt", "gltf"};

const char *gn_scene_component_name(gn_part p)
{
    return (p >= GN_PART_RF && p <= GN_PART_TB) ? comp_names[p] : "?";
}

/* "file: path: what" */
static int fail(gn_err *e, const char *file, const char *path, const char *fmt, const char *a)
{
    char msg[256];
    snprintf(msg, sizeof msg, fmt, a ? a : "");
    return gn_err_set(e, GN_EFORMAT, "%s: %s: %s", file, path, msg);
}

/* An optional string field copied into buf (n bytes with the NUL). */
static int opt_str(json_t *root, const char *file, const char *key, char *buf, size_t n, gn_err *e)
{
    buf[0] = 0;
    json_t *v = json_object_get(root, key);
    char path[64];
    snprintf(path, sizeof path, "$.%s", key);
    if (!v)
        return 0;
    if (!json_is_string(v))
        return fail(e, file, path, "expected a string%s", NULL);
    if (json_string_length(v) >= n) {
        char lim[64];
        snprintf(lim, sizeof lim, "%zu", n - 1);
        return fail(e, file, path, "expected a string of at most %s bytes", lim);
    }
    memcpy(buf, json_string_value(v), json_string_length(v) + 1);
    return 0;
}

/* A required non-empty array of distinct names out of names[4]: bit k set in *mask for
 * names[k], index[k] its position. what: "component" or "renderer". */
static int name_list(json_t *root, const char *file, const char *key, const char *const *names,
                     const char *what, unsigned *mask, int index[4], gn_err *e)
{
    *mask = 0;
    for (int k = 0; k < 4; k++)
        index[k] = -1;
    char path[64], sub[128], list[128] = "";
    snprintf(path, sizeof path, "$.%s", key);
    for (int k = 0; k < 4; k++) {
        strncat(list, k ? ", " : "", sizeof list - strlen(list) - 1);
        strncat(list, names[k], sizeof list - strlen(list) - 1);
    }
    json_t *a = json_object_get(root, key);
    if (!a) {
        char m[256];
        snprintf(m, sizeof m, "required list of %ss missing (any of %s)", what, list);
        return fail(e, file, path, "%s", m);
    }
    if (!json_is_array(a)) {
        char m[256];
        snprintf(m, sizeof m, "expected an array of %ss (any of %s)", what, list);
        return fail(e, file, path, "%s", m);
    }
    if (json_array_size(a) == 0)
        return fail(e, file, path, "expected at least one %s", what);
    size_t i;
    json_t *v;
    json_array_foreach(a, i, v)
    {
        snprintf(sub, sizeof sub, "%s[%zu]", path, i);
        if (!json_is_string(v))
            return fail(e, file, sub, "expected a string (one of %s)", list);
        const char *s = json_string_value(v);
        int k = 0;
        while (k < 4 && strcmp(names[k], s) != 0)
            k++;
        if (k == 4) {
            char m[256];
            snprintf(m, sizeof m, "expected one of %s, found \"%.40s\"", list, s);
            return fail(e, file, sub, "%s", m);
        }
        if (*mask & (1u << k)) {
            char m[256];
            snprintf(m, sizeof m, "%s listed twice (first at %s[%d])", s, path, index[k]);
            return fail(e, file, sub, "%s", m);
        }
        *mask |= 1u << k;
        index[k] = (int)i;
    }
    return 0;
}

/* The duplicate-key error of jansson as "file: $.key: duplicate key (line L)"; a
 * duplicate inside a nested value (never valid in a scene) names the line only. */
static int duplicate(const char *file, const char *text, size_t len, const json_error_t *je,
                     gn_err *e)
{
    json_error_t je2;
    json_t *loose = json_loadb(text, len, 0, &je2);
    /* jansson: "duplicate object key near '"KEY"'" */
    const char *q = strstr(je->text, "near '\"");
    char key[64] = "";
    if (q) {
        q += 7;
        size_t n = 0;
        while (q[n] && q[n] != '"' && n + 1 < sizeof key)
            n++;
        memcpy(key, q, n);
        key[n] = 0;
    }
    char path[80], m[96];
    snprintf(m, sizeof m, "duplicate key (line %d, column %d)", je->line, je->column);
    int top = key[0] && json_is_object(loose) && json_object_get(loose, key);
    json_decref(loose);
    if (top)
        snprintf(path, sizeof path, "$.%s", key);
    else
        snprintf(path, sizeof path, "$");
    if (!top && key[0])
        snprintf(m, sizeof m, "duplicate key \"%.30s\" in a nested object (line %d)", key,
                 je->line);
    return fail(e, file, path, "%s", m);
}

int gn_scene_parse(const char *file, const char *text, size_t len, gn_scene *s, gn_err *e)
{
    memset(s, 0, sizeof *s);
    snprintf(s->file, sizeof s->file, "%s", file);
    json_error_t je;
    json_t *root = json_loadb(text, len, JSON_REJECT_DUPLICATES, &je);
    if (!root) {
        if (json_error_code(&je) == json_error_duplicate_key)
            return duplicate(file, text, len, &je, e);
        return gn_err_set(e, GN_EFORMAT, "%s:%d:%d: %s", file, je.line, je.column, je.text);
    }
    static const char *const known[] = {"name",         "comment",   "components",     "colour",
                                        "error_budget", "renderers", "max_tree_bytes", NULL};
    int rc = 0;
    if (!json_is_object(root))
        rc = fail(e, file, "$", "expected a JSON object%s", NULL);
    const char *k;
    json_t *v;
    if (!rc)
        json_object_foreach(root, k, v)
        {
            int ok = 0;
            for (int j = 0; known[j]; j++)
                ok |= strcmp(known[j], k) == 0;
            if (!ok) {
                char path[96];
                snprintf(path, sizeof path, "$.%.64s", k);
                rc = fail(e, file, path,
                          "unknown key (known: name, comment, components, colour, error_budget, "
                          "renderers, max_tree_bytes)%s",
                          NULL);
                break;
            }
        }
    if (!rc)
        rc = opt_str(root, file, "name", s->name, sizeof s->name, e);
    if (!rc)
        rc = opt_str(root, file, "comment", s->comment, sizeof s->comment, e);
    if (!rc)
        rc = name_list(root, file, "components", comp_names, "component", &s->components,
                       s->component_index, e);
    if (!rc) {
        json_t *c = json_object_get(root, "colour");
        if (!c)
            rc = fail(e, file, "$.colour", "required string missing (\"Y\" or \"XYZ\")%s", NULL);
        else if (!json_is_string(c))
            rc = fail(e, file, "$.colour", "expected a string (\"Y\" or \"XYZ\")%s", NULL);
        else if (strcmp(json_string_value(c), "Y") == 0)
            s->colour = GN_SCENE_Y;
        else if (strcmp(json_string_value(c), "XYZ") == 0)
            s->colour = GN_SCENE_XYZ;
        else
            rc = fail(e, file, "$.colour", "expected \"Y\" or \"XYZ\", found \"%.40s\"",
                      json_string_value(c));
    }
    if (!rc) {
        json_t *b = json_object_get(root, "error_budget");
        if (!b)
            rc = fail(e, file, "$.error_budget",
                      "required number missing (held-out relative RMS in (0, 1])%s", NULL);
        else if (!json_is_number(b))
            rc = fail(e, file, "$.error_budget",
                      "expected a number (held-out relative RMS in (0, 1])%s", NULL);
        else {
            double d = json_number_value(b);
            if (!(d > 0 && d <= 1)) {
                char f[48];
                snprintf(f, sizeof f, "%g", d);
                rc = fail(e, file, "$.error_budget", "expected a number in (0, 1], found %s", f);
            } else
                s->error_budget = d;
        }
    }
    if (!rc) {
        json_t *b = json_object_get(root, "max_tree_bytes");
        if (b && !json_is_integer(b))
            rc = fail(e, file, "$.max_tree_bytes",
                      "expected an integer (bytes per tree component, 10000 to 1000000000)%s",
                      NULL);
        else if (b) {
            json_int_t v = json_integer_value(b);
            if (v < 10000 || v > 1000000000) {
                char f[48];
                snprintf(f, sizeof f, "%lld", (long long)v);
                rc = fail(e, file, "$.max_tree_bytes",
                          "expected an integer from 10000 to 1000000000, found %s", f);
            } else
                s->max_tree_bytes = (size_t)v;
        }
    }
    int rindex[4];
    if (!rc)
        rc = name_list(root, file, "renderers", renderer_names, "renderer", &s->renderers, rindex,
                       e);
    json_decref(root);
    return rc;
}

int gn_scene_load(const char *path, gn_scene *s, gn_err *e)
{
    memset(s, 0, sizeof *s);
    FILE *f = fopen(path, "rb");
    if (!f)
        return gn_err_set(e, errno == ENOENT ? GN_ENOTFOUND : GN_EIO, "%s: cannot open: %s", path,
                          strerror(errno));
    size_t cap = 4096, n = 0;
    char *buf = malloc(cap);
    int rc = 0;
    while (buf && !rc) {
        if (n == cap) {
            if (cap >= (1u << 20)) {
                rc = gn_err_set(e, GN_EFORMAT, "%s: larger than 1 MiB: not a scene spec", path);
                break;
            }
            char *nb = realloc(buf, cap * 2);
            if (!nb)
                break;
            buf = nb, cap *= 2;
        }
        size_t got = fread(buf + n, 1, cap - n, f);
        n += got;
        if (got == 0) {
            if (ferror(f))
                rc = gn_err_set(e, GN_EIO, "%s: read error", path);
            break;
        }
    }
    fclose(f);
    if (!buf)
        return gn_err_set(e, GN_ENOMEM, "%s: out of memory", path);
    if (!rc)
        rc = gn_scene_parse(path, buf, n, s, e);
    free(buf);
    return rc;
}

int gn_scene_check(const gn_scene *s, unsigned measured, int64_t run, gn_err *e)
{
    if (s->colour == GN_SCENE_XYZ && !(measured & GN_SCENE_MEASURED_3CH))
        return gn_err_set(e, GN_EINVAL,
                          "%s: $.colour: XYZ: run %lld measured luminance (Y) only (one channel "
                          "per stream; use \"Y\")",
                          s->file, (long long)run);
    if (s->colour == GN_SCENE_XYZ)
        return gn_err_set(e, GN_EINVAL,
                          "%s: $.colour: XYZ: run %lld has 3-channel streams, but its "
                          "normalised BSDF is luminance (Y) only (the normaliser keeps one "
                          "channel; use \"Y\")",
                          s->file, (long long)run);
    int first = -1;
    for (int p = 0; p < 4; p++)
        if ((s->components & (1u << p)) && !(measured & (1u << p)) &&
            (first < 0 || s->component_index[p] < s->component_index[first]))
            first = p;
    if (first < 0)
        return 0;
    unsigned r = (1u << GN_PART_RF) | (1u << GN_PART_RB);
    unsigned t = (1u << GN_PART_TF) | (1u << GN_PART_TB);
    int is_t = first == GN_PART_TF || first == GN_PART_TB;
    const char *what;
    if (!(measured & (is_t ? t : r)))
        what = is_t ? "no transmission" : "no reflection";
    else if (first == GN_PART_RF)
        what = "no reflection with light on the front side";
    else if (first == GN_PART_RB)
        what = "no reflection with light on the back side";
    else if (first == GN_PART_TF)
        what = "no transmission with light on the front side";
    else
        what = "no transmission with light on the back side";
    return gn_err_set(e, GN_EINVAL, "%s: $.components[%d]: %s: run %lld measured %s", s->file,
                      s->component_index[first], comp_names[first], (long long)run, what);
}
