/* test_cli_roundtrip.c — import → export → import through the real gonio binary on every
 * shared Mountain data set: the second import must hold bit-identical samples and the
 * same header keys, stream for stream. */
#include "check.h"
#include "cli_run.h"

#include <sqlite3.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Every sample of run, ordered by incident direction, hemisphere and sequence, compared
 * between two databases; returns the number of samples compared or -1 on a mismatch. */
static long long compare_runs(const char *db_a, long long run_a, const char *db_b,
                              long long run_b)
{
    static const char *sql =
        "SELECT s.theta_i, s.phi_i, s.hemisphere, s.quantity, s.channels, s.header,"
        " x.theta, x.phi, x.v0, x.v1, x.v2"
        " FROM sample x JOIN stream s ON x.stream_id=s.id WHERE s.run_id=?"
        " ORDER BY s.theta_i, s.phi_i, s.hemisphere, x.id";
    sqlite3 *a, *b;
    sqlite3_stmt *sa, *sb;
    if (sqlite3_open_v2(db_a, &a, SQLITE_OPEN_READONLY, NULL) ||
        sqlite3_open_v2(db_b, &b, SQLITE_OPEN_READONLY, NULL) ||
        sqlite3_prepare_v2(a, sql, -1, &sa, NULL) || sqlite3_prepare_v2(b, sql, -1, &sb, NULL))
        return -1;
    sqlite3_bind_int64(sa, 1, run_a);
    sqlite3_bind_int64(sb, 1, run_b);
    long long n = 0;
    int ra, rb;
    while ((ra = sqlite3_step(sa)) == SQLITE_ROW) {
        rb = sqlite3_step(sb);
        if (rb != SQLITE_ROW) {
            fprintf(stderr, "second import has fewer samples (%lld)\n", n);
            n = -1;
            break;
        }
        for (int c = 0; c < 11; c++) {
            int ta = sqlite3_column_type(sa, c), tb = sqlite3_column_type(sb, c);
            int same = ta == tb;
            if (same && ta == SQLITE_FLOAT)
                same = sqlite3_column_double(sa, c) == sqlite3_column_double(sb, c);
            else if (same && ta != SQLITE_NULL)
                same = strcmp((const char *)sqlite3_column_text(sa, c),
                              (const char *)sqlite3_column_text(sb, c)) == 0;
            if (!same) {
                fprintf(stderr, "sample %lld column %d differs: %s | %s\n", n, c,
                        sqlite3_column_text(sa, c), sqlite3_column_text(sb, c));
                n = -1;
                goto done;
            }
        }
        n++;
    }
    if (n >= 0 && sqlite3_step(sb) == SQLITE_ROW) {
        fprintf(stderr, "second import has more samples\n");
        n = -1;
    }
done:
    sqlite3_finalize(sa);
    sqlite3_finalize(sb);
    sqlite3_close(a);
    sqlite3_close(b);
    return n;
}

int main(void)
{
    const char *data = check_data_dir();
    char tmp[] = "/tmp/gn-test-rt-XXXXXX";
    if (!mkdtemp(tmp))
        return 1;
    static cli_result r;
    const char *sets[] = {"walter-iso", "thin-sheet", "aniso"};
    const long long expect[] = {219140, 219135, 346685}; /* params.json "samples" */
    for (int k = 0; k < 3; k++) {
        char db1[256], db2[256], dir[256];
        snprintf(db1, sizeof db1, "%s/%s-1.db", tmp, sets[k]);
        snprintf(db2, sizeof db2, "%s/%s-2.db", tmp, sets[k]);
        snprintf(dir, sizeof dir, "%s/%s-export", tmp, sets[k]);
        cli_run(&r, tmp, "import mountain %s/mountain/%s/[rt]_*.txt --db %s --json", data,
                sets[k], db1);
        CHECK_MSG(r.status == 0, "import %s: %s", sets[k], r.err);
        long long run1 = 0, streams = 0, samples = 0;
        CHECK(sscanf(r.out, "{\"run\":%lld,\"streams\":%lld,\"samples\":%lld}", &run1, &streams,
                     &samples) == 3);
        CHECK_MSG(samples == expect[k], "%s: %lld samples", sets[k], samples);

        cli_run(&r, tmp, "export mountain %lld --db %s --dir %s", run1, db1, dir);
        CHECK_MSG(r.status == 0, "export %s: %s", sets[k], r.err);
        /* One output line per stream: "path<TAB>count". */
        int lines = 0;
        for (const char *p = r.out; *p; p++)
            lines += *p == '\n';
        CHECK(lines == streams);

        cli_run(&r, tmp, "import mountain %s/*.txt --db %s", dir, db2);
        CHECK_MSG(r.status == 0, "re-import %s: %s", sets[k], r.err);
        long long run2 = atoll(r.out);
        CHECK(run2 == 1);
        long long n = compare_runs(db1, run1, db2, run2);
        CHECK_MSG(n == expect[k], "%s: compared %lld", sets[k], n);

        cli_run(&r, tmp, "runs --db %s --json", db2);
        CHECK(r.status == 0 && strstr(r.out, "\"samples\":") != NULL);
    }
    char cmd[300];
    snprintf(cmd, sizeof cmd, "rm -rf %s", tmp);
    CHECK(system(cmd) == 0);
    return check_done("test_cli_roundtrip");
}
