/* test_norm_refuse.c — what the normaliser refuses, and that it never mixes gain ranges:
 *   - a run without reference scans, without a dark stream, without a dark at a gain range
 *     the references or the primary samples use: refused, the message names the run, what
 *     is missing (and the gain range with the number of samples needing it, counted here
 *     in SQL), and nothing is written;
 *   - darks at a gain range no sample uses, with an offset 10⁴ times the signal: the
 *     result is bit-identical to the same capture without them, and stays so when those
 *     darks are moved again by +1000 µA; moving a used gain's darks does move the samples
 *     of that gain (so the comparison can fail). */
#include "check.h"
#include "db_util.h"
#include "normtest.h"

#include <sqlite3.h>
#include <stdio.h>

static gn_walter model(void)
{
    gn_walter_params p = cap_walter_params;
    gn_walter m;
    gn_walter_init(&m, &p, NULL);
    return m;
}

static const double TI[] = {40};

static void spec(cap_spec *sp, const gn_walter *m)
{
    cap_defaults(sp);
    sp->model = m;
    sp->n_inc = 1;
    sp->theta_i = TI;
    sp->dtheta = 3;
    sp->dphi = 6;
    sp->ref_every = 2;
    sp->dark_every = 3;
}

static int exec_sql(const char *db, const char *sql)
{
    sqlite3 *d;
    int rc = sqlite3_open(db, &d);
    if (!rc)
        rc = sqlite3_exec(d, sql, NULL, NULL, NULL);
    sqlite3_close(d);
    return rc;
}

static void refused(const char *db, int64_t run, const char *want)
{
    gn_err e;
    gn_err_clear(&e);
    gn_norm_report rep;
    int rc = gn_normalise_path(db, run, &rep, &e);
    CHECK(rc == GN_ENOTFOUND);
    CHECK_MSG(strstr(e.msg, want) != NULL, "got '%s', want '%s'", e.msg, want);
    CHECK(strncmp(e.msg, "run 1:", 6) == 0);
    CHECK(db_scalar(db, "SELECT count(*) FROM stream WHERE source='normalise'") == 0);
    CHECK(db_scalar(db, "SELECT count(*) FROM run WHERE meta LIKE '%\"normalise\"%'") == 0);
    fprintf(stderr, "refused: %s\n", e.msg);
}

