/* cmd_plan.c — `gonio plan check PLAN`: compile a measurement plan against the kinematic
 * model and report its duration, samples, travel, darks/references, the saving of the
 * optimised order over the literal one, and every problem with its JSON path. */
#include "cli.h"
#include "daemon.h"
#include "sim.h"

#include <jansson.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char usage_text[] =
    "usage: gonio plan check PLAN [--instrument INI] [--json]\n"
    "  Compile PLAN (JSON) against the instrument's kinematic model (built in, or the\n"
    "  plan's \"instrument\" file, or --instrument) and print: duration, samples, travel\n"
    "  per axis, darks and references, the time the optimised order saves over the\n"
    "  plan's literal order, and every limit, collision or reachability problem with\n"
    "  its JSON path. Exit 1 if the plan cannot run.\n";

static void hms(char *buf, size_t n, double s)
{
    long t = (long)(s + 0.5);
    snprintf(buf, n, "%ldh%02ldm%02lds", t / 3600, t / 60 % 60, t % 60);
}

int cmd_plan(int argc, char **argv)
{
    const char *instrument = NULL;
    int json = 0;
    cli_opt opts[] = {CLI_VAL("instrument", &instrument), CLI_FLAG("json", &json)};
    const char *pos[8];
    int npos = 0;
    int rc = cli_parse(argc, argv, 2, opts, 2, pos, 8, &npos, usage_text);
    if (rc)
        return rc;
    if (npos != 2 || strcmp(pos[0], "check") != 0)
        return cli_usage("plan", usage_text, "expected: plan check PLAN");
    gn_err e;
    gn_err_clear(&e);
    gn_plan plan;
    gn_program prog;
    gn_sim_config cfg;
    gn_sim_config_default(&cfg);
    if ((rc = gn_plan_load(&plan, pos[1], &e)))
        return cli_fail("plan", &e);
    /* The instrument file is the one goniod and gonio sim read: its [sample] section is
     * checked the same way (the kinematic model does not use it). */
    const char *ini = instrument ? instrument : plan.instrument[0] ? plan.instrument : NULL;
    gn_sim_sample *sample = gn_sim_sample_new();
    if (!sample) {
        gn_plan_free(&plan);
        gn_err_set(&e, GN_ENOMEM, "out of memory");
        return cli_fail("plan", &e);
    }
    gn_err se;
    gn_err_clear(&se);
    if (ini && (rc = gn_sim_config_load(&cfg, ini, gn_sim_sample_kv, sample, &se)) == 0 &&
        (rc = gn_sim_sample_ready(sample, &se)))
        gn_err_set(&e, rc, "%s: [sample]: %s", ini, se.msg);
    else if (rc && !instrument) /* the plan named it: say where */
        gn_err_set(&e, rc, "%s: $.instrument: %s", pos[1], se.msg);
    else if (rc)
        gn_err_set(&e, rc, "%s", se.msg);
    if (rc || (rc = gn_plan_compile(&plan, &cfg.model, &prog, &e))) {
        gn_sim_sample_free(sample);
        gn_plan_free(&plan);
        return cli_fail("plan", &e);
    }
    gn_sim_sample_free(sample);
    double saving = prog.literal_duration - prog.duration;
    if (json) {
        json_t *travel = json_object(), *probs = json_array();
        for (int k = 0; k < GN_NAXES; k++)
            json_object_set_new(travel, gn_axis_names[k], json_real(prog.travel[k]));
        for (size_t k = 0; k < prog.nproblem; k++)
            json_array_append_new(probs, json_pack("{s:s,s:s,s:b}", "path", prog.problem[k].path,
                                                   "what", prog.problem[k].what, "fatal",
                                                   prog.problem[k].fatal));
        json_t *o = json_pack(
            "{s:s,s:f,s:f,s:f,s:I,s:I,s:I,s:I,s:I,s:I,s:o,s:o,s:s,s:b}", "plan", pos[1],
            "duration_s", prog.duration, "literal_duration_s", prog.literal_duration,
            "saving_s", saving, "samples", (json_int_t)prog.samples, "steps",
            (json_int_t)prog.nstep, "tracks", (json_int_t)prog.ntrack, "scans",
            (json_int_t)prog.nscan, "darks", (json_int_t)prog.ndark, "references",
            (json_int_t)prog.nref, "travel_deg", travel, "problems", probs, "hash", prog.hash,
            "ok", prog.fatal == 0);
        char *txt = json_dumps(o, JSON_COMPACT | JSON_REAL_PRECISION(10));
        puts(txt);
        free(txt);
        json_decref(o);
    } else {
        char d[32], l[32], sv[32];
        hms(d, sizeof d, prog.duration);
        hms(l, sizeof l, prog.literal_duration);
        hms(sv, sizeof sv, saving);
        printf("plan %s (hash %s): sample \"%s\"\n", pos[1], prog.hash, plan.sample_name);
        printf("  duration   %s (%.0f s)\n", d, prog.duration);
        printf("  literal    %s: the optimised order saves %s (%.1f %%)\n", l, sv,
               prog.literal_duration > 0 ? 100 * saving / prog.literal_duration : 0.0);
        printf("  samples    %lld in %zu tracks of %zu scans (%zu incident directions)\n",
               prog.samples, prog.ntrack, prog.nscan, plan.nincident);
        printf("  darks      %zu, references %zu, steps %zu\n", prog.ndark, prog.nref, prog.nstep);
        printf("  travel deg");
        for (int k = 0; k < GN_NAXES; k++)
            printf("  %s %.0f", gn_axis_names[k], prog.travel[k]);
        printf("\n");
        for (size_t k = 0; k < prog.nproblem; k++)
            printf("  %s: %s: %s\n", prog.problem[k].fatal ? "error" : "warning",
                   prog.problem[k].path, prog.problem[k].what);
        if (!prog.nproblem)
            printf("  no problems\n");
    }
    int fatal = prog.fatal;
    if (fatal)
        fprintf(stderr, "gonio plan: %s: %d problem%s stop%s this plan from running\n", pos[1],
                fatal, fatal == 1 ? "" : "s", fatal == 1 ? "s" : "");
    gn_program_free(&prog);
    gn_plan_free(&plan);
    return fatal ? CLI_FAIL : 0;
}
