/* reader.c — the streaming pab-opto reader: gn_pab_open parses the header (up to and
 * including the first data line, which it keeps for gn_pab_next), then gn_pab_next turns
 * one data line at a time into a sample and checks it the way pabopto2bsdf would: field
 * count, real finite numbers, θ in 0–180, every output on one side of the sample.
 * Memory is the reader, the header and one line buffer, whatever the file size.
 * Decision: a file whose header is fine but that has no data line is an error ("no data
 * lines"), since nothing downstream can use it (RADIANCE would silently produce nothing).
 * Line ends are LF or CRLF; a UTF-8 byte-order mark at the start is skipped; CR-only line
 * ends (old Mac) are refused by name rather than read as one long line. A file that
 * declares #datapoints_in_file must hold exactly that many data lines (a truncated
 * export is refused, not imported). */
#include "pab_internal.h"

#include <errno.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#define GN_PAB_BUF_INITIAL ((size_t)64 * 1024)

struct gn_pab_reader {
    FILE *fp;
    int own;    /* fclose fp in gn_pab_close */
    char *name; /* for messages */
    gn_pab_header h;
    gn_pab_hstate st;
    gn_pab_lines lines;
    long line;     /* number of the last line taken from the input */
    char *pending; /* first data line, read by the header parse, not yet returned */
    size_t pending_len;
    int in_back;    /* incident direction on the back side (θi > 90) */
    int out_back;   /* side of the outputs so far: -1 none yet, 0 front, 1 back */
    long side_line; /* first data line, which fixed out_back */
    int hemi;       /* 'r', 't' or 0 */
    long nsamples;  /* data lines returned so far */
    int done;       /* end of input returned */
    int err;        /* sticky error code, with its message */
    char msg[GN_ERR_MSG_MAX];
};

static int is_sep(char c)
{
    return c == ' ' || c == '\t';
}

/* Record a failure at `line` as "name:line: ..." (sticky), copy it into e, return code. */
__attribute__((format(printf, 5, 6))) static int fail(gn_pab_reader *r, gn_err *e, int code,
                                                      long line, const char *fmt, ...)
{
    int n = snprintf(r->msg, sizeof r->msg, "%s:%ld: ", r->name, line);
    if (n >= 0 && (size_t)n < sizeof r->msg) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(r->msg + n, sizeof r->msg - (size_t)n, fmt, ap);
        va_end(ap);
    }
    r->err = code;
    return gn_err_set(e, code, "%s", r->msg);
}

/* Take the next line (without '\n' or a trailing '\r'). Returns 1, 0 at end, or a
 * negative code already recorded with the line number it happened at. */
static int take_line(gn_pab_reader *r, char **line, size_t *len, gn_err *e)
{
    int rc = gn_pab_lines_next(&r->lines, line, len);
    if (rc == 1) {
        r->line++;
        if (r->line == 1 && *len >= 3 && memcmp(*line, "\xef\xbb\xbf", 3) == 0) {
            *line += 3; /* UTF-8 byte-order mark */
            *len -= 3;
        }
        if (*len > 0 && (*line)[*len - 1] == '\r')
            (*line)[--*len] = '\0';
        if (memchr(*line, '\r', *len))
            return fail(r, e, GN_EFORMAT, r->line,
                        "carriage return inside a line: CR-only line endings are not "
                        "supported (convert the file to LF or CRLF line endings)");
        return 1;
    }
    if (rc == 0)
        return 0;
    if (rc == GN_EIO)
        return fail(r, e, GN_EIO, r->line + 1, "read error: %s", strerror(errno));
    if (rc == GN_ERANGE && r->lines.long_has_cr)
        return fail(r, e, GN_EFORMAT, r->line + 1,
                    "line longer than %zu bytes with carriage returns in it: CR-only line "
                    "endings are not supported (convert the file to LF or CRLF line endings)",
                    r->lines.max);
    if (rc == GN_ERANGE)
        return fail(r, e, GN_EFORMAT, r->line + 1, "line longer than %zu bytes", r->lines.max);
    return fail(r, e, GN_ENOMEM, r->line + 1, "out of memory");
}

