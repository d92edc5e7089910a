/* ttree_fmt.c — "%.Ng" without printf, for the tensor-tree text and the builder's value
 * rounding (ttree_text.c, ttree_master.c, ttree_prune.c print or round millions of values;
 * snprintf and strtod were a visible share of a build). The text is byte for byte what
 * snprintf(buf, 32, "%.*g", prec, v) prints: the value is scaled by an exact power of ten
 * (one correctly rounded multiply or divide, relative error ≤ 2⁻⁵³), rounded to prec
 * digits, and wherever that rounding could be wrong (the scaled value within 1e-9 of a
 * half, a power of ten outside 1e±22, not finite) the work is left to snprintf itself, so
 * the result never differs. See ttree_internal.h. */
#include "ttree_internal.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* 10^k for 0 ≤ k ≤ 22, all exact in a double. */
static const double P10[23] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                               1e8,  1e9,  1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
                               1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};

/* v > 0 finite: *m the prec-digit integer (10^(prec−1) ≤ m < 10^prec) and *x the decimal
 * exponent with v ≈ m·10^(x−prec+1), correctly rounded (ties to even as glibc). Returns 0,
 * or −1 where the fast path cannot be sure (the caller uses snprintf). */
static int digits(double v, int prec, long *m, int *x)
{
    int e = (int)floor(log10(v));
    for (int pass = 0; pass < 2; pass++) {
        int k = prec - 1 - e; /* scaled = v·10^k */
        if (k > 22 || k < -22)
            return -1;
        double s = k >= 0 ? v * P10[k] : v / P10[-k];
        double lo = P10[prec - 1], hi = P10[prec];
        if (s < lo) { /* log10 overshot (or a hair below a power of ten): one digit less */
            e--;
            continue;
        }
        if (s >= hi - 0.5 && s < hi) {
            /* rounds up to 10^prec: the exponent grows, the digits become 10^(prec−1) —
             * unless the value is within reach of the rounding boundary */
            if (fabs(s - (hi - 0.5)) < 1e-9 * hi)
                return -1;
            *m = (long)lo;
            *x = e + 1;
            return 0;
        }
        if (s >= hi) { /* log10 undershot */
            e++;
            continue;
        }
        double f = floor(s), r = s - f;
        if (fabs(r - 0.5) < 1e-9 * hi)
            return -1; /* near a tie: let snprintf decide exactly */
        *m = (long)f + (r > 0.5);
        *x = e;
        return 0;
    }
    return -1;
}

int gn_tt_fmt_g(double v, int prec, char *buf)
{
    if (prec < 1)
        prec = 1;
    if (prec > 15 || !isfinite(v))
        return snprintf(buf, 32, "%.*g", prec, v);
    char *p = buf;
    double v0 = v;
    if (signbit(v)) {
        *p++ = '-';
        v = -v;
    }
    if (v == 0) {
        *p++ = '0';
        *p = 0;
        return (int)(p - buf);
    }
    long m;
    int x;
    if (digits(v, prec, &m, &x))
        return snprintf(buf, 32, "%.*g", prec, v0);
    /* the digits of m, most significant first, trailing zeros dropped */
    char d[20];
    int nd = prec;
    for (int j = prec - 1; j >= 0; j--) {
        d[j] = (char)('0' + m % 10);
        m /= 10;
    }
    while (nd > 1 && d[nd - 1] == '0')
        nd--;
    if (x < -4 || x >= prec) { /* d[.ddd]e±XX */
        *p++ = d[0];
        if (nd > 1) {
            *p++ = '.';
            memcpy(p, d + 1, (size_t)(nd - 1));
            p += nd - 1;
        }
        *p++ = 'e';
        *p++ = x < 0 ? '-' : '+';
        int ax = x < 0 ? -x : x;
        if (ax >= 100)
            *p++ = (char)('0' + ax / 100);
        *p++ = (char)('0' + (ax / 10) % 10);
        *p++ = (char)('0' + ax % 10);
    } else if (x >= 0) { /* x + 1 integer digits, then the rest */
        for (int j = 0; j <= x; j++)
            *p++ = j < nd ? d[j] : '0';
        if (nd > x + 1) {
            *p++ = '.';
            memcpy(p, d + x + 1, (size_t)(nd - x - 1));
            p += nd - x - 1;
        }
    } else { /* 0.000ddd */
        *p++ = '0';
        *p++ = '.';
        for (int j = 0; j < -x - 1; j++)
            *p++ = '0';
        memcpy(p, d, (size_t)nd);
        p += nd;
    }
    *p = 0;
    return (int)(p - buf);
}

double gn_tt_round_g(double v, int prec)
{
    if (prec >= 1 && prec <= 15 && isfinite(v) && v != 0) {
        double a = fabs(v);
        long m;
        int x;
        if (!digits(a, prec, &m, &x)) {
            int k = x - prec + 1; /* value m·10^k: one correctly rounded operation */
            if (k >= -22 && k <= 22) {
                double r = k >= 0 ? (double)m * P10[k] : (double)m / P10[-k];
                return v < 0 ? -r : r;
            }
        }
    }
    char b[32];
    gn_tt_fmt_g(v, prec, b);
    return strtod(b, NULL);
}

float gn_tt_round_gf(float v, int prec)
{
    double r = gn_tt_round_g((double)v, prec), a = fabs(r);
    /* decimal → double → float rounds twice; that can differ from strtof only where the
     * double lies exactly halfway between two floats, or outside the normal float range */
    if (a != 0 && isfinite(a)) {
        int ex;
        double t = ldexp(frexp(a, &ex), 24); /* the 24 bits a float keeps, then the rest */
        if (a < 0x1p-126 || a >= 0x1p127 || t - floor(t) == 0.5) {
            char b[32];
            gn_tt_fmt_g((double)v, prec, b);
            return strtof(b, NULL);
        }
    }
    return (float)r;
}
