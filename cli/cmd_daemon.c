/* cmd_daemon.c — gonio's daemon-client subcommands: `submit`, `status [--watch]`,
 * `pause`, `resume`, `abort` and `runs` without --db. Each connects to goniod's control
 * socket (--socket, else gn_default_socket), sends one request (proto's gn_client) and
 * prints the reply for people, or with --json for scripts. A refusal from the daemon is a
 * failure: exit 1 with its message on one line of stderr. */
#include "cli.h"
#include "proto.h"

#include <errno.h>
#include <jansson.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#define CONNECT_TIMEOUT_S 5.0
#define REQUEST_TIMEOUT_S 10.0
#define SUBMIT_TIMEOUT_S 120.0 /* the daemon compiles the plan before it answers */
#define WATCH_TICK_S 0.2       /* how often --watch looks for Ctrl-C */
#define BAR_WIDTH 30
#define QUIET_PROGRESS_S 60.0  /* not a terminal: a progress line at least this often */
#define SYSTEM_SOCKET "/run/gonio/goniod.sock" /* root's default; the systemd unit's */

#define SOCKET_HELP                                                                        \
    "  --socket S   goniod's control socket. Default: $GONIO_SOCKET, else for root\n"    \
    "               /run/gonio/goniod.sock, else $XDG_RUNTIME_DIR/gonio/goniod.sock (or\n" \
    "               /tmp/gonio-$UID/goniod.sock), or /run/gonio/goniod.sock if that one\n" \
    "               does not exist.\n"

static const char submit_usage[] =
    "usage: gonio submit PLAN [--start-at YYYY-MM-DDTHH:MM:SSZ] [--socket S] [--json]\n"
    "  Send the measurement plan PLAN (JSON) to goniod, which compiles it and queues the\n"
    "  run; prints the new run's id. --start-at waits until that UTC time to start.\n" SOCKET_HELP;

static const char status_usage[] =
    "usage: gonio status [--watch] [--json] [--socket S]\n"
    "  Show goniod's state: run, progress, ETA (from measured progress), current step,\n"
    "  samples and the last event. --watch keeps showing progress and state changes\n"
    "  until the run ends (exit 0 when done, 1 when it failed or was aborted) or Ctrl-C.\n"
    "  --json prints the STATUS object (and with --watch every event) as JSON lines.\n" SOCKET_HELP;

static const char pause_usage[] =
    "usage: gonio pause [--immediate] [--json] [--socket S]\n"
    "  Pause the run. By default the current step finishes first; --immediate interrupts\n"
    "  it (that step is measured again on resume).\n" SOCKET_HELP;

static const char resume_usage[] =
    "usage: gonio resume [--json] [--socket S]\n"
    "  Resume a paused run (also one paused after a crash): goniod re-homes, re-references\n"
    "  and takes a dark before it continues.\n" SOCKET_HELP;

static const char abort_usage[] =
    "usage: gonio abort [--json] [--socket S]\n"
    "  Stop the run for good: the instrument goes to its safe state.\n" SOCKET_HELP;

static const char runs_usage[] =
    "usage: gonio runs [--json] [--socket S]      (or: gonio runs --db DB [--json])\n"
    "  List the runs of the session goniod is running: id, state, origin, streams,\n"
    "  samples, creation time (UTC) and sample name. With --db, read a session database\n"
    "  directly instead.\n" SOCKET_HELP;


/* Print "gonio CMD: message" as one line (the daemon's text may hold newlines). */
static int fail_line(const char *cmd, gn_err *e)
{
    for (char *p = e->msg; *p; p++)
        if (*p == '\n' || *p == '\r')
            *p = ' ';
    return cli_fail(cmd, e);
}

/* The socket to use without --socket: gn_default_socket, except that a user whose own
 * socket does not exist (and who did not set $GONIO_SOCKET) talks to the system daemon's
 * socket (the systemd unit's) when that one exists. NULL when the path is too long. */
static const char *client_socket(char *buf, size_t n)
{
    const char *p = gn_default_socket(buf, n);
    const char *env = getenv("GONIO_SOCKET");
    struct stat st;
    if (p && !(env && *env) && stat(p, &st) != 0 && stat(SYSTEM_SOCKET, &st) == 0)
        return SYSTEM_SOCKET;
    return p;
}

