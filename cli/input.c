/* input.c — what `gonio interp`, `ttree` and `klems` share: measured samples from a run of
 * a session database or from Mountain files (weighted by solid angle, a fraction held
 * out for the error figures), a stored representation opened by content, progress on a
 * terminal, and the figures every stage prints (wall time, peak memory). */
#include "input.h"

#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <errno.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

double cli_wall(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

long cli_peak_rss_kb(void)
{
    struct rusage ru;
    return getrusage(RUSAGE_SELF, &ru) == 0 ? ru.ru_maxrss : -1;
}

int cli_num(const char *s, double lo, double hi, double *v)
{
    if (!s)
        return 0;
    char *end;
    double x = strtod(s, &end);
    if (end == s || *end || !(x >= lo && x <= hi))
        return -1;
    *v = x;
    return 0;
}

int cli_opt_num(const char *opt, const char *s, double lo, double hi, int whole, double *v,
                char *msg, size_t n)
{
    if (!s)
        return 0;
    double x = 0;
    const char *kind = whole ? "a whole number" : "a number";
    if (!*s)
        snprintf(msg, n, "--%s: empty value (%s in %g..%g)", opt, kind, lo, hi);
    else if (cli_strict_num(s, &x))
        snprintf(msg, n, "--%s '%s': not %s (%g..%g)", opt, s, kind, lo, hi);
    else if (!(x >= lo && x <= hi))
        snprintf(msg, n, "--%s %s: out of range %g..%g", opt, s, lo, hi);
    else if (whole && x != floor(x))
        snprintf(msg, n, "--%s %s: not a whole number (%g..%g)", opt, s, lo, hi);
    else {
        *v = x;
        return 0;
    }
    return -1;
}

int cli_out_ok(const char *out, gn_err *e)
{
    struct stat sb;
    if (stat(out, &sb) == 0 && S_ISDIR(sb.st_mode))
        return gn_err_set(e, GN_EINVAL, "%s: cannot create: Is a directory", out);
    size_t n = strlen(out);
    char *dir = malloc(n + 2);
    if (!dir)
        return gn_err_set(e, GN_ENOMEM, "%s: out of memory", out);
    memcpy(dir, out, n + 1);
    char *slash = strrchr(dir, '/');
    if (!slash)
        snprintf(dir, n + 2, ".");
    else if (slash == dir)
        dir[1] = 0;
    else
        *slash = 0;
    int rc = 0;
    if (stat(dir, &sb) != 0)
        rc = gn_err_set(e, GN_EIO, "%s: cannot create: %s: %s", out, dir, strerror(errno));
    else if (!S_ISDIR(sb.st_mode))
        rc = gn_err_set(e, GN_EIO, "%s: cannot create: %s is not a directory", out, dir);
    else if (access(dir, W_OK | X_OK) != 0)
        rc = gn_err_set(e, GN_EIO, "%s: cannot create: %s: %s", out, dir, strerror(errno));
    free(dir);
    return rc;
}

/* Whether a and b name the same file: the same text, or the same device and inode. */
static int same_file(const char *a, const char *b)
{
    struct stat sa, sb;
    return strcmp(a, b) == 0 || (stat(a, &sa) == 0 && stat(b, &sb) == 0 && sa.st_dev == sb.st_dev &&
                                 sa.st_ino == sb.st_ino);
}

int cli_files_ok(const char *out, const char *const *files, int n, const char *truth, char *msg,
                 size_t len)
{
    for (int k = 0; k < n; k++)
        for (int j = 0; j < k; j++)
            if (same_file(files[j], files[k])) {
                snprintf(msg, len,
                         "%s: given twice (arguments %d and %d): its samples would count "
                         "double",
                         files[k], j + 1, k + 1);
                return -1;
            }
    for (int k = 0; k <= n; k++) {
        const char *in = k < n ? files[k] : truth;
        if (in && same_file(in, out)) {
            if (k < n)
                snprintf(msg, len, "-o %s is also input argument %d: it would be replaced", out,
                         k + 1);
            else
                snprintf(msg, len, "-o %s is also the --truth file: it would be replaced", out);
            return -1;
        }
    }
    return 0;
}

int cli_load_data(const char *db, long long run, const char *const *files, int nfiles,
                  double holdout, gn_fit_data *d, gn_err *e)
{
    gn_fit_data_init(d);
    int rc = 0;
    if (db)
        rc = gn_fit_data_load_store(d, db, run, e);
    /* a stored representation among Mountain files would get a Mountain parse error */
    for (int k = 0; k < nfiles && !rc; k++)
        if (cli_is_repr(files[k]))
            rc = gn_err_set(e, GN_EINVAL,
                            "%s: a stored representation (interpolant, fit or XML), not a "
                            "Mountain file (gonio ttree and klems take one alone)",
                            files[k]);
    /* the files parsed and weighed on the cores side by side (fit/data_pab_many.c) */
    int weighted = 0;
    if (!rc && nfiles > 0)
        rc = gn_fit_data_load_pab_files(d, files, nfiles, 0, 8, &weighted, e);
    if (!rc && d->n == 0)
        rc = gn_err_set(e, GN_EINVAL, "no samples in the input");
    if (!rc && !weighted)
        rc = gn_fit_data_weights(d, 8, e);
    if (!rc && holdout > 0)
        gn_fit_data_hold_out(d, holdout, 1);
    if (rc)
        gn_fit_data_free(d);
    return rc;
}

int cli_is_repr(const char *path)
{
    /* only a regular file is probed: reading a FIFO (a process substitution) would eat
     * what the Mountain reader needs, and a stored representation is always a file */
    struct stat sb;
    if (stat(path, &sb) != 0 || !S_ISREG(sb.st_mode))
        return 0;
    FILE *f = fopen(path, "rb");
    if (!f)
        return 0;
    /* a UTF-8 byte-order mark before the text is skipped, as the Mountain reader does */
    unsigned char bom[3];
    if (fread(bom, 1, 3, f) != 3 || memcmp(bom, "\xef\xbb\xbf", 3) != 0)
        rewind(f);
    int c;
    while ((c = fgetc(f)) != EOF && (c == ' ' || c == '\t' || c == '\r' || c == '\n'))
        ;
    fclose(f);
    if (c == '{' || c == '<')
        return 1;
    /* Mountain files are text starting with '#' or a number; anything else binary is
     * taken for an interpolant and its loader says if it is not one. */
    return !(c == '#' || (c >= '0' && c <= '9') || c == '-' || c == '+' || c == '.' || c == EOF);
}

static void progress_fn(void *ctx, const char *stage, double frac)
{
    const char *cmd = ctx;
    fprintf(stderr, "\rgonio %s: %-12s %3.0f%%", cmd, stage, 100.0 * frac);
    if (frac >= 1)
        fputs("   \n", stderr);
    fflush(stderr);
}

gn_interp_progress_fn cli_progress(int quiet)
{
    return !quiet && isatty(2) ? progress_fn : NULL;
}

void cli_errors_print(const json_t *errs)
{
    const char *side;
    json_t *s;
    json_object_foreach((json_t *)errs, side, s)
    {
        const char *set;
        json_t *h;
        json_object_foreach(s, set, h)
        {
            printf("%-12s %-16s n %-7lld rel-RMS %.4g  log-RMS %.4g", side, set,
                   (long long)json_integer_value(json_object_get(h, "n")),
                   json_real_value(json_object_get(h, "rel_rms")),
                   json_real_value(json_object_get(h, "log_rms")));
            json_t *r = json_object_get(h, "rel_rms_reversed");
            if (r)
                printf("  reversed rel-RMS %.4g  log-RMS %.4g  reciprocity gap %.3g (%lld pairs)",
                       json_real_value(r), json_real_value(json_object_get(h, "log_rms_reversed")),
                       json_real_value(json_object_get(h, "reciprocity_gap")),
                       (long long)json_integer_value(json_object_get(h, "reciprocity_pairs")));
            printf("\n");
        }
    }
}
