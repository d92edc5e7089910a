/* heldout.c — error figures of any representation (a gn_bsdf_src in the pab-opto frame)
 * against exact held-out values (a truth list "θi φi θo φo bsdf", as the Mountain test sets
 * carry in truth.txt) or against the held-out samples of a data set; in both argument
 * orders, since RADIANCE renders with the view vector in the incident slot (notes/interp.md
 * §1.8, §5); and directional albedo of a source by quadrature over the projected disk.
 * rel_rms = √(Σ(f̂ − f)²/Σf²) (peak-dominated), log_rms = RMS ln((f̂ + 1e-3)/(f⁺ + 1e-3)),
 * unweighted over the points, as notes/interp.md §2 defines them. */
#include "internal.h"

#include <jansson.h>

#include <stdatomic.h>
#include <unistd.h>

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int gn_truth_load(const char *path, gn_truth *t, gn_err *e)
{
    memset(t, 0, sizeof *t);
    FILE *f = fopen(path, "r");
    if (!f)
        return gn_err_set(e, GN_EIO, "%s: cannot open: %s", path, strerror(errno));
    char line[512];
    long ln = 0;
    int rc = 0;
    while (fgets(line, sizeof line, f)) {
        ln++;
        char *p = line;
        while (*p == ' ' || *p == '\t')
            p++;
        if (*p == '#' || *p == '\n' || *p == '\r' || !*p)
            continue;
        double v[5];
        char extra;
        int got = sscanf(p, "%lf %lf %lf %lf %lf %c", &v[0], &v[1], &v[2], &v[3], &v[4], &extra);
        const char *why =
            got < 5                                                   ? "fewer than 5 numbers"
            : got > 5                                                 ? "text after the 5 numbers"
            : !(v[0] >= 0 && v[0] <= 180 && v[2] >= 0 && v[2] <= 180) ? "a theta outside 0..180"
            : !isfinite(v[1]) || !isfinite(v[3]) || !isfinite(v[4])   ? "a value not finite"
                                                                      : NULL;
        if (why) {
            rc = gn_err_set(e, GN_EFORMAT,
                            "%s:%ld: expected \"theta_i phi_i theta_o phi_o bsdf\" (%s)", path, ln,
                            why);
            break;
        }
        if (t->n == t->cap) {
            size_t nc = t->cap ? 2 * t->cap : 4096;
            double *nv = realloc(t->v, nc * 5 * sizeof *nv);
            if (!nv) {
                rc = gn_err_set(e, GN_ENOMEM, "%s: out of memory", path);
                break;
            }
            t->v = nv;
            t->cap = nc;
        }
        memcpy(t->v + 5 * t->n, v, sizeof v);
        t->n++;
    }
    fclose(f);
    if (!rc && t->n == 0)
        rc = gn_err_set(e, GN_EFORMAT, "%s: no held-out values", path);
    if (rc)
        gn_truth_free(t);
    return rc;
}

void gn_truth_free(gn_truth *t)
{
    free(t->v);
    memset(t, 0, sizeof *t);
}

typedef struct acc {
    size_t n;
    double se, ss, sl;
} acc;

static void acc_add(acc *a, double est, double truth)
{
    double d = est - truth;
    double l = log((fmax(est, 0) + 1e-3) / (fmax(truth, 0) + 1e-3));
    a->n++;
    a->se += d * d;
    a->ss += truth * truth;
    a->sl += l * l;
}

static gn_herr acc_done(const acc *a)
{
    gn_herr h = {a->n, NAN, NAN};
    if (a->n) {
        h.rel_rms = a->ss > 0 ? sqrt(a->se / a->ss) : NAN;
        h.log_rms = sqrt(a->sl / (double)a->n);
    }
    return h;
}

/* The points are scored in chunks of SCORE_CHUNK, taken by the threads in turn; each
 * chunk's sums are kept apart and added in chunk order at the end, so the figures do not
 * depend on the number of threads or on which thread took which chunk. */
#define SCORE_CHUNK 512

/* With a source that promises bitwise reciprocal reflection (gn_bsdf_src.recip_refl), a
 * reflection pair is evaluated in the reversed order only at every PROBE_STRIDE-th point,
 * the others taking the forward value; one probe that differs and the job is scored again
 * with both orders everywhere, so the figures never rest on a broken promise. */
#define PROBE_STRIDE 16

typedef struct chunk_acc {
    acc fw, rv;
    double gap;
    size_t both; /* pairs evaluated in both orders */
    int broken;  /* a probe found the two orders different */
} chunk_acc;

