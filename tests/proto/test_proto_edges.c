/* test_proto_edges.c — the edges of proto/ the other tests leave: how messages quote a
 * peer's strings and keys (escapes, control characters, the 64-character cut counted in
 * UTF-8 characters, tiny buffers) and name JSON types; every field of the UTC format
 * refused on its own; the request envelope's refusals; and the client's banner and reply
 * paths (a refusal banner, a non-string release, a non-integer major, proto_minor clamped,
 * an ERROR without a message, a late reply before an event, a daemon that has gone away
 * before the request is sent, connect errors with their hints), all on socketpairs and
 * sockets this test sets up, the daemon's lines written before the client reads them. */
#include "check.h"
#include "proto.h"
#include "proto_int.h"

#include <errno.h>
#include <netinet/in.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

static char tmp[] = "/tmp/gn-test-protoedge-XXXXXX";

#define BANNER "{\"class\":\"VERSION\",\"release\":\"r1\",\"proto_major\":1,\"proto_minor\":0}\n"

static void quoting(void)
{
    char b[512];
    CHECK(strcmp(gn_proto_quote(b, sizeof b, "plain"), "\"plain\"") == 0);
    CHECK(strcmp(gn_proto_quote(b, sizeof b, "a\"b\\c"), "\"a\\\"b\\\\c\"") == 0);
    CHECK(strcmp(gn_proto_quote(b, sizeof b, "x\x01y\x7f"), "\"x\\u0001y\\u007f\"") == 0);
    /* 70 characters: cut after 64 with "..." */
    char in[256], want[600];
    memset(in, 'q', 70);
    in[70] = 0;
    snprintf(want, sizeof want, "\"%.64s...\"", in);
    CHECK_MSG(strcmp(gn_proto_quote(b, sizeof b, in), want) == 0, "%s", b);
    /* 64 two-byte characters fit exactly (the cut counts characters, not bytes) */
    in[0] = 0;
    for (int k = 0; k < 64; k++)
        strcat(in, "\xc3\xa9");
    snprintf(want, sizeof want, "\"%s\"", in);
    CHECK_MSG(strcmp(gn_proto_quote(b, sizeof b, in), want) == 0, "%s", b);
    strcat(in, "z"); /* a 65th character is cut */
    snprintf(want, sizeof want, "\"%.128s...\"", in);
    CHECK_MSG(strcmp(gn_proto_quote(b, sizeof b, in), want) == 0, "%s", b);
    /* A small buffer: room for the escape, "...", the quote and the NUL is kept. */
    CHECK_MSG(strcmp(gn_proto_quote(b, 16, "abcdefghijkl"), "\"abcd...\"") == 0, "%s", b);
    b[0] = 'x';
    CHECK(gn_proto_quote(b, 7, "abc")[0] == 0); /* under 8 bytes: empty */
    CHECK(gn_proto_quote(b, 0, "abc") == b);
    /* Keys: plain ones as $.key, the rest quoted in brackets. */
    CHECK(strcmp(gn_proto_key_path(b, sizeof b, "mode"), "$.mode") == 0);
    CHECK(strcmp(gn_proto_key_path(b, sizeof b, "_a9"), "$._a9") == 0);
    CHECK(strcmp(gn_proto_key_path(b, sizeof b, "9a"), "$[\"9a\"]") == 0);
    CHECK(strcmp(gn_proto_key_path(b, sizeof b, ""), "$[\"\"]") == 0);
    CHECK(strcmp(gn_proto_key_path(b, sizeof b, "a-b"), "$[\"a-b\"]") == 0);
    CHECK(strcmp(gn_proto_key_path(b, sizeof b, "A.Z"), "$[\"A.Z\"]") == 0);
    memset(in, 'k', 65);
    in[65] = 0; /* 65 characters are too long to print as is: quoted and cut at 64 */
    snprintf(want, sizeof want, "$[\"%.64s...\"]", in);
    CHECK_MSG(strcmp(gn_proto_key_path(b, sizeof b, in), want) == 0, "%s", b);
    in[64] = 0;
    snprintf(want, sizeof want, "$.%s", in);
    CHECK(strcmp(gn_proto_key_path(b, sizeof b, in), want) == 0);
    /* Type names. */
    const char *js[] = {"{}", "[]", "\"s\"", "1", "1.5", "true", "false", "null"};
    const char *names[] = {"an object", "an array", "a string", "an integer",
                           "a number with a fraction or exponent", "true", "false", "null"};
    for (int k = 0; k < 8; k++) {
        json_t *v = json_loads(js[k], JSON_DECODE_ANY, NULL);
        CHECK(v && strcmp(gn_proto_type_name(v), names[k]) == 0);
        json_decref(v);
    }
}

