/* cmd_replay.c — `gonio replay RUN --db DB (--transcript | --sim [--plan NEW.json])`:
 * a recorded goniod run again, in-process on a virtual clock.
 *
 * --transcript re-runs the recorded plan through goniod's own core with every device a
 * replay driver fed from the run's transcript (drivers/replay.c): each call must be the
 * recorded one and gets the recorded answer. The first call that differs is the
 * divergence (device, operation, time, the step the sequencer was on); none, with every
 * record used, is "identical" — a regression test of the sequencer on real sessions.
 *
 * --sim makes the run's normalised samples the simulated sample (a WKB14 interpolant of
 * them) and measures it again with the recorded plan or a new one: a virtual
 * re-measurement that writes a new run into --out (default: the same database), through
 * gn_sim_measure (daemon/simmeasure.c), which also gives its instrument duration. */
#include "cli.h"
#include "daemon.h"
#include "fit.h"
#include "interp.h"
#include "post.h"
#include "sim.h"
#include "store.h"

#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

static const char usage_text[] =
    "usage: gonio replay RUN --db DB --transcript [--config INI] [--out DB2] [--json]\n"
    "       gonio replay RUN --db DB --sim [--plan NEW.json] [--config INI] [--out DB2]\n"
    "                    [--json]\n"
    "  --transcript  re-run RUN's plan with every device fed from RUN's transcript (goniod\n"
    "                records it with [instrument] record = 1); prints \"identical\" or the\n"
    "                first divergence (device, operation, time, step) and exits 1 on one\n"
    "  --sim         measure again on the simulator, the sample being an interpolant of\n"
    "                RUN's normalised samples (RUN is normalised first if it is not)\n"
    "  --plan F      the plan to measure with (--sim; default: RUN's own plan)\n"
    "  --config INI  the instrument ini the run was measured with (default: built-in)\n"
    "  --out DB2     where the new run goes (default: a temporary database for\n"
    "                --transcript, DB itself for --sim)\n"
    "  --json        one JSON object with the outcome\n";

typedef struct replay_args {
    long long run;
    const char *db, *config, *out, *plan;
    int transcript, sim, json;
} replay_args;

static int add_rec(void *ctx, const gn_xrec *x)
{
    gn_err e;
    gn_err_clear(&e);
    return gn_replay_add(ctx, x, &e);
}

/* How the run was clocked (run.meta "clock"): a wall-clock recording, its track lead. */
typedef struct rec_clock {
    int wall;
    double track_lead;
} rec_clock;

static void read_clock(gn_store *s, long long run, rec_clock *rc)
{
    memset(rc, 0, sizeof *rc);
    char *meta = NULL;
    gn_err e;
    gn_err_clear(&e);
    if (gn_store_run_meta(s, run, &meta, &e) || !meta)
        return;
    json_t *m = json_loads(meta, 0, NULL), *c = json_object_get(m, "clock");
    const char *kind = json_string_value(json_object_get(c, "kind"));
    rc->wall = kind && strcmp(kind, "wall") == 0;
    rc->track_lead = json_number_value(json_object_get(c, "track_lead"));
    json_decref(m);
    free(meta);
}

/* The recorded plan text and, for --transcript, the transcript into r. */
static int load_recorded(const replay_args *a, char **plan, gn_replay *r, int64_t *nrec,
                         int64_t *samples, rec_clock *clk, gn_err *e)
{
    gn_store *s = NULL;
    int rc = gn_store_open(&s, a->db, GN_STORE_RDONLY, e);
    if (rc)
        return rc;
    gn_run_info ri;
    if (!(rc = gn_store_run_get(s, a->run, &ri, e)) &&
        !(rc = gn_store_run_plan(s, a->run, plan, e)) && !*plan)
        rc = gn_err_set(e, GN_EINVAL, "%s: run %lld has no plan (imported, not measured by goniod)",
                        a->db, a->run);
    *samples = rc ? 0 : ri.samples;
    if (!rc)
        read_clock(s, a->run, clk);
    if (!rc && r) {
        if ((rc = gn_store_transcript_count(s, a->run, nrec, e)))
            ;
        else if (*nrec == 0)
            rc = gn_err_set(e, GN_ENOTFOUND,
                            "%s: run %lld has no transcript (goniod records one with "
                            "[instrument] record = 1)",
                            a->db, a->run);
        else
            rc = gn_store_transcript_each(s, a->run, add_rec, r, e);
    }
    gn_store_close(s);
    return rc;
}

