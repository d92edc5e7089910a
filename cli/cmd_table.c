/* cmd_table.c — `gonio ttree` and `gonio klems`: tabulate a representation (an interpolant
 * file, a Walter fit, or an interpolant built here from Mountain files or a run) into an
 * LBNL/RADIANCE XML file — adaptive tensor trees (TT3 for isotropic data, TT4 otherwise) or
 * Klems Full matrices — one block per component the input holds, none for the others.
 * The file written is read back with the XML reader and scored as a renderer would query
 * it (both argument orders) against held-out samples and, with --truth, exact values;
 * the figures (wall time, peak memory, bytes, errors, albedo) print as text or --json. */
#include "input.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#define DEG (M_PI / 180.0)
#define CLI_CACHE_STEP 1.0 /* degrees between the cached slices of an isotropic interpolant */
#define CLI_CACHE_RES 256  /* Shirley–Chiu cells per side of each cached slice's table */
/* the albedo quadrature's cells per side (midpoint rule on the Shirley–Chiu square): for the
 * source, 128² would cost a quarter but moves walter-iso's R at 85° by 3 % against 256² */
#define CLI_ALBEDO_N 256

/* The XML's: its cells are the square's dyadic cells (equal projected solid angle), so at
 * 2^L² points, one in each finest cell of a depth-L tree, the sum is the tree's own
 * albedo. Toward grazing θi the peak's cells are the finest: walter-iso's TT3 (depth 10)
 * read R(75°) 2.3 % high and R(85°) 2.7 % low at 256²; 512² is within 0.1 % of 1024² at
 * 75° but 12 % off at 85°, 1024² within 0.1 % of 2048². Up to 60° 256² is within 0.1 %. */
static int xml_quad(double theta_i)
{
    return theta_i <= 60 ? 256 : theta_i < 80 ? 512 : 1024;
}
/* an anisotropic interpolant: nodes at the corners of a 32 × 32 grid on the Shirley–Chiu
 * square (the TT4's K = 5 incident cells), tables of 64² cells (1089 · 32 KB = 34 MB):
 * bench_chain --cache2 on aniso, truth R 0.071 against 0.18 for a 16² grid; 128² tables
 * cost 3× the build time for no gain */
/* a TT4 with local refinement and no --max-bytes: capped per component at the size of
 * RADIANCE's t4 -g 5 tree of the exact model (3.0 MB) — a data-driven source rarely meets
 * the default budget, and without a cap the chooser refines toward it without end */
#define CLI_TT4_MAX_BYTES 3000000
#define CLI_CACHE2_NODES 32
#define CLI_CACHE2_RES 64

static const char ttree_usage[] =
    "usage: gonio ttree (INTERP | FIT.json | FILES... | --db DB --run RUN) -o OUT.xml\n"
    "                   [--rank 3|4] [--res K] [--deep K] [--tolerance T] [--budget E]\n"
    "                   [--max-bytes N] [--digits D] [--log-weight W]\n"
    "                   [--parts rf,tf,...] [--name NAME] [--holdout F] [--truth FILE]\n"
    "                   [--no-reciprocal] [--threads N] [--json] [--quiet]\n"
    "  Tabulate a BSDF as adaptive RADIANCE tensor trees in an LBNL WindowElement XML file.\n"
    "  Without --res/--tolerance the depth and merge tolerance are chosen to meet --budget\n"
    "  (relative RMS of the tree against its source, default 0.05) at the smallest size.\n"
    "  --rank R       3 (isotropic) or 4; default from the input's symmetry\n"
    "  --res K        deepest level: 2^K cells per dimension      --tolerance T  merge tolerance\n"
    "  --deep K       refine beyond --res, down to 2^K, only where the lobe is (0: off;\n"
    "                 rank 4 from a fit: default 8, and then --res defaults to 5; rank 4\n"
    "                 from an interpolant: default 0 and --res 6; rank 3: default 0)\n"
    "  --max-bytes N  cap on each component's text (rank 4 with --deep or from an\n"
    "                 interpolant: default 3000000)\n"
    "  --digits D     significant digits of the values, 2-4 (default: 2 for a rank-4 tree\n"
    "                 under a size cap, else 3 for rank 4 and 4 for rank 3)\n"
    "  --log-weight W the weight of the mean squared log error beside the relative one in\n"
    "                 the choice of cells, 0-10 (default 0.05; 0: relative error only)\n"
    "  --parts P      components to write (default: all the input holds): rf rb tf tb\n"
    "  --truth FILE   score the XML against exact values \"ti pi to po bsdf\" (pab-opto angles)\n"
    "  --no-reciprocal  tabulate f(i,o) as is (default: reflection as (f(i,o)+f(o,i))/2)\n";