/* Read header lines up to the first data line and check the header is usable. */
static int parse_header(gn_pab_reader *r, gn_err *e)
{
    long nonblank = 0;
    char *line;
    size_t len;
    int rc;
    while ((rc = take_line(r, &line, &len, e)) == 1) {
        char *p = line, *lim = line + len;
        while (p < lim && is_sep(*p))
            p++;
        if (p == lim)
            continue;
        nonblank++;
        if (*p != '#') {
            r->pending = line;
            r->pending_len = len;
            break;
        }
        rc = gn_pab_header_line(&r->h, &r->st, p, (size_t)(lim - p), r->name, r->line, r->msg,
                                sizeof r->msg);
        if (rc == GN_ENOMEM)
            return fail(r, e, rc, r->line, "out of memory");
        if (rc) {
            r->err = rc;
            return gn_err_set(e, rc, "%s", r->msg);
        }
    }
    if (rc < 0)
        return rc;
    if (nonblank == 0)
        return fail(r, e, GN_EFORMAT, 1, "empty file");
    if (!r->st.format_line)
        return fail(r, e, GN_EFORMAT, r->line,
                    "header has no '#format: theta phi BSDF|DSF|BRDF|BTDF|[unit]' line");
    if (!r->st.theta_line || !r->st.phi_line)
        return fail(r, e, GN_EFORMAT, r->line,
                    "header has no incident %s (need #intheta and #inphi, or #incident_angle)",
                    !r->st.theta_line ? (!r->st.phi_line ? "direction" : "theta") : "phi");
    if (!r->pending)
        return fail(r, e, GN_EFORMAT, r->line, "no data lines after the header");
    r->in_back = r->h.theta_i > 90;
    return 0;
}

/* Set up a reader on fp; on failure frees it (closing fp when own). */
static int open_common(gn_pab_reader **out, FILE *fp, int own, const char *name, gn_err *e)
{
    *out = NULL;
    gn_pab_reader *r = calloc(1, sizeof *r);
    if (!r) {
        if (own)
            fclose(fp);
        return gn_err_set(e, GN_ENOMEM, "%s: out of memory", name);
    }
    r->fp = fp;
    r->own = own;
    r->out_back = -1;
    r->h.channels = 1;
    r->h.datapoints = -1;
    r->h.normalised = 1;
    r->name = strdup(name);
    if (!r->name || gn_pab_lines_init(&r->lines, fp, GN_PAB_BUF_INITIAL, GN_PAB_LINE_MAX)) {
        gn_pab_close(r);
        return gn_err_set(e, GN_ENOMEM, "%s: out of memory", name);
    }
    int rc = parse_header(r, e);
    if (rc) {
        gn_pab_close(r);
        return rc;
    }
    *out = r;
    return 0;
}

int gn_pab_open(gn_pab_reader **out, const char *path, gn_err *e)
{
    if (!out || !path)
        return gn_err_set(e, GN_EINVAL, "gn_pab_open: NULL argument");
    *out = NULL;
    FILE *fp = fopen(path, "r");
    if (!fp)
        return gn_err_set(e, GN_EIO, "%s: cannot open: %s", path, strerror(errno));
    return open_common(out, fp, 1, path, e);
}

int gn_pab_open_fp(gn_pab_reader **out, FILE *fp, const char *name, gn_err *e)
{
    if (!out || !fp)
        return gn_err_set(e, GN_EINVAL, "gn_pab_open_fp: NULL argument");
    return open_common(out, fp, 0, name ? name : "(stream)", e);
}

const gn_pab_header *gn_pab_header_get(const gn_pab_reader *r)
{
    return r ? &r->h : NULL;
}

int gn_pab_hemisphere(const gn_pab_reader *r)
{
    return r ? r->hemi : 0;
}