static void nap(double s)
{
    struct timespec ts = {(time_t)s, (long)((s - (double)(time_t)s) * 1e9)};
    nanosleep(&ts, NULL);
}

static int terminal(const char *st)
{
    return !strcmp(st, GN_STATE_DONE) || !strcmp(st, GN_STATE_FAILED) ||
           !strcmp(st, GN_STATE_ABORTED);
}

/* Run plan on a core until it ends. With r: stop at the first divergence (the step the
 * sequencer is on then goes to *div_step). */
static int run_plan(const gn_core_cfg *cc, const char *plan, size_t len, gn_replay *r,
                    long *div_step, gn_core_status *out, long long *run, gn_err *e)
{
    gn_core *c = NULL;
    if (r)
        gn_replay_hold(r, 1);
    int rc = gn_core_open(&c, cc, e);
    if (rc)
        return rc;
    if (r)
        gn_replay_hold(r, 0); /* the opening core's own calls are behind us */
    if ((rc = gn_core_submit(c, plan, len, NAN, run, e))) {
        gn_core_close(c);
        return rc;
    }
    char why[8];
    *div_step = -1;
    for (;;) {
        gn_core_status_get(c, out);
        if (r && *div_step < 0 && gn_replay_divergence(r, why, sizeof why))
            *div_step = out->step;
        if (terminal(out->state))
            break;
        if (r && *div_step >= 0 && !strcmp(out->state, GN_STATE_SUSPENDED)) {
            gn_err ign;
            gn_err_clear(&ign);
            gn_core_abort(c, &ign); /* a diverged replay cannot recover: stop it */
        }
        nap(0.002);
    }
    if (r)
        gn_replay_hold(r, 1); /* the closing core's safe state is not part of the run */
    gn_core_close(c);
    return 0;
}

static void rm_db(const char *p)
{
    char b[1100];
    const char *suf[] = {"", "-wal", "-shm", ".lock"};
    for (int k = 0; k < 4; k++) {
        snprintf(b, sizeof b, "%s%s", p, suf[k]);
        unlink(b);
    }
}