static const char klems_usage[] =
    "usage: gonio klems (INTERP | FIT.json | FILES... | --db DB --run RUN) -o OUT.xml\n"
    "                   [--basis full|half|quarter] [--samples N] [--parts rf,tf,...]\n"
    "                   [--name NAME] [--holdout F] [--truth FILE] [--threads N] [--json] "
    "[--quiet]\n"
    "  Tabulate a BSDF as Klems matrices (145 x 145 for the full basis) in an LBNL\n"
    "  WindowElement XML file that validates against the LBNL BSDF schema 1.7.7; each patch\n"
    "  pair is the mean of about N stratified direction pairs (default 1024: 2 x 2 incident\n"
    "  x 17 x 17 outgoing points a patch).\n";

typedef struct input {
    gn_repr r;
    gn_fit_data d;
    int have_data;
} input;

/* The representation to tabulate: one stored file, or an interpolant built from data. */
static int open_input(const char *db, long long run, const char **pos, int npos, double hold,
                      int quiet, input *in, gn_err *e)
{
    memset(in, 0, sizeof *in);
    if (!db && npos == 1 && cli_is_repr(pos[0]))
        return gn_repr_open(pos[0], &in->r, e);
    int rc = cli_load_data(db, run, pos, npos, hold, &in->d, e);
    if (rc)
        return rc;
    in->have_data = 1;
    gn_interp_opts io;
    gn_interp_opts_default(&io);
    io.progress = cli_progress(quiet);
    io.progress_ctx = "interp";
    rc = gn_interp_build(&in->d, &io, &in->r.ip, NULL, e);
    if (rc)
        return rc;
    in->r.kind = GN_REPR_INTERP;
    in->r.parts = gn_interp_parts(in->r.ip);
    in->r.isotropic = gn_interp_symmetry(in->r.ip) == GN_SYM_ISO;
    return 0;
}

static void close_input(input *in)
{
    gn_repr_close(&in->r);
    if (in->have_data)
        gn_fit_data_free(&in->d);
}

/* "rf,tf" → part bits; 0 on a bad name. */
static unsigned parse_parts(const char *s)
{
    unsigned m = 0;
    while (*s) {
        int k;
        for (k = 0; k < 4; k++)
            if (strncmp(s, gn_part_name((gn_part)k), 2) == 0 && (s[2] == ',' || !s[2]))
                break;
        if (k == 4)
            return 0;
        m |= 1u << k;
        s += 2;
        if (*s == ',')
            s++;
    }
    return m;
}

static void tree_progress(void *ctx, double frac)
{
    fprintf(stderr, "\rgonio ttree: %-4s %3.0f%%", (const char *)ctx, 100.0 * frac);
    fflush(stderr);
}

/* Albedo of source and XML at the incidences of a list (pab-opto θ, φ = 0). cached: when
 * not NULL, the source is read through it (the slice cache the tree was built from, in
 * the frame rotated by rot_deg about z: i is turned into it) — the interpolant's own
 * slices cost a displacement interpolation per reflection value. */
