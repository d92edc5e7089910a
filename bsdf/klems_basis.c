/* klems_basis.c — Klems angle bases (LBNL/Klems Full, Half, Quarter, with the band edges of
 * RADIANCE's bsdf_m.c tables): patch of a direction, patch centre, projected solid angle Λ.
 * The lookup follows RADIANCE's fo_getndx (front-exiting convention, band lower edges
 * inclusive, φ rounded to the nearest patch centre) so that our reader picks the patch
 * RADIANCE picks. gn_klems_free also lives here. */
#include "internal.h"

#include <stdlib.h>
#include <string.h>

typedef struct named_basis {
    const char *name;
    int nbands;
    double edge[GN_KLEMS_MAXBANDS + 1]; /* lower edges, then 90 */
    int nphi[GN_KLEMS_MAXBANDS];
} named_basis;

static const named_basis named[] = {
    {"LBNL/Klems Full",
     9,
     {0, 5, 15, 25, 35, 45, 55, 65, 75, 90},
     {1, 8, 16, 20, 24, 24, 24, 16, 12}},
    {"LBNL/Klems Half", 7, {0, 6.5, 19.5, 32.5, 46.5, 61.5, 76.5, 90}, {1, 8, 12, 16, 20, 12, 4}},
    {"LBNL/Klems Quarter", 5, {0, 9, 27, 46, 66, 90}, {1, 8, 12, 12, 8}},
};

/* Case-insensitive name match, as RADIANCE (strcasecmp). */
static int same_name(const char *a, const char *b)
{
    for (; *a && *b; a++, b++) {
        char x = *a, y = *b;
        if (x >= 'A' && x <= 'Z')
            x = (char)(x - 'A' + 'a');
        if (y >= 'A' && y <= 'Z')
            y = (char)(y - 'A' + 'a');
        if (x != y)
            return 0;
    }
    return *a == *b;
}

int gn_klems_basis_named(const char *name, gn_klems_basis *b, gn_err *e)
{
    for (size_t k = 0; k < sizeof named / sizeof named[0]; k++) {
        if (!name || !same_name(name, named[k].name))
            continue;
        memset(b, 0, sizeof *b);
        snprintf(b->name, sizeof b->name, "%s", named[k].name);
        b->nbands = named[k].nbands;
        b->n = 0;
        for (int j = 0; j < b->nbands; j++) {
            b->theta_lo[j] = named[k].edge[j];
            b->theta_hi[j] = named[k].edge[j + 1];
            b->nphi[j] = named[k].nphi[j];
            b->n += b->nphi[j];
        }
        return 0;
    }
    return gn_err_set(e, GN_ENOTFOUND,
                      "klems: angle basis \"%s\" unknown (LBNL/Klems Full, Half, Quarter)",
                      name ? name : "(null)");
}

/* RADIANCE's fo_getndx with |z|: θ from acos (clamped), the band whose lower edge is the
 * last one ≤ θ (−1 at θ ≥ the top edge, i.e. z == 0), φ rounded to the nearest centre. */
int gn_klems_patch(const gn_klems_basis *b, const double v[3])
{
    double z = fabs(v[2]);
    if (!(z <= 1.00001) || b->nbands <= 0)
        return -1;
    double pol = z >= 1.0 ? 0.0 : 180.0 / M_PI * acos(z);
    double azi = 180.0 / M_PI * atan2(v[1], v[0]);
    if (azi < 0.0)
        azi += 360.0;
    if (!(pol < b->theta_hi[b->nbands - 1]))
        return -1;
    int li = 0;
    while (li + 1 < b->nbands && b->theta_lo[li + 1] <= pol)
        li++;
    int ndx = (int)((1.0 / 360.0) * azi * b->nphi[li] + 0.5);
    if (ndx >= b->nphi[li])
        ndx = 0;
    for (int j = 0; j < li; j++)
        ndx += b->nphi[j];
    return ndx;
}

/* Band of patch k and k's index within it (-1 if k is out of range). */
static int band_of(const gn_klems_basis *b, int k, int *kk)
{
    if (k < 0 || k >= b->n)
        return -1;
    int li = 0;
    while (li < b->nbands && k >= b->nphi[li])
        k -= b->nphi[li++];
    if (li >= b->nbands)
        return -1;
    *kk = k;
    return li;
}

/* Centre: θ the middle of the band (0 for a polar cap: a band with one patch starting at
 * 0), φ = k·360/nphi; front-exiting (z ≥ 0). */
void gn_klems_centre(const gn_klems_basis *b, int k, double v[3])
{
    int kk = 0, li = band_of(b, k, &kk);
    if (li < 0) {
        v[0] = v[1] = 0.0;
        v[2] = 1.0;
        return;
    }
    double th = (li == 0 && b->nphi[0] == 1 && b->theta_lo[0] <= 0.0)
                    ? 0.0
                    : 0.5 * (b->theta_lo[li] + b->theta_hi[li]);
    double ph = 2.0 * M_PI * kk / b->nphi[li];
    double t = th * (M_PI / 180.0);
    v[0] = sin(t) * cos(ph);
    v[1] = sin(t) * sin(ph);
    v[2] = cos(t);
}

/* Λ = π(cos²θlo − cos²θhi)/nphi, as RADIANCE's io_getohm. */
double gn_klems_lambda(const gn_klems_basis *b, int k)
{
    int kk = 0, li = band_of(b, k, &kk);
    if (li < 0)
        return 0.0;
    double c0 = cos(M_PI / 180.0 * b->theta_lo[li]), c1 = cos(M_PI / 180.0 * b->theta_hi[li]);
    return M_PI * (c0 * c0 - c1 * c1) / (double)b->nphi[li];
}

void gn_klems_free(gn_klems *k)
{
    if (!k)
        return;
    free(k->m);
    k->m = NULL;
}
