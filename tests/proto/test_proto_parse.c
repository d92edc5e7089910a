/* test_proto_parse.c — request validation: every request class accepted in its good
 * forms (defaults filled in), and refused — with the exact JSON path at the start of the
 * message and the id recovered when it was valid — for unknown or non-request classes,
 * missing or wrong ids, unknown keys, wrong types, bad start_at, duplicate keys, non-objects,
 * garbage bytes and truncated JSON. Also the reply/event envelope parser and the class table. */
#include "check.h"
#include "proto.h"

#include <string.h>

typedef struct good {
    const char *line;
    int cls;
    long long id;
} good;

static const good goods[] = {
    {"{\"class\":\"STATUS\",\"id\":0}", GN_PROTO_STATUS, 0},
    {"{\"id\":7,\"class\":\"STATUS\"}", GN_PROTO_STATUS, 7},
    {" \t{\"class\":\"RUNS\",\"id\":3} ", GN_PROTO_RUNS, 3},
    {"{\"class\":\"RESUME\",\"id\":9007199254740993}", GN_PROTO_RESUME, 9007199254740993LL},
    {"{\"class\":\"ABORT\",\"id\":4}", GN_PROTO_ABORT, 4},
    {"{\"class\":\"SUBMIT\",\"id\":5,\"plan\":{}}", GN_PROTO_SUBMIT, 5},
    {"{\"class\":\"SUBMIT\",\"id\":6,\"plan\":{\"sample\":{\"name\":\"grey felt\",\"x\":[1,2.5]}},"
     "\"start_at\":\"2024-02-29T23:59:59Z\"}",
     GN_PROTO_SUBMIT, 6},
    {"{\"class\":\"PAUSE\",\"id\":8}", GN_PROTO_PAUSE, 8},
    {"{\"class\":\"PAUSE\",\"id\":8,\"mode\":\"immediate\"}", GN_PROTO_PAUSE, 8},
    {"{\"class\":\"PAUSE\",\"id\":8,\"mode\":\"deferred\"}", GN_PROTO_PAUSE, 8},
    {"{\"class\":\"WATCH\",\"id\":10}", GN_PROTO_WATCH, 10},
    {"{\"class\":\"WATCH\",\"id\":11,\"enable\":false}", GN_PROTO_WATCH, 11},
    {"{\"class\":\"WATCH\",\"id\":12,\"enable\":true}", GN_PROTO_WATCH, 12},
};

static void test_good(void)
{
    for (size_t k = 0; k < sizeof goods / sizeof goods[0]; k++) {
        const good *g = &goods[k];
        json_t *m = NULL;
        int cls = -5;
        long long id = -5;
        gn_err e = {0};
        int rc = gn_proto_parse_request(g->line, strlen(g->line), &m, &cls, &id, &e);
        CHECK_MSG(rc == 0, "%s: %s", g->line, e.msg);
        CHECK_MSG(cls == g->cls && id == g->id, "%s: cls %d id %lld", g->line, cls, id);
        CHECK(m && json_integer_value(json_object_get(m, "id")) == g->id);
        json_decref(m);
    }

    /* defaults are filled in; given values are kept */
    json_t *m;
    int cls;
    long long id;
    gn_err e = {0};
    const char *s = "{\"class\":\"PAUSE\",\"id\":1}";
    CHECK(gn_proto_parse_request(s, strlen(s), &m, &cls, &id, &e) == 0);
    CHECK(strcmp(json_string_value(json_object_get(m, "mode")), "deferred") == 0);
    json_decref(m);
    s = "{\"class\":\"PAUSE\",\"id\":1,\"mode\":\"immediate\"}";
    CHECK(gn_proto_parse_request(s, strlen(s), &m, &cls, &id, &e) == 0);
    CHECK(strcmp(json_string_value(json_object_get(m, "mode")), "immediate") == 0);
    json_decref(m);
    s = "{\"class\":\"WATCH\",\"id\":1}";
    CHECK(gn_proto_parse_request(s, strlen(s), &m, &cls, &id, &e) == 0);
    CHECK(json_is_true(json_object_get(m, "enable")));
    json_decref(m);
    s = "{\"class\":\"WATCH\",\"id\":1,\"enable\":false}";
    CHECK(gn_proto_parse_request(s, strlen(s), &m, &cls, &id, &e) == 0);
    CHECK(json_is_false(json_object_get(m, "enable")));
    json_decref(m);
    s = "{\"class\":\"SUBMIT\",\"id\":1,\"plan\":{\"a\":null},\"start_at\":\"2030-01-01T00:00:"
        "00Z\"}";
    CHECK(gn_proto_parse_request(s, strlen(s), &m, &cls, &id, &e) == 0); /* plan: daemon's */
    CHECK(json_is_object(json_object_get(m, "plan")));
    CHECK(strcmp(json_string_value(json_object_get(m, "start_at")), "2030-01-01T00:00:00Z") == 0);
    CHECK(json_object_get(m, "mode") == NULL);
    json_decref(m);
}