static json_t *albedo_json(gn_repr *src_r, const gn_bsdf_src *cached, double rot_deg,
                           gn_repr *xml_r, unsigned parts, int nthreads)
{
    json_t *a = json_array();
    static const double th[] = {0, 15, 30, 45, 60, 75, 85, 89};
    enum { NT = sizeof th / sizeof th[0] };
    gn_bsdf_src s1, s2;
    if (cached)
        s1 = *cached;
    else
        gn_repr_src(src_r, 0, &s1);
    gn_repr_src(xml_r, 0, &s2);
    double rc = cos(rot_deg * M_PI / 180), rs = sin(rot_deg * M_PI / 180);
    /* jobs 0 … NT−1 the source, NT … 2·NT−1 the XML */
    const gn_bsdf_src *srcs[2 * NT];
    double dirs[2 * NT][3], R[2 * NT], T[2 * NT];
    for (int k = 0; k < NT; k++) {
        double *i = dirs[NT + k], *is = dirs[k];
        gn_dir_from_pab(th[k], 0, i);
        is[0] = cached ? rc * i[0] - rs * i[1] : i[0];
        is[1] = cached ? rs * i[0] + rc * i[1] : i[1];
        is[2] = i[2];
        srcs[k] = &s1;
        srcs[NT + k] = &s2;
    }
    gn_src_albedo_many(NT, srcs, (const double(*)[3])dirs, CLI_ALBEDO_N, nthreads, R, T);
    /* the XML: 256² to θi 60°, then finer (th[] ascending: three runs of incidences) */
    for (int k0 = 0; k0 < NT;) {
        int q = xml_quad(th[k0]), k1 = k0;
        while (k1 < NT && xml_quad(th[k1]) == q)
            k1++;
        gn_src_albedo_many(k1 - k0, srcs + NT + k0, (const double(*)[3])(dirs + NT + k0), q,
                           nthreads, R + NT + k0, T + NT + k0);
        k0 = k1;
    }
    for (int k = 0; k < NT; k++) {
        json_t *o =
            json_pack("{s:f,s:f,s:f}", "theta_i", th[k], "R_source", R[k], "R_xml", R[NT + k]);
        if (parts & ((1u << GN_PART_TF) | (1u << GN_PART_TB))) {
            json_object_set_new(o, "T_source", json_real(T[k]));
            json_object_set_new(o, "T_xml", json_real(T[NT + k]));
        }
        json_array_append_new(a, o);
    }
    return a;
}

/* The incidences of albedo_json's list (front side) where the XML reflects and transmits
 * more than it receives (R + T > 1 + 1e-3, the quadrature's own error well below that), as
 * {"theta_i", "R_xml", "T_xml", "R_source", "T_source"}; one line on stderr unless quiet.
 * For an interpolant a gain comes from extrapolation: beyond the measured θi, or the BSDF
 * beyond the data's most grazing θo, which reciprocity brings into grazing incidences. */
static json_t *energy_gain(json_t *alb, const char *cmd, const char *out, int quiet)
{
    json_t *g = json_array();
    size_t k;
    json_t *a;
    double worst = 0;
    char at[256] = "";
    size_t n = 0;
    json_array_foreach(alb, k, a)
    {
        double R = json_real_value(json_object_get(a, "R_xml"));
        double T = json_real_value(json_object_get(a, "T_xml")); /* 0 when absent */
        if (!(R + T > 1 + 1e-3))
            continue;
        json_array_append(g, a);
        if (n < sizeof at)
            n += (size_t)snprintf(at + n, sizeof at - n, "%s%.0f", n ? ", " : "",
                                  json_real_value(json_object_get(a, "theta_i")));
        worst = R + T > worst ? R + T : worst;
    }
    if (json_array_size(g) && !quiet)
        fprintf(stderr,
                "gonio %s: warning: %s gains energy at θi %s°: R + T up to %.3f, more light "
                "out than in (\"energy_gain\" in --json)\n",
                cmd, out, at, worst);
    return g;
}

/* The incidences of albedo_json's list where the file's R or T differs from its source's
 * by more than 2 % (of a source value of at least 0.01: a component that small is left
 * alone), as {"theta_i", "part" ("R" or "T"), "source", "xml", "rel"}; one line on stderr
 * unless quiet, naming the worst. A tree's cell holds the mean over its incident interval
 * (the TT3's intervals are halvings of 0.5 − 0.5 sin θi, wide near grazing), a Klems
 * patch over its patch, so where R(θi)/T(θi) changes fast the file reads the interval's
 * mean: a larger byte bound or a lower budget makes the intervals finer. */
