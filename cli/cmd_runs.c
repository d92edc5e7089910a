/* cmd_runs.c — `gonio runs --db DB` lists runs; `gonio show RUN --db DB` summarises one
 * run's streams (incident direction, hemisphere, quantity, sample count, value range). */
#include "cli.h"
#include "store.h"

#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char runs_usage[] =
    "usage: gonio runs --db DB [--json]\n"
    "       gonio runs [--socket S] [--json]\n"
    "  List the runs in the session database DB (or, without --db, goniod's): id, state,\n"
    "  origin, streams, samples, creation time (UTC) and sample name.\n";

static const char show_usage[] =
    "usage: gonio show RUN --db DB [--json]\n"
    "  Summarise run RUN: per stream its kind, incident direction (theta_i, phi_i),\n"
    "  hemisphere (r/t), quantity, sample count and value range.\n";

/* A JSON string of text read from the database, whatever its bytes: invalid UTF-8
 * becomes U+FFFD (json_string refuses it, and a NULL would drop the row or crash). */
static json_t *text_json(const char *s)
{
    char *c = gn_text_clean(s, GN_TEXT_JSON);
    json_t *v = c ? json_string(c) : NULL;
    free(c);
    return v ? v : json_string("");
}

/* The same text for the terminal: invalid bytes and control characters as \xNN. Prints
 * "?" only if out of memory. */
static void print_text(const char *fmt, const char *s)
{
    char *c = gn_text_clean(s, GN_TEXT_TERMINAL);
    printf(fmt, c ? c : "?");
    free(c);
}

static json_t *run_json(const gn_run_info *ri)
{
    return json_pack("{s:I,s:o,s:o,s:o,s:o,s:o,s:I,s:I}", "id", (json_int_t)ri->id, "uuid",
                     text_json(ri->uuid), "created", text_json(ri->created), "origin",
                     text_json(ri->origin), "state", text_json(ri->state), "sample_name",
                     text_json(ri->sample_name), "streams", (json_int_t)ri->streams,
                     "samples", (json_int_t)ri->samples);
}

static int print_run(void *ctx, const gn_run_info *ri)
{
    json_t *arr = ctx;
    if (arr) {
        json_t *o = run_json(ri);
        if (!o || json_array_append_new(arr, o))
            return GN_ENOMEM;
        return 0;
    }
    printf("%-5lld ", (long long)ri->id);
    print_text("%-10s ", ri->state);
    print_text("%-7s ", ri->origin);
    printf("%7lld %10lld  ", (long long)ri->streams, (long long)ri->samples);
    print_text("%s  ", ri->created);
    print_text("%s\n", ri->sample_name);
    return 0;
}

/* Print v on one line and release it; 1 (nothing printed) when v is NULL or cannot be
 * encoded. */
static int print_json(json_t *v)
{
    char *txt = v ? json_dumps(v, JSON_COMPACT) : NULL;
    if (txt)
        puts(txt);
    free(txt);
    json_decref(v);
    return txt ? 0 : 1;
}

/* Parse "--db DB [--json]" and any positional arguments; exactly npos_want of them. */
static int parse_common(int argc, char **argv, const char *usage, const char **db, int *json,
                        const char **pos, int npos_want)
{
    cli_opt opts[] = {CLI_VAL("db", db), CLI_FLAG("json", json)};
    const char *p[64];
    int npos = 0;
    int rc = cli_parse(argc, argv, 2, opts, 2, p, 64, &npos, usage);
    if (rc)
        return rc;
    if (npos != npos_want)
        return cli_usage(argv[1], usage, npos_want ? "expected one run id" : "unexpected argument");
    if (!*db)
        return cli_usage(argv[1], usage, "--db is required");
    for (int k = 0; k < npos; k++)
        pos[k] = p[k];
    return 0;
}

int cmd_runs(int argc, char **argv)
{
    int has_db = 0; /* without --db the daemon is asked */
    for (int k = 2; k < argc; k++)
        has_db |= strcmp(argv[k], "--db") == 0 || strncmp(argv[k], "--db=", 5) == 0;
    if (!has_db && !(argc > 2 && (strcmp(argv[2], "--help") == 0 || strcmp(argv[2], "-h") == 0)))
        return cmd_runs_daemon(argc, argv);
    const char *db = NULL;
    int json = 0;
    int rc = parse_common(argc, argv, runs_usage, &db, &json, NULL, 0);
    if (rc)
        return rc;
    gn_err e;
    gn_err_clear(&e);
    gn_store *s = NULL;
    json_t *arr = json ? json_array() : NULL;
    if (!json)
        printf("%-5s %-10s %-7s %7s %10s  %-24s  %s\n", "ID", "STATE", "ORIGIN", "STREAMS",
               "SAMPLES", "CREATED", "SAMPLE");
    if ((rc = gn_store_open(&s, db, GN_STORE_RDONLY, &e)) ||
        (rc = gn_store_runs(s, print_run, arr, &e))) {
        json_decref(arr);
        gn_store_close(s);
        return cli_fail("runs", &e);
    }
    gn_store_close(s);
    if (json)
        if (print_json(json_pack("{s:o}", "runs", arr))) {
            gn_err_set(&e, GN_ENOMEM, "%s: cannot encode the runs as JSON", db);
            return cli_fail("runs", &e);
        }
    return 0;
}

