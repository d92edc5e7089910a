/* test_pab_synth.c — the reader and writer on small files written here (in a mkdtemp
 * directory): every malformed case fails with the right code and "name:LINE:" in the
 * message, and the accepted forms (raw [uA], CIE-XYZ, space-separated headers, unknown keys,
 * #incident_angle, CRLF, blank lines) parse to the expected header and samples. */
#include "pabopto.h"
#include "check.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static char tmpdir[256];
static char pathbuf[512];

static const char *path_of(const char *name)
{
    snprintf(pathbuf, sizeof pathbuf, "%s/%s", tmpdir, name);
    return pathbuf;
}

static const char *put_file(const char *name, const char *text, size_t len)
{
    const char *p = path_of(name);
    FILE *f = fopen(p, "wb");
    if (!f || fwrite(text, 1, len, f) != len || fclose(f) != 0) {
        fprintf(stderr, "cannot write %s\n", p);
        exit(1);
    }
    return p;
}

#define HDR "#format: theta phi BSDF\n#intheta 30\n#inphi 0\n" /* 3 lines */

/* Read file `name` holding `text` to its end and expect a failure with `code`, the message
 * holding "name:LINE:" and `what`; at_open says whether gn_pab_open or gn_pab_next fails.
 * A failed next must stay failed with the same message. */
static void expect_error_len(const char *name, const char *text, size_t len, int at_open, int code,
                             long line, const char *what)
{
    const char *p = put_file(name, text, len);
    char where[300];
    snprintf(where, sizeof where, "%s:%ld:", name, line);
    gn_err e;
    gn_err_clear(&e);
    gn_pab_reader *r = NULL;
    int rc = gn_pab_open(&r, p, &e);
    if (at_open) {
        CHECK_MSG(rc == code && r == NULL, "%s: open rc %d (%s)", name, rc, e.msg);
    } else {
        CHECK_MSG(rc == 0, "%s: open failed: %s", name, e.msg);
        if (rc)
            return;
        gn_pab_sample s;
        long n = 0;
        while ((rc = gn_pab_next(r, &s, &e)) == 1)
            n++;
        CHECK_MSG(rc == code, "%s: next rc %d after %ld samples (%s)", name, rc, n, e.msg);
        gn_err e2;
        gn_err_clear(&e2);
        CHECK_MSG(gn_pab_next(r, &s, &e2) == code && strcmp(e.msg, e2.msg) == 0,
                  "%s: error not sticky: %s", name, e2.msg);
        gn_pab_close(r);
    }
    CHECK_MSG(strstr(e.msg, where) != NULL, "%s: '%s' lacks '%s'", name, e.msg, where);
    CHECK_MSG(strstr(e.msg, what) != NULL, "%s: '%s' lacks '%s'", name, e.msg, what);
}

static void expect_error(const char *name, const char *text, int at_open, int code, long line,
                         const char *what)
{
    expect_error_len(name, text, strlen(text), at_open, code, line, what);
}

/* Open text as `name`, returning the reader (test fails and returns NULL on error). */
static gn_pab_reader *open_text(const char *name, const char *text)
{
    const char *p = put_file(name, text, strlen(text));
    gn_err e;
    gn_err_clear(&e);
    gn_pab_reader *r = NULL;
    int rc = gn_pab_open(&r, p, &e);
    CHECK_MSG(rc == 0, "%s: %s", name, e.msg);
    return rc ? NULL : r;
}

static int next_ok(gn_pab_reader *r, gn_pab_sample *s)
{
    gn_err e;
    gn_err_clear(&e);
    int rc = gn_pab_next(r, s, &e);
    if (rc < 0)
        fprintf(stderr, "unexpected: %s\n", e.msg);
    return rc;
}

static const char *key_value(const gn_pab_header *h, const char *key)
{
    for (size_t i = 0; i < h->nkeys; i++)
        if (strcmp(h->keys[i].key, key) == 0)
            return h->keys[i].value;
    return NULL;
}

