/* test_pab_checks.c — the Mountain reader's checks added for issue 8 §4, each with the
 * exact message: #datapoints_in_file is enforced both ways, a UTF-8 byte-order mark is
 * skipped, CR-only line endings are refused by name (short and over-long lines),
 * hexadecimal is not a number, #intheta/#inphi and #incident_angle must agree, header
 * text must be UTF-8 and names free of control characters. */
#include "check.h"
#include "pabopto.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static char tmpdir[] = "/tmp/gn-test-pabchecks-XXXXXX";

static const char *put(const char *name, const char *text, size_t len)
{
    static char p[512];
    snprintf(p, sizeof p, "%s/%s", tmpdir, name);
    FILE *f = fopen(p, "wb");
    if (!f || fwrite(text, 1, len, f) != len || fclose(f) != 0) {
        fprintf(stderr, "cannot write %s\n", p);
        exit(1);
    }
    return p;
}

/* Read text (as file name) to its end: the first error's message ("" if none) into msg,
 * the number of samples read into *n. Returns the final code (0: read to the end). */
static int read_all(const char *name, const char *text, size_t len, char *msg, size_t msgsz,
                    long *n)
{
    const char *p = put(name, text, len);
    gn_err e;
    gn_err_clear(&e);
    gn_pab_reader *r = NULL;
    *n = 0;
    int rc = gn_pab_open(&r, p, &e);
    if (!rc) {
        gn_pab_sample s;
        while ((rc = gn_pab_next(r, &s, &e)) == 1)
            (*n)++;
        gn_pab_close(r);
    }
    /* Messages start with the path; keep "name:..." only. */
    const char *m = strstr(e.msg, name);
    snprintf(msg, msgsz, "%s", rc && m ? m : e.msg);
    return rc;
}

/* text must fail with exactly the message want (which starts with "name:LINE: "). */
static void refused(const char *name, const char *text, size_t len, const char *want)
{
    char msg[1024];
    long n;
    int rc = read_all(name, text, len, msg, sizeof msg, &n);
    CHECK_MSG(rc == GN_EFORMAT, "%s: rc %d, %ld samples", name, rc, n);
    CHECK_MSG(strcmp(msg, want) == 0, "%s:\n   got '%s'\n  want '%s'", name, msg, want);
}

#define HDR "#sample_name \"s\"\n#format: theta phi BSDF\n#intheta 30\n#inphi 0\n" /* 4 lines */

