/* args.c — option parsing and error printing shared by every gonio subcommand. */
#include "cli.h"

#include <errno.h>
#include <math.h>
#include <ctype.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int cli_usage(const char *cmd, const char *usage, const char *msg)
{
    fprintf(stderr, "gonio %s: %s\n%s", cmd, msg, usage);
    return CLI_USAGE;
}

int cli_fail(const char *cmd, const gn_err *e)
{
    fprintf(stderr, "gonio %s: %s\n", cmd, e->msg[0] ? e->msg : gn_strerror(e->code));
    return CLI_FAIL;
}

int cli_parse(int argc, char **argv, int first, const cli_opt *opts, size_t nopts, const char **pos,
              int maxpos, int *npos, const char *usage)
{
    const char *cmd = argv[first - 1];
    *npos = 0;
    int only_pos = 0;
    for (int k = first; k < argc; k++) {
        const char *a = argv[k];
        /* a negative number (an angle such as -90) is an argument: no option starts with a
         * digit or '.' */
        int negnum = a[0] == '-' && (isdigit((unsigned char)a[1]) || a[1] == '.');
        if (only_pos || a[0] != '-' || strcmp(a, "-") == 0 || negnum) {
            if (*npos >= maxpos) {
                fprintf(stderr, "gonio %s: too many arguments (at most %d; gonio %s --help)\n", cmd,
                        maxpos, cmd);
                return CLI_USAGE;
            }
            pos[(*npos)++] = a;
            continue;
        }
        if (strcmp(a, "--") == 0) {
            only_pos = 1;
            continue;
        }
        if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
            fputs(usage, stdout);
            return CLI_HELP;
        }
        const char *name = a + (a[1] == '-' ? 2 : 1);
        const char *eq = strchr(name, '=');
        size_t len = eq ? (size_t)(eq - name) : strlen(name);
        const cli_opt *o = NULL;
        for (size_t j = 0; j < nopts; j++)
            if (strlen(opts[j].name) == len && strncmp(opts[j].name, name, len) == 0)
                o = &opts[j];
        if (!o || (a[1] != '-' && len != 1) || (a[1] == '-' && len == 1)) {
            char msg[256];
            snprintf(msg, sizeof msg, "unknown option '%s'", a);
            return cli_usage(cmd, usage, msg);
        }
        if (o->flag) {
            if (eq) {
                char msg[256];
                snprintf(msg, sizeof msg, "option '--%s' takes no value", o->name);
                return cli_usage(cmd, usage, msg);
            }
            *o->flag = 1;
        } else if (eq || k + 1 < argc) {
            const char *v = eq ? eq + 1 : argv[++k];
            if (o->list) {
                if (*o->nlist >= o->maxlist) {
                    char msg[256];
                    snprintf(msg, sizeof msg, "option '--%s' given more than %d times", o->name,
                             o->maxlist);
                    return cli_usage(cmd, usage, msg);
                }
                o->list[(*o->nlist)++] = v;
            } else {
                *o->val = v;
            }
        } else {
            char msg[256];
            snprintf(msg, sizeof msg, "option '--%s' needs a value", o->name);
            return cli_usage(cmd, usage, msg);
        }
    }
    return CLI_OK;
}

int cli_run_id(const char *s, long long *id)
{
    char *end;
    errno = 0;
    long long v = strtoll(s, &end, 10);
    if (errno || end == s || *end || v <= 0)
        return -1;
    *id = v;
    return 0;
}

void cli_angle_name(char *buf, size_t n, double a, int width)
{
    if (a == floor(a) && fabs(a) < 1e6)
        snprintf(buf, n, "%0*d", width, (int)a);
    else
        gn_fmt_double(buf, n, a);
}

int cli_readable(const char *path, gn_err *e)
{
    FILE *f = gn_fopen_regular(path, e);
    if (!f)
        return e->code ? e->code : GN_EIO;
    fclose(f);
    return 0;
}

int cli_strict_num(const char *s, double *x)
{
    char *end;
    double v = strtod(s, &end);
    if (end == s || *end || isspace((unsigned char)*s) || isnan(v) || strpbrk(s, "xX"))
        return -1;
    *x = v;
    return 0;
}
