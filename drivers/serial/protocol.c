/* protocol.c — reply parsing every serial protocol shares: a whole reply as one number
 * or one integer, nothing left over (a reply with trailing junk is not a number). */
#include "serial_int.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>

static const char *skip_blanks(const char *s)
{
    while (*s == ' ' || *s == '\t')
        s++;
    return s;
}

int gn_serp_number(const char *reply, double *v)
{
    const char *s = skip_blanks(reply);
    char *end;
    errno = 0;
    double x = strtod(s, &end);
    if (end == s || errno || !isfinite(x) || *skip_blanks(end))
        return -1;
    *v = x;
    return 0;
}

int gn_serp_int(const char *reply, long *v)
{
    const char *s = skip_blanks(reply);
    char *end;
    errno = 0;
    long x = strtol(s, &end, 10);
    if (end == s || errno || *skip_blanks(end))
        return -1;
    *v = x;
    return 0;
}
