/* plan.c — exact earth mover's distance between the lobes of two incident directions: a
 * transportation simplex of our own (MODI potentials on the spanning-tree basis, partial
 * pricing over each row's nearest columns in blocks, a dense scan to prove optimality,
 * pivots along the tree cycle), started from a north-west corner solution in a 1-D order
 * of the lobes. After a pivot only the cut-off subtree is walked, its potentials shifted
 * by the pivot's reduced cost (recomputed from the costs before every dense scan). The basis is
 * a spanning tree of the na + nb row/column nodes, so a solution has at most na + nb − 1
 * non-zero entries. Used by build.c for every mesh edge and part. */
#include "internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef struct tp {
    size_t na, nb, nbas;
    const double *c;
    int *bi, *bj; /* basic cells */
    double *bf;   /* their flows */
    /* the tree: per node a list of half-edges (2k: cell k at its row, 2k + 1: at its
     * column), parent, parent cell, depth, potential */
    int *head, *hnext, *hprev, *hto; /* hto: the node at the half-edge's other end */
    int *par, *parc, *depth, *queue;
    double *u; /* potentials: rows 0..na−1, columns na..na+nb−1 (v) */
} tp;

static int half_node(const tp *t, int h)
{
    return (h & 1) ? (int)t->na + t->bj[h >> 1] : t->bi[h >> 1];
}

static void tp_link(tp *t, int k)
{
    for (int h = 2 * k; h <= 2 * k + 1; h++) {
        int v = half_node(t, h);
        t->hto[h ^ 1] = v;
        t->hprev[h] = -1;
        t->hnext[h] = t->head[v];
        if (t->head[v] >= 0)
            t->hprev[t->head[v]] = h;
        t->head[v] = h;
    }
}

static void tp_unlink(tp *t, int k)
{
    for (int h = 2 * k; h <= 2 * k + 1; h++) {
        int v = half_node(t, h);
        if (t->hprev[h] >= 0)
            t->hnext[t->hprev[h]] = t->hnext[h];
        else
            t->head[v] = t->hnext[h];
        if (t->hnext[h] >= 0)
            t->hprev[t->hnext[h]] = t->hprev[h];
    }
}

/* Parent, depth and potential (u_i + v_j = c on the basis) of every node reachable from
 * x without crossing x's parent cell, breadth first; x's own entries must be set. exact:
 * the potentials from the costs; otherwise shifted (rows + dr, columns − dr: the change
 * of a pivot, which is the same over the whole subtree) — no cost lookups. */
static void tp_walk(tp *t, int x, int exact, double dr)
{
    size_t qh = 0, qt = 0;
    t->queue[qt++] = x;
    while (qh < qt) {
        int v = t->queue[qh++];
        int pc = t->parc[v];
        for (int h = t->head[v]; h >= 0; h = t->hnext[h]) {
            int k = h >> 1;
            if (k == pc)
                continue;
            int w = t->hto[h];
            t->par[w] = v;
            t->parc[w] = k;
            t->depth[w] = t->depth[v] + 1;
            if (exact)
                t->u[w] = t->c[(size_t)t->bi[k] * t->nb + (size_t)t->bj[k]] - t->u[v];
            else
                t->u[w] += (size_t)w < t->na ? dr : -dr;
            t->queue[qt++] = w;
        }
    }
}

/* The whole tree from row 0. */
static void tp_tree(tp *t)
{
    size_t V = t->na + t->nb;
    for (size_t v = 0; v < V; v++)
        t->head[v] = -1;
    for (size_t k = 0; k < t->nbas; k++)
        tp_link(t, (int)k);
    t->par[0] = -1;
    t->parc[0] = -1;
    t->depth[0] = 0;
    t->u[0] = 0;
    tp_walk(t, 0, 1, 0);
}

/* After a pivot: x (cut off from the root by the leaving cell) hangs from y through the
 * entering cell k; only x's side is walked again, its potentials shifted by x's change. */
