/* test_proto_lineq.c — the line framer: the same stream cut at every and at random chunk
 * boundaries gives the same lines; CRLF and blank lines; over-long lines reported in
 * their place, discarded and recovered from, with memory bounded; many lines per chunk. */
#include "check.h"
#include "proto.h"

#include <stdint.h>
#include <string.h>

/* What a stream framed into: lines joined by '|', "<E>" for each over-long error. */
typedef struct out {
    char text[4096];
    int lines, errors;
} out;

static void drain(gn_lineq *q, out *o)
{
    const char *line;
    size_t len;
    int rc;
    gn_err e = {0};
    while ((rc = gn_lineq_pop(q, &line, &len, &e)) != 0) {
        size_t at = strlen(o->text);
        if (rc < 0) {
            CHECK(rc == GN_ERANGE);
            CHECK(strstr(e.msg, "longer than") != NULL);
            gn_err_clear(&e);
            snprintf(o->text + at, sizeof o->text - at, "<E>|");
            o->errors++;
        } else {
            CHECK(line[len] == '\0');
            snprintf(o->text + at, sizeof o->text - at, "%.*s|", (int)len, line);
            o->lines++;
        }
    }
}

/* Feed s in chunks whose sizes come from cuts[] (cycled), popping after each feed. */
static void frame(const char *s, size_t n, size_t max, const size_t *cuts, size_t ncuts, out *o)
{
    gn_lineq q;
    gn_lineq_init(&q, max);
    memset(o, 0, sizeof *o);
    size_t off = 0, k = 0;
    gn_err e = {0};
    while (off < n) {
        size_t c = cuts[k++ % ncuts];
        if (c > n - off)
            c = n - off;
        CHECK(gn_lineq_feed(&q, s + off, c, &e) == 0);
        off += c;
        drain(&q, o);
    }
    gn_lineq_free(&q);
}

static void test_every_split(void)
{
    const char *s = "{\"class\":\"STATUS\",\"id\":1}\nbb\r\n\nccc\n\r\nlast\n";
    const char *want = "{\"class\":\"STATUS\",\"id\":1}|bb|ccc|last|";
    size_t n = strlen(s);
    out o;
    /* every fixed chunk size */
    for (size_t c = 1; c <= n; c++) {
        frame(s, n, 0, &c, 1, &o);
        CHECK_MSG(strcmp(o.text, want) == 0, "chunk %zu: %s", c, o.text);
    }
    /* every pair of cut points */
    for (size_t a = 1; a < n; a++)
        for (size_t b = a + 1; b < n; b++) {
            size_t cuts[3] = {a, b - a, n};
            frame(s, n, 0, cuts, 3, &o);
            CHECK_MSG(strcmp(o.text, want) == 0, "cuts %zu,%zu: %s", a, b, o.text);
        }
}

static void test_random_chunks(void)
{
    /* 2000 numbered lines, mixed LF / CRLF, cut at pseudo-random places */
    static char s[2000 * 16];
    size_t n = 0;
    for (int k = 0; k < 2000; k++)
        n += (size_t)snprintf(s + n, sizeof s - n, "line%d%s", k, k % 3 ? "\n" : "\r\n");
    uint32_t r = 12345;
    size_t cuts[997];
    for (size_t k = 0; k < 997; k++) {
        r = r * 1103515245u + 12345u;
        cuts[k] = 1 + (r >> 16) % 40;
    }
    gn_lineq q;
    gn_lineq_init(&q, 0);
    gn_err e = {0};
    size_t off = 0, k = 0;
    int next = 0, bad = 0;
    while (off < n) {
        size_t c = cuts[k++ % 997];
        if (c > n - off)
            c = n - off;
        CHECK(gn_lineq_feed(&q, s + off, c, &e) == 0);
        off += c;
        const char *line;
        size_t len;
        while (gn_lineq_pop(&q, &line, &len, &e) == 1) {
            char want[32];
            snprintf(want, sizeof want, "line%d", next++);
            bad += len != strlen(want) || memcmp(line, want, len) != 0;
        }
    }
    CHECK(next == 2000);
    CHECK(bad == 0);
    CHECK(gn_lineq_pending(&q) == 0);
    gn_lineq_free(&q);
}

static void test_crlf_blank_nul(void)
{
    size_t all = 1 << 20;
    out o;
    frame("x\r\n\r\n\n\na\rb\n", 12, 0, &all, 1, &o);
    CHECK_MSG(strcmp(o.text, "x|a\rb|") == 0, "%s", o.text);

    gn_lineq q;
    gn_lineq_init(&q, 0);
    gn_err e = {0};
    const char *line;
    size_t len;
    CHECK(gn_lineq_feed(&q, "a\0b\n", 4, &e) == 0);
    CHECK(gn_lineq_pop(&q, &line, &len, &e) == 1);
    CHECK(len == 3 && line[0] == 'a' && line[1] == '\0' && line[2] == 'b');
    /* pending counts the incomplete tail */
    CHECK(gn_lineq_feed(&q, "abc", 3, &e) == 0);
    CHECK(gn_lineq_pop(&q, &line, &len, &e) == 0);
    CHECK(gn_lineq_pending(&q) == 3);
    CHECK(gn_lineq_feed(&q, "\r", 1, &e) == 0);
    CHECK(gn_lineq_pending(&q) == 4);
    CHECK(gn_lineq_feed(&q, "\n", 1, &e) == 0);
    CHECK(gn_lineq_pending(&q) == 0);
    CHECK(gn_lineq_pop(&q, &line, &len, &e) == 1 && len == 3 && memcmp(line, "abc", 3) == 0);
    gn_lineq_free(&q);
}

