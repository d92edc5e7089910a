/* test_proto_encode.c — builders and encoder: exact bytes of replies, ERROR, the banner
 * and the events (absent values left out, never null); encode → parse round trips with
 * awkward strings; the encoder's refusals (null anywhere, no class, over the line limit, at
 * the limit exactly); and the UTC time format both ways. */
#include "check.h"
#include "proto.h"

#include <math.h>
#include <stdint.h>
#include <string.h>

/* Encode m (freed) and compare with want (which includes the "\n"). */
static void check_bytes(json_t *m, const char *want, int line)
{
    char *s = NULL;
    size_t n = 0;
    gn_err e = {0};
    int rc = gn_proto_encode(m, &s, &n, &e);
    CHECK_MSG(rc == 0, "line %d: %s", line, e.msg);
    CHECK_MSG(s && n == strlen(want) && strcmp(s, want) == 0, "line %d:\n got  %s want %s", line,
              s ? s : "(null)", want);
    free(s);
    json_decref(m);
}
#define BYTES(m, want) check_bytes((m), (want), __LINE__)

static void test_builders(void)
{
    BYTES(gn_proto_reply("OK", 5), "{\"class\":\"OK\",\"id\":5}\n");
    BYTES(gn_proto_reply("STATUS", -1), "{\"class\":\"STATUS\"}\n");
    BYTES(gn_proto_error(3, "bad %s at %d", "thing", 7),
          "{\"class\":\"ERROR\",\"id\":3,\"message\":\"bad thing at 7\"}\n");
    BYTES(gn_proto_error(-1, "unparseable"), "{\"class\":\"ERROR\",\"message\":\"unparseable\"}\n");
    BYTES(gn_proto_error(1, "%s", "\xff"),
          "{\"class\":\"ERROR\",\"id\":1,\"message\":\"(error message was not valid UTF-8)\"}\n");
    BYTES(gn_proto_banner("0.1.0"),
          "{\"class\":\"VERSION\",\"release\":\"0.1.0\",\"proto_major\":1,\"proto_minor\":0}\n");
    BYTES(gn_proto_request("RUNS"), "{\"class\":\"RUNS\"}\n");
    BYTES(gn_proto_event("LOG"), "{\"class\":\"LOG\"}\n");
    BYTES(gn_proto_event_state(2, "running", "paused", "operator"),
          "{\"class\":\"STATE\",\"run\":2,\"from\":\"running\",\"to\":\"paused\",\"reason\":"
          "\"operator\"}\n");
    BYTES(gn_proto_event_state(2, "idle", "running", NULL),
          "{\"class\":\"STATE\",\"run\":2,\"from\":\"idle\",\"to\":\"running\"}\n");
    BYTES(gn_proto_event_progress(2, 10, 400, 12345, 3600.5),
          "{\"class\":\"PROGRESS\",\"run\":2,\"step\":10,\"steps\":400,\"samples\":12345,"
          "\"eta_s\":3600.5}\n");
    BYTES(gn_proto_event_progress(2, 0, 400, 0, NAN),
          "{\"class\":\"PROGRESS\",\"run\":2,\"step\":0,\"steps\":400,\"samples\":0}\n");
    BYTES(gn_proto_event_progress(2, 0, 400, 0, -1),
          "{\"class\":\"PROGRESS\",\"run\":2,\"step\":0,\"steps\":400,\"samples\":0}\n");
    BYTES(gn_proto_event_event(2, "suspend", "lamp out of band"),
          "{\"class\":\"EVENT\",\"run\":2,\"kind\":\"suspend\",\"detail\":\"lamp out of band\"}\n");
    BYTES(gn_proto_event_event(2, "dark", NULL),
          "{\"class\":\"EVENT\",\"run\":2,\"kind\":\"dark\"}\n");
    CHECK(gn_proto_request(NULL) == NULL);
}

/* encode → parse_message gives back an equal object. */
static void round_trip(json_t *m)
{
    char *s;
    size_t n;
    gn_err e = {0};
    CHECK_MSG(gn_proto_encode(m, &s, &n, &e) == 0, "%s", e.msg);
    CHECK(n > 0 && s[n - 1] == '\n' && memchr(s, '\n', n - 1) == NULL && strlen(s) == n);
    json_t *back;
    int cls;
    long long id;
    CHECK_MSG(gn_proto_parse_message(s, n - 1, &back, &cls, &id, &e) == 0, "%s", e.msg);
    CHECK(json_equal(m, back));
    json_decref(back);
    free(s);
}