static void tp_reroot(tp *t, int x, int y, int k)
{
    t->par[x] = y;
    t->parc[x] = k;
    t->depth[x] = t->depth[y] + 1;
    double ux = t->c[(size_t)t->bi[k] * t->nb + (size_t)t->bj[k]] - t->u[y], d = ux - t->u[x];
    t->u[x] = ux;
    tp_walk(t, x, 0, (size_t)x < t->na ? d : -d);
}

/* A cell with its cost (the selection of each row's nearest columns, the candidates). */
typedef struct cell {
    double c;
    int i, j;
} cell;

/* Rearranges x[0 … n−1] so that its k smallest costs come first (in no particular order):
 * quickselect with a median-of-three pivot and a three-way partition (so every round
 * shrinks the range, duplicates included), expected O(n). */
static void select_k(cell *x, size_t n, size_t k)
{
    size_t lo = 0, hi = n; /* x[0 … lo−1] ≤ x[lo … hi−1] ≤ x[hi …]; the cut k lies inside */
    while (hi - lo > 1 && k > lo && k < hi) {
        size_t mid = lo + (hi - lo) / 2;
        double a = x[lo].c, b = x[mid].c, c = x[hi - 1].c;
        double pv = a < b ? (b < c ? b : a < c ? c : a) : (a < c ? a : b < c ? c : b);
        size_t lt = lo, eq = lo, gt = hi; /* [lo,lt) < pv, [lt,eq) = pv, [gt,hi) > pv */
        while (eq < gt) {
            cell v = x[eq];
            if (v.c < pv) {
                x[eq++] = x[lt];
                x[lt++] = v;
            } else if (v.c > pv) {
                x[eq] = x[--gt];
                x[gt] = v;
            } else
                eq++;
        }
        if (k < lt)
            hi = lt;
        else if (k > gt)
            lo = gt;
        else
            return; /* the cut falls inside the block equal to pv (or at its ends) */
    }
}

typedef struct kidx {
    double k;
    int i;
} kidx;

static int cmp_kidx(const void *a, const void *b)
{
    double x = ((const kidx *)a)->k, y = ((const kidx *)b)->k;
    return x < y ? -1 : x > y ? 1 : 0;
}

int gn_ip_emd(const double *sa, size_t na, const double *sb, size_t nb, const double *c,
              ip_pent **ent, size_t *nent, double *cost)
{
    return gn_ip_emd_keyed(sa, na, sb, nb, c, NULL, NULL, ent, nent, cost);
}

/* Number of columns per row in the sparse pricing: the transport of neighbouring incidences
 * moves mass by some 10°, past the nearest few dozen lobes; with 96 the dense scans that
 * prove optimality rarely find more than a handful of cells. */
#define NEAR 96

