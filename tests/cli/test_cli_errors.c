/* test_cli_errors.c — the gonio CLI contract on bad input: usage errors exit 2, failures
 * exit 1 with one line naming file:line, a failed multi-file import leaves the database
 * exactly as it was, raw and CIE-XYZ streams are kept apart and round-trip. */
#include "check.h"
#include "cli_run.h"
#include "db_util.h"

#include <sqlite3.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static char tmp[] = "/tmp/gn-test-clierr-XXXXXX";

static void write_file(const char *name, const char *text)
{
    char p[512];
    snprintf(p, sizeof p, "%s/%s", tmp, name);
    FILE *f = fopen(p, "w");
    fputs(text, f);
    fclose(f);
}

static int count_lines(const char *s)
{
    int n = 0;
    for (; *s; s++)
        n += *s == '\n';
    return n;
}

int main(void)
{
    if (!mkdtemp(tmp))
        return 1;
    static cli_result r;
    char db[256];
    snprintf(db, sizeof db, "%s/s.db", tmp);

    cli_run(&r, tmp, "");
    CHECK(r.status == 2);
    cli_run(&r, tmp, "frobnicate");
    CHECK(r.status == 2 && strstr(r.err, "unknown command") != NULL);
    cli_run(&r, tmp, "import --help");
    CHECK(r.status == 0 && strstr(r.out, "usage: gonio import") != NULL);
    cli_run(&r, tmp, "import mountain x.txt");
    CHECK(r.status == 2 && strstr(r.err, "--db") != NULL);
    cli_run(&r, tmp, "import mountain x.txt --db %s --bogus", db);
    CHECK(r.status == 2 && strstr(r.err, "unknown option '--bogus'") != NULL);
    cli_run(&r, tmp, "export mountain zero --db %s --dir %s", db, tmp);
    CHECK(r.status == 2);
    cli_run(&r, tmp, "runs --db");
    CHECK(r.status == 2 && strstr(r.err, "needs a value") != NULL);

    const char *good = "#sample_name\t\"g\"\n#intheta\t10\n#inphi\t0\n"
                       "#format: theta\tphi\tBSDF\n1\t0\t0.5\n2\t10\t0.25\n";
    write_file("good.txt", good);
    write_file("bad.txt", "#sample_name\t\"b\"\n#incident_angle\t20 0\n"
                          "#format: theta phi BSDF\n1 0 0.5\n2 10 0.25\n3 20 0.2x\n");
    cli_run(&r, tmp, "import mountain %s/good.txt --db %s", tmp, db);
    CHECK_MSG(r.status == 0, "%s", r.err);
    CHECK(strcmp(r.out, "1\n") == 0);

    /* A bad third line of data in the second file: nothing of this import stays. */
    cli_run(&r, tmp, "import mountain %s/good.txt %s/bad.txt --db %s", tmp, tmp, db);
    CHECK(r.status == 1);
    CHECK_MSG(strstr(r.err, "bad.txt:6:") != NULL, "stderr: %s", r.err);
    CHECK(count_lines(r.err) == 1);
    CHECK(db_scalar(db, "SELECT count(*) FROM run") == 1);
    CHECK(db_scalar(db, "SELECT count(*) FROM stream") == 1);
    CHECK(db_scalar(db, "SELECT count(*) FROM sample") == 2);

    cli_run(&r, tmp, "import mountain %s/missing.txt --db %s", tmp, db);
    CHECK(r.status == 1 && strstr(r.err, "missing.txt") != NULL);
    cli_run(&r, tmp, "show 7 --db %s", db);
    CHECK(r.status == 1 && strstr(r.err, "no run 7") != NULL);
    cli_run(&r, tmp, "runs --db %s/nope.db", tmp);
    CHECK(r.status == 1 && strstr(r.err, "nope.db") != NULL);

    /* Raw detector data: imported as not normalised; exported only with --raw. */
    write_file("raw.txt", "#pgII [uA] data read from database\n#datapoints_in_file\t2\n"
                          "#incident_angle\t26.8421 0\n#weird_key\tkept value\n"
                          "#format: theta\tphi\t[uA]\n10\t5\t0.098\n20\t5\t-1e-05\n");
    cli_run(&r, tmp, "import mountain %s/raw.txt --db %s --json", tmp, db);
    CHECK_MSG(r.status == 0, "%s", r.err);
    CHECK(strstr(r.out, "\"run\":2") != NULL);
    CHECK(db_scalar(db, "SELECT normalised FROM stream WHERE run_id=2") == 0);
    CHECK(db_scalar(db, "SELECT count(*) FROM stream WHERE run_id=2 AND quantity='raw'") == 1);
    cli_run(&r, tmp, "export mountain 2 --db %s --dir %s/rawout", db, tmp);
    CHECK(r.status == 1 && strstr(r.err, "--raw") != NULL);
    cli_run(&r, tmp, "export mountain 2 --db %s --dir %s/rawout --raw", db, tmp);
    CHECK_MSG(r.status == 0, "%s", r.err);
    char path[512], text[4096];
    snprintf(path, sizeof path, "%s/rawout/r_26.8421_000.txt", tmp);
    slurp(path, text, sizeof text);
    CHECK(strstr(text, "#format:\ttheta\tphi\t[uA]") != NULL);
    CHECK(strstr(text, "#weird_key\tkept value") != NULL);
    CHECK(strstr(text, "20\t5\t-1e-05") != NULL);

    /* CIE-XYZ triplets keep all three channels through export and re-import. */
    write_file("xyz.txt", "#sample_name \"c\"\n#intheta 0\n#inphi 0\n#colorimetry: CIE-XYZ\n"
                          "#format: theta phi BSDF\n100 0 0.1 0.2 0.3\n120 90 0.01 0.02 0.03\n");
    cli_run(&r, tmp, "import mountain %s/xyz.txt --db %s", tmp, db);
    CHECK_MSG(r.status == 0, "%s", r.err);
    CHECK(db_scalar(db, "SELECT count(*) FROM stream WHERE run_id=3 AND hemisphere='t' "
                     "AND channels=3") == 1);
    cli_run(&r, tmp, "export mountain 3 --db %s --dir %s/xyzout --json", db, tmp);
    CHECK_MSG(r.status == 0, "%s", r.err);
    CHECK(strstr(r.out, "t_00_000.txt") != NULL);
    cli_run(&r, tmp, "import mountain %s/xyzout/t_00_000.txt --db %s", tmp, db);
    CHECK(r.status == 0);
    CHECK(db_scalar(db, "SELECT count(*) FROM sample x JOIN stream s ON x.stream_id=s.id "
                     "WHERE s.run_id=4 AND x.v2=0.03 AND x.v1=0.02 AND x.v0=0.01") == 1);

    cli_run(&r, tmp, "show 3 --db %s --json", db);
    CHECK(r.status == 0 && strstr(r.out, "\"hemisphere\":\"t\"") != NULL);

    char cmd[300];
    snprintf(cmd, sizeof cmd, "rm -rf %s", tmp);
    CHECK(system(cmd) == 0);
    return check_done("test_cli_errors");
}
