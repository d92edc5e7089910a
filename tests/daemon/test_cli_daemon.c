/* test_cli_daemon.c — gonio's daemon subcommands (cli/cmd_daemon.c, run as a real
 * program) against the control server and the fake core: submit (the plan arrives, the
 * run id is printed, --start-at checked), status (text and --json), pause [--immediate],
 * resume, abort, runs (table and --json), refusals exit 1 with one line, usage errors
 * exit 2, no daemon exits 1 with a hint, the default socket ($GONIO_SOCKET,
 * $XDG_RUNTIME_DIR, /tmp/gonio-$UID, /run/gonio for root), and status --watch following
 * PROGRESS and STATE events until the run ends (exit 0 done, 1 failed). */
#include "core_msg.h"
#include "srvtest.h"

#include <fcntl.h>
#include <stdarg.h>
#include <stdlib.h>
#include <sys/wait.h>

static char tmp[] = "/tmp/gn-test-clid-XXXXXX";
static char sock[256];

typedef struct run_out {
    int status;
    char out[65536];
    char err[8192];
} run_out;

static void slurp(const char *path, char *buf, size_t n)
{
    buf[0] = '\0';
    FILE *f = fopen(path, "r");
    if (!f)
        return;
    size_t got = fread(buf, 1, n - 1, f);
    buf[got] = '\0';
    fclose(f);
}

/* Run "[ENV] gonio_daemon_cli ARGS" through the shell, outputs captured. */
static void run(run_out *r, const char *env, const char *fmt, ...)
{
    char args[4096], cmd[8192], o[300], e[300];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(args, sizeof args, fmt, ap);
    va_end(ap);
    snprintf(o, sizeof o, "%s/out", tmp);
    snprintf(e, sizeof e, "%s/err", tmp);
    snprintf(cmd, sizeof cmd, "%s %s %s >%s 2>%s", env ? env : "", GN_DAEMON_CLI, args, o, e);
    int st = system(cmd);
    r->status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    slurp(o, r->out, sizeof r->out);
    slurp(e, r->err, sizeof r->err);
}

static int lines(const char *s)
{
    int n = 0;
    for (; *s; s++)
        n += *s == '\n';
    return n;
}

static void write_file(const char *name, const char *text)
{
    char p[300];
    snprintf(p, sizeof p, "%s/%s", tmp, name);
    FILE *f = fopen(p, "w");
    fputs(text, f);
    fclose(f);
}

/* Start "gonio_daemon_cli status --watch [--json] --socket S" with stdout/stderr in
 * files; returns its pid. */
static pid_t start_watch(int json)
{
    char o[300], e[300];
    snprintf(o, sizeof o, "%s/watch.out", tmp);
    snprintf(e, sizeof e, "%s/watch.err", tmp);
    pid_t pid = fork();
    if (pid == 0) {
        int fo = open(o, O_WRONLY | O_CREAT | O_TRUNC, 0600);
        int fe = open(e, O_WRONLY | O_CREAT | O_TRUNC, 0600);
        dup2(fo, 1);
        dup2(fe, 2);
        if (json)
            execl(GN_DAEMON_CLI, GN_DAEMON_CLI, "status", "--watch", "--json", "--socket", sock,
                  (char *)NULL);
        else
            execl(GN_DAEMON_CLI, GN_DAEMON_CLI, "status", "--watch", "--socket", sock,
                  (char *)NULL);
        _exit(127);
    }
    return pid;
}

/* Wait up to ms for pid; its exit code, or -1 (killed after the timeout). */
static int wait_exit(pid_t pid, int ms)
{
    int st;
    for (int k = 0; k < ms / 10; k++) {
        if (waitpid(pid, &st, WNOHANG) == pid)
            return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
        sleep_ms(10);
    }
    kill(pid, SIGKILL);
    waitpid(pid, &st, 0);
    return -1;
}

/* Wait until the fake core has answered more than n STATUS requests. */
static void wait_statuses(gn_core *core, int n)
{
    fake_info fi;
    for (int k = 0; k < 500; k++) {
        fake_core_info(core, &fi);
        if (fi.statuses > n)
            return;
        sleep_ms(10);
    }
}