typedef struct range {
    double lo, hi, sum;
    long long n, negative;
} range;

static int add_range(void *ctx, const gn_sample *x)
{
    range *r = ctx;
    r->lo = fmin(r->lo, x->v[0]);
    r->hi = fmax(r->hi, x->v[0]);
    r->sum += x->v[0];
    r->n++;
    r->negative += x->v[0] < 0;
    return 0;
}

typedef struct show_ctx {
    gn_store *s;
    json_t *arr;
    gn_err *e;
} show_ctx;

static int show_stream(void *ctx, const gn_stream_info *si)
{
    show_ctx *c = ctx;
    range r = {INFINITY, -INFINITY, 0, 0, 0};
    int rc = gn_store_samples(c->s, si->id, add_range, &r, c->e);
    if (rc)
        return rc;
    double mean = r.n ? r.sum / (double)r.n : NAN;
    char hemi[2] = {(char)(si->hemisphere ? si->hemisphere : '-'), 0};
    if (c->arr) {
        json_t *o = json_pack("{s:I,s:o,s:f,s:f,s:o,s:o,s:I,s:I}", "stream", (json_int_t)si->id,
                              "kind", text_json(si->kind), "theta_i", si->theta_i, "phi_i",
                              si->phi_i, "hemisphere", text_json(hemi), "quantity",
                              text_json(si->quantity), "samples", (json_int_t)r.n, "negative",
                              (json_int_t)r.negative);
        if (!o)
            return gn_err_set(c->e, GN_ENOMEM, "stream %lld: out of memory", (long long)si->id);
        if (r.n) {
            json_object_set_new(o, "min", json_real(r.lo));
            json_object_set_new(o, "max", json_real(r.hi));
            json_object_set_new(o, "mean", json_real(mean));
        }
        json_array_append_new(c->arr, o);
    } else {
        printf("%-6lld ", (long long)si->id);
        print_text("%-8s ", si->kind);
        printf("%8.3f %8.3f  ", si->theta_i, si->phi_i);
        print_text("%s  ", hemi);
        print_text("%-5s ", si->quantity);
        printf("%8lld %12.5g %12.5g %12.5g %8lld\n", r.n, r.lo, r.hi, mean, r.negative);
    }
    return 0;
}

int cmd_show(int argc, char **argv)
{
    const char *db = NULL, *pos[1] = {NULL};
    int json = 0;
    int rc = parse_common(argc, argv, show_usage, &db, &json, pos, 1);
    if (rc)
        return rc;
    long long run;
    if (cli_run_id(pos[0], &run))
        return cli_usage("show", show_usage, "run id must be a positive integer");
    gn_err e;
    gn_err_clear(&e);
    gn_store *s = NULL;
    gn_run_info ri;
    show_ctx c = {NULL, json ? json_array() : NULL, &e};
    if ((rc = gn_store_open(&s, db, GN_STORE_RDONLY, &e)) ||
        (rc = gn_store_run_get(s, run, &ri, &e)))
        goto fail;
    c.s = s;
    if (!json) {
        printf("run %lld  ", run);
        print_text("%s  ", ri.uuid);
        print_text("origin %s  ", ri.origin);
        print_text("state %s  ", ri.state);
        print_text("sample \"%s\"  ", ri.sample_name);
        printf("%lld streams, %lld samples\n", (long long)ri.streams, (long long)ri.samples);
        printf("%-6s %-8s %8s %8s  %s  %-5s %8s %12s %12s %12s %8s\n", "STREAM", "KIND",
               "THETA_I", "PHI_I", "H", "QTY", "SAMPLES", "MIN", "MAX", "MEAN", "NEG");
    }
    if ((rc = gn_store_streams(s, run, show_stream, &c, &e)))
        goto fail;
    gn_store_close(s);
    if (json) {
        json_t *o = run_json(&ri);
        if (!o) {
            gn_err_set(&e, GN_ENOMEM, "run %lld: out of memory", run);
            goto fail;
        }
        json_object_set_new(o, "stream_list", c.arr);
        if (print_json(o)) {
            gn_err_set(&e, GN_ENOMEM, "run %lld: cannot encode as JSON", run);
            return cli_fail("show", &e);
        }
    }
    return 0;
fail:
    json_decref(c.arr);
    gn_store_close(s);
    return cli_fail("show", &e);
}
