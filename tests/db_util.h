/* db_util.h — what tests ask of a session database directly: one integer from a query,
 * and whether PRAGMA integrity_check says "ok". Read-only connections throughout. */
#ifndef GN_DB_UTIL_H
#define GN_DB_UTIL_H

#include <sqlite3.h>
#include <string.h>

/* The first column of the first row of sql, or -1 when anything fails. */
static inline long long db_scalar(const char *db, const char *sql)
{
    sqlite3 *d;
    sqlite3_stmt *st;
    long long v = -1;
    if (sqlite3_open_v2(db, &d, SQLITE_OPEN_READONLY, NULL) == SQLITE_OK &&
        sqlite3_prepare_v2(d, sql, -1, &st, NULL) == SQLITE_OK) {
        if (sqlite3_step(st) == SQLITE_ROW)
            v = sqlite3_column_int64(st, 0);
        sqlite3_finalize(st);
    }
    sqlite3_close(d);
    return v;
}

static inline int db_ok(const char *db)
{
    sqlite3 *d;
    sqlite3_stmt *st;
    int ok = 0;
    if (sqlite3_open_v2(db, &d, SQLITE_OPEN_READONLY, NULL) == SQLITE_OK &&
        sqlite3_prepare_v2(d, "PRAGMA integrity_check", -1, &st, NULL) == SQLITE_OK) {
        ok = sqlite3_step(st) == SQLITE_ROW &&
             strcmp((const char *)sqlite3_column_text(st, 0), "ok") == 0;
        sqlite3_finalize(st);
    }
    sqlite3_close(d);
    return ok;
}

#endif
