/* test_base.c — error context (first failure wins) and round-trip double formatting. */
#include "base.h"
#include "check.h"

#include <stdlib.h>
#include <string.h>

/* Significant digits of a printed number: first to last non-zero digit of the mantissa. */
static int sig_digits(const char *t)
{
    int first = -1, last = -1, k = 0;
    for (const char *p = t; *p && *p != 'e'; p++) {
        if (*p < '0' || *p > '9')
            continue;
        if (*p != '0') {
            if (first < 0)
                first = k;
            last = k;
        }
        k++;
    }
    return first < 0 ? 1 : last - first + 1;
}

int main(void)
{
    gn_err e;
    gn_err_clear(&e);
    CHECK(gn_err_set(&e, GN_EFORMAT, "f.txt:%d: bad", 3) == GN_EFORMAT);
    CHECK(gn_err_set(&e, GN_EIO, "outer") == GN_EIO);
    CHECK(e.code == GN_EFORMAT);
    CHECK(strcmp(e.msg, "f.txt:3: bad") == 0);

    /* Shortest round trip: values must parse back exactly and short ones stay short. */
    char buf[64];
    CHECK(strcmp(gn_fmt_double(buf, sizeof buf, 1.5), "1.5") == 0);
    CHECK(strcmp(gn_fmt_double(buf, sizeof buf, 0.00973592), "0.00973592") == 0);
    unsigned s = 12345;
    for (int i = 0; i < 100000; i++) {
        s = s * 1103515245u + 12345u;
        double v = ldexp((double)s / 4294967296.0, (int)(s % 80) - 40) * ((s & 1) ? -1 : 1);
        gn_fmt_double(buf, sizeof buf, v);
        if (strtod(buf, NULL) != v) {
            CHECK_MSG(0, "%.17g printed as %s", v, buf);
            break;
        }
    }
    CHECK(strtod(gn_fmt_double(buf, sizeof buf, 0.1 + 0.2), NULL) == 0.1 + 0.2);

    /* Shortest: equal to a brute-force search over every precision 1..17, on values with
     * few digits (as in data files) and on full-precision noise. */
    int mismatches = 0;
    for (int i = 0; i < 200000; i++) {
        s = s * 1103515245u + 12345u;
        double v = (i & 1) ? (double)(s % 100000) / pow(10.0, (double)(s % 9)) - 3.0
                           : ldexp((double)s, -(int)(s % 50)) / 7.0;
        char want[64];
        int pmin = 17;
        for (int prec = 1; prec <= 17; prec++) {
            snprintf(want, sizeof want, "%.*g", prec, v);
            if (strtod(want, NULL) == v) {
                pmin = prec;
                break;
            }
        }
        gn_fmt_double(buf, sizeof buf, v);
        if ((strtod(buf, NULL) != v || sig_digits(buf) != sig_digits(want)) && mismatches++ < 5)
            fprintf(stderr, "%.17g: got %s, shortest %s (%d digits)\n", v, buf, want, pmin);
    }
    CHECK(mismatches == 0);
    return check_done("test_base");
}
