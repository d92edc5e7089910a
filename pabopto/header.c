/* header.c — one '#' header line at a time: split it into key and value, keep it in
 * keys[] (every line, in order, understood or not), and apply the keys RADIANCE's
 * pabopto2bsdf reads (#sample_name, #format:, #intheta, #inphi, #incident_angle, #upphi,
 * #colorimetry:) plus #sample_label and #datapoints_in_file. A key RADIANCE needs that
 * does not parse is an error naming the line; for repeated keys the last one wins, as in
 * RADIANCE. Decision: #intheta/#inphi and #incident_angle that disagree (by more than
 * 1e-9 degrees; φ compared modulo 360) are an error naming both lines, since either
 * choice would silently move the whole file. Header text must be valid UTF-8, and the
 * sample name and label free of control characters (they are shown on terminals). */
#include "pab_internal.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

static int is_sep(char c)
{
    return c == ' ' || c == '\t';
}

/* Write "name:line: <fmt...>" into msg and return GN_EFORMAT. */
__attribute__((format(printf, 5, 6))) static int bad(char *msg, size_t msgsz, const char *name,
                                                     long line, const char *fmt, ...)
{
    int n = snprintf(msg, msgsz, "%s:%ld: ", name, line);
    if (n >= 0 && (size_t)n < msgsz) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(msg + n, msgsz - (size_t)n, fmt, ap);
        va_end(ap);
    }
    return GN_EFORMAT;
}

/* Split [v, lim) into separator-delimited fields; stores up to max (start, end) pairs and
 * returns how many fields there are in total (which may exceed max). */
static int fields(char *v, char *lim, char **start, char **end, int max)
{
    int n = 0;
    char *p = v;
    for (;;) {
        while (p < lim && is_sep(*p))
            p++;
        if (p >= lim)
            return n;
        char *q = p;
        while (q < lim && !is_sep(*q))
            q++;
        if (n < max) {
            start[n] = p;
            end[n] = q;
        }
        n++;
        p = q;
    }
}

/* Parse [v, lim) as exactly n finite numbers into out. Returns 0 or -1. */
static int numbers(char *v, char *lim, double *out, int n)
{
    char *s[3], *e[3];
    int k = fields(v, lim, s, e, 3);
    if (k != n)
        return -1;
    for (int i = 0; i < n; i++) {
        char *te;
        if (gn_pab_number(s[i], lim, &out[i], &te) != GN_PAB_NUM_OK)
            return -1;
    }
    return 0;
}

/* A copy of a #sample_name / #sample_label value without its quotes: the text between the
 * first '"' and the next one (to the end if unclosed), or the whole value, right-trimmed,
 * when it does not start with a quote. NULL only when out of memory. */
static char *unquote(const char *v)
{
    if (v[0] == '"') {
        const char *q = strchr(v + 1, '"');
        return q ? strndup(v + 1, (size_t)(q - v - 1)) : strdup(v + 1);
    }
    size_t n = strlen(v);
    while (n > 0 && is_sep(v[n - 1]))
        n--;
    return strndup(v, n);
}

/* Append (key, value) to h->keys. */
static int keep(gn_pab_header *h, gn_pab_hstate *st, const char *k, size_t klen, const char *v)
{
    if (h->nkeys == st->keys_cap) {
        size_t ncap = st->keys_cap ? st->keys_cap * 2 : 32;
        gn_pab_key *nk = realloc(h->keys, ncap * sizeof *nk);
        if (!nk)
            return GN_ENOMEM;
        h->keys = nk;
        st->keys_cap = ncap;
    }
    char *kc = strndup(k, klen);
    char *vc = strdup(v);
    if (!kc || !vc) {
        free(kc);
        free(vc);
        return GN_ENOMEM;
    }
    h->keys[h->nkeys].key = kc;
    h->keys[h->nkeys].value = vc;
    h->nkeys++;
    return 0;
}

static int key_is(const char *k, size_t klen, const char *want)
{
    return strlen(want) == klen && memcmp(k, want, klen) == 0;
}

/* Same, accepting the key with or without its trailing ':' ("format:" or "format"). */
static int key_is_colon(const char *k, size_t klen, const char *want_colon)
{
    size_t n = strlen(want_colon);
    return (klen == n && memcmp(k, want_colon, n) == 0) ||
           (klen == n - 1 && memcmp(k, want_colon, n - 1) == 0);
}

/* #format: theta phi QUANTITY — QUANTITY is BSDF, DSF, BRDF, BTDF (any case) or a
 * bracketed detector unit such as [uA] (raw, not normalised). */