static void test_round_trip(void)
{
    json_t *plan = json_pack("{s:s, s:[f,f,f], s:{s:b, s:I}}", "name",
                             "line\nbreak \"quoted\" \\ tab\t \x01 µ° 東京 \xf0\x9f\x98\x80", "x",
                             0.1, 1e-300, -2.5e300, "y", "z", 1, "big", (json_int_t)INT64_MAX);
    json_t *req = gn_proto_request("SUBMIT");
    json_object_set_new(req, "id", json_integer(42));
    json_object_set_new(req, "plan", plan);
    json_object_set_new(req, "start_at", json_string("2031-12-31T23:59:59Z"));
    round_trip(req);

    /* and the request validator accepts what the encoder made */
    char *s;
    size_t n;
    gn_err e = {0};
    CHECK(gn_proto_encode(req, &s, &n, &e) == 0);
    json_t *back;
    int cls;
    long long id;
    CHECK_MSG(gn_proto_parse_request(s, n - 1, &back, &cls, &id, &e) == 0, "%s", e.msg);
    CHECK(cls == GN_PROTO_SUBMIT && id == 42 && json_equal(back, req));
    CHECK(json_real_value(json_array_get(json_object_get(json_object_get(back, "plan"), "x"), 0)) ==
          0.1);
    json_decref(back);
    free(s);
    json_decref(req);

    json_t *ms[] = {
        gn_proto_banner("9.9.9"),
        gn_proto_error(7, "x"),
        gn_proto_event_state(1, "a", "b", "c"),
        gn_proto_event_progress(1, 2, 3, 4, 5.25),
        gn_proto_event_event(1, "k", "d"),
    };
    for (size_t k = 0; k < sizeof ms / sizeof ms[0]; k++) {
        round_trip(ms[k]);
        json_decref(ms[k]);
    }
}

static void test_refusals(void)
{
    char *s = (char *)1;
    size_t n = 1;
    gn_err e = {0};
    CHECK(gn_proto_encode(NULL, &s, &n, &e) == GN_EINVAL && s == NULL && n == 0);
    gn_err_clear(&e);
    json_t *m = json_pack("{s:i}", "id", 1);
    CHECK(gn_proto_encode(m, &s, &n, &e) == GN_EINVAL);
    CHECK(strncmp(e.msg, "$.class:", 8) == 0);
    json_decref(m);
    gn_err_clear(&e);
    m = json_pack("[s]", "OK");
    CHECK(gn_proto_encode(m, &s, &n, &e) == GN_EINVAL);
    json_decref(m);

    gn_err_clear(&e);
    m = json_pack("{s:s, s:i, s:[{s:s},{s:n}]}", "class", "RUNS", "id", 1, "runs", "label", "a",
                  "label");
    CHECK(gn_proto_encode(m, &s, &n, &e) == GN_EINVAL && s == NULL);
    CHECK_MSG(strcmp(e.msg, "$.runs[1].label: null is never sent (leave the field out)") == 0, "%s",
              e.msg);
    json_decref(m);
    gn_err_clear(&e);
    m = json_pack("{s:s, s:n}", "class", "OK", "id");
    CHECK(gn_proto_encode(m, &s, &n, &e) == GN_EINVAL && strncmp(e.msg, "$.id: null", 10) == 0);
    json_decref(m);

    /* the line limit: exactly GN_PROTO_MAX_LINE bytes pass, one more does not */
    m = json_pack("{s:s, s:s}", "class", "STATUS", "pad", "");
    size_t base = json_dumpb(m, NULL, 0, JSON_COMPACT);
    size_t fill = GN_PROTO_MAX_LINE - base;
    char *pad = malloc(fill + 2);
    memset(pad, 'p', fill + 1);
    pad[fill] = '\0';
    json_object_set_new(m, "pad", json_string(pad));
    gn_err_clear(&e);
    CHECK_MSG(gn_proto_encode(m, &s, &n, &e) == 0, "%s", e.msg);
    CHECK(n == GN_PROTO_MAX_LINE + 1);
    gn_lineq q; /* and the framer on the other side takes it */
    gn_lineq_init(&q, 0);
    const char *line;
    size_t len;
    CHECK(gn_lineq_feed(&q, s, n, &e) == 0);
    CHECK(gn_lineq_pop(&q, &line, &len, &e) == 1 && len == GN_PROTO_MAX_LINE);
    gn_lineq_free(&q);
    free(s);
    pad[fill] = 'p';
    pad[fill + 1] = '\0';
    json_object_set_new(m, "pad", json_string(pad));
    gn_err_clear(&e);
    CHECK(gn_proto_encode(m, &s, &n, &e) == GN_ERANGE && s == NULL);
    CHECK_MSG(strstr(e.msg, "STATUS message") && strstr(e.msg, "line limit"), "%s", e.msg);
    free(pad);
    json_decref(m);
}

