/* test_ttree_fmt.c — the tensor tree's hand-rolled "%.Ng" (bsdf/ttree_fmt.c) against the C
 * library: gn_tt_fmt_g must print exactly what snprintf "%.*g" prints, and gn_tt_round_g /
 * gn_tt_round_gf must equal strtod / strtof of that text, for precisions 2, 3 and 4 on
 * millions of values — random float bit patterns (every exponent, subnormals included),
 * random doubles over 1e-320 … 1e300, values just around decimal rounding ties (x.xx5 and
 * its float and double neighbours), powers of ten and their neighbours, and hand-picked
 * ones (0, −0, 1e-30, 9.995, 9.9995, 0.0001, 1e4, FLT_MIN, FLT_TRUE_MIN, inf, nan). */
#include "check.h"
#include "../../bsdf/ttree_internal.h"

#include <float.h>
#include <stdint.h>

static uint64_t rng = 0x5EED1234ABCDull;

static uint64_t next(void) /* splitmix64 */
{
    uint64_t z = (rng += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

static long bad_text, bad_round, bad_roundf, tried;

/* One value at one precision: the text, and both roundings. */
static void one(double v, int prec)
{
    char want[64], got[64];
    tried++;
    snprintf(want, sizeof want, "%.*g", prec, v);
    memset(got, 'x', sizeof got);
    int n = gn_tt_fmt_g(v, prec, got);
    if (n != (int)strlen(want) || strcmp(want, got) != 0) {
        if (bad_text++ < 10)
            fprintf(stderr, "fmt %.17g prec %d: want \"%s\" got \"%s\"\n", v, prec, want, got);
    }
    if (isnan(v))
        return;
    double rd = gn_tt_round_g(v, prec), wd = strtod(want, NULL);
    if (memcmp(&rd, &wd, sizeof rd) != 0 && bad_round++ < 10)
        fprintf(stderr, "round %.17g prec %d: want %.17g got %.17g\n", v, prec, wd, rd);
    float f = (float)v;
    char wf[64];
    snprintf(wf, sizeof wf, "%.*g", prec, (double)f);
    float rf = gn_tt_round_gf(f, prec), sf = strtof(wf, NULL);
    if (memcmp(&rf, &sf, sizeof rf) != 0 && bad_roundf++ < 10)
        fprintf(stderr, "roundf %.9g prec %d: want %.9g got %.9g\n", (double)f, prec, (double)sf,
                (double)rf);
}

static void all_prec(double v)
{
    for (int p = 2; p <= 4; p++)
        one(v, p);
}

int main(void)
{
    /* hand-picked: signs, zero, the task's examples, style and exponent boundaries */
    static const double hand[] = {
        0.0,   -0.0,   1e-30,   9.995,        9.9995,  0.0001,  0.00009999, 1e4,   9999.5,
        1.0,   0.5,    0.125,   2.5e-5,       123456,  1e-300,  1e300,      -3.25, 1e-5,
        99.95, 999.95, FLT_MIN, FLT_TRUE_MIN, FLT_MAX, DBL_MIN, 4.9e-324};
    for (size_t k = 0; k < sizeof hand / sizeof hand[0]; k++)
        all_prec(hand[k]);
    all_prec(INFINITY);
    all_prec(-INFINITY);
    all_prec(NAN);
    /* some exact texts, written by hand */
    char b[32];
    CHECK(gn_tt_fmt_g(9.995, 3, b) == 4 && strcmp(b, "9.99") == 0); /* 9.99499999… */
    CHECK(gn_tt_fmt_g(0.125, 2, b) == 4 && strcmp(b, "0.12") == 0); /* tie to even */
    CHECK(gn_tt_fmt_g(1e-30, 4, b) == 5 && strcmp(b, "1e-30") == 0);
    CHECK(gn_tt_fmt_g(99999, 4, b) == 5 && strcmp(b, "1e+05") == 0);
    CHECK(gn_tt_fmt_g(0.0001234, 4, b) == 9 && strcmp(b, "0.0001234") == 0);
    CHECK(gn_tt_fmt_g(0, 4, b) == 1 && strcmp(b, "0") == 0);
    /* powers of ten and their float and double neighbours */
    for (int e = -45; e <= 38; e++) {
        double p = pow(10, e);
        float pf = (float)p;
        all_prec(p);
        all_prec(nextafter(p, 0));
        all_prec(nextafter(p, INFINITY));
        all_prec((double)nextafterf(pf, 0));
        all_prec((double)nextafterf(pf, INFINITY));
    }
    /* random float bit patterns: every float exponent, subnormals included */
    for (int k = 0; k < 600000; k++) {
        uint32_t u = (uint32_t)next();
        float f;
        memcpy(&f, &u, sizeof f);
        if (isnan(f))
            continue;
        one((double)f, 2 + k % 3);
    }
    /* random doubles, log-uniform over 1e-320 … 1e300, and random bit patterns */
    for (int k = 0; k < 400000; k++) {
        double v = pow(10, -320 + 620 * ((double)(next() >> 11) * 0x1p-53));
        one(v, 2 + k % 3);
        uint64_t u = next();
        memcpy(&v, &u, sizeof v);
        if (!isnan(v))
            one(v, 2 + k % 3);
    }
    /* near decimal ties: d.dd5·10^e for random digits, and its neighbours */
    for (int k = 0; k < 200000; k++) {
        int prec = 2 + k % 3, e = (int)(next() % 60) - 40;
        long lo = (long)pow(10, prec - 1);
        long m = lo + (long)(next() % (uint64_t)(9 * lo));
        double v = ((double)m + 0.5) * pow(10, e - prec + 1);
        one(v, prec);
        one(nextafter(v, 0), prec);
        one(nextafter(v, INFINITY), prec);
        float f = (float)v;
        one((double)f, prec);
        one((double)nextafterf(f, 0), prec);
        one((double)nextafterf(f, INFINITY), prec);
    }
    printf("test_ttree_fmt: %ld values × precisions; text mismatches %ld, strtod %ld, strtof "
           "%ld\n",
           tried, bad_text, bad_round, bad_roundf);
    CHECK(tried > 2000000);
    CHECK(bad_text == 0);
    CHECK(bad_round == 0);
    CHECK(bad_roundf == 0);
    return check_done("test_ttree_fmt");
}
