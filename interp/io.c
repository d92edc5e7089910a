/* io.c — the interpolant as a versioned binary file: magic "GNINTERP", version, a byte-order
 * mark, the build statistics, per incident side the mesh (vertices with their lobes,
 * triangles, edges with their transport plans, boundary), and a 64-bit FNV-1a checksum
 * of everything after the header. Version 2 adds each DSF's support after its lobes (on,
 * centre, IP_NSUP float radii), version 3 the data's edge (ze, a double) after that;
 * version 1 files load with no supports, versions 1 and 2 with no edges. Little-endian host
 * layout (the byte-order mark refuses a foreign file). Saving writes a new file beside the
 * path and renames it over the path (base.h gn_out_begin), so a failed save leaves an
 * older file as it was. Loading checks every count against the bytes left and every index
 * against its range, and names path:offset and the field on failure. */
#include "internal.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define MAGIC "GNINTERP"
#define VERSION 3u /* 2: each DSF's support (ip_sup) after its lobes; 3: its edge; 1, 2 read */
#define BOM 0x01020304u

typedef struct wbuf {
    unsigned char *b;
    size_t n, cap;
    int err;
} wbuf;

static void put(wbuf *w, const void *p, size_t n)
{
    if (w->err)
        return;
    if (w->n + n > w->cap) {
        size_t nc = w->cap ? w->cap : 4096;
        while (nc < w->n + n)
            nc *= 2;
        unsigned char *nb = realloc(w->b, nc);
        if (!nb) {
            w->err = 1;
            return;
        }
        w->b = nb;
        w->cap = nc;
    }
    memcpy(w->b + w->n, p, n);
    w->n += n;
}

static void put_i32(wbuf *w, int32_t v)
{
    put(w, &v, sizeof v);
}
static void put_u64(wbuf *w, uint64_t v)
{
    put(w, &v, sizeof v);
}
static void put_f64(wbuf *w, double v)
{
    put(w, &v, sizeof v);
}

static uint64_t fnv(const unsigned char *p, size_t n)
{
    uint64_t h = 1469598103934665603ull;
    for (size_t k = 0; k < n; k++) {
        h ^= p[k];
        h *= 1099511628211ull;
    }
    return h;
}

/* Write n bytes to path whole or not at all (gn_out_begin / gn_out_commit: a new file beside
 * path renamed over it when complete, so a failed write — disk full, file-size limit —
 * leaves an older file at path as it was). */
static int write_whole(const char *path, const unsigned char *b, size_t n, gn_err *e)
{
    char *tmp = gn_out_begin(path, e);
    if (!tmp)
        return e && e->code ? e->code : GN_EIO;
    int in_place = strcmp(tmp, path) == 0;
    FILE *f = fopen(tmp, in_place ? "wb" : "r+b");
    int er = f ? 0 : errno;
    if (f) {
        errno = 0;
        if (fwrite(b, 1, n, f) != n)
            er = errno ? errno : EIO;
        errno = 0;
        if (fclose(f) && !er)
            er = errno ? errno : EIO;
    }
    if (er) {
        gn_out_commit(tmp, path, 0, NULL);
        return gn_err_set(e, GN_EIO, "%s: write failed (%zu bytes): %s%s", path, n, strerror(er),
                          in_place ? "" : "; an older file there is unchanged");
    }
    return gn_out_commit(tmp, path, 1, e);
}

