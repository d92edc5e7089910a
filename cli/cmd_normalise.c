/* cmd_normalise.c — `gonio normalise RUN --db DB [--json]`: a goniod run's raw detector
 * streams → BSDF streams of the same run (post/post.h has the physics); prints what was
 * written, the references and darks used and the drift of the incident power. */
#include "cli.h"
#include "post.h"

#include <jansson.h>
#include <stdio.h>
#include <stdlib.h>

static const char usage_text[] =
    "usage: gonio normalise RUN --db DB [--json]\n"
    "  Normalise run RUN: subtract the dark of each sample's gain range (interpolated in\n"
    "  time), divide by the incident power from the beam-scan references (interpolated,\n"
    "  following the monitor between them) and by |cos theta_o|; write one BSDF stream\n"
    "  (1/sr, with a per-sample sigma) per raw primary stream. Running it again replaces\n"
    "  the earlier normalised streams. Flagged samples are kept and marked.\n"
    "  --json   print the figures as one JSON object\n";

int cmd_normalise(int argc, char **argv)
{
    const char *db = NULL;
    int json = 0;
    cli_opt opts[] = {CLI_VAL("db", &db), CLI_FLAG("json", &json)};
    const char *pos[1];
    int npos = 0;
    int rc = cli_parse(argc, argv, 2, opts, 2, pos, 1, &npos, usage_text);
    if (rc)
        return rc;
    long long run = 0;
    if (npos != 1 || cli_run_id(pos[0], &run))
        return cli_usage("normalise", usage_text, "expected one run id (a positive integer)");
    if (!db)
        return cli_usage("normalise", usage_text, "--db is required");
    gn_err e;
    gn_err_clear(&e);
    gn_norm_report r;
    if (gn_normalise_path(db, run, &r, &e))
        return cli_fail("normalise", &e);
    if (json) {
        json_t *o = json_pack(
            "{s:I,s:i,s:I,s:I,s:I,s:i,s:i,s:i,s:b,s:f,s:b,s:s,s:i,s:{s:f,s:f},s:s,s:f}", "run",
            (json_int_t)run, "streams", r.streams, "samples", (json_int_t)r.samples, "flagged",
            (json_int_t)r.flagged, "skipped_grazing", (json_int_t)r.skipped_grazing, "references",
            r.references, "darks", r.darks, "dark_gains", r.dark_gains, "monitor", r.monitor,
            "shot", r.shot, "shot_known", r.shot_known, "shot_note",
            r.shot_known ? "from run.meta instrument.shot"
                         : "run.meta has no instrument.shot: shot noise taken as 0",
            "replaced", r.replaced, "drift", "min_rel", r.p_min_rel, "max_rel", r.p_max_rel,
            "single_reading", "not supported (beam-scan references only)", "wall_s", r.seconds);
        char *txt = o ? json_dumps(o, JSON_COMPACT) : NULL;
        json_decref(o);
        if (!txt) {
            gn_err_set(&e, GN_ENOMEM, "%s: cannot encode the report as JSON", db);
            return cli_fail("normalise", &e);
        }
        puts(txt);
        free(txt);
        return CLI_OK;
    }
    printf("run %lld: %d streams, %lld samples (%lld flagged, %lld grazing skipped)\n", run,
           r.streams, (long long)r.samples, (long long)r.flagged, (long long)r.skipped_grazing);
    printf("references %d (beam scans), darks %d steps at %d gain ranges, monitor %s\n",
           r.references, r.darks, r.dark_gains, r.monitor ? "followed" : "not used");
    printf("incident power: min %.6f, max %.6f of its mean (drift %.3f %%)\n", r.p_min_rel,
           r.p_max_rel, 100 * (r.p_max_rel - r.p_min_rel));
    if (!r.shot_known)
        printf("shot noise: run.meta has no instrument.shot, taken as 0\n");
    if (r.replaced)
        printf("replaced %d earlier normalised streams\n", r.replaced);
    printf("wall %.3f s\n", r.seconds);
    return CLI_OK;
}