/* Connect to the daemon at sock (NULL: the default). CLI_OK, or CLI_FAIL (printed). */
static int connect_daemon(const char *cmd, const char *sock, gn_client **c)
{
    char buf[4096];
    gn_err e;
    gn_err_clear(&e);
    if (!sock && !(sock = client_socket(buf, sizeof buf))) {
        gn_err_set(&e, GN_EINVAL, "the default socket path is too long (set --socket)");
        return fail_line(cmd, &e);
    }
    if (gn_client_connect(c, sock, CONNECT_TIMEOUT_S, &e))
        return fail_line(cmd, &e);
    return CLI_OK;
}

/* Send req (stolen) and take the reply. CLI_OK with *reply, or CLI_FAIL (printed). */
static int ask(const char *cmd, gn_client *c, json_t *req, double timeout_s, json_t **reply)
{
    gn_err e;
    gn_err_clear(&e);
    if (gn_client_request(c, req, reply, timeout_s, &e))
        return fail_line(cmd, &e);
    return CLI_OK;
}

/* Print v as one compact JSON line. */
static void print_json_line(const json_t *v)
{
    char *txt = json_dumps(v, JSON_COMPACT | JSON_REAL_PRECISION(10));
    if (txt)
        puts(txt);
    free(txt);
    fflush(stdout);
}

/* Print a reply for scripts: its data fields, without the request id. */
static void print_reply_json(json_t *reply)
{
    json_object_del(reply, "id");
    print_json_line(reply);
}

static long long int_field(const json_t *o, const char *key, long long dflt)
{
    json_t *v = json_object_get(o, key);
    return json_is_integer(v) ? (long long)json_integer_value(v) : dflt;
}

static double num_field(const json_t *o, const char *key)
{
    json_t *v = json_object_get(o, key);
    return json_is_number(v) ? json_number_value(v) : NAN;
}

static const char *str_field(const json_t *o, const char *key, const char *dflt)
{
    json_t *v = json_object_get(o, key);
    return json_is_string(v) ? json_string_value(v) : dflt;
}

/* Parse the options every daemon subcommand takes plus extra ones; no positional
 * arguments except up to npos_max into pos. CLI_OK, CLI_USAGE or CLI_HELP. */
static int parse(int argc, char **argv, const char *usage, const cli_opt *extra, size_t nextra,
                 const char **sock, int *json, const char **pos, int npos_max, int *npos)
{
    cli_opt opts[8] = {CLI_VAL("socket", sock), CLI_FLAG("json", json)};
    const char *p[64];
    size_t nopts = 2;
    for (size_t k = 0; k < nextra && nopts < 8; k++)
        opts[nopts++] = extra[k];
    int n = 0;
    int rc = cli_parse(argc, argv, 2, opts, nopts, p, 64, &n, usage);
    if (rc)
        return rc;
    if (n > npos_max)
        return cli_usage(argv[1], usage, "unexpected argument");
    for (int k = 0; k < n; k++)
        pos[k] = p[k];
    if (npos)
        *npos = n;
    if (*sock && !**sock)
        return cli_usage(argv[1], usage, "--socket: empty path");
    return CLI_OK;
}

/* ---- submit ---------------------------------------------------------------------- */

/* Read and parse the plan file into a JSON object. CLI_OK, or CLI_FAIL (printed). */
static int read_plan(const char *path, json_t **plan)
{
    gn_err e;
    gn_err_clear(&e);
    json_error_t je;
    FILE *f = fopen(path, "rb");
    if (!f) {
        gn_err_set(&e, GN_EIO, "%s: cannot open: %s", path, strerror(errno));
        return fail_line("submit", &e);
    }
    *plan = json_loadf(f, JSON_REJECT_DUPLICATES, &je);
    fclose(f);
    if (!*plan) {
        gn_err_set(&e, GN_EFORMAT, "%s:%d:%d: %s", path, je.line, je.column, je.text);
        return fail_line("submit", &e);
    }
    if (!json_is_object(*plan)) {
        json_decref(*plan);
        *plan = NULL;
        gn_err_set(&e, GN_EFORMAT, "%s: a plan is a JSON object", path);
        return fail_line("submit", &e);
    }
    return CLI_OK;
}