/* Parse the data line [p, lim) (p at its first field) into *s and check it. */
static int data_line(gn_pab_reader *r, gn_pab_sample *s, char *p, char *lim, gn_err *e)
{
    const int want = 2 + r->h.channels;
    double x[5];
    int k = 0;
    for (;;) {
        while (p < lim && is_sep(*p))
            p++;
        if (p >= lim)
            break;
        if (k == want) {
            while (p < lim) { /* count the surplus fields for the message */
                while (p < lim && !is_sep(*p))
                    p++;
                k++;
                while (p < lim && is_sep(*p))
                    p++;
            }
            break;
        }
        char *te;
        int rc = gn_pab_number(p, lim, &x[k], &te);
        if (rc != GN_PAB_NUM_OK) {
            int n = (int)(te - p) > 40 ? 40 : (int)(te - p);
            return fail(r, e, GN_EFORMAT, r->line, "field %d: '%.*s' is not %s", k + 1, n, p,
                        rc == GN_PAB_NUM_HEX        ? "a decimal number (no hexadecimal here)"
                        : rc == GN_PAB_NUM_NONFINITE ? "a finite number"
                                                     : "a number");
        }
        k++;
        p = te;
    }
    if (k != want)
        return fail(r, e, GN_EFORMAT, r->line, "expected %d numbers (%s), found %d", want,
                    want == 3 ? "theta phi value" : "theta phi X Y Z", k);
    char buf[40];
    if (!(x[0] >= 0 && x[0] <= 180)) {
        gn_fmt_double(buf, sizeof buf, x[0]);
        return fail(r, e, GN_EFORMAT, r->line, "theta %s outside 0-180", buf);
    }
    int back = x[0] > 90;
    if (r->out_back < 0) {
        r->out_back = back;
        r->side_line = r->line;
        r->hemi = back == r->in_back ? 'r' : 't';
    } else if (back != r->out_back) {
        gn_fmt_double(buf, sizeof buf, x[0]);
        return fail(r, e, GN_EFORMAT, r->line,
                    "output on both sides of the sample: theta %s is on the %s but line %ld "
                    "is on the %s (front: theta <= 90); put reflection and transmission in "
                    "separate files",
                    buf, back ? "back" : "front", r->side_line, back ? "front" : "back");
    }
    s->theta = x[0];
    s->phi = x[1];
    s->v[0] = x[2];
    s->v[1] = want == 5 ? x[3] : 0;
    s->v[2] = want == 5 ? x[4] : 0;
    s->line = r->line;
    return 1;
}

int gn_pab_next(gn_pab_reader *r, gn_pab_sample *s, gn_err *e)
{
    if (!r || !s)
        return gn_err_set(e, GN_EINVAL, "gn_pab_next: NULL argument");
    if (r->err)
        return gn_err_set(e, r->err, "%s", r->msg);
    if (r->done)
        return 0;
    for (;;) {
        char *line;
        size_t len;
        if (r->pending) {
            line = r->pending;
            len = r->pending_len;
            r->pending = NULL;
        } else {
            int rc = take_line(r, &line, &len, e);
            if (rc < 0)
                return rc;
            if (rc == 0) {
                if (r->h.datapoints >= 0 && r->nsamples != r->h.datapoints)
                    return fail(r, e, GN_EFORMAT, r->st.datapoints_line,
                                "#datapoints_in_file says %ld data points, the file has %ld "
                                "(truncated?)",
                                r->h.datapoints, r->nsamples);
                r->done = 1;
                return 0;
            }
        }
        char *p = line, *lim = line + len;
        while (p < lim && is_sep(*p))
            p++;
        if (p == lim)
            continue;
        if (*p == '#')
            return fail(r, e, GN_EFORMAT, r->line,
                        "header line after data (data starts at line %ld)", r->side_line);
        int rc = data_line(r, s, p, lim, e);
        if (rc == 1 && r->h.datapoints >= 0 && r->nsamples == r->h.datapoints)
            return fail(r, e, GN_EFORMAT, r->line,
                        "data point %ld, but #datapoints_in_file at line %ld says %ld",
                        r->nsamples + 1, r->st.datapoints_line, r->h.datapoints);
        r->nsamples += rc == 1;
        return rc;
    }
}

void gn_pab_close(gn_pab_reader *r)
{
    if (!r)
        return;
    gn_pab_lines_free(&r->lines);
    gn_pab_header_free(&r->h);
    if (r->own && r->fp)
        fclose(r->fp);
    free(r->name);
    free(r);
}
