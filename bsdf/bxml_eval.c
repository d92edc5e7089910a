/* bxml_eval.c — the value RADIANCE's bsdfquery prints for a BSDF XML file and one input line
 * "i o" (bsdf.h gn_bxml_eval), re-derived from RADIANCE's readers for the CIE-Y channel.
 * The load-time steps that change values (Lambertian split, dropping insignificant
 * components) are recomputed from the stored component on every call, so a gn_bxml built in
 * memory answers as if it had been written and loaded. */
#include "internal.h"

#include <float.h>
#include <string.h>

/* RADIANCE's fvect.c normalize(): first-order length near 1 (FTINY = 1e-6). */
static double rad_normalize(double v[3])
{
    double d = v[0] * v[0] + v[1] * v[1] + v[2] * v[2], len;
    if (d == 0.0)
        return 0.0;
    if (d <= 1.0 + 1e-6 && d >= 1.0 - 1e-6) {
        len = 0.5 + 0.5 * d;
        d = 2.0 - len;
    } else {
        len = sqrt(d);
        d = 1.0 / len;
    }
    v[0] *= d;
    v[1] *= d;
    v[2] *= d;
    return len;
}

/* disk2square.c disk2square(), operation for operation (the cell a query falls into must
 * be RADIANCE's one, also at ULP distance from a cell edge). */
static void rad_disk2square(double sq[2], double diskx, double disky)
{
    double r = sqrt(diskx * diskx + disky * disky);
    double phi = atan2(disky, diskx);
    double a, b;
    if (phi < -M_PI / 4)
        phi += 2 * M_PI;
    if (phi < M_PI / 4) {
        a = r;
        b = phi * a / (M_PI / 4);
    } else if (phi < 3 * M_PI / 4) {
        b = r;
        a = -(phi - M_PI / 2) * b / (M_PI / 4);
    } else if (phi < 5 * M_PI / 4) {
        a = -r;
        b = (phi - M_PI) * a / (M_PI / 4);
    } else {
        b = -r;
        a = -(phi - 3 * M_PI / 2) * b / (M_PI / 4);
    }
    sq[0] = a * (0.5 / 0.9999999999999) + 0.5;
    sq[1] = b * (0.5 / 0.9999999999999) + 0.5;
}

/* ---- tensor trees: bsdf_t.c subtract_min_Y, get_extrema (SDsmallestLeaf, SDavgTreBox) */

static float tree_min(const gn_ttree *t, size_t n)
{
    float vmin = FLT_MAX;
    if (t->kid[n] >= 0) {
        for (int c = (1 << t->rank) - 1; c >= 0; c--) {
            float v = tree_min(t, (size_t)t->kid[n] + (size_t)c);
            if (v < vmin)
                vmin = v;
        }
    } else {
        size_t nv = (size_t)1 << (t->rank * t->lg[n]);
        for (size_t k = 0; k < nv; k++)
            if (t->val[t->off[n] + k] < vmin)
                vmin = t->val[t->off[n] + k];
    }
    return vmin;
}

/* The Y minimum RADIANCE splits off as Lambertian (0: none): TT3 looks only at the used half
 * of dimension 0 and never takes more than 1.5/π; both skip minima ≤ 0.01/π. */
static float tree_lamb_min(const gn_ttree *t)
{
    const float vmaxmin = (float)(1.5 / M_PI);
    float vmin;
    if (t->rank == 3) {
        vmin = vmaxmin;
        if (t->kid[0] >= 0) {
            for (int c = 0; c < 8; c += 2) {
                float v = tree_min(t, (size_t)t->kid[0] + (size_t)c);
                if (v < vmin)
                    vmin = v;
            }
        } else if (t->lg[0]) {
            for (size_t k = (size_t)1 << (3 * t->lg[0] - 1); k-- > 0;)
                if (t->val[t->off[0] + k] < vmin)
                    vmin = t->val[t->off[0] + k];
        } else
            vmin = t->val[t->off[0]];
    } else
        vmin = tree_min(t, 0);
    if ((vmin >= vmaxmin) | (vmin <= .01 / M_PI))
        return 0.0f;
    return vmin;
}

static double smallest_leaf(const gn_ttree *t, size_t n)
{
    if (t->kid[n] >= 0) {
        double lmin = 1.0;
        for (int c = (1 << t->rank) - 1; c >= 0; c--) {
            double l = smallest_leaf(t, (size_t)t->kid[n] + (size_t)c);
            if (l < lmin)
                lmin = l;
        }
        return 0.5 * lmin;
    }
    return 1.0 / (double)(1 << t->lg[n]);
}

