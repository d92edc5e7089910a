/* run.c — creating, listing, looking up and deleting runs and their streams. */
#include "store_int.h"

#include <fcntl.h>
#include <sqlite3.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

/* A random (version 4) UUID from the kernel's generator. */
static int make_uuid(char out[40])
{
    unsigned char b[16];
    int fd = open("/dev/urandom", O_RDONLY | O_CLOEXEC);
    if (fd < 0)
        return -1;
    ssize_t n = read(fd, b, sizeof b);
    close(fd);
    if (n != (ssize_t)sizeof b)
        return -1;
    b[6] = (unsigned char)((b[6] & 0x0f) | 0x40);
    b[8] = (unsigned char)((b[8] & 0x3f) | 0x80);
    snprintf(out, 40,
             "%02x%02x%02x%02x-%02x%02x-%02x%02x-%02x%02x-%02x%02x%02x%02x%02x%02x", b[0],
             b[1], b[2], b[3], b[4], b[5], b[6], b[7], b[8], b[9], b[10], b[11], b[12], b[13],
             b[14], b[15]);
    return 0;
}

static void bind_text_or_null(sqlite3_stmt *st, int k, const char *v)
{
    if (v)
        sqlite3_bind_text(st, k, v, -1, SQLITE_TRANSIENT);
    else
        sqlite3_bind_null(st, k);
}

int gn_store_run_create(gn_store *s, const gn_run_new *r, int64_t *id, gn_err *e)
{
    char uuid[40], now[32];
    if (make_uuid(uuid))
        return gn_err_set(e, GN_EIO, "%s: cannot read /dev/urandom for a run id", s->path);
    gn_store_now_iso(now, sizeof now);
    sqlite3_stmt *st = NULL;
    if (sqlite3_prepare_v2(s->db,
                           "INSERT INTO run(uuid,created,origin,sample_name,sample_label,plan,"
                           "meta) VALUES(?,?,?,?,?,?,?)",
                           -1, &st, NULL) != SQLITE_OK)
        return gn_store_fail(s, "insert run", e);
    sqlite3_bind_text(st, 1, uuid, -1, SQLITE_TRANSIENT);
    sqlite3_bind_text(st, 2, now, -1, SQLITE_TRANSIENT);
    bind_text_or_null(st, 3, r->origin);
    bind_text_or_null(st, 4, r->sample_name);
    bind_text_or_null(st, 5, r->sample_label);
    bind_text_or_null(st, 6, r->plan_json);
    bind_text_or_null(st, 7, r->meta_json);
    int rc = sqlite3_step(st) == SQLITE_DONE ? 0 : gn_store_fail(s, "insert run", e);
    sqlite3_finalize(st);
    if (rc)
        return rc;
    *id = sqlite3_last_insert_rowid(s->db);
    if (sqlite3_prepare_v2(s->db, "INSERT INTO run_state(run_id,state,updated) VALUES(?,?,?)",
                           -1, &st, NULL) != SQLITE_OK)
        return gn_store_fail(s, "insert run_state", e);
    sqlite3_bind_int64(st, 1, *id);
    sqlite3_bind_text(st, 2, r->state ? r->state : "idle", -1, SQLITE_TRANSIENT);
    sqlite3_bind_text(st, 3, now, -1, SQLITE_TRANSIENT);
    rc = sqlite3_step(st) == SQLITE_DONE ? 0 : gn_store_fail(s, "insert run_state", e);
    sqlite3_finalize(st);
    return rc;
}

int gn_store_stream_create(gn_store *s, const gn_stream_new *n, int64_t *id, gn_err *e)
{
    sqlite3_stmt *st = NULL;
    if (sqlite3_prepare_v2(s->db,
                           "INSERT INTO stream(run_id,kind,theta_i,phi_i,hemisphere,quantity,"
                           "unit,channels,upphi,normalised,source,header) "
                           "VALUES(?,?,?,?,?,?,?,?,?,?,?,?)",
                           -1, &st, NULL) != SQLITE_OK)
        return gn_store_fail(s, "insert stream", e);
    char hemi[2] = {(char)n->hemisphere, 0};
    sqlite3_bind_int64(st, 1, n->run);
    bind_text_or_null(st, 2, n->kind);
    sqlite3_bind_double(st, 3, n->theta_i);
    sqlite3_bind_double(st, 4, n->phi_i);
    bind_text_or_null(st, 5, n->hemisphere ? hemi : NULL);
    bind_text_or_null(st, 6, n->quantity);
    bind_text_or_null(st, 7, n->unit);
    sqlite3_bind_int(st, 8, n->channels ? n->channels : 1);
    sqlite3_bind_double(st, 9, n->upphi);
    sqlite3_bind_int(st, 10, n->normalised);
    bind_text_or_null(st, 11, n->source);
    bind_text_or_null(st, 12, n->header_json);
    int rc = sqlite3_step(st) == SQLITE_DONE ? 0 : gn_store_fail(s, "insert stream", e);
    sqlite3_finalize(st);
    if (!rc)
        *id = sqlite3_last_insert_rowid(s->db);
    return rc;
}