static int apply_format(gn_pab_header *h, char *v, char *lim, const char *name, long line,
                        char *msg, size_t msgsz)
{
    char *s[4], *e[4];
    int n = fields(v, lim, s, e, 4);
    int ok = n == 3;
    if (ok) {
        char c0 = *e[0], c1 = *e[1]; /* separators, since more fields follow */
        *e[0] = *e[1] = '\0';
        ok = strcasecmp(s[0], "theta") == 0 && strcasecmp(s[1], "phi") == 0;
        *e[0] = c0;
        *e[1] = c1;
    }
    if (!ok)
        goto fail;
    size_t qlen = (size_t)(e[2] - s[2]);
    static const struct {
        const char *name;
        gn_pab_quantity q;
    } known[] = {
        {"BSDF", GN_PAB_BSDF}, {"DSF", GN_PAB_DSF}, {"BRDF", GN_PAB_BRDF}, {"BTDF", GN_PAB_BTDF}};
    for (size_t i = 0; i < sizeof known / sizeof known[0]; i++) {
        if (strlen(known[i].name) == qlen && strncasecmp(s[2], known[i].name, qlen) == 0) {
            free(h->unit);
            h->unit = NULL;
            h->quantity = known[i].q;
            h->normalised = 1;
            return 0;
        }
    }
    if (qlen >= 3 && s[2][0] == '[' && s[2][qlen - 1] == ']') {
        char *u = strndup(s[2], qlen);
        if (!u)
            return GN_ENOMEM;
        free(h->unit);
        h->unit = u;
        h->quantity = GN_PAB_RAW;
        h->normalised = 0;
        return 0;
    }
fail:
    return bad(msg, msgsz, name, line,
               "#format: expected 'theta phi BSDF|DSF|BRDF|BTDF|[unit]', found '%.80s'", v);
}

/* #colorimetry: CIE-Y (one value per line) or CIE-XYZ (three). */
static int apply_colorimetry(gn_pab_header *h, char *v, char *lim, const char *name, long line,
                             char *msg, size_t msgsz)
{
    char *s[2], *e[2];
    if (fields(v, lim, s, e, 2) == 1) {
        size_t n = (size_t)(e[0] - s[0]);
        if (n == 5 && strncasecmp(s[0], "CIE-Y", 5) == 0) {
            h->channels = 1;
            return 0;
        }
        if (n == 7 && strncasecmp(s[0], "CIE-XYZ", 7) == 0) {
            h->channels = 3;
            return 0;
        }
    }
    return bad(msg, msgsz, name, line, "#colorimetry: expected CIE-Y or CIE-XYZ, found '%.80s'", v);
}

/* #datapoints_in_file N — a non-negative decimal integer. */
static int apply_datapoints(gn_pab_header *h, char *v, char *lim, const char *name, long line,
                            char *msg, size_t msgsz)
{
    char *s[2], *e[2];
    if (fields(v, lim, s, e, 2) == 1 && (unsigned)(s[0][0] - '0') < 10) {
        char saved = *e[0];
        *e[0] = '\0';
        errno = 0;
        char *end;
        long n = strtol(s[0], &end, 10);
        int ok = errno == 0 && end == e[0];
        *e[0] = saved;
        if (ok) {
            h->datapoints = n;
            return 0;
        }
    }
    return bad(msg, msgsz, name, line,
               "#datapoints_in_file: expected a non-negative integer, found '%.80s'", v);
}

/* 1 when two incident angles differ (φ: modulo 360). */
static int differ(double a, double b, int is_phi)
{
    double d = fabs(a - b);
    if (is_phi)
        d = fmin(fmod(d, 360.0), 360.0 - fmod(d, 360.0));
    return d > 1e-9;
}

/* Refuse an incident θ or φ given as #key at lineno when the other way of giving it
 * (at line other, value was) says otherwise. */
static int conflict(double now, double was, int is_phi, long other, const char *key,
                    const char *other_key, const char *name, long lineno, char *msg,
                    size_t msgsz)
{
    if (!other || !differ(now, was, is_phi))
        return 0;
    char a[32], b[32];
    gn_fmt_double(a, sizeof a, now);
    gn_fmt_double(b, sizeof b, was);
    return bad(msg, msgsz, name, lineno,
               "#%s: incident %s %s conflicts with #%s at line %ld (%s)", key,
               is_phi ? "phi" : "theta", a, other_key, other, b);
}

/* Check an incident polar angle read at this line. */
static int check_theta_i(double t, const char *key, const char *name, long line, char *msg,
                         size_t msgsz)
{
    if (t >= 0 && t <= 180)
        return 0;
    return bad(msg, msgsz, name, line, "#%s: incident theta %.17g outside 0-180", key, t);
}