/* The solver with optional start keys ka, kb (NULL: index order). */
int gn_ip_emd_keyed(const double *sa, size_t na, const double *sb, size_t nb, const double *c,
                    const double *ka, const double *kb, ip_pent **ent, size_t *nent, double *cost)
{
    *ent = NULL;
    *nent = 0;
    *cost = 0;
    if (na == 0 || nb == 0)
        return 0;
    tp t = {0};
    t.na = na;
    t.nb = nb;
    t.c = c;
    size_t V = na + nb, B = na + nb - 1, NN = nb < NEAR ? nb : NEAR, nsp = na * NN;
    t.bi = malloc(B * sizeof *t.bi);
    t.bj = malloc(B * sizeof *t.bj);
    t.bf = malloc(B * sizeof *t.bf);
    t.head = malloc(V * sizeof *t.head);
    t.hnext = malloc(2 * B * sizeof *t.hnext);
    t.hprev = malloc(2 * B * sizeof *t.hprev);
    t.hto = malloc(2 * B * sizeof *t.hto);
    t.par = malloc(V * sizeof *t.par);
    t.parc = malloc(V * sizeof *t.parc);
    t.depth = malloc(V * sizeof *t.depth);
    t.queue = malloc(V * sizeof *t.queue);
    t.u = malloc(V * sizeof *t.u);
    kidx *oa = malloc(na * sizeof *oa), *ob = malloc(nb * sizeof *ob);
    int *path = malloc(V * sizeof *path), *pathb = malloc(V * sizeof *pathb);
    int *near = malloc(nsp * sizeof *near);
    double *csp = malloc(nsp * sizeof *csp); /* the sparse arcs' costs, contiguous */
    cell *cand = malloc(na * sizeof *cand), *tmpc = malloc(nb * sizeof *tmpc);
    int rc = 0;
    if (!t.bi || !t.bj || !t.bf || !t.head || !t.hnext || !t.hprev || !t.hto || !t.par || !t.parc ||
        !t.depth || !t.queue || !t.u || !oa || !ob || !path || !pathb || !near || !csp || !cand ||
        !tmpc) {
        rc = GN_ENOMEM;
        goto out;
    }
    for (size_t i = 0; i < na; i++)
        oa[i] = (kidx){ka ? ka[i] : (double)i, (int)i};
    for (size_t j = 0; j < nb; j++)
        ob[j] = (kidx){kb ? kb[j] : (double)j, (int)j};
    qsort(oa, na, sizeof *oa, cmp_kidx);
    qsort(ob, nb, sizeof *ob, cmp_kidx);
    /* each row's NN cheapest columns: the sparse arcs of the block pricing below */
    for (size_t i = 0; i < na; i++) {
        for (size_t j = 0; j < nb; j++)
            tmpc[j] = (cell){c[i * nb + j], (int)i, (int)j};
        if (NN < nb)
            select_k(tmpc, nb, NN);
        for (size_t q = 0; q < NN; q++) {
            near[i * NN + q] = tmpc[q].j;
            csp[i * NN + q] = tmpc[q].c;
        }
    }
    /* north-west corner in key order (the optimum of the problem projected on the keys'
     * axis, a better start here than the least-cost rule, whose leftovers travel far):
     * exactly na + nb − 1 cells forming a spanning tree */
    {
        size_t i = 0, j = 0;
        double rs = sa[oa[0].i], rd = sb[ob[0].i];
        for (size_t k = 0; k < B; k++) {
            double f = rs < rd ? rs : rd;
            if (f < 0)
                f = 0;
            t.bi[k] = oa[i].i;
            t.bj[k] = ob[j].i;
            t.bf[k] = f;
            rs -= f;
            rd -= f;
            if (i == na - 1)
                j++, rd = j < nb ? sb[ob[j].i] : 0;
            else if (j == nb - 1)
                i++, rs = sa[oa[i].i];
            else if (rs <= rd)
                i++, rs = sa[oa[i].i];
            else
                j++, rd = sb[ob[j].i];
        }
        t.nbas = B;
    }
    double cmax = 0;
    for (size_t k = 0; k < na * nb; k++)
        if (c[k] > cmax)
            cmax = c[k];
    double tol = 1e-12 * (cmax > 0 ? cmax : 1);
    /* pricing: block pricing over the sparse arcs (each row's NN cheapest columns); when
     * none of them prices out, a dense scan (with the potentials recomputed from the costs)
     * keeps each row's most negative reduced cost as candidates, pivoted in turn (each
     * re-priced with the current potentials). A dense scan without any negative reduced
     * cost is optimality, so the result is exact. */
    size_t ncand = 0, cpos = 0, maxpiv = 200 * V + 1000;
    size_t blk = 2 * (size_t)sqrt((double)nsp) + 32, spos = 0, srow = 0;
    if (blk > nsp)
        blk = nsp;
    tp_tree(&t);
    for (size_t piv = 0; piv < maxpiv; piv++) {
        int ei = -1, ej = -1;
        const double *vv = t.u + na;
        while (ei < 0 && cpos < ncand) {
            int i = cand[cpos].i, j = cand[cpos].j;
            cpos++;
            if (c[(size_t)i * nb + (size_t)j] - t.u[i] - vv[j] < -tol)
                ei = i, ej = j;
        }
        /* block pricing over the sparse arcs: the most negative reduced cost in the next
         * block of arcs that has one */
        for (size_t scanned = 0; ei < 0 && scanned < nsp;) {
            double best = -tol;
            size_t end = scanned + blk < nsp ? scanned + blk : nsp;
            while (scanned < end) { /* row by row: spos = srow·NN + (offset in the row) */
                size_t stop = (srow + 1) * NN;
                if (stop - spos > end - scanned)
                    stop = spos + (end - scanned);
                scanned += stop - spos;
                double ui = t.u[srow];
                for (; spos < stop; spos++) {
                    double r = csp[spos] - ui - vv[near[spos]];
                    if (r < best)
                        best = r, ei = (int)srow, ej = near[spos];
                }
                if (spos == (srow + 1) * NN && ++srow == na)
                    srow = 0, spos = 0;
            }
        }
        if (ei < 0) { /* no sparse arc prices out: a dense scan, its row-best candidates */
            /* the potentials from the costs again (no drift of the shifts) */
            tp_tree(&t);
            ncand = cpos = 0;
            for (size_t row = 0; row < na; row++) {
                const double *cr = c + row * nb;
                double ui = t.u[row], best = -tol;
                int bj = -1;
                for (size_t j = 0; j < nb; j++) {
                    double r = cr[j] - ui - vv[j];
                    if (r < best)
                        best = r, bj = (int)j;
                }
                if (bj >= 0)
                    cand[ncand++] = (cell){best, (int)row, bj};
            }
            if (ncand) {
                ei = cand[0].i;
                ej = cand[0].j;
                cpos = 1;
            }
        }
        if (ei < 0)
            break;
        /* the cycle: entering (ei, ej) closed by the tree path from column ej to row ei */
        int a = (int)na + ej, b = ei;
        size_t la = 0, lb = 0;
        while (t.depth[a] > t.depth[b]) {
            path[la++] = t.parc[a];
            a = t.par[a];
        }
        while (t.depth[b] > t.depth[a]) {
            pathb[lb++] = t.parc[b];
            b = t.par[b];
        }
        while (a != b) {
            path[la++] = t.parc[a];
            a = t.par[a];
            pathb[lb++] = t.parc[b];
            b = t.par[b];
        }
        for (size_t k = 0; k < lb; k++)
            path[la + k] = pathb[lb - 1 - k];
        size_t L = la + lb;
        double theta = INFINITY;
        size_t leave = 0, lpos = 0;
        for (size_t k = 0; k < L; k += 2) /* the "−" cells */
            if (t.bf[path[k]] < theta) {
                theta = t.bf[path[k]];
                leave = (size_t)path[k];
                lpos = k;
            }
        for (size_t k = 0; k < L; k++)
            t.bf[path[k]] += (k & 1) ? theta : -theta;
        /* the endpoint of the entering cell below the leaving one: the column when the
         * leaving cell is on the column's side of the cycle */
        tp_unlink(&t, (int)leave);
        t.bi[leave] = ei;
        t.bj[leave] = ej;
        t.bf[leave] = theta;
        tp_link(&t, (int)leave);
        if (lpos < la)
            tp_reroot(&t, (int)na + ej, ei, (int)leave);
        else
            tp_reroot(&t, ei, (int)na + ej, (int)leave);
    }
    {
        size_t n = 0;
        ip_pent *e = malloc(B * sizeof *e);
        if (!e) {
            rc = GN_ENOMEM;
            goto out;
        }
        double cs = 0;
        for (size_t k = 0; k < B; k++)
            if (t.bf[k] > 1e-15) {
                e[n++] = (ip_pent){t.bi[k], t.bj[k], t.bf[k]};
                cs += t.bf[k] * c[(size_t)t.bi[k] * nb + (size_t)t.bj[k]];
            }
        *ent = e;
        *nent = n;
        *cost = cs;
    }
out:
    free(t.bi);
    free(t.bj);
    free(t.bf);
    free(t.head);
    free(t.hnext);
    free(t.hprev);
    free(t.hto);
    free(t.par);
    free(t.parc);
    free(t.depth);
    free(t.queue);
    free(t.u);
    free(oa);
    free(ob);
    free(path);
    free(pathb);
    free(near);
    free(csp);
    free(cand);
    free(tmpc);
    return rc;
}

