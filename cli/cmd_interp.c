/* cmd_interp.c — `gonio interp (--db DB --run RUN | FILES…) -o INTERP`: build the WKB14
 * interpolant (interp/) from a normalised run or Mountain files, hold a fraction of the
 * samples out, write the interpolant file that `gonio eval`, `gonio ttree` and
 * `gonio klems` read, and print its figures (wall time, peak memory, bytes, lobes, mesh,
 * held-out errors, albedo; --json for all of them as one object). */
#include "input.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

static const char usage_text[] =
    "usage: gonio interp (--db DB --run RUN | FILES...) -o INTERP [--symmetry S]\n"
    "                    [--grazing-cull DEG] [--holdout F] [--truth FILE] [--threads N]\n"
    "                    [--json] [--quiet]\n"
    "  Ward-Kurt-Bonneel 2014 interpolation of the measured incident directions: lobes per\n"
    "  incidence, spherical Delaunay mesh, transport plans, displacement interpolation.\n"
    "  -o, --out F       the interpolant file (binary; gonio eval/ttree/klems read it)\n"
    "  --symmetry S      auto (default), isotropic, quadrilateral, bilateral, up, anisotropic\n"
    "  --grazing-cull D  drop samples with theta_o beyond 90 - D degrees\n"
    "  --holdout F       fraction of samples held out for the error figures (default 0.1)\n"
    "  --truth FILE      also score against exact values \"ti pi to po bsdf\" (truth.txt)\n"
    "  --json            print every figure as one JSON object\n";