static void utc_refused(const char *s)
{
    long long t = 12345;
    gn_err e;
    gn_err_clear(&e);
    CHECK_MSG(gn_proto_parse_utc(s, &t, &e) == GN_EFORMAT && t == 12345, "%s accepted", s);
}

static void utc(void)
{
    long long t = 0;
    gn_err e;
    gn_err_clear(&e);
    /* 2000-02-29T23:59:59Z: 30 years of which 7 leap (1972-1996) → 10957 days to
     * 2000-01-01, + 31 + 28 days. */
    CHECK(gn_proto_parse_utc("2000-02-29T23:59:59Z", &t, &e) == 0);
    CHECK(t == (10957LL + 31 + 28) * 86400 + 86399);
    const char *bad[] = {"2000-02-29T23:59:59",   "2000-02-29T23:59:59ZZ", "2000/02-29T23:59:59Z",
                         "2000-02/29T23:59:59Z",  "2000-02-29 23:59:59Z",  "2000-02-29T23.59:59Z",
                         "2000-02-29T23:59.59Z",  "2000-02-29T23:59:59z",  "20x0-02-29T23:59:59Z",
                         "2000-13-01T00:00:00Z",  "2000-00-01T00:00:00Z",  "2000-01-00T00:00:00Z",
                         "1900-02-29T00:00:00Z",  "2001-04-31T00:00:00Z",  "2000-01-01T24:00:00Z",
                         "2000-01-01T00:60:00Z",  "2000-01-01T00:00:60Z",  "2000-01-01T0a:00:00Z",
                         "2000-01-01T00:0a:00Z",  "2000-01-01T00:00:0aZ",  "2000-0a-01T00:00:00Z",
                         "2000-01-0aT00:00:00Z"};
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++)
        utc_refused(bad[k]);
    utc_refused(NULL);
    CHECK(gn_proto_parse_utc("2000-13-01T00:00:00Z", &t, &e) == GN_EFORMAT);
    CHECK_MSG(strcmp(e.msg, "\"2000-13-01T00:00:00Z\": not a valid UTC date and time") == 0, "%s",
              e.msg);
    gn_err_clear(&e);
    CHECK(gn_proto_parse_utc("yesterday", &t, &e) == GN_EFORMAT);
    CHECK_MSG(strcmp(e.msg, "\"yesterday\": expected \"YYYY-MM-DDTHH:MM:SSZ\"") == 0, "%s", e.msg);
    gn_err_clear(&e);
    char buf[32];
    CHECK(gn_proto_format_utc(t, buf, 8, &e) == GN_EINVAL);
    CHECK(strcmp(e.msg, "time buffer of 8 bytes is too small") == 0);
}

static void envelope_refused(const char *line, const char *want, long long want_id)
{
    json_t *m = (json_t *)1;
    int cls = -5;
    long long id = -7;
    gn_err e;
    gn_err_clear(&e);
    int rc = gn_proto_parse_request(line, strlen(line), &m, &cls, &id, &e);
    CHECK_MSG(rc == GN_EFORMAT && m == NULL && strcmp(e.msg, want) == 0 && id == want_id,
              "%s: rc %d id %lld\n   got '%s'\n  want '%s'", line, rc, id, e.msg, want);
}