int cmd_submit(int argc, char **argv)
{
    const char *sock = NULL, *start_at = NULL, *pos[1] = {NULL};
    int json = 0, npos = 0;
    cli_opt extra[] = {CLI_VAL("start-at", &start_at)};
    int rc = parse(argc, argv, submit_usage, extra, 1, &sock, &json, pos, 1, &npos);
    if (rc)
        return rc;
    if (npos != 1)
        return cli_usage("submit", submit_usage, "expected one PLAN file");
    long long t;
    if (start_at && gn_proto_parse_utc(start_at, &t, NULL))
        return cli_usage("submit", submit_usage,
                         "--start-at: expected a UTC time YYYY-MM-DDTHH:MM:SSZ");
    json_t *plan = NULL, *reply = NULL;
    if ((rc = read_plan(pos[0], &plan)))
        return rc;
    json_t *req = gn_proto_request("SUBMIT");
    if (req) {
        json_object_set_new(req, "plan", plan);
        if (start_at)
            json_object_set_new(req, "start_at", json_string(start_at));
    } else {
        json_decref(plan);
    }
    gn_client *c = NULL;
    if ((rc = connect_daemon("submit", sock, &c)) ||
        (rc = ask("submit", c, req, SUBMIT_TIMEOUT_S, &reply))) {
        if (!c)
            json_decref(req);
        gn_client_close(c);
        return rc;
    }
    gn_client_close(c);
    if (json)
        print_reply_json(reply);
    else
        printf("%lld\n", int_field(reply, "run", 0));
    json_decref(reply);
    return CLI_OK;
}

/* ---- pause, resume, abort ---------------------------------------------------------- */

/* Send a request that is answered with OK and say it was taken. */
static int simple(const char *cmd, const char *sock, int json, json_t *req, const char *done)
{
    gn_client *c = NULL;
    json_t *reply = NULL;
    int rc = connect_daemon(cmd, sock, &c);
    if (rc) {
        json_decref(req);
        return rc;
    }
    rc = ask(cmd, c, req, REQUEST_TIMEOUT_S, &reply);
    gn_client_close(c);
    if (rc)
        return rc;
    if (json) {
        json_t *o = json_pack("{s:b}", "ok", 1);
        print_json_line(o);
        json_decref(o);
    } else {
        puts(done);
    }
    json_decref(reply);
    return CLI_OK;
}

int cmd_pause(int argc, char **argv)
{
    const char *sock = NULL;
    int json = 0, immediate = 0;
    cli_opt extra[] = {CLI_FLAG("immediate", &immediate)};
    int rc = parse(argc, argv, pause_usage, extra, 1, &sock, &json, NULL, 0, NULL);
    if (rc)
        return rc;
    json_t *req = gn_proto_request("PAUSE");
    if (req)
        json_object_set_new(req, "mode", json_string(immediate ? "immediate" : "deferred"));
    return simple("pause", sock, json, req,
                  immediate ? "pause requested (immediate: the current step is interrupted)"
                            : "pause requested (deferred: the current step finishes first)");
}

int cmd_resume(int argc, char **argv)
{
    const char *sock = NULL;
    int json = 0;
    int rc = parse(argc, argv, resume_usage, NULL, 0, &sock, &json, NULL, 0, NULL);
    if (rc)
        return rc;
    return simple("resume", sock, json, gn_proto_request("RESUME"), "resume requested");
}

int cmd_abort(int argc, char **argv)
{
    const char *sock = NULL;
    int json = 0;
    int rc = parse(argc, argv, abort_usage, NULL, 0, &sock, &json, NULL, 0, NULL);
    if (rc)
        return rc;
    return simple("abort", sock, json, gn_proto_request("ABORT"), "abort requested");
}

/* ---- runs ------------------------------------------------------------------------ */