typedef struct bad {
    const char *line;
    long long id;       /* the id the parser should still recover, or -1 */
    const char *prefix; /* the message starts with exactly this */
} bad;

static const bad bads[] = {
    /* classes */
    {"{\"class\":\"FOO\",\"id\":1}", 1, "$.class: unknown request class \"FOO\""},
    {"{\"class\":\"status\",\"id\":1}", 1, "$.class: unknown request class \"status\""},
    {"{\"class\":\"OK\",\"id\":2}", 2, "$.class: \"OK\" is not a request"},
    {"{\"class\":\"STATE\",\"id\":2}", 2, "$.class: \"STATE\" is not a request"},
    {"{\"class\":\"VERSION\",\"id\":2}", 2, "$.class: \"VERSION\" is not a request"},
    {"{\"id\":5}", 5, "$.class: missing"},
    {"{\"class\":5,\"id\":1}", 1, "$.class: expected a string, got an integer"},
    {"{\"class\":null,\"id\":1}", 1, "$.class: expected a string, got null"},
    {"{\"class\":\"\\u0001x\\\"\",\"id\":1}", 1, "$.class: unknown request class \"\\u0001x\\\"\""},
    /* ids */
    {"{\"class\":\"STATUS\"}", -1, "$.id: missing (every request carries an integer id)"},
    {"{\"class\":\"STATUS\",\"id\":\"1\"}", -1, "$.id: expected an integer >= 0, got a string"},
    {"{\"class\":\"STATUS\",\"id\":-1}", -1, "$.id: expected an integer >= 0, got -1"},
    {"{\"class\":\"STATUS\",\"id\":1.0}", -1, "$.id: expected an integer >= 0, got a number"},
    {"{\"class\":\"STATUS\",\"id\":null}", -1, "$.id: expected an integer >= 0, got null"},
    {"{\"class\":\"STATUS\",\"id\":99999999999999999999}", -1, "$: invalid JSON at line 1"},
    /* unknown keys */
    {"{\"class\":\"STATUS\",\"id\":1,\"verbose\":true}", 1,
     "$.verbose: unknown key (STATUS takes no fields)"},
    {"{\"class\":\"RESUME\",\"id\":1,\"mode\":\"immediate\"}", 1,
     "$.mode: unknown key (RESUME takes no fields)"},
    {"{\"class\":\"ABORT\",\"id\":1,\"force\":1}", 1,
     "$.force: unknown key (ABORT takes no fields)"},
    {"{\"class\":\"RUNS\",\"id\":1,\"limit\":10}", 1,
     "$.limit: unknown key (RUNS takes no fields)"},
    {"{\"class\":\"SUBMIT\",\"id\":1,\"plna\":{}}", 1,
     "$.plna: unknown key (SUBMIT takes plan, start_at)"},
    {"{\"class\":\"PAUSE\",\"id\":1,\"when\":\"now\"}", 1,
     "$.when: unknown key (PAUSE takes mode)"},
    {"{\"class\":\"WATCH\",\"id\":1,\"enabled\":true}", 1,
     "$.enabled: unknown key (WATCH takes enable)"},
    {"{\"class\":\"STATUS\",\"id\":1,\"a b\":1}", 1, "$[\"a b\"]: unknown key"},
    {"{\"class\":\"STATUS\",\"id\":1,\"\":1}", 1, "$[\"\"]: unknown key"},
    /* SUBMIT */
    {"{\"class\":\"SUBMIT\",\"id\":3}", 3, "$.plan: missing (SUBMIT requires it)"},
    {"{\"class\":\"SUBMIT\",\"id\":3,\"start_at\":\"2030-01-01T00:00:00Z\"}", 3,
     "$.plan: missing (SUBMIT requires it)"},
    {"{\"class\":\"SUBMIT\",\"id\":3,\"plan\":[]}", 3, "$.plan: expected an object, got an array"},
    {"{\"class\":\"SUBMIT\",\"id\":3,\"plan\":\"quick.json\"}", 3,
     "$.plan: expected an object, got a string"},
    {"{\"class\":\"SUBMIT\",\"id\":3,\"plan\":null}", 3, "$.plan: expected an object, got null"},
    {"{\"class\":\"SUBMIT\",\"id\":3,\"plan\":{},\"start_at\":1700000000}", 3,
     "$.start_at: expected a UTC time \"YYYY-MM-DDTHH:MM:SSZ\", got an integer"},
    {"{\"class\":\"SUBMIT\",\"id\":3,\"plan\":{},\"start_at\":\"2023-02-29T00:00:00Z\"}", 3,
     "$.start_at: expected a UTC time \"YYYY-MM-DDTHH:MM:SSZ\", got \"2023-02-29T00:00:00Z\""},
    {"{\"class\":\"SUBMIT\",\"id\":3,\"plan\":{},\"start_at\":\"2024-01-01 00:00:00Z\"}", 3,
     "$.start_at: expected a UTC time"},
    {"{\"class\":\"SUBMIT\",\"id\":3,\"plan\":{},\"start_at\":\"2024-01-01T00:00:00+01:00\"}", 3,
     "$.start_at: expected a UTC time"},
    {"{\"class\":\"SUBMIT\",\"id\":3,\"plan\":{},\"start_at\":\"2024-01-01T00:00:00.5Z\"}", 3,
     "$.start_at: expected a UTC time"},
    {"{\"class\":\"SUBMIT\",\"id\":3,\"plan\":{},\"start_at\":\"2024-01-01T24:00:00Z\"}", 3,
     "$.start_at: expected a UTC time"},
    {"{\"class\":\"SUBMIT\",\"id\":3,\"plan\":{},\"start_at\":\"2024-01-01T00:00:60Z\"}", 3,
     "$.start_at: expected a UTC time"},
    {"{\"class\":\"SUBMIT\",\"id\":3,\"plan\":{},\"start_at\":\"2024-01-01t00:00:00z\"}", 3,
     "$.start_at: expected a UTC time"},
    /* PAUSE, WATCH */
    {"{\"class\":\"PAUSE\",\"id\":4,\"mode\":\"later\"}", 4,
     "$.mode: expected \"deferred\" or \"immediate\", got \"later\""},
    {"{\"class\":\"PAUSE\",\"id\":4,\"mode\":\"Immediate\"}", 4,
     "$.mode: expected \"deferred\" or \"immediate\""},
    {"{\"class\":\"PAUSE\",\"id\":4,\"mode\":1}", 4,
     "$.mode: expected \"deferred\" or \"immediate\", got an integer"},
    {"{\"class\":\"PAUSE\",\"id\":4,\"mode\":null}", 4,
     "$.mode: expected \"deferred\" or \"immediate\", got null"},
    {"{\"class\":\"WATCH\",\"id\":4,\"enable\":\"yes\"}", 4,
     "$.enable: expected true or false, got a string"},
    {"{\"class\":\"WATCH\",\"id\":4,\"enable\":1}", 4,
     "$.enable: expected true or false, got an integer"},
    /* JSON itself */
    {"{\"class\":\"STATUS\",\"id\":1,\"id\":2}", -1, "$: invalid JSON at line 1 column"},
    {"{\"class\":\"STATUS\",\"class\":\"RUNS\",\"id\":1}", -1, "$: invalid JSON at line 1 column"},
    {"[{\"class\":\"STATUS\",\"id\":1}]", -1, "$: expected an object, got an array"},
    {"\"STATUS\"", -1, "$: expected an object, got a string"},
    {"42", -1, "$: expected an object, got an integer"},
    {"null", -1, "$: expected an object, got null"},
    {"\xff\xfe\x01garbage", -1, "$: invalid JSON at line 1 column"},
    {"hello", -1, "$: invalid JSON at line 1 column"},
    {"{\"class\":\"STATUS\xff\",\"id\":1}", -1, "$: invalid JSON at line 1 column"},
    {"{\"class\":\"STATUS\",\"id\":1", -1, "$: invalid JSON at line 1 column"},
    {"{\"class\":\"SUBMIT\",\"id\":1,\"plan\":{\"a\":[1,2", -1, "$: invalid JSON at line 1 column"},
    {"{\"class\":\"STATUS\",\"id\":1} x", -1, "$: invalid JSON at line 1 column"},
    {"{\"class\":\"STATUS\",\"id\":1}{\"class\":\"RUNS\",\"id\":2}", -1,
     "$: invalid JSON at line 1"},
    {"{'class':'STATUS','id':1}", -1, "$: invalid JSON at line 1 column"},
    {"", -1, "$: invalid JSON at line"},
    {"   ", -1, "$: invalid JSON at line"},
};

