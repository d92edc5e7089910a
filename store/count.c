/* count.c — how many samples a run or stream holds, and the work at the end of a run.
 * Counts come from stream_count, which triggers keep exact in the same transaction as
 * every sample insert or delete (schema migration 1 → 2), so listings never count the
 * sample table. gn_store_run_finish builds the read index the acquisition went without
 * and recounts the run over it. */
#include "store_int.h"

#include <sqlite3.h>

int gn_store_run_count(gn_store *s, int64_t run, const char *kind, int64_t *n, gn_err *e)
{
    sqlite3_stmt *st = NULL;
    if (sqlite3_prepare_v2(s->db,
                           "SELECT COALESCE(sum(c.n),0) FROM stream x JOIN stream_count c "
                           "ON c.stream_id=x.id WHERE x.run_id=?1 AND (?2 IS NULL OR x.kind=?2)",
                           -1, &st, NULL) != SQLITE_OK)
        return gn_store_fail(s, "count samples", e);
    sqlite3_bind_int64(st, 1, run);
    if (kind)
        sqlite3_bind_text(st, 2, kind, -1, SQLITE_TRANSIENT);
    else
        sqlite3_bind_null(st, 2);
    int rc = 0;
    if (sqlite3_step(st) == SQLITE_ROW)
        *n = sqlite3_column_int64(st, 0);
    else
        rc = gn_store_fail(s, "count samples", e);
    sqlite3_finalize(st);
    return rc;
}

int gn_store_run_finish(gn_store *s, int64_t run, gn_err *e)
{
    int rc = gn_store_index(s, e);
    /* Recount the run's streams over the index (a range count each), so the counts are
     * exact whatever wrote to the table; pending writer counts go in first. */
    if (!rc && s->writer && s->in_txn)
        rc = gn_writer_flush_counts(s->writer, e);
    if (rc)
        return rc;
    sqlite3_stmt *st = NULL;
    if (sqlite3_prepare_v2(s->db,
                           "UPDATE stream_count SET n = (SELECT count(*) FROM sample x "
                           "WHERE x.stream_id = stream_count.stream_id) "
                           "WHERE stream_id IN (SELECT id FROM stream WHERE run_id = ?)",
                           -1, &st, NULL) != SQLITE_OK)
        return gn_store_fail(s, "recount samples", e);
    sqlite3_bind_int64(st, 1, run);
    rc = sqlite3_step(st) == SQLITE_DONE ? 0 : gn_store_fail(s, "recount samples", e);
    sqlite3_finalize(st);
    return rc;
}