typedef struct score_job {
    const gn_bsdf_src *src;
    int hemisphere, reverse, probe;
    const gn_truth *t;    /* either a truth list … */
    const gn_fit_data *d; /* … or a data set's samples with held == held (≥ 0) or all */
    int held;
    size_t n, nchunks;
    chunk_acc *part;
    atomic_size_t next;
} score_job;

/* Point k of the job as (i, o, y); 0 when it is not scored (other side, not held out). */
static int score_point(const score_job *j, size_t k, double i[3], double o[3], double *y)
{
    if (j->t) {
        const double *v = j->t->v + 5 * k;
        gn_dir_from_pab(v[0], v[1], i);
        gn_dir_from_pab(v[2], v[3], o);
        *y = v[4];
    } else {
        const gn_fit_sample *s = &j->d->s[k];
        if (j->held >= 0 && s->held != j->held)
            return 0;
        memcpy(i, s->i, sizeof s->i);
        memcpy(o, s->o, sizeof s->o);
        *y = s->y;
    }
    int refl = i[2] * o[2] > 0;
    return !((j->hemisphere == 'r' && !refl) || (j->hemisphere == 't' && refl));
}

/* Points [begin, end) into a: forward f̂(i, o), with j->reverse also reversed f̂(o, i) and
 * the largest relative gap between the two. */
static void score_range(const score_job *j, size_t begin, size_t end, chunk_acc *a)
{
    const gn_bsdf_src *src = j->src;
    for (size_t k = begin; k < end; k++) {
        double i[3], o[3], y;
        if (!score_point(j, k, i, o, &y))
            continue;
        double f = src->eval(src->ctx, i, o);
        acc_add(&a->fw, f, y);
        if (!j->reverse)
            continue;
        int promised = j->probe && i[2] * o[2] > 0;
        double b = f;
        if (!promised || k % PROBE_STRIDE == 0) {
            b = src->eval(src->ctx, o, i);
            a->both++;
            if (promised && memcmp(&b, &f, sizeof b) != 0)
                a->broken = 1;
        }
        acc_add(&a->rv, b, y);
        double m = fmax(fabs(f), fabs(b));
        if (m > 1e-6 && fabs(f - b) / m > a->gap)
            a->gap = fabs(f - b) / m;
    }
}

static void *score_worker(void *arg)
{
    score_job *j = arg;
    for (;;) {
        size_t c = atomic_fetch_add(&j->next, 1);
        if (c >= j->nchunks)
            return NULL;
        size_t end = (c + 1) * SCORE_CHUNK < j->n ? (c + 1) * SCORE_CHUNK : j->n;
        score_range(j, c * SCORE_CHUNK, end, &j->part[c]);
    }
}

static void acc_merge(acc *into, const acc *a)
{
    into->n += a->n;
    into->se += a->se;
    into->ss += a->ss;
    into->sl += a->sl;
}

/* Score the job on the machine's cores (the source's eval must be thread-safe, as every
 * gn_bsdf_src's is: they only read their model). Falls back to one thread when the chunk
 * table cannot be had. */
static void score_run(score_job *j, gn_herr2 *out)
{
    j->probe = j->reverse && j->src->recip_refl;
    for (;;) {
        acc fw = {0}, rv = {0};
        double gap = 0;
        size_t both = 0;
        int broken = 0;
        j->nchunks = (j->n + SCORE_CHUNK - 1) / SCORE_CHUNK;
        chunk_acc one;
        memset(&one, 0, sizeof one);
        j->part = j->nchunks > 1 ? calloc(j->nchunks, sizeof *j->part) : NULL;
        atomic_init(&j->next, 0);
        if (j->part) {
            long nc = sysconf(_SC_NPROCESSORS_ONLN);
            int nth = nc < 1 ? 1 : (nc > GN_POST_TEAM_MAX ? GN_POST_TEAM_MAX : (int)nc);
            if ((size_t)nth > j->nchunks)
                nth = (int)j->nchunks;
            gn_post_team(nth, score_worker, j);
        } else {
            score_range(j, 0, j->n, &one); /* one chunk, or no memory for the table */
        }
        size_t nparts = j->part ? j->nchunks : 1;
        for (size_t c = 0; c < nparts; c++) {
            const chunk_acc *a = j->part ? &j->part[c] : &one;
            acc_merge(&fw, &a->fw);
            acc_merge(&rv, &a->rv);
            gap = fmax(gap, a->gap);
            both += a->both;
            broken |= a->broken;
        }
        free(j->part);
        j->part = NULL;
        if (broken && j->probe) {
            j->probe = 0; /* the promise did not hold: both orders everywhere */
            continue;
        }
        out->fwd = acc_done(&fw);
        out->rev = j->reverse ? acc_done(&rv) : out->fwd;
        out->recip_gap = j->reverse ? gap : 0;
        out->recip_pairs = j->reverse ? both : 0;
        return;
    }
}