static void malformed(void)
{
    expect_error("two.txt", HDR "10 20 0.5\n10 20\n", 0, GN_EFORMAT, 5,
                 "expected 3 numbers (theta phi value), found 2");
    expect_error("four.txt", HDR "10 20 0.5 7\n", 0, GN_EFORMAT, 4, "found 4");
    expect_error("one.txt", HDR "\n10\n", 0, GN_EFORMAT, 5, "found 1");
    const char *xyz = "#format: theta phi BSDF\n#colorimetry: CIE-XYZ\n#incident_angle 10 0\n";
    char buf[512];
    snprintf(buf, sizeof buf, "%s1 2 3 4 5\n1 2 3\n", xyz);
    expect_error("xyz3.txt", buf, 0, GN_EFORMAT, 5,
                 "expected 5 numbers (theta phi X Y Z), found 3");
    snprintf(buf, sizeof buf, "%s1 2 3 4\n", xyz);
    expect_error("xyz4.txt", buf, 0, GN_EFORMAT, 4, "found 4");
    expect_error("text.txt", HDR "10 20 0.5\n10 20 0.5x\n", 0, GN_EFORMAT, 5,
                 "field 3: '0.5x' is not a number");
    expect_error("text1.txt", HDR "abc 20 0.5\n", 0, GN_EFORMAT, 4, "field 1: 'abc'");
    expect_error("nan.txt", HDR "10 nan 1\n", 0, GN_EFORMAT, 4,
                 "field 2: 'nan' is not a finite number");
    expect_error("inf.txt", HDR "10 20 -inf\n", 0, GN_EFORMAT, 4, "not a finite number");
    expect_error("huge.txt", HDR "10 20 1e999\n", 0, GN_EFORMAT, 4, "not a finite number");
    expect_error("theta181.txt", HDR "10 0 1\n181 0 1\n", 0, GN_EFORMAT, 5,
                 "theta 181 outside 0-180");
    expect_error("thetaneg.txt", HDR "-0.5 0 1\n", 0, GN_EFORMAT, 4, "theta -0.5 outside");
    expect_error("both.txt", HDR "10 0 1\n90 0 1\n95 0 1\n", 0, GN_EFORMAT, 6, "both sides");
    expect_error("both2.txt", HDR "170 0 1\n\n90 0 1\n", 0, GN_EFORMAT, 6,
                 "theta 90 is on the front but line 4 is on the back");
    expect_error("late.txt", HDR "10 0 1\n#late\tkey\n", 0, GN_EFORMAT, 5,
                 "header line after data");
    expect_error("empty.txt", "", 1, GN_EFORMAT, 1, "empty file");
    expect_error("blank.txt", "\n  \n\t\n", 1, GN_EFORMAT, 1, "empty file");
    expect_error("nodata.txt", HDR, 1, GN_EFORMAT, 3, "no data lines");
    expect_error("nodata2.txt", HDR "\n\n", 1, GN_EFORMAT, 5, "no data lines");
    expect_error("noformat.txt", "#intheta 30\n#inphi 0\n1 2 3\n", 1, GN_EFORMAT, 3,
                 "header has no '#format:");
    expect_error("noformat2.txt", "#format theta\n#intheta 30\n#inphi 0\n1 2 3\n", 1, GN_EFORMAT, 1,
                 "#format: expected 'theta phi");
    expect_error("noinc.txt", "#format: theta phi BSDF\n#intheta 30\n1 2 3\n", 1, GN_EFORMAT, 3,
                 "no incident phi");
    expect_error("noinc2.txt", "#format: theta phi BSDF\n1 2 3\n", 1, GN_EFORMAT, 2,
                 "no incident direction");
    expect_error("intheta.txt", "#format: theta phi BSDF\n#intheta abc\n#inphi 0\n1 2 3\n", 1,
                 GN_EFORMAT, 2, "#intheta: expected one number (degrees), found 'abc'");
    expect_error("intheta2.txt", "#format: theta phi BSDF\n#intheta 10 20\n#inphi 0\n1 2 3\n", 1,
                 GN_EFORMAT, 2, "#intheta: expected one number");
    expect_error("inphi.txt", "#format: theta phi BSDF\n#intheta 1\n#inphi\n1 2 3\n", 1, GN_EFORMAT,
                 3, "#inphi: expected one number");
    expect_error("thetai.txt", "#format: theta phi BSDF\n#incident_angle 200 0\n1 2 3\n", 1,
                 GN_EFORMAT, 2, "incident theta 200 outside 0-180");
    expect_error("thetai2.txt", "#format: theta phi BSDF\n#intheta -1\n#inphi 0\n1 2 3\n", 1,
                 GN_EFORMAT, 2, "outside 0-180");
    expect_error("inc1.txt", "#format: theta phi BSDF\n#incident_angle 10\n1 2 3\n", 1, GN_EFORMAT,
                 2, "#incident_angle: expected two numbers");
    expect_error("badq.txt", "#pgII x\n#format: theta phi XYZ\n", 1, GN_EFORMAT, 2,
                 "#format: expected 'theta phi BSDF|DSF|BRDF|BTDF|[unit]', found 'theta phi XYZ'");
    expect_error("badq2.txt", "#format: theta phi BSDF extra\n", 1, GN_EFORMAT, 1, "#format:");
    expect_error("color.txt", HDR "#colorimetry: RGB\n1 2 3\n", 1, GN_EFORMAT, 4,
                 "#colorimetry: expected CIE-Y or CIE-XYZ, found 'RGB'");
    expect_error("upphi.txt", HDR "#upphi north\n1 2 3\n", 1, GN_EFORMAT, 4, "#upphi");
    expect_error("dp.txt", HDR "#datapoints_in_file 12x\n1 2 3\n", 1, GN_EFORMAT, 4,
                 "#datapoints_in_file: expected a non-negative integer");
    static const char nul[] = "#format: theta phi BSDF\n#intheta 3\0x\n";
    expect_error_len("nul.txt", nul, sizeof nul - 1, 1, GN_EFORMAT, 2, "NUL byte");
    expect_error_len("nul2.txt", HDR "1 2 3\0 4\n", sizeof HDR + 8, 0, GN_EFORMAT, 4,
                     "is not a number");

    /* A line longer than the cap (1 MiB) is refused; the line number is right. */
    size_t big = (size_t)2 << 20;
    char *longf = malloc(big + 200);
    size_t n = (size_t)sprintf(longf, HDR "1 2 3\n1 2 ");
    memset(longf + n, '3', big);
    n += big;
    longf[n++] = '\n';
    expect_error_len("long.txt", longf, n, 0, GN_EFORMAT, 5, "line longer than 1048576 bytes");
    free(longf);

    /* File not found: GN_EIO naming the path. */
    gn_err e;
    gn_err_clear(&e);
    gn_pab_reader *r = (gn_pab_reader *)&e;
    CHECK(gn_pab_open(&r, path_of("missing.txt"), &e) == GN_EIO && r == NULL);
    CHECK_MSG(strstr(e.msg, "missing.txt: cannot open: No such file") != NULL, "%s", e.msg);

    /* gn_pab_open_fp uses the given name. */
    static const char mem[] = "#format: theta phi BSDF\n#intheta x\n";
    FILE *fp = fmemopen((void *)mem, sizeof mem - 1, "r");
    gn_err_clear(&e);
    CHECK(gn_pab_open_fp(&r, fp, "stream-name", &e) == GN_EFORMAT);
    CHECK_MSG(strstr(e.msg, "stream-name:2: #intheta") != NULL, "%s", e.msg);
    fclose(fp);
}

