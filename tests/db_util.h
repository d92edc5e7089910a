/* db_util.h — what tests ask of a session database directly: one integer from a query,
 * and whether PRAGMA integrity_check says "ok" (read-only connections); a thread that
 * holds the write lock for a while, as another `gonio import` would. */
#ifndef GN_DB_UTIL_H
#define GN_DB_UTIL_H

#include <sqlite3.h>
#include <string.h>
#include <time.h>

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

/* Another connection holding the write lock: run db_hold_lock on a thread; `locked`
 * goes 0 → 1 once BEGIN IMMEDIATE succeeded (it waits up to 20 s for the lock) and → 2
 * when it has committed after `seconds`. */
typedef struct db_holder {
    const char *db;
    double seconds;
    int locked; /* atomic */
} db_holder;

static inline void *db_hold_lock(void *arg)
{
    db_holder *h = arg;
    sqlite3 *d;
    if (sqlite3_open(h->db, &d) == SQLITE_OK && sqlite3_busy_timeout(d, 20000) == SQLITE_OK &&
        sqlite3_exec(d, "BEGIN IMMEDIATE", NULL, NULL, NULL) == SQLITE_OK) {
        __atomic_store_n(&h->locked, 1, __ATOMIC_RELEASE);
        struct timespec ts = {(time_t)h->seconds,
                              (long)((h->seconds - (double)(time_t)h->seconds) * 1e9)};
        nanosleep(&ts, NULL);
        sqlite3_exec(d, "COMMIT", NULL, NULL, NULL);
    }
    sqlite3_close(d);
    __atomic_store_n(&h->locked, 2, __ATOMIC_RELEASE);
    return NULL;
}

/* Until the holder has the lock (or gave up). */
static inline void db_wait_locked(db_holder *h)
{
    while (__atomic_load_n(&h->locked, __ATOMIC_ACQUIRE) == 0) {
        struct timespec ts = {0, 1000000};
        nanosleep(&ts, NULL);
    }
}

#endif
