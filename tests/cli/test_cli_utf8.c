/* test_cli_utf8.c — `gonio show` and `gonio runs` print any bytes the database holds
 * (issue 8 §4: show --json crashed and runs --json dropped the run on a non-UTF-8 sample
 * name): JSON gets U+FFFD for invalid bytes, the terminal gets \xNN for invalid bytes and
 * control characters, nothing is dropped; a long UTF-8 name is cut on a character
 * boundary; import refuses non-UTF-8 header text with file:line. */
#include "check.h"
#include "cli_run.h"
#include "db_util.h"

#include <sqlite3.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static char tmp[] = "/tmp/gn-test-cliutf8-XXXXXX";

static void write_file(const char *name, const char *text)
{
    char p[512];
    snprintf(p, sizeof p, "%s/%s", tmp, name);
    FILE *f = fopen(p, "w");
    if (!f)
        exit(1);
    fputs(text, f);
    fclose(f);
}

/* Run one statement on db read-write; 0 on success. */
static int db_exec(const char *db, const char *sql)
{
    sqlite3 *d;
    int rc = sqlite3_open(db, &d);
    if (rc == SQLITE_OK)
        rc = sqlite3_exec(d, sql, NULL, NULL, NULL);
    sqlite3_close(d);
    return rc;
}

int main(void)
{
    if (!mkdtemp(tmp))
        return 1;
    static cli_result r;
    char db[300];
    snprintf(db, sizeof db, "%s/s.db", tmp);
    write_file("a.txt", "#sample_name\t\"a\"\n#intheta\t10\n#inphi\t0\n"
                        "#format: theta\tphi\tBSDF\n1\t0\t0.5\n2\t10\t0.25\n");
    cli_run(&r, tmp, "import mountain %s/a.txt --db %s", tmp, db);
    CHECK_MSG(r.status == 0 && strcmp(r.out, "1\n") == 0, "%s", r.err);
    cli_run(&r, tmp, "import mountain %s/a.txt --db %s", tmp, db);
    CHECK_MSG(r.status == 0 && strcmp(r.out, "2\n") == 0, "%s", r.err);

    /* Bytes no importer writes now, but an old gonio or another tool may have: Latin-1
     * e-acute, an escape sequence, a C1 control. */
    CHECK(db_exec(db, "UPDATE run SET sample_name = CAST(x'636166e91b5b324ac29b' AS TEXT) "
                      "WHERE id = 1") == SQLITE_OK);
    cli_run(&r, tmp, "show 1 --db %s --json", db);
    CHECK_MSG(r.status == 0, "show --json: exit %d: %s", r.status, r.err);
    CHECK_MSG(strstr(r.out, "\"sample_name\":\"caf\xef\xbf\xbd\\u001B[2J\xc2\x9b\"") != NULL,
              "show --json: %s", r.out);
    CHECK(strstr(r.out, "\"stream_list\":[{") != NULL);
    cli_run(&r, tmp, "runs --db %s --json", db);
    CHECK_MSG(r.status == 0, "runs --json: exit %d: %s", r.status, r.err);
    CHECK_MSG(strstr(r.out, "\"id\":1,") != NULL && strstr(r.out, "\"id\":2,") != NULL,
              "runs --json dropped a run: %s", r.out);
    CHECK(strstr(r.out, "caf\xef\xbf\xbd\\u001B[2J") != NULL);
    cli_run(&r, tmp, "show 1 --db %s", db);
    CHECK_MSG(r.status == 0 && strstr(r.out, "sample \"caf\\xe9\\x1b[2J\\xc2\\x9b\"") != NULL,
              "show: %s", r.out);
    CHECK(strchr(r.out, '\x1b') == NULL);
    cli_run(&r, tmp, "runs --db %s", db);
    CHECK_MSG(r.status == 0 && strstr(r.out, "caf\\xe9\\x1b[2J\\xc2\\x9b\n") != NULL, "runs: %s",
              r.out);
    CHECK(strchr(r.out, '\x1b') == NULL);
    /* Other stored text goes the same way. */
    CHECK(db_exec(db, "UPDATE run SET uuid = CAST(x'ff' AS TEXT) WHERE id = 2") == SQLITE_OK);
    cli_run(&r, tmp, "show 2 --db %s --json", db);
    CHECK_MSG(r.status == 0 && strstr(r.out, "\"uuid\":\"\xef\xbf\xbd\"") != NULL, "%s", r.out);

    /* A valid name longer than the run listing keeps (127 bytes) is cut before the
     * character the cut would split, so it is still listed. */
    char name[200] = "#sample_name\t\"";
    size_t o = strlen(name);
    for (int k = 0; k < 126; k++)
        name[o++] = 'n';
    snprintf(name + o, sizeof name - o, "%s",
             "\xc3\xa9\xc3\xa9\"\n#intheta\t10\n#inphi\t0\n"
             "#format: theta\tphi\tBSDF\n1\t0\t0.5\n");
    write_file("long.txt", name);
    cli_run(&r, tmp, "import mountain %s/long.txt --db %s", tmp, db);
    CHECK_MSG(r.status == 0 && strcmp(r.out, "3\n") == 0, "%s", r.err);
    cli_run(&r, tmp, "runs --db %s --json", db);
    char want[200];
    snprintf(want, sizeof want, "\"sample_name\":\"%.126s\",", name + 14);
    CHECK_MSG(r.status == 0 && strstr(r.out, "\"id\":3,") != NULL && strstr(r.out, want), "%s",
              r.out);

    /* Import refuses what it cannot store as text, naming file:line. */
    write_file("latin1.txt", "#sample_name\t\"caf\xe9\"\n#intheta\t10\n#inphi\t0\n"
                             "#format: theta\tphi\tBSDF\n1\t0\t0.5\n");
    cli_run(&r, tmp, "import mountain %s/latin1.txt --db %s", tmp, db);
    CHECK(r.status == 1);
    CHECK_MSG(strstr(r.err, "latin1.txt:1: header text is not valid UTF-8 (byte 0xe9 at column "
                            "18)\n") != NULL,
              "%s", r.err);
    CHECK(db_scalar(db, "SELECT count(*) FROM run") == 3);

    char cmd[400];
    snprintf(cmd, sizeof cmd, "rm -rf %s", tmp);
    if (system(cmd) != 0)
        fprintf(stderr, "could not remove %s\n", tmp);
    return check_done("test_cli_utf8");
}