static void test_watch(srv_thread *t, run_out *r)
{
    fake_info fi;
    /* A finished run: nothing to follow, one status print, exit 0. */
    run(r, NULL, "status --watch --socket %s", sock);
    CHECK_MSG(r->status == 0 && strstr(r->out, "state:       aborted"), "%d %s %s", r->status,
              r->out, r->err);

    run(r, NULL, "submit %s/plan.json --socket %s", tmp, sock);
    CHECK(r->status == 0 && strcmp(r->out, "2\n") == 0);
    fake_core_info(t->core, &fi);
    pid_t pid = start_watch(0);
    wait_statuses(t->core, fi.statuses);
    fake_core_push(t->core, gn_proto_event_progress(2, 50, 100, 5000, 90061));
    fake_core_push(t->core, gn_proto_event_progress(2, 50, 100, 5010, 90000)); /* same % */
    fake_core_push(t->core, gn_proto_event_event(2, "reference", "re-referenced"));
    fake_core_push(t->core, gn_proto_event_state(2, "running", "done", NULL));
    CHECK(wait_exit(pid, 5000) == 0);
    char out[8192], err[2048], p[300];
    snprintf(p, sizeof p, "%s/watch.out", tmp);
    slurp(p, out, sizeof out);
    snprintf(p, sizeof p, "%s/watch.err", tmp);
    slurp(p, err, sizeof err);
    CHECK_MSG(strstr(out, "state:       running") &&
                  strstr(out, "run 2 running 50.0 % step 50/100 samples 5000 eta 1 d 01 h") &&
                  !strstr(out, "samples 5010") && strstr(out, "run 2: reference: re-referenced") &&
                  strstr(out, "run 2: running -> done"),
              "watch output:\n%s\nstderr: %s", out, err);

    /* --json: every event as a JSON line; a failed run exits 1. */
    fake_core_info(t->core, &fi);
    pid = start_watch(1);
    wait_statuses(t->core, fi.statuses);
    fake_core_push(t->core, gn_proto_event_progress(2, 60, 100, 6000, 10));
    fake_core_push(t->core, gn_proto_event_state(2, "running", "failed", "detector fault"));
    CHECK(wait_exit(pid, 5000) == 1);
    snprintf(p, sizeof p, "%s/watch.out", tmp);
    slurp(p, out, sizeof out);
    snprintf(p, sizeof p, "%s/watch.err", tmp);
    slurp(p, err, sizeof err);
    CHECK_MSG(lines(out) == 3 && strstr(out, "{\"class\":\"STATUS\",\"state\":\"running\"") &&
                  strstr(out, "{\"class\":\"PROGRESS\",\"run\":2,\"step\":60") &&
                  strstr(out, "\"to\":\"failed\",\"reason\":\"detector fault\"}"),
              "%s", out);
    CHECK_MSG(strstr(err, "run 2 failed") && lines(err) == 1, "%s", err);
}