int main(void)
{
    gn_err e0;
    gn_norm_report rep0;
    const char *db = GN_BINARY_DIR "/test_norm_refuse.db";
    const char *db2 = GN_BINARY_DIR "/test_norm_refuse2.db";
    gn_walter m = model();
    cap_spec sp;
    cap_out co;
    char want[256], sql[512];

    spec(&sp, &m);
    sp.no_refs = 1;
    CHECK(cap_build(db, &sp, &co) == 0);
    refused(db, co.run,
            "no reference scan (beam) (the reference stream is empty) — the plan's "
            "reference cadence must be > 0");

    spec(&sp, &m);
    sp.no_dark_stream = 1;
    CHECK(cap_build(db, &sp, &co) == 0);
    refused(db, co.run, "no dark readings (no dark stream) — the plan's dark cadence must be > 0");

    /* a gain range without darks: first the references need it ... */
    spec(&sp, &m);
    sp.skip_dark_gain = 2;
    CHECK(cap_build(db, &sp, &co) == 0);
    long long nref = db_scalar(db, "SELECT count(*) FROM sample JOIN stream s ON s.id=stream_id "
                                   "WHERE s.kind='reference' AND gain=2");
    CHECK(nref > 0);
    snprintf(want, sizeof want, "no dark at gain range 2 (%lld reference samples need it)", nref);
    refused(db, co.run, want);
    /* ... then, with those reads gone, the primary samples */
    CHECK(exec_sql(db, "DELETE FROM sample WHERE gain=2 AND stream_id IN "
                       "(SELECT id FROM stream WHERE kind='reference')") == 0);
    long long nprim = db_scalar(db, "SELECT count(*) FROM sample JOIN stream s ON "
                                    "s.id=stream_id WHERE s.kind='primary' AND gain=2");
    CHECK(nprim > 0);
    snprintf(want, sizeof want, "no dark at gain range 2 (%lld samples need it)", nprim);
    refused(db, co.run, want);

    /* run.meta that is not a JSON object is refused, not overwritten */
    CHECK(exec_sql(db, "UPDATE run SET meta='not json'") == 0);
    gn_err_clear(&e0);
    CHECK(gn_normalise_path(db, co.run, &rep0, &e0) == GN_EFORMAT &&
          strstr(e0.msg, "run 1: run.meta is not a JSON object"));
    CHECK(db_scalar(db, "SELECT count(*) FROM run WHERE meta='not json'") == 1);

    /* no such run, no raw primaries */
    gn_err e;
    gn_err_clear(&e);
    gn_norm_report rep;
    CHECK(gn_normalise_path(db, 99, &rep, &e) == GN_ENOTFOUND && strstr(e.msg, "no run 99"));
    CHECK(exec_sql(db, "UPDATE run SET meta='{}'; DELETE FROM stream WHERE kind='primary'") == 0);
    gn_err_clear(&e);
    CHECK(gn_normalise_path(db, co.run, &rep, &e) == GN_ENOTFOUND &&
          strstr(e.msg, "run 1: no raw primary streams to normalise"));

    /* darks at an unused gain range do not move anything */
    spec(&sp, &m);
    CHECK(cap_build(db, &sp, &co) == 0);
    spec(&sp, &m);
    sp.extra_dark_gain = 8;
    sp.extra_dark_off = 50;
    cap_out co2;
    CHECK(cap_build(db2, &sp, &co2) == 0);
    CHECK(db_scalar(db2, "SELECT count(*) FROM sample WHERE gain=8") > 0);
    CHECK(db_scalar(db2, "SELECT count(*) FROM sample JOIN stream s ON s.id=stream_id "
                         "WHERE s.kind<>'dark' AND gain=8") == 0);
    gn_err_clear(&e);
    CHECK_MSG(gn_normalise_path(db, co.run, &rep, &e) == 0, "%s", e.msg);
    CHECK_MSG(gn_normalise_path(db2, co2.run, &rep, &e) == 0, "%s", e.msg);
    CHECK(rep.dark_gains == sp.ngain + 1);
    nt_set a, b;
    CHECK(nt_load(db, co.run, 1, &a) == 0 && nt_load(db2, co2.run, 1, &b) == 0);
    CHECK(a.n == b.n && a.n == co.primary);
    size_t same = 0;
    for (size_t k = 0; k < a.n && k < b.n; k++)
        same += a.v[k].x.v[0] == b.v[k].x.v[0] && a.v[k].x.sigma == b.v[k].x.sigma;
    CHECK(same == a.n);
    free(b.v);

    snprintf(sql, sizeof sql, "UPDATE sample SET v0=v0+1000 WHERE gain=8");
    CHECK(exec_sql(db2, sql) == 0);
    CHECK_MSG(gn_normalise_path(db2, co2.run, &rep, &e) == 0, "%s", e.msg);
    CHECK(nt_load(db2, co2.run, 1, &b) == 0 && b.n == a.n);
    same = 0;
    for (size_t k = 0; k < a.n && k < b.n; k++)
        same += a.v[k].x.v[0] == b.v[k].x.v[0];
    CHECK(same == a.n);
    free(b.v);

    /* control: moving the darks of a used gain moves exactly the samples of that gain */
    CHECK(exec_sql(db2, "UPDATE sample SET v0=v0+1e-3 WHERE gain=1 AND stream_id IN "
                        "(SELECT id FROM stream WHERE kind='dark')") == 0);
    CHECK_MSG(gn_normalise_path(db2, co2.run, &rep, &e) == 0, "%s", e.msg);
    CHECK(nt_load(db2, co2.run, 1, &b) == 0 && b.n == a.n);
    size_t moved = 0, moved_other = 0, g1 = 0;
    for (size_t k = 0; k < a.n && k < b.n; k++) {
        int d = a.v[k].x.v[0] != b.v[k].x.v[0];
        if (a.v[k].x.gain == 1)
            moved += d, g1++;
        else
            moved_other += d;
    }
    fprintf(stderr, "gain-1 darks moved: %zu of %zu gain-1 samples changed, %zu others\n", moved,
            g1, moved_other);
    CHECK(g1 > 0 && moved == g1);
    /* the others move only through the beam integral (references read at gain 1 too) */
    free(a.v), free(b.v);
    cap_remove(db);
    cap_remove(db2);
    return check_done("test_norm_refuse");
}