/* Column k as text into dst[n]; a value that does not fit is cut before the UTF-8
 * sequence the cut would split, so valid text stays valid. */
static void copy_col(char *dst, size_t n, sqlite3_stmt *st, int k)
{
    const unsigned char *v = sqlite3_column_text(st, k);
    size_t len = v ? strlen((const char *)v) : 0;
    if (len >= n) {
        len = n - 1;
        while (len > 0 && (v[len] & 0xc0) == 0x80) /* v[len] continues a sequence */
            len--;
    }
    if (len)
        memcpy(dst, v, len);
    dst[len] = '\0';
}

#define RUN_INFO_SQL                                                                        \
    "SELECT r.id, r.uuid, r.created, r.origin, COALESCE(rs.state,''),"                      \
    " COALESCE(r.sample_name,''),"                                                          \
    " (SELECT count(*) FROM stream s WHERE s.run_id=r.id),"                                 \
    " (SELECT COALESCE(sum(c.n),0) FROM stream s JOIN stream_count c ON c.stream_id=s.id"   \
    "  WHERE s.run_id=r.id)"                                                                \
    " FROM run r LEFT JOIN run_state rs ON rs.run_id=r.id"

static void fill_info(sqlite3_stmt *st, gn_run_info *ri)
{
    ri->id = sqlite3_column_int64(st, 0);
    copy_col(ri->uuid, sizeof ri->uuid, st, 1);
    copy_col(ri->created, sizeof ri->created, st, 2);
    copy_col(ri->origin, sizeof ri->origin, st, 3);
    copy_col(ri->state, sizeof ri->state, st, 4);
    copy_col(ri->sample_name, sizeof ri->sample_name, st, 5);
    ri->streams = sqlite3_column_int64(st, 6);
    ri->samples = sqlite3_column_int64(st, 7);
}

int gn_store_runs(gn_store *s, int (*fn)(void *ctx, const gn_run_info *ri), void *ctx,
                  gn_err *e)
{
    sqlite3_stmt *st = NULL;
    if (sqlite3_prepare_v2(s->db, RUN_INFO_SQL " ORDER BY r.id", -1, &st, NULL) != SQLITE_OK)
        return gn_store_fail(s, "list runs", e);
    int rc = 0, step;
    while ((step = sqlite3_step(st)) == SQLITE_ROW) {
        gn_run_info ri;
        fill_info(st, &ri);
        if ((rc = fn(ctx, &ri)))
            break;
    }
    if (!rc && step != SQLITE_DONE)
        rc = gn_store_fail(s, "list runs", e);
    sqlite3_finalize(st);
    return rc;
}

int gn_store_run_get(gn_store *s, int64_t id, gn_run_info *ri, gn_err *e)
{
    sqlite3_stmt *st = NULL;
    if (sqlite3_prepare_v2(s->db, RUN_INFO_SQL " WHERE r.id=?", -1, &st, NULL) != SQLITE_OK)
        return gn_store_fail(s, "get run", e);
    sqlite3_bind_int64(st, 1, id);
    int step = sqlite3_step(st), rc = 0;
    if (step == SQLITE_ROW)
        fill_info(st, ri);
    else if (step == SQLITE_DONE)
        rc = gn_err_set(e, GN_ENOTFOUND, "%s: no run %lld", s->path, (long long)id);
    else
        rc = gn_store_fail(s, "get run", e);
    sqlite3_finalize(st);
    return rc;
}