static void test_bad(void)
{
    for (size_t k = 0; k < sizeof bads / sizeof bads[0]; k++) {
        const bad *b = &bads[k];
        json_t *m = (json_t *)1;
        int cls = -5;
        long long id = -5;
        gn_err e = {0};
        int rc = gn_proto_parse_request(b->line, strlen(b->line), &m, &cls, &id, &e);
        CHECK_MSG(rc == GN_EFORMAT && e.code == GN_EFORMAT, "%s: rc %d", b->line, rc);
        CHECK_MSG(m == NULL && cls == GN_PROTO_UNKNOWN, "%s", b->line);
        CHECK_MSG(id == b->id, "%s: id %lld, want %lld", b->line, id, b->id);
        CHECK_MSG(strncmp(e.msg, b->prefix, strlen(b->prefix)) == 0, "%s:\n   got  %s\n   want %s",
                  b->line, e.msg, b->prefix);
    }

    /* jansson's own words survive: duplicate key named, position given */
    gn_err e = {0};
    json_t *m;
    int cls;
    long long id;
    const char *s = "{\"class\":\"STATUS\",\"id\":1,\"id\":2}";
    CHECK(gn_proto_parse_request(s, strlen(s), &m, &cls, &id, &e) == GN_EFORMAT);
    CHECK_MSG(strstr(e.msg, "duplicate object key") && strstr(e.msg, "id"), "%s", e.msg);

    /* an embedded NUL byte, a hostile very long class, deep nesting: refused, bounded */
    gn_err_clear(&e);
    static const char nul[] = "{\"class\":\"S\0\",\"id\":1}";
    CHECK(gn_proto_parse_request(nul, sizeof nul - 1, &m, &cls, &id, &e) == GN_EFORMAT);
    char longcls[3000];
    int n = snprintf(longcls, sizeof longcls, "{\"class\":\"");
    memset(longcls + n, 'A', 2000);
    snprintf(longcls + n + 2000, sizeof longcls - (size_t)n - 2000, "\",\"id\":1}");
    gn_err_clear(&e);
    CHECK(gn_proto_parse_request(longcls, strlen(longcls), &m, &cls, &id, &e) == GN_EFORMAT);
    CHECK_MSG(strlen(e.msg) < 200 && strstr(e.msg, "AAA...\""), "%s", e.msg);
    char deep[20100];
    n = snprintf(deep, sizeof deep, "{\"class\":\"SUBMIT\",\"id\":1,\"plan\":{\"a\":");
    for (int k = 0; k < 10000; k++)
        deep[n++] = '[';
    deep[n] = '\0';
    gn_err_clear(&e);
    CHECK(gn_proto_parse_request(deep, strlen(deep), &m, &cls, &id, &e) == GN_EFORMAT);
    CHECK(strncmp(e.msg, "$: invalid JSON", 15) == 0);
}

