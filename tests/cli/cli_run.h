/* cli_run.h — running the real gonio binary from a test: exit status, stdout and stderr
 * captured to files in a scratch directory. */
#ifndef GN_CLI_RUN_H
#define GN_CLI_RUN_H

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>

typedef struct cli_result {
    int status; /* exit code, or -1 if it did not exit normally */
    char out[65536];
    char err[8192];
} cli_result;

static void slurp(const char *path, char *buf, size_t n)
{
    buf[0] = 0;
    FILE *f = fopen(path, "r");
    if (!f)
        return;
    size_t got = fread(buf, 1, n - 1, f);
    buf[got] = 0;
    fclose(f);
}

/* Run "gonio ARGS" (a shell-quoted argument string) with outputs captured in tmp. */
static void cli_run(cli_result *r, const char *tmp, const char *fmt, ...)
{
    char args[8192], cmd[16384], o[512], e[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(args, sizeof args, fmt, ap);
    va_end(ap);
    snprintf(o, sizeof o, "%s/cli.out", tmp);
    snprintf(e, sizeof e, "%s/cli.err", tmp);
    snprintf(cmd, sizeof cmd, "%s/cli/gonio %s >%s 2>%s", GN_BINARY_DIR, args, o, e);
    int st = system(cmd);
    r->status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    slurp(o, r->out, sizeof r->out);
    slurp(e, r->err, sizeof r->err);
}

#endif
