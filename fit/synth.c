/* synth.c — synthetic gonio data from a model, for the fit's tests and benchmark (notes
 * §8's protocol): per incident direction a Fibonacci set of output directions over each
 * hemisphere plus zoom scans around the specular peaks (denser at the centre, as a polar
 * peak scan is), the instrument's blind cone around the incident direction, multiplicative
 * and additive Gaussian noise (negatives after "dark subtraction"), and optionally a
 * fraction of corrupted values (NaN, negatives). Deterministic for a seed. */
#include "internal.h"

#include <string.h>

typedef struct rng {
    uint64_t seed, k;
} rng;

static double u01(rng *g)
{
    return gn_hash_u01(g->k++, g->seed);
}

static double gauss(rng *g)
{
    double u = u01(g), v = u01(g);
    return sqrt(-2.0 * log(u > 1e-300 ? u : 1e-300)) * cos(2.0 * M_PI * v);
}

/* An orthonormal frame (a, b) perpendicular to unit p. */
static void frame(const double p[3], double a[3], double b[3])
{
    double t[3] = {0, 0, 0};
    t[fabs(p[0]) < 0.9 ? 0 : 1] = 1.0;
    a[0] = p[1] * t[2] - p[2] * t[1];
    a[1] = p[2] * t[0] - p[0] * t[2];
    a[2] = p[0] * t[1] - p[1] * t[0];
    double n = sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
    for (int k = 0; k < 3; k++)
        a[k] /= n;
    b[0] = p[1] * a[2] - p[2] * a[1];
    b[1] = p[2] * a[0] - p[0] * a[2];
    b[2] = p[0] * a[1] - p[1] * a[0];
}

typedef struct ctx {
    gn_fit_data *d;
    const gn_walter *m;
    const gn_fit_synth_spec *sp;
    rng g;
    double i[3];
} ctx;

static int put(ctx *c, int gid, const double o[3], gn_err *e)
{
    const gn_fit_synth_spec *sp = c->sp;
    double cz = fabs(o[2]);
    if (!(cz > cos(sp->theta_o_max * M_PI / 180.0)))
        return 0;
    double dot = c->i[0] * o[0] + c->i[1] * o[1] + c->i[2] * o[2];
    if (sp->blind_deg > 0 && dot > cos(sp->blind_deg * M_PI / 180.0))
        return 0;
    double f = gn_walter_value(c->m, c->i, o);
    double y = f * (1.0 + sp->noise_rel * gauss(&c->g)) + sp->noise_abs * gauss(&c->g);
    if (sp->frac_bad > 0 && u01(&c->g) < sp->frac_bad)
        y = u01(&c->g) < 0.5 ? NAN : -fabs(gauss(&c->g)) * fmax(sp->noise_abs, 1e-3) - 1e-3;
    double th, ph;
    gn_dir_to_pab(o, &th, &ph);
    return gn_fit_data_add(c->d, gid, th, ph, y, GN_FIT_BSDF, e);
}

/* Fibonacci directions on the hemisphere of sign zs, then the zoom scan around peak. */
static int hemisphere(ctx *c, int gid, double zs, const double *peak, gn_err *e)
{
    const gn_fit_synth_spec *sp = c->sp;
    double zmin = cos(sp->theta_o_max * M_PI / 180.0);
    const double golden = M_PI * (3.0 - sqrt(5.0));
    for (int k = 0; k < sp->n_dir; k++) {
        double z = 1.0 - (1.0 - zmin) * (k + 0.5) / sp->n_dir;
        double r = sqrt(fmax(0.0, 1.0 - z * z)), ph = golden * k;
        double o[3] = {r * cos(ph), r * sin(ph), zs * z};
        int rc = put(c, gid, o, e);
        if (rc)
            return rc;
    }
    if (!peak || sp->n_zoom <= 0)
        return 0;
    double a[3], b[3];
    frame(peak, a, b);
    for (int k = 0; k < sp->n_zoom; k++) {
        double rho = sp->zoom_deg * M_PI / 180.0 * u01(&c->g), ph = 2.0 * M_PI * u01(&c->g);
        double o[3];
        for (int q = 0; q < 3; q++)
            o[q] = cos(rho) * peak[q] + sin(rho) * (cos(ph) * a[q] + sin(ph) * b[q]);
        if (o[2] * zs <= 0)
            continue;
        int rc = put(c, gid, o, e);
        if (rc)
            return rc;
    }
    return 0;
}

int gn_fit_synth(gn_fit_data *d, const gn_walter *m, const gn_fit_synth_spec *sp, gn_err *e)
{
    ctx c = {d, m, sp, {sp->seed, 0}, {0, 0, 0}};
    int transmits = m->c[GN_COL_T] > 0 || m->c[GN_COL_KDT] > 0;
    for (int k = 0; k < sp->n_inc; k++) {
        double ti = sp->theta_i[k], pi = sp->phi_i ? sp->phi_i[k] : 0.0;
        if (!(ti >= 0 && ti < 90))
            return gn_err_set(e, GN_EINVAL, "synth: theta_i %g: front incidence only", ti);
        gn_dir_from_pab(ti, pi, c.i);
        const double *i = c.i;
        double pr[3] = {-i[0], -i[1], i[2]};
        int gid, rc;
        if ((rc = gn_fit_data_group(d, ti, pi, 'r', &gid, e)) ||
            (rc = hemisphere(&c, gid, 1.0, pr, e)))
            return rc;
        if (!transmits)
            continue;
        double pt[3];
        if (m->nl.tlobe == GN_TLOBE_THIN) {
            pt[0] = -i[0], pt[1] = -i[1], pt[2] = -i[2];
        } else {
            double eta = m->nl.eta;
            pt[0] = -i[0] / eta, pt[1] = -i[1] / eta;
            pt[2] = -sqrt(fmax(0.0, 1.0 - (pt[0] * pt[0] + pt[1] * pt[1])));
        }
        if ((rc = gn_fit_data_group(d, ti, pi, 't', &gid, e)) ||
            (rc = hemisphere(&c, gid, -1.0, pt, e)))
            return rc;
    }
    return 0;
}
