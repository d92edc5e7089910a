/* test_plan_errors.c — every key of a plan refused with its exact message, naming the
 * JSON path and (for numbers) the range and the value found; the accepted forms checked
 * against counts worked out by hand (grid expansion per symmetry, defaults); gn_plan_load
 * on a missing and an over-large file; and every goniod.ini error as "path:line: what". */
#include "check.h"
#include "daemon_int.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static char tmp[] = "/tmp/gn-test-planerr-XXXXXX";

#define S "\"sample\": {\"name\": \"s\"}"
#define I "\"incident\": {\"list\": [[30, 0]]}"

/* Parse text; the message (or "") in msg. */
static int parse(const char *text, char *msg, size_t n, gn_plan *out)
{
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

/* text is refused with exactly "p.json: " want. */
static void refused(const char *text, const char *want)
{
    char msg[1024], full[1024];
    snprintf(full, sizeof full, "p.json: %s", want);
    int rc = parse(text, msg, sizeof msg, NULL);
    CHECK_MSG(rc == GN_EFORMAT && strcmp(msg, full) == 0, "rc %d\n   text %s\n   got '%s'\n  want '%s'",
              rc, text, msg, full);
}

/* A plan with the sample and one incident direction plus `extra` at the root. */
static void refused_extra(const char *extra, const char *want)
{
    char text[2048];
    snprintf(text, sizeof text, "{" S ", " I ", %s}", extra);
    refused(text, want);
}

/* A plan with the sample and `incident` as the incident object. */
static void refused_incident(const char *incident, const char *want)
{
    char text[2048];
    snprintf(text, sizeof text, "{" S ", \"incident\": %s}", incident);
    refused(text, want);
}

static int accept_plan(const char *text, gn_plan *p)
{
    char msg[1024];
    int rc = parse(text, msg, sizeof msg, p);
    CHECK_MSG(rc == 0, "%s: %s", text, msg);
    return rc;
}

static void plan_refusals(void)
{
    char msg[1024];
    /* Not an object; JSON syntax with line and column; duplicate keys. */
    refused("[1, 2]", "$: expected a JSON object");
    CHECK(parse("{\n  \"sample\": {\"name\": \"s\"},\n  oops}", msg, sizeof msg, NULL) == GN_EFORMAT);
    CHECK_MSG(strncmp(msg, "p.json:3:", 9) == 0, "%s", msg);
    CHECK(parse("{" S ", " S "}", msg, sizeof msg, NULL) == GN_EFORMAT);
    CHECK_MSG(strncmp(msg, "p.json:1:", 9) == 0 && strstr(msg, "duplicate"), "%s", msg);

    /* root and sample */
    refused("{" S ", " I ", \"colour\": 1}", "$.colour: unknown key");
    refused("{" I "}", "$.sample: required object missing");
    refused("{\"sample\": 3, " I "}", "$.sample: expected an object");
    refused("{\"sample\": {\"name\": \"s\", \"id\": 1}, " I "}", "$.sample.id: unknown key");
    refused("{\"sample\": {}, " I "}", "$.sample.name: required string missing");
    refused("{\"sample\": {\"name\": 7}, " I "}", "$.sample.name: expected a string");
    refused("{\"sample\": {\"name\": \"\"}, " I "}", "$.sample.name: must not be empty");
    refused("{\"sample\": {\"name\": \"s\", \"label\": 5}, " I "}",
            "$.sample.label: expected a string");
    refused("{\"sample\": {\"name\": \"s\", \"symmetry\": \"round\"}, " I "}",
            "$.sample.symmetry: expected one of isotropic, bilateral, quadrilateral, anisotropic");
    refused("{\"sample\": {\"name\": \"s\", \"symmetry\": 1}, " I "}",
            "$.sample.symmetry: expected a string");
    refused("{\"sample\": {\"name\": \"a\\u0085b\"}, " I "}",
            "$.sample.name: control character U+0085 at byte 1 (not allowed in a name)");
    char text[2048], longname[200];
    memset(longname, 'n', 128); /* sample_name holds 127 bytes */
    longname[128] = 0;
    snprintf(text, sizeof text, "{\"sample\": {\"name\": \"%s\"}, " I "}", longname);
    refused(text, "$.sample.name: string too long");
    longname[127] = 0; /* 127 fits */
    snprintf(text, sizeof text, "{\"sample\": {\"name\": \"%s\"}, " I "}", longname);
    gn_plan p;
    if (!accept_plan(text, &p)) {
        CHECK(strlen(p.sample_name) == 127);
        gn_plan_free(&p);
    }
    memset(longname, 'l', 64); /* sample_label holds 63 */
    longname[64] = 0;
    snprintf(text, sizeof text, "{\"sample\": {\"name\": \"s\", \"label\": \"%s\"}, " I "}",
             longname);
    refused(text, "$.sample.label: string too long");
    refused_extra("\"instrument\": 5", "$.instrument: expected a string");
    refused_extra("\"instrument\": \"a\\tb\"",
                  "$.instrument: control character U+0009 at byte 1 (not allowed in a name)");

    /* incident */
    refused("{" S "}", "$.incident: required object missing");
    refused_incident("[]", "$.incident: expected an object");
    refused_incident("{}", "$.incident: expected exactly one of \"list\" or \"grid\"");
    refused_incident("{\"list\": [[30, 0]], \"grid\": {}}",
                     "$.incident: expected exactly one of \"list\" or \"grid\"");
    refused_incident("{\"lst\": []}", "$.incident.lst: unknown key");
    refused_incident("{\"list\": []}", "$.incident.list: expected a non-empty array of [theta, phi]");
    refused_incident("{\"list\": {\"a\": 1}}",
                     "$.incident.list: expected a non-empty array of [theta, phi]");
    refused_incident("{\"list\": [[30, 0], [30]]}",
                     "$.incident.list[1]: expected [theta_i, phi_i] in degrees");
    refused_incident("{\"list\": [[30, \"0\"]]}",
                     "$.incident.list[0]: expected [theta_i, phi_i] in degrees");
    refused_incident("{\"list\": [[\"30\", 0]]}",
                     "$.incident.list[0]: expected [theta_i, phi_i] in degrees");
    refused_incident("{\"list\": [30, 0]}",
                     "$.incident.list[0]: expected [theta_i, phi_i] in degrees");
    refused_incident("{\"list\": 5}", "$.incident.list: expected a non-empty array of [theta, phi]");
    refused_incident("{\"list\": [[30, null]]}",
                     "$.incident.list[0]: expected [theta_i, phi_i] in degrees");
    refused_incident("{\"list\": [[30, 0, 0]]}",
                     "$.incident.list[0]: expected [theta_i, phi_i] in degrees");
    refused_incident("{\"list\": [[30, 0], [-0.5, 0]]}",
                     "$.incident.list[1]: theta_i must be within 0-180");
    refused_incident("{\"list\": [[180.5, 0]]}", "$.incident.list[0]: theta_i must be within 0-180");
    refused_incident("{\"grid\": {\"rho\": 1}}", "$.incident.grid.rho: unknown key");
    refused_incident("{\"grid\": 1}", "$.incident.grid: expected an object");
    refused_incident("{\"grid\": {}}", "$.incident.grid.theta: required range missing");
    refused_incident("{\"grid\": {\"phi\": {\"from\": 0}}}",
                     "$.incident.grid.theta: required range missing");
    refused_incident("{\"grid\": {\"theta\": 5}}", "$.incident.grid.theta: expected an object");
    refused_incident("{\"grid\": {\"theta\": {\"from\": 0, \"by\": 1}}}",
                     "$.incident.grid.theta.by: unknown key");
    refused_incident("{\"grid\": {\"theta\": {}}}",
                     "$.incident.grid.theta.from: required number missing");
    refused_incident("{\"grid\": {\"theta\": {\"from\": \"0\"}}}",
                     "$.incident.grid.theta.from: expected a number");
    refused_incident("{\"grid\": {\"theta\": {\"from\": 200}}}",
                     "$.incident.grid.theta.from: expected a number in [0, 180], found 200");
    refused_incident("{\"grid\": {\"theta\": {\"from\": 0, \"to\": 181, \"step\": 1}}}",
                     "$.incident.grid.theta.to: expected a number in [0, 180], found 181");
    refused_incident("{\"grid\": {\"theta\": {\"from\": 10, \"to\": 20}}}",
                     "$.incident.grid.theta.step: required number missing");
    refused_incident("{\"grid\": {\"theta\": {\"from\": 10, \"to\": 20, \"step\": 0}}}",
                     "$.incident.grid.theta.step: expected a number in [0.001, 360], found 0");
    refused_incident("{\"grid\": {\"theta\": {\"from\": 20, \"to\": 10, \"step\": 5}}}",
                     "$.incident.grid.theta: expected \"to\" >= \"from\"");
    refused_incident("{\"grid\": {\"theta\": {\"from\": 30}, \"phi\": {\"from\": -400}}}",
                     "$.incident.grid.phi.from: expected a number in [-360, 720], found -400");
    /* 0, 0.5, ..., 359: 719 values, more than the 512 a range may hold */
    refused_incident("{\"grid\": {\"theta\": {\"from\": 30}, \"phi\": {\"from\": 0, \"to\": 359, "
                     "\"step\": 0.5}}}",
                     "$.incident.grid.phi: too many values (at most 512)");

    /* hemispheres */
    refused_extra("\"hemispheres\": \"r\"", "$.hemispheres: expected [\"r\"], [\"t\"] or [\"r\", \"t\"]");
    refused_extra("\"hemispheres\": []", "$.hemispheres: expected [\"r\"], [\"t\"] or [\"r\", \"t\"]");
    refused_extra("\"hemispheres\": [\"r\", \"t\", \"r\"]",
                  "$.hemispheres: expected [\"r\"], [\"t\"] or [\"r\", \"t\"]");
    refused_extra("\"hemispheres\": [\"x\"]", "$.hemispheres[0]: expected \"r\" or \"t\"");
    refused_extra("\"hemispheres\": [\"r\", 1]", "$.hemispheres[1]: expected \"r\" or \"t\"");
    refused_extra("\"hemispheres\": [\"t\", \"t\"]", "$.hemispheres[1]: hemisphere listed twice");

    /* scan */
    refused_extra("\"scan\": []", "$.scan: expected an object");
    refused_extra("\"scan\": {\"speed\": 1}", "$.scan.speed: unknown key");
    refused_extra("\"scan\": {\"track_step\": 0.01}",
                  "$.scan.track_step: expected a number in [0.05, 45], found 0.01");
    refused_extra("\"scan\": {\"theta_first\": 91}",
                  "$.scan.theta_first: expected a number in [0, 90], found 91");
    refused_extra("\"scan\": {\"along_step\": 50}",
                  "$.scan.along_step: expected a number in [0.01, 45], found 50");
    refused_extra("\"scan\": {\"peak\": \"yes\"}", "$.scan.peak: expected true or false");
    refused_extra("\"scan\": {\"peak_radius\": 0}",
                  "$.scan.peak_radius: expected a number in [0.1, 45], found 0");
    refused_extra("\"scan\": {\"peak_step\": 11}",
                  "$.scan.peak_step: expected a number in [0.01, 10], found 11");

    /* detector */
    refused_extra("\"detector\": {\"range\": 1}", "$.detector.range: unknown key");
    refused_extra("\"detector\": {\"gain\": \"max\"}",
                  "$.detector.gain: expected \"auto\" or a gain range index 0-7");
    refused_extra("\"detector\": {\"gain\": 8}",
                  "$.detector.gain: expected \"auto\" or a gain range index 0-7");
    refused_extra("\"detector\": {\"gain\": -1}",
                  "$.detector.gain: expected \"auto\" or a gain range index 0-7");
    refused_extra("\"detector\": {\"gain\": null}",
                  "$.detector.gain: expected \"auto\" or a gain range index 0-7");
    refused_extra("\"detector\": {\"gain\": 1.5}",
                  "$.detector.gain: expected \"auto\" or a gain range index 0-7");
    refused_extra("\"detector\": {\"integration_s\": 20}",
                  "$.detector.integration_s: expected a number in [1e-05, 10], found 20");
    refused_extra("\"detector\": {\"rate_hz\": 0}",
                  "$.detector.rate_hz: expected a number in [1, 100000], found 0");

    /* dark */
    refused_extra("\"dark\": 1", "$.dark: expected an object");
    refused_extra("\"dark\": {\"when\": 1}", "$.dark.when: unknown key");
    refused_extra("\"dark\": {\"every_s\": -1}",
                  "$.dark.every_s: expected a number in [0, 604800], found -1");
    refused_extra("\"dark\": {\"every_steps\": 1.5}", "$.dark.every_steps: expected an integer");
    refused_extra("\"dark\": {\"every_steps\": 1000001}",
                  "$.dark.every_steps: expected an integer in [0, 1000000], found 1000001");
    refused_extra("\"dark\": {\"reads\": 0}",
                  "$.dark.reads: expected an integer in [1, 100000], found 0");

    /* reference */
    refused_extra("\"reference\": {\"reads\": 1}", "$.reference.reads: unknown key");
    refused_extra("\"reference\": {\"every_s\": \"1\"}", "$.reference.every_s: expected a number");
    refused_extra("\"reference\": {\"every_steps\": -1}",
                  "$.reference.every_steps: expected an integer in [0, 1000000], found -1");
    refused_extra("\"reference\": {\"scan_radius\": 0.1}",
                  "$.reference.scan_radius: expected a number in [0.5, 20], found 0.1");
    refused_extra("\"reference\": {\"scan_step\": 3}",
                  "$.reference.scan_step: expected a number in [0.01, 2], found 3");
    refused_extra("\"reference\": {\"dwell_s\": 2}",
                  "$.reference.dwell_s: expected a number in [0.001, 1], found 2");
    refused_extra("\"reference\": {\"scan_radius\": 3, \"scan_step\": 2}",
                  "$.reference.scan_step: at most half of scan_radius (at least 5 rows across "
                  "the beam)");

    /* lamp, start_at, limits, on_fault, comment */
    refused_extra("\"lamp\": {\"on\": true}", "$.lamp.on: unknown key");
    refused_extra("\"lamp\": {\"warmup_s\": 100000}",
                  "$.lamp.warmup_s: expected a number in [0, 86400], found 100000");
    refused_extra("\"start_at\": 5", "$.start_at: expected a string");
    CHECK(parse("{" S ", " I ", \"start_at\": \"tomorrow\"}", msg, sizeof msg, NULL) == GN_EFORMAT);
    CHECK_MSG(strncmp(msg, "p.json: $.start_at: ", 20) == 0 && strlen(msg) > 20, "%s", msg);
    refused_extra("\"limits\": {\"max_days\": 1}", "$.limits.max_days: unknown key");
    refused_extra("\"limits\": {\"max_hours\": 1000}",
                  "$.limits.max_hours: expected a number in [0, 720], found 1000");
    refused_extra("\"limits\": {\"lamp_band\": 2}",
                  "$.limits.lamp_band: expected a number in [0.0001, 1], found 2");
    refused_extra("\"limits\": {\"monitor_drift\": 0}",
                  "$.limits.monitor_drift: expected a number in [0.0001, 1], found 0");
    refused_extra("\"on_fault\": {\"fire\": \"fail\"}", "$.on_fault.fire: unknown key");
    refused_extra("\"on_fault\": {\"lamp\": \"panic\"}",
                  "$.on_fault.lamp: expected one of suspend, fail, flag, skip");
    refused_extra("\"on_fault\": {\"device\": true}", "$.on_fault.device: expected a string");
    refused_extra("\"comment\": 5", "$.comment: expected a string");
}

/* Accepted forms, with what they expand to counted by hand. */
static void plan_accepted(void)
{
    gn_plan p;
    /* Grid θ 0, 30, 60 and no φ range: the default φ per symmetry is 0 (isotropic), 0-150
     * by 30 (bilateral: 6), 0-60 (quadrilateral: 3), 0-330 (anisotropic: 12); every θ
     * keeps all of them except θ = 0 of an isotropic sample. */
    static const struct {
        const char *sym;
        size_t n;
    } grid[] = {{"isotropic", 3}, {"bilateral", 18}, {"quadrilateral", 9}, {"anisotropic", 36}};
    for (size_t k = 0; k < sizeof grid / sizeof grid[0]; k++) {
        char text[512];
        snprintf(text, sizeof text,
                 "{\"sample\": {\"name\": \"g\", \"symmetry\": \"%s\"}, \"incident\": {\"grid\": "
                 "{\"theta\": {\"from\": 0, \"to\": 60, \"step\": 30}}}}",
                 grid[k].sym);
        if (accept_plan(text, &p))
            continue;
        CHECK_MSG(p.nincident == grid[k].n, "%s: %zu directions, expected %zu", grid[k].sym,
                  p.nincident, grid[k].n);
        CHECK((int)p.symmetry == (int)k);
        gn_plan_free(&p);
    }
    /* Isotropic with φ 0, 45, 90: θ 0 once, θ 30 and 60 three times: 7; paths by index. */
    if (!accept_plan("{" S ", \"incident\": {\"grid\": {\"theta\": {\"from\": 0, \"to\": 60, "
                     "\"step\": 30}, \"phi\": {\"from\": 0, \"to\": 90, \"step\": 45}}}}",
                     &p)) {
        CHECK(p.nincident == 7);
        CHECK(p.incident[0][0] == 0 && p.incident[0][1] == 0);
        CHECK(p.incident[6][0] == 60 && p.incident[6][1] == 90);
        CHECK_MSG(strcmp(p.incident_path[6], "$.incident.grid[2,2]") == 0, "%s",
                  p.incident_path[6]);
        gn_plan_free(&p);
    }
    /* A single-value range needs no step: from 40 → [40]. */
    if (!accept_plan("{" S ", \"incident\": {\"grid\": {\"theta\": {\"from\": 40}}}}", &p)) {
        CHECK(p.nincident == 1 && p.incident[0][0] == 40 && p.incident[0][1] == 0);
        gn_plan_free(&p);
    }
    /* The defaults a plan leaves out. */
    if (!accept_plan("{" S ", " I "}", &p)) {
        CHECK(p.nhemis == 1 && p.hemis[0] == 'r');
        CHECK(p.detector.gain == -1 && p.detector.integ == 1e-3 && p.detector.rate_hz == 1000);
        CHECK(p.dark.every_s == 3600 && p.dark.every_steps == 0 && p.dark.reads == 200);
        CHECK(p.reference.every_s == 1800 && p.beam.radius == 4.5 && p.beam.step == 0.25 &&
              p.beam.dwell == 0.01);
        CHECK(p.warmup_s == 900 && isnan(p.start_at) && p.max_hours == 0);
        CHECK(p.lamp_band == 0.05 && p.monitor_drift == 0.02);
        CHECK(p.on_fault[GN_FC_LAMP] == GN_ACT_SUSPEND && p.on_fault[GN_FC_DRIFT] == GN_ACT_SUSPEND &&
              p.on_fault[GN_FC_SATURATION] == GN_ACT_FLAG && p.on_fault[GN_FC_DEVICE] == GN_ACT_SUSPEND);
        CHECK(p.sample_label[0] == 0 && p.instrument[0] == 0);
        gn_plan_free(&p);
    }
    /* Everything given. */
    if (!accept_plan("{\"sample\": {\"name\": \"full\", \"label\": \"L1\", \"symmetry\": "
                     "\"anisotropic\"}, \"instrument\": \"/x/instr.ini\", " I ", "
                     "\"hemispheres\": [\"t\", \"r\"], \"scan\": {\"track_step\": 5, "
                     "\"theta_first\": 1, \"along_step\": 0.5, \"peak\": false, "
                     "\"peak_radius\": 2, \"peak_step\": 0.2}, \"detector\": {\"gain\": 3, "
                     "\"integration_s\": 0.002, \"rate_hz\": 500}, \"dark\": {\"every_s\": 60, "
                     "\"every_steps\": 7, \"reads\": 9}, \"reference\": {\"every_s\": 120, "
                     "\"every_steps\": 11, \"scan_radius\": 2, \"scan_step\": 1, \"dwell_s\": "
                     "0.5}, \"lamp\": {\"warmup_s\": 0}, \"start_at\": \"2030-01-02T03:04:05Z\", "
                     "\"limits\": {\"max_hours\": 2, \"lamp_band\": 0.1, \"monitor_drift\": 0.5}, "
                     "\"on_fault\": {\"lamp\": \"fail\", \"drift\": \"flag\", \"saturation\": "
                     "\"skip\", \"device\": \"fail\"}, \"comment\": \"c\"}",
                     &p)) {
        CHECK(strcmp(p.sample_label, "L1") == 0 && strcmp(p.instrument, "/x/instr.ini") == 0);
        CHECK(p.nhemis == 2 && p.hemis[0] == 't' && p.hemis[1] == 'r');
        CHECK(p.scan.track_step == 5 && p.scan.theta_first == 1 && p.scan.along_step == 0.5 &&
              p.scan.peak == 0 && p.scan.peak_radius == 2 && p.scan.peak_step == 0.2);
        CHECK(p.detector.gain == 3 && p.detector.integ == 0.002 && p.scan.rate_hz == 500);
        CHECK(p.dark.every_s == 60 && p.dark.every_steps == 7 && p.dark.reads == 9);
        CHECK(p.reference.every_s == 120 && p.reference.every_steps == 11 &&
              p.beam.radius == 2 && p.beam.step == 1 && p.beam.dwell == 0.5);
        CHECK(p.warmup_s == 0 && p.max_hours == 2 && p.lamp_band == 0.1 && p.monitor_drift == 0.5);
        /* 2030-01-02T03:04:05Z: 60 years from 1970 hold 15 leap days (1972-2028), so
         * (60*365 + 15 + 1) days + 3:04:05. */
        CHECK(p.start_at == (60.0 * 365 + 15 + 1) * 86400 + 3 * 3600 + 4 * 60 + 5);
        CHECK(p.on_fault[GN_FC_LAMP] == GN_ACT_FAIL && p.on_fault[GN_FC_DRIFT] == GN_ACT_FLAG &&
              p.on_fault[GN_FC_SATURATION] == GN_ACT_SKIP && p.on_fault[GN_FC_DEVICE] == GN_ACT_FAIL);
        gn_plan_free(&p);
    }
    /* Fractional directions, peak on. */
    if (!accept_plan("{" S ", \"incident\": {\"list\": [[30.5, 12.25], [45, 90.5]]}, "
                     "\"scan\": {\"peak\": true}}",
                     &p)) {
        CHECK(p.nincident == 2 && p.incident[0][0] == 30.5 && p.incident[0][1] == 12.25 &&
              p.incident[1][0] == 45 && p.incident[1][1] == 90.5);
        CHECK(p.scan.peak == 1);
        gn_plan_free(&p);
    }
    if (!accept_plan("{" S ", " I ", \"detector\": {\"gain\": \"auto\"}}", &p)) {
        CHECK(p.detector.gain == -1);
        gn_plan_free(&p);
    }
}

static void write_file(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    CHECK(f != NULL);
    if (f) {
        fputs(text, f);
        fclose(f);
    }
}

static void plan_load(void)
{
    char path[256], msg[1024];
    gn_err e;
    gn_err_clear(&e);
    gn_plan p;
    snprintf(path, sizeof path, "%s/missing.json", tmp);
    CHECK(gn_plan_load(&p, path, &e) < 0);
    CHECK_MSG(strncmp(e.msg, "plan ", 5) == 0 && strstr(e.msg, path), "%s", e.msg);
    gn_err_clear(&e);
    /* A file over 16 MiB is refused before it is parsed. */
    snprintf(path, sizeof path, "%s/big.json", tmp);
    FILE *f = fopen(path, "w");
    CHECK(f && ftruncate(fileno(f), 17 << 20) == 0);
    if (f)
        fclose(f);
    CHECK(gn_plan_load(&p, path, &e) == GN_EFORMAT);
    snprintf(msg, sizeof msg, "%s: plan larger than 16 MiB", path);
    CHECK_MSG(strcmp(e.msg, msg) == 0, "%s", e.msg);
    gn_err_clear(&e);
    unlink(path);
    /* A good file parses, with the path as its name in messages. */
    snprintf(path, sizeof path, "%s/ok.json", tmp);
    write_file(path, "{" S ", " I "}");
    CHECK(gn_plan_load(&p, path, &e) == 0);
    if (!e.code) {
        CHECK(p.nincident == 1 && strcmp(p.sample_name, "s") == 0);
        gn_plan_free(&p);
    }
    write_file(path, "{" S ", " I ", \"x\": 1}");
    CHECK(gn_plan_load(&p, path, &e) == GN_EFORMAT);
    snprintf(msg, sizeof msg, "%s: $.x: unknown key", path);
    CHECK_MSG(strcmp(e.msg, msg) == 0, "%s", e.msg);
}

/* goniod.ini: text is refused with "PATH:line: want". */
static void ini_refused(const char *text, int line, const char *want)
{
    char path[256], full[1024];
    snprintf(path, sizeof path, "%s/goniod.ini", tmp);
    write_file(path, text);
    gn_goniod_cfg c;
    gn_goniod_cfg_default(&c);
    gn_err e;
    gn_err_clear(&e);
    int rc = gn_goniod_cfg_load(&c, path, &e);
    snprintf(full, sizeof full, "%s:%d: %s", path, line, want);
    CHECK_MSG(rc == GN_EFORMAT && strcmp(e.msg, full) == 0, "rc %d\n   got '%s'\n  want '%s'", rc,
              e.msg, full);
}

static void ini(void)
{
    ini_refused("[goniod]\nsocket = /tmp/s\nsokcet = /tmp/s\n", 3, "unknown key 'sokcet' in [goniod]");
    ini_refused("[goniod]\nsocket =\n", 2, "socket = '': empty or too long");
    ini_refused("[goniod]\ntcp_port = 80.5\n", 2, "tcp_port = '80.5': expected an integer");
    ini_refused("[goniod]\ntcp_port = 0x50\n", 2, "tcp_port = '0x50': expected a number in range");
    ini_refused("[goniod]\ntcp_port = 65536\n", 2, "tcp_port = '65536': expected a number in range");
    ini_refused("[goniod]\ntcp_port = 80 \n; c\ntcp_port = eighty\n", 4,
                "tcp_port = 'eighty': expected a number in range");
    ini_refused("[goniod]\nclock = fast\n", 2, "clock = 'fast': expected wall or virtual");
    ini_refused("[goniod]\nspeed = -1\n", 2, "speed = '-1': expected a number in range");
    ini_refused("[goniod]\nspeed = nan\n", 2, "speed = 'nan': expected a number in range");
    ini_refused("[goniod]\ncommit_interval = 10\n", 2,
                "commit_interval = '10': expected a number in range");
    ini_refused("[goniod]\nsuspend_retry_s = 1s\n", 2,
                "suspend_retry_s = '1s': expected a number in range");
    ini_refused("[goniod]\nmax_retries = 2000\n", 2, "max_retries = '2000': expected a number in range");
    ini_refused("[goniod]\nmax_retries = 2.5\n", 2, "max_retries = '2.5': expected an integer");
    ini_refused("[instrument]\nbackend = modbus\n", 2, "unknown key 'backend' in [instrument]");
    ini_refused("[instrument]\nrecord = yes\n", 2, "record = 'yes': expected 0 or 1");
    ini_refused("[instrument]\nconfig =\n", 2, "config = '': empty or too long");
    ini_refused("[instrument]\nrecord = 1\nport = 3\n", 3, "unknown key 'port' in [instrument]");
    ini_refused("[device.laser]\ndriver = sim-source\n", 2, "unknown device [device.laser]");
    /* Driver options are the driver's to check when it opens; the file only refuses an
     * option given twice or an empty driver. */
    ini_refused("[device.source]\nport = tcp:h:1\nport = tcp:h:2\n", 3,
                "key 'port' given twice in [device.source]");
    ini_refused("[device.source]\ndriver =\n", 2, "driver = '': empty or too long");
    ini_refused("[goniod]\nclock = wall\n[daemon]\nx = 1\n", 4, "unknown section [daemon]");
    ini_refused("[goniod\n", 1, "syntax error");

    /* Everything set, and read back. */
    char path[256];
    snprintf(path, sizeof path, "%s/goniod.ini", tmp);
    write_file(path, "; goniod\n[goniod]\nsocket = /tmp/g.sock\ndatabase = /tmp/g.db\n"
                     "tcp_port = 7001\nclock = virtual\nspeed = 250\ncommit_interval = 0.25\n"
                     "suspend_retry_s = 5\nmax_retries = 9\n[instrument]\nrecord = 1\n"
                     "config = /tmp/sim.ini\n[device.sample_theta]\ndriver = sim-axis\n"
                     "[device.monitor]\ndriver = sim-monitor\n[device.shutter]\n"
                     "driver = serial\nport = tcp:127.0.0.1:15026\nprotocol = shutter\n");
    gn_goniod_cfg c;
    gn_goniod_cfg_default(&c);
    CHECK(c.commit_interval == 0.5 && c.suspend_retry_s == 30 && c.max_retries == 3);
    gn_err e;
    gn_err_clear(&e);
    CHECK_MSG(gn_goniod_cfg_load(&c, path, &e) == 0, "%s", e.msg);
    CHECK(strcmp(c.socket, "/tmp/g.sock") == 0 && strcmp(c.db, "/tmp/g.db") == 0);
    CHECK(c.tcp_port == 7001 && c.clock_virtual == 1 && c.speed == 250);
    CHECK(c.commit_interval == 0.25 && c.suspend_retry_s == 5 && c.max_retries == 9);
    CHECK(strcmp(c.sim_config, "/tmp/sim.ini") == 0 && c.record == 1);
    /* The device list: configured drivers and options, the sim driver elsewhere, each
     * naming its file and section for the driver's own messages. */
    gn_dev_config dv[GN_INSTR_NDEVICES];
    gn_goniod_cfg_devices(&c, dv);
    CHECK(strcmp(dv[0].name, "sample_theta") == 0 && strcmp(dv[0].driver, "sim-axis") == 0);
    CHECK(strcmp(dv[1].name, "sample_phi") == 0 && strcmp(dv[1].driver, "sim-axis") == 0);
    CHECK(strcmp(dv[5].name, "shutter") == 0 && strcmp(dv[5].driver, "serial") == 0);
    CHECK(dv[5].nopts == 2 && strcmp(gn_dev_opt_get(&dv[5], "protocol"), "shutter") == 0);
    CHECK(strcmp(gn_dev_opt_get(&dv[5], "port"), "tcp:127.0.0.1:15026") == 0);
    CHECK_MSG(strstr(dv[5].where, path) && strstr(dv[5].where, "[device.shutter]"), "%s",
              dv[5].where);
    CHECK(strcmp(dv[7].driver, "sim-monitor") == 0 && dv[7].nopts == 0);
    write_file(path, "[goniod]\nclock = wall\n");
    CHECK(gn_goniod_cfg_load(&c, path, &e) == 0 && c.clock_virtual == 0);
    /* A missing file and a directory are refused, naming the path. */
    snprintf(path, sizeof path, "%s/none.ini", tmp);
    CHECK(gn_goniod_cfg_load(&c, path, &e) < 0);
    CHECK_MSG(strstr(e.msg, path) != NULL, "%s", e.msg);
    gn_err_clear(&e);
    CHECK(gn_goniod_cfg_load(&c, tmp, &e) < 0);
    CHECK_MSG(strstr(e.msg, tmp) != NULL, "%s", e.msg);
}

int main(void)
{
    if (!mkdtemp(tmp))
        return 1;
    plan_refusals();
    plan_accepted();
    plan_load();
    ini();
    char cmd[128];
    snprintf(cmd, sizeof cmd, "rm -rf %s", tmp);
    CHECK(system(cmd) == 0);
    return check_done("test_plan_errors");
}
