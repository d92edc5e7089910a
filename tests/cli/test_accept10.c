/* test_accept10.c — the user acceptance pass on `gonio interp`, `ttree`, `klems` and `eval`
 * (issue 10) through the real binary, on small Lambertian Mountain files the test writes
 * itself: every bad input gives one stderr line naming the place (file:line, byte offset,
 * option, stdin line), exit 2 for usage and 1 for failures, and an older output file
 * survives a failed write byte for byte (the write is cut short by a file-size limit). */
#include "check.h"
#include "cli_run.h"

#include <dirent.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

static char tmp[] = "/tmp/gn-test-accept10-XXXXXX";
static cli_result r;

static int count_lines(const char *s)
{
    int n = 0;
    for (; *s; s++)
        n += *s == '\n';
    return n;
}

/* The first line of stderr, without its newline. */
static const char *first_line(void)
{
    static char buf[1024];
    size_t n = strcspn(r.err, "\n");
    if (n >= sizeof buf)
        n = sizeof buf - 1;
    memcpy(buf, r.err, n);
    buf[n] = 0;
    return buf;
}

/* `gonio ARGS` must exit with status, its first stderr line must contain want, and a
 * failure (status 1) must print exactly one line. */
static void expect(int status, const char *want, const char *fmt, ...)
{
    char args[4096];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(args, sizeof args, fmt, ap);
    va_end(ap);
    cli_run(&r, tmp, "%s", args);
    CHECK_MSG(r.status == status, "%s: exit %d, want %d (%s)", args, r.status, status, r.err);
    CHECK_MSG(strstr(first_line(), want) != NULL, "%s: stderr '%s', want '%s'", args, first_line(),
              want);
    if (status == 1)
        CHECK_MSG(count_lines(r.err) == 1, "%s: %d stderr lines", args, count_lines(r.err));
}

/* A Lambertian (0.3/π) reflection file at θi: a 6° × 15° grid, header of 5 lines, so data
 * line k (from 1) is file line 5 + k. bad_line (file line, 0: none) is replaced by bad. */
static void write_mountain(const char *path, int ti, int bad_line, const char *bad)
{
    FILE *f = fopen(path, "w");
    if (!f)
        exit(1);
    fprintf(f,
            "#pgII [BSDF] data\n#incident_angle\t%d\t0\n#intheta\t%d\n#inphi\t0\n"
            "#format: theta\tphi\tBSDF\n",
            ti, ti);
    int line = 5;
    for (double t = 1.5; t < 86; t += 6)
        for (int k = 0; k < 24; k++) {
            line++;
            if (line == bad_line)
                fprintf(f, "%s\n", bad);
            else
                fprintf(f, "%.4f\t%.4f\t%.6g\n", t, 15.0 * k + 1, 0.3 / M_PI);
        }
    fclose(f);
}

static long slurp_bin(const char *path, unsigned char *buf, size_t n)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return -1;
    long got = (long)fread(buf, 1, n, f);
    fclose(f);
    return got;
}

static void write_bin(const char *path, const unsigned char *b, size_t n)
{
    FILE *f = fopen(path, "wb");
    if (!f || fwrite(b, 1, n, f) != n)
        exit(1);
    fclose(f);
}

static void write_text(const char *path, const char *s)
{
    write_bin(path, (const unsigned char *)s, strlen(s));
}

/* No "*.tmp-*" file left in dir. */
static int no_temporaries(const char *dir)
{
    DIR *d = opendir(dir);
    if (!d)
        return 0;
    int ok = 1;
    struct dirent *de;
    while ((de = readdir(d)))
        if (strstr(de->d_name, ".tmp-"))
            ok = 0;
    closedir(d);
    return ok;
}

/* Run with a file-size limit of lim bytes (SIGXFSZ ignored, so a write fails with EFBIG). */
static void with_fsize_limit(rlim_t lim, int status, const char *want, const char *args)
{
    struct rlimit old, nw;
    getrlimit(RLIMIT_FSIZE, &old);
    nw = old;
    nw.rlim_cur = lim;
    signal(SIGXFSZ, SIG_IGN);
    setrlimit(RLIMIT_FSIZE, &nw);
    expect(status, want, "%s", args);
    setrlimit(RLIMIT_FSIZE, &old);
    signal(SIGXFSZ, SIG_DFL);
}

static unsigned char ref[1 << 20], got[1 << 20];