void gn_truth_errors(const gn_truth *t, const gn_bsdf_src *src, int hemisphere, int reverse,
                     gn_herr2 *out)
{
    score_job j = {
        .src = src, .hemisphere = hemisphere, .reverse = reverse, .t = t, .held = -1, .n = t->n};
    score_run(&j, out);
}

void gn_data_errors(const gn_fit_data *d, int held, const gn_bsdf_src *src, int hemisphere,
                    int reverse, gn_herr2 *out)
{
    score_job j = {
        .src = src, .hemisphere = hemisphere, .reverse = reverse, .d = d, .held = held, .n = d->n};
    score_run(&j, out);
}

void gn_src_albedo(const gn_bsdf_src *src, const double i[3], int n, double *R, double *T)
{
    if (n <= 0)
        n = 512;
    void *sl = src->slice_new ? src->slice_new(src->ctx, i) : NULL;
    double sr = 0, st = 0;
    for (int a = 0; a < n; a++)
        for (int b = 0; b < n; b++) {
            double d[2];
            gn_sc_square_to_disk((a + 0.5) / n, (b + 0.5) / n, d);
            double r2 = d[0] * d[0] + d[1] * d[1];
            double z = sqrt(fmax(0, 1 - r2));
            double o[3] = {d[0], d[1], i[2] >= 0 ? z : -z};
            sr += sl ? src->slice_eval(sl, o) : src->eval(src->ctx, i, o);
            o[2] = -o[2];
            st += sl ? src->slice_eval(sl, o) : src->eval(src->ctx, i, o);
        }
    if (sl)
        src->slice_free(sl);
    /* ∫ f cos dω = π × the mean over the square (equal projected solid angle). */
    *R = M_PI * sr / ((double)n * n);
    *T = M_PI * st / ((double)n * n);
}

/* {"n", "rel_rms", "log_rms"[, reversed figures, the gap]}; NaN as null. */
static json_t *herr_json(const gn_herr2 *h, int reverse)
{
#define NUM(v) (isfinite(v) ? json_real(v) : json_null())
    json_t *o = json_object();
    json_object_set_new(o, "n", json_integer((json_int_t)h->fwd.n));
    json_object_set_new(o, "rel_rms", NUM(h->fwd.rel_rms));
    json_object_set_new(o, "log_rms", NUM(h->fwd.log_rms));
    if (reverse) {
        json_object_set_new(o, "rel_rms_reversed", NUM(h->rev.rel_rms));
        json_object_set_new(o, "log_rms_reversed", NUM(h->rev.log_rms));
        json_object_set_new(o, "reciprocity_gap", json_real(h->recip_gap));
        json_object_set_new(o, "reciprocity_pairs", json_integer((json_int_t)h->recip_pairs));
    }
    return o;
#undef NUM
}

void *gn_errors_json(const gn_bsdf_src *src, unsigned parts, const gn_fit_data *d,
                     const gn_truth *truth, int reverse_t)
{
    json_t *o = json_object();
    static const struct {
        const char *name;
        int hemi;
        unsigned mask;
    } sides[] = {{"reflection", 'r', (1u << GN_PART_RF) | (1u << GN_PART_RB)},
                 {"transmission", 't', (1u << GN_PART_TF) | (1u << GN_PART_TB)}};
    for (int k = 0; k < 2; k++) {
        if (!(parts & sides[k].mask))
            continue;
        int rev = sides[k].hemi == 'r' || reverse_t;
        json_t *s = json_object();
        gn_herr2 h;
        if (d) {
            gn_data_errors(d, 1, src, sides[k].hemi, rev, &h);
            if (h.fwd.n)
                json_object_set_new(s, "held_out_samples", herr_json(&h, rev));
        }
        if (truth) {
            gn_truth_errors(truth, src, sides[k].hemi, rev, &h);
            if (h.fwd.n)
                json_object_set_new(s, "truth", herr_json(&h, rev));
        }
        json_object_set_new(o, sides[k].name, s);
    }
    return o;
}