int gn_store_run_delete(gn_store *s, int64_t id, gn_err *e)
{
    /* foreign_keys=ON with ON DELETE CASCADE removes streams, samples and the rest. */
    sqlite3_stmt *st = NULL;
    if (sqlite3_prepare_v2(s->db, "DELETE FROM run WHERE id=?", -1, &st, NULL) != SQLITE_OK)
        return gn_store_fail(s, "delete run", e);
    sqlite3_bind_int64(st, 1, id);
    int rc = sqlite3_step(st) == SQLITE_DONE ? 0 : gn_store_fail(s, "delete run", e);
    sqlite3_finalize(st);
    return rc;
}

int gn_store_check(gn_store *s, gn_err *e)
{
    sqlite3_stmt *st = NULL;
    if (sqlite3_prepare_v2(s->db, "PRAGMA integrity_check", -1, &st, NULL) != SQLITE_OK)
        return gn_store_fail(s, "integrity_check", e);
    int rc = 0;
    if (sqlite3_step(st) != SQLITE_ROW)
        rc = gn_store_fail(s, "integrity_check", e);
    else if (strcmp((const char *)sqlite3_column_text(st, 0), "ok") != 0)
        rc = gn_err_set(e, GN_EDB, "%s: integrity_check: %s", s->path,
                        (const char *)sqlite3_column_text(st, 0));
    sqlite3_finalize(st);
    return rc;
}

int gn_store_index(gn_store *s, gn_err *e)
{
    char *msg = NULL;
    if (sqlite3_exec(s->db, "CREATE INDEX IF NOT EXISTS sample_stream ON sample(stream_id, id)",
                     NULL, NULL, &msg) != SQLITE_OK) {
        int rc = gn_err_set(e, GN_EDB, "%s: create sample index: %s", s->path,
                            msg ? msg : "?");
        sqlite3_free(msg);
        return rc;
    }
    return 0;
}

/* One text column of a run row (meta or plan). */
static int run_text(gn_store *s, int64_t run, const char *sql, char **meta, gn_err *e)
{
    *meta = NULL;
    sqlite3_stmt *st = NULL;
    if (sqlite3_prepare_v2(s->db, sql, -1, &st, NULL) != SQLITE_OK)
        return gn_store_fail(s, "read run meta", e);
    sqlite3_bind_int64(st, 1, run);
    int step = sqlite3_step(st), rc = 0;
    if (step == SQLITE_ROW) {
        const char *v = (const char *)sqlite3_column_text(st, 0);
        if (v && !(*meta = strdup(v)))
            rc = gn_err_set(e, GN_ENOMEM, "%s: out of memory", s->path);
    } else if (step == SQLITE_DONE) {
        rc = gn_err_set(e, GN_ENOTFOUND, "%s: no run %lld", s->path, (long long)run);
    } else {
        rc = gn_store_fail(s, "read run meta", e);
    }
    sqlite3_finalize(st);
    return rc;
}

int gn_store_run_meta(gn_store *s, int64_t run, char **meta, gn_err *e)
{
    return run_text(s, run, "SELECT meta FROM run WHERE id=?", meta, e);
}

int gn_store_run_plan(gn_store *s, int64_t run, char **plan, gn_err *e)
{
    return run_text(s, run, "SELECT plan FROM run WHERE id=?", plan, e);
}

int gn_store_run_meta_set(gn_store *s, int64_t run, const char *meta_json, gn_err *e)
{
    sqlite3_stmt *st = NULL;
    if (sqlite3_prepare_v2(s->db, "UPDATE run SET meta=? WHERE id=?", -1, &st, NULL) != SQLITE_OK)
        return gn_store_fail(s, "update run meta", e);
    bind_text_or_null(st, 1, meta_json);
    sqlite3_bind_int64(st, 2, run);
    int rc = sqlite3_step(st) == SQLITE_DONE ? 0 : gn_store_fail(s, "update run meta", e);
    sqlite3_finalize(st);
    if (!rc && sqlite3_changes(s->db) == 0)
        rc = gn_err_set(e, GN_ENOTFOUND, "%s: no run %lld", s->path, (long long)run);
    return rc;
}

int gn_store_stream_delete(gn_store *s, int64_t stream, gn_err *e)
{
    sqlite3_stmt *st = NULL;
    if (sqlite3_prepare_v2(s->db, "DELETE FROM stream WHERE id=?", -1, &st, NULL) != SQLITE_OK)
        return gn_store_fail(s, "delete stream", e);
    sqlite3_bind_int64(st, 1, stream);
    int rc = sqlite3_step(st) == SQLITE_DONE ? 0 : gn_store_fail(s, "delete stream", e);
    sqlite3_finalize(st);
    return rc;
}
