/* test_load_files.c — gn_fit_data_load_pab_files (fit/data_pab_many.c), the Mountain files
 * parsed on several threads. Files written here with known lines; the reference is
 * built by hand from those lines: groups in file order, samples in line order, each
 * sample's directions gn_dir_from_pab of its angles and its value strtod of its text
 * (DSF divided by |cos θo|), lines on the wrong side counted, not kept. The weights must
 * equal gn_fit_data_weights on one thread over the hand-built reference, bit for bit,
 * nearest neighbours included. Two files with one incidence give *weighted = 0 and all
 * weights 1. A malformed file among several is named with its line (the first failing
 * one in argument order, whatever the thread count) and nothing leaks (ASan). */
#include "check.h"
#include "fit.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static char tmpdir[] = "/tmp/gn-test-ispeed-XXXXXX";

#define NF 7
#define MAXL 3000

/* One file as written: incidence, quantity and every data line's numbers and text. */
typedef struct file {
    char path[256];
    double ti, pi;
    int dsf;
    int n;
    double th[MAXL], ph[MAXL];
    char val[MAXL][32];
} file;

static file F[NF + 2];

/* A deterministic pseudo-random number in [0, 1). */
static double u01(unsigned *s)
{
    *s = *s * 1103515245u + 12345u;
    return (double)((*s >> 8) & 0xffffff) / 16777216.0;
}

/* Write file f: a header, n lines; bad_line > 0 puts a malformed value on that data line. */
static void write_file(file *f, const char *name, double ti, double pi, int trans, int dsf,
                       int n, unsigned seed, int bad_line)
{
    snprintf(f->path, sizeof f->path, "%s/%s", tmpdir, name);
    f->ti = ti;
    f->pi = pi;
    f->dsf = dsf;
    f->n = n;
    FILE *o = fopen(f->path, "wb");
    if (!o) {
        fprintf(stderr, "cannot write %s\n", f->path);
        exit(1);
    }
    fprintf(o, "#intheta %g\n#inphi %g\n#format: theta phi %s\n", ti, pi, dsf ? "DSF" : "BSDF");
    for (int k = 0; k < n; k++) {
        /* a few duplicates (same direction twice) and a wide spread of values */
        int dup = k % 97 == 5;
        double th = dup ? f->th[k - 1] : 0.5 + 87.0 * u01(&seed);
        double ph = dup ? f->ph[k - 1] : 360.0 * u01(&seed);
        if (trans && !dup)
            th = 180.0 - th;
        if (k == 17 && !trans)
            th = 90.0; /* in the surface plane: counted, not kept */
        f->th[k] = th;
        f->ph[k] = ph;
        snprintf(f->val[k], sizeof f->val[k], "%.17g", 1e-3 + 50.0 * pow(u01(&seed), 8));
        if (k + 1 == bad_line)
            fprintf(o, "%.6f\t%.6f\t0.5x\n", th, ph);
        else
            fprintf(o, "%.6f\t%.6f\t%s\n", th, ph, f->val[k]);
        /* what the file holds is the printed angle */
        char b[64];
        snprintf(b, sizeof b, "%.6f", th);
        f->th[k] = strtod(b, NULL);
        snprintf(b, sizeof b, "%.6f", ph);
        f->ph[k] = strtod(b, NULL);
    }
    fclose(o);
}

/* The reference data set of files[0..n), assembled by hand (no reader involved). */
static void reference(gn_fit_data *d, file *const *fs, int n)
{
    gn_fit_data_init(d);
    for (int f = 0; f < n; f++) {
        const file *x = fs[f];
        int hemi = x->th[0] > 90 ? 't' : 'r';
        size_t g = 0;
        while (g < d->ngroups &&
               !(d->groups[g].theta_i == x->ti && d->groups[g].phi_i == x->pi &&
                 d->groups[g].hemisphere == hemi))
            g++;
        if (g == d->ngroups) {
            d->groups = realloc(d->groups, (g + 1) * sizeof *d->groups);
            d->groups[g] = (gn_fit_group){x->ti, x->pi, hemi, 0};
            d->ngroups = d->gcap = g + 1;
        }
        double i[3];
        gn_dir_from_pab(x->ti, x->pi, i);
        for (int k = 0; k < x->n; k++) {
            double o[3], y = strtod(x->val[k], NULL);
            gn_dir_from_pab(x->th[k], x->ph[k], o);
            if (!(i[2] * o[2] != 0) || (hemi == 'r') != (i[2] * o[2] > 0)) {
                d->dropped_side++;
                continue;
            }
            if (x->dsf)
                y /= fabs(o[2]);
            d->s = realloc(d->s, (d->n + 1) * sizeof *d->s);
            gn_fit_sample *s = &d->s[d->n++];
            memset(s, 0, sizeof *s);
            memcpy(s->i, i, sizeof i);
            memcpy(s->o, o, sizeof o);
            s->y = y;
            s->w = 1;
            s->group = (int32_t)g;
            s->nn = -1;
            d->groups[g].n++;
        }
    }
    d->cap = d->n;
}

