/* mesh.c — the spherical Delaunay triangulation of the incident directions: the 3-D convex
 * hull (incremental, O(n²), exact enough for the ≤ few hundred points of a plan) of the
 * points and their mirror images below the surface plane. A hull face with three upper
 * vertices is a Delaunay triangle (its circumcircle on the sphere holds no other point);
 * faces reaching a mirror image close the hull and are dropped, so the mesh covers the
 * measured region and ends at its most grazing incidences. Then the edge list, the
 * boundary and the Euler counts E = 3V − 3 − h, T = 2V − 2 − h that a triangulated disk
 * must satisfy. */
#include "internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef struct face {
    int v[3];
    int alive, vis;
} face;

static double orient(const double *a, const double *b, const double *c, const double *p)
{
    double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    double v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    double w[3] = {p[0] - a[0], p[1] - a[1], p[2] - a[2]};
    return u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0]) +
           u[2] * (v[0] * w[1] - v[1] * w[0]);
}

typedef struct hull {
    face *f;
    size_t n, cap;
} hull;

static int add_face(hull *h, int a, int b, int c)
{
    if (h->n == h->cap) {
        size_t nc = h->cap ? 2 * h->cap : 64;
        face *nf = realloc(h->f, nc * sizeof *nf);
        if (!nf)
            return GN_ENOMEM;
        h->f = nf;
        h->cap = nc;
    }
    h->f[h->n++] = (face){{a, b, c}, 1, 0};
    return 0;
}

int gn_ip_delaunay(const double (*pts)[3], size_t n, int (**tri)[3], size_t *ntri)
{
    *tri = NULL;
    *ntri = 0;
    if (n < 3)
        return GN_EINVAL;
    size_t N = 2 * n;
    double(*P)[3] = malloc(N * sizeof *P);
    hull h = {0};
    int rc = 0;
    if (!P)
        return GN_ENOMEM;
    for (size_t k = 0; k < n; k++) {
        memcpy(P[k], pts[k], sizeof P[k]);
        P[n + k][0] = pts[k][0];
        P[n + k][1] = pts[k][1];
        P[n + k][2] = -pts[k][2];
    }
    /* the first tetrahedron: the two mirror images of the point nearest the horizon
     * (both in the hull), then the farthest from their line, then off their plane */
    size_t i0 = 0;
    for (size_t k = 1; k < n; k++)
        if (pts[k][2] < pts[i0][2])
            i0 = k;
    size_t i1 = n + i0;
    double eps = 1e-10;
    if (pts[i0][2] < 1e-6) { /* a point on the horizon: its image coincides */
        rc = GN_EINVAL;
        goto out;
    }
    size_t i2 = N, i3 = N;
    double best = eps;
    for (size_t k = 0; k < N; k++) {
        double u[3] = {P[i1][0] - P[i0][0], P[i1][1] - P[i0][1], P[i1][2] - P[i0][2]};
        double w[3] = {P[k][0] - P[i0][0], P[k][1] - P[i0][1], P[k][2] - P[i0][2]};
        double c[3] = {u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2],
                       u[0] * w[1] - u[1] * w[0]};
        double d = sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
        if (d > best)
            best = d, i2 = k;
    }
    if (i2 == N) {
        rc = GN_EINVAL;
        goto out;
    }
    best = 1e-7;
    for (size_t k = 0; k < N; k++) {
        double d = fabs(orient(P[i0], P[i1], P[i2], P[k]));
        if (d > best)
            best = d, i3 = k;
    }
    if (i3 == N) { /* all points on one great circle */
        rc = GN_EINVAL;
        goto out;
    }
    {
        int a = (int)i0, b = (int)i1, c = (int)i2, d = (int)i3;
        if (orient(P[a], P[b], P[c], P[d]) > 0) { /* outward: d must be below abc */
            int t = b;
            b = c;
            c = t;
        }
        if ((rc = add_face(&h, a, b, c)) || (rc = add_face(&h, a, d, b)) ||
            (rc = add_face(&h, b, d, c)) || (rc = add_face(&h, c, d, a)))
            goto out;
    }
    int(*hor)[2] = NULL;
    size_t nhor = 0, caphor = 0;
    for (size_t p = 0; p < N; p++) {
        if (p == i0 || p == i1 || p == i2 || p == i3)
            continue;
        int any = 0;
        for (size_t f = 0; f < h.n; f++) {
            face *F = &h.f[f];
            F->vis = F->alive && orient(P[F->v[0]], P[F->v[1]], P[F->v[2]], P[p]) > eps;
            any |= F->vis;
        }
        if (!any)
            continue;
        nhor = 0;
        for (size_t f = 0; f < h.n; f++) {
            if (!h.f[f].vis)
                continue;
            for (int k = 0; k < 3; k++) {
                int a = h.f[f].v[k], b = h.f[f].v[(k + 1) % 3], shared = 0;
                for (size_t g = 0; g < h.n && !shared; g++) {
                    if (!h.f[g].vis)
                        continue;
                    for (int j = 0; j < 3; j++)
                        if (h.f[g].v[j] == b && h.f[g].v[(j + 1) % 3] == a)
                            shared = 1;
                }
                if (shared)
                    continue;
                if (nhor == caphor) {
                    size_t nc = caphor ? 2 * caphor : 32;
                    int(*nh)[2] = realloc(hor, nc * sizeof *nh);
                    if (!nh) {
                        free(hor);
                        rc = GN_ENOMEM;
                        goto out;
                    }
                    hor = nh;
                    caphor = nc;
                }
                hor[nhor][0] = a;
                hor[nhor][1] = b;
                nhor++;
            }
        }
        for (size_t f = 0; f < h.n; f++)
            if (h.f[f].vis)
                h.f[f].alive = 0;
        for (size_t k = 0; k < nhor; k++)
            if ((rc = add_face(&h, hor[k][0], hor[k][1], (int)p))) {
                free(hor);
                goto out;
            }
        /* compact dead faces now and then */
        if (h.n > 8 * N) {
            size_t m = 0;
            for (size_t f = 0; f < h.n; f++)
                if (h.f[f].alive)
                    h.f[m++] = h.f[f];
            h.n = m;
        }
    }
    free(hor);
    {
        size_t m = 0;
        for (size_t f = 0; f < h.n; f++) {
            face *F = &h.f[f];
            if (!F->alive || F->v[0] >= (int)n || F->v[1] >= (int)n || F->v[2] >= (int)n)
                continue;
            /* the origin inside: the face's outward normal points away from it */
            double o[3] = {0, 0, 0};
            if (orient(P[F->v[0]], P[F->v[1]], P[F->v[2]], o) >= -1e-12)
                continue;
            m++;
        }
        *tri = malloc((m ? m : 1) * sizeof **tri);
        if (!*tri) {
            rc = GN_ENOMEM;
            goto out;
        }
        m = 0;
        for (size_t f = 0; f < h.n; f++) {
            face *F = &h.f[f];
            if (!F->alive || F->v[0] >= (int)n || F->v[1] >= (int)n || F->v[2] >= (int)n)
                continue;
            double o[3] = {0, 0, 0};
            if (orient(P[F->v[0]], P[F->v[1]], P[F->v[2]], o) >= -1e-12)
                continue;
            memcpy((*tri)[m++], F->v, sizeof F->v);
        }
        *ntri = m;
    }