int cmd_runs_daemon(int argc, char **argv)
{
    const char *sock = NULL;
    int json = 0;
    int rc = parse(argc, argv, runs_usage, NULL, 0, &sock, &json, NULL, 0, NULL);
    if (rc)
        return rc;
    gn_client *c = NULL;
    json_t *reply = NULL;
    if ((rc = connect_daemon("runs", sock, &c)))
        return rc;
    rc = ask("runs", c, gn_proto_request("RUNS"), REQUEST_TIMEOUT_S, &reply);
    gn_client_close(c);
    if (rc)
        return rc;
    json_t *runs = json_object_get(reply, "runs");
    if (json) {
        json_t *o = json_is_array(runs) ? json_pack("{s:O}", "runs", runs) : json_pack("{s:[]}", "runs");
        print_json_line(o);
        json_decref(o);
    } else {
        printf("%-5s %-10s %-7s %7s %10s  %-24s  %s\n", "ID", "STATE", "ORIGIN", "STREAMS",
               "SAMPLES", "CREATED", "SAMPLE");
        size_t k;
        json_t *r;
        json_array_foreach(runs, k, r)
        {
            /* The sample name comes from the database: control characters as \xNN. */
            char *name = gn_text_clean(str_field(r, "sample_name", ""), GN_TEXT_TERMINAL);
            printf("%-5lld %-10s %-7s %7lld %10lld  %-24s  %s\n", int_field(r, "id", 0),
                   str_field(r, "state", "-"), str_field(r, "origin", "-"),
                   int_field(r, "streams", 0), int_field(r, "samples", 0),
                   str_field(r, "created", "-"), name ? name : "?");
            free(name);
        }
    }
    json_decref(reply);
    return CLI_OK;
}

/* ---- status ---------------------------------------------------------------------- */

/* "2 d 03 h", "3 h 12 min", "12 min 05 s", "45 s". */
static void fmt_duration(char *buf, size_t n, double s)
{
    if (!isfinite(s) || s < 0) {
        snprintf(buf, n, "unknown");
        return;
    }
    long long t = (long long)(s + 0.5);
    if (t >= 86400)
        snprintf(buf, n, "%lld d %02lld h", t / 86400, t / 3600 % 24);
    else if (t >= 3600)
        snprintf(buf, n, "%lld h %02lld min", t / 3600, t / 60 % 60);
    else if (t >= 60)
        snprintf(buf, n, "%lld min %02lld s", t / 60, t % 60);
    else
        snprintf(buf, n, "%lld s", t);
}

/* "[#########.....................]" for fraction f in 0..1. */
static void fmt_bar(char *buf, size_t n, double f)
{
    if (n < BAR_WIDTH + 3) {
        buf[0] = '\0';
        return;
    }
    f = !isfinite(f) || f < 0 ? 0 : f > 1 ? 1 : f;
    int full = (int)(f * BAR_WIDTH + 0.5);
    buf[0] = '[';
    for (int k = 0; k < BAR_WIDTH; k++)
        buf[1 + k] = k < full ? '#' : '.';
    buf[BAR_WIDTH + 1] = ']';
    buf[BAR_WIDTH + 2] = '\0';
}

/* What --watch knows of the run, updated from STATUS and the events. */
typedef struct watch_view {
    char state[32];
    long long run, step, steps, samples;
    double fraction, eta_s;
    int tty;            /* stdout is a terminal: one redrawn line with a bar */
    int bar_shown;      /* the terminal line holds the bar now */
    int last_pct;       /* not a terminal: percent of the last progress line */
    double last_line_t; /* ... and when it was printed (monotonic s) */
} watch_view;

static double mono_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Fraction done: step/steps when known, else the daemon's time-based progress. */
static double fraction_of(long long step, long long steps, double progress)
{
    if (isfinite(progress))
        return progress;
    return steps > 0 ? (double)step / (double)steps : NAN;
}