static void accepted(void)
{
    gn_pab_sample s;
    gn_pab_reader *r;

    /* θ exactly 90 is front: with θi 30 it is reflection together with θ 10. */
    if ((r = open_text("front90.txt", HDR "10 0 1\n90 0 1\n"))) {
        CHECK(gn_pab_hemisphere(r) == 0);
        CHECK(next_ok(r, &s) == 1 && gn_pab_hemisphere(r) == 'r');
        CHECK(next_ok(r, &s) == 1 && s.theta == 90 && s.line == 5);
        CHECK(next_ok(r, &s) == 0);
        CHECK(next_ok(r, &s) == 0);
        gn_pab_close(r);
    }

    /* A raw pgII export: first line is the key "pgII", [uA] unit, tabs. */
    const char *raw = "#pgII [uA] data read from database by pab Ltd \"mountain\"\n"
                      "#sample_label\t\"goldpaper0\"\n"
                      "#incident_angle\t26.8421\t0\n"
                      "#intheta\t26.8421\n#inphi\t0\n"
                      "#mountain_minimum_angle\t0.0014 [deg]\n"
                      "#datapoints_in_file\t2\n"
                      "#format: theta\tphi\t[uA]\n"
                      "26.99\t175.8\t0.0981\n3\t4\t5e-3\n";
    if ((r = open_text("raw.txt", raw))) {
        const gn_pab_header *h = gn_pab_header_get(r);
        CHECK(h->quantity == GN_PAB_RAW && h->unit && strcmp(h->unit, "[uA]") == 0);
        CHECK(h->normalised == 0 && h->channels == 1 && h->datapoints == 2);
        CHECK(h->theta_i == 26.8421 && h->phi_i == 0 && h->upphi == 0);
        CHECK(h->sample_name == NULL && h->sample_label &&
              strcmp(h->sample_label, "goldpaper0") == 0);
        CHECK(h->nkeys == 8 && strcmp(h->keys[0].key, "pgII") == 0 &&
              strcmp(h->keys[0].value, "[uA] data read from database by pab Ltd \"mountain\"") ==
                  0);
        CHECK(strcmp(h->keys[1].value, "\"goldpaper0\"") == 0);
        CHECK(strcmp(h->keys[7].key, "format:") == 0 &&
              strcmp(h->keys[7].value, "theta\tphi\t[uA]") == 0);
        CHECK(next_ok(r, &s) == 1 && s.theta == 26.99 && s.phi == 175.8 && s.v[0] == 0.0981 &&
              s.line == 9 && gn_pab_hemisphere(r) == 'r');
        CHECK(next_ok(r, &s) == 1 && s.v[0] == 5e-3);
        CHECK(next_ok(r, &s) == 0);
        gn_pab_close(r);
    }

    /* CIE-XYZ triplets; θi on the back with back outputs is reflection. */
    const char *xyz = "#sample_name \"xyz sample\"\n#format: theta phi BSDF\n"
                      "#colorimetry: CIE-XYZ\n#intheta 120\n#inphi 45\n"
                      "100 10 0.1 0.2 0.3\n170\t20\t1\t2\t3\n";
    if ((r = open_text("xyz.txt", xyz))) {
        const gn_pab_header *h = gn_pab_header_get(r);
        CHECK(h->channels == 3 && strcmp(h->sample_name, "xyz sample") == 0);
        CHECK(next_ok(r, &s) == 1 && s.v[0] == 0.1 && s.v[1] == 0.2 && s.v[2] == 0.3);
        CHECK(gn_pab_hemisphere(r) == 'r');
        CHECK(next_ok(r, &s) == 1 && s.theta == 170 && s.v[2] == 3);
        CHECK(next_ok(r, &s) == 0);
        gn_pab_close(r);
    }
    if ((r = open_text("ciey.txt", "#colorimetry: cie-y\n" HDR "100 1 2\n"))) {
        CHECK(gn_pab_header_get(r)->channels == 1);
        CHECK(next_ok(r, &s) == 1 && gn_pab_hemisphere(r) == 't');
        gn_pab_close(r);
    }

    /* Space-separated header, runs of spaces, blank lines, leading blanks on data. */
    const char *spaced = "#sample_name   \"spaced name\"\n#format:  theta   phi   DSF  \n"
                         "#intheta    15\n#inphi 0  \n#upphi 90\n  \n10   20    0.5  \n\n\n"
                         " 20 30 0.25\n";
    if ((r = open_text("spaced.txt", spaced))) {
        const gn_pab_header *h = gn_pab_header_get(r);
        CHECK(h->quantity == GN_PAB_DSF && h->upphi == 90 && h->theta_i == 15);
        CHECK(strcmp(h->sample_name, "spaced name") == 0);
        CHECK(strcmp(key_value(h, "format:"), "theta   phi   DSF  ") == 0);
        CHECK(next_ok(r, &s) == 1 && s.line == 7 && s.v[0] == 0.5);
        CHECK(next_ok(r, &s) == 1 && s.line == 10 && s.theta == 20 && s.v[0] == 0.25);
        CHECK(next_ok(r, &s) == 0);
        gn_pab_close(r);
    }

    /* Unknown keys kept in order, including an empty key and an empty value. */
    const char *unk = "#zeta 1\n#alpha two  words\n#format: theta phi BRDF\n#\tno key\n"
                      "#intheta 0\n#weird-key:\t\"x\ty\"\n#inphi 0\n#empty\n"
                      "#comment\t\"(null)\"\n5 5 5\n";
    if ((r = open_text("unknown.txt", unk))) {
        const gn_pab_header *h = gn_pab_header_get(r);
        static const char *want[][2] = {
            {"zeta", "1"},  {"alpha", "two  words"}, {"format:", "theta phi BRDF"},
            {"", "no key"}, {"intheta", "0"},        {"weird-key:", "\"x\ty\""},
            {"inphi", "0"}, {"empty", ""},           {"comment", "\"(null)\""},
        };
        CHECK(h->nkeys == 9 && h->quantity == GN_PAB_BRDF);
        for (size_t i = 0; i < h->nkeys && i < 9; i++)
            CHECK_MSG(strcmp(h->keys[i].key, want[i][0]) == 0 &&
                          strcmp(h->keys[i].value, want[i][1]) == 0,
                      "key %zu: '%s' = '%s'", i, h->keys[i].key, h->keys[i].value);
        CHECK(h->datapoints == -1);
        CHECK(next_ok(r, &s) == 1 && next_ok(r, &s) == 0);
        gn_pab_close(r);
    }

    /* #incident_angle alone; BTDF; outputs on the other side → transmission. */
    if ((r = open_text("incang.txt", "#format: theta phi btdf\n#incident_angle 45 270\n"
                                     "135 0 1\n180 0 2\n"))) {
        const gn_pab_header *h = gn_pab_header_get(r);
        CHECK(h->theta_i == 45 && h->phi_i == 270 && h->quantity == GN_PAB_BTDF);
        CHECK(next_ok(r, &s) == 1 && gn_pab_hemisphere(r) == 't');
        CHECK(next_ok(r, &s) == 1 && s.theta == 180);
        CHECK(next_ok(r, &s) == 0);
        gn_pab_close(r);
    }

    /* CRLF line ends, last line without a newline. */
    if ((r = open_text("crlf.txt", "#format: theta phi BSDF\r\n#intheta 10\r\n#inphi 0\r\n"
                                   "1 2 3\r\n4 5 6"))) {
        const gn_pab_header *h = gn_pab_header_get(r);
        CHECK(strcmp(h->keys[0].value, "theta phi BSDF") == 0);
        CHECK(next_ok(r, &s) == 1 && s.v[0] == 3);
        CHECK(next_ok(r, &s) == 1 && s.v[0] == 6 && s.line == 5);
        CHECK(next_ok(r, &s) == 0);
        gn_pab_close(r);
    }

    /* A long (but allowed) header line is kept whole. */
    size_t big = 300000;
    char *t = malloc(big + 200);
    size_t n = (size_t)sprintf(t, "#mcomment\t");
    for (size_t i = 0; i < big; i++)
        t[n++] = (char)('a' + i % 26);
    n += (size_t)sprintf(t + n, "\n" HDR "1 2 3\n");
    t[n] = '\0';
    if ((r = open_text("longhdr.txt", t))) {
        const char *v = key_value(gn_pab_header_get(r), "mcomment");
        CHECK(v && strlen(v) == big && v[big - 1] == (char)('a' + (big - 1) % 26));
        CHECK(next_ok(r, &s) == 1 && s.line == 5);
        gn_pab_close(r);
    }
    free(t);
}