static void test_message(void)
{
    json_t *m;
    int cls;
    long long id;
    gn_err e = {0};
    const char *s = "{\"class\":\"OK\",\"id\":3}";
    CHECK(gn_proto_parse_message(s, strlen(s), &m, &cls, &id, &e) == 0);
    CHECK(cls == GN_PROTO_OK && id == 3);
    json_decref(m);
    s = "{\"class\":\"STATE\",\"run\":1,\"from\":\"idle\",\"to\":\"running\"}";
    CHECK(gn_proto_parse_message(s, strlen(s), &m, &cls, &id, &e) == 0);
    CHECK(cls == GN_PROTO_STATE && id == -1);
    json_decref(m);
    s = "{\"class\":\"FUTURE\",\"x\":[null]}"; /* a newer minor version's event: accepted */
    CHECK(gn_proto_parse_message(s, strlen(s), &m, &cls, &id, &e) == 0);
    CHECK(cls == GN_PROTO_UNKNOWN && id == -1 && m);
    json_decref(m);
    s = "{\"class\":\"STATUS\",\"id\":1,\"state\":\"idle\",\"anything\":[1]}";
    CHECK(gn_proto_parse_message(s, strlen(s), &m, &cls, &id, &e) == 0);
    json_decref(m);
    s = "{\"class\":\"OK\",\"id\":\"x\"}";
    CHECK(gn_proto_parse_message(s, strlen(s), &m, &cls, &id, &e) == GN_EFORMAT && !m && id == -1);
    CHECK_MSG(strncmp(e.msg, "$.id: expected an integer", 25) == 0, "%s", e.msg);
    gn_err_clear(&e);
    s = "{\"id\":1}";
    CHECK(gn_proto_parse_message(s, strlen(s), &m, &cls, &id, &e) == GN_EFORMAT);
    CHECK(strncmp(e.msg, "$.class: missing", 16) == 0);
    gn_err_clear(&e);
    s = "{\"class\":\"OK\",";
    CHECK(gn_proto_parse_message(s, strlen(s), &m, &cls, &id, &e) == GN_EFORMAT);
}