int main(void)
{
    if (!mkdtemp(tmp))
        return 1;
    snprintf(sock, sizeof sock, "%s/goniod.sock", tmp);
    srv_thread t;
    gn_err e = {0};
    gn_server_cfg cfg = {.socket_path = sock};
    CHECK_MSG(srv_start(&t, &cfg, &e) == 0, "%s", e.msg);
    if (!t.s)
        return check_done("test_cli_daemon");
    static run_out r;
    fake_info fi;

    run(&r, NULL, "status --socket %s", sock);
    CHECK_MSG(r.status == 0 && strstr(r.out, "state:       idle") && strstr(r.out, "run:         none"),
              "%d %s %s", r.status, r.out, r.err);
    run(&r, NULL, "status --json --socket %s", sock);
    CHECK(r.status == 0 && lines(r.out) == 1 &&
          strncmp(r.out, "{\"class\":\"STATUS\",\"state\":\"idle\"", 32) == 0 &&
          !strstr(r.out, "\"id\""));

    write_file("plan.json", "{\n  \"sample\": {\"name\": \"grey felt\"},\n  \"hemispheres\": [\"r\"]\n}\n");
    write_file("broken.json", "{\"sample\": {\"name\": \"x\"},}\n");
    write_file("array.json", "[1, 2]\n");
    write_file("dup.json", "{\"a\": 1, \"a\": 2}\n");
    run(&r, NULL, "submit %s/plan.json --start-at 2025-03-01T18:00:00Z --socket %s", tmp, sock);
    CHECK_MSG(r.status == 0 && strcmp(r.out, "1\n") == 0, "%d %s %s", r.status, r.out, r.err);
    fake_core_info(t.core, &fi);
    CHECK_MSG(strcmp(fi.last_plan, "{\"sample\":{\"name\":\"grey felt\"},\"hemispheres\":[\"r\"]}") == 0,
              "%s", fi.last_plan);
    CHECK(fi.last_start_at == 1740852000.0);
    run(&r, NULL, "submit %s/plan.json --json --socket %s", tmp, sock);
    CHECK_MSG(r.status == 1 && r.out[0] == '\0' && lines(r.err) == 1 &&
                  strstr(r.err, "gonio submit: ") && strstr(r.err, "SUBMIT refused: run 1 is running"),
              "%s", r.err);
    run(&r, NULL, "submit %s/plan.json --start-at 2025-03-01 --socket %s", tmp, sock);
    CHECK(r.status == 2 && strstr(r.err, "--start-at"));
    run(&r, NULL, "submit --socket %s", sock);
    CHECK(r.status == 2);
    run(&r, NULL, "submit %s/missing.json --socket %s", tmp, sock);
    CHECK(r.status == 1 && strstr(r.err, "missing.json: cannot open") && lines(r.err) == 1);
    run(&r, NULL, "submit %s/broken.json --socket %s", tmp, sock);
    CHECK_MSG(r.status == 1 && strstr(r.err, "broken.json:1:") && lines(r.err) == 1, "%s", r.err);
    run(&r, NULL, "submit %s/array.json --socket %s", tmp, sock);
    CHECK(r.status == 1 && strstr(r.err, "a plan is a JSON object"));
    run(&r, NULL, "submit %s/dup.json --socket %s", tmp, sock);
    CHECK(r.status == 1 && strstr(r.err, "duplicate"));

    fake_core_progress(t.core, 25, 100, 2500, 7384);
    run(&r, NULL, "status --socket %s", sock);
    CHECK_MSG(r.status == 0 && strstr(r.out, "state:       running") &&
                  strstr(r.out, "run:         1") &&
                  strstr(r.out, "progress:    25.0 %  (step 25 of 100)") &&
                  strstr(r.out, "eta:         2 h 03 min") &&
                  strstr(r.out, "start at:    2025-03-01T18:00:00Z") &&
                  strstr(r.out, "current:     track 26 of 100") &&
                  strstr(r.out, "samples:     2500") && !strchr(r.out, '['),
              "%s", r.out);

    run(&r, NULL, "pause --immediate --socket %s", sock);
    CHECK(r.status == 0 && strstr(r.out, "pause requested (immediate"));
    fake_core_info(t.core, &fi);
    CHECK(fi.last_immediate == 1 && strcmp(fi.state, "paused") == 0);
    run(&r, NULL, "pause --socket %s", sock);
    CHECK_MSG(r.status == 1 && lines(r.err) == 1 && strstr(r.err, "nothing to pause (state paused)"),
              "%s", r.err);
    run(&r, NULL, "status --socket %s", sock);
    CHECK(strstr(r.out, "state:       paused (" GN_CORE_WHY_PAUSED_NOW ")"));
    run(&r, NULL, "resume --json --socket %s", sock);
    CHECK(r.status == 0 && strcmp(r.out, "{\"ok\":true}\n") == 0);
    run(&r, NULL, "pause --socket %s", sock);
    CHECK(r.status == 0 && strstr(r.out, "deferred"));
    fake_core_info(t.core, &fi);
    CHECK(fi.last_immediate == 0);
    run(&r, NULL, "resume --socket %s", sock);
    CHECK(r.status == 0 && strcmp(r.out, "resume requested\n") == 0);
    run(&r, NULL, "resume --socket %s", sock);
    CHECK(r.status == 1 && strstr(r.err, "RESUME refused: nothing to resume"));
    run(&r, NULL, "abort --socket %s", sock);
    CHECK(r.status == 0 && strcmp(r.out, "abort requested\n") == 0);
    run(&r, NULL, "abort --socket %s", sock);
    CHECK(r.status == 1 && strstr(r.err, "ABORT refused"));
    run(&r, NULL, "abort extra --socket %s", sock);
    CHECK(r.status == 2);

    run(&r, NULL, "runs --socket %s", sock);
    CHECK_MSG(r.status == 0 && lines(r.out) == 2 && strncmp(r.out, "ID ", 3) == 0 &&
                  strstr(r.out, "\n1     aborted    goniod        3       1000  "
                                "2025-03-01T18:00:00Z      grey felt\n"),
              "%s", r.out);
    run(&r, NULL, "runs --json --socket %s", sock);
    CHECK(r.status == 0 && strncmp(r.out, "{\"runs\":[{\"id\":1,", 17) == 0 && lines(r.out) == 1);
    fake_core_runs_mode(t.core, 1, 0);
    run(&r, NULL, "runs --socket %s", sock);
    CHECK(r.status == 1 && strstr(r.err, "database is locked") && r.out[0] == '\0');
    fake_core_runs_mode(t.core, 0, 0);

    /* Usage, help, no daemon, the default socket. */
    run(&r, NULL, "status --bogus --socket %s", sock);
    CHECK(r.status == 2 && strstr(r.err, "unknown option '--bogus'"));
    run(&r, NULL, "status --help");
    CHECK(r.status == 0 && strstr(r.out, "usage: gonio status"));
    run(&r, NULL, "runs --help");
    CHECK(r.status == 0 && strstr(r.out, "--db DB"));
    run(&r, NULL, "status --socket %s/nothing.sock", tmp);
    CHECK_MSG(r.status == 1 && lines(r.err) == 1 && strstr(r.err, "is goniod running?"), "%s",
              r.err);
    run(&r, NULL, "status --socket ''");
    CHECK(r.status == 2);
    char env[512];
    snprintf(env, sizeof env, "GONIO_SOCKET=%s", sock);
    run(&r, env, "status");
    CHECK(r.status == 0 && strstr(r.out, "state:       aborted"));
    run(&r, "GONIO_SOCKET=/x/y.sock", "default-socket");
    CHECK(strcmp(r.out, "/x/y.sock\n") == 0);
    char want[300];
    if (geteuid() == 0) {
        run(&r, "env -u GONIO_SOCKET XDG_RUNTIME_DIR=/run/user/7", "default-socket");
        CHECK(strcmp(r.out, "/run/gonio/goniod.sock\n") == 0);
    } else {
        run(&r, "env -u GONIO_SOCKET XDG_RUNTIME_DIR=/run/user/7", "default-socket");
        CHECK(strcmp(r.out, "/run/user/7/gonio/goniod.sock\n") == 0);
        run(&r, "env -u GONIO_SOCKET -u XDG_RUNTIME_DIR", "default-socket");
        snprintf(want, sizeof want, "/tmp/gonio-%lu/goniod.sock\n", (unsigned long)getuid());
        CHECK(strcmp(r.out, want) == 0);
    }

    test_watch(&t, &r);

    srv_stop(&t);
    const char *files[] = {"plan.json", "broken.json", "array.json", "dup.json", "out", "err",
                           "watch.out", "watch.err"};
    for (size_t k = 0; k < sizeof files / sizeof files[0]; k++) {
        char p[300];
        snprintf(p, sizeof p, "%s/%s", tmp, files[k]);
        unlink(p);
    }
    rmdir(tmp);
    return check_done("test_cli_daemon");
}
