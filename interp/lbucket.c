/* lbucket.c — a spatial index of lobes on the sphere: (θ, φ) bins of 3° × 6°, each
 * listing (in increasing lobe order) the lobes whose cut-off cap can reach a direction in
 * it; caps wider than a given radius go to one "wide" list instead. The lobe fit (lobes.c)
 * and the slice source (src.c) sum only the lobes of one bin instead of all of them. The
 * bins are conservative: every lobe whose cap holds a direction of the bin is listed. */
#include "internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static void ang(const double v[3], double *th, double *ph)
{
    double z = v[2] > 1 ? 1 : v[2] < -1 ? -1 : v[2];
    *th = acos(z);
    *ph = atan2(v[1], v[0]);
    if (*ph < 0)
        *ph += 2 * IP_PI;
}

static int bin_th(double th)
{
    int k = (int)(th / IP_PI * IP_LB_NTH);
    return k < 0 ? 0 : k >= IP_LB_NTH ? IP_LB_NTH - 1 : k;
}

static int bin_ph(double ph)
{
    int k = (int)(ph / (2 * IP_PI) * IP_LB_NPH);
    return ((k % IP_LB_NPH) + IP_LB_NPH) % IP_LB_NPH;
}

int gn_ip_lbuck_bin(const double v[3])
{
    double th, ph;
    ang(v, &th, &ph);
    return bin_th(th) * IP_LB_NPH + bin_ph(ph);
}

/* The bins of the cap of radius r about centre c: counted into cnt[b + 1] (ids NULL) or
 * written to ids[cnt[b] + fill[b]++]. The cap spans θc ± r in θ and at most
 * asin(sin r / sin θc) either side of φc (all φ when it holds a pole). */
static void cap_bins(const double c[3], double r, int *cnt, int *ids, int *fill, int id)
{
    double th, ph;
    ang(c, &th, &ph);
    int t0 = bin_th(th - r), t1 = bin_th(th + r);
    int allph = th - r <= 0 || th + r >= IP_PI;
    double dph = 0;
    if (!allph) {
        /* the widest φ extent of a cap of radius r about θ: asin(sin r / sin θ) */
        double x = sin(r) / sin(th);
        if (x >= 1)
            allph = 1;
        else
            dph = asin(x);
    }
    int p0 = 0, np = IP_LB_NPH;
    if (!allph) {
        p0 = (int)floor((ph - dph) / (2 * IP_PI) * IP_LB_NPH);
        int p1 = (int)floor((ph + dph) / (2 * IP_PI) * IP_LB_NPH);
        np = p1 - p0 + 1;
        if (np > IP_LB_NPH)
            np = IP_LB_NPH;
    }
    for (int t = t0; t <= t1; t++)
        for (int k = 0; k < np; k++) {
            int p = ((p0 + k) % IP_LB_NPH + IP_LB_NPH) % IP_LB_NPH, b = t * IP_LB_NPH + p;
            if (ids)
                ids[cnt[b] + fill[b]++] = id;
            else
                cnt[b + 1]++;
        }
}

int gn_ip_lbuck_build(ip_lbuck *b, const double *c, size_t stride, const double *r, size_t n,
                      double wide)
{
    memset(b, 0, sizeof *b);
    size_t nb = (size_t)IP_LB_NTH * IP_LB_NPH;
    b->off = calloc(nb + 1, sizeof *b->off);
    b->wide = malloc((n ? n : 1) * sizeof *b->wide);
    int *fill = calloc(nb, sizeof *fill);
    if (!b->off || !b->wide || !fill) {
        free(fill);
        gn_ip_lbuck_free(b);
        return GN_ENOMEM;
    }
    for (size_t k = 0; k < n; k++) {
        if (r[k] >= wide)
            b->wide[b->nwide++] = (int)k;
        else
            cap_bins(c + k * stride, r[k], b->off, NULL, NULL, 0);
    }
    for (size_t k = 0; k < nb; k++)
        b->off[k + 1] += b->off[k];
    b->ids = malloc(((size_t)b->off[nb] + 1) * sizeof *b->ids);
    if (!b->ids) {
        free(fill);
        gn_ip_lbuck_free(b);
        return GN_ENOMEM;
    }
    for (size_t k = 0; k < n; k++)
        if (r[k] < wide)
            cap_bins(c + k * stride, r[k], b->off, b->ids, fill, (int)k);
    free(fill);
    return 0;
}

void gn_ip_lbuck_free(ip_lbuck *b)
{
    free(b->off);
    free(b->ids);
    free(b->wide);
    memset(b, 0, sizeof *b);
}