static void paths(file *const *fs, int n, const char **out)
{
    for (int k = 0; k < n; k++)
        out[k] = fs[k]->path;
}

/* d against the reference r, bitwise (weights only if with_w). */
static void same(const gn_fit_data *d, const gn_fit_data *r, int with_w, const char *what)
{
    CHECK_MSG(d->n == r->n && d->ngroups == r->ngroups, "%s: %zu samples %zu groups, want %zu %zu",
              what, d->n, d->ngroups, r->n, r->ngroups);
    CHECK_MSG(d->dropped_side == r->dropped_side && d->dropped_nonfinite == 0 && d->negatives == 0,
              "%s: dropped_side %zu want %zu", what, d->dropped_side, r->dropped_side);
    if (d->n != r->n || d->ngroups != r->ngroups)
        return;
    for (size_t g = 0; g < d->ngroups; g++)
        CHECK_MSG(d->groups[g].theta_i == r->groups[g].theta_i &&
                      d->groups[g].phi_i == r->groups[g].phi_i &&
                      d->groups[g].hemisphere == r->groups[g].hemisphere &&
                      d->groups[g].n == r->groups[g].n,
                  "%s: group %zu", what, g);
    size_t bad = 0, badw = 0;
    for (size_t k = 0; k < d->n; k++) {
        const gn_fit_sample *a = &d->s[k], *b = &r->s[k];
        bad += memcmp(a->i, b->i, sizeof a->i) || memcmp(a->o, b->o, sizeof a->o) ||
               memcmp(&a->y, &b->y, sizeof a->y) || a->group != b->group || a->held;
        if (with_w)
            badw += memcmp(&a->w, &b->w, sizeof a->w) || a->nn != b->nn;
        else
            badw += a->w != 1.0 || a->nn != -1;
    }
    CHECK_MSG(bad == 0, "%s: %zu samples differ from the hand-built reference", what, bad);
    CHECK_MSG(badw == 0, "%s: %zu weights differ", what, badw);
}