static void print_status(const json_t *st, int tty)
{
    const char *state = str_field(st, "state", "unknown");
    const char *reason = str_field(st, "reason", NULL);
    printf("state:       %s%s%s%s\n", state, reason ? " (" : "", reason ? reason : "",
           reason ? ")" : "");
    long long run = int_field(st, "run", 0);
    if (run <= 0) {
        printf("run:         none\n");
        return;
    }
    long long step = int_field(st, "step", 0), steps = int_field(st, "steps", 0);
    double f = fraction_of(step, steps, num_field(st, "progress"));
    char bar[BAR_WIDTH + 8] = "", eta[64];
    if (tty)
        fmt_bar(bar, sizeof bar, f);
    printf("run:         %lld\n", run);
    printf("progress:    %s%s%.1f %%  (step %lld of %lld)\n", bar, tty ? "  " : "",
           isfinite(f) ? 100 * f : 0.0, step, steps);
    fmt_duration(eta, sizeof eta, num_field(st, "eta_s"));
    printf("eta:         %s\n", eta);
    const char *at = str_field(st, "start_at", NULL);
    if (at)
        printf("start at:    %s\n", at);
    printf("current:     %s\n", str_field(st, "current", "-"));
    printf("samples:     %lld\n", int_field(st, "samples", 0));
    printf("last event:  %s\n", str_field(st, "last_event", "-"));
}

/* Erase the terminal's bar line before printing a line above it. */
static void clear_bar(watch_view *w)
{
    if (w->tty && w->bar_shown) {
        fputs("\r\033[K", stdout);
        w->bar_shown = 0;
    }
}

/* Width of the terminal on stdout (80 when unknown), at least 20. */
static size_t term_columns(void)
{
    struct winsize ws;
    if (ioctl(STDOUT_FILENO, TIOCGWINSZ, &ws) == 0 && ws.ws_col >= 20)
        return ws.ws_col;
    return 80;
}

/* Show the progress: the bar line on a terminal, else a plain line now and then. */
static void show_progress(watch_view *w)
{
    char eta[64], bar[BAR_WIDTH + 8];
    fmt_duration(eta, sizeof eta, w->eta_s);
    double pct = isfinite(w->fraction) ? 100 * w->fraction : 0;
    if (w->tty) {
        char line[512];
        fmt_bar(bar, sizeof bar, w->fraction);
        snprintf(line, sizeof line, "run %lld %s %5.1f %% %s  ETA %s  step %lld/%lld  samples %lld",
                 w->run, w->state, pct, bar, eta, w->step, w->steps, w->samples);
        size_t cols = term_columns();
        if (strlen(line) >= cols) /* a wrapped line could not be redrawn in place */
            line[cols - 1] = '\0';
        printf("\r\033[K%s", line);
        w->bar_shown = 1;
    } else {
        double now = mono_now();
        if ((int)pct == w->last_pct && now - w->last_line_t < QUIET_PROGRESS_S)
            return;
        w->last_pct = (int)pct;
        w->last_line_t = now;
        printf("run %lld %s %.1f %% step %lld/%lld samples %lld eta %s\n", w->run, w->state, pct,
               w->step, w->steps, w->samples, eta);
    }
    fflush(stdout);
}

static int terminal_state(const char *s)
{
    return strcmp(s, "done") == 0 || strcmp(s, "failed") == 0 || strcmp(s, "aborted") == 0;
}

/* Take one event into the view and show it. Returns 1 when the run has ended. */
static int watch_event(watch_view *w, const json_t *ev, int json)
{
    const char *cls = gn_proto_class_of(ev);
    if (json)
        print_json_line(ev);
    if (!cls)
        return 0;
    long long run = int_field(ev, "run", w->run);
    if (strcmp(cls, "PROGRESS") == 0) {
        w->run = run;
        w->step = int_field(ev, "step", w->step);
        w->steps = int_field(ev, "steps", w->steps);
        w->samples = int_field(ev, "samples", w->samples);
        w->eta_s = num_field(ev, "eta_s");
        w->fraction = fraction_of(w->step, w->steps, NAN);
        if (!json)
            show_progress(w);
    } else if (strcmp(cls, "STATE") == 0) {
        w->run = run;
        snprintf(w->state, sizeof w->state, "%s", str_field(ev, "to", "?"));
        if (!json) {
            const char *reason = str_field(ev, "reason", NULL);
            clear_bar(w);
            printf("run %lld: %s -> %s%s%s\n", run, str_field(ev, "from", "?"), w->state,
                   reason ? ": " : "", reason ? reason : "");
            if (!terminal_state(w->state))
                show_progress(w);
            fflush(stdout);
        }
        return terminal_state(w->state);
    } else if (strcmp(cls, "EVENT") == 0 && !json) {
        const char *detail = str_field(ev, "detail", NULL);
        clear_bar(w);
        printf("run %lld: %s%s%s\n", run, str_field(ev, "kind", "?"), detail ? ": " : "",
               detail ? detail : "");
        show_progress(w);
    }
    return 0;
}