static int replay_transcript(const replay_args *a)
{
    gn_err e;
    gn_err_clear(&e);
    gn_replay *r = NULL;
    char *plan = NULL;
    int64_t nrec = 0, rec_samples = 0;
    rec_clock rclk;
    int rc = gn_replay_new(&r, &e);
    if (!rc)
        rc = load_recorded(a, &plan, r, &nrec, &rec_samples, &rclk, &e);
    /* A wall-clock session: the sequencer read the time between calls, so a track's start
     * may differ by a little; everything else is still matched exactly. */
    if (!rc && rclk.wall)
        gn_replay_time_tolerance(r, 1.0);
    if (rc) {
        free(plan);
        gn_replay_free(r);
        return cli_fail("replay", &e);
    }
    char dir[] = "/tmp/gonio-replay-XXXXXX", dbp[1100];
    const char *out = a->out;
    if (!out) {
        if (!mkdtemp(dir)) {
            free(plan);
            gn_replay_free(r);
            gn_err_set(&e, GN_EIO, "cannot create a temporary directory in /tmp");
            return cli_fail("replay", &e);
        }
        snprintf(dbp, sizeof dbp, "%s/replay.db", dir);
        out = dbp;
    }
    gn_dev_config dev[GN_INSTR_NDEVICES];
    static const char *const drv[GN_DEV_NCLASSES] = {
        "replay-axis", "replay-source", "replay-shutter", "replay-detector", "replay-monitor"};
    for (int k = 0; k < GN_INSTR_NDEVICES; k++)
        dev[k] = (gn_dev_config){.name = gn_instr_devices[k].name,
                                 .driver = drv[gn_instr_devices[k].cls],
                                 .where = "replay"};
    gn_core_cfg cc = {.db_path = out,
                      .sim_config = a->config,
                      .devices = dev,
                      .ndevices = GN_INSTR_NDEVICES,
                      .replay = r,
                      .track_lead = rclk.track_lead,
                      .clock_virtual = 1,
                      .commit_interval = 0.5,
                      .suspend_retry_s = 30,
                      .max_retries = 3};
    gn_core_status st;
    long div_step = -1;
    long long run = 0;
    rc = run_plan(&cc, plan, strlen(plan), r, &div_step, &st, &run, &e);
    free(plan);
    if (!a->out) {
        rm_db(dbp);
        rmdir(dir);
    }
    if (rc) {
        gn_replay_free(r);
        return cli_fail("replay", &e);
    }
    char div[1024];
    int diverged = gn_replay_divergence(r, div, sizeof div);
    size_t left = gn_replay_left(r);
    if (!diverged && left)
        snprintf(div, sizeof div, "the replayed run ended (%s) with %zu of %lld records unused",
                 st.state, left, (long long)nrec);
    int same = !diverged && !left && !strcmp(st.state, GN_STATE_DONE);
    if (!same && !diverged && !left)
        snprintf(div, sizeof div, "the replayed run ended %s: %s", st.state, st.reason);
    if (a->json) {
        json_t *o = json_pack("{s:I,s:s,s:I,s:I,s:I,s:s}", "run", (json_int_t)a->run, "outcome",
                              same ? "identical" : "diverged", "records", (json_int_t)nrec,
                              "samples_in_run", (json_int_t)rec_samples, "samples_replayed",
                              (json_int_t)st.samples, "state", st.state);
        if (!same) {
            json_object_set_new(o, "divergence", json_string(div));
            if (div_step >= 0)
                json_object_set_new(o, "step", json_integer(div_step));
        }
        char *t = json_dumps(o, JSON_COMPACT);
        puts(t ? t : "{}");
        free(t);
        json_decref(o);
    } else if (same) {
        printf("identical: %lld exchanges replayed, %lld samples (the recorded run holds %lld "
               "in all its streams)\n",
               (long long)nrec, st.samples, (long long)rec_samples);
    } else {
        printf("diverged");
        if (div_step >= 0)
            printf(" at step %ld", div_step);
        printf(": %s\n", div);
        if (rclk.wall)
            printf("note: run %lld was recorded on a wall clock: the time the sequencer read "
                   "between calls is not recorded, so a replay may part from it at a loop "
                   "that waits on time (track starts are matched within 1 s); virtual-clock "
                   "sessions replay exactly\n",
                   a->run);
    }
    gn_replay_free(r);
    return same ? CLI_OK : CLI_FAIL;
}

static double interp_fn(void *ctx, const double i[3], const double o[3])
{
    return gn_interp_eval(ctx, i, o);
}

