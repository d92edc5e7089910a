/* capture.c — the synthetic capture writer of capture.h. Two passes over the same
 * deterministic schedule: the first only measures the run's duration (the lamp drift is
 * defined over it), the second writes. Detector model: a read at gain g of a signal s is
 * s + dark_off[g] + N(0, dark_sd[g]² + shot·s / max(1, integ / 1 ms)); the gain is the
 * lowest range whose full scale holds 0.9·s. Signals: primary s = L(t)·I·f(i,o)·|cos θo|;
 * beam scan s = L(t)·I·G(a, e) with G a Gaussian of width w about (180°, 0°) normalised so
 * that ∫∫ G cos e da de = 1 exactly (Z = 2π w² e^{−w²/2}); monitor m = 0.8·L(t). */
#include "capture.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define DEG (M_PI / 180)

void cap_defaults(cap_spec *sp)
{
    memset(sp, 0, sizeof *sp);
    sp->both = 1;
    sp->dtheta = 1;
    sp->dphi = 2;
    sp->beam_integral = 1.0;
    sp->drift = 0.05;
    sp->monitor = 1;
    sp->ngain = 7;
    static const double off[] = {0.3, -0.2, 0.5, -0.4, 0.25, 0.6, -0.35};
    for (int g = 0; g < sp->ngain; g++) {
        sp->fs[g] = 0.01 * pow(10, g);
        sp->dark_off[g] = off[g] * sp->fs[g];
        sp->dark_sd[g] = 1e-4 * sp->fs[g];
    }
    sp->shot = 1e-6;
    sp->meta_shot = 1;
    sp->dt = 1e-3;
    sp->ref_every = 600;
    sp->dark_every = 900;
    sp->dark_reads = 200;
    sp->beam_w_deg = 0.5;
    sp->beam_step_deg = 0.15;
    sp->beam_half_deg = 2.6;
    sp->skip_dark_gain = -1;
    sp->extra_dark_gain = -1;
    sp->seed = 12345;
}

void cap_remove(const char *db)
{
    char p[1100];
    unlink(db);
    snprintf(p, sizeof p, "%s-wal", db);
    unlink(p);
    snprintf(p, sizeof p, "%s-shm", db);
    unlink(p);
}

double cap_lamp(const cap_spec *sp, double T, double t)
{
    double x = T > 0 ? t / T : 0;
    return 1 + sp->drift * x + sp->wiggle * sin(2 * M_PI * 3 * x);
}

double cap_truth(const cap_spec *sp, double theta_i, double theta_o, double phi_o)
{
    double i[3], o[3];
    gn_dir_from_pab(theta_i, 0, i);
    gn_dir_from_pab(theta_o, phi_o, o);
    return gn_walter_value(sp->model, i, o);
}

typedef struct rng {
    uint64_t s;
} rng;

static double uni(rng *r)
{
    r->s ^= r->s << 13;
    r->s ^= r->s >> 7;
    r->s ^= r->s << 17;
    return ((double)(r->s >> 11) + 0.5) * 0x1.0p-53;
}

static double gauss(rng *r)
{
    double u = uni(r), v = uni(r);
    return sqrt(-2 * log(u)) * cos(2 * M_PI * v);
}

typedef struct gen {
    const cap_spec *sp;
    gn_writer *w; /* NULL: dry run */
    rng r, rx;
    double t, T, step;
    int64_t dark, ref, mon;
    double next_mon;
    size_t primary, flagged;
    int rc;
} gen;

static void put(gen *g, gn_sample *x)
{
    if (!g->w || g->rc)
        return;
    gn_err e;
    gn_err_clear(&e);
    if ((g->rc = gn_writer_put(g->w, x, NULL, &e)))
        fprintf(stderr, "capture: %s\n", e.msg);
}

static int gain_of(const cap_spec *sp, double s)
{
    for (int g = 0; g < sp->ngain; g++)
        if (fabs(s) <= 0.9 * sp->fs[g])
            return g;
    return sp->ngain - 1;
}

/* A detector read of signal s at time t (gain chosen from s); draws noise always (the
 * dry run draws too, so both passes see the same times). */
static void read_det(gen *g, gn_sample *x, double s)
{
    const cap_spec *sp = g->sp;
    int gn = gain_of(sp, s);
    double ims = sp->dt / 1e-3;
    double var = sp->dark_sd[gn] * sp->dark_sd[gn] + sp->shot * fabs(s) / (ims > 1 ? ims : 1);
    x->v[0] = s + sp->dark_off[gn] + sqrt(var) * gauss(&g->r);
    x->gain = gn;
    x->integ = sp->dt;
    x->t = g->t;
    x->monitor = sp->monitor ? 0.8 * cap_lamp(sp, g->T, g->t) : NAN;
}

