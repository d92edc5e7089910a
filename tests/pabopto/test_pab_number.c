/* test_pab_number.c — the reader's number parser gives exactly strtod's double (bit for bit)
 * for every decimal form, takes the fallback for what the fast path cannot do, and sorts
 * junk and non-finite values into the right error. */
#include "pab_internal.h"
#include "check.h"

#include <stdint.h>
#include <string.h>

static uint64_t rng = 0x9e3779b97f4a7c15ull;

static unsigned next_rand(void)
{
    rng ^= rng << 13;
    rng ^= rng >> 7;
    rng ^= rng << 17;
    return (unsigned)(rng >> 11);
}

/* Parse s with gn_pab_number and with strtod; they must agree exactly, except that
 * hexadecimal ([+-]0x...) is refused as GN_PAB_NUM_HEX where strtod reads it. */
static int agree(const char *s)
{
    char buf[128];
    size_t n = strlen(s);
    memcpy(buf, s, n + 1);
    double v = -12345.0;
    char *te = NULL;
    int rc = gn_pab_number(buf, buf + n, &v, &te);
    const char *h = s + (s[0] == '+' || s[0] == '-');
    if (h[0] == '0' && (h[1] == 'x' || h[1] == 'X'))
        return rc == GN_PAB_NUM_HEX && te == buf + n;
    char *end;
    double ref = strtod(s, &end);
    int whole = end == s + n && n > 0 && !strchr(" \t\r\n\v\f", s[0]);
    if (!whole)
        return rc == GN_PAB_NUM_TEXT && te == buf + n;
    if (!isfinite(ref))
        return rc == GN_PAB_NUM_NONFINITE;
    return rc == GN_PAB_NUM_OK && memcmp(&v, &ref, sizeof v) == 0 && te == buf + n &&
           strcmp(buf, s) == 0; /* the borrowed terminator was restored */
}

/* Random decimal text: sign, int digits, fraction, exponent. */
static void random_decimal(char *out, int short_form)
{
    char *p = out;
    unsigned r = next_rand();
    if (r % 4 == 0)
        *p++ = '-';
    else if (r % 17 == 0)
        *p++ = '+';
    int ni = (int)(next_rand() % (short_form ? 6 : 22));
    int nf = (int)(next_rand() % (short_form ? 9 : 22));
    if (ni + nf == 0)
        ni = 1;
    for (int i = 0; i < ni; i++)
        *p++ = (char)('0' + next_rand() % 10);
    if (nf || next_rand() % 8 == 0) {
        *p++ = '.';
        for (int i = 0; i < nf; i++)
            *p++ = (char)('0' + next_rand() % 10);
    }
    if (next_rand() % 3 == 0) {
        *p++ = next_rand() % 2 ? 'e' : 'E';
        int ex = (int)(next_rand() % (short_form ? 50 : 700)) - (short_form ? 25 : 350);
        p += sprintf(p, next_rand() % 4 == 0 && ex >= 0 ? "+%d" : "%d", ex);
    }
    *p = '\0';
}

int main(void)
{
    /* clang-format off */
    static const char *fixed[] = {
        "0", "-0", "+0", "0.0", "-0.0", "00012.300e-3", "1.5000", "0.0332211", "178.5000",
        ".5", "5.", "-.5", "1e22", "1e23", "1e-22", "1e-23", "9007199254740992",
        "9007199254740993", "9007199254740993e-5", "12345678901234567890",
        "1234567890123456789", "0.1234567890123456789", "0.30000000000000004",
        "2.2250738585072014e-308", "4.9e-324", "1e-400", "1.7976931348623157e308",
        "1e309", "-1e999", "1e", "1e+", "1e-", "e5", ".", "-", "+", "0.5x", "x",
        "1.2.3", "inf", "-inf", "Infinity", "nan", "NaN", "nan(123)", "0x1p3", "0x1.8p1", "0x1e", "-0X1E", "+0x10", "0x",
        "1e0000000000000000000005", "1.0e-0000000000000001", "123456789e-22",
        "123456789012345e-22", "0.000000000000000000000000000001", "1d5", "1,5",
        "\v1", "12345678901234567e0", "1_000",
    };
    /* clang-format on */
    for (size_t i = 0; i < sizeof fixed / sizeof fixed[0]; i++)
        CHECK_MSG(agree(fixed[i]), "'%s'", fixed[i]);

    /* A field ends at a separator; the rest of the line is not looked at. */
    char line[] = "1.5\t-2e3  0.25x";
    double v;
    char *te;
    CHECK(gn_pab_number(line, line + strlen(line), &v, &te) == GN_PAB_NUM_OK && v == 1.5 &&
          te == line + 3);
    CHECK(gn_pab_number(line + 4, line + strlen(line), &v, &te) == GN_PAB_NUM_OK && v == -2000.0 &&
          te == line + 8);
    CHECK(gn_pab_number(line + 10, line + strlen(line), &v, &te) == GN_PAB_NUM_TEXT);
    /* The limit bounds the field even without a separator there. */
    char cut[] = "0.125999";
    CHECK(gn_pab_number(cut, cut + 5, &v, &te) == GN_PAB_NUM_OK && v == 0.125 &&
          strcmp(cut, "0.125999") == 0);

    char buf[128];
    int bad = 0;
    for (int i = 0; i < 400000 && bad < 5; i++) {
        random_decimal(buf, i % 2);
        if (!agree(buf)) {
            CHECK_MSG(0, "disagrees with strtod: '%s'", buf);
            bad++;
        }
    }
    /* Values shaped like the instrument's: fixed 4-decimal angles, 6-significant values. */
    for (int i = 0; i < 200000 && bad < 10; i++) {
        snprintf(buf, sizeof buf, "%.4f", (double)(next_rand() % 1800000) / 10000.0);
        if (!agree(buf)) {
            CHECK_MSG(0, "disagrees with strtod: '%s'", buf);
            bad++;
        }
        double x = ldexp((double)next_rand(), -(int)(next_rand() % 60));
        snprintf(buf, sizeof buf, "%.*g", 1 + (int)(next_rand() % 17), x);
        if (!agree(buf)) {
            CHECK_MSG(0, "disagrees with strtod: '%s'", buf);
            bad++;
        }
    }
    return check_done("test_pab_number");
}
