/* test_bsdf_mountain.c — the key convention check: every line of the synthetic data sets'
 * truth.txt (θi φi θo φo bsdf in pab-opto degrees, exact model values that
 * tests/data/gen_mountain.c computes apart from bsdf/: long-double textbook formulas on
 * its own angle-to-vector conversion) is reproduced by gn_dir_from_pab + gn_walter_value
 * from the folder's params.json. The output angles are printed with 4
 * decimals, so the tolerance is what that rounding (±5e-5°) can change in f, plus the
 * 8 significant digits of the value; zeros (transmission beyond the critical angle,
 * χ⁺) must come out as zeros. */
#include "bsdf.h"
#include "check.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Read a whole file into a NUL-terminated buffer (caller frees), or NULL. */
static char *slurp(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *b = malloc((size_t)n + 1);
    if (b && fread(b, 1, (size_t)n, f) != (size_t)n) {
        free(b);
        b = NULL;
    }
    if (b)
        b[n] = '\0';
    fclose(f);
    return b;
}

/* Value of "key": number in a flat JSON text; def if absent. */
static double json_num(const char *js, const char *key, double def)
{
    char pat[64];
    snprintf(pat, sizeof pat, "\"%s\"", key);
    const char *p = strstr(js, pat);
    if (!p)
        return def;
    p = strchr(p + strlen(pat), ':');
    return p ? strtod(p + 1, NULL) : def;
}

/* Value of "key": "string" into out. */
static int json_str(const char *js, const char *key, char *out, size_t n)
{
    char pat[64];
    snprintf(pat, sizeof pat, "\"%s\"", key);
    const char *p = strstr(js, pat);
    if (!p || !(p = strchr(p + strlen(pat), ':')) || !(p = strchr(p, '"')))
        return -1;
    const char *e = strchr(p + 1, '"');
    if (!e || (size_t)(e - p - 1) >= n)
        return -1;
    memcpy(out, p + 1, (size_t)(e - p - 1));
    out[e - p - 1] = '\0';
    return 0;
}

static double eval_deg(const gn_walter *m, double ti, double pi, double to, double po)
{
    double i[3], o[3];
    gn_dir_from_pab(ti, pi, i);
    gn_dir_from_pab(to, po, o);
    return gn_walter_value(m, i, o);
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static void check_set(const char *dir, const char *name)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/mountain/%s/params.json", dir, name);
    char *js = slurp(path);
    CHECK_MSG(js != NULL, "%s", path);
    if (!js)
        return;
    char model[32];
    gn_walter_params p = { 0 };
    gn_err err;
    gn_err_clear(&err);
    CHECK(json_str(js, "model", model, sizeof model) == 0);
    CHECK_MSG(gn_model_from_name(model, &p.model, &err) == 0, "%s", err.msg);
    p.kd = json_num(js, "kd", 0);
    p.ksr = json_num(js, "ksr", 0);
    p.f0r = json_num(js, "f0r", 0);
    p.alpha_r = json_num(js, "alpha_r", 0);
    p.alpha_rx = json_num(js, "alpha_rx", 0);
    p.alpha_ry = json_num(js, "alpha_ry", 0);
    p.kst = json_num(js, "kst", 0);
    p.f0t = json_num(js, "f0t", 0);
    p.alpha_t = json_num(js, "alpha_t", 0);
    p.eta_i = 1.0;
    p.eta_o = json_num(js, "eta", 1.5);
    p.kdt = json_num(js, "kdt", 0);
    free(js);
    gn_walter m;
    CHECK_MSG(gn_walter_init(&m, &p, &err) == 0, "%s: %s", name, err.msg);

    snprintf(path, sizeof path, "%s/mountain/%s/truth.txt", dir, name);
    FILE *f = fopen(path, "r");
    CHECK_MSG(f != NULL, "%s", path);
    if (!f)
        return;
    static double rel[20000];
    int n = 0, nzero = 0, nbad = 0, nover = 0, nflat = 0;
    double worst_ratio = 0, worst_rel = 0, worst_flat = 0;
    char line[256];
    while (fgets(line, sizeof line, f)) {
        double ti, pi, to, po, y;
        if (line[0] == '#' || sscanf(line, "%lf %lf %lf %lf %lf", &ti, &pi, &to, &po, &y) != 5)
            continue;
        double v = eval_deg(&m, ti, pi, to, po);
        /* what ±5e-5° rounding of θo and φo can change */
        double s = 0, d = 5e-5;
        for (int k = 0; k < 2; k++) {
            double a = fabs(eval_deg(&m, ti, pi, to + (k == 0) * d, po + (k == 1) * d) - v);
            double b = fabs(eval_deg(&m, ti, pi, to - (k == 0) * d, po - (k == 1) * d) - v);
            s += a > b ? a : b;
        }
        double tol = 2.0 * s + 5e-8 * fabs(y);
        if (y == 0.0) {
            nzero++;
            if (!(v <= 2.0 * s)) {
                nbad++;
                fprintf(stderr, "%s: %g %g %g %g: truth 0, model %.9g\n", name, ti, pi, to, po, v);
            }
            continue;
        }
        double e = fabs(v - y);
        if (!(e <= tol)) {
            nbad++;
            if (nbad < 10)
                fprintf(stderr, "%s: %g %g %g %g: truth %.9g model %.9g (tol %.3g)\n", name, ti,
                        pi, to, po, y, v, tol);
        }
        if (e / tol > worst_ratio)
            worst_ratio = e / tol;
        if (n < 20000)
            rel[n++] = e / fabs(y);
        if (e / fabs(y) > worst_rel)
            worst_rel = e / fabs(y);
        if (e / fabs(y) > 1e-6)
            nover++;
        if (2.0 * s <= 1e-7 * fabs(y)) { /* lines the angle rounding barely affects */
            nflat++;
            if (e / fabs(y) > worst_flat)
                worst_flat = e / fabs(y);
        }
    }
    fclose(f);
    qsort(rel, (size_t)n, sizeof rel[0], cmp_double);
    CHECK_MSG(n + nzero > 1000, "%s: %d lines", name, n + nzero);
    CHECK_MSG(nbad == 0, "%s: %d lines outside the rounding tolerance", name, nbad);
    CHECK_MSG(nflat > 100 && worst_flat <= 2e-7, "%s: %d rounding-insensitive lines, max rel %.3g",
              name, nflat, worst_flat);
    printf("%-11s model %-6s lines %5d (zeros %4d): rel err median %.2e, p99 %.2e, max %.2e, "
           "> 1e-6: %d; max err/rounding-tolerance %.2f; %d lines with rounding effect "
           "< 1e-7: max rel %.2e\n",
           name, model, n + nzero, nzero, n ? rel[n / 2] : 0, n ? rel[(int)(0.99 * n)] : 0,
           worst_rel, nover, worst_ratio, nflat, worst_flat);
}

int main(void)
{
    const char *dir = check_data_dir();
    check_set(dir, "walter-iso");
    check_set(dir, "thin-sheet");
    check_set(dir, "aniso");
    return check_done("test_bsdf_mountain");
}