/* Ctrl-C (SIGINT, blocked by the caller) is waiting. */
static int interrupted(void)
{
    sigset_t set;
    return sigpending(&set) == 0 && sigismember(&set, SIGINT) == 1;
}

/* Follow the events until the run ends, Ctrl-C or the daemon goes away. */
static int watch(gn_client *c, const json_t *st, int json)
{
    watch_view w = {.tty = !json && isatty(STDOUT_FILENO), .last_pct = -1};
    snprintf(w.state, sizeof w.state, "%s", str_field(st, "state", "unknown"));
    w.run = int_field(st, "run", 0);
    w.step = int_field(st, "step", 0);
    w.steps = int_field(st, "steps", 0);
    w.samples = int_field(st, "samples", 0);
    w.eta_s = num_field(st, "eta_s");
    w.fraction = fraction_of(w.step, w.steps, num_field(st, "progress"));
    w.last_line_t = mono_now();
    if (w.tty && w.run > 0)
        show_progress(&w);
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGINT);
    sigprocmask(SIG_BLOCK, &set, NULL);
    int ended = 0;
    while (!ended && !interrupted()) {
        json_t *ev = NULL;
        gn_err e;
        gn_err_clear(&e);
        int rc = gn_client_next_event(c, &ev, WATCH_TICK_S, &e);
        if (rc < 0) {
            clear_bar(&w);
            fflush(stdout);
            return fail_line("status", &e);
        }
        if (rc == 1) {
            ended = watch_event(&w, ev, json);
            json_decref(ev);
        }
    }
    if (w.tty && w.bar_shown) /* Ctrl-C: keep the last progress line on the screen */
        putchar('\n');
    fflush(stdout);
    if (ended && strcmp(w.state, "done") != 0) {
        fprintf(stderr, "gonio status: run %lld %s\n", w.run, w.state);
        return CLI_FAIL;
    }
    return CLI_OK;
}

/* Whether there is anything to watch: a run is active, or one waits for its start time. */
static int watchable(const json_t *st)
{
    const char *s = str_field(st, "state", "");
    return strcmp(s, "running") == 0 || strcmp(s, "paused") == 0 ||
           strcmp(s, "suspended") == 0 || (strcmp(s, "idle") == 0 && str_field(st, "start_at", NULL));
}

int cmd_status(int argc, char **argv)
{
    const char *sock = NULL;
    int json = 0, follow = 0;
    cli_opt extra[] = {CLI_FLAG("watch", &follow)};
    int rc = parse(argc, argv, status_usage, extra, 1, &sock, &json, NULL, 0, NULL);
    if (rc)
        return rc;
    gn_client *c = NULL;
    json_t *st = NULL, *ok = NULL;
    if ((rc = connect_daemon("status", sock, &c)))
        return rc;
    /* Subscribe first: nothing that happens before the snapshot's events is missed. */
    if (follow && (rc = ask("status", c, gn_proto_request("WATCH"), REQUEST_TIMEOUT_S, &ok)))
        goto done;
    if ((rc = ask("status", c, gn_proto_request("STATUS"), REQUEST_TIMEOUT_S, &st)))
        goto done;
    if (json)
        print_reply_json(st);
    else if (!follow || !watchable(st) || !isatty(STDOUT_FILENO))
        print_status(st, isatty(STDOUT_FILENO));
    fflush(stdout);
    if (follow && watchable(st))
        rc = watch(c, st, json);
done:
    json_decref(ok);
    json_decref(st);
    gn_client_close(c);
    return rc;
}
