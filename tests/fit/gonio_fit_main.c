/* gonio_fit_main.c — test-only entry point of a private gonio binary (gonio_fit_test) that
 * has the fit module's subcommands; cli/main.c gains the same two table entries when the
 * lead wires them in. */
#include "cli.h"

#include <stdio.h>
#include <string.h>

int cmd_fit(int argc, char **argv);
int cmd_eval(int argc, char **argv);

int main(int argc, char **argv)
{
    if (argc < 2) {
        fprintf(stderr, "usage: gonio_fit_test fit|eval|import ARGS...\n");
        return CLI_USAGE;
    }
    int rc;
    if (strcmp(argv[1], "fit") == 0)
        rc = cmd_fit(argc, argv);
    else if (strcmp(argv[1], "eval") == 0)
        rc = cmd_eval(argc, argv);
    else if (strcmp(argv[1], "import") == 0)
        rc = cmd_import(argc, argv);
    else {
        fprintf(stderr, "gonio: unknown command '%s'\n", argv[1]);
        return CLI_USAGE;
    }
    return rc == CLI_HELP ? 0 : rc;
}