int gn_interp_save(const gn_interp *ip, const char *path, gn_err *e)
{
    wbuf w = {0};
    put(&w, MAGIC, 8);
    uint32_t hv[3] = {VERSION, BOM, (uint32_t)sizeof ip->st};
    put(&w, hv, sizeof hv);
    size_t body = w.n;
    put_i32(&w, ip->sym);
    put(&w, &ip->st, sizeof ip->st);
    for (int s = 0; s < 2; s++) {
        const ip_mesh *m = &ip->side[s];
        put_i32(&w, m->present);
        put_i32(&w, m->iso);
        put_i32(&w, m->parts);
        put_f64(&w, m->eta);
        put_f64(&w, m->theta_max);
        put_u64(&w, m->nv);
        for (size_t v = 0; v < m->nv; v++) {
            const ip_vert *x = &m->v[v];
            put(&w, x->d, sizeof x->d);
            put_i32(&w, x->kind);
            for (int p = 0; p < 2; p++) {
                put_u64(&w, x->dsf[p].n);
                put_f64(&w, x->dsf[p].vtot);
                for (size_t k = 0; k < x->dsf[p].n; k++) {
                    put(&w, x->dsf[p].l[k].c, 3 * sizeof(double));
                    put_f64(&w, x->dsf[p].l[k].sig);
                    put_f64(&w, x->dsf[p].l[k].m);
                }
                const ip_sup *sp = &x->dsf[p].sup;
                put_i32(&w, sp->on);
                put(&w, sp->c, sizeof sp->c);
                put(&w, sp->r, sizeof sp->r);
                put_f64(&w, x->dsf[p].ze);
            }
        }
        put_u64(&w, m->ntri);
        for (size_t t = 0; t < m->ntri; t++)
            for (int k = 0; k < 3; k++)
                put_i32(&w, m->tri[t][k]);
        for (size_t t = 0; t < m->ntri; t++)
            for (int k = 0; k < 3; k++)
                put_i32(&w, m->tri_e[t][k]);
        put_u64(&w, m->ne);
        for (size_t k = 0; k < m->ne; k++) {
            put_i32(&w, m->e[k].v[0]);
            put_i32(&w, m->e[k].v[1]);
            for (int p = 0; p < 2; p++) {
                const ip_plan *pl = &m->e[k].p[p];
                put_u64(&w, pl->n);
                put_f64(&w, pl->cost);
                for (size_t j = 0; j < pl->n; j++) {
                    put_i32(&w, pl->e[j].a);
                    put_i32(&w, pl->e[j].b);
                    put_f64(&w, pl->e[j].m);
                }
            }
        }
        put_u64(&w, m->nbnd);
        for (size_t k = 0; k < m->nbnd; k++)
            put_i32(&w, m->bnd[k]);
    }
    if (w.err) {
        free(w.b);
        return gn_err_set(e, GN_ENOMEM, "%s: out of memory writing the interpolant", path);
    }
    uint64_t h = fnv(w.b + body, w.n - body);
    put_u64(&w, h);
    if (w.err) {
        free(w.b);
        return gn_err_set(e, GN_ENOMEM, "%s: out of memory writing the interpolant", path);
    }
    size_t n = w.n;
    int rc = write_whole(path, w.b, n, e);
    free(w.b);
    return rc;
}

/* ------------------------------------------------------------------ reading */

typedef struct rbuf {
    const unsigned char *b;
    size_t n, off;
    const char *path;
    gn_err *e;
    int rc;
    unsigned ver; /* the file's version */
} rbuf;

static int get(rbuf *r, void *p, size_t n, const char *what)
{
    if (r->rc)
        return r->rc;
    if (n > r->n - r->off)
        return r->rc =
                   gn_err_set(r->e, GN_EFORMAT, "%s:%zu: truncated: %s needs %zu bytes, %zu left",
                              r->path, r->off, what, n, r->n - r->off);
    memcpy(p, r->b + r->off, n);
    r->off += n;
    return 0;
}

static int32_t get_i32(rbuf *r, const char *what)
{
    int32_t v = 0;
    get(r, &v, sizeof v, what);
    return v;
}
static double get_f64(rbuf *r, const char *what)
{
    double v = 0;
    get(r, &v, sizeof v, what);
    return v;
}

