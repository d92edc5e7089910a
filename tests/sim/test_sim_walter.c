/* test_sim_walter.c — `gonio sim` end to end: the same seed writes the same bytes and
 * another seed does not; and a simulated scan of the walter-iso sample reproduces
 * the walter-iso data set (tests/data/gen_mountain.c: the same model through bsdf/,
 * another scan pattern and noise generator, truth from the long-double reference)
 * statistically: per file, the median relative difference of the nearest sample to each
 * held-out truth value is no worse than the data set's own (which carries 1 % noise) by
 * more than a small margin. */
#include "check.h"
#include "pabopto.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>

#define DEG (M_PI / 180.0)

typedef struct pts {
    double (*v)[4]; /* x, y, z of the direction, value */
    size_t n;
} pts;

static int load(const char *path, pts *p)
{
    gn_err e;
    gn_err_clear(&e);
    gn_pab_reader *r;
    if (gn_pab_open(&r, path, &e)) {
        fprintf(stderr, "%s\n", e.msg);
        return -1;
    }
    size_t cap = 1 << 16;
    p->v = malloc(cap * sizeof *p->v);
    p->n = 0;
    gn_pab_sample s;
    int rc;
    while ((rc = gn_pab_next(r, &s, &e)) == 1) {
        if (p->n == cap)
            p->v = realloc(p->v, (cap *= 2) * sizeof *p->v);
        double st = sin(s.theta * DEG);
        p->v[p->n][0] = st * cos(s.phi * DEG);
        p->v[p->n][1] = st * sin(s.phi * DEG);
        p->v[p->n][2] = cos(s.theta * DEG);
        p->v[p->n][3] = s.v[0];
        p->n++;
    }
    gn_pab_close(r);
    return rc;
}

static int cmp_d(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

/* Median over truth lines of (θi, side) of |nearest(p) − truth| / truth. */
static double median_err(const pts *p, const char *truth, double ti, int back)
{
    FILE *f = fopen(truth, "r");
    char line[256];
    double *err = malloc(8192 * sizeof *err);
    size_t n = 0;
    while (f && fgets(line, sizeof line, f) && n < 8192) {
        double a, b, t, ph, v;
        if (line[0] == '#' || sscanf(line, "%lf %lf %lf %lf %lf", &a, &b, &t, &ph, &v) != 5)
            continue;
        if (a != ti || (t > 90) != back || !(v > 0))
            continue;
        double d[3] = {sin(t * DEG) * cos(ph * DEG), sin(t * DEG) * sin(ph * DEG), cos(t * DEG)};
        double best = -2, val = 0;
        for (size_t k = 0; k < p->n; k++) {
            double c = d[0] * p->v[k][0] + d[1] * p->v[k][1] + d[2] * p->v[k][2];
            if (c > best)
                best = c, val = p->v[k][3];
        }
        if (best < cos(0.5 * DEG))
            continue; /* nothing measured near this direction (shadow, grazing) */
        err[n++] = fabs(val - v) / v;
    }
    if (f)
        fclose(f);
    qsort(err, n, sizeof *err, cmp_d);
    double m = n ? err[n / 2] : INFINITY;
    free(err);
    return n >= 20 ? m : INFINITY;
}

static int run(const char *args)
{
    char cmd[2048];
    snprintf(cmd, sizeof cmd, "%s/cli/gonio sim %s >/dev/null", GN_BINARY_DIR, args);
    int st = system(cmd);
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

static int same_file(const char *a, const char *b)
{
    FILE *f = fopen(a, "rb"), *g = fopen(b, "rb");
    int same = f && g;
    while (same) {
        int x = fgetc(f), y = fgetc(g);
        if (x != y)
            same = 0;
        if (x == EOF)
            break;
    }
    if (f)
        fclose(f);
    if (g)
        fclose(g);
    return same;
}

int main(void)
{
    const char *data = check_data_dir();
    char tmp[] = "/tmp/gn-test-simw-XXXXXX";
    if (!mkdtemp(tmp))
        return 1;
    char args[1024], a[512], b[512], c[512];

    /* Same seed → same bytes; another seed → different bytes. */
    snprintf(a, sizeof a, "%s/a.txt", tmp);
    snprintf(b, sizeof b, "%s/b.txt", tmp);
    snprintf(c, sizeof c, "%s/c.txt", tmp);
    snprintf(args, sizeof args, "--incident 45,0 --hemisphere r --track-step 9 --seed 7 --out %s", a);
    CHECK(run(args) == 0);
    snprintf(args, sizeof args, "--incident 45,0 --hemisphere r --track-step 9 --seed 7 --out %s", b);
    CHECK(run(args) == 0);
    snprintf(args, sizeof args, "--incident 45,0 --hemisphere r --track-step 9 --seed 8 --out %s", c);
    CHECK(run(args) == 0);
    CHECK(same_file(a, b));
    CHECK(!same_file(a, c));

    /* The walter-iso parameters are the built-in sample. */
    snprintf(args, sizeof args, "--incident 30,0 --incident 60,0 --out %s/", tmp);
    CHECK(run(args) == 0);
    char truth[512];
    snprintf(truth, sizeof truth, "%s/mountain/walter-iso/truth.txt", data);
    const char *names[] = {"r_30_000", "t_30_000", "r_60_000", "t_60_000"};
    for (int k = 0; k < 4; k++) {
        char simf[512], ref[512];
        snprintf(simf, sizeof simf, "%s/%s.txt", tmp, names[k]);
        snprintf(ref, sizeof ref, "%s/mountain/walter-iso/%s.txt", data, names[k]);
        pts ps = {0}, pr = {0};
        CHECK(load(simf, &ps) == 0 && load(ref, &pr) == 0);
        double ti = k < 2 ? 30 : 60;
        int back = names[k][0] == 't';
        double es = median_err(&ps, truth, ti, back), er = median_err(&pr, truth, ti, back);
        fprintf(stderr, "%s: median relative difference to truth: sim %.4f, data set %.4f "
                        "(%zu vs %zu samples)\n", names[k], es, er, ps.n, pr.n);
        CHECK_MSG(isfinite(er), "%s: too few usable truth lines", names[k]);
        CHECK_MSG(isfinite(es) && es <= 1.5 * er + 0.005, "%s: sim %.4f vs data %.4f", names[k],
                  es, er);
        free(ps.v);
        free(pr.v);
    }
    char cmd[600];
    snprintf(cmd, sizeof cmd, "rm -rf %s", tmp);
    CHECK(system(cmd) == 0);
    return check_done("test_sim_walter");
}
