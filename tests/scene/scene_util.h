/* scene_util.h — what the `gonio process --scene` tests share: running the binary with
 * --json (the stages printed to stderr), artifact rows counted with SQL, files looked for
 * on disk, and the tree XML read with libxml2's DOM (no gonio code) into the facts the
 * tests compare with counts and names written by hand. */
#ifndef GN_SCENE_UTIL_H
#define GN_SCENE_UTIL_H

#include "check.h"
#include "cli_run.h"
#include "capture.h"

#include <jansson.h>
#include <libxml/parser.h>
#include <libxml/tree.h>
#include <sqlite3.h>
#include <stdio.h>
#include <sys/stat.h>
#include <unistd.h>

static cli_result r;

static inline long long sql_int(const char *db, const char *sql)
{
    sqlite3 *h = NULL;
    long long v = -1;
    if (sqlite3_open_v2(db, &h, SQLITE_OPEN_READONLY, NULL) == SQLITE_OK) {
        sqlite3_stmt *st = NULL;
        if (sqlite3_prepare_v2(h, sql, -1, &st, NULL) == SQLITE_OK &&
            sqlite3_step(st) == SQLITE_ROW)
            v = sqlite3_column_int64(st, 0);
        sqlite3_finalize(st);
    }
    sqlite3_close(h);
    return v;
}

static inline long long rows(const char *db, long long run, const char *stage)
{
    char sql[256];
    if (stage)
        snprintf(sql, sizeof sql, "SELECT count(*) FROM artifact WHERE run_id=%lld AND stage='%s'",
                 run, stage);
    else
        snprintf(sql, sizeof sql, "SELECT count(*) FROM artifact WHERE run_id=%lld", run);
    return sql_int(db, sql);
}

static inline void write_file(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    if (f) {
        fputs(text, f);
        fclose(f);
    }
}

static inline int exists(const char *dir, const char *name)
{
    char p[1024];
    snprintf(p, sizeof p, "%s/%s", dir, name);
    struct stat st;
    return stat(p, &st) == 0;
}

static inline json_t *process(const char *tmp, const char *args)
{
    cli_run(&r, tmp, "process %s --json", args);
    if (r.status != 0) {
        fprintf(stderr, "gonio process %s: exit %d: %s\n", args, r.status, r.err);
        return NULL;
    }
    json_error_t je;
    json_t *o = json_loads(r.out, 0, &je);
    if (!o)
        fprintf(stderr, "gonio process %s: bad JSON: %s\n%s\n", args, je.text, r.out);
    size_t k;
    json_t *s;
    json_array_foreach(json_object_get(o, "stages"), k, s)
    {
        fprintf(stderr, "  %-9s %-10s %7.2f s  %s\n", json_string_value(json_object_get(s, "name")),
                json_string_value(json_object_get(s, "status")),
                json_number_value(json_object_get(s, "wall_s")),
                json_string_value(json_object_get(s, "figure")));
    }
    return o;
}

static inline json_t *stage_of(json_t *o, const char *name)
{
    size_t k;
    json_t *s;
    json_array_foreach(json_object_get(o, "stages"), k, s)
    {
        const char *n = json_string_value(json_object_get(s, "name"));
        if (n && strcmp(n, name) == 0)
            return s;
    }
    return NULL;
}

static inline const char *status_of(json_t *o, const char *name)
{
    const char *s = o ? json_string_value(json_object_get(stage_of(o, name), "status")) : NULL;
    return s ? s : "?";
}

/* What the tree XML holds, read with libxml2's DOM (no gonio code). */
typedef struct xml_facts {
    int blocks;       /* WavelengthData elements */
    char dirs[8][64]; /* their WavelengthDataDirection texts */
    int tt3, tt4;     /* IncidentDataStructure texts seen */
    int ok;
} xml_facts;

static inline void walk(xmlNode *n, xml_facts *f)
{
    for (; n; n = n->next) {
        if (n->type != XML_ELEMENT_NODE)
            continue;
        const char *name = (const char *)n->name;
        if (strcmp(name, "WavelengthData") == 0)
            f->blocks++;
        if (strcmp(name, "WavelengthDataDirection") == 0 ||
            strcmp(name, "IncidentDataStructure") == 0) {
            xmlChar *t = xmlNodeGetContent(n);
            if (strcmp(name, "IncidentDataStructure") == 0) {
                f->tt3 += strcmp((const char *)t, "TensorTree3") == 0;
                f->tt4 += strcmp((const char *)t, "TensorTree4") == 0;
            } else if (f->blocks >= 1 && f->blocks <= 8)
                snprintf(f->dirs[f->blocks - 1], sizeof f->dirs[0], "%s", (const char *)t);
            xmlFree(t);
        }
        walk(n->children, f);
    }
}

static inline xml_facts read_xml(const char *path)
{
    xml_facts f;
    memset(&f, 0, sizeof f);
    xmlDoc *d = xmlReadFile(path, NULL, XML_PARSE_NONET);
    if (!d) {
        fprintf(stderr, "%s: not XML\n", path);
        return f;
    }
    f.ok = 1;
    walk(xmlDocGetRootElement(d), &f);
    xmlFreeDoc(d);
    return f;
}

/* A capture of the walter-iso-like sample, light from the front at θi 30° and 60° on a
 * 3° × 6° grid: both 1 reflection and transmission, 0 reflection only. */
static inline long long scene_capture(const char *db, int both, gn_walter *m)
{
    gn_err e;
    gn_err_clear(&e);
    CHECK(gn_walter_init(m, &cap_walter_params, &e) == 0);
    static const double ti[] = {30, 60};
    cap_spec sp;
    cap_defaults(&sp);
    sp.model = m;
    sp.n_inc = 2;
    sp.theta_i = ti;
    sp.both = both;
    sp.dtheta = 3;
    sp.dphi = 6;
    sp.ref_every = 10;
    sp.dark_every = 15;
    cap_out co;
    CHECK(cap_build(db, &sp, &co) == 0);
    return co.run;
}

#endif