static json_t *albedo_off(json_t *alb, const char *cmd, const char *out, int quiet)
{
    json_t *g = json_array();
    size_t k;
    json_t *a;
    double worst = 0, worst_th = 0;
    const char *worst_part = "R";
    json_array_foreach(alb, k, a)
    {
        static const char *const part[2] = {"R", "T"};
        for (int p = 0; p < 2; p++) {
            char ks[16], kx[16];
            snprintf(ks, sizeof ks, "%s_source", part[p]);
            snprintf(kx, sizeof kx, "%s_xml", part[p]);
            json_t *js = json_object_get(a, ks), *jx = json_object_get(a, kx);
            if (!js || !jx)
                continue;
            double src = json_real_value(js), x = json_real_value(jx);
            if (!(src >= 0.01) || !(fabs(x / src - 1) > 0.02))
                continue;
            double th = json_real_value(json_object_get(a, "theta_i")), rel = x / src - 1;
            json_array_append_new(g, json_pack("{s:f,s:s,s:f,s:f,s:f}", "theta_i", th, "part",
                                               part[p], "source", src, "xml", x, "rel", rel));
            if (fabs(rel) > fabs(worst))
                worst = rel, worst_th = th, worst_part = part[p];
        }
    }
    int tree = strcmp(cmd, "klems") != 0;
    if (json_array_size(g) && !quiet)
        fprintf(stderr,
                "gonio %s: note: %s differs from its source's R(θi)/T(θi) by more than 2 %% at "
                "%zu of the listed incidences, most at %s(%.0f°): %+.1f %% (%s; \"albedo_off\" "
                "in --json)\n",
                cmd, out, json_array_size(g), worst_part, worst_th, 100 * worst,
                tree ? "a cell holds the mean over its incident interval: a larger --max-bytes "
                       "or a lower --budget makes the intervals finer"
                     : "a Klems patch holds the mean over its incident patch");
    return g;
}

