/* open.c — opening the session database (read-write with migration, or read-only),
 * connection settings, and the transaction helpers every writer goes through. */
#include "store_int.h"

#include <sqlite3.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

int gn_store_fail(gn_store *s, const char *what, gn_err *e)
{
    return gn_err_set(e, GN_EDB, "%s: %s: %s", s->path, what, sqlite3_errmsg(s->db));
}

int gn_store_user_version(sqlite3 *db, int *version, const char *path, gn_err *e)
{
    sqlite3_stmt *st = NULL;
    if (sqlite3_prepare_v2(db, "PRAGMA user_version", -1, &st, NULL) != SQLITE_OK ||
        sqlite3_step(st) != SQLITE_ROW) {
        int rc = gn_err_set(e, GN_EDB, "%s: not a readable SQLite database: %s", path,
                            sqlite3_errmsg(db));
        sqlite3_finalize(st);
        return rc;
    }
    *version = sqlite3_column_int(st, 0);
    sqlite3_finalize(st);
    return 0;
}

static int exec(gn_store *s, const char *sql, gn_err *e)
{
    char *msg = NULL;
    if (sqlite3_exec(s->db, sql, NULL, NULL, &msg) != SQLITE_OK) {
        int rc = gn_err_set(e, GN_EDB, "%s: %s: %s", s->path, sql, msg ? msg : "?");
        sqlite3_free(msg);
        return rc;
    }
    return 0;
}

int gn_store_open(gn_store **out, const char *path, int mode, gn_err *e)
{
    *out = NULL;
    gn_store *s = calloc(1, sizeof *s);
    if (!s || !(s->path = strdup(path))) {
        free(s);
        return gn_err_set(e, GN_ENOMEM, "%s: out of memory", path);
    }
    s->mode = mode;
    int flags = mode == GN_STORE_RW ? SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE
                                    : SQLITE_OPEN_READONLY;
    if (sqlite3_open_v2(path, &s->db, flags | SQLITE_OPEN_NOMUTEX, NULL) != SQLITE_OK) {
        gn_err_set(e, GN_EDB, "%s: cannot open database: %s", path,
                   s->db ? sqlite3_errmsg(s->db) : "out of memory");
        gn_store_close(s);
        return GN_EDB;
    }
    sqlite3_extended_result_codes(s->db, 1);
    /* A concurrent writer's commit takes milliseconds; wait for it rather than fail. */
    sqlite3_busy_timeout(s->db, 5000);
    int rc = 0;
    if (mode == GN_STORE_RW) {
        if ((rc = exec(s, "PRAGMA journal_mode=WAL", e)) ||
            (rc = exec(s, "PRAGMA synchronous=FULL", e)) ||
            (rc = exec(s, "PRAGMA foreign_keys=ON", e)) ||
            (rc = gn_store_migrate(s->db, path, e))) {
            gn_store_close(s);
            return rc;
        }
    } else {
        int version = 0;
        if ((rc = gn_store_user_version(s->db, &version, path, e))) {
            gn_store_close(s);
            return rc;
        }
        if (version != gn_store_schema_latest()) {
            gn_err_set(e, GN_EDB,
                       version == 0 ? "%s: not a gonio session database (schema version %d)"
                                    : "%s: schema version %d, this gonio reads %d",
                       path, version, gn_store_schema_latest());
            gn_store_close(s);
            return GN_EDB;
        }
    }
    *out = s;
    return 0;
}

void gn_store_close(gn_store *s)
{
    if (!s)
        return;
    if (s->in_txn)
        gn_store_rollback(s);
    if (s->db)
        sqlite3_close_v2(s->db);
    free(s->path);
    free(s);
}

sqlite3 *gn_store_db(gn_store *s)
{
    return s->db;
}

int gn_store_begin(gn_store *s, gn_err *e)
{
    if (s->in_txn)
        return gn_err_set(e, GN_ESTATE, "%s: transaction already open", s->path);
    int rc = exec(s, "BEGIN IMMEDIATE", e);
    if (!rc)
        s->in_txn = 1;
    return rc;
}

int gn_store_commit(gn_store *s, gn_err *e)
{
    if (!s->in_txn)
        return 0;
    int rc = s->writer ? gn_writer_flush_counts(s->writer, e) : 0;
    if (rc)
        return rc;
    rc = exec(s, "COMMIT", e);
    if (!rc)
        s->in_txn = 0;
    return rc;
}

void gn_store_rollback(gn_store *s)
{
    if (!s->in_txn)
        return;
    if (s->writer)
        gn_writer_drop_counts(s->writer);
    sqlite3_exec(s->db, "ROLLBACK", NULL, NULL, NULL);
    s->in_txn = 0;
}

int gn_store_in_txn(const gn_store *s)
{
    return s->in_txn;
}

double gn_store_monotonic(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

void gn_store_now_iso(char *buf, size_t n)
{
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    struct tm tm;
    gmtime_r(&ts.tv_sec, &tm);
    char tmp[32];
    strftime(tmp, sizeof tmp, "%Y-%m-%dT%H:%M:%S", &tm);
    snprintf(buf, n, "%s.%03ldZ", tmp, ts.tv_nsec / 1000000L);
}