static int cmp_pent_a(const void *x, const void *y)
{
    const ip_pent *a = x, *b = y;
    return a->a != b->a ? (a->a < b->a ? -1 : 1) : (a->b < b->b ? -1 : a->b > b->b);
}

int gn_ip_plan_index(ip_plan *p, size_t na, size_t nb)
{
    free(p->offa);
    free(p->offb);
    free(p->byb);
    p->na = na;
    p->nb = nb;
    p->offa = calloc(na + 1, sizeof *p->offa);
    p->offb = calloc(nb + 1, sizeof *p->offb);
    p->byb = malloc((p->n ? p->n : 1) * sizeof *p->byb);
    if (!p->offa || !p->offb || !p->byb)
        return GN_ENOMEM;
    if (p->n > 1)
        qsort(p->e, p->n, sizeof *p->e, cmp_pent_a);
    for (size_t k = 0; k < p->n; k++) {
        p->offa[p->e[k].a + 1]++;
        p->offb[p->e[k].b + 1]++;
    }
    for (size_t i = 0; i < na; i++)
        p->offa[i + 1] += p->offa[i];
    for (size_t j = 0; j < nb; j++)
        p->offb[j + 1] += p->offb[j];
    size_t *fill = calloc(nb + 1, sizeof *fill);
    if (!fill)
        return GN_ENOMEM;
    for (size_t k = 0; k < p->n; k++) {
        int b = p->e[k].b;
        p->byb[p->offb[b] + fill[b]++] = k;
    }
    free(fill);
    return 0;
}

