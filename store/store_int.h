/* store_int.h — what the store's own files share and nothing outside store/ may use. */
#ifndef GN_STORE_INT_H
#define GN_STORE_INT_H

#include "store.h"

struct gn_store {
    sqlite3 *db;
    char *path;
    int mode;
    int in_txn;
    gn_writer *writer; /* the open writer: its sample counts go in before every COMMIT */
};

/* The writer's per-stream counts of samples inserted in the open transaction (writer.c):
 * added to stream_count inside it (gn_store_commit calls this before COMMIT), or
 * forgotten with it (gn_store_rollback). */
int gn_writer_flush_counts(gn_writer *w, gn_err *e);
void gn_writer_drop_counts(gn_writer *w);

/* Apply every missing migration (store/schema.c). */
int gn_store_migrate(sqlite3 *db, const char *path, gn_err *e);
int gn_store_schema_latest(void);

/* Read PRAGMA user_version. */
int gn_store_user_version(sqlite3 *db, int *version, const char *path, gn_err *e);

/* gn_err_set with "path: what: sqlite's message". */
int gn_store_fail(gn_store *s, const char *what, gn_err *e);


#endif
