/* test_tt4d_fmt.c — the tree text's number form (ttree_fmt.c gn_tt_fmt_short): the same
 * decimal as snprintf "%.*g" in the fewest characters. Hand-written expected strings for
 * the forms (no leading zero, integer mantissa with a short exponent, fixed where no
 * longer); then on 200000 pseudo-random values over 1e-12 … 1e12 at precisions 2, 3 and 4:
 * strtod and strtof of it equal those of snprintf's "%.*g" text, it is never longer, it
 * is no longer than any of three forms written here by hand from snprintf's "%.*e"
 * digits, and it matches the number grammar of RADIANCE's reader (words.c fskip: [sign]
 * digits [. digits] with a digit somewhere, then optionally e [sign] digits), checked by a
 * scanner written here. */
#include "check.h"
#include "ttree_internal.h"

#include <ctype.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* RADIANCE's float grammar, the whole string: 1 if it matches. */
static int radiance_float(const char *s)
{
    const char *c = s;
    if (*c == '-' || *c == '+')
        c++;
    int nd = 0;
    while (isdigit((unsigned char)*c))
        c++, nd++;
    if (*c == '.') {
        c++;
        while (isdigit((unsigned char)*c))
            c++, nd++;
    }
    if (!nd)
        return 0;
    if (*c == 'e' || *c == 'E') {
        c++;
        if (*c == '-' || *c == '+')
            c++;
        if (!isdigit((unsigned char)*c))
            return 0;
        while (isdigit((unsigned char)*c))
            c++;
    }
    return *c == 0;
}

/* The shortest of: fixed without the leading zero, d.ddde±x with the shortest exponent,
 * ddde±k with an integer mantissa — from snprintf's digits (independent of ttree_fmt.c). */
static size_t hand_shortest(double v, int prec)
{
    char e[64];
    snprintf(e, sizeof e, "%.*e", prec - 1, v);
    char d[32];
    int nd = 0;
    const char *c = e;
    for (; *c && *c != 'e'; c++)
        if (isdigit((unsigned char)*c))
            d[nd++] = *c;
    int x = atoi(c + 1);
    while (nd > 1 && d[nd - 1] == '0')
        nd--;
    char b[64];
    size_t best = 1000;
    /* fixed */
    if (x >= 0) {
        int ip = x + 1;
        size_t l = (size_t)(ip > nd ? ip : nd) + (nd > ip ? 1 : 0);
        best = l;
    } else {
        best = (size_t)(1 + (-x - 1) + nd);
    }
    /* d.ddd e x */
    size_t l2 = (size_t)nd + (nd > 1) + (size_t)snprintf(b, sizeof b, "e%d", x);
    if (l2 < best)
        best = l2;
    int k = x - nd + 1;
    size_t l3 = (size_t)nd + (k ? (size_t)snprintf(b, sizeof b, "e%d", k) : 0);
    if (l3 < best)
        best = l3;
    return best;
}

static void want(double v, int prec, const char *s)
{
    char b[64];
    int n = gn_tt_fmt_short(v, prec, b);
    CHECK_MSG(n == (int)strlen(s) && strcmp(b, s) == 0, "%.17g at %d: got \"%s\", want \"%s\"", v,
              prec, b, s);
}

int main(void)
{
    want(0.00637, 3, ".00637");
    want(0.5, 4, ".5");
    want(0.1234567, 4, ".1235");
    want(1.23e-5, 3, "123e-7");
    want(7.25e-05, 4, "725e-7");
    want(1e-30, 4, "1e-30");
    want(99999, 4, "1e5");
    want(12300, 3, "12300"); /* a tie with "123e2": fixed */
    want(123000, 3, "123e3");
    want(1234, 4, "1234");
    want(3, 4, "3");
    want(12.5, 3, "12.5");
    want(0, 4, "0");
    want(-0.25, 4, "-.25");
    want(0.0001234, 4, "1234e-7");
    want(0.001234, 4, ".001234"); /* a tie with "1234e-6": fixed */
    want(0.00001234, 4, "1234e-8");

    uint64_t s = 0x7DD4ull;
    int bad = 0;
    for (int k = 0; k < 200000; k++) {
        s = s * 6364136223846793005ull + 1442695040888963407ull;
        double u = (double)(s >> 11) * 0x1p-53;
        double v = pow(10, -12 + 24 * u);
        if (k % 7 == 0) /* values with fewer digits than the precision */
            v = (double)(float)(round(v * 1e3) / 1e3);
        int prec = 2 + k % 3;
        char a[64], g[64];
        int n = gn_tt_fmt_short(v, prec, a);
        int ng = snprintf(g, sizeof g, "%.*g", prec, v);
        int ok = n == (int)strlen(a) && n <= ng && strtod(a, NULL) == strtod(g, NULL) &&
                 strtof(a, NULL) == strtof(g, NULL) && radiance_float(a) &&
                 (size_t)n <= hand_shortest(v, prec);
        if (!ok && bad++ < 5)
            fprintf(stderr, "%.17g at %d: \"%s\" vs \"%s\" (hand %zu)\n", v, prec, a, g,
                    hand_shortest(v, prec));
    }
    CHECK_MSG(bad == 0, "%d values", bad);
    return check_done("test_tt4d_fmt");
}