static int same_bits(double a, double b)
{
    return memcmp(&a, &b, sizeof a) == 0;
}

static void writer(void)
{
    gn_err e;
    gn_err_clear(&e);
    gn_pab_key keys[] = {
        {"pgII", "[BSDF] data, written by test"},
        {"sample_name", "\"w\""},
        {"format:", "theta\tphi\tBSDF"},
        {"colorimetry:", "CIE-XYZ"},
        {"intheta", "30"},
        {"inphi", "0"},
        {"", "no key"},
        {"x", ""},
    };
    size_t nk = sizeof keys / sizeof keys[0];
    const char *p = path_of("w.txt");
    gn_pab_writer *w = NULL;
    CHECK(gn_pab_writer_open(&w, p, keys, nk, 3, &e) == 0);
    const gn_pab_sample in[] = {
        {0.0, -0.0, {0.1 + 0.2, 1e-300, 4.9e-324}, 0},
        {90.0, 359.99999999999994, {-0.0, 1.7976931348623157e308, 123456.789}, 0},
        {1.0 / 3.0, 1e-17, {2.2250738585072014e-308, 5e-324, 1.0}, 0},
    };
    for (size_t i = 0; i < 3; i++)
        CHECK(gn_pab_writer_put(w, &in[i], &e) == 0);
    gn_pab_sample bad = in[0];
    bad.v[2] = NAN;
    CHECK(gn_pab_writer_put(w, &bad, &e) == GN_EINVAL);
    bad = in[0];
    bad.theta = 180.5;
    CHECK(gn_pab_writer_put(w, &bad, &e) == GN_EINVAL);
    CHECK(gn_pab_writer_close(w, &e) == 0);

    gn_err_clear(&e);
    gn_pab_reader *r = NULL;
    CHECK_MSG(gn_pab_open(&r, p, &e) == 0, "%s", e.msg);
    if (r) {
        const gn_pab_header *h = gn_pab_header_get(r);
        CHECK(h->nkeys == nk && h->channels == 3);
        for (size_t i = 0; i < h->nkeys && i < nk; i++)
            CHECK(strcmp(h->keys[i].key, keys[i].key) == 0 &&
                  strcmp(h->keys[i].value, keys[i].value) == 0);
        gn_pab_sample s;
        for (size_t i = 0; i < 3; i++) {
            CHECK(next_ok(r, &s) == 1);
            CHECK(same_bits(s.theta, in[i].theta) && same_bits(s.phi, in[i].phi));
            for (int c = 0; c < 3; c++)
                CHECK_MSG(same_bits(s.v[c], in[i].v[c]), "sample %zu v%d %.17g", i, c, s.v[c]);
            CHECK(s.line == (long)(nk + 1 + i));
        }
        CHECK(next_ok(r, &s) == 0);
        gn_pab_close(r);
    }

    /* Refused before anything is written. */
    gn_pab_key k1[] = {{"two words", "v"}};
    gn_pab_key k2[] = {{"k", "line\nbreak"}};
    gn_pab_key k3[] = {{"k", " leading"}};
    CHECK(gn_pab_writer_open(&w, p, k1, 1, 1, &e) == GN_EINVAL && w == NULL);
    CHECK(gn_pab_writer_open(&w, p, k2, 1, 1, &e) == GN_EINVAL);
    CHECK(gn_pab_writer_open(&w, p, k3, 1, 1, &e) == GN_EINVAL);
    CHECK(gn_pab_writer_open(&w, p, keys, nk, 2, &e) == GN_EINVAL);
    gn_err_clear(&e);
    CHECK(gn_pab_writer_open(&w, path_of("no/such/dir.txt"), keys, nk, 1, &e) == GN_EIO);
    CHECK_MSG(strstr(e.msg, "cannot create") != NULL, "%s", e.msg);
    CHECK(gn_pab_writer_close(NULL, NULL) == 0);

    /* A full disk surfaces as GN_EIO from put or close. */
    if (access("/dev/full", W_OK) == 0) {
        gn_err_clear(&e);
        CHECK(gn_pab_writer_open(&w, "/dev/full", keys, nk, 1, &e) == 0);
        int rc = 0;
        gn_pab_sample s = in[0];
        for (int i = 0; i < 10000 && rc == 0; i++)
            rc = gn_pab_writer_put(w, &s, &e);
        int rc2 = gn_pab_writer_close(w, &e);
        CHECK(rc == GN_EIO || rc2 == GN_EIO);
        CHECK_MSG(strstr(e.msg, "write error") != NULL, "%s", e.msg);
    }

    /* A caller-built header frees cleanly (ASan checks). */
    gn_pab_header h = {0};
    h.nkeys = 1;
    h.keys = malloc(sizeof *h.keys);
    h.keys[0].key = strdup("k");
    h.keys[0].value = strdup("v");
    h.sample_name = strdup("n");
    gn_pab_header_free(&h);
    CHECK(h.keys == NULL && h.nkeys == 0);
    gn_pab_header_free(NULL);
    gn_pab_close(NULL);
    CHECK(strcmp(gn_pab_quantity_name(GN_PAB_DSF), "DSF") == 0);
    CHECK(strcmp(gn_pab_quantity_name(GN_PAB_BTDF), "BTDF") == 0);
}

/* Remove the files this test wrote, then the directory. */
static void cleanup(void)
{
    char cmd[600];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", tmpdir);
    if (system(cmd) != 0)
        fprintf(stderr, "could not remove %s\n", tmpdir);
}

int main(void)
{
    const char *base = getenv("TMPDIR");
    snprintf(tmpdir, sizeof tmpdir, "%s/gn_pab_synth.XXXXXX", base ? base : "/tmp");
    if (!mkdtemp(tmpdir)) {
        perror("mkdtemp");
        return 1;
    }
    malformed();
    accepted();
    writer();
    cleanup();
    return check_done("test_pab_synth");
}
