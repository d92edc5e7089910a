/* test_base.c — error context (first failure wins) and round-trip double formatting. */
#include "base.h"
#include "check.h"

#include <stdlib.h>
#include <string.h>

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
    return check_done("test_base");
}
