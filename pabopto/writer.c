/* writer.c — writes pab-opto files that the reader (and pabopto2bsdf) read back exactly:
 * the caller's header keys verbatim as "#key<TAB>value", then "θ<TAB>φ<TAB>v..." lines
 * with shortest round-trip numbers. Anything that would not survive a re-read (a key with
 * a separator, a newline, a value starting with a separator, a non-finite number,
 * θ outside 0–180) is refused with GN_EINVAL instead of written. */
#include "pab_internal.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

struct gn_pab_writer {
    FILE *fp;
    char *path;
    int channels;
    long line; /* lines written so far */
    int err;   /* first write error, sticky, with its message */
    char msg[GN_ERR_MSG_MAX];
};

/* Record the first write failure on w and copy it into e. */
static int write_failed(gn_pab_writer *w, gn_err *e, int errnum)
{
    if (!w->err) {
        w->err = GN_EIO;
        snprintf(w->msg, sizeof w->msg, "%s:%ld: write error: %s", w->path, w->line + 1,
                 strerror(errnum ? errnum : EIO));
    }
    return gn_err_set(e, w->err, "%s", w->msg);
}

/* A key must be one field without line breaks; a value must not start with a separator
 * (the reader strips those) nor hold a line break. Returns NULL or what is wrong. */
static const char *bad_key(const gn_pab_key *k)
{
    if (!k->key)
        return "NULL key";
    if (strpbrk(k->key, " \t\r\n"))
        return "key contains a space, tab or line break";
    const char *v = k->value ? k->value : "";
    if (v[0] == ' ' || v[0] == '\t')
        return "value starts with a space or tab";
    if (strpbrk(v, "\r\n"))
        return "value contains a line break";
    return NULL;
}

int gn_pab_writer_open(gn_pab_writer **out, const char *path, const gn_pab_key *keys, size_t nkeys,
                       int channels, gn_err *e)
{
    *out = NULL;
    if (!path || (nkeys && !keys))
        return gn_err_set(e, GN_EINVAL, "gn_pab_writer_open: NULL argument");
    if (channels != 1 && channels != 3)
        return gn_err_set(e, GN_EINVAL, "%s: channels must be 1 or 3, not %d", path, channels);
    for (size_t i = 0; i < nkeys; i++) {
        const char *why = bad_key(&keys[i]);
        if (why)
            return gn_err_set(e, GN_EINVAL, "%s: header key %zu ('%.40s'): %s", path, i,
                              keys[i].key ? keys[i].key : "", why);
    }
    gn_pab_writer *w = calloc(1, sizeof *w);
    if (!w || !(w->path = strdup(path))) {
        free(w);
        return gn_err_set(e, GN_ENOMEM, "%s: out of memory", path);
    }
    w->channels = channels;
    w->fp = fopen(path, "w");
    if (!w->fp) {
        int rc = gn_err_set(e, GN_EIO, "%s: cannot create: %s", path, strerror(errno));
        free(w->path);
        free(w);
        return rc;
    }
    for (size_t i = 0; i < nkeys; i++) {
        const char *v = keys[i].value ? keys[i].value : "";
        if (fprintf(w->fp, "#%s\t%s\n", keys[i].key, v) < 0) {
            int rc = write_failed(w, e, errno);
            gn_pab_writer_close(w, NULL);
            return rc;
        }
        w->line++;
    }
    *out = w;
    return 0;
}

int gn_pab_writer_put(gn_pab_writer *w, const gn_pab_sample *s, gn_err *e)
{
    if (!w || !s)
        return gn_err_set(e, GN_EINVAL, "gn_pab_writer_put: NULL argument");
    if (w->err)
        return gn_err_set(e, w->err, "%s", w->msg);
    int nv = w->channels;
    if (!(s->theta >= 0 && s->theta <= 180) || !isfinite(s->phi))
        return gn_err_set(e, GN_EINVAL,
                          "%s:%ld: sample direction (%g, %g) not writable "
                          "(theta must be in 0-180, phi finite)",
                          w->path, w->line + 1, s->theta, s->phi);
    for (int i = 0; i < nv; i++)
        if (!isfinite(s->v[i]))
            return gn_err_set(e, GN_EINVAL, "%s:%ld: sample value %d is not finite", w->path,
                              w->line + 1, i + 1);
    char line[5 * 40];
    size_t n = 0;
    double x[5] = {s->theta, s->phi, s->v[0], s->v[1], s->v[2]};
    for (int i = 0; i < 2 + nv; i++) {
        char num[40];
        gn_fmt_double(num, sizeof num, x[i]);
        size_t l = strlen(num);
        memcpy(line + n, num, l);
        n += l;
        line[n++] = i + 1 < 2 + nv ? '\t' : '\n';
    }
    if (fwrite(line, 1, n, w->fp) != n)
        return write_failed(w, e, errno);
    w->line++;
    return 0;
}

int gn_pab_writer_close(gn_pab_writer *w, gn_err *e)
{
    if (!w)
        return 0;
    if (!w->err && (fflush(w->fp) != 0 || ferror(w->fp)))
        write_failed(w, NULL, errno);
    if (fclose(w->fp) != 0 && !w->err)
        write_failed(w, NULL, errno);
    int rc = w->err;
    if (rc)
        gn_err_set(e, rc, "%s", w->msg);
    free(w->path);
    free(w);
    return rc;
}
