/* schema.c — the session schema as an ordered list of migrations. Migration k takes a
 * database from user_version k to k+1; gn_store_migrate applies the missing ones in one
 * transaction. Never edit a released migration: append a new one. */
#include "store_int.h"

#include <sqlite3.h>
#include <stdio.h>

static const char *const migrations[] = {
    /* 0 → 1: the initial schema. */
    "CREATE TABLE run("
    "  id INTEGER PRIMARY KEY,"
    "  uuid TEXT NOT NULL UNIQUE,"
    "  created TEXT NOT NULL,"                 /* ISO 8601 UTC */
    "  origin TEXT NOT NULL CHECK(origin IN ('import','goniod','sim')),"
    "  sample_name TEXT, sample_label TEXT,"
    "  plan TEXT,"                             /* the plan JSON a goniod run executes */
    "  meta TEXT"                              /* JSON object: free run metadata */
    ");"
    "CREATE TABLE run_state("
    "  run_id INTEGER PRIMARY KEY REFERENCES run(id) ON DELETE CASCADE,"
    "  state TEXT NOT NULL,"
    "  step INTEGER NOT NULL DEFAULT 0,"       /* checkpoint: the step to resume at */
    "  last_seq INTEGER NOT NULL DEFAULT 0,"   /* checkpoint: last sample.id it covers */
    "  updated TEXT NOT NULL"
    ") STRICT;"
    "CREATE TABLE stream("
    "  id INTEGER PRIMARY KEY,"
    "  run_id INTEGER NOT NULL REFERENCES run(id) ON DELETE CASCADE,"
    "  kind TEXT NOT NULL CHECK(kind IN ('primary','dark','reference','monitor','beam')),"
    "  theta_i REAL, phi_i REAL,"              /* incident direction, pab-opto degrees */
    "  hemisphere TEXT CHECK(hemisphere IN ('r','t')),"
    "  quantity TEXT NOT NULL CHECK(quantity IN ('BSDF','DSF','BRDF','BTDF','raw')),"
    "  unit TEXT,"
    "  channels INTEGER NOT NULL DEFAULT 1 CHECK(channels IN (1,3)),"
    "  upphi REAL NOT NULL DEFAULT 0,"
    "  normalised INTEGER NOT NULL,"
    "  source TEXT,"                           /* file an import came from */
    "  header TEXT"                            /* JSON [[key,value],...] in file order */
    ") STRICT;"
    "CREATE INDEX stream_run ON stream(run_id);"
    "CREATE TABLE sample("
    "  id INTEGER PRIMARY KEY,"                /* global sequence number */
    "  stream_id INTEGER NOT NULL REFERENCES stream(id) ON DELETE CASCADE,"
    "  t REAL,"
    "  theta REAL NOT NULL, phi REAL NOT NULL,"
    "  v0 REAL NOT NULL, v1 REAL, v2 REAL,"
    "  ax1 REAL, ax2 REAL, ax3 REAL, ax4 REAL,"
    "  gain INTEGER, integ REAL, monitor REAL,"
    "  flags INTEGER NOT NULL DEFAULT 0"
    ") STRICT;"
    /* sample_stream(stream_id, id) is built after acquisition: gn_store_index() */
    "CREATE TABLE event("
    "  id INTEGER PRIMARY KEY,"
    "  run_id INTEGER REFERENCES run(id) ON DELETE CASCADE,"
    "  t REAL NOT NULL,"                       /* run clock, s */
    "  wall TEXT NOT NULL,"
    "  kind TEXT NOT NULL,"
    "  from_state TEXT, to_state TEXT,"
    "  detail TEXT"                            /* JSON */
    ") STRICT;"
    "CREATE INDEX event_run ON event(run_id, id);"
    "CREATE TABLE transcript("
    "  id INTEGER PRIMARY KEY,"
    "  run_id INTEGER REFERENCES run(id) ON DELETE CASCADE,"
    "  device TEXT NOT NULL, op TEXT NOT NULL,"
    "  t_request REAL NOT NULL, t_response REAL,"
    "  request BLOB, response BLOB,"
    "  status INTEGER NOT NULL DEFAULT 0"
    ") STRICT;"
    "CREATE INDEX transcript_run ON transcript(run_id, id);"
    "CREATE TABLE artifact("
    "  id INTEGER PRIMARY KEY,"
    "  run_id INTEGER REFERENCES run(id) ON DELETE CASCADE,"
    "  stage TEXT NOT NULL, kind TEXT NOT NULL,"
    "  created TEXT NOT NULL,"
    "  path TEXT, content BLOB,"
    "  metrics TEXT,"                          /* JSON: errors, sizes */
    "  wall_s REAL, peak_rss_kb INTEGER"
    ") STRICT;",
    /* 1 → 2: samples per stream, so listings never count the (unindexed) sample table.
     * Exact in every transaction: the batched writer adds what it inserted just before
     * each commit (a per-row insert trigger would cost ~40 % of the ingest rate), and
     * triggers follow deletes (the daemon's discards, run deletion) and moves. Filled
     * from the existing samples in one grouped pass. */
    "CREATE TABLE stream_count("
    "  stream_id INTEGER PRIMARY KEY REFERENCES stream(id) ON DELETE CASCADE,"
    "  n INTEGER NOT NULL DEFAULT 0"
    ") STRICT;"
    "INSERT INTO stream_count(stream_id, n)"
    "  SELECT stream_id, count(*) FROM sample GROUP BY stream_id;"
    "INSERT OR IGNORE INTO stream_count(stream_id, n) SELECT id, 0 FROM stream;"
    "CREATE TRIGGER stream_count_new AFTER INSERT ON stream BEGIN"
    "  INSERT INTO stream_count(stream_id, n) VALUES(NEW.id, 0);"
    " END;"
    "CREATE TRIGGER sample_count_del AFTER DELETE ON sample BEGIN"
    "  UPDATE stream_count SET n = n - 1 WHERE stream_id = OLD.stream_id;"
    " END;"
    "CREATE TRIGGER sample_count_move AFTER UPDATE OF stream_id ON sample"
    "  WHEN OLD.stream_id IS NOT NEW.stream_id BEGIN"
    "  UPDATE stream_count SET n = n - 1 WHERE stream_id = OLD.stream_id;"
    "  UPDATE stream_count SET n = n + 1 WHERE stream_id = NEW.stream_id;"
    " END;",
    /* 2 → 3, normalise (issue 9): the per-sample uncertainty of normalised values (same
     * unit as v0; NULL for raw samples). */
    "ALTER TABLE sample ADD COLUMN sigma REAL;",
    /* 3 → 4, recording (issue 11): the transcript in the shape of a gn_xrec — one clock
     * time per exchange, request and response as JSON text, the return code — replacing
     * the initial sketch (two times, BLOBs), which nothing wrote; any rows it has are
     * carried over. */
    "ALTER TABLE transcript RENAME TO transcript_v1;"
    "DROP INDEX transcript_run;"
    "CREATE TABLE transcript("
    "  seq INTEGER PRIMARY KEY,"
    "  run_id INTEGER REFERENCES run(id) ON DELETE CASCADE,"
    "  t REAL,"                                /* clock time of the call, s */
    "  device TEXT NOT NULL, op TEXT NOT NULL,"
    "  request TEXT NOT NULL,"                 /* JSON object */
    "  response TEXT NOT NULL,"                /* JSON object; {"error":...} when rc != 0 */
    "  rc INTEGER NOT NULL DEFAULT 0,"
    "  t_end REAL"                             /* clock time the call returned, s */
    ") STRICT;"
    "INSERT INTO transcript(seq, run_id, t, device, op, request, response, rc, t_end)"
    "  SELECT id, run_id, t_request, device, op, COALESCE(CAST(request AS TEXT), '{}'),"
    "         COALESCE(CAST(response AS TEXT), '{}'), status, t_response FROM transcript_v1;"
    "DROP TABLE transcript_v1;"
    "CREATE INDEX transcript_run ON transcript(run_id, seq);",
};

