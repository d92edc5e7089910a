/* fmt.c — shortest round-trip decimal formatting of doubles, used by every text writer
 * so that export → import reproduces the stored values bit for bit. */
#include "base.h"

#include <stdio.h>
#include <stdlib.h>

char *gn_fmt_double(char *buf, size_t n, double v)
{
    for (int prec = 6; prec <= 17; prec++) {
        snprintf(buf, n, "%.*g", prec, v);
        if (strtod(buf, NULL) == v)
            return buf;
    }
    return buf;
}