static void test_classes(void)
{
    int requests = 0;
    for (int k = GN_PROTO_UNKNOWN + 1; k < GN_PROTO_NCLASSES; k++) {
        const char *n = gn_proto_class_name(k);
        CHECK(n && gn_proto_class_lookup(n) == k);
        requests += gn_proto_class_is_request(k);
    }
    CHECK(requests == 7);
    CHECK(gn_proto_class_is_request(GN_PROTO_SUBMIT) && !gn_proto_class_is_request(GN_PROTO_OK));
    CHECK(gn_proto_class_name(GN_PROTO_UNKNOWN) == NULL);
    CHECK(gn_proto_class_name(GN_PROTO_NCLASSES) == NULL && gn_proto_class_name(-3) == NULL);
    CHECK(gn_proto_class_lookup("nope") == GN_PROTO_UNKNOWN);
    CHECK(gn_proto_class_lookup(NULL) == GN_PROTO_UNKNOWN);
    json_t *m = json_pack("{s:s}", "class", "RUNS");
    CHECK(strcmp(gn_proto_class_of(m), "RUNS") == 0);
    json_decref(m);
    m = json_pack("{s:i}", "class", 3);
    CHECK(gn_proto_class_of(m) == NULL && gn_proto_class_of(NULL) == NULL);
    json_decref(m);
}

int main(void)
{
    test_good();
    test_bad();
    test_message();
    test_classes();
    return check_done("test_proto_parse");
}