static void envelope(void)
{
    envelope_refused("[1]", "$: expected an object, got an array", -1);
    envelope_refused("3.5", "$: expected an object, got a number with a fraction or exponent", -1);
    envelope_refused("{\"id\":1}", "$.class: missing (every message names its class)", 1);
    envelope_refused("{\"class\":null,\"id\":2}", "$.class: expected a string, got null", 2);
    envelope_refused("{\"class\":\"status\",\"id\":3}", "$.class: unknown request class \"status\"", 3);
    envelope_refused("{\"class\":\"OK\",\"id\":4}", "$.class: \"OK\" is not a request", 4);
    envelope_refused("{\"class\":\"STATUS\",\"id\":-1}", "$.id: expected an integer >= 0, got -1", -1);
    envelope_refused("{\"class\":\"STATUS\",\"id\":\"1\"}",
                     "$.id: expected an integer >= 0, got a string", -1);
    envelope_refused("{\"class\":\"STATUS\",\"id\":true}", "$.id: expected an integer >= 0, got true",
                     -1);
    /* A refusal quoting a long non-ASCII class stays valid UTF-8, so the ERROR reply
     * carrying it can be built and encoded (jansson refuses invalid UTF-8). */
    {
        char line[512] = "{\"class\":\"";
        for (int k = 0; k < 70; k++)
            strcat(line, "\xc3\xa9");
        strcat(line, "\",\"id\":9}");
        json_t *m0 = NULL;
        int c0;
        long long id0;
        gn_err e0;
        gn_err_clear(&e0);
        CHECK(gn_proto_parse_request(line, strlen(line), &m0, &c0, &id0, &e0) == GN_EFORMAT);
        json_t *err = gn_proto_error(id0, "%s", e0.msg);
        CHECK_MSG(err != NULL, "ERROR reply not built for '%s'", e0.msg);
        char *out = NULL;
        size_t olen = 0;
        CHECK(err && gn_proto_encode(err, &out, &olen, &e0) == 0 && olen > 64 * 2);
        free(out);
        json_decref(err);
    }
    /* Messages from the daemon: any class, the id checked the same way. */
    json_t *m = NULL;
    int cls;
    long long id;
    gn_err e;
    gn_err_clear(&e);
    CHECK(gn_proto_parse_message("{\"class\":\"NEWTHING\"}", 20, &m, &cls, &id, &e) == 0);
    CHECK(cls == GN_PROTO_UNKNOWN && id == -1);
    json_decref(m);
    CHECK(gn_proto_parse_message("{\"class\":\"OK\",\"id\":false}", 25, &m, &cls, &id, &e) ==
          GN_EFORMAT);
    CHECK_MSG(strcmp(e.msg, "$.id: expected an integer >= 0, got false") == 0, "%s", e.msg);
    /* Feeding nothing is a no-op. */
    gn_lineq q;
    gn_lineq_init(&q, 16);
    CHECK(gn_lineq_feed(&q, "", 0, &e) == 0 && gn_lineq_pending(&q) == 0);
    gn_lineq_free(&q);
}

/* A client on a socketpair whose daemon end has already written `daemon_says`; the daemon
 * end is returned in *peer (or closed when peer is NULL). */
static int client_on(const char *daemon_says, gn_client **c, int *peer, gn_err *e)
{
    int sv[2];
    if (socketpair(AF_UNIX, SOCK_STREAM, 0, sv) != 0)
        return -1;
    size_t n = strlen(daemon_says);
    CHECK(write(sv[1], daemon_says, n) == (ssize_t)n);
    if (peer)
        *peer = sv[1];
    else
        close(sv[1]);
    gn_err_clear(e);
    return gn_client_connect_fd(c, sv[0], "pair", 2, e);
}

static void banner_refused(const char *daemon_says, int want_rc, const char *want)
{
    gn_client *c = NULL;
    gn_err e;
    int rc = client_on(daemon_says, &c, NULL, &e);
    CHECK_MSG(rc == want_rc && c == NULL && strcmp(e.msg, want) == 0,
              "rc %d\n   got '%s'\n  want '%s'", rc, e.msg, want);
    gn_client_close(c);
}

