/* test_plan_input.c — plan input issue 8 §4 found accepted: start_at goes through the
 * protocol's one UTC parser (2025-02-31T23:00:60Z is refused), control characters in
 * names are refused with their JSON path, a repeated incident direction is an error
 * naming both paths, and `gonio plan check` refuses an instrument (or plan) that is not
 * a regular file instead of reading /dev/zero or blocking on a FIFO. */
#include "check.h"
#include "daemon.h"
#include "proto.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>

static char tmp[] = "/tmp/gn-test-planinput-XXXXXX";

/* Parse a plan whose text is the JSON body below with `extra` spliced into the root and
 * `incident` as the incident object; message into msg (empty on success). */
static int parse(const char *sample, const char *incident, const char *extra, char *msg, size_t n,
                 gn_plan *out)
{
    char text[4096];
    snprintf(text, sizeof text, "{\"sample\": %s, \"incident\": %s%s}", sample, incident, extra);
    gn_err e;
    gn_err_clear(&e);
    gn_plan p;
    int rc = gn_plan_parse(&p, text, strlen(text), "p.json", &e);
    snprintf(msg, n, "%s", rc ? e.msg : "");
    if (!rc && out)
        *out = p;
    else if (!rc)
        gn_plan_free(&p);
    return rc;
}

#define NAME "{\"name\": \"s\"}"
#define ONE "{\"list\": [[30, 0]]}"

static void refused(const char *sample, const char *incident, const char *extra, const char *want)
{
    char msg[1024];
    int rc = parse(sample, incident, extra, msg, sizeof msg, NULL);
    CHECK_MSG(rc == GN_EFORMAT && strcmp(msg, want) == 0, "rc %d\n   got '%s'\n  want '%s'", rc,
              msg, want);
}

static void accepted(const char *sample, const char *incident, const char *extra)
{
    char msg[1024];
    CHECK_MSG(parse(sample, incident, extra, msg, sizeof msg, NULL) == 0, "%s: %s", incident, msg);
}

/* start_at s is accepted by the plan exactly when the protocol accepts it, at the same time. */
static void same_as_proto(const char *s)
{
    char extra[128], msg[1024];
    snprintf(extra, sizeof extra, ", \"start_at\": \"%s\"", s);
    gn_plan p;
    int prc = parse(NAME, ONE, extra, msg, sizeof msg, &p);
    long long t = 0;
    int urc = gn_proto_parse_utc(s, &t, NULL);
    CHECK_MSG((prc == 0) == (urc == 0), "%s: plan %d, protocol %d (%s)", s, prc, urc, msg);
    if (prc == 0) {
        CHECK_MSG(p.start_at == (double)t, "%s: %.0f vs %lld", s, p.start_at, t);
        gn_plan_free(&p);
    } else {
        char want[256];
        snprintf(want, sizeof want, "p.json: $.start_at: \"%s\": ", s);
        CHECK_MSG(strncmp(msg, want, strlen(want)) == 0, "%s", msg);
    }
}

