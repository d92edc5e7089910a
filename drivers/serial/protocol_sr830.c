/* protocol_sr830.c — the SR830-style lock-in's index tables and buffer replies
 * (drivers/serial/README.md): OFLT time constants, SRAT buffer rates, TRCA? values. */
#include "serial_int.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>

double gn_serp_sr830_tc(int i)
{
    if (i < 0)
        i = 0;
    if (i >= GN_SERP_OFLT_N)
        i = GN_SERP_OFLT_N - 1;
    return (i % 2 ? 3.0 : 1.0) * 1e-5 * pow(10.0, i / 2);
}

int gn_serp_sr830_oflt(double integ)
{
    for (int i = 0; i < GN_SERP_OFLT_N; i++)
        if (gn_serp_sr830_tc(i) >= integ * (1 - 1e-9))
            return i;
    return GN_SERP_OFLT_N - 1;
}

double gn_serp_sr830_rate(int i)
{
    return ldexp(1.0, i - 4);
}

int gn_serp_sr830_srat(double rate_hz)
{
    int best = 0;
    for (int i = 0; i < GN_SERP_SRAT_N; i++)
        if (gn_serp_sr830_rate(i) <= rate_hz * (1 + 1e-9))
            best = i;
    return best;
}

int gn_serp_sr830_values(const char *reply, double *v, size_t cap, size_t *n)
{
    size_t k = 0;
    const char *p = reply;
    *n = 0;
    while (*p) {
        char *end;
        errno = 0;
        double x = strtod(p, &end);
        if (end == p || errno || !isfinite(x) || (*end && *end != ','))
            return -1;
        if (k == cap)
            return -1;
        v[k++] = x;
        p = *end ? end + 1 : end;
    }
    *n = k;
    return 0;
}