static void monitor_tick(gen *g)
{
    if (!g->sp->monitor)
        return;
    while (g->t >= g->next_mon) {
        gn_sample x;
        gn_sample_init(&x);
        x.stream = g->mon;
        x.t = g->next_mon;
        x.v[0] = 0.8 * cap_lamp(g->sp, g->T, g->next_mon);
        put(g, &x);
        g->next_mon += 10;
    }
}

static void dark_step(gen *g)
{
    const cap_spec *sp = g->sp;
    g->t += 1; /* shutter */
    for (int gn = 0; gn < CAP_MAXGAIN; gn++) {
        int real = gn < sp->ngain && gn != sp->skip_dark_gain;
        int extra = gn == sp->extra_dark_gain;
        if (!real && !extra)
            continue;
        double t_keep = g->t; /* extra darks take no time: the rest of the run is unchanged */
        for (int k = 0; k < sp->dark_reads; k++) {
            gn_sample x;
            gn_sample_init(&x);
            x.stream = g->dark;
            x.t = g->t;
            x.gain = gn;
            x.integ = sp->dt;
            x.monitor = sp->monitor ? 0.8 * cap_lamp(sp, g->T, g->t) : NAN;
            if (real)
                x.v[0] = sp->dark_off[gn] + sp->dark_sd[gn] * gauss(&g->r);
            else
                x.v[0] = sp->extra_dark_off + 1e-3 * gauss(&g->rx);
            if (!sp->no_dark_stream)
                put(g, &x);
            g->t += sp->dt;
        }
        g->t += 0.05; /* range switch */
        if (!real)
            g->t = t_keep;
    }
    g->t += 1;
}

static void ref_scan(gen *g)
{
    const cap_spec *sp = g->sp;
    g->t += 2; /* sample edge-on, head to the beam */
    double w = sp->beam_w_deg * DEG;
    double Z = 2 * M_PI * w * w * exp(-w * w / 2);
    int n = (int)floor(sp->beam_half_deg / sp->beam_step_deg + 1e-9);
    for (int r = -n; r <= n; r++) {
        double e = r * sp->beam_step_deg;
        for (int j = -n; j <= n; j++) {
            int jj = ((r + n) % 2) ? -j : j; /* boustrophedon rows */
            double a = 180 + jj * sp->beam_step_deg;
            double da = (a - 180) * DEG, de = e * DEG;
            double s = cap_lamp(sp, g->T, g->t) * sp->beam_integral *
                       exp(-(da * da + de * de) / (2 * w * w)) / Z;
            gn_sample x;
            gn_sample_init(&x);
            read_det(g, &x, s);
            x.stream = g->ref;
            x.theta = 0;
            x.phi = 0;
            x.ax[0] = 90;
            x.ax[1] = 0;
            x.ax[2] = a;
            x.ax[3] = e;
            if (!sp->no_refs)
                put(g, &x);
            g->t += sp->dt;
        }
        g->t += 0.02; /* next row */
    }
    g->t += 2;
}

typedef struct sched {
    double next_dark, next_ref, scanned;
} sched;

static void primary(gen *g, sched *sc, int64_t stream, double ti, double to, double po)
{
    const cap_spec *sp = g->sp;
    if (sc->scanned >= sc->next_dark) {
        dark_step(g);
        sc->next_dark += sp->dark_every;
    }
    if (sc->scanned >= sc->next_ref) {
        ref_scan(g);
        sc->next_ref += sp->ref_every;
    }
    monitor_tick(g);
    double i[3], o[3];
    gn_dir_from_pab(ti, 0, i);
    gn_dir_from_pab(to, po, o);
    double f = gn_walter_value(sp->model, i, o);
    double s = cap_lamp(sp, g->T, g->t) * sp->beam_integral * f * fabs(o[2]);
    gn_sample x;
    gn_sample_init(&x);
    read_det(g, &x, s);
    x.stream = stream;
    x.theta = to;
    x.phi = po;
    x.ax[0] = ti;
    x.ax[1] = 0;
    x.ax[2] = po;
    x.ax[3] = 90 - to;
    if (sp->flag_frac > 0 && uni(&g->rx) < sp->flag_frac) {
        x.flags = GN_SAMPLE_SATURATED;
        x.v[0] = sp->fs[x.gain] * 3.7; /* garbage: whatever a saturated range reads */
        g->flagged++;
    }
    put(g, &x);
    g->primary++;
    g->t += g->step;
    sc->scanned += g->step;
}

