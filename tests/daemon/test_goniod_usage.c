/* test_goniod_usage.c — goniod's command line beyond the flag values of test_goniod_args:
 * --help prints the usage on stdout and exits 0; an unknown argument and a flag without
 * its value are usage errors (exit 2) that create nothing; valid --tcp/--speed/
 * --sim-config values are taken, so the start fails later, where the message names what
 * failed: a missing simulator INI, a socket path that is a regular file (left alone), a
 * session database with a stored plan that no longer parses (exit 1 each); socket and
 * database taken from the config file; a socket directory two levels missing; a TCP port
 * already taken; a real start on the wall clock that stops on
 * SIGTERM with exit 0, its two log lines and its socket removed. */
#include "check.h"

#include <errno.h>
#include <netinet/in.h>
#include <sqlite3.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

static char tmp[] = "/tmp/gn-test-goniodusage-XXXXXX";

/* Run goniod with args; exit status, stdout and stderr. */
static int goniod(const char *args, char *out, char *err, size_t n)
{
    char cmd[2048], op[300], ep[300];
    snprintf(op, sizeof op, "%s/out", tmp);
    snprintf(ep, sizeof ep, "%s/err", tmp);
    snprintf(cmd, sizeof cmd, "timeout 20 %s/daemon/goniod %s >%s 2>%s", GN_BINARY_DIR, args, op,
             ep);
    int st = system(cmd);
    const char *paths[2] = {op, ep};
    char *dst[2] = {out, err};
    for (int k = 0; k < 2; k++) {
        dst[k][0] = 0;
        FILE *f = fopen(paths[k], "r");
        if (f) {
            size_t got = fread(dst[k], 1, n - 1, f);
            dst[k][got] = 0;
            fclose(f);
        }
    }
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

int main(void)
{
    if (!mkdtemp(tmp))
        return 1;
    char out[8192], err[8192], args[1024], want[1024], ini[300];
    snprintf(ini, sizeof ini, "%s/empty.ini", tmp);
    FILE *f = fopen(ini, "w");
    if (!f)
        return 1;
    fclose(f);

    CHECK(goniod("--help", out, err, sizeof out) == 0);
    CHECK(strncmp(out, "usage: goniod [-c CONFIG] [--socket PATH]", 41) == 0 && err[0] == 0);
    CHECK(goniod("-h", out, err, sizeof out) == 0 && strncmp(out, "usage: goniod", 13) == 0);

    snprintf(args, sizeof args, "-c %s --db %s/u.db --frobnicate", ini, tmp);
    CHECK(goniod(args, out, err, sizeof out) == 2);
    CHECK_MSG(strncmp(err, "goniod: unknown argument '--frobnicate'\nusage: goniod", 53) == 0, "%s",
              err);
    snprintf(args, sizeof args, "-c %s --socket %s/u.sock --db", ini, tmp);
    CHECK(goniod(args, out, err, sizeof out) == 2);
    CHECK_MSG(strncmp(err, "goniod: --db needs a value\nusage: goniod", 40) == 0, "%s", err);
    snprintf(want, sizeof want, "%s/u.db", tmp);
    CHECK(access(want, F_OK) != 0); /* usage errors create nothing */

    /* Valid values, a simulator INI that does not exist: the core refuses to open. */
    snprintf(args, sizeof args,
             "-c %s --socket %s/a.sock --db %s/a/b/a.db --tcp 0 --speed .5 --clock wall "
             "--sim-config %s/none.ini",
             ini, tmp, tmp, tmp);
    CHECK(goniod(args, out, err, sizeof out) == 1);
    snprintf(want, sizeof want, "%s/none.ini", tmp);
    CHECK_MSG(strncmp(err, "<3>goniod: ", 11) == 0 && strstr(err, want), "%s", err);
    snprintf(want, sizeof want, "%s/a/b", tmp); /* the database's directories were made */
    CHECK(access(want, F_OK) == 0);

    /* The socket path is a regular file: left alone, the daemon does not start. */
    char sock[300];
    snprintf(sock, sizeof sock, "%s/file.sock", tmp);
    f = fopen(sock, "w");
    if (f) {
        fputs("keep me\n", f);
        fclose(f);
    }
    snprintf(args, sizeof args, "-c %s --socket %s --db %s/f.db --clock virtual", ini, sock, tmp);
    CHECK(goniod(args, out, err, sizeof out) == 1);
    snprintf(want, sizeof want, "<3>goniod: %s: exists and is not a socket (left alone)\n", sock);
    CHECK_MSG(strcmp(err, want) == 0, "'%s'\n want '%s'", err, want);
    f = fopen(sock, "r");
    char keep[32] = "";
    if (f) {
        CHECK(fgets(keep, sizeof keep, f) != NULL);
        fclose(f);
    }
    CHECK(strcmp(keep, "keep me\n") == 0);

    /* A session database whose interrupted run's plan no longer parses. */
    char db[300];
    snprintf(db, sizeof db, "%s/f.db", tmp); /* made by the start above, schema current */
    sqlite3 *d;
    CHECK(sqlite3_open(db, &d) == SQLITE_OK);
    CHECK(sqlite3_exec(d,
                       "INSERT INTO run(id, uuid, created, origin, sample_name, plan, meta) VALUES"
                       " (1, 'u-1', '2026-01-01T00:00:00.000Z', 'goniod', 's', '{\"sample\": 1}',"
                       " '{}');"
                       "INSERT INTO run_state(run_id, state, updated) VALUES"
                       " (1, 'running', '2026-01-01T00:00:00.000Z');",
                       NULL, NULL, NULL) == SQLITE_OK);
    sqlite3_close(d);
    snprintf(args, sizeof args, "-c %s --socket %s/g.sock --db %s --clock virtual", ini, tmp, db);
    CHECK(goniod(args, out, err, sizeof out) == 1);
    snprintf(want, sizeof want,
             "<3>goniod: %s: run 1: stored plan unreadable: plan: $.sample: expected an object\n",
             db);
    CHECK_MSG(strcmp(err, want) == 0, "'%s'\n want '%s'", err, want);

    /* Socket and database from the config file (--config, no --socket/--db/--clock):
     * the file's socket path is a regular file, so the start stops there, naming it. */
    char ini2[300];
    snprintf(ini2, sizeof ini2, "%s/paths.ini", tmp);
    f = fopen(ini2, "w");
    if (f) {
        fprintf(f, "[goniod]\nsocket = %s\ndatabase = %s/ini.db\nclock = virtual\n", sock, tmp);
        fclose(f);
    }
    snprintf(args, sizeof args, "--config %s", ini2);
    CHECK(goniod(args, out, err, sizeof out) == 1);
    snprintf(want, sizeof want, "<3>goniod: %s: exists and is not a socket (left alone)\n", sock);
    CHECK_MSG(strcmp(err, want) == 0, "'%s'\n want '%s'", err, want);
    snprintf(want, sizeof want, "%s/ini.db", tmp); /* the core opened the file's database */
    CHECK(access(want, F_OK) == 0);
    snprintf(args, sizeof args, "-c %s --speed 0X10", ini);
    CHECK(goniod(args, out, err, sizeof out) == 2);
    CHECK(strstr(err, "found '0X10'") != NULL);

    /* The socket's directory can be made one level deep only: two missing levels are
     * refused, naming the directory. */
    snprintf(args, sizeof args, "-c %s --socket %s/x/y/s.sock --db %s/x.db --clock virtual", ini,
             tmp, tmp);
    CHECK(goniod(args, out, err, sizeof out) == 1);
    snprintf(want, sizeof want, "<3>goniod: %s/x/y: cannot create the socket directory: %s\n", tmp,
             strerror(ENOENT));
    CHECK_MSG(strcmp(err, want) == 0, "'%s'\n want '%s'", err, want);
    /* The TCP port is taken (a listener of this test's): bind refused, naming it. */
    {
        int lfd = socket(AF_INET, SOCK_STREAM, 0);
        struct sockaddr_in in = {.sin_family = AF_INET, .sin_addr.s_addr = htonl(INADDR_LOOPBACK)};
        socklen_t sl = sizeof in;
        CHECK(bind(lfd, (struct sockaddr *)&in, sizeof in) == 0 && listen(lfd, 1) == 0);
        CHECK(getsockname(lfd, (struct sockaddr *)&in, &sl) == 0);
        int port = ntohs(in.sin_port);
        snprintf(args, sizeof args, "-c %s --socket %s/t.sock --db %s/t.db --clock virtual --tcp %d",
                 ini, tmp, tmp, port);
        CHECK(goniod(args, out, err, sizeof out) == 1);
        snprintf(want, sizeof want, "<3>goniod: 127.0.0.1:%d: bind: %s\n", port, strerror(EADDRINUSE));
        CHECK_MSG(strcmp(err, want) == 0, "'%s'\n want '%s'", err, want);
        close(lfd);
        snprintf(want, sizeof want, "%s/t.sock", tmp); /* the Unix socket it made is gone */
        CHECK(access(want, F_OK) != 0);
    }

    /* A real start on the wall clock with a watchdog interval set (no systemd to feed):
     * it says where it listens, serves until SIGTERM, then goes safe and exits 0. */
    snprintf(args, sizeof args, "-c %s --socket %s/w.sock --db %s/w.db --clock wall", ini, tmp,
             tmp);
    {
        char cmd[2048], ep[300];
        snprintf(ep, sizeof ep, "%s/werr", tmp);
        snprintf(cmd, sizeof cmd,
                 "WATCHDOG_USEC=200000 %s/daemon/goniod %s 2>%s & p=$!; sleep 1; kill -TERM $p; "
                 "wait $p",
                 GN_BINARY_DIR, args, ep);
        int st = system(cmd);
        CHECK_MSG(WIFEXITED(st) && WEXITSTATUS(st) == 0, "status %d", st);
        f = fopen(ep, "r");
        err[0] = 0;
        if (f) {
            size_t got = fread(err, 1, sizeof err - 1, f);
            err[got] = 0;
            fclose(f);
        }
        snprintf(want, sizeof want,
                 "<6>server: listening on %s/w.sock\n"
                 "<6>goniod: listening on %s/w.sock, database %s/w.db, wall clock; idle\n"
                 "<6>goniod: stopping: instrument to safe state\n",
                 tmp, tmp, tmp);
        CHECK_MSG(strcmp(err, want) == 0, "'%s'\n want '%s'", err, want);
        snprintf(want, sizeof want, "%s/w.sock", tmp); /* its socket is removed on the way out */
        CHECK(access(want, F_OK) != 0);
    }

    char cmd[400];
    snprintf(cmd, sizeof cmd, "rm -rf %s", tmp);
    if (system(cmd) != 0)
        fprintf(stderr, "could not remove %s\n", tmp);
    return check_done("test_goniod_usage");
}