int main(void)
{
    if (!mkdtemp(tmpdir))
        return 1;
    char msg[1024];
    long n;

    /* #datapoints_in_file: fewer lines (a truncated file) and more lines are refused. */
    static const char trunc[] = HDR "#datapoints_in_file\t5\n1 0 0.5\n2 0 0.5\n3 0 0.5\n";
    refused("trunc.txt", trunc, strlen(trunc),
            "trunc.txt:5: #datapoints_in_file says 5 data points, the file has 3 (truncated?)");
    static const char extra[] = HDR "#datapoints_in_file 2\n1 0 0.5\n\n2 0 0.5\n3 0 0.5\n";
    refused("extra.txt", extra, strlen(extra),
            "extra.txt:9: data point 3, but #datapoints_in_file at line 5 says 2");
    static const char exact[] = HDR "#datapoints_in_file 3\n1 0 0.5\n2 0 0.5\n3 0 0.5\n";
    CHECK(read_all("exact.txt", exact, strlen(exact), msg, sizeof msg, &n) == 0 && n == 3);
    static const char zero[] = HDR "#datapoints_in_file 0\n1 0 0.5\n";
    refused("zero.txt", zero, strlen(zero),
            "zero.txt:6: data point 1, but #datapoints_in_file at line 5 says 0");
    /* The last declaration counts (repeated keys: the last one wins). */
    static const char twice[] = HDR "#datapoints_in_file 9\n#datapoints_in_file 2\n1 0 1\n2 0 1\n";
    CHECK(read_all("twice.txt", twice, strlen(twice), msg, sizeof msg, &n) == 0 && n == 2);

    /* A UTF-8 byte-order mark before the first header line is skipped. */
    static const char bom[] = "\xef\xbb\xbf" HDR "1 0 0.5\n2 0 0.25\n";
    CHECK_MSG(read_all("bom.txt", bom, strlen(bom), msg, sizeof msg, &n) == 0 && n == 2, "%s", msg);
    gn_err e;
    gn_err_clear(&e);
    gn_pab_reader *r = NULL;
    CHECK(gn_pab_open(&r, put("bom2.txt", bom, strlen(bom)), &e) == 0);
    if (r) {
        const gn_pab_header *h = gn_pab_header_get(r);
        CHECK(h->sample_name && strcmp(h->sample_name, "s") == 0);
        CHECK(h->nkeys == 4 && strcmp(h->keys[0].key, "sample_name") == 0);
        gn_pab_close(r);
    }
    /* Only at the very start. */
    static const char bom_late[] = HDR "\xef\xbb\xbf"
                                       "1 0 0.5\n";
    refused("bomlate.txt", bom_late, strlen(bom_late),
            "bomlate.txt:5: field 1: '\xef\xbb\xbf"
            "1' is not a number");

    /* CR-only line endings: refused by name, short or longer than the line limit. */
    static const char cr[] = "#sample_name \"s\"\r#format: theta phi BSDF\r#intheta 30\r"
                             "#inphi 0\r1 0 0.5\r";
    refused("cr.txt", cr, strlen(cr),
            "cr.txt:1: carriage return inside a line: CR-only line endings are not supported "
            "(convert the file to LF or CRLF line endings)");
    size_t big = (size_t)3 << 20;
    char *crbig = malloc(big);
    if (crbig) {
        size_t o = (size_t)snprintf(crbig, big, "%s",
                                    "#format: theta phi BSDF\r#intheta 3\r"
                                    "#inphi 0\r");
        while (o + 16 < big)
            o += (size_t)snprintf(crbig + o, big - o, "%s", "1 0 0.5\r");
        refused("crbig.txt", crbig, o,
                "crbig.txt:1: line longer than 1048576 bytes with carriage returns in it: CR-only "
                "line endings are not supported (convert the file to LF or CRLF line endings)");
        free(crbig);
    }
    static const char crlf[] = "#format: theta phi BSDF\r\n#intheta 30\r\n#inphi 0\r\n1 0 0.5\r\n";
    CHECK(read_all("crlf.txt", crlf, strlen(crlf), msg, sizeof msg, &n) == 0 && n == 1);

    /* Hexadecimal is not a number here (strtod would read 0x1e as 30). */
    static const char hex[] = HDR "1 0 0.5\n0x1e 0 0.5\n";
    refused("hex.txt", hex, strlen(hex),
            "hex.txt:6: field 1: '0x1e' is not a decimal number (no hexadecimal here)");
    static const char hexv[] = HDR "1 0 -0X1p-3\n";
    refused("hexv.txt", hexv, strlen(hexv),
            "hexv.txt:5: field 3: '-0X1p-3' is not a decimal number (no hexadecimal here)");
    static const char hexh[] = "#format: theta phi BSDF\n#intheta 0x1e\n#inphi 0\n1 0 1\n";
    refused("hexh.txt", hexh, strlen(hexh),
            "hexh.txt:2: #intheta: expected one number (degrees), found '0x1e'");

    /* #intheta / #inphi against #incident_angle: agreeing is fine, disagreeing names both. */
    static const char c1[] = "#format: theta phi BSDF\n#intheta 30\n#inphi 0\n"
                             "#incident_angle 40 0\n1 0 1\n";
    refused("c1.txt", c1, strlen(c1),
            "c1.txt:4: #incident_angle: incident theta 40 conflicts with #intheta at line 2 (30)");
    static const char c2[] = "#format: theta phi BSDF\n#incident_angle 30 90\n#intheta 30\n"
                             "#inphi 45\n1 0 1\n";
    refused("c2.txt", c2, strlen(c2),
            "c2.txt:4: #inphi: incident phi 45 conflicts with #incident_angle at line 2 (90)");
    static const char c3[] = "#format: theta phi BSDF\n#incident_angle 30 0\n#intheta 30.5\n"
                             "#inphi 0\n1 0 1\n";
    refused("c3.txt", c3, strlen(c3),
            "c3.txt:3: #intheta: incident theta 30.5 conflicts with #incident_angle at line 2 "
            "(30)");
    static const char same[] = "#format: theta phi BSDF\n#intheta 30.0\n#inphi 360\n"
                               "#incident_angle 30 0\n1 0 1\n";
    CHECK_MSG(read_all("same.txt", same, strlen(same), msg, sizeof msg, &n) == 0 && n == 1, "%s",
              msg);

    /* Header text must be UTF-8; names must not hold control characters. */
    static const char latin1[] = "#sample_name \"caf\xe9\"\n#format: theta phi BSDF\n#intheta 3\n"
                                 "#inphi 0\n1 0 1\n";
    refused("latin1.txt", latin1, strlen(latin1),
            "latin1.txt:1: header text is not valid UTF-8 (byte 0xe9 at column 18)");
    static const char other[] = HDR "#comment \xc0\xaf\n1 0 1\n";
    refused("other.txt", other, strlen(other),
            "other.txt:5: header text is not valid UTF-8 (byte 0xc0 at column 10)");
    static const char esc[] = "#sample_name \"a\x1b[2Jb\"\n#format: theta phi BSDF\n#intheta 3\n"
                              "#inphi 0\n1 0 1\n";
    refused("esc.txt", esc, strlen(esc),
            "esc.txt:1: #sample_name: control character U+001B in the name");
    static const char c1ctl[] = "#sample_label x\xc2\x9b"
                                "1m\n#format: theta phi BSDF\n"
                                "#intheta 3\n#inphi 0\n1 0 1\n";
    refused("c1ctl.txt", c1ctl, strlen(c1ctl),
            "c1ctl.txt:1: #sample_label: control character U+009B in the name");
    static const char utf8[] =
        "#sample_name \"caf\xc3\xa9 \xe2\x82\xac\"\n#format: theta phi BSDF\n"
        "#intheta 3\n#inphi 0\n1 0 1\n";
    CHECK_MSG(read_all("utf8.txt", utf8, strlen(utf8), msg, sizeof msg, &n) == 0 && n == 1, "%s",
              msg);

    char cmd[600];
    snprintf(cmd, sizeof cmd, "rm -rf %s", tmpdir);
    if (system(cmd) != 0)
        fprintf(stderr, "could not remove %s\n", tmpdir);
    return check_done("test_pab_checks");
}