/* Mean of the tree over the box [bmin, bmax) (SDavgTreBox). */
static double avg_box(const gn_ttree *t, size_t n, const double *bmin, const double *bmax)
{
    int nd = t->rank;
    for (int i = 0; i < nd; i++)
        if (bmin[i] >= 1.0 || bmax[i] <= 0 || bmin[i] >= bmax[i])
            return 0.0;
    if (t->kid[n] >= 0) {
        double sum = 0.0, wsum = 1e-20, sbmin[4], sbmax[4];
        for (int c = (1 << nd) - 1; c >= 0; c--) {
            double w = 1.0;
            for (int i = 0; i < nd; i++) {
                sbmin[i] = 2.0 * bmin[i];
                sbmax[i] = 2.0 * bmax[i];
                if (c & 1 << i) {
                    sbmin[i] -= 1.0;
                    sbmax[i] -= 1.0;
                }
                if (sbmin[i] < 0.0)
                    sbmin[i] = 0.0;
                if (sbmax[i] > 1.0)
                    sbmax[i] = 1.0;
                if (sbmin[i] >= sbmax[i]) {
                    w = 0.0;
                    break;
                }
                w *= sbmax[i] - sbmin[i];
            }
            if (w > 1e-10) {
                sum += w * avg_box(t, (size_t)t->kid[n] + (size_t)c, sbmin, sbmax);
                wsum += w;
            }
        }
        return sum / wsum;
    }
    int side = 1 << t->lg[n], imin[4], imax[4];
    size_t cnt = 1;
    for (int i = 0; i < nd; i++) {
        imin[i] = bmin[i] <= 0 ? 0 : (int)(side * bmin[i]);
        imax[i] = bmax[i] >= 1.0 ? side : (int)(side * bmax[i] + .999999);
        cnt *= (size_t)(imax[i] - imin[i]);
    }
    if (!cnt)
        return 0.0;
    double sum = 0.0;
    int idx[4];
    memcpy(idx, imin, sizeof idx);
    for (;;) {
        size_t k = 0;
        for (int i = 0; i < nd; i++)
            k = k * (size_t)side + (size_t)idx[i];
        sum += t->val[t->off[n] + k];
        int i = nd - 1;
        while (i >= 0 && ++idx[i] >= imax[i]) {
            idx[i] = imin[i];
            i--;
        }
        if (i < 0)
            break;
    }
    return sum / (double)cnt;
}

/* get_extrema's maxHemi: π × the largest mean over incident strips of width ≥ 1/32. */
static double tree_max_hemi(const gn_ttree *t)
{
    double step = smallest_leaf(t, 0), bmin[4], bmax[4], best = 0.0;
    if (step < .03125)
        step = .03125;
    if (t->rank == 3) {
        bmin[1] = bmin[2] = 0.0;
        bmax[1] = bmax[2] = 1.0;
        for (bmin[0] = 0.0; bmin[0] < .5 - 1e-6; bmin[0] += step) {
            bmax[0] = bmin[0] + step;
            double h = avg_box(t, 0, bmin, bmax);
            if (h > best)
                best = h;
        }
    } else {
        bmin[2] = bmin[3] = 0.0;
        bmax[2] = bmax[3] = 1.0;
        for (bmin[0] = 0.0; bmin[0] < 1.0 - 1e-6; bmin[0] += step) {
            bmax[0] = bmin[0] + step;
            for (bmin[1] = 0.0; bmin[1] < 1.0 - 1e-6; bmin[1] += step) {
                bmax[1] = bmin[1] + step;
                double h = avg_box(t, 0, bmin, bmax);
                if (h > best)
                    best = h;
            }
        }
    }
    return best * M_PI;
}