int cmd_interp(int argc, char **argv)
{
    const char *db = NULL, *run_s = NULL, *out = NULL, *sym = NULL, *cull = NULL;
    const char *hold_s = NULL, *truth_p = NULL, *threads = NULL;
    int json = 0, quiet = 0;
    cli_opt opts[] = {
        CLI_VAL("db", &db),          CLI_VAL("run", &run_s),     CLI_VAL("o", &out),
        CLI_VAL("out", &out),        CLI_VAL("symmetry", &sym),  CLI_VAL("grazing-cull", &cull),
        CLI_VAL("holdout", &hold_s), CLI_VAL("truth", &truth_p), CLI_VAL("threads", &threads),
        CLI_FLAG("json", &json),     CLI_FLAG("quiet", &quiet)};
    const char **pos = malloc((size_t)(argc + 1) * sizeof *pos);
    if (!pos)
        return CLI_FAIL;
    int npos = 0;
    int rc =
        cli_parse(argc, argv, 2, opts, sizeof opts / sizeof opts[0], pos, argc, &npos, usage_text);
    if (rc) {
        free(pos);
        return rc;
    }
    gn_err e;
    gn_err_clear(&e);
    gn_interp_opts io;
    gn_interp_opts_default(&io);
    double hold = 0.1, th = 0, cu = 0;
    long long run = 0;
    const char *bad = NULL;
    char msg[256];
    if (db && (!run_s || cli_run_id(run_s, &run)))
        bad = "--db needs --run RUN (a positive integer)";
    else if (!db && run_s)
        bad = "--run needs --db DB";
    else if (db && npos)
        bad = "give --db/--run or files, not both";
    else if (!db && !npos)
        bad = "no input: --db DB --run RUN or Mountain files";
    else if (!out)
        bad = "-o INTERP is required";
    else if (!*out)
        bad = "-o: empty file name";
    else if (sym && gn_symmetry_from_name(sym, &io.symmetry, &e))
        bad = "--symmetry: auto, isotropic, quadrilateral, bilateral, up or anisotropic";
    else if (cli_opt_num("holdout", hold_s, 0, 0.9, 0, &hold, msg, sizeof msg) ||
             cli_opt_num("threads", threads, 1, 8, 1, &th, msg, sizeof msg) ||
             cli_opt_num("grazing-cull", cull, 0, 60, 0, &cu, msg, sizeof msg))
        bad = msg;
    else if (cli_files_ok(out, pos, npos, truth_p, msg, sizeof msg))
        bad = msg;
    if (bad) {
        free(pos);
        return cli_usage("interp", usage_text, bad);
    }
    io.nthreads = (int)th;
    io.grazing_cull_deg = cu;
    io.progress = cli_progress(quiet);
    io.progress_ctx = "interp";

    gn_truth truth = {0};
    gn_fit_data d;
    gn_interp *ip = NULL;
    gn_interp_stats st;
    memset(&st, 0, sizeof st);
    if ((truth_p && cli_readable(truth_p, &e)) || cli_out_ok(out, &e)) {
        free(pos);
        return cli_fail("interp", &e);
    }
    double t0 = cli_wall();
    rc = cli_load_data(db, run, pos, npos, hold, &d, &e);
    free(pos);
    if (rc)
        return cli_fail("interp", &e);
    double t_load = cli_wall() - t0;
    if (truth_p)
        rc = gn_truth_load(truth_p, &truth, &e);
    if (!rc)
        rc = gn_interp_build(&d, &io, &ip, &st, &e);
    double t_build = cli_wall() - t0 - t_load;
    if (!rc)
        rc = gn_interp_save(ip, out, &e);
    if (rc) {
        gn_fit_data_free(&d);
        gn_truth_free(&truth);
        gn_interp_free(ip);
        return cli_fail("interp", &e);
    }
    struct stat sb;
    long long bytes = stat(out, &sb) == 0 ? (long long)sb.st_size : -1;
    gn_bsdf_src src;
    gn_interp_src(ip, 0, &src);
    unsigned parts = gn_interp_parts(ip);
    json_t *errs = cli_errors_json(&src, parts, &d, truth_p ? &truth : NULL, 0);
    json_t *o = json_object();
    json_object_set_new(o, "interp", json_string(out));
    json_object_set_new(o, "samples", json_integer((json_int_t)d.n));
    json_object_set_new(o, "symmetry", json_string(gn_symmetry_name(st.symmetry)));
    json_object_set_new(o, "incident", json_integer((json_int_t)st.nincident));
    json_object_set_new(o, "lobes", json_integer((json_int_t)st.nlobes));
    json_object_set_new(o, "mesh",
                        json_pack("{s:I,s:I,s:I}", "vertices", (json_int_t)st.nvertices, "edges",
                                  (json_int_t)st.nedges, "triangles", (json_int_t)st.ntriangles));
    json_object_set_new(o, "theta_i_max", json_real(st.theta_i_max_deg));
    json_object_set_new(o, "synthesized_normal", json_boolean(st.synthesized_normal));
    json_object_set_new(o, "fit_rel_rms", json_real(st.fit_rel_rms));
    json_object_set_new(o, "load_s", json_real(t_load));
    json_object_set_new(o, "wall_s", json_real(t_build));
    json_object_set_new(o, "stage_s",
                        json_pack("{s:f,s:f,s:f}", "lobes", st.seconds_lobes, "mesh",
                                  st.seconds_mesh, "plans", st.seconds_plans));
    json_object_set_new(o, "peak_memory_kb", json_integer(cli_peak_rss_kb()));
    json_object_set_new(o, "bytes", json_integer(bytes));
    json_object_set_new(o, "errors", errs);
    json_t *notes = json_array();
    for (int k = 0; k < st.nnotes; k++)
        json_array_append_new(notes, json_string(st.notes[k]));
    json_object_set_new(o, "notes", notes);
    if (json) {
        char *s = json_dumps(o, JSON_INDENT(1) | JSON_REAL_PRECISION(6));
        printf("%s\n", s);
        free(s);
    } else {
        printf("interpolant %s: %zu samples, %zu incident directions (%s), %zu lobes, "
               "%zu triangles\n",
               out, d.n, st.nincident, gn_symmetry_name(st.symmetry), st.nlobes, st.ntriangles);
        printf("built in %.2f s (load %.2f s), peak memory %ld MB, %lld bytes\n", t_build, t_load,
               cli_peak_rss_kb() / 1024, bytes);
        cli_errors_print(errs);
        for (int k = 0; k < st.nnotes; k++)
            printf("note %s\n", st.notes[k]);
    }
    json_decref(o);
    gn_fit_data_free(&d);
    gn_truth_free(&truth);
    gn_interp_free(ip);
    return CLI_OK;
}