static void test_utc(void)
{
    struct {
        const char *s;
        long long t;
    } ok[] = {
        {"1970-01-01T00:00:00Z", 0},
        {"2000-03-01T00:00:00Z", 951868800},
        {"2024-02-29T12:34:56Z", 1709210096},
        {"2000-02-29T00:00:00Z", 951782400},
        {"1969-12-31T23:59:59Z", -1},
        {"0000-01-01T00:00:00Z", -62167219200LL},
        {"9999-12-31T23:59:59Z", 253402300799LL},
    };
    gn_err e = {0};
    for (size_t k = 0; k < sizeof ok / sizeof ok[0]; k++) {
        long long t = 12345;
        char buf[32];
        CHECK_MSG(gn_proto_parse_utc(ok[k].s, &t, &e) == 0 && t == ok[k].t, "%s: %lld", ok[k].s, t);
        CHECK(gn_proto_format_utc(ok[k].t, buf, sizeof buf, &e) == 0 && strcmp(buf, ok[k].s) == 0);
    }
    const char *bad[] = {
        "1900-02-29T00:00:00Z",  "2023-02-29T00:00:00Z",
        "2024-04-31T00:00:00Z",  "2024-00-10T00:00:00Z",
        "2024-13-10T00:00:00Z",  "2024-01-00T00:00:00Z",
        "2024-01-01T24:00:00Z",  "2024-01-01T00:60:00Z",
        "2024-01-01T00:00:60Z",  "2024-01-01T00:00:00",
        "2024-01-01T00:00:00Zx", "2024-01-01T00:00:00+00:00",
        "2024-1-01T00:00:00Z",   "2024-01-01T00:00:0xZ",
        "+024-01-01T00:00:00Z",  "",
        "2024-01-01 00:00:00Z",
    };
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        long long t;
        gn_err_clear(&e);
        CHECK_MSG(gn_proto_parse_utc(bad[k], &t, &e) == GN_EFORMAT, "%s", bad[k]);
        CHECK(e.msg[0] == '"');
    }
    CHECK(gn_proto_parse_utc(NULL, &(long long){0}, NULL) == GN_EFORMAT);

    /* format ∘ parse is the identity over the whole range */
    uint64_t r = 88172645463325252ull;
    int bad_rt = 0;
    for (int k = 0; k < 200000; k++) {
        r ^= r << 13, r ^= r >> 7, r ^= r << 17;
        long long t = -62167219200LL + (long long)(r % (253402300799ull + 62167219200ull + 1));
        char buf[32];
        long long back;
        bad_rt += gn_proto_format_utc(t, buf, sizeof buf, NULL) != 0 ||
                  gn_proto_parse_utc(buf, &back, NULL) != 0 || back != t;
    }
    CHECK(bad_rt == 0);
    char buf[32];
    CHECK(gn_proto_format_utc(253402300800LL, buf, sizeof buf, &e) == GN_ERANGE);
    CHECK(gn_proto_format_utc(-62167219201LL, buf, sizeof buf, NULL) == GN_ERANGE);
    CHECK(gn_proto_format_utc(0, buf, 20, NULL) == GN_EINVAL);
}

int main(void)
{
    test_builders();
    test_round_trip();
    test_refusals();
    test_utc();
    return check_done("test_proto_encode");
}
