/* cli.h — what the gonio subcommands share: the command table entry, option parsing with
 * the house exit codes (0 ok, 1 failure, 2 usage), and error reporting on one line. */
#ifndef GN_CLI_H
#define GN_CLI_H

#include "base.h"

enum { CLI_OK = 0, CLI_FAIL = 1, CLI_USAGE = 2, CLI_HELP = -1 };

/* One option: "--name" with a value (val != NULL), a flag (flag != NULL), or a
 * repeatable value (list != NULL: each occurrence appended, at most maxlist). Values may
 * be given as "--name V" or "--name=V"; a repeated single-value option keeps the last. */
typedef struct cli_opt {
    const char *name;
    const char **val;
    int *flag;
    const char **list;
    int *nlist;
    int maxlist;
} cli_opt;

#define CLI_VAL(n, p)                                                                              \
    {                                                                                              \
        .name = (n), .val = (p)                                                                    \
    }
#define CLI_FLAG(n, p)                                                                             \
    {                                                                                              \
        .name = (n), .flag = (p)                                                                   \
    }
#define CLI_LIST(n, arr, cnt, max)                                                                 \
    {                                                                                              \
        .name = (n), .list = (arr), .nlist = (cnt), .maxlist = (max)                               \
    }

/* Parse argv[first..argc) into opts (one-letter names are written "-o V", longer ones "--name V")
 * and positional arguments (collected into pos, which has room for maxpos entries). Returns CLI_OK,
 * CLI_USAGE (message printed with the usage text; more than maxpos positionals: one line "too many
 * arguments") or CLI_HELP (usage printed on stdout; the caller exits 0). "--" ends options. */
int cli_parse(int argc, char **argv, int first, const cli_opt *opts, size_t nopts, const char **pos,
              int maxpos, int *npos, const char *usage);

/* Print "gonio CMD: message" on stderr and return CLI_FAIL. */
int cli_fail(const char *cmd, const gn_err *e);

/* Print a usage error "gonio CMD: msg" plus the usage text on stderr; return CLI_USAGE. */
int cli_usage(const char *cmd, const char *usage, const char *msg);

/* An angle for a file name (r_TT_PPP.txt): integers zero-padded to width, others in
 * shortest round-trip form. */
void cli_angle_name(char *buf, size_t n, double a, int width);

/* 0 when path opens for reading as a regular file; else a GN_E code with "path: cannot
 * open: reason" or "path: not a regular file (a directory)" in e — checked before a
 * reader whose own message would be vaguer, or before a long build. */
int cli_readable(const char *path, gn_err *e);

/* Parse a positive run id; 0 on success. */
int cli_run_id(const char *s, long long *id);

/* 0 when s is a number written plainly (strtod's decimal forms: no blanks around it, no
 * hexadecimal, not NaN; ±inf and out-of-range values pass, as ±inf or 0) and *x its value;
 * −1 otherwise. What options and angles a user types are parsed with. */
int cli_strict_num(const char *s, double *x);

int cmd_import(int argc, char **argv);
int cmd_export(int argc, char **argv);
int cmd_runs(int argc, char **argv);
int cmd_show(int argc, char **argv);
int cmd_sim(int argc, char **argv);
int cmd_sim_serve(int argc, char **argv);
int cmd_sim_plan(const char *plan, const char *config, const char *seed, const char *out, int raw,
                 int json);
int cmd_plan(int argc, char **argv);
int cmd_submit(int argc, char **argv);
int cmd_status(int argc, char **argv);
int cmd_pause(int argc, char **argv);
int cmd_resume(int argc, char **argv);
int cmd_abort(int argc, char **argv);
int cmd_runs_daemon(int argc, char **argv);
int cmd_fit(int argc, char **argv);
int cmd_eval(int argc, char **argv);
int cmd_normalise(int argc, char **argv);
int cmd_process(int argc, char **argv);
int cmd_report(int argc, char **argv);
int cmd_interp(int argc, char **argv);
int cmd_ttree(int argc, char **argv);
int cmd_klems(int argc, char **argv);
int cmd_replay(int argc, char **argv);
/* The control socket without --socket (daemon/paths.c): $GONIO_SOCKET, else
 * /run/gonio/goniod.sock (root), else $XDG_RUNTIME_DIR/gonio/goniod.sock or
 * /tmp/gonio-$UID/goniod.sock. */
const char *gn_default_socket(char *buf, size_t n);

#endif
