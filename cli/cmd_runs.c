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

static json_t *run_json(const gn_run_info *ri)
{
    return json_pack("{s:I,s:s,s:s,s:s,s:s,s:s,s:I,s:I}", "id", (json_int_t)ri->id, "uuid",
                     ri->uuid, "created", ri->created, "origin", ri->origin, "state", ri->state,
                     "sample_name", ri->sample_name, "streams", (json_int_t)ri->streams,
                     "samples", (json_int_t)ri->samples);
}

static int print_run(void *ctx, const gn_run_info *ri)
{
    json_t *arr = ctx;
    if (arr)
        json_array_append_new(arr, run_json(ri));
    else
        printf("%-5lld %-10s %-7s %7lld %10lld  %s  %s\n", (long long)ri->id, ri->state,
               ri->origin, (long long)ri->streams, (long long)ri->samples, ri->created,
               ri->sample_name);
    return 0;
}

static void print_json(json_t *v)
{
    char *txt = json_dumps(v, JSON_COMPACT);
    puts(txt);
    free(txt);
    json_decref(v);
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
        print_json(json_pack("{s:o}", "runs", arr));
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
        json_t *o = json_pack("{s:I,s:s,s:f,s:f,s:s,s:s,s:I,s:I}", "stream", (json_int_t)si->id,
                              "kind", si->kind, "theta_i", si->theta_i, "phi_i", si->phi_i,
                              "hemisphere", hemi, "quantity", si->quantity, "samples",
                              (json_int_t)r.n, "negative", (json_int_t)r.negative);
        if (r.n) {
            json_object_set_new(o, "min", json_real(r.lo));
            json_object_set_new(o, "max", json_real(r.hi));
            json_object_set_new(o, "mean", json_real(mean));
        }
        json_array_append_new(c->arr, o);
    } else {
        printf("%-6lld %-8s %8.3f %8.3f  %s  %-5s %8lld %12.5g %12.5g %12.5g %8lld\n",
               (long long)si->id, si->kind, si->theta_i, si->phi_i, hemi, si->quantity, r.n,
               r.lo, r.hi, mean, r.negative);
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
        printf("run %lld  %s  origin %s  state %s  sample \"%s\"  %lld streams, %lld samples\n",
               run, ri.uuid, ri.origin, ri.state, ri.sample_name, (long long)ri.streams,
               (long long)ri.samples);
        printf("%-6s %-8s %8s %8s  %s  %-5s %8s %12s %12s %12s %8s\n", "STREAM", "KIND",
               "THETA_I", "PHI_I", "H", "QTY", "SAMPLES", "MIN", "MAX", "MEAN", "NEG");
    }
    if ((rc = gn_store_streams(s, run, show_stream, &c, &e)))
        goto fail;
    gn_store_close(s);
    if (json) {
        json_t *o = run_json(&ri);
        json_object_set_new(o, "stream_list", c.arr);
        print_json(o);
    }
    return 0;
fail:
    json_decref(c.arr);
    gn_store_close(s);
    return cli_fail("show", &e);
}
