/* test_cli_import_refuse.c — what a refused `gonio import mountain` leaves behind (issue
 * 8 §4): a database it would have created does not exist afterwards, an existing one is
 * byte for byte what it was; and each refusal is one line naming file:line (a truncated
 * file against #datapoints_in_file, hexadecimal, #intheta against #incident_angle,
 * CR-only line ends), while a file with a UTF-8 byte-order mark imports. */
#include "check.h"
#include "cli_run.h"
#include "db_util.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static char tmp[] = "/tmp/gn-test-cliimprefuse-XXXXXX";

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

/* The whole file at path (malloc'd, length in *n), or NULL. */
static char *slurp_all(const char *path, size_t *n)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    size_t cap = 1 << 16, len = 0;
    char *b = malloc(cap);
    size_t got;
    while (b && (got = fread(b + len, 1, cap - len, f)) > 0) {
        len += got;
        if (len == cap)
            b = realloc(b, cap *= 2);
    }
    fclose(f);
    *n = len;
    return b;
}

static int exists(const char *path)
{
    return access(path, F_OK) == 0;
}

#define GOOD "#sample_name\t\"g\"\n#intheta\t10\n#inphi\t0\n#format: theta\tphi\tBSDF\n"

/* Import name into db expecting a refusal whose one line of stderr holds where. */
static void refused(const char *db, const char *name, const char *where)
{
    static cli_result r;
    cli_run(&r, tmp, "import mountain %s/good.txt %s/%s --db %s", tmp, tmp, name, db);
    CHECK_MSG(r.status == 1, "%s: exit %d", name, r.status);
    char want[600];
    snprintf(want, sizeof want, "gonio import: %s/%s:%s\n", tmp, name, where);
    CHECK_MSG(strcmp(r.err, want) == 0, "%s:\n   got '%s'\n  want '%s'", name, r.err, want);
}

int main(void)
{
    if (!mkdtemp(tmp))
        return 1;
    static cli_result r;
    char newdb[300], db[300], p[400];
    snprintf(newdb, sizeof newdb, "%s/new.db", tmp);
    snprintf(db, sizeof db, "%s/s.db", tmp);
    write_file("good.txt", GOOD "1\t0\t0.5\n2\t10\t0.25\n");
    write_file("trunc.txt", GOOD "#datapoints_in_file\t4\n1\t0\t0.5\n2\t10\t0.25\n3\t10\t0.2\n");
    write_file("hex.txt", GOOD "1\t0\t0.5\n0x1e\t10\t0.25\n");
    write_file("both.txt", "#sample_name\t\"b\"\n#intheta\t10\n#inphi\t0\n"
                           "#incident_angle\t20 0\n#format: theta phi BSDF\n1 0 0.5\n");
    write_file("cr.txt", "#sample_name\t\"b\"\r#intheta\t10\r#inphi\t0\r"
                         "#format: theta phi BSDF\r1 0 0.5\r");
    write_file("bom.txt", "\xef\xbb\xbf" GOOD "1\t0\t0.5\n");

    /* A refused import into a new path leaves no database (nor its -wal/-shm). */
    static const char *const bad[] = {"trunc.txt", "hex.txt", "both.txt", "cr.txt"};
    static const char *const where[] = {
        "5: #datapoints_in_file says 4 data points, the file has 3 (truncated?)",
        "6: field 1: '0x1e' is not a decimal number (no hexadecimal here)",
        "4: #incident_angle: incident theta 20 conflicts with #intheta at line 2 (10)",
        "1: carriage return inside a line: CR-only line endings are not supported (convert "
        "the file to LF or CRLF line endings)",
    };
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        refused(newdb, bad[k], where[k]);
        CHECK_MSG(!exists(newdb), "%s: a refused import left %s", bad[k], newdb);
        snprintf(p, sizeof p, "%s-wal", newdb);
        CHECK(!exists(p));
        snprintf(p, sizeof p, "%s-shm", newdb);
        CHECK(!exists(p));
    }
    /* A first file that cannot be opened does not create one either. */
    cli_run(&r, tmp, "import mountain %s/missing.txt --db %s", tmp, newdb);
    CHECK(r.status == 1 && !exists(newdb));

    /* An existing database is left exactly as it was. */
    cli_run(&r, tmp, "import mountain %s/good.txt --db %s", tmp, db);
    CHECK_MSG(r.status == 0 && strcmp(r.out, "1\n") == 0, "%s", r.err);
    size_t n0 = 0, n1 = 0;
    char *before = slurp_all(db, &n0);
    CHECK(before != NULL && n0 > 0);
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++)
        refused(db, bad[k], where[k]);
    char *after = slurp_all(db, &n1);
    CHECK(after != NULL && n1 == n0 && before && memcmp(before, after, n0) == 0);
    free(before);
    free(after);
    CHECK(db_scalar(db, "SELECT count(*) FROM run") == 1);
    CHECK(db_scalar(db, "SELECT count(*) FROM sample") == 2);
    CHECK(db_ok(db));

    /* A byte-order mark is no reason to refuse. */
    cli_run(&r, tmp, "import mountain %s/bom.txt --db %s", tmp, db);
    CHECK_MSG(r.status == 0 && strcmp(r.out, "2\n") == 0, "bom: %s", r.err);
    CHECK(db_scalar(db, "SELECT count(*) FROM run WHERE sample_name = 'g'") == 2);

    char cmd[400];
    snprintf(cmd, sizeof cmd, "rm -rf %s", tmp);
    if (system(cmd) != 0)
        fprintf(stderr, "could not remove %s\n", tmp);
    return check_done("test_cli_import_refuse");
}