void gn_ip_plan_free(ip_plan *p)
{
    free(p->e);
    free(p->offa);
    free(p->offb);
    free(p->byb);
    memset(p, 0, sizeof *p);
}

int gn_ip_plan_dsf(const ip_dsf *a, const ip_dsf *b, const double spa[3], const double spb[3],
                   ip_plan *p)
{
    memset(p, 0, sizeof *p);
    size_t na = a->n, nb = b->n;
    if (na == 0 || nb == 0)
        return gn_ip_plan_index(p, na, nb);
    double *c = malloc(na * nb * sizeof *c), *sa = malloc(na * sizeof *sa),
           *sb = malloc(nb * sizeof *sb), *ka = malloc(na * sizeof *ka),
           *kb = malloc(nb * sizeof *kb);
    double(*ra)[3] = malloc(na * sizeof *ra);
    int rc = 0;
    if (!c || !sa || !sb || !ka || !kb || !ra) {
        rc = GN_ENOMEM;
        goto out;
    }
    double R[9];
    gn_ip_rot_between(spa, spb, R);
    /* keys: position along the direction of the specular shift (the in-plane axis),
     * measured in b's frame, so the north-west start pairs lobes in that order */
    double ax[3] = {spb[0] - spa[0], spb[1] - spa[1], spb[2] - spa[2]};
    if (gn_ip_dot(ax, ax) < 1e-12)
        ax[0] = 1, ax[1] = 0, ax[2] = 0;
    gn_ip_norm(ax);
    for (size_t i = 0; i < na; i++) {
        gn_ip_mat_apply(R, a->l[i].c, ra[i]);
        sa[i] = a->l[i].m / a->vtot;
        ka[i] = gn_ip_dot(ra[i], ax);
    }
    for (size_t j = 0; j < nb; j++) {
        sb[j] = b->l[j].m / b->vtot;
        kb[j] = gn_ip_dot(b->l[j].c, ax);
    }
    for (size_t i = 0; i < na; i++)
        for (size_t j = 0; j < nb; j++) {
            double d = gn_ip_dot(ra[i], b->l[j].c);
            d = d > 1 ? 1 : d < -1 ? -1 : d;
            double ang = acos(d), ds = a->l[i].sig - b->l[j].sig;
            c[i * nb + j] = ang * ang + ds * ds;
        }
    rc = gn_ip_emd_keyed(sa, na, sb, nb, c, ka, kb, &p->e, &p->n, &p->cost);
    if (!rc)
        rc = gn_ip_plan_index(p, na, nb);
out:
    free(c);
    free(sa);
    free(sb);
    free(ka);
    free(kb);
    free(ra);
    return rc;
}
