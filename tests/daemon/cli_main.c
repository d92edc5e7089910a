/* cli_main.c — a test-only front end for cli/cmd_daemon.c (gonio's daemon subcommands)
 * linked against the scripted fake core instead of goniod, so the CLI's replies, exit
 * codes and --watch can be tested without a measurement behind them. */
#include "cli.h"

#include <stdio.h>
#include <string.h>

int main(int argc, char **argv)
{
    static const struct {
        const char *name;
        int (*fn)(int argc, char **argv);
    } commands[] = {{"submit", cmd_submit}, {"status", cmd_status}, {"pause", cmd_pause},
                    {"resume", cmd_resume}, {"abort", cmd_abort},   {"runs", cmd_runs_daemon}};
    if (argc == 2 && strcmp(argv[1], "default-socket") == 0) {
        char buf[4096];
        const char *p = gn_default_socket(buf, sizeof buf);
        puts(p ? p : "(too long)");
        return p ? 0 : 1;
    }
    for (size_t k = 0; argc >= 2 && k < sizeof commands / sizeof commands[0]; k++)
        if (strcmp(argv[1], commands[k].name) == 0) {
            int rc = commands[k].fn(argc, argv);
            return rc == CLI_HELP ? 0 : rc;
        }
    fprintf(stderr, "usage: gonio_daemon_cli submit|status|pause|resume|abort|runs ...\n");
    return CLI_USAGE;
}
