/* stage_util.c — small helpers the stages share: artifact rows, hashing a run's streams
 * by a predicate, and the files a row names with their sizes. */
#include "stage.h"

#include <errno.h>
#include <limits.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

int proc_rows_add(proc_rows *r, const char *kind, char *path, char *content, size_t len,
                  json_t *metrics, gn_err *e)
{
    if (!metrics || r->n == (int)(sizeof r->v / sizeof r->v[0])) {
        free(path);
        free(content);
        json_decref(metrics);
        return gn_err_set(e, GN_ENOMEM, "process: cannot record the %s artifact", kind);
    }
    r->v[r->n++] = (proc_row){kind, path, content, len, metrics};
    return 0;
}

typedef struct hash_ctx {
    proc_ctx *c;
    gn_hash *h;
    int (*keep)(const gn_stream_info *si);
    int n;
    gn_err *e;
} hash_ctx;

static int on_stream(void *ctx, const gn_stream_info *si)
{
    hash_ctx *x = ctx;
    if (!x->keep(si))
        return 0;
    int64_t last = 0;
    int rc = gn_store_stream_last_sample(x->c->s, si->id, &last, x->e);
    if (rc)
        return rc;
    gn_hash_u64(x->h, (uint64_t)si->id);
    gn_hash_str(x->h, si->kind);
    gn_hash_f64(x->h, si->theta_i);
    gn_hash_f64(x->h, si->phi_i);
    gn_hash_u64(x->h, (uint64_t)si->hemisphere);
    gn_hash_str(x->h, si->quantity);
    gn_hash_str(x->h, si->source);
    gn_hash_u64(x->h, (uint64_t)si->normalised);
    gn_hash_u64(x->h, (uint64_t)si->samples);
    gn_hash_u64(x->h, (uint64_t)last);
    x->n++;
    return 0;
}

int proc_hash_streams(proc_ctx *c, gn_hash *h, int (*keep)(const gn_stream_info *si), int *n,
                      gn_err *e)
{
    hash_ctx x = {c, h, keep, 0, e};
    int rc = gn_store_streams(c->s, c->run, on_stream, &x, e);
    if (n)
        *n = x.n;
    return rc;
}

long long proc_file_size(const char *path)
{
    struct stat st;
    if (!path || stat(path, &st) != 0 || !S_ISREG(st.st_mode))
        return -1;
    return (long long)st.st_size;
}

void proc_files_add(json_t *files, const char *path)
{
    json_array_append_new(
        files, json_pack("{s:s,s:I}", "path", path, "bytes", (json_int_t)proc_file_size(path)));
}

/* mkdir -p of path (each missing component, mode 0777 before umask). */
static int make_dirs(const char *path, gn_err *e)
{
    char buf[4096];
    if (snprintf(buf, sizeof buf, "%s", path) >= (int)sizeof buf)
        return gn_err_set(e, GN_EINVAL, "%s: path too long", path);
    for (char *p = buf + 1;; p++) {
        if (*p == '/' || *p == 0) {
            char save = *p;
            *p = 0;
            if (mkdir(buf, 0777) != 0 && errno != EEXIST)
                return gn_err_set(e, GN_EIO, "%s: cannot create directory: %s", buf,
                                  strerror(errno));
            *p = save;
            if (!save)
                break;
        }
    }
    struct stat st;
    if (stat(path, &st) != 0 || !S_ISDIR(st.st_mode))
        return gn_err_set(e, GN_EIO, "%s: not a directory", path);
    return 0;
}

int proc_out_dir(proc_ctx *c, gn_err *e)
{
    if (c->out_made)
        return 0;
    int rc = make_dirs(c->out_dir, e);
    char real[4096];
    if (!rc && !realpath(c->out_dir, real))
        rc = gn_err_set(e, GN_EIO, "%s: %s", c->out_dir, strerror(errno));
    if (!rc) {
        memcpy(c->out_dir, real, strlen(real) + 1);
        c->out_made = 1;
    }
    return rc;
}

int proc_is_fittable(const gn_stream_info *si)
{
    return strcmp(si->kind, "primary") == 0 && si->normalised && si->hemisphere &&
           strcmp(si->quantity, "raw") != 0;
}