int main(void)
{
    if (!mkdtemp(tmpdir)) {
        fprintf(stderr, "mkdtemp failed\n");
        return 1;
    }
    /* five reflection incidences of different sizes, a DSF one, a transmission one */
    const double ti[NF] = {0, 15, 30, 45, 60, 75, 30};
    const int nl[NF] = {2900, 400, 1700, 9, 2200, 1200, 1500};
    for (int f = 0; f < NF; f++) {
        char name[32];
        snprintf(name, sizeof name, "%c_%02d.txt", f == 6 ? 't' : 'r', (int)ti[f]);
        write_file(&F[f], name, ti[f], f == 2 ? 90 : 0, f == 6, f == 4, nl[f], 7u + 13u * f, 0);
    }
    file *all[NF];
    for (int f = 0; f < NF; f++)
        all[f] = &F[f];
    const char *p[NF + 2];
    paths(all, NF, p);
    gn_fit_data ref;
    reference(&ref, all, NF);
    gn_fit_data refw = ref;
    refw.s = malloc(ref.n * sizeof *ref.s);
    refw.groups = malloc(ref.ngroups * sizeof *ref.groups);
    memcpy(refw.s, ref.s, ref.n * sizeof *ref.s);
    memcpy(refw.groups, ref.groups, ref.ngroups * sizeof *ref.groups);
    gn_err e;
    gn_err_clear(&e);
    CHECK(gn_fit_data_weights_threads(&refw, 8, 1, &e) == 0);

    for (int nt = 1; nt <= 4; nt++) {
        char what[64];
        /* weighed on the threads */
        gn_fit_data d;
        gn_fit_data_init(&d);
        int weighted = -1;
        snprintf(what, sizeof what, "%d threads, weighed", nt);
        CHECK_MSG(gn_fit_data_load_pab_files(&d, p, NF, nt, 8, &weighted, &e) == 0, "%s: %s",
                  what, e.msg);
        CHECK_MSG(weighted == 1, "%s: weighted %d", what, weighted);
        same(&d, &refw, 1, what);
        gn_fit_data_free(&d);
        /* parsed only */
        gn_fit_data_init(&d);
        snprintf(what, sizeof what, "%d threads, parsed only", nt);
        CHECK(gn_fit_data_load_pab_files(&d, p, NF, nt, 0, NULL, &e) == 0);
        same(&d, &ref, 0, what);
        gn_fit_data_free(&d);
    }

    /* two files with one incidence: one group, weights left to the caller */
    write_file(&F[NF], "r_15_again.txt", 15, 0, 0, 0, 300, 99u, 0);
    {
        file *two[3] = {&F[1], &F[3], &F[NF]};
        const char *q[3];
        paths(two, 3, q);
        gn_fit_data r2, d;
        reference(&r2, two, 3);
        CHECK(r2.ngroups == 2);
        gn_fit_data_init(&d);
        int weighted = -1;
        CHECK(gn_fit_data_load_pab_files(&d, q, 3, 2, 8, &weighted, &e) == 0);
        CHECK_MSG(weighted == 0, "shared group: weighted %d", weighted);
        same(&d, &r2, 0, "shared group");
        gn_fit_data_free(&d);
        gn_fit_data_free(&r2);
    }

    /* malformed files: the first in argument order is named, with its line */
    write_file(&F[NF + 1], "r_50_bad.txt", 50, 0, 0, 0, 800, 5u, 611);
    {
        const char *q[NF + 2];
        /* good, good, bad (line 611 + 3 header lines), good..., bad again at the end */
        const char *order[] = {p[0], p[1], F[NF + 1].path, p[2], p[3], p[4], p[5], p[6]};
        memcpy(q, order, sizeof order);
        char want[400];
        snprintf(want, sizeof want, "%s:614: ", F[NF + 1].path);
        for (int nt = 1; nt <= 4; nt++) {
            gn_fit_data d;
            gn_fit_data_init(&d);
            gn_err_clear(&e);
            int weighted = -1;
            int rc = gn_fit_data_load_pab_files(&d, q, 8, nt, 8, &weighted, &e);
            CHECK_MSG(rc == GN_EFORMAT, "%d threads: rc %d", nt, rc);
            CHECK_MSG(strncmp(e.msg, want, strlen(want)) == 0, "%d threads: '%s', want '%s...'",
                      nt, e.msg, want);
            CHECK(weighted == 0);
            /* the files before it are in d */
            CHECK_MSG(d.ngroups == 2 && d.n == (size_t)(nl[0] + nl[1] - 2) /* one plane line each */, "%d threads: %zu groups",
                      nt, d.ngroups);
            gn_fit_data_free(&d);
            /* a missing file after the bad one: still the bad one named */
            const char *q2[3] = {F[NF + 1].path, p[1], "/nonexistent/r_00.txt"};
            gn_fit_data_init(&d);
            gn_err_clear(&e);
            rc = gn_fit_data_load_pab_files(&d, q2, 3, nt, 8, &weighted, &e);
            CHECK(rc == GN_EFORMAT && strncmp(e.msg, want, strlen(want)) == 0);
            gn_fit_data_free(&d);
            /* the missing file first: it is named */
            const char *q3[3] = {"/nonexistent/r_00.txt", F[NF + 1].path, p[1]};
            gn_fit_data_init(&d);
            gn_err_clear(&e);
            rc = gn_fit_data_load_pab_files(&d, q3, 3, nt, 0, NULL, &e);
            CHECK_MSG(rc != 0 && strstr(e.msg, "/nonexistent/r_00.txt"), "missing: %s", e.msg);
            CHECK(d.n == 0);
            gn_fit_data_free(&d);
        }
    }
    gn_fit_data_free(&ref);
    gn_fit_data_free(&refw);
    for (int f = 0; f < NF + 2; f++)
        if (F[f].path[0])
            unlink(F[f].path);
    rmdir(tmpdir);
    return check_done("test_load_files");
}