/* A count whose items take at least item bytes each. */
static size_t get_count(rbuf *r, size_t item, const char *what)
{
    uint64_t v = 0;
    size_t at = r->off;
    if (get(r, &v, sizeof v, what))
        return 0;
    if (v > (r->n - r->off) / (item ? item : 1)) {
        r->rc = gn_err_set(r->e, GN_EFORMAT, "%s:%zu: %s %llu exceeds the %zu bytes left", r->path,
                           at, what, (unsigned long long)v, r->n - r->off);
        return 0;
    }
    return (size_t)v;
}

static int bad(rbuf *r, size_t at, const char *what, long long v)
{
    return r->rc =
               gn_err_set(r->e, GN_EFORMAT, "%s:%zu: %s %lld out of range", r->path, at, what, v);
}

static int read_mesh(rbuf *r, ip_mesh *m)
{
    m->present = get_i32(r, "present");
    m->iso = get_i32(r, "iso");
    m->parts = get_i32(r, "parts");
    m->eta = get_f64(r, "eta");
    m->theta_max = get_f64(r, "theta_max");
    m->nv = get_count(r, 28, "vertex count");
    if (r->rc)
        return r->rc;
    m->v = calloc(m->nv + 1, sizeof *m->v);
    if (!m->v)
        return r->rc = gn_err_set(r->e, GN_ENOMEM, "%s: out of memory", r->path);
    for (size_t v = 0; v < m->nv && !r->rc; v++) {
        ip_vert *x = &m->v[v];
        get(r, x->d, sizeof x->d, "vertex direction");
        x->kind = get_i32(r, "vertex kind");
        for (int p = 0; p < 2 && !r->rc; p++) {
            x->dsf[p].n = get_count(r, 40, "lobe count");
            x->dsf[p].vtot = get_f64(r, "vtot");
            if (r->rc)
                break;
            x->dsf[p].l = malloc((x->dsf[p].n + 1) * sizeof *x->dsf[p].l);
            if (!x->dsf[p].l)
                return r->rc = gn_err_set(r->e, GN_ENOMEM, "%s: out of memory", r->path);
            for (size_t k = 0; k < x->dsf[p].n && !r->rc; k++) {
                size_t at = r->off;
                ip_lobe *l = &x->dsf[p].l[k];
                get(r, l->c, 3 * sizeof(double), "lobe centre");
                l->sig = get_f64(r, "lobe width");
                l->m = get_f64(r, "lobe mass");
                if (!r->rc && !(l->sig > 0 && l->sig < 10 && l->m >= 0))
                    return bad(r, at, "lobe width/mass", (long long)k);
            }
            if (r->ver >= 2 && !r->rc) {
                size_t at = r->off;
                ip_sup *sp = &x->dsf[p].sup;
                sp->on = get_i32(r, "support flag");
                get(r, sp->c, sizeof sp->c, "support centre");
                get(r, sp->r, sizeof sp->r, "support radii");
                int ok = !r->rc && (sp->on == 0 || sp->on == 1);
                for (int k = 0; k < IP_NSUP && ok; k++)
                    ok = sp->r[k] >= 0 && sp->r[k] <= 4;
                double cc = gn_ip_dot(sp->c, sp->c);
                if (ok && sp->on && !(fabs(cc - 1) < 1e-6))
                    ok = 0;
                if (!r->rc && !ok)
                    return bad(r, at, "support", (long long)p);
            }
            if (r->ver >= 3 && !r->rc) {
                size_t at = r->off;
                double ze = get_f64(r, "data edge");
                if (!r->rc && !(ze >= 0 && ze <= 1))
                    return r->rc =
                               gn_err_set(r->e, GN_EFORMAT,
                                          "%s:%zu: data edge (|cos θo|) %g of vertex %zu, %s, out "
                                          "of range 0..1",
                                          r->path, at, ze, v, p ? "transmission" : "reflection");
                x->dsf[p].ze = ze;
            }
        }
    }
    m->ntri = get_count(r, 24, "triangle count");
    if (r->rc)
        return r->rc;
    m->tri = malloc((m->ntri + 1) * sizeof *m->tri);
    m->tri_e = malloc((m->ntri + 1) * sizeof *m->tri_e);
    if (!m->tri || !m->tri_e)
        return r->rc = gn_err_set(r->e, GN_ENOMEM, "%s: out of memory", r->path);
    for (size_t t = 0; t < m->ntri && !r->rc; t++)
        for (int k = 0; k < 3; k++) {
            size_t at = r->off;
            m->tri[t][k] = get_i32(r, "triangle vertex");
            if (!r->rc && (m->tri[t][k] < 0 || (size_t)m->tri[t][k] >= m->nv))
                return bad(r, at, "triangle vertex", m->tri[t][k]);
        }
    for (size_t t = 0; t < m->ntri && !r->rc; t++)
        for (int k = 0; k < 3; k++)
            m->tri_e[t][k] = get_i32(r, "triangle edge");
    m->ne = get_count(r, 8, "edge count");
    if (r->rc)
        return r->rc;
    m->e = calloc(m->ne + 1, sizeof *m->e);
    if (!m->e)
        return r->rc = gn_err_set(r->e, GN_ENOMEM, "%s: out of memory", r->path);
    for (size_t t = 0; t < m->ntri; t++)
        for (int k = 0; k < 3; k++)
            if (m->tri_e[t][k] < 0 || (size_t)m->tri_e[t][k] >= m->ne)
                return bad(r, r->off, "triangle edge", m->tri_e[t][k]);
    for (size_t k = 0; k < m->ne && !r->rc; k++) {
        ip_edge *ed = &m->e[k];
        for (int j = 0; j < 2; j++) {
            size_t at = r->off;
            ed->v[j] = get_i32(r, "edge vertex");
            if (!r->rc && (ed->v[j] < 0 || (size_t)ed->v[j] >= m->nv))
                return bad(r, at, "edge vertex", ed->v[j]);
        }
        for (int p = 0; p < 2 && !r->rc; p++) {
            ip_plan *pl = &ed->p[p];
            pl->n = get_count(r, 16, "plan size");
            pl->cost = get_f64(r, "plan cost");
            if (r->rc)
                break;
            pl->e = malloc((pl->n + 1) * sizeof *pl->e);
            if (!pl->e)
                return r->rc = gn_err_set(r->e, GN_ENOMEM, "%s: out of memory", r->path);
            size_t na = m->v[ed->v[0]].dsf[p].n, nb = m->v[ed->v[1]].dsf[p].n;
            for (size_t j = 0; j < pl->n && !r->rc; j++) {
                size_t at = r->off;
                pl->e[j].a = get_i32(r, "plan lobe");
                pl->e[j].b = get_i32(r, "plan lobe");
                pl->e[j].m = get_f64(r, "plan mass");
                if (!r->rc && (pl->e[j].a < 0 || (size_t)pl->e[j].a >= na || pl->e[j].b < 0 ||
                               (size_t)pl->e[j].b >= nb || !(pl->e[j].m >= 0)))
                    return bad(r, at, "plan entry", (long long)j);
            }
            if (!r->rc && gn_ip_plan_index(pl, na, nb))
                return r->rc = gn_err_set(r->e, GN_ENOMEM, "%s: out of memory", r->path);
        }
    }
    m->nbnd = get_count(r, 4, "boundary count");
    if (r->rc)
        return r->rc;
    m->bnd = malloc((m->nbnd + 1) * sizeof *m->bnd);
    if (!m->bnd)
        return r->rc = gn_err_set(r->e, GN_ENOMEM, "%s: out of memory", r->path);
    for (size_t k = 0; k < m->nbnd && !r->rc; k++) {
        size_t at = r->off;
        m->bnd[k] = get_i32(r, "boundary edge");
        if (!r->rc && (m->bnd[k] < 0 || (size_t)m->bnd[k] >= m->ne))
            return bad(r, at, "boundary edge", m->bnd[k]);
    }
    return r->rc;
}