/* SDqueryTre: side checks, the transmission swap, the grid position, the cell's value. */
static float tree_query(const gn_ttree *t, gn_part side, const double *inVec, const double *outVec)
{
    const double *tmp;
    switch (side) {
    case GN_PART_RF:
        if ((outVec[2] < 0) | (inVec[2] < 0))
            return 0;
        break;
    case GN_PART_RB:
        if ((outVec[2] > 0) | (inVec[2] > 0))
            return 0;
        break;
    case GN_PART_TF:
        if (outVec[2] > 0) {
            if (inVec[2] > 0)
                return 0;
            tmp = outVec;
            outVec = inVec;
            inVec = tmp;
        } else if (inVec[2] < 0)
            return 0;
        break;
    case GN_PART_TB:
        if (inVec[2] > 0) {
            if (outVec[2] > 0)
                return 0;
            tmp = outVec;
            outVec = inVec;
            inVec = tmp;
        } else if (outVec[2] < 0)
            return 0;
        break;
    }
    double pos[4] = {0, 0, 0, 0};
    if (t->rank == 3) {
        double theta = -atan2(-inVec[1], -inVec[0]), rx = outVec[0], ry = outVec[1];
        if (theta != 0.0) { /* spinvector about +z */
            double cost = cos(theta), sint = sin(theta);
            rx = outVec[0] * cost + 0.0 + (-outVec[1]) * sint;
            ry = outVec[1] * cost + 0.0 + outVec[0] * sint;
        }
        pos[0] = (.5 - 1e-6) - .5 * sqrt(inVec[0] * inVec[0] + inVec[1] * inVec[1]);
        rad_disk2square(pos + 1, rx, ry);
    } else {
        rad_disk2square(pos, -inVec[0], -inVec[1]);
        rad_disk2square(pos + 2, outVec[0], outVec[1]);
    }
    return (float)gn_ttree_lookup(t, pos);
}

/* ---- Klems: bsdf_m.c fo/fi/bo/bi_getndx, get_extrema, subtract_min, SDgetMtxBSDF */

/* fo_getndx: front-exiting; −1 for z < 0. */
static int fo_ndx(const gn_klems_basis *b, double x, double y, double z)
{
    double v[3] = {x, y, z};
    if (z < 0)
        return -1;
    return gn_klems_patch(b, v);
}

static int inc_ndx(const gn_klems *k, gn_part p, const double *v)
{
    if (p == GN_PART_RF || p == GN_PART_TF)
        return fo_ndx(&k->in, -v[0], -v[1], v[2]); /* fi_getndx */
    return fo_ndx(&k->in, -v[0], -v[1], -v[2]);    /* bi_getndx */
}

static int out_ndx(const gn_klems *k, gn_part p, const double *v)
{
    if (p == GN_PART_RF || p == GN_PART_TB)
        return fo_ndx(&k->out, v[0], v[1], v[2]); /* fo_getndx */
    return fo_ndx(&k->out, v[0], v[1], -v[2]);    /* bo_getndx */
}

static float klems_lamb_min(const gn_klems *k)
{
    size_t n = (size_t)k->in.n * (size_t)k->out.n;
    float ymin = FLT_MAX;
    for (size_t j = 0; j < n; j++)
        if ((float)k->m[j] < ymin)
            ymin = (float)k->m[j];
    return ymin <= .01 / M_PI ? 0.0f : ymin;
}

static double klems_max_hemi(const gn_klems *k)
{
    double best = 0.0;
    for (int i = k->in.n; i--;) {
        double hemi = 0.0;
        for (int o = k->out.n; o--;)
            hemi += gn_klems_lambda(&k->out, o) * (double)(float)k->m[(size_t)o * k->in.n + i];
        if (hemi > best)
            best = hemi;
    }
    return best;
}

static float klems_query(const gn_klems *k, gn_part p, const double *inVec, const double *outVec)
{
    int i = inc_ndx(k, p, inVec), o = out_ndx(k, p, outVec);
    if ((i < 0) & (o < 0)) {
        i = inc_ndx(k, p, outVec);
        o = out_ndx(k, p, inVec);
    }
    if ((i < 0) | (o < 0))
        return 0.0f;
    return (float)k->m[(size_t)o * k->in.n + i];
}

/* ---- the whole query */

typedef struct gn_bxml_prep part_state;

static void part_prepare(const gn_bxml *x, int p, part_state *s)
{
    memset(s, 0, sizeof *s);
    if (!x->has[p])
        return;
    double hemi;
    if (x->kind == GN_BXML_KLEMS) {
        if (!x->kl[p].m)
            return;
        hemi = klems_max_hemi(&x->kl[p]);
        s->sub = klems_lamb_min(&x->kl[p]);
    } else {
        if (x->tt[p].nnodes == 0)
            return;
        hemi = tree_max_hemi(&x->tt[p]);
        s->sub = tree_lamb_min(&x->tt[p]);
    }
    s->loaded = 1;
    s->lamb = M_PI * s->sub;
    s->kept = hemi - s->lamb > .001;
}