static int run_table(int argc, char **argv, int klems)
{
    const char *cmd = klems ? "klems" : "ttree";
    const char *usage = klems ? klems_usage : ttree_usage;
    const char *db = NULL, *run_s = NULL, *out = NULL, *rank_s = NULL, *res_s = NULL;
    const char *tol_s = NULL, *bud_s = NULL, *maxb_s = NULL, *parts_s = NULL, *name = NULL;
    const char *hold_s = NULL, *truth_p = NULL, *threads = NULL, *basis_s = NULL, *ns_s = NULL;
    const char *deep_s = NULL, *dig_s = NULL, *lw_s = NULL;
    int json = 0, quiet = 0, norecip = 0;
    cli_opt opts[] = {CLI_FLAG("no-reciprocal", &norecip),
                      CLI_VAL("db", &db),
                      CLI_VAL("run", &run_s),
                      CLI_VAL("o", &out),
                      CLI_VAL("out", &out),
                      CLI_VAL("rank", &rank_s),
                      CLI_VAL("res", &res_s),
                      CLI_VAL("tolerance", &tol_s),
                      CLI_VAL("budget", &bud_s),
                      CLI_VAL("max-bytes", &maxb_s),
                      CLI_VAL("parts", &parts_s),
                      CLI_VAL("name", &name),
                      CLI_VAL("holdout", &hold_s),
                      CLI_VAL("truth", &truth_p),
                      CLI_VAL("threads", &threads),
                      CLI_VAL("basis", &basis_s),
                      CLI_VAL("samples", &ns_s),
                      CLI_FLAG("json", &json),
                      CLI_FLAG("quiet", &quiet),
                      CLI_VAL("deep", &deep_s),
                      CLI_VAL("digits", &dig_s),
                      CLI_VAL("log-weight", &lw_s)};
    size_t nopts = sizeof opts / sizeof opts[0];
    const char **pos = malloc((size_t)(argc + 1) * sizeof *pos);
    if (!pos)
        return CLI_FAIL;
    int npos = 0;
    int rc = cli_parse(argc, argv, 2, opts, nopts, pos, argc, &npos, usage);
    if (rc) {
        free(pos);
        return rc;
    }
    gn_err e;
    gn_err_clear(&e);
    double hold = 0.1, th = 0, rank = 0, res = 0, tol = -1, bud = 0.05, maxb = 0,
           ns = GN_KLEMS_SAMPLES;
    double deep = -1, dig = 0, lw = 0;
    long long run = 0;
    unsigned want = 0xF;
    gn_klems_basis basis;
    const char *bad = NULL;
    char msg[256];
    if (db && (!run_s || cli_run_id(run_s, &run)))
        bad = "--db needs --run RUN (a positive integer)";
    else if (!db && run_s)
        bad = "--run needs --db DB";
    else if (db && npos)
        bad = "give --db/--run or an input file, not both";
    else if (!db && !npos)
        bad = "no input: INTERP, FIT.json, Mountain files or --db DB --run RUN";
    else if (!out)
        bad = "-o OUT.xml is required";
    else if (!*out)
        bad = "-o: empty file name";
    else if (cli_opt_num("holdout", hold_s, 0, 0.9, 0, &hold, msg, sizeof msg) ||
             cli_opt_num("threads", threads, 1, 8, 1, &th, msg, sizeof msg) ||
             cli_opt_num("rank", rank_s, 3, 4, 1, &rank, msg, sizeof msg) ||
             cli_opt_num("res", res_s, 1, 12, 1, &res, msg, sizeof msg) ||
             cli_opt_num("tolerance", tol_s, 0, 10, 0, &tol, msg, sizeof msg) ||
             cli_opt_num("budget", bud_s, 1e-4, 1, 0, &bud, msg, sizeof msg) ||
             cli_opt_num("max-bytes", maxb_s, 1, 1e12, 1, &maxb, msg, sizeof msg) ||
             cli_opt_num("samples", ns_s, 1, 65536, 1, &ns, msg, sizeof msg) ||
             cli_opt_num("deep", deep_s, 0, 12, 1, &deep, msg, sizeof msg) ||
             cli_opt_num("digits", dig_s, 2, 4, 1, &dig, msg, sizeof msg) ||
             cli_opt_num("log-weight", lw_s, 0, 10, 0, &lw, msg, sizeof msg))
        bad = msg;
    else if (cli_files_ok(out, pos, npos, truth_p, msg, sizeof msg))
        bad = msg;
    else if (res_s && deep > 0 && deep <= res)
        bad = "--deep K refines below --res: give 0 (off) or a K deeper than --res";
    else if (parts_s && !(want = parse_parts(parts_s)))
        bad = "--parts: a comma-separated list of rf, rb, tf, tb";
    else if (klems && (rank_s || res_s || tol_s || bud_s || maxb_s || deep_s || dig_s || lw_s))
        bad = "--rank, --res, --deep, --digits, --tolerance, --budget, --max-bytes, --log-weight "
              "are gonio ttree options";
    else if (klems && norecip)
        bad = "--no-reciprocal is a gonio ttree option";
    else if (!klems && (basis_s || ns_s))
        bad = "--basis and --samples are gonio klems options";
    if (!bad && klems) {
        char full[64];
        snprintf(full, sizeof full, "LBNL/Klems %s",
                 !basis_s || !strcmp(basis_s, "full") ? "Full"
                 : !strcmp(basis_s, "half")           ? "Half"
                 : !strcmp(basis_s, "quarter")        ? "Quarter"
                                                      : "?");
        if (gn_klems_basis_named(full, &basis, &e))
            bad = "--basis: full, half or quarter";
    }
    if (bad) {
        free(pos);
        return cli_usage(cmd, usage, bad);
    }

    /* the named files before the build: a missing --truth must not cost an interpolant */
    struct stat osb;
    if (!cli_out_ok(out, &e) && stat(out, &osb) == 0 && !S_ISREG(osb.st_mode))
        gn_err_set(&e, GN_EINVAL,
                   "%s: not a regular file: gonio %s reads its output back to score it", out, cmd);
    if (e.code || (truth_p && cli_readable(truth_p, &e)) ||
        (npos == 1 && cli_readable(pos[0], &e))) {
        free(pos);
        return cli_fail(cmd, &e);
    }
    double t0 = cli_wall();
    input in;
    gn_truth truth = {0};
    rc = open_input(db, run, pos, npos, hold, quiet, &in, &e);
    free(pos);
    if (!rc && truth_p)
        rc = gn_truth_load(truth_p, &truth, &e);
    unsigned parts = in.r.parts & want;
    if (!rc && !parts)
        rc = gn_err_set(&e, GN_EINVAL, "the input holds none of the requested components");
    if (!rc && !klems && rank == 3 && !in.r.isotropic)
        rc = gn_err_set(&e, GN_EINVAL, "--rank 3 needs isotropic data; this input is not");
    double t_in = cli_wall() - t0;
    int rk = rank ? (int)rank : in.r.isotropic ? 3 : 4;
    gn_bxml x;
    gn_bxml_init(&x, klems ? GN_BXML_KLEMS : rk == 3 ? GN_BXML_TT3 : GN_BXML_TT4);
    snprintf(x.name, sizeof x.name, "%s", name ? name : "gonio");
    snprintf(x.manufacturer, sizeof x.manufacturer, "gonio");
    snprintf(x.device_type, sizeof x.device_type, "Other");
    json_t *jparts = json_object();
    gn_bsdf_src src;
    gn_repr_src(&in.r, 90, &src); /* RADIANCE's frame, upphi 0 */
    double t1 = cli_wall();
    /* An isotropic interpolant is read through a slice cache (post/srccache.c). */
    gn_src_cache *cache = NULL;
    unsigned sides = ((parts & ((1u << GN_PART_RF) | (1u << GN_PART_TF))) ? 1u : 0u) |
                     ((parts & ((1u << GN_PART_RB) | (1u << GN_PART_TB))) ? 2u : 0u);
    if (!rc && in.r.kind == GN_REPR_INTERP && in.r.isotropic) {
        rc = gn_src_cache_new(&src, CLI_CACHE_STEP, CLI_CACHE_RES, sides, (int)th, &cache, &e);
        if (!rc)
            gn_src_cache_src(cache, &src);
    }
    /* an anisotropic one through the 2-D slice cache (post/srccache2.c) */
    gn_src_cache2 *cache2 = NULL;
    if (!rc && !klems && in.r.kind == GN_REPR_INTERP && !in.r.isotropic) {
        rc = gn_src_cache2_new(&src, CLI_CACHE2_NODES, CLI_CACHE2_RES, sides, 0, (int)th, &cache2,
                               &e);
        if (!rc)
            gn_src_cache2_src(cache2, &src);
    }
    /* the tree components: options per part, then built side by side (gn_ttree_build_parts) */
    gn_ttree_opts tos[4];
    gn_ttree_stats tss[4];
    gn_ttree *tts[4];
    gn_part tps[4];
    int ntp = 0;
    for (int p = 0; p < 4 && !rc; p++) {
        if (!(parts & (1u << p)))
            continue;
        const char *pn = gn_part_name((gn_part)p);
        if (klems) {
            rc = gn_klems_build(&x.kl[p], (gn_part)p, &src, &basis, (int)ns, (int)th, &e);
            if (!rc) {
                json_object_set_new(
                    jparts, pn, json_pack("{s:s,s:i}", "basis", basis.name, "samples", (int)ns));
                x.has[p] = 1;
            }
            continue;
        }
        gn_ttree_opts *to = &tos[ntp];
        gn_ttree_opts_default(to);
        to->rank = rk;
        to->max_lg = (int)res;
        /* TT4 defaults. A model's narrow peak (a fit): local refinement to 2^8 from a 2^5
         * grid (bench_ttree, exact GGX: 0.23 held-out at 3 MB against 0.65 for a plain 2^6
         * tree of 2.3 MB). An interpolant, whose lobes are no narrower than its quadtree
         * leaves: a plain 2^6 grid pruned to the same 3 MB (aniso: 0.221 / 0.230 in the
         * two orders at 2.93 MB and 43 s CPU, against 0.232 / 0.238 and 143 s refined). */
        int tt4_plain = rk == 4 && in.r.kind == GN_REPR_INTERP && deep < 0;
        to->deep_lg = deep >= 0 ? (int)deep : rk == 4 && !tt4_plain ? 8 : 0;
        if (rk == 4 && !res_s && to->deep_lg > 5)
            to->max_lg = 5;
        if (tt4_plain && !res_s)
            to->max_lg = 6;
        to->tolerance = tol;
        to->error_budget = bud;
        to->max_bytes = (size_t)maxb;
        if (rk == 4 && !maxb_s && (to->deep_lg > to->max_lg || tt4_plain))
            to->max_bytes = CLI_TT4_MAX_BYTES;
        /* a size-bounded TT4 keeps 2 significant digits (quantisation ≤ 5 %, about 1.3 %
         * RMS) and spends the bytes on cells: bench_ttree row 12 vs 16, exact aniso GGX at
         * 3 MB, held-out 0.219 against 0.223 with 3 digits */
        to->digits = dig_s ? (int)dig : rk == 4 && to->max_bytes ? 2 : 0;
        if (lw_s)
            to->log_weight = lw;
        to->nthreads = (int)th;
        to->reciprocal = !norecip;
        /* the interpolant's reflection is reciprocal itself: no second evaluation */
        to->src_reciprocal = in.r.kind == GN_REPR_INTERP;
        if (!quiet && cli_progress(0) && ntp == 0) { /* the first component's progress */
            to->progress = tree_progress;
            to->progress_ctx = (void *)pn;
        }
        memset(&tss[ntp], 0, sizeof tss[ntp]);
        tts[ntp] = &x.tt[p];
        tps[ntp++] = (gn_part)p;
    }
    /* side by side unless one thread was asked for */
    if (!rc && ntp)
        rc = gn_ttree_build_parts(ntp, tts, tps, &src, tos, tss, th != 1, &e);
    if (ntp && tos[0].progress)
        fputc('\n', stderr);
    for (int k = 0; k < ntp && !rc; k++) {
        const gn_ttree_stats *ts = &tss[k];
        const char *pn = gn_part_name(tps[k]);
        json_object_set_new(
            jparts, pn,
            json_pack("{s:i,s:i,s:f,s:f,s:I,s:I,s:I,s:f,s:f,s:f,s:I,s:b}", "max_lg", ts->max_lg,
                      "digits",
                      tos[k].digits ? tos[k].digits
                      : rk == 4     ? 3
                                    : 4,
                      "log_weight", tos[k].log_weight, "tolerance", ts->tolerance, "nodes",
                      (json_int_t)ts->nodes, "leaves", (json_int_t)ts->leaves, "values",
                      (json_int_t)ts->values, "est_rel_rms", ts->est_rel_rms, "reciprocity_gap",
                      ts->recip_gap, "seconds", ts->seconds, "text_bytes",
                      (json_int_t)ts->text_bytes, "master_capped", ts->master_capped));
        if (ts->master_capped && !quiet)
            fprintf(stderr,
                    "gonio ttree: %s: the sampling tree reached its memory bound (%zu "
                    "nodes); the tree is refined unevenly — give --max-bytes or --res\n",
                    pn, tos[k].max_master_nodes);
        x.has[tps[k]] = 1;
    }
    double t_build = cli_wall() - t1;
    long long bytes = 0;
    /* written beside OUT and renamed over it once read back whole */
    char *tmp = rc ? NULL : gn_out_begin(out, &e);
    if (!rc && !tmp)
        rc = e.code ? e.code : GN_EIO;
    gn_err we; /* the write's and the read-back's own messages name tmp: reworded */
    gn_err_clear(&we);
    if (!rc && (rc = gn_bxml_write(&x, tmp, &bytes, &we)))
        gn_err_set(&e, rc, "%s: not written (%s); an older file there is unchanged", out, we.msg);
    gn_bxml_free(&x);
    long rss = cli_peak_rss_kb();
    gn_repr xr;
    memset(&xr, 0, sizeof xr);
    if (!rc && (rc = gn_repr_open(tmp, &xr, &we)))
        gn_err_set(&e, rc, "%s: the file written does not read back (%s); not kept", out, we.msg);
    if (tmp && gn_out_commit(tmp, out, !rc, rc ? NULL : &e) && !rc) {
        gn_repr_close(&xr);
        rc = e.code ? e.code : GN_EIO;
    }
    if (rc) {
        json_decref(jparts);
        gn_src_cache_free(cache);
        gn_src_cache2_free(cache2);
        gn_truth_free(&truth);
        close_input(&in);
        return cli_fail(cmd, &e);
    }
    gn_bsdf_src xs;
    gn_repr_src(&xr, 0, &xs);
    json_t *errs =
        cli_errors_json(&xs, xr.parts, in.have_data ? &in.d : NULL, truth_p ? &truth : NULL, 1);
    /* the cache holds the front side when a front part was asked for */
    double t_alb = cli_wall();
    json_t *alb = albedo_json(&in.r, (cache || cache2) && (sides & 1u) ? &src : NULL, 90, &xr,
                              xr.parts, (int)th);
    t_alb = cli_wall() - t_alb;
    gn_src_cache_free(cache);
    gn_src_cache2_free(cache2);
    json_t *o = json_object();
    json_object_set_new(o, "xml", json_string(out));
    json_object_set_new(o, "kind",
                        json_string(klems     ? "klems"
                                    : rk == 3 ? "TensorTree3"
                                              : "TensorTree4"));
    json_object_set_new(o, "source", json_string(gn_repr_kind_name(in.r.kind)));
    json_object_set_new(o, "parts", jparts);
    json_object_set_new(o, "input_s", json_real(t_in));
    json_object_set_new(o, "wall_s", json_real(t_build));
    json_object_set_new(o, "albedo_s", json_real(t_alb));
    json_object_set_new(o, "peak_memory_kb", json_integer(rss));
    json_object_set_new(o, "bytes", json_integer(bytes));
    json_object_set_new(o, "errors", errs);
    json_object_set_new(o, "albedo", alb);
    json_object_set_new(o, "energy_gain", energy_gain(alb, cmd, out, quiet));
    json_object_set_new(o, "albedo_off", albedo_off(alb, cmd, out, quiet));
    if (json) {
        char *s = json_dumps(o, JSON_INDENT(1) | JSON_REAL_PRECISION(6));
        printf("%s\n", s);
        free(s);
    } else {
        printf("%s %s: %s, %lld bytes, built in %.2f s (input %.2f s), peak memory %ld MB\n", cmd,
               out, json_string_value(json_object_get(o, "kind")), bytes, t_build, t_in,
               rss / 1024);
        const char *pn;
        json_t *pj;
        json_object_foreach(jparts, pn, pj)
        {
            if (klems)
                continue;
            printf("%s: 2^%lld per dimension at the deepest, tolerance %.3g, %lld leaves, "
                   "tree vs source rel-RMS %.3g\n",
                   pn, (long long)json_integer_value(json_object_get(pj, "max_lg")),
                   json_real_value(json_object_get(pj, "tolerance")),
                   (long long)json_integer_value(json_object_get(pj, "leaves")),
                   json_real_value(json_object_get(pj, "est_rel_rms")));
        }
        cli_errors_print(errs);
        size_t k;
        json_t *a;
        json_array_foreach(alb, k, a)
        {
            printf("theta_i %4.0f  R source %.4f xml %.4f",
                   json_real_value(json_object_get(a, "theta_i")),
                   json_real_value(json_object_get(a, "R_source")),
                   json_real_value(json_object_get(a, "R_xml")));
            if (json_object_get(a, "T_source"))
                printf("   T source %.4f xml %.4f", json_real_value(json_object_get(a, "T_source")),
                       json_real_value(json_object_get(a, "T_xml")));
            printf("\n");
        }
    }
    json_decref(o);
    gn_repr_close(&xr);
    gn_truth_free(&truth);
    close_input(&in);
    return CLI_OK;
}

int cmd_ttree(int argc, char **argv)
{
    return run_table(argc, argv, 0);
}

int cmd_klems(int argc, char **argv)
{
    return run_table(argc, argv, 1);
}
