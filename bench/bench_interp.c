/* bench_interp.c — figures of the WKB14 interpolant (interp/) on a Mountain data folder
 * (every r_*.txt / t_*.txt, with truth.txt and params.json as gen_mountain writes them):
 * wall seconds per stage, peak RSS, lobe and mesh counts, held-out relative and log RMS
 * against truth.txt per part, the same against the exact model of params.json at incident
 * directions that were not measured, directional albedo against gn_walter_albedo, and
 * the speed of eval and of the slice fast path.
 * Usage: bench_interp DIR [nthreads], or bench_interp aniso DIR|FILE.interp [nthreads] [DUMP]:
 * the build (or a saved interpolant) and then only the query speeds (µs per gn_interp_eval
 * and per forward term on random reflection pairs, ms per slice_new, ns per slice_eval),
 * with checksums; DUMP gets every value ("%.17g" a line) for comparing two builds.
 * bench_interp plans FILE.interp: every transport plan of a saved interpolant solved again
 * on one thread (interp/plan.c): CPU seconds in all, the slowest plan, the problem sizes,
 * and the largest relative difference of the optimal cost from the stored plan's. */
#include "internal.h"

#include <dirent.h>
#include <stdint.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* CPU seconds of the process (all threads): on a shared machine a steadier figure than
 * the wall clock; with 2 threads an idle machine's wall is about half of it. */
