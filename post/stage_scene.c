/* stage_scene.c — what the stage runner does for a scene spec (post.h gn_process): the
 * components a run measured, told from its primary streams before any stage runs (so a
 * scene asking for more fails before any work), and, after the chain, the pruning of the
 * run's artifacts down to what the scene needs: the latest execution of every stage that
 * ran or was unchanged is kept, every other row of the runner's stages goes, with the
 * files it names inside the output directory that no kept row names. */
#include "stage.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct parts_ctx {
    unsigned parts;
} parts_ctx;

static int on_stream(void *ctx, const gn_stream_info *si)
{
    parts_ctx *x = ctx;
    if (strcmp(si->kind, "primary") != 0 || si->samples <= 0 ||
        (si->hemisphere != 'r' && si->hemisphere != 't'))
        return 0;
    int back = si->theta_i > 90;
    gn_part p =
        si->hemisphere == 'r' ? (back ? GN_PART_RB : GN_PART_RF) : (back ? GN_PART_TB : GN_PART_TF);
    x->parts |= 1u << p;
    if (si->channels == 3)
        x->parts |= GN_SCENE_MEASURED_3CH;
    return 0;
}

int proc_measured_parts(proc_ctx *c, unsigned *parts, gn_err *e)
{
    parts_ctx x = {0};
    int rc = gn_store_streams(c->s, c->run, on_stream, &x, e);
    *parts = x.parts;
    return rc;
}

/* One artifact row as the pruning sees it. */
typedef struct arow {
    int64_t id;
    char *stage;
    json_t *files; /* array of paths (path and metrics.files[].path) */
    int drop;
} arow;

typedef struct rows_ctx {
    arow *v;
    size_t n, cap;
    int oom;
} rows_ctx;

static int on_artifact(void *ctx, const gn_artifact_info *ai)
{
    rows_ctx *x = ctx;
    if (x->n == x->cap) {
        size_t cap = x->cap ? 2 * x->cap : 64;
        arow *nv = realloc(x->v, cap * sizeof *nv);
        if (!nv) {
            x->oom = 1;
            return 1;
        }
        x->v = nv, x->cap = cap;
    }
    arow *r = &x->v[x->n];
    r->id = ai->id;
    r->stage = strdup(ai->stage ? ai->stage : "");
    r->files = json_array();
    r->drop = 0;
    if (!r->stage || !r->files) {
        free(r->stage);
        json_decref(r->files);
        x->oom = 1;
        return 1;
    }
    x->n++;
    if (ai->path)
        json_array_append_new(r->files, json_string(ai->path));
    json_error_t je;
    json_t *m = ai->metrics ? json_loads(ai->metrics, 0, &je) : NULL;
    size_t k;
    json_t *f;
    json_array_foreach(json_object_get(m, "files"), k, f)
    {
        const char *p = json_string_value(json_object_get(f, "path"));
        if (p)
            json_array_append_new(r->files, json_string(p));
    }
    json_decref(m);
    return 0;
}

/* Whether path is named by a row that stays. */
static int kept_file(const rows_ctx *x, const char *path)
{
    for (size_t k = 0; k < x->n; k++) {
        if (x->v[k].drop)
            continue;
        size_t j;
        json_t *f;
        json_array_foreach(x->v[k].files, j, f)
        {
            if (strcmp(json_string_value(f), path) == 0)
                return 1;
        }
    }
    return 0;
}

int proc_scene_prune(proc_ctx *c, const gn_stage_report *st, int nst, int64_t *removed, gn_err *e)
{
    *removed = 0;
    rows_ctx x = {0};
    int rc = gn_store_artifacts(c->s, c->run, NULL, on_artifact, &x, e);
    if (!rc && x.oom)
        rc = gn_err_set(e, GN_ENOMEM, "run %lld: out of memory reading artifacts",
                        (long long)c->run);
    for (size_t k = 0; k < x.n && !rc; k++) {
        arow *r = &x.v[k];
        for (int s = 0; s < nst; s++) {
            if (strcmp(st[s].name, r->stage) != 0)
                continue;
            int keep = st[s].status != GN_STAGE_NOT_NEEDED && r->id >= st[s].first_artifact &&
                       r->id <= st[s].last_artifact;
            r->drop = !keep;
        }
    }
    if (!rc)
        rc = gn_store_begin(c->s, e);
    for (size_t k = 0; k < x.n && !rc; k++) {
        if (!x.v[k].drop)
            continue;
        int gone = 0;
        rc = gn_store_artifact_delete(c->s, c->run, x.v[k].id, &gone, e);
        *removed += gone;
    }
    if (!rc)
        rc = gn_store_commit(c->s, e);
    else
        gn_store_rollback(c->s);
    /* the files, once the rows are gone: only inside this invocation's output directory */
    size_t n = strlen(c->out_dir);
    for (size_t k = 0; k < x.n && !rc; k++) {
        if (!x.v[k].drop)
            continue;
        size_t j;
        json_t *f;
        json_array_foreach(x.v[k].files, j, f)
        {
            const char *p = json_string_value(f);
            if (strncmp(p, c->out_dir, n) == 0 && p[n] == '/' && !kept_file(&x, p) &&
                remove(p) != 0 && errno != ENOENT)
                rc = gn_err_set(e, GN_EIO,
                                "%s: cannot remove (an artifact the scene does not "
                                "need): %s",
                                p, strerror(errno));
        }
    }
    for (size_t k = 0; k < x.n; k++) {
        free(x.v[k].stage);
        json_decref(x.v[k].files);
    }
    free(x.v);
    return rc;
}