static void test_overlong(void)
{
    out o;
    size_t all = 4096, one = 1;
    /* max 8: exactly 8 passes, 9 fails, 8 + CR passes, 9 + CR fails — in place */
    const char *s = "12345678\n123456789\n12345678\r\n123456789\r\nok\n";
    frame(s, strlen(s), 8, &all, 1, &o);
    CHECK_MSG(strcmp(o.text, "12345678|<E>|12345678|<E>|ok|") == 0, "%s", o.text);
    frame(s, strlen(s), 8, &one, 1, &o);
    CHECK_MSG(strcmp(o.text, "12345678|<E>|12345678|<E>|ok|") == 0, "%s", o.text);

    /* two over-long lines between good ones, all in one chunk */
    s = "a\nXXXXXXXXXXXXXXXXXXXX\nb\nYYYYYYYYYYYYYYYYYYYYYYYY\r\nc\n";
    frame(s, strlen(s), 8, &all, 1, &o);
    CHECK_MSG(strcmp(o.text, "a|<E>|b|<E>|c|") == 0, "%s", o.text);
    CHECK(o.errors == 2 && o.lines == 3);

    /* reported before its newline arrives; the rest is discarded until the newline */
    gn_lineq q;
    gn_lineq_init(&q, 8);
    gn_err e = {0};
    const char *line;
    size_t len;
    CHECK(gn_lineq_feed(&q, "good\n0123456789", 15, &e) == 0);
    CHECK(gn_lineq_pop(&q, &line, &len, &e) == 1 && len == 4);
    CHECK(gn_lineq_pop(&q, &line, &len, &e) == GN_ERANGE);
    gn_err_clear(&e);
    CHECK(gn_lineq_pop(&q, &line, &len, &e) == 0);
    CHECK(gn_lineq_pending(&q) == 1);
    CHECK(gn_lineq_feed(&q, "more garbage", 12, &e) == 0);
    CHECK(gn_lineq_pop(&q, &line, &len, &e) == 0); /* reported once, not again */
    CHECK(gn_lineq_feed(&q, "tail\nnext\n", 10, &e) == 0);
    CHECK(gn_lineq_pop(&q, &line, &len, &e) == 1 && len == 4 && memcmp(line, "next", 4) == 0);
    CHECK(gn_lineq_pending(&q) == 0);
    gn_lineq_free(&q);
}

static void test_memory_bounded(void)
{
    /* 16 MiB without a newline, max 1 KiB: buffers stay small */
    static char junk[65536];
    memset(junk, 'x', sizeof junk);
    gn_lineq q;
    gn_lineq_init(&q, 1024);
    gn_err e = {0};
    const char *line;
    size_t len;
    int errors = 0;
    for (int k = 0; k < 256; k++) {
        CHECK(gn_lineq_feed(&q, junk, sizeof junk, &e) == 0);
        while (gn_lineq_pop(&q, &line, &len, &e) < 0) {
            errors++;
            gn_err_clear(&e);
        }
    }
    CHECK(errors == 1);
    CHECK(q.tail_cap <= 1025);
    CHECK(q.rec_cap <= 4 * sizeof junk);
    CHECK(gn_lineq_feed(&q, "\n{}\n", 4, &e) == 0);
    CHECK(gn_lineq_pop(&q, &line, &len, &e) == 1 && len == 2);
    gn_lineq_free(&q);
}

static void test_default_max_and_many(void)
{
    /* default max is GN_PROTO_MAX_LINE: 1 MiB passes, 1 MiB + 1 does not */
    size_t n = GN_PROTO_MAX_LINE;
    char *big = malloc(2 * n + 8);
    memset(big, 'a', 2 * n + 8);
    big[n] = '\n';         /* line 1: n bytes */
    big[2 * n + 2] = '\n'; /* line 2: n + 1 bytes */
    gn_lineq q;
    gn_lineq_init(&q, 0);
    gn_err e = {0};
    const char *line;
    size_t len;
    CHECK(gn_lineq_feed(&q, big, 2 * n + 3, &e) == 0);
    CHECK(gn_lineq_pop(&q, &line, &len, &e) == 1 && len == n);
    CHECK(gn_lineq_pop(&q, &line, &len, &e) == GN_ERANGE);
    CHECK(gn_lineq_pop(&q, &line, &len, &e) == 0);
    free(big);

    /* 20000 lines in one chunk */
    size_t cap = 20000 * 24, off = 0;
    char *many = malloc(cap);
    for (int k = 0; k < 20000; k++)
        off += (size_t)snprintf(many + off, cap - off, "{\"n\":%d}\n", k);
    CHECK(gn_lineq_feed(&q, many, off, &e) == 0);
    int got = 0, bad = 0;
    while (gn_lineq_pop(&q, &line, &len, &e) == 1) {
        char want[32];
        snprintf(want, sizeof want, "{\"n\":%d}", got++);
        bad += strcmp(line, want) != 0;
    }
    CHECK(got == 20000 && bad == 0);
    free(many);
    gn_lineq_free(&q);
}

int main(void)
{
    test_every_split();
    test_random_chunks();
    test_crlf_blank_nul();
    test_overlong();
    test_memory_bounded();
    test_default_max_and_many();
    return check_done("test_proto_lineq");
}