static double cpu(void)
{
    struct timespec t;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* The interpolation as built, not symmetrised (interp/internal.h; unit vectors): the
 * bench prints its errors next to gn_interp_eval's reciprocal ones. */
double gn_ip_eval_fwd(const gn_interp *ip, const double iu[3], const double ou[3]);

static int cmp_str(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

static double jnum(const char *js, const char *key, double def)
{
    char pat[64];
    snprintf(pat, sizeof pat, "\"%s\"", key);
    const char *p = strstr(js, pat);
    if (!p)
        return def;
    p = strchr(p + strlen(pat), ':');
    return p ? strtod(p + 1, NULL) : def;
}

static int load_truth_model(const char *dir, gn_walter *m)
{
    char path[4200];
    snprintf(path, sizeof path, "%s/params.json", dir);
    FILE *f = fopen(path, "rb");
    if (!f)
        return -1;
    static char js[65536];
    size_t n = fread(js, 1, sizeof js - 1, f);
    fclose(f);
    js[n] = 0;
    gn_walter_params p;
    memset(&p, 0, sizeof p);
    p.model = strstr(js, "\"thin\"")    ? GN_MODEL_THIN
              : strstr(js, "\"aniso\"") ? GN_MODEL_ANISO
                                        : GN_MODEL_WALTER;
    p.kd = jnum(js, "kd", 0);
    p.ksr = jnum(js, "ksr", 0);
    p.f0r = jnum(js, "f0r", 0);
    p.alpha_r = jnum(js, "alpha_r", 0);
    p.alpha_rx = jnum(js, "alpha_rx", p.alpha_r);
    p.alpha_ry = jnum(js, "alpha_ry", p.alpha_r);
    p.kst = jnum(js, "kst", 0);
    p.f0t = jnum(js, "f0t", 0);
    p.alpha_t = jnum(js, "alpha_t", 0);
    p.eta_i = 1;
    p.eta_o = jnum(js, "eta", 1.5);
    p.kdt = jnum(js, "kdt", 0);
    return gn_walter_init(m, &p, NULL);
}

typedef struct acc {
    double se, sy, sl;
    size_t n;
} acc;

static void acc_add(acc *a, double f, double y)
{
    a->se += (f - y) * (f - y);
    a->sy += y * y;
    double l = log((f > 0 ? f : 0) + 1e-3) - log((y > 0 ? y : 0) + 1e-3);
    a->sl += l * l;
    a->n++;
}

static void acc_print(const char *tag, const acc *a)
{
    if (a->n)
        printf("  %-34s n %6zu  rel_rms %.4f  log_rms %.4f\n", tag, a->n, sqrt(a->se / a->sy),
               sqrt(a->sl / (double)a->n));
}

static uint64_t rnd_state(uint64_t *s)
{
    *s = *s * 6364136223846793005ull + 1442695040888963407ull;
    return *s >> 11;
}

/* A direction uniform in solid angle on the front hemisphere up to θ 85°. */
static void rnd_dir(uint64_t *s, double v[3])
{
    double zmin = cos(85 * M_PI / 180);
    double z = zmin + (1 - zmin) * (double)rnd_state(s) * 0x1.0p-53;
    double ph = 2 * M_PI * (double)rnd_state(s) * 0x1.0p-53, r = sqrt(1 - z * z);
    v[0] = r * cos(ph);
    v[1] = r * sin(ph);
    v[2] = z;
}

/* The plans mode (see the header). 0 ok, 1 on failure. */
static int plan_speed(const gn_interp *ip)
{
    double tw = now(), tc = cpu(), worst = 0, dmax = 0, cells = 0;
    size_t np = 0, nmax = 0;
    for (int side = 0; side < 2; side++) {
        const ip_mesh *m = &ip->side[side];
        if (!m->present)
            continue;
        for (size_t k = 0; k < m->ne; k++)
            for (int part = 0; part < 2; part++) {
                const ip_edge *e = &m->e[k];
                const ip_vert *a = &m->v[e->v[0]], *b = &m->v[e->v[1]];
                if (!a->dsf[part].n || !b->dsf[part].n)
                    continue;
                double sa[3], sb[3];
                gn_ip_spec(a->d, part, m->eta, sa);
                gn_ip_spec(b->d, part, m->eta, sb);
                ip_plan p;
                double c0 = cpu();
                if (gn_ip_plan_dsf(&a->dsf[part], &b->dsf[part], sa, sb, &p)) {
                    fprintf(stderr, "bench_interp: plan: out of memory\n");
                    return 1;
                }
                double dc = cpu() - c0;
                if (dc > worst)
                    worst = dc, nmax = a->dsf[part].n * b->dsf[part].n;
                cells += (double)(a->dsf[part].n * b->dsf[part].n);
                double ref = e->p[part].cost, d = fabs(p.cost - ref) / (ref > 0 ? ref : 1);
                if (d > dmax)
                    dmax = d;
                gn_ip_plan_free(&p);
                np++;
            }
    }
    printf("bench_interp plans: %zu plans (%.0f cells) on 1 thread: %.3f s cpu, %.3f s wall; "
           "slowest %.3f s cpu (%zu cells); optimal cost vs stored: max rel diff %.3g\n",
           np, cells, cpu() - tc, now() - tw, worst, nmax, dmax);
    return 0;
}

/* The query speeds of the aniso mode (see the header), values also written to dump. */
static void query_speed(const gn_interp *ip, FILE *dump)
{
    enum { NPAIR = 2000, NSL = 8, NSE = 4096 };
    uint64_t s = 99;
    double sum = 0, sumf = 0, t1 = now(), c1 = cpu();
    for (int k = 0; k < NPAIR; k++) {
        double i[3], o[3];
        rnd_dir(&s, i);
        rnd_dir(&s, o);
        double f = gn_interp_eval(ip, i, o);
        sum += f;
        if (dump)
            fprintf(dump, "%.17g\n", f);
    }
    double te = now() - t1, ce = cpu() - c1;
    s = 99;
    t1 = now();
    for (int k = 0; k < NPAIR; k++) {
        double i[3], o[3];
        rnd_dir(&s, i);
        rnd_dir(&s, o);
        sumf += gn_ip_eval_fwd(ip, i, o);
    }
    double tf = now() - t1;
    printf("  gn_interp_eval: %.1f µs per call (%.1f µs cpu; %d random reflection pairs, sum "
           "%.10g); forward term alone %.1f µs (sum %.10g)\n",
           1e6 * te / NPAIR, 1e6 * ce / NPAIR, NPAIR, sum, 1e6 * tf / NPAIR, sumf);
    gn_bsdf_src src;
    gn_interp_src(ip, 0, &src);
    double tn = 0, tv = 0, ssum = 0, cn = 0, cv = 0;
    for (int k = 0; k < NSL; k++) {
        double i[3];
        rnd_dir(&s, i);
        t1 = now();
        c1 = cpu();
        void *sl = src.slice_new(src.ctx, i);
        tn += now() - t1;
        cn += cpu() - c1;
        if (!sl)
            continue;
        t1 = now();
        c1 = cpu();
        for (int j = 0; j < NSE; j++) {
            double o[3];
            rnd_dir(&s, o);
            double f = src.slice_eval(sl, o);
            ssum += f;
            if (dump)
                fprintf(dump, "%.17g\n", f);
        }
        tv += now() - t1;
        cv += cpu() - c1;
        src.slice_free(sl);
    }
    printf("  slice_new %.2f ms (%.2f ms cpu; mean of %d), slice_eval %.0f ns (%.0f ns cpu; %d "
           "random o each, reflection: the reversed term included; sum %.10g)\n",
           1e3 * tn / NSL, 1e3 * cn / NSL, NSL, 1e9 * tv / (NSL * NSE), 1e9 * cv / (NSL * NSE), NSE,
           ssum);
}

int main(int argc, char **argv)
{
    if (argc == 3 && strcmp(argv[1], "plans") == 0) {
        gn_interp *ip;
        gn_err e;
        gn_err_clear(&e);
        if (gn_interp_load(argv[2], &ip, &e)) {
            fprintf(stderr, "bench_interp: %s\n", e.msg);
            return 1;
        }
        int rc = plan_speed(ip);
        gn_interp_free(ip);
        return rc;
    }
    int aniso_mode = argc > 1 && strcmp(argv[1], "aniso") == 0;
    FILE *dump = NULL;
    if (aniso_mode) {
        if (argc > 4 && !(dump = fopen(argv[4], "w"))) {
            fprintf(stderr, "bench_interp: %s: cannot write\n", argv[4]);
            return 1;
        }
        argv++;
        argc = argc > 3 ? 3 : argc - 1;
    }
    if (argc < 2) {
        fprintf(stderr, "usage: bench_interp DIR [nthreads] | bench_interp aniso DIR|FILE.interp "
                        "[nthreads] [DUMP] | bench_interp plans FILE.interp\n");
        return 2;
    }
    size_t al = strlen(argv[1]);
    if (aniso_mode && al > 7 && strcmp(argv[1] + al - 7, ".interp") == 0) {
        gn_interp *ip;
        gn_err e;
        gn_err_clear(&e);
        double t0 = now();
        if (gn_interp_load(argv[1], &ip, &e)) {
            fprintf(stderr, "bench_interp: %s\n", e.msg);
            return 1;
        }
        printf("bench_interp aniso %s: loaded in %.3f s\n", argv[1], now() - t0);
        query_speed(ip, dump);
        if (dump)
            fclose(dump);
        gn_interp_free(ip);
        return 0;
    }
    const char *dir = argv[1];
    int nth = argc > 2 ? atoi(argv[2]) : 2;
    DIR *dp = opendir(dir);
    if (!dp) {
        fprintf(stderr, "bench_interp: %s: cannot open\n", dir);
        return 1;
    }
    char *names[512], *names2[512];
    int nn = 0;
    struct dirent *de;
    while ((de = readdir(dp)) && nn < 512) {
        size_t l = strlen(de->d_name);
        if ((de->d_name[0] == 'r' || de->d_name[0] == 't') && de->d_name[1] == '_' && l > 4 &&
            strcmp(de->d_name + l - 4, ".txt") == 0)
            names[nn++] = strdup(de->d_name);
    }
    closedir(dp);
    qsort(names, (size_t)nn, sizeof *names, cmp_str);
    gn_fit_data d;
    gn_fit_data_init(&d);
    gn_err e;
    gn_err_clear(&e);
    double t0 = now(), c0 = cpu();
    for (int k = 0; k < nn; k++) {
        char path[8192];
        snprintf(path, sizeof path, "%s/%s", dir, names[k]);
        if (gn_fit_data_load_pab(&d, path, &e)) {
            fprintf(stderr, "bench_interp: %s\n", e.msg);
            return 1;
        }
        names2[k] = names[k];
    }
    double tload = now() - t0, cload = cpu() - c0;
    t0 = now();
    c0 = cpu();
    /* the weights once on one thread (its wall for comparison), then on nth */
    if (gn_fit_data_weights_threads(&d, 8, 1, &e)) {
        fprintf(stderr, "bench_interp: %s\n", e.msg);
        return 1;
    }
    double tw1 = now() - t0;
    t0 = now();
    c0 = cpu();
    if (gn_fit_data_weights_threads(&d, 8, nth, &e)) {
        fprintf(stderr, "bench_interp: %s\n", e.msg);
        return 1;
    }
    double tw = now() - t0, cw = cpu() - c0;
    /* the path gonio interp takes (cli_load_data): files parsed and weighed on the threads
     * side by side; checked against the sequential load + weights above, bit for bit */
    double tpw, cpw;
    int same = 0;
    {
        const char **paths = malloc((size_t)(nn ? nn : 1) * sizeof *paths);
        char(*pbuf)[8192] = malloc((size_t)(nn ? nn : 1) * sizeof *pbuf);
        if (!paths || !pbuf) {
            fprintf(stderr, "bench_interp: out of memory\n");
            return 1;
        }
        for (int k = 0; k < nn; k++) {
            snprintf(pbuf[k], sizeof pbuf[k], "%s/%s", dir, names2[k]);
            paths[k] = pbuf[k];
        }
        gn_fit_data d2;
        gn_fit_data_init(&d2);
        int weighted = 0;
        t0 = now();
        c0 = cpu();
        if (gn_fit_data_load_pab_files(&d2, paths, nn, nth, 8, &weighted, &e) ||
            (!weighted && gn_fit_data_weights_threads(&d2, 8, nth, &e))) {
            fprintf(stderr, "bench_interp: %s\n", e.msg);
            return 1;
        }
        tpw = now() - t0;
        cpw = cpu() - c0;
        same = d2.n == d.n && d2.ngroups == d.ngroups;
        for (size_t k = 0; same && k < d.n; k++) { /* field by field: the structs have padding */
            const gn_fit_sample *a = &d2.s[k], *b = &d.s[k];
            same = memcmp(a->i, b->i, sizeof a->i) == 0 && memcmp(a->o, b->o, sizeof a->o) == 0 &&
                   memcmp(&a->y, &b->y, sizeof a->y) == 0 &&
                   memcmp(&a->w, &b->w, sizeof a->w) == 0 && a->group == b->group &&
                   a->nn == b->nn && a->held == b->held;
        }
        for (size_t g = 0; same && g < d.ngroups; g++)
            same = d2.groups[g].theta_i == d.groups[g].theta_i &&
                   d2.groups[g].phi_i == d.groups[g].phi_i &&
                   d2.groups[g].hemisphere == d.groups[g].hemisphere &&
                   d2.groups[g].n == d.groups[g].n;
        gn_fit_data_free(&d2);
        free(paths);
        free(pbuf);
        for (int k = 0; k < nn; k++)
            free(names2[k]);
    }
    c0 = cpu();
    gn_interp_opts o;
    gn_interp_opts_default(&o);
    o.nthreads = nth;
    gn_interp *ip;
    gn_interp_stats st;
    if (gn_interp_build(&d, &o, &ip, &st, &e)) {
        fprintf(stderr, "bench_interp: %s\n", e.msg);
        return 1;
    }
    double cb = cpu() - c0;
    printf("bench_interp %s (%zu samples, %zu groups, %d threads)\n", dir, d.n, d.ngroups, nth);
    printf("  load %.3f s, weights %.3f s (cpu %.3f, %.3f s; one thread %.3f s wall)\n", tload, tw,
           cload, cw, tw1);
    printf("  load + weights side by side (gn_fit_data_load_pab_files, %d threads) %.3f s (cpu "
           "%.3f s), bitwise the sequential: %s\n",
           nth, tpw, cpw, same ? "yes" : "NO");
    printf("  build %.3f s (cpu %.3f s): lobes %.3f, mesh %.3f, plans %.3f; peak RSS %ld kB\n",
           st.seconds, cb, st.seconds_lobes, st.seconds_mesh, st.seconds_plans, st.peak_rss_kb);
    printf("  symmetry %s, incidences %zu, lobes %zu, V %zu E %zu T %zu, θi max %.1f°, "
           "synthesized normal %d, fit rel_rms %.4f\n",
           gn_symmetry_name(st.symmetry), st.nincident, st.nlobes, st.nvertices, st.nedges,
           st.ntriangles, st.theta_i_max_deg, st.synthesized_normal, st.fit_rel_rms);
    for (int k = 0; k < st.nnotes; k++)
        printf("  note: %s\n", st.notes[k]);
    if (aniso_mode) {
        query_speed(ip, dump);
        if (dump)
            fclose(dump);
        gn_interp_free(ip);
        gn_fit_data_free(&d);
        return 0;
    }

    /* held-out truth */
    char path[4200];
    snprintf(path, sizeof path, "%s/truth.txt", dir);
    FILE *f = fopen(path, "r");
    acc ar = {0}, at = {0}, arr = {0}, af = {0}, afr = {0};
    double teval = 0;
    size_t neval = 0;
    if (f) {
        char line[512];
        while (fgets(line, sizeof line, f)) {
            double ti, pi, to, po, y;
            if (line[0] == '#' || sscanf(line, "%lf %lf %lf %lf %lf", &ti, &pi, &to, &po, &y) != 5)
                continue;
            double i[3], ov[3];
            gn_dir_from_pab(ti, pi, i);
            gn_dir_from_pab(to, po, ov);
            double t1 = now();
            double fh = gn_interp_eval(ip, i, ov);
            teval += now() - t1;
            neval++;
            if (i[2] * ov[2] > 0) {
                acc_add(&ar, fh, y);
                acc_add(&arr, gn_interp_eval(ip, ov, i), y); /* the other argument order */
                acc_add(&af, gn_ip_eval_fwd(ip, i, ov), y);
                acc_add(&afr, gn_ip_eval_fwd(ip, ov, i), y);
            } else
                acc_add(&at, fh, y);
        }
        fclose(f);
        printf("held-out truth.txt:\n");
        acc_print("R (as measured order)", &ar);
        acc_print("R (arguments swapped)", &arr);
        acc_print("R as built, not symmetrised", &af);
        acc_print("R as built, swapped", &afr);
        acc_print("T", &at);
        printf("  eval %.2f µs per call\n", neval ? 1e6 * teval / (double)neval : 0);
    }
    gn_walter m;
    if (load_truth_model(dir, &m) == 0) {
        /* unmeasured incidences: θi halfway between measured ones (and beyond), random o */
        acc ur = {0}, ut = {0}, uf = {0}, ufr = {0};
        uint64_t s = 12345;
        const double ths[] = {7.5, 22.5, 37.5, 52.5, 67.5, 10, 50};
        for (int k = 0; k < 7; k++) {
            double pi = 17.0 * k;
            double i[3];
            gn_dir_from_pab(ths[k], pi, i);
            for (int j = 0; j < 2000; j++) {
                s = s * 6364136223846793005ull + 1442695040888963407ull;
                double u = (double)(s >> 11) * 0x1.0p-53;
                s = s * 6364136223846793005ull + 1442695040888963407ull;
                double v = (double)(s >> 11) * 0x1.0p-53;
                double z = cos(85 * M_PI / 180) + (1 - cos(85 * M_PI / 180)) * u;
                int side = j & 1;
                double o2[3] = {sqrt(1 - z * z) * cos(2 * M_PI * v),
                                sqrt(1 - z * z) * sin(2 * M_PI * v), side ? -z : z};
                double y = gn_walter_value(&m, i, o2), fh = gn_interp_eval(ip, i, o2);
                if (side) {
                    if (gn_interp_parts(ip) & (1u << GN_PART_TF))
                        acc_add(&ut, fh, y);
                } else {
                    acc_add(&ur, fh, y);
                    acc_add(&uf, gn_ip_eval_fwd(ip, i, o2), y);
                    acc_add(&ufr, gn_ip_eval_fwd(ip, o2, i), y);
                }
            }
        }
        printf("unmeasured incidences (θi 7.5 … 67.5°) against params.json:\n");
        acc_print("R", &ur);
        acc_print("R as built, not symmetrised", &uf);
        acc_print("R as built, swapped", &ufr);
        acc_print("T", &ut);
        printf("albedo against gn_walter_albedo (θi in 5° steps, φi 0):\n");
        for (double th = 0; th <= 85.01; th += 5) {
            double i[3], R, T, Rm, Tm;
            gn_dir_from_pab(th, 0, i);
            double t1 = now();
            gn_interp_albedo(ip, i, &R, &T);
            double ta = now() - t1;
            gn_walter_albedo(&m, i, 64, &Rm, &Tm);
            printf("  θi %4.1f  R %.4f (%.4f, %+5.1f %%)  T %.4f (%.4f, %+5.1f %%)  %.1f ms\n", th,
                   R, Rm, 100 * (R - Rm) / Rm, T, Tm, Tm > 0 ? 100 * (T - Tm) / Tm : 0, 1e3 * ta);
        }
        /* at the measured incidences (the data's groups) */
        double worst = 0;
        for (size_t g = 0; g < d.ngroups; g++) {
            double i[3], R, T, Rm, Tm;
            gn_dir_from_pab(d.groups[g].theta_i, d.groups[g].phi_i, i);
            gn_interp_albedo(ip, i, &R, &T);
            gn_walter_albedo(&m, i, 64, &Rm, &Tm);
            if (d.groups[g].hemisphere == 'r')
                worst = fmax(worst, fabs(R - Rm) / Rm);
            else if (Tm > 1e-3)
                worst = fmax(worst, fabs(T - Tm) / Tm);
        }
        printf("  worst relative albedo error at the measured incidences: %.2f %%\n", 100 * worst);
    }
    /* slice fast path: one incidence, a 128² sweep of the hemisphere */
    {
        gn_bsdf_src src;
        gn_interp_src(ip, 0, &src);
        double i[3];
        gn_dir_from_pab(37.5, 10, i);
        double t1 = now();
        void *sl = src.slice_new(src.ctx, i);
        double tnew = now() - t1;
        double sum = 0, sum2 = 0, maxd = 0;
        t1 = now();
        for (int a = 0; a < 128; a++)
            for (int b = 0; b < 128; b++) {
                double th = (a + 0.5) / 128 * 85, ph = (b + 0.5) / 128 * 360, o2[3];
                gn_dir_from_pab(th, ph, o2);
                sum += src.slice_eval(sl, o2);
            }
        double tsl = now() - t1;
        t1 = now();
        double sum1 = 0;
        for (int a = 0; a < 32; a++) /* eval against slice_eval on a 32² subset */
            for (int b = 0; b < 32; b++) {
                double th = (a + 0.5) / 32 * 85, ph = (b + 0.5) / 32 * 360, o2[3];
                gn_dir_from_pab(th, ph, o2);
                double x = src.eval(src.ctx, i, o2);
                sum2 += x;
                sum1 += src.slice_eval(sl, o2);
                maxd = fmax(maxd, fabs(x - src.slice_eval(sl, o2)) / (fabs(x) + 1e-12));
            }
        double tev = now() - t1;
        src.slice_free(sl);
        /* the slice cache's tabulation (post/srccache.c in gonio ttree): 91 nodes at 1°, 256²
         * cells per hemisphere, one thread */
        {
            int res = 256;
            float *tab = malloc(2 * (size_t)res * res * sizeof *tab);
            double c0 = cpu(), tsum = 0;
            for (int k = 0; tab && k <= 90; k++) {
                double d[3];
                gn_dir_from_pab(k < 90 ? k : 90 - 1e-4, 0, d);
                if (gn_interp_src_table(&src, d, res, tab) == 0)
                    for (size_t j = 0; j < 2 * (size_t)res * res; j += 97)
                        tsum += tab[j];
            }
            printf("src table: 91 nodes at 256² × 2, %.2f s cpu (checksum %.6g)\n", cpu() - c0,
                   tsum);
            free(tab);
        }
        printf("slice: new %.2f ms, %.3f µs per slice_eval (128² sweep, sum %.6g) vs %.1f µs per "
               "eval (32²; max rel diff %.2g, sums %.6g / %.6g)\n",
               1e3 * tnew, 1e6 * tsl / 16384, sum, 1e6 * tev / 1024, maxd, sum1, sum2);
    }
    gn_interp_free(ip);
    gn_fit_data_free(&d);
    return 0;
}