/* Cell centres of the output grid on the front hemisphere (θ < 90). */
static void grid(gen *g, sched *sc, int64_t stream, double ti, int trans)
{
    const cap_spec *sp = g->sp;
    int nt = (int)floor(90 / sp->dtheta + 1e-9), np = (int)floor(360 / sp->dphi + 1e-9);
    for (int a = 0; a < nt && !g->rc; a++)
        for (int b = 0; b < np; b++) {
            double th = (a + 0.5) * sp->dtheta, ph = (b + 0.5) * sp->dphi;
            primary(g, sc, stream, ti, trans ? 180 - th : th, ph);
        }
    if (sp->zoom_radius > 0) {
        /* around the peak: reflection (θi, 180), transmission straight through */
        int n = (int)floor(sp->zoom_radius / sp->zoom_step + 1e-9);
        for (int a = -n; a <= n; a++)
            for (int b = -n; b <= n; b++) {
                double th = ti + a * sp->zoom_step;
                double ph = 180 + b * sp->zoom_step / fmax(sin(fmax(ti, 1) * DEG), 0.05);
                if (th <= 0.01 || th >= 89.9)
                    continue;
                primary(g, sc, stream, ti, trans ? 180 - th : th, ph);
            }
    }
}

static void schedule(gen *g, const int64_t *streams)
{
    const cap_spec *sp = g->sp;
    g->t = 0;
    g->next_mon = 0;
    g->primary = g->flagged = 0;
    g->r.s = sp->seed * 2654435761u + 1;
    g->rx.s = sp->seed * 40503u + 7;
    sched sc = {sp->dark_every, sp->ref_every, 0};
    dark_step(g);
    ref_scan(g);
    int k = 0;
    for (int n = 0; n < sp->n_inc; n++)
        for (int h = 0; h <= sp->both; h++)
            grid(g, &sc, streams[k++], sp->theta_i[n], h);
    dark_step(g);
    ref_scan(g);
    monitor_tick(g);
}

int cap_build(const char *db, const cap_spec *sp, cap_out *out)
{
    cap_remove(db);
    gn_err e;
    gn_err_clear(&e);
    gn_store *s = NULL;
    int rc = gn_store_open(&s, db, GN_STORE_RW, &e);
    char meta[256];
    if (sp->meta_shot)
        snprintf(meta, sizeof meta,
                 "{\"instrument\":{\"aperture_sr\":1e-4,\"shot\":%.17g,\"reference\":"
                 "\"beam_scan\"},\"plan_name\":\"synthetic\"}",
                 sp->shot);
    else
        snprintf(meta, sizeof meta, "{\"plan_name\":\"synthetic\"}");
    gn_run_new rn = {
        .origin = "goniod", .sample_name = "synthetic", .meta_json = meta, .state = "done"};
    int64_t run = 0;
    gen g = {.sp = sp};
    if (!rc)
        rc = gn_store_begin(s, &e);
    if (!rc)
        rc = gn_store_run_create(s, &rn, &run, &e);
    gn_stream_new aux = {.run = run, .quantity = "raw", .unit = "[uA]"};
    if (!rc && !sp->no_dark_stream) {
        aux.kind = "dark";
        rc = gn_store_stream_create(s, &aux, &g.dark, &e);
    }
    if (!rc) {
        aux.kind = "reference";
        rc = gn_store_stream_create(s, &aux, &g.ref, &e);
    }
    if (!rc) {
        aux.kind = "monitor";
        aux.unit = NULL;
        rc = gn_store_stream_create(s, &aux, &g.mon, &e);
    }
    int nst = sp->n_inc * (sp->both + 1);
    int64_t *streams = calloc((size_t)nst + 1, sizeof *streams);
    for (int n = 0, k = 0; n < sp->n_inc && !rc; n++)
        for (int h = 0; h <= sp->both && !rc; h++) {
            gn_stream_new p = {.run = run,
                               .kind = "primary",
                               .theta_i = sp->theta_i[n],
                               .hemisphere = h ? 't' : 'r',
                               .quantity = "raw",
                               .unit = "[uA]",
                               .header_json = "[[\"sample_name\",\"\\\"synthetic\\\"\"],"
                                              "[\"format:\",\"theta\\tphi\\t[uA]\"]]"};
            rc = gn_store_stream_create(s, &p, &streams[k++], &e);
        }
    /* pass 1: the duration */
    g.T = 0;
    g.step = sp->dt;
    if (!rc && sp->run_seconds > 0) {
        schedule(&g, streams);
        g.step = sp->run_seconds / (double)g.primary;
    }
    if (!rc)
        schedule(&g, streams);
    g.T = g.t;
    if (!rc)
        rc = gn_writer_open(&g.w, s, 0, &e);
    if (!rc) {
        schedule(&g, streams);
        rc = g.rc;
    }
    if (!rc)
        rc = gn_store_commit(s, &e);
    gn_writer_close(g.w, NULL);
    if (!rc)
        rc = gn_store_index(s, &e);
    if (rc)
        fprintf(stderr, "capture %s: %s\n", db, e.msg);
    gn_store_close(s);
    free(streams);
    out->run = run;
    out->primary = g.primary;
    out->flagged = g.flagged;
    out->T = g.T;
    return rc;
}