/* path must still hold ref[0..n) exactly. */
static void unchanged(const char *path, long n)
{
    long m = slurp_bin(path, got, sizeof got);
    CHECK_MSG(m == n && memcmp(ref, got, (size_t)n) == 0, "%s changed (%ld bytes, was %ld)", path,
              m, n);
}

int main(void)
{
    if (!mkdtemp(tmp))
        return 1;
    char p[512], files[2048], ip[512], xml[512];
    int n = 0;
    for (int ti = 0; ti <= 60; ti += 30) {
        snprintf(p, sizeof p, "%s/r_%02d_000.txt", tmp, ti);
        write_mountain(p, ti, 0, NULL);
        n += snprintf(files + n, sizeof files - (size_t)n, " %s", p);
    }
    snprintf(ip, sizeof ip, "%s/l.interp", tmp);
    snprintf(xml, sizeof xml, "%s/l.xml", tmp);
    expect(0, "", "interp --quiet%s -o %s", files, ip);
    long nip = slurp_bin(ip, ref, sizeof ref);
    CHECK(nip > 100);

    /* Mountain files with one bad line in the middle: file line 105 of r_30_000.txt */
    static const char *const bad[][2] = {
        {"1.5 abc 0.1", ":105: field 2: 'abc' is not a number"},
        {"1.5 7 nan", ":105: field 3: 'nan' is not a finite number"},
        {"1.5 7", ":105: expected 3 numbers (theta phi value), found 2"},
        {"-3 7 0.1", ":105: theta -3 outside 0-180"},
        {"95 7 0.1", ":105: output on both sides of the sample"},
    };
    snprintf(p, sizeof p, "%s/bad_r_30_000.txt", tmp);
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        write_mountain(p, 30, 105, bad[k][0]);
        expect(1, bad[k][1], "interp --quiet %s -o %s/b.interp", p, tmp);
        expect(1, bad[k][1], "ttree --quiet %s -o %s/b.xml", p, tmp);
    }
    snprintf(p, sizeof p, "%s/empty.txt", tmp);
    write_text(p, "");
    expect(1, "empty.txt:1: empty file", "interp --quiet %s -o %s/b.interp", p, tmp);
    expect(1, "/none.txt: cannot open: No such file", "interp --quiet %s/none.txt -o %s/b.interp",
           tmp, tmp);

    /* a stored representation among Mountain files is named as such, not parsed as text */
    expect(1, "l.interp: a stored representation (interpolant, fit or XML), not a Mountain file",
           "ttree --quiet %s%s -o %s/m.xml", ip, files, tmp);
    expect(1, "l.interp: a stored representation", "interp --quiet%s %s -o %s/m.interp", files, ip,
           tmp);
    /* the same file twice, by another path too: a usage error naming both arguments */
    expect(2, "r_30_000.txt: given twice (arguments 2 and 4)",
           "interp --quiet%s %s/r_30_000.txt -o %s/d.interp", files, tmp, tmp);
    expect(2, "given twice (arguments 1 and 2)",
           "ttree --quiet %s/r_00_000.txt %s/../%s/r_00_000.txt -o %s/d.xml", tmp, tmp,
           strrchr(tmp, '/') + 1, tmp);
    /* a Mountain file with a UTF-8 byte-order mark, given alone, is still a Mountain file */
    snprintf(p, sizeof p, "%s/bom_r_30_000.txt", tmp);
    write_text(p, "\xef\xbb\xbf");
    {
        char q[512];
        snprintf(q, sizeof q, "%s/r_30_000.txt", tmp);
        long m = slurp_bin(q, got, sizeof got);
        FILE *f = fopen(p, "ab");
        CHECK(f && m > 0 && fwrite(got, 1, (size_t)m, f) == (size_t)m);
        if (f)
            fclose(f);
    }
    expect(0, "", "ttree --quiet %s -o %s/bom.xml --res 3 --tolerance 0.1", p, tmp);

    /* outputs that cannot be made: no file left, one line naming OUT */
    expect(1, "/no/dir/x.interp: cannot create: ", "interp --quiet%s -o %s/no/dir/x.interp", files,
           tmp);
    expect(1, "/no/x.xml: cannot create: ", "ttree --quiet %s -o %s/no/x.xml", ip, tmp);
    expect(1, ": cannot create: Is a directory", "klems --quiet %s -o %s", ip, tmp);
    expect(1, "/dev/null: not a regular file: gonio klems reads its output back",
           "klems --quiet %s -o /dev/null", ip);
    expect(2, "gonio interp: -o: empty file name", "interp --quiet%s -o ''", files);

    /* a write cut short leaves the older file as it was, and no temporary */
    char a[4096];
    snprintf(a, sizeof a, "interp --quiet%s -o %s", files, ip);
    with_fsize_limit(4096, 1, "an older file there is unchanged", a);
    unchanged(ip, nip);
    expect(0, "", "ttree --quiet %s -o %s --res 3 --tolerance 0.1", ip, xml);
    long nx = slurp_bin(xml, ref, sizeof ref);
    CHECK(nx > 1024);
    snprintf(a, sizeof a, "ttree --quiet %s -o %s --res 4 --tolerance 0.05", ip, xml);
    with_fsize_limit((rlim_t)nx / 2, 1, "an older file there is unchanged", a);
    unchanged(xml, nx);
    snprintf(a, sizeof a, "klems --quiet %s -o %s --basis quarter --samples 4", ip, xml);
    with_fsize_limit((rlim_t)nx / 2, 1, "an older file there is unchanged", a);
    unchanged(xml, nx);
    CHECK(no_temporaries(tmp));

    /* an output that is a link is written through: the file it names is replaced (with its
     * permission bits), the link stays a link */
    {
        char tgt[512], lnk[512];
        snprintf(tgt, sizeof tgt, "%s/target.interp", tmp);
        snprintf(lnk, sizeof lnk, "%s/link.interp", tmp);
        write_text(tgt, "old");
        chmod(tgt, 0640);
        CHECK(symlink(tgt, lnk) == 0);
        expect(0, "", "interp --quiet%s -o %s", files, lnk);
        struct stat sl, st;
        CHECK(lstat(lnk, &sl) == 0 && S_ISLNK(sl.st_mode));
        CHECK(stat(tgt, &st) == 0 && (st.st_mode & 07777) == 0640);
        long m = slurp_bin(tgt, got, sizeof got);
        CHECK_MSG(m == nip, "the link's target holds %ld bytes, want the interpolant's %ld", m,
                  nip);
        /* an output that is also an input: refused before it could replace it */
        expect(2, "-o ", "interp --quiet%s -o %s/r_30_000.txt", files, tmp);
        CHECK(strstr(r.err, "is also input argument 2: it would be replaced") != NULL);
        expect(2, "is also input argument 1", "ttree --quiet %s -o %s", lnk, tgt);
        /* a Mountain file through a FIFO (as from a process substitution) is read whole */
        char fifo[512];
        snprintf(fifo, sizeof fifo, "%s/r_30_000.fifo", tmp);
        CHECK(mkfifo(fifo, 0600) == 0);
        expect(0, "",
               "interp --quiet %s/r_00_000.txt %s %s/r_60_000.txt -o %s/f.interp "
               "& cat %s/r_30_000.txt > %s; wait $!",
               tmp, fifo, tmp, tmp, tmp, fifo);
        snprintf(p, sizeof p, "%s/f.interp", tmp);
        long mf = slurp_bin(p, got, sizeof got);
        CHECK_MSG(mf > 100, "interpolant from a FIFO: %ld bytes", mf);
        unlink(fifo);
    }
    CHECK(no_temporaries(tmp));

    /* a truncated or corrupted interpolant: the byte offset of the fault (hand-derived from
     * the layout: magic 8, version/BOM/stats size 12, checksum the last 8 bytes) */
    slurp_bin(ip, ref, sizeof ref);
    snprintf(p, sizeof p, "%s/cut.interp", tmp);
    static const struct {
        long len;
        const char *want;
    } cuts[] = {{0, "cut.interp:0: truncated: magic"},
                {7, "cut.interp:0: truncated: magic"},
                {12, "cut.interp:8: truncated: header"},
                {20, "cut.interp:20: truncated: no body"},
                {100, "cut.interp:92: checksum mismatch"}};
    for (size_t k = 0; k < sizeof cuts / sizeof cuts[0]; k++) {
        write_bin(p, ref, (size_t)cuts[k].len);
        expect(1, cuts[k].want, "eval %s 30 0 30 180", p);
        /* an empty file could be a Mountain file too: the Mountain reader's word */
        expect(1, k ? cuts[k].want : "cut.interp:1: empty file", "ttree --quiet %s -o %s/c.xml", p,
               tmp);
    }
    write_bin(p, ref, (size_t)nip - 1);
    char want[128];
    snprintf(want, sizeof want, "cut.interp:%ld: checksum mismatch", nip - 9);
    expect(1, want, "klems --quiet %s -o %s/c.xml", p, tmp);
    ref[8] = 4; /* the version */
    write_bin(p, ref, (size_t)nip);
    expect(1, "cut.interp:8: version 4, this build reads versions 1 to 3", "eval %s 30 0 30 180",
           p);
    ref[8] = 3;
    ref[2] ^= 0x20; /* the magic */
    write_bin(p, ref, (size_t)nip);
    expect(1, "cut.interp:0: not a gonio interpolant (bad magic)", "eval %s 30 0 30 180", p);

    /* the XML cut in the middle of its tree */
    slurp_bin(xml, ref, sizeof ref);
    snprintf(p, sizeof p, "%s/cut.xml", tmp);
    write_bin(p, ref, (size_t)nx / 2);
    expect(1, "cut.xml:", "eval %s 30 0 30 180", p);
    CHECK(strstr(r.err, "Premature end of data") != NULL);
    expect(1, "cut.xml:", "klems --quiet %s -o %s/c.xml", p, tmp);

    /* FIT.json with a key missing or of the wrong type */
    snprintf(p, sizeof p, "%s/fit.json", tmp);
    write_text(p, "{\"model\":\"walter\",\"parameters\":{\"ksr\":0.9,\"f0r\":0.04,\"alpha_r\":0.08,"
                  "\"kst\":0,\"f0t\":0.04,\"alpha_t\":0.15,\"eta_i\":1,\"eta_o\":1.5}}");
    expect(1, "fit.json: parameters.kd missing", "eval %s 30 0 30 180", p);
    expect(1, "fit.json: parameters.kd missing", "ttree --quiet %s -o %s/f.xml", p, tmp);
    write_text(p, "{\"model\":\"walter\",\"parameters\":{\"kd\":\"x\",\"ksr\":0.9}}");
    expect(1, "fit.json: parameters.kd is not a number", "klems --quiet %s -o %s/f.xml", p, tmp);
    /* an unknown model and a parameter out of its domain name the file */
    write_text(p, "{\"model\":\"foo\",\"parameters\":{}}");
    expect(1, "fit.json: model \"foo\" unknown", "eval %s 30 0 30 180", p);
    write_text(p, "{\"model\":\"walter\",\"parameters\":{\"kd\":0.1,\"ksr\":0.9,\"f0r\":0.04,"
                  "\"alpha_r\":-0.1,\"kst\":0,\"f0t\":0.04,\"alpha_t\":0.15,\"eta_i\":1,"
                  "\"eta_o\":1.5}}");
    expect(1, "fit.json: parameters: alpha_rx -0.1", "eval %s 30 0 30 180", p);

    /* numeric options: the option, the value and the range */
    static const char *const opts[][2] = {
        {"--res abc", "--res 'abc': not a whole number (1..12)"},
        {"--res ''", "--res: empty value (a whole number in 1..12)"},
        {"--res 2.5", "--res 2.5: not a whole number (1..12)"},
        {"--deep 13", "--deep 13: out of range 0..12"},
        {"--tolerance -1", "--tolerance -1: out of range 0..10"},
        {"--budget 0", "--budget 0: out of range 0.0001..1"},
        {"--max-bytes 1.5", "--max-bytes 1.5: not a whole number"},
        {"--digits 5", "--digits 5: out of range 2..4"},
        {"--log-weight x", "--log-weight 'x': not a number (0..10)"},
        {"--threads 2.5", "--threads 2.5: not a whole number (1..8)"},
        {"--threads 0x2", "--threads '0x2': not a whole number"},
        {"--holdout 0.95", "--holdout 0.95: out of range 0..0.9"},
        {"--holdout", "option '--holdout' needs a value"},
    };
    for (size_t k = 0; k < sizeof opts / sizeof opts[0]; k++)
        expect(2, opts[k][1], "ttree --quiet %s -o %s/o.xml %s", ip, tmp, opts[k][0]);
    expect(2, "gonio klems: --samples 1.5: not a whole number (1..65536)",
           "klems %s -o %s/o.xml --samples 1.5", ip, tmp);
    expect(2, "gonio klems: --samples: empty value", "klems %s -o %s/o.xml --samples=", ip, tmp);
    expect(2, "gonio klems: --basis: full, half or quarter", "klems %s -o %s/o.xml --basis 3", ip,
           tmp);
    expect(2, "gonio interp: --threads 9: out of range 1..8", "interp%s -o %s/o.interp --threads 9",
           files, tmp);
    CHECK(no_temporaries(tmp));

    /* eval: angle counts, non-numbers, ranges, and stdin lines by number */
    expect(2, "expected REPR and four angles", "eval %s 30 0 30", ip);
    expect(2, "gonio eval: phi_i 'x' is not a number", "eval %s 30 x 30 180", ip);
    expect(2, "gonio eval: theta_o 190 is outside 0..180", "eval %s 30 0 190 180", ip);
    expect(2, "gonio eval: theta_i -5 is outside 0..180", "eval %s -- -5 0 30 180", ip);
    expect(2, "gonio eval: phi_o inf is not finite", "eval %s 30 0 30 inf", ip);
    expect(1, "/none.interp: cannot open: No such file", "eval %s/none.interp 30 0 30 180", tmp);
    expect(1, ": not a regular file (a directory)", "eval %s 30 0 30 180", tmp);
    snprintf(p, sizeof p, "%s/q.txt", tmp);
    write_text(p, "30 0 30 180\n\n# comment\n30 0 x 180\n");
    expect(1, "gonio eval: stdin:4: theta_o 'x' is not a number", "eval %s - < %s", ip, p);
    CHECK(count_lines(r.out) == 1); /* the good line before it was answered */
    write_text(p, "30 0 30 180\n30 0 30\n");
    expect(1, "stdin:2: expected 4 angles \"theta_i phi_i theta_o phi_o\", found 3",
           "eval %s - < %s", ip, p);
    write_text(p, "30 0 30 180 7\n");
    expect(1, "stdin:1: expected 4 angles \"theta_i phi_i theta_o phi_o\", found more than 4",
           "eval %s - < %s", ip, p);
    /* a negative angle is an argument, not an unknown option */
    expect(0, "", "eval %s 30 -90 30 90", ip);
    CHECK_NEAR(strtod(r.out, NULL), 0.3 / M_PI, 0.1, 0);
    write_text(p, "30 0 200 180\n");
    expect(1, "stdin:1: theta_o 200 is outside 0..180", "eval %s - < %s", ip, p);
    write_bin(p, (const unsigned char *)"30 0\0 30 180\n", 13);
    expect(1, "stdin:1: a NUL byte in the line", "eval %s - < %s", ip, p);
    write_text(p, "30 0 30 180\r\n30 0 40 180");
    expect(0, "", "eval %s - < %s", ip, p);
    CHECK(count_lines(r.out) == 2);
    /* the Lambertian value the interpolant holds, well inside the measured cone */
    CHECK_NEAR(strtod(r.out, NULL), 0.3 / M_PI, 0.1, 0);

    /* --truth: a malformed line by number, a missing file before any work */
    snprintf(p, sizeof p, "%s/truth.txt", tmp);
    static const char *const bad_truth[][3] = {
        {"# ti pi to po bsdf\n0 0 10 0 0.095\n0 0 20 0 0.095\n30 0 abc 0 0.095\n", "4",
         "fewer than 5 numbers"},
        {"0 0 10 0 0.095\n0 0 20 0 0.095 7\n", "2", "text after the 5 numbers"},
        {"0 0 10 0 0.095\n0 0 20 0 0.095\n0 0 190 0 0.095\n", "3", "a theta outside 0..180"},
        {"0 0 10 nan 0.095\n", "1", "a value not finite"}};
    for (size_t k = 0; k < sizeof bad_truth / sizeof bad_truth[0]; k++) {
        char want[256];
        snprintf(want, sizeof want,
                 "truth.txt:%s: expected \"theta_i phi_i theta_o phi_o bsdf\" (%s)",
                 bad_truth[k][1], bad_truth[k][2]);
        write_text(p, bad_truth[k][0]);
        expect(1, want, "ttree --quiet %s -o %s/t.xml --res 3 --tolerance 0.1 --truth %s", ip, tmp,
               p);
    }
    write_text(p, "# ti pi to po bsdf\n0 0 10 0 0.095\n0 0 20 0 0.095\n30 0 abc 0 0.095\n");
    expect(1, "truth.txt:4:", "interp --quiet%s -o %s/t.interp --truth %s", files, tmp, p);
    expect(1, "/none.txt: cannot open: No such file",
           "interp --quiet%s -o %s/t.interp --truth %s/none.txt", files, tmp, tmp);
    expect(1, ": not a regular file (a directory)", "ttree --quiet %s -o %s/t.xml --truth %s", ip,
           tmp, tmp);
    CHECK(no_temporaries(tmp));

    char cmd[600];
    snprintf(cmd, sizeof cmd, "rm -rf %s", tmp);
    if (system(cmd) != 0)
        fprintf(stderr, "could not remove %s\n", tmp);
    return check_done("test_accept10");
}