out:
    free(P);
    free(h.f);
    return rc;
}

int gn_ip_mesh_edges(ip_mesh *m, int *ok, size_t *hcount)
{
    size_t cap = 3 * m->ntri + 1;
    m->e = calloc(cap, sizeof *m->e);
    m->tri_e = malloc((m->ntri ? m->ntri : 1) * sizeof *m->tri_e);
    int *cnt = calloc(cap, sizeof *cnt);
    int *onb = calloc(m->nv + 1, sizeof *onb);
    int *used = calloc(m->nv + 1, sizeof *used);
    if (!m->e || !m->tri_e || !cnt || !onb || !used) {
        free(cnt);
        free(onb);
        free(used);
        return GN_ENOMEM;
    }
    m->ne = 0;
    for (size_t t = 0; t < m->ntri; t++)
        for (int k = 0; k < 3; k++) {
            int a = m->tri[t][(k + 1) % 3], b = m->tri[t][(k + 2) % 3];
            used[a] = 1;
            int lo = a < b ? a : b, hi = a < b ? b : a;
            size_t e = 0;
            for (; e < m->ne; e++)
                if (m->e[e].v[0] == lo && m->e[e].v[1] == hi)
                    break;
            if (e == m->ne) {
                m->e[e].v[0] = lo;
                m->e[e].v[1] = hi;
                m->ne++;
            }
            cnt[e]++;
            m->tri_e[t][k] = (int)e;
        }
    m->bnd = malloc((m->ne ? m->ne : 1) * sizeof *m->bnd);
    if (!m->bnd) {
        free(cnt);
        free(onb);
        free(used);
        return GN_ENOMEM;
    }
    m->nbnd = 0;
    int bad = 0;
    for (size_t e = 0; e < m->ne; e++) {
        if (cnt[e] == 1) {
            m->bnd[m->nbnd++] = (int)e;
            onb[m->e[e].v[0]] = onb[m->e[e].v[1]] = 1;
        } else if (cnt[e] != 2)
            bad = 1;
    }
    size_t V = 0, h = 0;
    for (size_t v = 0; v < m->nv; v++) {
        V += used[v];
        h += onb[v];
    }
    *hcount = h;
    *ok = !bad && m->ntri > 0 && m->ne == 3 * V - 3 - h && m->ntri == 2 * V - 2 - h;
    free(cnt);
    free(onb);
    free(used);
    return 0;
}
