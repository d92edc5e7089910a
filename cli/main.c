/* main.c — the gonio command: git-style subcommands, daemon client and offline stages. */
#include "cli.h"

#include <malloc.h>
#include <stdio.h>
#include <string.h>

static const struct {
    const char *name;
    int (*fn)(int argc, char **argv);
    const char *what;
} commands[] = {
    {"submit", cmd_submit, "send a measurement plan to goniod; prints the run id"},
    {"status", cmd_status, "goniod's state, progress and ETA (--watch to follow)"},
    {"pause", cmd_pause, "pause the run (--immediate interrupts the current step)"},
    {"resume", cmd_resume, "resume a paused run (also after a crash)"},
    {"abort", cmd_abort, "stop the run for good (safe state)"},
    {"import", cmd_import, "import measurements into a session database"},
    {"export", cmd_export, "export a run as measurement files"},
    {"runs", cmd_runs, "list the runs (of --db DB, else goniod's)"},
    {"show", cmd_show, "summarise one run: its streams, counts and value ranges"},
    {"sim", cmd_sim, "run standard scans on the simulated instrument, write Mountain files"},
    {"plan", cmd_plan, "plan check PLAN: compile a plan, print duration, samples, problems"},
    {"normalise", cmd_normalise, "normalise a goniod run: raw detector streams to BSDF"},
    {"fit", cmd_fit, "fit a model (walter) to a run or Mountain files"},
    {"process", cmd_process, "run the post stages of a run (normalise, fit, exports), skip unchanged"},
    {"report", cmd_report, "write the error-against-run-time report of a run (HTML, Markdown, PNG plots)"},
    {"interp", cmd_interp, "interpolate measured incidences (Ward-Kurt-Bonneel 2014) into a BSDF"},
    {"ttree", cmd_ttree, "tabulate a BSDF as adaptive RADIANCE tensor trees (LBNL XML)"},
    {"klems", cmd_klems, "tabulate a BSDF as Klems matrices (LBNL XML for WINDOW)"},
    {"eval", cmd_eval, "evaluate a fitted representation at direction pairs"},
    {"replay", cmd_replay, "replay a recorded run: its transcript (--transcript) or its samples as the simulated sample (--sim)"},
};

static void usage(FILE *f)
{
    fprintf(f, "usage: gonio COMMAND [ARGS...]   (gonio COMMAND --help for details)\n\n");
    for (size_t k = 0; k < sizeof commands / sizeof commands[0]; k++)
        fprintf(f, "  %-9s %s\n", commands[k].name, commands[k].what);
}

/* glibc hands blocks above its mmap threshold (128 kB, raised as blocks are freed) to
 * fresh mappings and gives freed heap tops back at once, so every stage that allocates a
 * table per incidence or per tree paid its page faults again (interp walter-iso: 30 000
 * faults, a third of them repeats). Large blocks now come from the heap and freed memory
 * stays for the next one until exit, at some cost in peak RSS (TT3 at 440 kB: 163 MB
 * before, 159–199 MB after; the aniso TT4 94 MB against 88 MB). */
static void keep_heap(void)
{
    mallopt(M_MMAP_THRESHOLD, 256 << 20);
    mallopt(M_TRIM_THRESHOLD, 512 << 20);
}

int main(int argc, char **argv)
{
    keep_heap();
    if (argc < 2) {
        usage(stderr);
        return CLI_USAGE;
    }
    if (strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0 ||
        strcmp(argv[1], "help") == 0) {
        usage(stdout);
        return 0;
    }
    for (size_t k = 0; k < sizeof commands / sizeof commands[0]; k++) {
        if (strcmp(argv[1], commands[k].name) == 0) {
            int rc = commands[k].fn(argc, argv);
            return rc == CLI_HELP ? 0 : rc;
        }
    }
    fprintf(stderr, "gonio: unknown command '%s'\n", argv[1]);
    usage(stderr);
    return CLI_USAGE;
}