int gn_pab_header_line(gn_pab_header *h, gn_pab_hstate *st, char *line, size_t len,
                       const char *name, long lineno, char *msg, size_t msgsz)
{
    char *lim = line + len;
    if (memchr(line, '\0', len))
        return bad(msg, msgsz, name, lineno, "NUL byte in header line");
    long at = gn_utf8_invalid_at(line, len);
    if (at >= 0)
        return bad(msg, msgsz, name, lineno,
                   "header text is not valid UTF-8 (byte 0x%02x at column %ld)",
                   (unsigned char)line[at], at + 1);
    char *k = line + 1;
    char *ke = k;
    while (ke < lim && !is_sep(*ke))
        ke++;
    char *v = ke;
    while (v < lim && is_sep(*v))
        v++;
    size_t klen = (size_t)(ke - k);
    int rc = keep(h, st, k, klen, v);
    if (rc)
        return rc;

    double x[2];
    if (key_is(k, klen, "sample_name") || key_is(k, klen, "sample_label")) {
        char **dst = key_is(k, klen, "sample_name") ? &h->sample_name : &h->sample_label;
        char *u = unquote(v);
        if (!u)
            return GN_ENOMEM;
        long c = gn_text_control_at(u, strlen(u));
        if (c >= 0) {
            unsigned cp = (unsigned char)u[c];
            if (cp == 0xc2) /* a C1 control, U+0080-U+009F */
                cp = (unsigned char)u[c + 1];
            free(u);
            return bad(msg, msgsz, name, lineno, "#%.*s: control character U+%04X in the name",
                       (int)klen, k, cp);
        }
        free(*dst);
        *dst = u;
    } else if (key_is_colon(k, klen, "format:")) {
        rc = apply_format(h, v, lim, name, lineno, msg, msgsz);
        if (rc)
            return rc;
        st->format_line = lineno;
    } else if (key_is(k, klen, "intheta")) {
        if (numbers(v, lim, x, 1))
            return bad(msg, msgsz, name, lineno,
                       "#intheta: expected one number (degrees), found '%.80s'", v);
        if ((rc = check_theta_i(x[0], "intheta", name, lineno, msg, msgsz)) ||
            (rc = conflict(x[0], st->incident[0], 0, st->incident_line, "intheta",
                           "incident_angle", name, lineno, msg, msgsz)))
            return rc;
        h->theta_i = st->intheta = x[0];
        st->theta_line = st->intheta_line = lineno;
    } else if (key_is(k, klen, "inphi")) {
        if (numbers(v, lim, x, 1))
            return bad(msg, msgsz, name, lineno,
                       "#inphi: expected one number (degrees), found '%.80s'", v);
        if ((rc = conflict(x[0], st->incident[1], 1, st->incident_line, "inphi",
                           "incident_angle", name, lineno, msg, msgsz)))
            return rc;
        h->phi_i = st->inphi = x[0];
        st->phi_line = st->inphi_line = lineno;
    } else if (key_is(k, klen, "incident_angle")) {
        if (numbers(v, lim, x, 2))
            return bad(msg, msgsz, name, lineno,
                       "#incident_angle: expected two numbers (theta phi, degrees), found "
                       "'%.80s'",
                       v);
        if ((rc = check_theta_i(x[0], "incident_angle", name, lineno, msg, msgsz)) ||
            (rc = conflict(x[0], st->intheta, 0, st->intheta_line, "incident_angle", "intheta",
                           name, lineno, msg, msgsz)) ||
            (rc = conflict(x[1], st->inphi, 1, st->inphi_line, "incident_angle", "inphi", name,
                           lineno, msg, msgsz)))
            return rc;
        h->theta_i = st->incident[0] = x[0];
        h->phi_i = st->incident[1] = x[1];
        st->theta_line = st->phi_line = st->incident_line = lineno;
    } else if (key_is(k, klen, "upphi")) {
        if (numbers(v, lim, x, 1))
            return bad(msg, msgsz, name, lineno,
                       "#upphi: expected one number (degrees), found '%.80s'", v);
        h->upphi = x[0];
    } else if (key_is_colon(k, klen, "colorimetry:")) {
        return apply_colorimetry(h, v, lim, name, lineno, msg, msgsz);
    } else if (key_is(k, klen, "datapoints_in_file")) {
        if ((rc = apply_datapoints(h, v, lim, name, lineno, msg, msgsz)))
            return rc;
        st->datapoints_line = lineno;
    }
    return 0;
}

void gn_pab_header_free(gn_pab_header *h)
{
    if (!h)
        return;
    for (size_t i = 0; i < h->nkeys; i++) {
        free(h->keys[i].key);
        free(h->keys[i].value);
    }
    free(h->keys);
    free(h->sample_name);
    free(h->sample_label);
    free(h->unit);
    memset(h, 0, sizeof *h);
}

const char *gn_pab_quantity_name(gn_pab_quantity q)
{
    switch (q) {
    case GN_PAB_BSDF: return "BSDF";
    case GN_PAB_DSF: return "DSF";
    case GN_PAB_BRDF: return "BRDF";
    case GN_PAB_BTDF: return "BTDF";
    case GN_PAB_RAW: return "RAW";
    }
    return "?";
}
