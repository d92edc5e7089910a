/* utc.c — the protocol's one time format, UTC "YYYY-MM-DDTHH:MM:SSZ", parsed strictly
 * (every digit in place, real calendar dates, no offsets, no fractions, no leap seconds)
 * and printed. Calendar arithmetic is done here, independent of the C library's time
 * zone handling. */
#include "proto.h"

#include <stdio.h>
#include <string.h>

#define UTC_LEN 20
#define DAY_S 86400LL
#define UTC_MIN (-62167219200LL) /* 0000-01-01T00:00:00Z */
#define UTC_MAX 253402300799LL   /* 9999-12-31T23:59:59Z */

/* Days from 1970-01-01 to y-m-d in the proleptic Gregorian calendar (H. Hinnant). */
static long long days_from_civil(long long y, int m, int d)
{
    y -= m <= 2;
    long long era = (y >= 0 ? y : y - 399) / 400;
    long long yoe = y - era * 400;
    long long doy = (153 * (m + (m > 2 ? -3 : 9)) + 2) / 5 + d - 1;
    long long doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
    return era * 146097 + doe - 719468;
}

/* The inverse of days_from_civil. */
static void civil_from_days(long long z, long long *y, int *m, int *d)
{
    z += 719468;
    long long era = (z >= 0 ? z : z - 146096) / 146097;
    long long doe = z - era * 146097;
    long long yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
    long long doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    long long mp = (5 * doy + 2) / 153;
    *d = (int)(doy - (153 * mp + 2) / 5 + 1);
    *m = (int)(mp < 10 ? mp + 3 : mp - 9);
    *y = yoe + era * 400 + (*m <= 2);
}

static int days_in_month(long long y, int m)
{
    static const int dm[12] = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
    int leap = (y % 4 == 0 && y % 100 != 0) || y % 400 == 0;
    return m == 2 && leap ? 29 : dm[m - 1];
}

/* The number in s[at..at+n), all digits, or -1. */
static int digits(const char *s, int at, int n)
{
    int v = 0;
    for (int k = at; k < at + n; k++) {
        if (s[k] < '0' || s[k] > '9')
            return -1;
        v = v * 10 + (s[k] - '0');
    }
    return v;
}

int gn_proto_parse_utc(const char *s, long long *epoch_s, gn_err *e)
{
    if (!s || strlen(s) != UTC_LEN || s[4] != '-' || s[7] != '-' || s[10] != 'T' || s[13] != ':' ||
        s[16] != ':' || s[19] != 'Z')
        return gn_err_set(e, GN_EFORMAT, "\"%.40s\": expected \"YYYY-MM-DDTHH:MM:SSZ\"",
                          s ? s : "");
    int y = digits(s, 0, 4), mo = digits(s, 5, 2), d = digits(s, 8, 2);
    int h = digits(s, 11, 2), mi = digits(s, 14, 2), sec = digits(s, 17, 2);
    if (y < 0 || mo < 1 || mo > 12 || d < 1 || d > days_in_month(y, mo) || h < 0 || h > 23 ||
        mi < 0 || mi > 59 || sec < 0 || sec > 59)
        return gn_err_set(e, GN_EFORMAT, "\"%s\": not a valid UTC date and time", s);
    *epoch_s = days_from_civil(y, mo, d) * DAY_S + h * 3600LL + mi * 60LL + sec;
    return 0;
}

int gn_proto_format_utc(long long epoch_s, char *buf, size_t n, gn_err *e)
{
    if (epoch_s < UTC_MIN || epoch_s > UTC_MAX)
        return gn_err_set(e, GN_ERANGE, "time %lld s is outside years 0000-9999", epoch_s);
    long long days = epoch_s >= 0 ? epoch_s / DAY_S : -((-epoch_s + DAY_S - 1) / DAY_S);
    long long rem = epoch_s - days * DAY_S;
    long long y;
    int m, d;
    civil_from_days(days, &y, &m, &d);
    if (n < UTC_LEN + 1)
        return gn_err_set(e, GN_EINVAL, "time buffer of %zu bytes is too small", n);
    snprintf(buf, n, "%04d-%02d-%02dT%02d:%02d:%02dZ", (int)y, m, d, (int)(rem / 3600),
             (int)(rem / 60 % 60), (int)(rem % 60));
    return 0;
}