/* Run a shell command with stdout/stderr captured; exit status (-1: did not exit). */
static int run(const char *cmd, char *err, size_t n)
{
    char full[4096], ep[600];
    snprintf(ep, sizeof ep, "%s/err", tmp);
    snprintf(full, sizeof full, "%s >/dev/null 2>%s", cmd, ep);
    int st = system(full);
    err[0] = 0;
    FILE *f = fopen(ep, "r");
    if (f) {
        size_t got = fread(err, 1, n - 1, f);
        err[got] = 0;
        fclose(f);
    }
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

int main(void)
{
    if (!mkdtemp(tmp))
        return 1;
    char msg[1024];

    /* One date parser: the protocol's. */
    refused(NAME, ONE, ", \"start_at\": \"2025-02-31T23:00:60Z\"",
            "p.json: $.start_at: \"2025-02-31T23:00:60Z\": not a valid UTC date and time");
    static const char *const dates[] = {
        "2025-02-28T23:00:59Z", "2024-02-29T00:00:00Z", "2025-02-29T00:00:00Z",
        "2025-02-31T23:00:00Z", "2025-01-01T23:59:60Z", "2025-04-31T00:00:00Z",
        "2025-12-31T24:00:00Z", "2025-1-01T00:00:00Z",  "2025-01-01T00:00:00+00:00",
        "2025-01-01 00:00:00Z", "2025-01-01T00:00:00z", "1900-02-29T00:00:00Z",
        "2000-02-29T12:34:56Z", "+025-01-01T00:00:00Z", "2025-01-01T00:00:0 Z",
    };
    for (size_t k = 0; k < sizeof dates / sizeof dates[0]; k++)
        same_as_proto(dates[k]);
    gn_plan p;
    CHECK(parse(NAME, ONE, ", \"start_at\": \"2025-02-28T23:00:59Z\"", msg, sizeof msg, &p) == 0);
    if (!msg[0]) {
        CHECK(p.start_at == 1740783659.0);
        gn_plan_free(&p);
    }

    /* Control characters in names. */
    refused("{\"name\": \"a\\u001b[2Jb\"}", ONE, "",
            "p.json: $.sample.name: control character U+001B at byte 1 (not allowed in a name)");
    refused("{\"name\": \"s\", \"label\": \"x\\u0085y\"}", ONE, "",
            "p.json: $.sample.label: control character U+0085 at byte 1 (not allowed in a name)");
    refused(NAME, ONE, ", \"instrument\": \"sim.ini\\n\"",
            "p.json: $.instrument: control character U+000A at byte 7 (not allowed in a name)");
    refused("{\"name\": \"tab\\there\"}", ONE, "",
            "p.json: $.sample.name: control character U+0009 at byte 3 (not allowed in a name)");
    accepted("{\"name\": \"caf\\u00e9 \\u20ac\"}", ONE, ", \"comment\": \"free\\ntext\"");

    /* Repeated incident directions: both paths, the first repeat in plan order. */
    refused(NAME, "{\"list\": [[30, 0], [40, 0], [50, 0], [40, 360]]}", "",
            "p.json: $.incident.list[3]: duplicates $.incident.list[1] (the same incident "
            "direction)");
    refused(NAME, "{\"list\": [[30, 0], [30, -360], [30, 0]]}", "",
            "p.json: $.incident.list[1]: duplicates $.incident.list[0] (the same incident "
            "direction)");
    refused(NAME, "{\"list\": [[20, 330], [10, 0], [20, -30]]}", "",
            "p.json: $.incident.list[2]: duplicates $.incident.list[0] (the same incident "
            "direction)");
    refused(NAME, "{\"list\": [[30, 0], [30.0000001, 0]]}", "",
            "p.json: $.incident.list[1]: duplicates $.incident.list[0] (the same incident "
            "direction)");
    accepted(NAME, "{\"list\": [[30, 0], [30.00001, 0], [30, 0.001], [150, 0]]}", "");
    /* At normal incidence phi does not matter for an isotropic sample ... */
    refused(NAME, "{\"list\": [[0, 0], [45, 0], [0, 90]]}", "",
            "p.json: $.incident.list[2]: duplicates $.incident.list[0] (the same incident "
            "direction)");
    refused(NAME, "{\"list\": [[180, 10], [180, 200]]}", ", \"hemispheres\": [\"t\"]",
            "p.json: $.incident.list[1]: duplicates $.incident.list[0] (the same incident "
            "direction)");
    /* ... but it does for the others (the sample is turned in its plane). */
    accepted("{\"name\": \"s\", \"symmetry\": \"anisotropic\"}", "{\"list\": [[0, 0], [0, 90]]}",
             "");
    /* A grid whose phi range closes the circle repeats its first phi. */
    refused("{\"name\": \"s\", \"symmetry\": \"anisotropic\"}",
            "{\"grid\": {\"theta\": {\"from\": 10, \"to\": 20, \"step\": 10}, "
            "\"phi\": {\"from\": 0, \"to\": 360, \"step\": 90}}}",
            "",
            "p.json: $.incident.grid[0,4]: duplicates $.incident.grid[0,0] (the same incident "
            "direction)");
    accepted("{\"name\": \"s\", \"symmetry\": \"anisotropic\"}",
             "{\"grid\": {\"theta\": {\"from\": 0, \"to\": 80, \"step\": 10}, "
             "\"phi\": {\"from\": 0, \"to\": 330, \"step\": 30}}}",
             "");
    accepted(NAME, "{\"grid\": {\"theta\": {\"from\": 0, \"to\": 80, \"step\": 0.5}}}", "");

    /* Not a regular file: refused, never read or waited on. */
    char cmd[2048], err[2048], plan[300], fifo[300];
    snprintf(plan, sizeof plan, "%s/zero.json", tmp);
    FILE *f = fopen(plan, "w");
    if (f) {
        fputs("{\"sample\": {\"name\": \"z\"}, \"incident\": {\"list\": [[30, 0]]}, "
              "\"instrument\": \"/dev/zero\"}\n",
              f);
        fclose(f);
    }
    snprintf(cmd, sizeof cmd, "timeout 20 %s/cli/gonio plan check %s", GN_BINARY_DIR, plan);
    int rc = run(cmd, err, sizeof err);
    char want[1200];
    snprintf(want, sizeof want,
             "gonio plan: %s: $.instrument: /dev/zero: not a regular file (a character device)\n",
             plan);
    CHECK_MSG(rc == 1 && strcmp(err, want) == 0, "exit %d: '%s'", rc, err);
    snprintf(fifo, sizeof fifo, "%s/fifo.ini", tmp);
    CHECK(mkfifo(fifo, 0600) == 0);
    snprintf(cmd, sizeof cmd, "timeout 20 %s/cli/gonio plan check %s --instrument %s",
             GN_BINARY_DIR, plan, fifo);
    rc = run(cmd, err, sizeof err);
    snprintf(want, sizeof want, "gonio plan: %s: not a regular file (a FIFO)\n", fifo);
    CHECK_MSG(rc == 1 && strcmp(err, want) == 0, "exit %d: '%s'", rc, err);
    snprintf(cmd, sizeof cmd, "timeout 20 %s/cli/gonio plan check /dev/zero", GN_BINARY_DIR);
    rc = run(cmd, err, sizeof err);
    CHECK_MSG(rc == 1 && strcmp(err, "gonio plan: plan /dev/zero: not a regular file (a character "
                                     "device)\n") == 0,
              "exit %d: '%s'", rc, err);
    snprintf(cmd, sizeof cmd, "timeout 20 %s/cli/gonio plan check %s", GN_BINARY_DIR, tmp);
    rc = run(cmd, err, sizeof err);
    CHECK_MSG(rc == 1 && strstr(err, "not a regular file (a directory)") != NULL, "exit %d: '%s'",
              rc, err);

    snprintf(cmd, sizeof cmd, "rm -rf %s", tmp);
    if (system(cmd) != 0)
        fprintf(stderr, "could not remove %s\n", tmp);
    return check_done("test_plan_input");
}
