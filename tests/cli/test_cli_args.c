/* test_cli_args.c — positional arguments are bounded: more of them than a subcommand has
 * room for is a usage error (exit 2) on one line of stderr, never a write past the array
 * (issue 8 §4: `gonio sim 1 2 ... 9` overflowed the stack). */
#include "check.h"
#include "cli_run.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static char tmp[] = "/tmp/gn-test-cliargs-XXXXXX";

static int count_lines(const char *s)
{
    int n = 0;
    for (; *s; s++)
        n += *s == '\n';
    return n;
}

/* "1 2 ... n" into buf. */
static const char *numbers(char *buf, size_t size, int n)
{
    size_t len = 0;
    buf[0] = '\0';
    for (int k = 1; k <= n && len + 16 < size; k++)
        len += (size_t)snprintf(buf + len, size - len, " %d", k);
    return buf;
}

/* `gonio PREFIX <n numbers>` must exit 2 with exactly the one-line message. */
static void too_many(const char *cmd, const char *prefix, int n, int max)
{
    static cli_result r;
    char args[4096], want[256];
    cli_run(&r, tmp, "%s%s", prefix, numbers(args, sizeof args, n));
    snprintf(want, sizeof want, "gonio %s: too many arguments (at most %d; gonio %s --help)\n", cmd,
             max, cmd);
    CHECK_MSG(r.status == 2, "%s with %d numbers: exit %d", prefix, n, r.status);
    CHECK_MSG(strcmp(r.err, want) == 0, "%s with %d numbers: stderr '%s'", prefix, n, r.err);
    CHECK(count_lines(r.err) == 1);
}

int main(void)
{
    if (!mkdtemp(tmp))
        return 1;
    too_many("sim", "sim", 9, 8);
    too_many("sim", "sim", 300, 8);
    too_many("sim", "sim --json --", 40, 8);
    too_many("eval", "eval", 9, 8);
    too_many("plan", "plan check", 8, 8);
    too_many("export", "export mountain", 64, 64);
    too_many("show", "show --db x.db", 65, 64);
    too_many("status", "status", 100, 64);

    /* Within the bound the subcommand's own check still speaks. */
    static cli_result r;
    cli_run(&r, tmp, "sim 1 2");
    CHECK(r.status == 2 && strstr(r.err, "gonio sim: unexpected argument") == r.err);
    cli_run(&r, tmp, "eval a b c d e f g");
    CHECK(r.status == 2);

    char cmd[512];
    snprintf(cmd, sizeof cmd, "rm -rf %s", tmp);
    if (system(cmd) != 0)
        fprintf(stderr, "could not remove %s\n", tmp);
    return check_done("test_cli_args");
}
