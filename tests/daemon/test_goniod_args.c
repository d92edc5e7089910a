/* test_goniod_args.c — goniod's numeric flags are parsed strictly (issue 8 §4: atoi/atof
 * took "--tcp abc" for 0 and "--speed fast" for 0 and started anyway): a bad value is a
 * usage error, exit 2 with one line naming the flag and the value, before the daemon
 * opens anything; the same keys in goniod.ini are failures (exit 1) naming file:line.
 * Every run is under `timeout`, so a daemon that starts fails the test instead of
 * hanging it. */
#include "check.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

static char tmp[] = "/tmp/gn-test-goniodargs-XXXXXX";

/* Run goniod with args (a shell-quoted string) and private paths; exit status, stderr. */
static int goniod(const char *args, char *err, size_t n)
{
    char cmd[2048], ep[300];
    snprintf(ep, sizeof ep, "%s/err", tmp);
    snprintf(cmd, sizeof cmd,
             "timeout 5 %s/daemon/goniod -c %s/goniod.ini --socket %s/s.sock --db %s/s.db "
             "--clock virtual %s >/dev/null 2>%s",
             GN_BINARY_DIR, tmp, tmp, tmp, args, ep);
    int st = system(cmd);
    err[0] = 0;
    FILE *f = fopen(ep, "r");
    if (f) {
        size_t got = fread(err, 1, n - 1, f);
        err[got] = 0;
        fclose(f);
    }
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

static void usage_error(const char *args, const char *want)
{
    char err[4096];
    int rc = goniod(args, err, sizeof err);
    CHECK_MSG(rc == 2 && strcmp(err, want) == 0, "goniod %s: exit %d\n   got '%s'\n  want '%s'",
              args, rc, err, want);
    char db[400];
    snprintf(db, sizeof db, "%s/s.db", tmp);
    CHECK_MSG(access(db, F_OK) != 0, "goniod %s created its database", args);
}

#define TCP(v) "goniod: --tcp: expected a port number 0-65535, found '" v "'\n"
#define SPEED(v)                                                                                   \
    "goniod: --speed: expected a number 0-1e9 (simulated seconds per wall second), found '" v "'"  \
                                                                                              "\n"

int main(void)
{
    if (!mkdtemp(tmp))
        return 1;
    char ini[300];
    snprintf(ini, sizeof ini, "%s/goniod.ini", tmp);
    FILE *f = fopen(ini, "w"); /* an empty config: every key at its default */
    if (!f)
        return 1;
    fclose(f);
    usage_error("--tcp abc", TCP("abc"));
    usage_error("--tcp 8080x", TCP("8080x"));
    usage_error("--tcp ''", TCP(""));
    usage_error("--tcp -1", TCP("-1"));
    usage_error("--tcp ' 80'", TCP(" 80"));
    usage_error("--tcp 65536", TCP("65536"));
    usage_error("--tcp 99999999999999999999", TCP("99999999999999999999"));
    usage_error("--tcp 1.5", TCP("1.5"));
    usage_error("--speed fast", SPEED("fast"));
    usage_error("--speed 10x", SPEED("10x"));
    usage_error("--speed ''", SPEED(""));
    usage_error("--speed -1", SPEED("-1"));
    usage_error("--speed nan", SPEED("nan"));
    usage_error("--speed inf", SPEED("inf"));
    usage_error("--speed 1e10", SPEED("1e10"));
    usage_error("--speed 1e999", SPEED("1e999"));
    usage_error("--speed 0x10", SPEED("0x10"));
    usage_error("--clock moon", "goniod: --clock: expected wall or virtual, found 'moon'\n");

    /* goniod.ini: a port or a count must be an integer, no number hexadecimal. */
    static const struct {
        const char *kv, *want;
    } ini_cases[] = {
        {"tcp_port = 80.5", "tcp_port = '80.5': expected an integer"},
        {"tcp_port = 0x50", "tcp_port = '0x50': expected a number in range"},
        {"max_retries = 2.5", "max_retries = '2.5': expected an integer"},
        {"speed = 0x10", "speed = '0x10': expected a number in range"},
        {"speed = nan", "speed = 'nan': expected a number in range"},
    };
    for (size_t k = 0; k < sizeof ini_cases / sizeof ini_cases[0]; k++) {
        f = fopen(ini, "w");
        if (!f)
            return 1;
        fprintf(f, "[goniod]\n%s\n", ini_cases[k].kv);
        fclose(f);
        char err[4096], want[600];
        int rc = goniod("", err, sizeof err);
        snprintf(want, sizeof want, "<3>goniod: %s:2: %s\n", ini, ini_cases[k].want);
        CHECK_MSG(rc == 1 && strcmp(err, want) == 0, "%s: exit %d: '%s'", ini_cases[k].kv, rc, err);
    }

    char cmd[400];
    snprintf(cmd, sizeof cmd, "rm -rf %s", tmp);
    if (system(cmd) != 0)
        fprintf(stderr, "could not remove %s\n", tmp);
    return check_done("test_goniod_args");
}
