/* cmd_import.c — `gonio import mountain FILES... --db DB`: every file becomes one stream of
 * a new run, with its whole header kept; the import lands in one transaction, so a bad
 * line anywhere leaves the database as it was, and a database the refused import would
 * have created is removed again. */
#include "cli.h"
#include "pabopto.h"
#include "store.h"

#include <errno.h>
#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static const char usage_text[] =
    "usage: gonio import mountain FILES... --db DB [--json]\n"
    "  Read pab-opto Mountain files (one incident direction and hemisphere each) into a\n"
    "  new run of the session database DB (created if missing). Prints the run id.\n"
    "  --json   print {\"run\", \"streams\", \"samples\"} instead\n";

static const char *quantity_name(const gn_pab_header *h)
{
    return h->quantity == GN_PAB_RAW ? "raw" : gn_pab_quantity_name(h->quantity);
}

/* The header as a JSON array of [key, value] pairs (malloc'd text). */
static char *header_json(const gn_pab_header *h)
{
    json_t *a = json_array();
    for (size_t k = 0; k < h->nkeys; k++)
        json_array_append_new(a, json_pack("[ss]", h->keys[k].key, h->keys[k].value));
    char *s = json_dumps(a, JSON_COMPACT);
    json_decref(a);
    return s;
}

/* Import one file as a stream of run. Adds its sample count to *samples. */
static int import_file(gn_store *s, gn_writer *w, int64_t run, const char *path,
                       long long *samples, gn_err *e)
{
    gn_pab_reader *r = NULL;
    int rc = gn_pab_open(&r, path, e);
    if (rc)
        return rc;
    const gn_pab_header *h = gn_pab_header_get(r);
    gn_pab_sample ps;
    rc = gn_pab_next(r, &ps, e);
    if (rc == 0)
        rc = gn_err_set(e, GN_EFORMAT, "%s: no data lines", path);
    if (rc < 0) {
        gn_pab_close(r);
        return rc;
    }
    char *hj = header_json(h);
    gn_stream_new sn = {
        .run = run,
        .kind = "primary",
        .theta_i = h->theta_i,
        .phi_i = h->phi_i,
        .hemisphere = gn_pab_hemisphere(r),
        .quantity = quantity_name(h),
        .unit = h->unit,
        .channels = h->channels,
        .upphi = h->upphi,
        .normalised = h->normalised,
        .source = path,
        .header_json = hj,
    };
    int64_t stream = 0;
    rc = gn_store_stream_create(s, &sn, &stream, e);
    free(hj);
    if (rc) {
        gn_pab_close(r);
        return rc;
    }
    gn_sample x;
    gn_sample_init(&x);
    x.stream = stream;
    do {
        x.theta = ps.theta;
        x.phi = ps.phi;
        x.v[0] = ps.v[0];
        x.v[1] = h->channels == 3 ? ps.v[1] : NAN;
        x.v[2] = h->channels == 3 ? ps.v[2] : NAN;
        if ((rc = gn_writer_put(w, &x, NULL, e)))
            break;
        (*samples)++;
    } while ((rc = gn_pab_next(r, &ps, e)) == 1);
    gn_pab_close(r);
    return rc < 0 ? rc : 0;
}

/* Remove the database file db and its SQLite companions (after a refused import that
 * created it). */
static void remove_db(const char *db)
{
    static const char *const suffix[] = {"", "-wal", "-shm", "-journal"};
    for (size_t k = 0; k < sizeof suffix / sizeof suffix[0]; k++) {
        size_t n = strlen(db) + strlen(suffix[k]) + 1;
        char *p = malloc(n);
        if (!p)
            return;
        snprintf(p, n, "%s%s", db, suffix[k]);
        unlink(p);
        free(p);
    }
}

int cmd_import(int argc, char **argv)
{
    const char *db = NULL;
    int json = 0;
    cli_opt opts[] = {CLI_VAL("db", &db), CLI_FLAG("json", &json)};
    const char **pos = calloc((size_t)argc + 1, sizeof *pos);
    int npos = 0;
    int rc = cli_parse(argc, argv, 2, opts, 2, pos, argc, &npos, usage_text);
    if (rc) {
        free(pos);
        return rc;
    }
    if (npos < 1 || strcmp(pos[0], "mountain") != 0) {
        free(pos);
        return cli_usage("import", usage_text,
                         npos < 1 ? "missing format (mountain)" : "unknown format");
    }
    if (npos < 2 || !db) {
        free(pos);
        return cli_usage("import", usage_text, npos < 2 ? "no files given" : "--db is required");
    }
    gn_err e;
    gn_err_clear(&e);
    gn_store *s = NULL;
    gn_writer *w = NULL;
    int64_t run = 0;
    long long samples = 0;
    /* Sample name and label of the run: from the first file's header (read before the
     * database is touched). */
    gn_pab_reader *first = NULL;
    struct stat dbst;
    int created = stat(db, &dbst) != 0 && errno == ENOENT;
    if ((rc = gn_pab_open(&first, pos[1], &e)))
        goto out;
    if ((rc = gn_store_open(&s, db, GN_STORE_RW, &e))) {
        gn_pab_close(first);
        goto out;
    }
    const gn_pab_header *h0 = gn_pab_header_get(first);
    json_t *meta = json_pack("{s:i}", "files", npos - 1);
    char *meta_s = json_dumps(meta, JSON_COMPACT);
    json_decref(meta);
    gn_run_new rn = {.origin = "import",
                     .sample_name = h0->sample_name,
                     .sample_label = h0->sample_label,
                     .meta_json = meta_s,
                     .state = "done"};
    if (!(rc = gn_store_begin(s, &e)))
        rc = gn_store_run_create(s, &rn, &run, &e);
    free(meta_s);
    gn_pab_close(first);
    if (rc || (rc = gn_writer_open(&w, s, 0, &e)))
        goto out;
    for (int k = 1; k < npos && !rc; k++)
        rc = import_file(s, w, run, pos[k], &samples, &e);
    if (!rc) /* index and exact counts, in the import's one transaction */
        rc = gn_store_run_finish(s, run, &e);
    if (!rc)
        rc = gn_writer_close(w, &e);
    else
        gn_writer_rollback(w), gn_writer_close(w, NULL);
    w = NULL;
out:
    free(pos);
    if (rc) {
        gn_store_close(s); /* rolls back whatever the failed import had written */
        if (created)
            remove_db(db);
        return cli_fail("import", &e);
    }
    gn_store_close(s);
    if (json)
        printf("{\"run\":%lld,\"streams\":%d,\"samples\":%lld}\n", (long long)run, npos - 1,
               samples);
    else
        printf("%lld\n", (long long)run);
    return 0;
}
