/* gen_mountain.c — writes the synthetic Mountain test sets the data tests read, so the
 * suite needs nothing outside the repository: OUT/mountain/{walter-iso,thin-sheet,aniso}/
 * with one pab-opto file per incident direction and hemisphere (r_TT_PPP.txt,
 * t_TT_PPP.txt), params.json (model, parameters, sample count, incident directions) and
 * truth.txt (held-out "θi φi θo φo bsdf", exact and noise-free).
 *
 * The scan is the pgII pattern of ../shared/data/mountain/README.md: tracks of constant
 * θo every 3° (1.5° … 82.5°), points 0.4° of arc apart along each track, a peak patch of
 * rings 0.5° apart (0.1° … 9.6°, points 0.2° apart) around the specular or transmitted
 * peak; a 6.5° shadow cone around the incident direction and θo > 85° are missing.
 * Values are the project's model (bsdf/ gn_walter_value) with 1 % multiplicative and
 * 1e-4 sr⁻¹ additive Gaussian noise, printed like a pgII export (4 decimals for angles,
 * 6 significant digits for values), written through pabopto/'s writer, except thin-sheet,
 * which is written byte for byte in a pgII export's own layout so that the reader tests
 * see both.
 * truth.txt is evaluated independently of bsdf/: the long-double textbook formulas of
 * tests/bsdf/bsdf_ref.h on directions built here from the printed angles, so
 * test_bsdf_mountain compares the library against a separate implementation.
 * Deterministic: a fixed seed per set and incident direction. Usage: gen_mountain OUT. */
#include "bsdf.h"
#include "bsdf_ref.h"
#include "pabopto.h"

#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#define DEG (M_PI / 180.0)
#define MAXINC 19

typedef struct set_def {
    const char *dir, *word; /* folder; the word in the header ("walter", "thin", "aniso") */
    gn_walter_params p;
    int ninc;
    double inc[MAXINC][2];
    int transmits;   /* files for both hemispheres, else reflection only */
    int ntruth_side; /* truth lines per incident direction and measured side */
    int pgii;        /* written byte for byte like a pgII export, not by pabopto/ */
} set_def;

/* The three sets, with the parameters of the shared sets' params.json. */
static const set_def SETS[] = {
    {"walter-iso", "walter",
     {GN_MODEL_WALTER, 0.02, 0.9, 0.04, 0.08, 0.08, 0.08, 0.85, 0.04, 0.15, 1.0, 1.5, 0.0},
     6, {{0, 0}, {15, 0}, {30, 0}, {45, 0}, {60, 0}, {75, 0}}, 1, 500, 0},
    {"thin-sheet", "thin",
     {GN_MODEL_THIN, 0.02, 0.9, 0.04, 0.08, 0.08, 0.08, 0.6, 0.04, 0.2, 1.0, 1.5, 0.05},
     6, {{0, 0}, {15, 0}, {30, 0}, {45, 0}, {60, 0}, {75, 0}}, 1, 500, 1},
    {"aniso", "aniso",
     {GN_MODEL_ANISO, 0.02, 0.9, 0.04, 0.08, 0.05, 0.2, 0.85, 0.04, 0.15, 1.0, 1.5, 0.0},
     19, {{0, 0}, {20, 0}, {20, 60}, {20, 120}, {20, 180}, {20, 240}, {20, 300},
          {40, 30}, {40, 90}, {40, 150}, {40, 210}, {40, 270}, {40, 330},
          {60, 0}, {60, 60}, {60, 120}, {60, 180}, {60, 240}, {60, 300}}, 0, 300, 0},
};

/* ------------------------------------------------------------------ random numbers */

