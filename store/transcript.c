/* transcript.c — the device transcript of a run (DESIGN.md §5): every exchange the
 * recording wrapper (drivers/record.c) saw, appended in call order, read back in the same
 * order for `gonio replay` (drivers/replay.c). The store keeps the texts as given; what
 * they mean is drivers/xjson.h's business. */
#include "store_int.h"

#include "drivers.h"

#include <sqlite3.h>

int gn_store_transcript_add(gn_store *s, int64_t run, const gn_xrec *x, size_t n, gn_err *e)
{
    if (n == 0)
        return 0;
    /* A savepoint makes the call all-or-nothing inside an open transaction too; it is
     * taken after any samples the writer put, so rolling back to it keeps those. */
    int own = !s->in_txn;
    int rc = own ? gn_store_begin(s, e) : 0;
    if (rc)
        return rc;
    if (sqlite3_exec(s->db, "SAVEPOINT transcript_add", NULL, NULL, NULL) != SQLITE_OK) {
        rc = gn_store_fail(s, "add transcript", e);
        if (own)
            gn_store_rollback(s);
        return rc;
    }
    sqlite3_stmt *st = NULL;
    if (sqlite3_prepare_v2(s->db,
                           "INSERT INTO transcript(run_id,t,device,op,request,response,rc,t_end) "
                           "VALUES(?,?,?,?,?,?,?,?)",
                           -1, &st, NULL) != SQLITE_OK)
        rc = gn_store_fail(s, "add transcript", e);
    for (size_t k = 0; !rc && k < n; k++) {
        if (!x[k].device || !x[k].op || !x[k].request || !x[k].response) {
            rc = gn_err_set(e, GN_EINVAL, "add transcript: record %zu: a field is missing", k);
            break;
        }
        sqlite3_reset(st);
        sqlite3_bind_int64(st, 1, run);
        sqlite3_bind_double(st, 2, x[k].t);
        sqlite3_bind_text(st, 3, x[k].device, -1, SQLITE_STATIC);
        sqlite3_bind_text(st, 4, x[k].op, -1, SQLITE_STATIC);
        sqlite3_bind_text(st, 5, x[k].request, -1, SQLITE_STATIC);
        sqlite3_bind_text(st, 6, x[k].response, -1, SQLITE_STATIC);
        sqlite3_bind_int(st, 7, x[k].rc);
        if (x[k].t_end >= x[k].t)
            sqlite3_bind_double(st, 8, x[k].t_end);
        else
            sqlite3_bind_null(st, 8);
        if (sqlite3_step(st) != SQLITE_DONE)
            rc = gn_store_fail(s, "add transcript", e);
    }
    sqlite3_finalize(st);
    if (rc) {
        sqlite3_exec(s->db, "ROLLBACK TO transcript_add; RELEASE transcript_add", NULL, NULL, NULL);
        if (own)
            gn_store_rollback(s);
        return rc;
    }
    if (sqlite3_exec(s->db, "RELEASE transcript_add", NULL, NULL, NULL) != SQLITE_OK) {
        rc = gn_store_fail(s, "add transcript", e);
        if (own)
            gn_store_rollback(s);
        return rc;
    }
    return own ? gn_store_commit(s, e) : 0;
}

int gn_store_transcript_each(gn_store *s, int64_t run, int (*fn)(void *ctx, const gn_xrec *x),
                             void *ctx, gn_err *e)
{
    sqlite3_stmt *st = NULL;
    if (sqlite3_prepare_v2(s->db,
                           "SELECT t,device,op,request,response,rc,t_end FROM transcript "
                           "WHERE run_id=? ORDER BY seq",
                           -1, &st, NULL) != SQLITE_OK)
        return gn_store_fail(s, "read transcript", e);
    sqlite3_bind_int64(st, 1, run);
    int rc = 0, step;
    while ((step = sqlite3_step(st)) == SQLITE_ROW) {
        gn_xrec x;
        x.t = sqlite3_column_double(st, 0);
        x.device = (const char *)sqlite3_column_text(st, 1);
        x.op = (const char *)sqlite3_column_text(st, 2);
        x.request = (const char *)sqlite3_column_text(st, 3);
        x.response = (const char *)sqlite3_column_text(st, 4);
        x.rc = sqlite3_column_int(st, 5);
        x.t_end = sqlite3_column_type(st, 6) == SQLITE_NULL ? x.t : sqlite3_column_double(st, 6);
        if ((rc = fn(ctx, &x)))
            break;
    }
    if (!rc && step != SQLITE_DONE)
        rc = gn_store_fail(s, "read transcript", e);
    sqlite3_finalize(st);
    return rc;
}

int gn_store_transcript_count(gn_store *s, int64_t run, int64_t *n, gn_err *e)
{
    sqlite3_stmt *st = NULL;
    if (sqlite3_prepare_v2(s->db, "SELECT count(*) FROM transcript WHERE run_id=?", -1, &st,
                           NULL) != SQLITE_OK)
        return gn_store_fail(s, "count transcript", e);
    sqlite3_bind_int64(st, 1, run);
    int rc = 0;
    if (sqlite3_step(st) == SQLITE_ROW)
        *n = sqlite3_column_int64(st, 0);
    else
        rc = gn_store_fail(s, "count transcript", e);
    sqlite3_finalize(st);
    return rc;
}