static void client(void)
{
    banner_refused("{\"class\":\"ERROR\",\"message\":\"too many clients (16)\"}\n", GN_ESTATE,
                   "pair: the daemon refused the connection: too many clients (16)");
    banner_refused("{\"class\":\"VERSION\",\"release\":5,\"proto_major\":1,\"proto_minor\":0}\n",
                   GN_EFORMAT, "pair: banner $.release: expected a string");
    banner_refused("{\"class\":\"VERSION\",\"release\":\"r\",\"proto_major\":\"1\",\"proto_minor\":0}\n",
                   GN_EFORMAT, "pair: banner $.proto_major: expected an integer");
    banner_refused("{\"class\":\"VERSION\",\"release\":\"r\",\"proto_major\":1}\n", GN_EFORMAT,
                   "pair: banner $.proto_minor: expected an integer");
    banner_refused("{\"class\":\"ERROR\"}\n", GN_EFORMAT,
                   "pair: expected a VERSION banner, got class ERROR");
    banner_refused("{\"class\":\"VERSION\"", GN_EIO,
                   "pair: the daemon closed the connection in the middle of a message");
    banner_refused("", GN_EIO, "pair: the daemon closed the connection");

    /* proto_minor is clamped to 0..1000000. */
    gn_client *c = NULL;
    gn_err e;
    CHECK(client_on("{\"class\":\"VERSION\",\"release\":\"r\",\"proto_major\":1,\"proto_minor\":-3}\n",
                    &c, NULL, &e) == 0);
    CHECK(c && gn_client_proto_minor(c) == 0 && strcmp(gn_client_release(c), "r") == 0);
    gn_client_close(c);
    CHECK(client_on("{\"class\":\"VERSION\",\"release\":\"r\",\"proto_major\":1,"
                    "\"proto_minor\":9000000000}\n",
                    &c, NULL, &e) == 0);
    CHECK(c && gn_client_proto_minor(c) == 1000000);
    gn_client_close(c);

    /* An ERROR reply without a message; then a late reply (id 7) ahead of an event. */
    int peer = -1;
    CHECK(client_on(BANNER "{\"class\":\"ERROR\",\"id\":1}\n{\"class\":\"OK\",\"id\":7}\n"
                           "{\"class\":\"STATE\",\"run\":1,\"from\":\"idle\",\"to\":\"running\"}\n",
                    &c, &peer, &e) == 0);
    if (c) {
        json_t *reply = (json_t *)1;
        /* a timeout beyond INT_MAX ms: the wait is capped, the reply is already there */
        CHECK(gn_client_request(c, gn_proto_request("STATUS"), &reply, 1e10, &e) == GN_ESTATE);
        CHECK_MSG(strcmp(e.msg, "pair: STATUS refused: (no reason)") == 0, "%s", e.msg);
        CHECK(reply == NULL);
        gn_err_clear(&e);
        json_t *ev = NULL;
        CHECK(gn_client_next_event(c, &ev, 1, &e) == 1);
        CHECK(ev && strcmp(gn_proto_class_of(ev), "STATE") == 0);
        json_decref(ev);
        /* The daemon goes away: the next request cannot be sent. */
        close(peer);
        CHECK(gn_client_request(c, gn_proto_request("STATUS"), &reply, 1, &e) == GN_EIO);
        CHECK_MSG(strcmp(e.msg, "pair: the daemon closed the connection") == 0, "%s", e.msg);
        gn_err_clear(&e);
        CHECK(gn_client_next_event(c, &ev, 0, &e) == GN_EIO); /* and stays gone */
        gn_err_clear(&e);
        /* A request that is not one is never sent. */
        json_t *bad = gn_proto_request("PAUSE");
        json_object_set_new(bad, "mode", json_string("sometime"));
        CHECK(gn_client_request(c, bad, &reply, 1, &e) == GN_EFORMAT);
        CHECK_MSG(strncmp(e.msg, "pair: request not sent: $.mode: ", 32) == 0, "%s", e.msg);
        gn_err_clear(&e);
        CHECK(gn_client_request(c, NULL, &reply, 1, &e) == GN_ENOMEM);
        CHECK(strcmp(e.msg, "pair: request not built (out of memory)") == 0);
        gn_err_clear(&e);
        gn_client_close(c);
    }
    gn_client_close(NULL);

    /* Connect errors, with what to check. */
    CHECK(gn_client_connect(&c, "", 1, &e) == GN_EINVAL);
    CHECK(strcmp(e.msg, "socket path: empty") == 0);
    gn_err_clear(&e);
    CHECK(gn_client_connect(&c, NULL, 1, &e) == GN_EINVAL);
    gn_err_clear(&e);
    char path[300], want[400];
    memset(path, 'p', 120);
    path[0] = '/';
    path[120] = 0;
    CHECK(gn_client_connect(&c, path, 1, &e) == GN_EINVAL);
    snprintf(want, sizeof want, "%s: socket path longer than 107 bytes", path);
    CHECK_MSG(strcmp(e.msg, want) == 0, "%s", e.msg);
    gn_err_clear(&e);
    snprintf(path, sizeof path, "%s/none.sock", tmp);
    CHECK(gn_client_connect(&c, path, 1, &e) == GN_EIO && c == NULL);
    snprintf(want, sizeof want, "%s: connect: %s (no such socket: is goniod running?)", path,
             strerror(ENOENT));
    CHECK_MSG(strcmp(e.msg, want) == 0, "%s", e.msg);
    gn_err_clear(&e);
    /* A socket file nobody listens on. */
    snprintf(path, sizeof path, "%s/dead.sock", tmp);
    int fd = socket(AF_UNIX, SOCK_STREAM, 0);
    struct sockaddr_un sa = {.sun_family = AF_UNIX};
    CHECK(strlen(path) < sizeof sa.sun_path);
    memcpy(sa.sun_path, path, strlen(path) + 1 < sizeof sa.sun_path ? strlen(path) + 1
                                                                    : sizeof sa.sun_path - 1);
    CHECK(bind(fd, (struct sockaddr *)&sa, sizeof sa) == 0);
    close(fd);
    CHECK(gn_client_connect(&c, path, -1, &e) == GN_EIO);
    snprintf(want, sizeof want, "%s: connect: %s (is goniod running?)", path,
             strerror(ECONNREFUSED));
    CHECK_MSG(strcmp(e.msg, want) == 0, "%s", e.msg);
    gn_err_clear(&e);
    /* TCP: a port out of range; a closed port. */
    CHECK(gn_client_connect_tcp(&c, "::1", 0, 1, &e) == GN_EINVAL);
    CHECK_MSG(strcmp(e.msg, "[::1]:0: port must be 1-65535") == 0, "%s", e.msg);
    gn_err_clear(&e);
    CHECK(gn_client_connect_tcp(&c, NULL, 70000, 1, &e) == GN_EINVAL);
    CHECK_MSG(strcmp(e.msg, "127.0.0.1:70000: port must be 1-65535") == 0, "%s", e.msg);
    gn_err_clear(&e);
    fd = socket(AF_INET, SOCK_STREAM, 0);
    struct sockaddr_in in = {.sin_family = AF_INET, .sin_addr.s_addr = htonl(INADDR_LOOPBACK)};
    socklen_t sl = sizeof in;
    CHECK(bind(fd, (struct sockaddr *)&in, sizeof in) == 0);
    CHECK(getsockname(fd, (struct sockaddr *)&in, &sl) == 0);
    int port = ntohs(in.sin_port);
    close(fd); /* bound, never listened: the port is closed */
    CHECK(gn_client_connect_tcp(&c, "", port, 1, &e) == GN_EIO);
    snprintf(want, sizeof want, "127.0.0.1:%d: connect: %s (is goniod running?)", port,
             strerror(ECONNREFUSED));
    CHECK_MSG(strcmp(e.msg, want) == 0, "%s", e.msg);
    gn_err_clear(&e);
}

int main(void)
{
    if (!mkdtemp(tmp))
        return 1;
    quoting();
    utc();
    envelope();
    client();
    char cmd[128];
    snprintf(cmd, sizeof cmd, "rm -rf %s", tmp);
    CHECK(system(cmd) == 0);
    return check_done("test_proto_edges");
}