int gn_interp_load(const char *path, gn_interp **out, gn_err *e)
{
    *out = NULL;
    FILE *f = gn_fopen_regular(path, e);
    if (!f)
        return GN_EIO;
    unsigned char *b = NULL;
    size_t n = 0, cap = 0;
    for (;;) {
        if (n == cap) {
            size_t nc = cap ? 2 * cap : 65536;
            unsigned char *nb = realloc(b, nc);
            if (!nb) {
                free(b);
                fclose(f);
                return gn_err_set(e, GN_ENOMEM, "%s: out of memory", path);
            }
            b = nb;
            cap = nc;
        }
        size_t got = fread(b + n, 1, cap - n, f);
        n += got;
        if (got == 0)
            break;
    }
    int ferr = ferror(f);
    fclose(f);
    if (ferr) {
        free(b);
        return gn_err_set(e, GN_EIO, "%s: read error", path);
    }
    rbuf r = {b, n, 0, path, e, 0, 0};
    char magic[8] = {0};
    uint32_t hv[3] = {0, 0, 0};
    gn_interp *ip = NULL;
    if (get(&r, magic, 8, "magic"))
        goto done;
    if (memcmp(magic, MAGIC, 8) != 0) {
        r.rc = gn_err_set(e, GN_EFORMAT, "%s:0: not a gonio interpolant (bad magic)", path);
        goto done;
    }
    if (get(&r, hv, sizeof hv, "header"))
        goto done;
    if (hv[1] != BOM) {
        r.rc = gn_err_set(e, GN_EFORMAT,
                          "%s:12: byte-order mark 0x%08x: written on a host of "
                          "another byte order",
                          path, hv[1]);
        goto done;
    }
    r.ver = hv[0];
    if (hv[0] < 1 || hv[0] > VERSION) {
        r.rc = gn_err_set(e, GN_EFORMAT, "%s:8: version %u, this build reads versions 1 to %u",
                          path, hv[0], VERSION);
        goto done;
    }
    if (hv[2] != sizeof ip->st) {
        r.rc = gn_err_set(e, GN_EFORMAT, "%s:16: statistics block of %u bytes, expected %zu", path,
                          hv[2], sizeof ip->st);
        goto done;
    }
    size_t body = r.off;
    if (n < body + 8) {
        r.rc = gn_err_set(e, GN_EFORMAT, "%s:%zu: truncated: no body", path, body);
        goto done;
    }
    uint64_t want;
    memcpy(&want, b + n - 8, 8);
    uint64_t have = fnv(b + body, n - 8 - body);
    if (want != have) {
        r.rc = gn_err_set(e, GN_EFORMAT, "%s:%zu: checksum mismatch (truncated or corrupted file)",
                          path, n - 8);
        goto done;
    }
    r.n = n - 8;
    ip = gn_ip_alloc();
    if (!ip) {
        r.rc = gn_err_set(e, GN_ENOMEM, "%s: out of memory", path);
        goto done;
    }
    size_t at = r.off;
    int32_t sym = get_i32(&r, "symmetry");
    if (!r.rc && (sym < 0 || sym > GN_SYM_ANISO)) {
        bad(&r, at, "symmetry", sym);
        goto done;
    }
    ip->sym = (gn_isym)sym;
    get(&r, &ip->st, sizeof ip->st, "statistics");
    for (int s = 0; s < 2 && !r.rc; s++) {
        read_mesh(&r, &ip->side[s]);
        gn_ip_mesh_profile(&ip->side[s]);
    }
    if (!r.rc && r.off != r.n)
        r.rc = gn_err_set(e, GN_EFORMAT, "%s:%zu: %zu unexpected bytes before the checksum", path,
                          r.off, r.n - r.off);
done:
    free(b);
    if (r.rc) {
        gn_interp_free(ip);
        return r.rc;
    }
    *out = ip;
    return 0;
}