static double rnd(uint64_t *s) /* splitmix64 → [0, 1) */
{
    uint64_t z = (*s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return (double)((z ^ (z >> 31)) >> 11) * 0x1.0p-53;
}

static double gauss(uint64_t *s) /* Box–Muller */
{
    double u = rnd(s), v = rnd(s);
    return sqrt(-2.0 * log(1.0 - u)) * cos(2 * M_PI * v);
}

/* ------------------------------------------------------------------ directions */

/* Round as printed: "%.<digits>f" or "%.<digits>g" read back. */
static double printed(double v, const char *fmt)
{
    char b[64];
    snprintf(b, sizeof b, fmt, v);
    return strtod(b, NULL);
}

static void vec(double th, double ph, double v[3])
{
    v[0] = sin(th * DEG) * cos(ph * DEG);
    v[1] = sin(th * DEG) * sin(ph * DEG);
    v[2] = cos(th * DEG);
}

static void angles(const double v[3], double *th, double *ph)
{
    double z = v[2] > 1 ? 1 : v[2] < -1 ? -1 : v[2];
    *th = acos(z) / DEG;
    *ph = atan2(v[1], v[0]) / DEG;
    if (*ph < 0)
        *ph += 360;
}

/* The peak of the set's lobe on side hemi ('r': mirror, 't': refracted or undeviated). */
static void peak(const set_def *d, double ti, double pi, int hemi, double *th, double *ph)
{
    *ph = fmod(pi + 180, 360);
    if (hemi == 'r')
        *th = ti;
    else if (d->p.model == GN_MODEL_THIN)
        *th = 180 - ti;
    else
        *th = 180 - asin(sin(ti * DEG) / (d->p.eta_o / d->p.eta_i)) / DEG;
}

/* ------------------------------------------------------------------ one scan */

typedef struct scan {
    double (*a)[3]; /* θo, φo, value as printed */
    size_t n, cap;
} scan;

static int add(scan *s, const set_def *d, const gn_walter *m, const double i[3], int hemi,
               double th, double ph, uint64_t *rs)
{
    ph = fmod(ph, 360);
    if (ph < 0)
        ph += 360;
    th = printed(th, "%.4f"), ph = printed(ph, "%.4f");
    if (ph >= 360)
        ph = 0;
    double o[3];
    vec(th, ph, o);
    if (hemi == 'r' ? th > 85 : th < 95)
        return 0; /* beyond the grazing limit or on the other side */
    if (hemi == 'r' && i[0] * o[0] + i[1] * o[1] + i[2] * o[2] > cos(6.5 * DEG))
        return 0; /* the detector would shadow the source */
    double f[3];
    gn_dir_from_pab(th, ph, f);
    double v = gn_walter_value(m, i, f);
    v = v * (1 + 0.01 * gauss(rs)) + 1e-4 * gauss(rs);
    if (s->n == s->cap) {
        s->cap = s->cap ? 2 * s->cap : 4096;
        void *p = realloc(s->a, s->cap * sizeof *s->a);
        if (!p)
            return -1;
        s->a = p;
    }
    s->a[s->n][0] = th;
    s->a[s->n][1] = ph;
    s->a[s->n][2] = printed(v, "%.6g");
    s->n++;
    (void)d;
    return 0;
}

static int build_scan(scan *s, const set_def *d, const gn_walter *m, double ti, double pi,
                      int hemi, uint64_t *rs)
{
    double i[3];
    gn_dir_from_pab(ti, pi, i);
    /* tracks: constant θo, n = ⌊360°·sin θo / 0.4°⌋ points, a random phase per track */
    for (double t = 1.5; t <= 85; t += 3) {
        int n = (int)floor(360 * sin(t * DEG) / 0.4);
        double u = rnd(rs), th = hemi == 'r' ? t : 180 - t;
        for (int k = 0; k < n; k++)
            if (add(s, d, m, i, hemi, th, (k + u) * 360.0 / n, rs))
                return -1;
    }
    /* the peak patch: rings of radius r around the peak, points 0.2° apart (≥ 6) */
    double pt, pp, c[3], e1[3], e2[3];
    peak(d, ti, pi, hemi, &pt, &pp);
    vec(pt, pp, c);
    vec(pt + 90, pp, e1); /* ⟂ c in its plane of incidence */
    e2[0] = c[1] * e1[2] - c[2] * e1[1];
    e2[1] = c[2] * e1[0] - c[0] * e1[2];
    e2[2] = c[0] * e1[1] - c[1] * e1[0];
    for (double r = 0.1; r < 10; r += 0.5) {
        int n = (int)floor(2 * M_PI * r / 0.2);
        if (n < 6)
            n = 6;
        double u = rnd(rs);
        for (int k = 0; k < n; k++) {
            double psi = 2 * M_PI * (k + u) / n, v[3], th, ph;
            for (int j = 0; j < 3; j++)
                v[j] = cos(r * DEG) * c[j] + sin(r * DEG) * (cos(psi) * e1[j] + sin(psi) * e2[j]);
            angles(v, &th, &ph);
            if (add(s, d, m, i, hemi, th, ph, rs))
                return -1;
        }
    }
    return 0;
}

/* The header keys of a file, pgII style (values quoted where the instrument quotes). */
static size_t header(gn_pab_key *keys, char (*buf)[64], const scan *s, const set_def *d, int idx,
                     double ti, double pi)
{
    snprintf(buf[0], 64, "[BSDF] data, synthetic %s sample", d->word);
    snprintf(buf[1], 64, "\"%s%d\"", d->word, idx);
    snprintf(buf[2], 64, "\"synthetic_%s\"", d->word);
    snprintf(buf[3], 64, "%g\t%g", ti, pi);
    snprintf(buf[4], 64, "%g", ti);
    snprintf(buf[5], 64, "%g", pi);
    snprintf(buf[6], 64, "%zu", s->n);
    const gn_pab_key k[] = {
        {"pgII", buf[0]},          {"measured_at", "\"2026-12-01 00:00:00\""},
        {"sample_label", buf[1]},  {"sample_name", buf[2]},
        {"lamp", "\"halogen\""},   {"beamshape", "\"det,f=300,a=1\""},
        {"comment", "\"(null)\""}, {"column", "daq"},
        {"incident_angle", buf[3]}, {"intheta", buf[4]},
        {"inphi", buf[5]},          {"datapoints_in_file", buf[6]},
        {"format:", "theta\tphi\tBSDF"},
    };
    memcpy(keys, k, sizeof k);
    return sizeof k / sizeof k[0];
}

/* Through pabopto/'s writer (shortest round-trip numbers, "#key<TAB>value"), or for a
 * pgii set with fprintf exactly as a pgII export lays it out: "#pgII [BSDF] ..." and
 * "#format: theta<TAB>..." with a space after the key, 4-decimal angles. */
static int write_scan(const scan *s, const set_def *d, int idx, double ti, double pi,
                      const char *path)
{
    gn_pab_key keys[16];
    char buf[8][64];
    size_t nkeys = header(keys, buf, s, d, idx, ti, pi);
    if (d->pgii) {
        FILE *f = fopen(path, "w");
        if (!f)
            return -1;
        for (size_t k = 0; k < nkeys; k++) {
            int space = strcmp(keys[k].key, "pgII") == 0 || strcmp(keys[k].key, "format:") == 0;
            fprintf(f, "#%s%c%s\n", keys[k].key, space ? ' ' : '\t', keys[k].value);
        }
        for (size_t k = 0; k < s->n; k++)
            fprintf(f, "%.4f\t%.4f\t%.6g\n", s->a[k][0], s->a[k][1], s->a[k][2]);
        return fclose(f) == 0 ? 0 : -1;
    }
    gn_err e;
    gn_err_clear(&e);
    gn_pab_writer *w;
    int rc = gn_pab_writer_open(&w, path, keys, nkeys, 1, &e);
    for (size_t k = 0; !rc && k < s->n; k++) {
        gn_pab_sample x = {s->a[k][0], s->a[k][1], {s->a[k][2], 0, 0}, 0};
        rc = gn_pab_writer_put(w, &x, &e);
    }
    int rc2 = rc ? 0 : gn_pab_writer_close(w, &e);
    if (rc)
        gn_pab_writer_close(w, NULL);
    if (rc || rc2)
        fprintf(stderr, "gen_mountain: %s\n", e.msg);
    return rc ? rc : rc2;
}

/* ------------------------------------------------------------------ truth */

/* Held-out directions uniform in solid angle over the measured band of each side;
 * the value from the long-double reference at the printed angles. */
static int write_truth(FILE *f, const set_def *d, double ti, double pi, uint64_t *rs)
{
    const ld pl = PI_L / 180;
    double i[3] = {(double)(sinl(ti * pl) * cosl(pi * pl)), (double)(sinl(ti * pl) * sinl(pi * pl)),
                   (double)cosl(ti * pl)};
    double zmin = cos(85 * DEG);
    for (int side = 0; side < 1 + d->transmits; side++)
        for (int k = 0; k < d->ntruth_side; k++) {
            double z = zmin + (1 - zmin) * rnd(rs);
            double th = printed(acos(z) / DEG, "%.4f"), ph = printed(360 * rnd(rs), "%.4f");
            if (ph >= 360)
                ph = 0;
            if (side)
                th = 180 - th;
            double o[3] = {(double)(sinl(th * pl) * cosl(ph * pl)),
                           (double)(sinl(th * pl) * sinl(ph * pl)), (double)cosl(th * pl)};
            ld v = ref_f(&d->p, i, o);
            if (fprintf(f, "%g %g %.4f %.4f %.8Lg\n", ti, pi, th, ph, v) < 0)
                return -1;
        }
    return 0;
}

/* ------------------------------------------------------------------ one set */

static int mkdir_p(const char *p)
{
    return mkdir(p, 0755) == 0 || errno == EEXIST ? 0 : -1;
}

static int gen_set(const set_def *d, int si, const char *top)
{
    char dir[4400], path[4600];
    snprintf(dir, sizeof dir, "%s/%s", top, d->dir);
    if (mkdir_p(dir))
        return -1;
    gn_walter m;
    gn_err e;
    gn_err_clear(&e);
    if (gn_walter_init(&m, &d->p, &e)) {
        fprintf(stderr, "gen_mountain: %s: %s\n", d->dir, e.msg);
        return -1;
    }
    snprintf(path, sizeof path, "%s/truth.txt", dir);
    FILE *tf = fopen(path, "w");
    if (!tf)
        return -1;
    fprintf(tf, "# theta_i phi_i theta_o phi_o bsdf\n");
    size_t total = 0;
    int rc = 0;
    for (int k = 0; !rc && k < d->ninc; k++) {
        double ti = d->inc[k][0], pi = d->inc[k][1];
        for (int h = 0; !rc && h < 1 + d->transmits; h++) {
            int hemi = h ? 't' : 'r';
            uint64_t rs = 1000003ull * (uint64_t)(si + 1) + 1009ull * (uint64_t)k + (uint64_t)h;
            scan s = {0};
            rc = build_scan(&s, d, &m, ti, pi, hemi, &rs);
            snprintf(path, sizeof path, "%s/%c_%02d_%03d.txt", dir, hemi, (int)ti, (int)pi);
            if (!rc)
                rc = write_scan(&s, d, k, ti, pi, path);
            total += s.n;
            free(s.a);
        }
        uint64_t ts = 7777777ull * (uint64_t)(si + 1) + (uint64_t)k;
        if (!rc)
            rc = write_truth(tf, d, ti, pi, &ts);
    }
    if (fclose(tf) || rc)
        return -1;

    snprintf(path, sizeof path, "%s/params.json", dir);
    FILE *f = fopen(path, "w");
    if (!f)
        return -1;
    const gn_walter_params *p = &d->p;
    char b[12][40];
    const double v[12] = {p->kd,  p->ksr,           p->f0r,   p->alpha_r,  p->kst,      p->f0t,
                          p->alpha_t, p->eta_o / p->eta_i, p->kdt, p->alpha_rx, p->alpha_ry, 0};
    for (int k = 0; k < 11; k++)
        gn_fmt_double(b[k], sizeof b[k], v[k]);
    fprintf(f, "{\n \"model\": \"%s\",\n \"params\": {\n  \"kd\": %s,\n  \"ksr\": %s,\n"
               "  \"f0r\": %s,\n  \"alpha_r\": %s,\n  \"kst\": %s,\n  \"f0t\": %s,\n"
               "  \"alpha_t\": %s,\n  \"eta\": %s,\n  \"kdt\": %s",
            gn_model_name(p->model), b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7], b[8]);
    if (p->model == GN_MODEL_ANISO)
        fprintf(f, ",\n  \"alpha_rx\": %s,\n  \"alpha_ry\": %s", b[9], b[10]);
    fprintf(f, "\n },\n \"samples\": %zu,\n \"incident\": [", total);
    for (int k = 0; k < d->ninc; k++)
        fprintf(f, "%s[%g, %g]", k ? ", " : "", d->inc[k][0], d->inc[k][1]);
    fprintf(f, "]\n}\n");
    if (fclose(f))
        return -1;
    fprintf(stderr, "gen_mountain: %s: %zu samples in %d files\n", d->dir, total,
            d->ninc * (1 + d->transmits));
    return 0;
}

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: gen_mountain OUTDIR\n");
        return 2;
    }
    char top[4096], stamp[4400];
    snprintf(top, sizeof top, "%s/mountain", argv[1]);
    if (mkdir_p(argv[1]) || mkdir_p(top)) {
        fprintf(stderr, "gen_mountain: %s: %s\n", top, strerror(errno));
        return 1;
    }
    for (int k = 0; k < (int)(sizeof SETS / sizeof SETS[0]); k++)
        if (gen_set(&SETS[k], k, top)) {
            fprintf(stderr, "gen_mountain: %s/%s: failed\n", top, SETS[k].dir);
            return 1;
        }
    snprintf(stamp, sizeof stamp, "%s/stamp", top);
    FILE *f = fopen(stamp, "w");
    return f && fclose(f) == 0 ? 0 : 1;
}
