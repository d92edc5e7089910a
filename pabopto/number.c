/* number.c — decimal text to double for the reader's hot loop. Plain decimals with at most
 * 19 significant digits whose value is m·10^e with m ≤ 2^53 and |e| ≤ 22 are converted
 * with one correctly rounded multiply or divide (Clinger's fast path), which is exactly
 * the double strtod returns; everything else (long mantissas, big exponents, inf, nan,
 * junk) goes to strtod itself, so results never differ from strtod. Hexadecimal
 * ("0x1e", "0x1p3"), which strtod would read, is not a number in this format. */
#include "pab_internal.h"

#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>

/* The fast path relies on each double operation being rounded once, to double. */
#if defined(FLT_EVAL_METHOD) && FLT_EVAL_METHOD == 0
#define GN_PAB_FAST 1
#else
#define GN_PAB_FAST 0
#endif

/* 10^0 .. 10^22: every one is exactly representable as a double. */
static const double pow10_exact[23] = {
    1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,  1e9,  1e10, 1e11,
    1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
};

static int is_sep(char c)
{
    return c == ' ' || c == '\t';
}

/* Try the fast path on the text at p (bounded by lim). On success stores the value, sets
 * *stop to the first byte after the number and returns 1; returns 0 when strtod must
 * decide (not a plain decimal, or outside the exact range). */
static int fast_decimal(const char *p, const char *lim, double *out, const char **stop)
{
    const char *s = p;
    int neg = 0;
    if (s < lim && (*s == '-' || *s == '+')) {
        neg = *s == '-';
        s++;
    }
    uint64_t m = 0;
    int nsig = 0;    /* digits accumulated in m (leading zeros excluded) */
    int ndigits = 0; /* mantissa digits seen, zeros included */
    int exp10 = 0;
    while (s < lim && (unsigned)(*s - '0') < 10) {
        unsigned d = (unsigned)(*s - '0');
        ndigits++;
        if (m != 0 || d != 0) {
            if (nsig == 19)
                return 0;
            m = m * 10 + d;
            nsig++;
        }
        s++;
    }
    if (s < lim && *s == '.') {
        s++;
        while (s < lim && (unsigned)(*s - '0') < 10) {
            unsigned d = (unsigned)(*s - '0');
            ndigits++;
            exp10--;
            if (m != 0 || d != 0) {
                if (nsig == 19)
                    return 0;
                m = m * 10 + d;
                nsig++;
            }
            s++;
        }
    }
    if (ndigits == 0)
        return 0;
    if (s < lim && (*s == 'e' || *s == 'E')) {
        s++;
        int eneg = 0;
        if (s < lim && (*s == '-' || *s == '+')) {
            eneg = *s == '-';
            s++;
        }
        if (s >= lim || (unsigned)(*s - '0') >= 10)
            return 0; /* "1e" or "1e+": strtod stops before the 'e' */
        int ev = 0;
        while (s < lim && (unsigned)(*s - '0') < 10) {
            if (ev < 100000)
                ev = ev * 10 + (*s - '0');
            s++;
        }
        exp10 += eneg ? -ev : ev;
    }
    if (m > ((uint64_t)1 << 53))
        return 0;
    double v = (double)m;
    if (m != 0) {
        if (exp10 >= 0) {
            if (exp10 > 22)
                return 0;
            v *= pow10_exact[exp10];
        } else {
            if (exp10 < -22)
                return 0;
            v /= pow10_exact[-exp10];
        }
    }
    *out = neg ? -v : v;
    *stop = s;
    return 1;
}

int gn_pab_number(char *p, char *lim, double *out, char **tok_end)
{
    const char *stop = NULL;
    if (GN_PAB_FAST && fast_decimal(p, lim, out, &stop) && (stop == lim || is_sep(*stop))) {
        *tok_end = (char *)stop;
        return GN_PAB_NUM_OK;
    }
    char *q = p;
    while (q < lim && !is_sep(*q))
        q++;
    *tok_end = q;
    if (*p == '\r' || *p == '\v' || *p == '\f' || *p == '\n')
        return GN_PAB_NUM_TEXT; /* strtod would skip these; in a field they are junk */
    const char *h = p + (*p == '+' || *p == '-');
    if (q - h >= 2 && h[0] == '0' && (h[1] == 'x' || h[1] == 'X'))
        return GN_PAB_NUM_HEX;
    char saved = *q;
    *q = '\0';
    char *end = NULL;
    double v = strtod(p, &end);
    *q = saved;
    if (end != q || end == p)
        return GN_PAB_NUM_TEXT;
    if (!isfinite(v))
        return GN_PAB_NUM_NONFINITE;
    *out = v;
    return GN_PAB_NUM_OK;
}
