/* artifact.c — post-stage outputs of a run (DESIGN.md §7): one row per thing a stage made
 * (a file, a fit's JSON, a set of streams) with its metrics JSON, wall time and peak
 * memory. Rows are appended and read back in id order; the stage runner (post/) decides
 * what they mean. Also the highest sample id of a stream, which content hashes use to see
 * appended or replaced samples without reading them. */
#include "store_int.h"

#include <sqlite3.h>

static void bind_text_or_null(sqlite3_stmt *st, int k, const char *v)
{
    if (v)
        sqlite3_bind_text(st, k, v, -1, SQLITE_TRANSIENT);
    else
        sqlite3_bind_null(st, k);
}

int gn_store_artifact_add(gn_store *s, const gn_artifact_new *a, int64_t *id, gn_err *e)
{
    sqlite3_stmt *st = NULL;
    if (sqlite3_prepare_v2(s->db,
                           "INSERT INTO artifact(run_id,stage,kind,created,path,content,metrics,"
                           "wall_s,peak_rss_kb) VALUES(?,?,?,?,?,?,?,?,?)",
                           -1, &st, NULL) != SQLITE_OK)
        return gn_store_fail(s, "add artifact", e);
    char now[32];
    if (!a->created)
        gn_store_now_iso(now, sizeof now);
    sqlite3_bind_int64(st, 1, a->run);
    sqlite3_bind_text(st, 2, a->stage, -1, SQLITE_TRANSIENT);
    sqlite3_bind_text(st, 3, a->kind, -1, SQLITE_TRANSIENT);
    sqlite3_bind_text(st, 4, a->created ? a->created : now, -1, SQLITE_TRANSIENT);
    bind_text_or_null(st, 5, a->path);
    if (a->content)
        sqlite3_bind_blob64(st, 6, a->content, (sqlite3_uint64)a->content_len, SQLITE_TRANSIENT);
    else
        sqlite3_bind_null(st, 6);
    bind_text_or_null(st, 7, a->metrics);
    sqlite3_bind_double(st, 8, a->wall_s);
    sqlite3_bind_int64(st, 9, a->peak_rss_kb);
    int rc = sqlite3_step(st) == SQLITE_DONE ? 0 : gn_store_fail(s, "add artifact", e);
    sqlite3_finalize(st);
    if (!rc && id)
        *id = sqlite3_last_insert_rowid(s->db);
    return rc;
}

int gn_store_artifacts(gn_store *s, int64_t run, const char *stage,
                       int (*fn)(void *ctx, const gn_artifact_info *ai), void *ctx, gn_err *e)
{
    sqlite3_stmt *st = NULL;
    if (sqlite3_prepare_v2(s->db,
                           "SELECT id,run_id,stage,kind,created,path,content,metrics,wall_s,"
                           "peak_rss_kb FROM artifact WHERE run_id=? AND (?2 IS NULL OR stage=?2) "
                           "ORDER BY id",
                           -1, &st, NULL) != SQLITE_OK)
        return gn_store_fail(s, "list artifacts", e);
    sqlite3_bind_int64(st, 1, run);
    bind_text_or_null(st, 2, stage);
    int rc = 0, step;
    while ((step = sqlite3_step(st)) == SQLITE_ROW) {
        gn_artifact_info ai;
        ai.id = sqlite3_column_int64(st, 0);
        ai.run = sqlite3_column_int64(st, 1);
        ai.stage = (const char *)sqlite3_column_text(st, 2);
        ai.kind = (const char *)sqlite3_column_text(st, 3);
        ai.created = (const char *)sqlite3_column_text(st, 4);
        ai.path = (const char *)sqlite3_column_text(st, 5);
        ai.content = sqlite3_column_blob(st, 6);
        ai.content_len = (size_t)sqlite3_column_bytes(st, 6);
        ai.metrics = (const char *)sqlite3_column_text(st, 7);
        ai.wall_s = sqlite3_column_double(st, 8);
        ai.peak_rss_kb = (long)sqlite3_column_int64(st, 9);
        if ((rc = fn(ctx, &ai)))
            break;
    }
    if (!rc && step != SQLITE_DONE)
        rc = gn_store_fail(s, "list artifacts", e);
    sqlite3_finalize(st);
    return rc;
}

int gn_store_artifact_count(gn_store *s, int64_t run, int64_t *n, gn_err *e)
{
    sqlite3_stmt *st = NULL;
    if (sqlite3_prepare_v2(s->db, "SELECT count(*) FROM artifact WHERE run_id=?", -1, &st, NULL) !=
        SQLITE_OK)
        return gn_store_fail(s, "count artifacts", e);
    sqlite3_bind_int64(st, 1, run);
    int rc = 0;
    if (sqlite3_step(st) == SQLITE_ROW)
        *n = sqlite3_column_int64(st, 0);
    else
        rc = gn_store_fail(s, "count artifacts", e);
    sqlite3_finalize(st);
    return rc;
}

int gn_store_stream_last_sample(gn_store *s, int64_t stream, int64_t *id, gn_err *e)
{
    sqlite3_stmt *st = NULL;
    if (sqlite3_prepare_v2(s->db, "SELECT COALESCE(max(id),0) FROM sample WHERE stream_id=?", -1,
                           &st, NULL) != SQLITE_OK)
        return gn_store_fail(s, "last sample", e);
    sqlite3_bind_int64(st, 1, stream);
    int rc = 0;
    if (sqlite3_step(st) == SQLITE_ROW)
        *id = sqlite3_column_int64(st, 0);
    else
        rc = gn_store_fail(s, "last sample", e);
    sqlite3_finalize(st);
    return rc;
}

int gn_store_artifact_delete(gn_store *s, int64_t run, int64_t id, int *gone, gn_err *e)
{
    sqlite3_stmt *st = NULL;
    if (sqlite3_prepare_v2(s->db, "DELETE FROM artifact WHERE run_id=? AND id=?", -1, &st, NULL) !=
        SQLITE_OK)
        return gn_store_fail(s, "delete artifact", e);
    sqlite3_bind_int64(st, 1, run);
    sqlite3_bind_int64(st, 2, id);
    int rc = sqlite3_step(st) == SQLITE_DONE ? 0 : gn_store_fail(s, "delete artifact", e);
    sqlite3_finalize(st);
    if (gone)
        *gone = !rc && sqlite3_changes(s->db) > 0;
    return rc;
}