static int replay_sim(const replay_args *a)
{
    gn_err e;
    gn_err_clear(&e);
    char *plan = NULL;
    int64_t nrec = 0, rec_samples = 0;
    rec_clock rclk;
    int rc = load_recorded(a, &plan, NULL, &nrec, &rec_samples, &rclk, &e);
    size_t len = plan ? strlen(plan) : 0;
    if (!rc && a->plan) { /* the new plan, checked as goniod checks it, then submitted */
        gn_plan np;
        free(plan);
        plan = NULL;
        if (!(rc = gn_plan_load(&np, a->plan, &e))) {
            plan = strdup(np.json);
            len = plan ? strlen(plan) : 0;
            rc = plan ? 0 : gn_err_set(&e, GN_ENOMEM, "out of memory");
            gn_plan_free(&np);
        }
    }
    gn_fit_data d;
    gn_fit_data_init(&d);
    int normalised = 0;
    if (!rc) {
        rc = gn_fit_data_load_store(&d, a->db, a->run, &e);
        if (rc == GN_ENOTFOUND) { /* a raw capture: normalise it first */
            gn_norm_report nr;
            gn_err_clear(&e);
            gn_fit_data_free(&d);
            gn_fit_data_init(&d);
            rc = gn_normalise_path(a->db, a->run, &nr, &e);
            if (!rc)
                rc = gn_fit_data_load_store(&d, a->db, a->run, &e);
            normalised = !rc;
        }
    }
    if (!rc && d.n == 0)
        rc = gn_err_set(&e, GN_EINVAL, "%s: run %lld: no samples to interpolate", a->db, a->run);
    if (!rc)
        rc = gn_fit_data_weights(&d, 8, &e);
    gn_interp *ip = NULL;
    if (!rc) {
        gn_interp_opts io;
        gn_interp_opts_default(&io);
        rc = gn_interp_build(&d, &io, &ip, NULL, &e);
    }
    gn_fit_data_free(&d);
    if (rc) {
        free(plan);
        return cli_fail("replay", &e);
    }
    gn_sim_measure_cfg mc = {.db_path = a->out ? a->out : a->db,
                             .sim_config = a->config,
                             .sample_fn = interp_fn,
                             .sample_ctx = ip};
    gn_sim_measure_result mr;
    rc = gn_sim_measure(&mc, plan, len, &mr, &e);
    free(plan);
    gn_interp_free(ip);
    if (rc)
        return cli_fail("replay", &e);
    int ok = !strcmp(mr.state, GN_STATE_DONE);
    if (a->json) {
        json_t *o = json_pack("{s:I,s:I,s:s,s:s,s:I,s:I,s:b}", "from_run", (json_int_t)a->run,
                              "run", (json_int_t)mr.run, "db", mc.db_path, "state", mr.state,
                              "samples", (json_int_t)mr.samples, "samples_in_run",
                              (json_int_t)rec_samples, "normalised_first", normalised);
        json_object_set_new(o, "duration_s", json_real(mr.duration_s));
        char *t = json_dumps(o, JSON_COMPACT);
        puts(t ? t : "{}");
        free(t);
        json_decref(o);
    } else {
        printf("run %lld in %s: %s, %lld samples in %.0f s of instrument time (run %lld holds "
               "%lld in all its streams)%s\n",
               mr.run, mc.db_path, mr.state, mr.samples, mr.duration_s, a->run,
               (long long)rec_samples, normalised ? "; run normalised first" : "");
        if (!ok)
            printf("%s\n", mr.reason);
    }
    return ok ? CLI_OK : CLI_FAIL;
}

int cmd_replay(int argc, char **argv)
{
    replay_args a = {0};
    const char *pos[1];
    int npos = 0;
    cli_opt opts[] = {CLI_VAL("db", &a.db),         CLI_FLAG("transcript", &a.transcript),
                      CLI_FLAG("sim", &a.sim),      CLI_VAL("plan", &a.plan),
                      CLI_VAL("config", &a.config), CLI_VAL("out", &a.out),
                      CLI_FLAG("json", &a.json)};
    int rc =
        cli_parse(argc, argv, 2, opts, sizeof opts / sizeof opts[0], pos, 1, &npos, usage_text);
    if (rc)
        return rc;
    if (npos != 1 || cli_run_id(pos[0], &a.run))
        return cli_usage("replay", usage_text, "expected one run id (a positive integer)");
    if (!a.db)
        return cli_usage("replay", usage_text, "--db is required");
    if (a.transcript == a.sim)
        return cli_usage("replay", usage_text, "give one of --transcript and --sim");
    if (a.plan && !a.sim)
        return cli_usage("replay", usage_text, "--plan goes with --sim");
    return a.transcript ? replay_transcript(&a) : replay_sim(&a);
}
