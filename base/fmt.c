/* fmt.c — shortest round-trip decimal formatting of doubles, used by every text writer
 * so that export → import reproduces the stored values bit for bit. */
#include "base.h"

#include <stdio.h>
#include <stdlib.h>

/* If a decimal of k ≤ 15 significant digits reads back as v, v rounded to 15 digits is
 * that decimal (|v − d| is below half an ulp, far below half a unit in the 15th digit),
 * and %g strips the trailing zeros: so %.15g is already the shortest form whenever one of
 * ≤ 15 digits exists. Otherwise 16 digits may do, and 17 always do. */
char *gn_fmt_double(char *buf, size_t n, double v)
{
    for (int prec = 15; prec <= 17; prec++) {
        snprintf(buf, n, "%.*g", prec, v);
        if (prec == 17 || strtod(buf, NULL) == v)
            return buf;
    }
    return buf;
}