void gn_bxml_prepare(gn_bxml *x)
{
    for (int p = 0; p < 4; p++)
        part_prepare(x, p, &x->prep[p]);
    x->prepared = 1;
}

/* The value bsdfquery prints (before its "%.6e") for the input line "i o":
 *  - bsdfquery.c:47 normalises both vectors (fvect.c:132 normalize), and bsdfquery.c:118
 *    calls SDevalBSDF(&sval, odir, idir): o fills the incident slot inVec, i the outgoing.
 *  - bsdf.c:636-676 SDevalBSDF: the side is picked from inVec.z > 0 and outVec.z > 0 (rf,
 *    rb, else tf for inVec in front or tb, each transmission falling back to the other when
 *    absent); value = Lambertian hemispherical/π + the component's coefficient (a float).
 *  - bsdf.c:230-241 SDloadFile drops a component whose maxHemi (after the Lambertian split)
 *    is ≤ .001 (the Lambertian part stays); tLambFront/Back copy the other side when only
 *    one transmission was read (bsdf_t.c:1433-1440, bsdf_m.c:711-718).
 *  - Tensor trees: bsdf_t.c:1195-1224 subtract_min_Y (TT3 min over the used half of
 *    dimension 0, capped at 1.5/π, ignored ≤ .01/π; subtracted in float, clamped at 0);
 *    bsdf_t.c:1031-1067 get_extrema (π × max mean over strips, SDavgTreBox :283);
 *    bsdf_t.c:589-598 SDgetTreBSDF → :520-585 SDqueryTre (side checks, the transmission
 *    swap, TT3 spin by −atan2(−in.y, −in.x) and (0.5 − FTINY) − 0.5·sin θ, TT4
 *    disk2square(−in.x, −in.y), disk2square.c:82 literally), :466-510 SDlookupTre (cell
 *    value, no interpolation, via gn_ttree_lookup).
 *  - Klems: bsdf_m.c:725-746 SDgetMtxBSDF (fi/bi_getndx of inVec, fo/bo_getndx of outVec per
 *    component, :166-300; reciprocal retry when both fail); values stored as float
 *    (:508-528, negatives 0); bsdf_m.c:593-636 subtract_min (min over the matrix if
 *    > .01/π); bsdf_m.c:367-398 get_extrema (max_i Σ_o Λ_o m[o][i]).
 * Not mirrored: colour (CIE-u/v trees, CIE-X/Z matrices) — RADIANCE then returns the sum of
 * RGB coefficients, equal to Y up to float rounding. SDsimplifyTre (bsdf_t.c:154) only
 * re-lays equal-depth grids into one; lookups, minima and the smallest leaf are unchanged
 * (strip means may differ in the last bits: only the .001 test uses them). */
double gn_bxml_eval(const gn_bxml *x, const double i[3], const double o[3])
{
    double inVec[3] = {o[0], o[1], o[2]}, outVec[3] = {i[0], i[1], i[2]};
    if (rad_normalize(inVec) == 0.0 || rad_normalize(outVec) == 0.0)
        return 0.0;
    part_state tmp[4];
    const part_state *s = x->prep;
    if (!x->prepared) {
        for (int p = 0; p < 4; p++)
            part_prepare(x, p, &tmp[p]);
        s = tmp;
    }
    int inFront = inVec[2] > 0, outFront = outVec[2] > 0;
    double lamb;
    int comp;
    if (inFront & outFront) {
        lamb = s[GN_PART_RF].lamb;
        comp = s[GN_PART_RF].kept ? GN_PART_RF : -1;
    } else if (!(inFront | outFront)) {
        lamb = s[GN_PART_RB].lamb;
        comp = s[GN_PART_RB].kept ? GN_PART_RB : -1;
    } else {
        int a = inFront ? GN_PART_TF : GN_PART_TB, b = inFront ? GN_PART_TB : GN_PART_TF;
        lamb = s[a].loaded ? s[a].lamb : s[b].lamb;
        comp = s[a].kept ? a : (s[b].kept ? b : -1);
    }
    double val = lamb * (1. / M_PI);
    if (comp < 0)
        return val;
    float c;
    if (x->kind == GN_BXML_KLEMS)
        c = klems_query(&x->kl[comp], (gn_part)comp, inVec, outVec);
    else
        c = tree_query(&x->tt[comp], (gn_part)comp, inVec, outVec);
    if (s[comp].sub > 0.0f && (c -= s[comp].sub) < 0)
        c = 0.0f;
    val += c;
    return val;
}
