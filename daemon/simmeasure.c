/* simmeasure.c — gn_sim_measure: measure one plan on the simulator in-process, on a
 * virtual clock, with goniod's own core (compiler, sequencer, store writer), the sample
 * being a caller's BSDF function. `gonio replay --sim` (a virtual re-measurement of a
 * recorded run) and the report's acquisition section (error against measurement duration)
 * both use it. The measurement duration is the instrument's: the run clock from the run's
 * start (state idle → running) to its end (→ done, failed or aborted), as the core wrote
 * both transitions into the run's event rows. */
#include "daemon.h"
#include "store.h"

#include <math.h>
#include <sqlite3.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

static void nap(double s)
{
    struct timespec ts = {(time_t)s, (long)((s - (double)(time_t)s) * 1e9)};
    nanosleep(&ts, NULL);
}

static int ended(const char *st)
{
    return !strcmp(st, GN_STATE_DONE) || !strcmp(st, GN_STATE_FAILED) ||
           !strcmp(st, GN_STATE_ABORTED);
}

/* One double of a query on run `run` (bound as ?1); NAN when the row or value is missing. */
static double query1(sqlite3 *db, const char *sql, long long run)
{
    sqlite3_stmt *st = NULL;
    double v = NAN;
    if (sqlite3_prepare_v2(db, sql, -1, &st, NULL) != SQLITE_OK)
        return NAN;
    sqlite3_bind_int64(st, 1, run);
    if (sqlite3_step(st) == SQLITE_ROW && sqlite3_column_type(st, 0) != SQLITE_NULL)
        v = sqlite3_column_double(st, 0);
    sqlite3_finalize(st);
    return v;
}

/* The run's start and end on its clock and the compiler's estimate, from its event rows. */
static int read_times(const char *db_path, gn_sim_measure_result *r, gn_err *e)
{
    gn_store *s = NULL;
    int rc = gn_store_open(&s, db_path, GN_STORE_RDONLY, e);
    if (rc)
        return rc;
    sqlite3 *db = gn_store_db(s);
    double t0 = query1(db,
                       "SELECT min(t) FROM event WHERE run_id=?1 AND kind='state' AND "
                       "to_state='running'",
                       r->run);
    double t1 = query1(db,
                       "SELECT max(t) FROM event WHERE run_id=?1 AND kind='state' AND "
                       "to_state IN ('done','failed','aborted')",
                       r->run);
    r->estimated_s = query1(db,
                            "SELECT json_extract(detail,'$.estimated_s') FROM event WHERE "
                            "run_id=?1 AND kind='submitted' ORDER BY id DESC LIMIT 1",
                            r->run);
    gn_store_close(s);
    if (!isfinite(t0) || !isfinite(t1))
        return gn_err_set(e, GN_ENOTFOUND, "%s: run %lld: no start or end event recorded", db_path,
                          r->run);
    r->duration_s = t1 - t0;
    return 0;
}

int gn_sim_measure(const gn_sim_measure_cfg *cfg, const char *plan_json, size_t len,
                   gn_sim_measure_result *r, gn_err *e)
{
    memset(r, 0, sizeof *r);
    r->duration_s = r->estimated_s = NAN;
    if (!cfg->db_path || !cfg->sample_fn)
        return gn_err_set(e, GN_EINVAL, "sim measure: no database or no sample function");
    double w0 = gn_store_monotonic();
    gn_core_cfg cc = {.db_path = cfg->db_path,
                      .sim_config = cfg->sim_config,
                      .sample_fn = cfg->sample_fn,
                      .sample_ctx = cfg->sample_ctx,
                      .clock_virtual = 1,
                      .commit_interval = 0.5,
                      .suspend_retry_s = 30,
                      .max_retries = 3};
    gn_core *c = NULL;
    int rc = gn_core_open(&c, &cc, e);
    if (rc)
        return rc;
    if ((rc = gn_core_submit(c, plan_json, len, NAN, &r->run, e))) {
        gn_core_close(c);
        return rc;
    }
    gn_core_status st;
    for (;;) {
        gn_core_status_get(c, &st);
        if (ended(st.state))
            break;
        if (cfg->progress)
            cfg->progress(cfg->progress_ctx, st.progress);
        nap(0.005);
    }
    gn_core_close(c); /* everything queued is committed */
    r->samples = st.samples;
    snprintf(r->state, sizeof r->state, "%s", st.state);
    snprintf(r->reason, sizeof r->reason, "%s", st.reason);
    rc = read_times(cfg->db_path, r, e);
    r->wall_s = gn_store_monotonic() - w0;
    return rc;
}