#define NMIGRATIONS ((int)(sizeof migrations / sizeof migrations[0]))

int gn_store_migrate(sqlite3 *db, const char *path, gn_err *e)
{
    int version = 0;
    int rc = gn_store_user_version(db, &version, path, e);
    if (rc)
        return rc;
    if (version > NMIGRATIONS)
        return gn_err_set(e, GN_EDB,
                          "%s: schema version %d is newer than this gonio understands (%d)",
                          path, version, NMIGRATIONS);
    if (version == NMIGRATIONS)
        return 0;
    char *msg = NULL;
    if (sqlite3_exec(db, "BEGIN IMMEDIATE", NULL, NULL, &msg) != SQLITE_OK)
        goto fail;
    /* Re-read under the write lock: another process may have migrated meanwhile. */
    if ((rc = gn_store_user_version(db, &version, path, e))) {
        sqlite3_exec(db, "ROLLBACK", NULL, NULL, NULL);
        return rc;
    }
    for (int k = version; k < NMIGRATIONS; k++) {
        if (sqlite3_exec(db, migrations[k], NULL, NULL, &msg) != SQLITE_OK) {
            gn_err_set(e, GN_EDB, "%s: migration %d→%d failed: %s", path, k, k + 1,
                       msg ? msg : sqlite3_errmsg(db));
            sqlite3_free(msg);
            sqlite3_exec(db, "ROLLBACK", NULL, NULL, NULL);
            return GN_EDB;
        }
    }
    char sql[64];
    snprintf(sql, sizeof sql, "PRAGMA user_version=%d", NMIGRATIONS);
    if (sqlite3_exec(db, sql, NULL, NULL, &msg) != SQLITE_OK ||
        sqlite3_exec(db, "COMMIT", NULL, NULL, &msg) != SQLITE_OK)
        goto fail;
    return 0;
fail:
    gn_err_set(e, GN_EDB, "%s: migration: %s", path, msg ? msg : sqlite3_errmsg(db));
    sqlite3_free(msg);
    sqlite3_exec(db, "ROLLBACK", NULL, NULL, NULL);
    return GN_EDB;
}

int gn_store_schema_latest(void)
{
    return NMIGRATIONS;
}

_Static_assert(NMIGRATIONS == GN_STORE_SCHEMA_VERSION,
               "GN_STORE_SCHEMA_VERSION must equal the number of migrations");
