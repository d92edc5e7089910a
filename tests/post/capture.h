/* capture.h — synthetic goniod captures for the normaliser's tests and benchmark, written
 * straight through the store API by the capture contract of issue 9 (run.meta instrument,
 * one primary raw stream per incident direction and hemisphere, one dark, one reference,
 * one monitor stream), from a known BSDF, a known lamp drift, dark offsets and read noise
 * per gain range and shot noise. Nothing here calls the normaliser: the truth each test
 * compares with is cap_truth() (the model and the lamp evaluated directly). */
#ifndef GN_TEST_CAPTURE_H
#define GN_TEST_CAPTURE_H

#include "bsdf.h"
#include "store.h"

#include <stddef.h>
#include <stdint.h>

#define CAP_MAXGAIN 10

typedef struct cap_spec {
    const gn_walter *model; /* the sample's BSDF */
    int n_inc;
    const double *theta_i; /* φi = 0 */
    int both;              /* 1: reflection and transmission streams, 0: reflection */
    double dtheta, dphi;   /* output grid: cell centres (k + ½)·dθ, (j + ½)·dφ, θ < 90 */
    double zoom_radius, zoom_step; /* > 0: extra patch about (θi, 180°) (mirrored for t) */
    double beam_integral;          /* I = P·R·Ω_det at lamp 1, µA·sr */
    double drift;                  /* lamp change over the run, relative (linear) */
    double wiggle; /* relative amplitude of a sinusoid on the lamp (period 1/3 run) */
    int monitor;   /* 1: monitor values on every read + a monitor stream */
    int ngain;
    double fs[CAP_MAXGAIN], dark_off[CAP_MAXGAIN], dark_sd[CAP_MAXGAIN];
    double shot;                  /* variance per µA at 1 ms */
    int meta_shot;                /* 1: run.meta instrument.shot = shot; 0: no "instrument" */
    double dt;                    /* seconds between reads (and integration time) */
    double ref_every, dark_every; /* seconds of scanning between references, darks */
    int dark_reads;
    double beam_w_deg, beam_step_deg, beam_half_deg;
    int no_refs;           /* 1: the reference stream has no samples */
    int no_dark_stream;    /* 1: no dark stream at all */
    int skip_dark_gain;    /* ≥ 0: no dark reads at this gain range */
    int extra_dark_gain;   /* ≥ 0: also darks at this (otherwise unused) gain range ... */
    double extra_dark_off; /* ... with this offset (own random generator) */
    double flag_frac;      /* fraction of primary reads flagged saturated (value garbage) */
    double run_seconds;    /* > 0: spread the reads over this many seconds (bench) */
    uint64_t seed;
} cap_spec;

/* Sensible defaults: the walter-iso-like test set (fills everything but model, theta_i). */
void cap_defaults(cap_spec *sp);

/* The Walter sample most captures of the tests and the benchmark are made of (the
 * walter-iso-like parameters of issue 9). */
static const gn_walter_params cap_walter_params = {
    .model = GN_MODEL_WALTER, .kd = 0.05, .ksr = 0.2, .f0r = 0.04, .alpha_r = 0.15, .kst = 0.5,
    .f0t = 0.04, .alpha_t = 0.25, .eta_i = 1, .eta_o = 1.5, .kdt = 0};

typedef struct cap_out {
    int64_t run;
    size_t primary; /* primary reads written */
    size_t flagged;
    double T; /* run duration, s */
} cap_out;

/* Create db (removed first) and write one capture. 0 on success. */
int cap_build(const char *db, const cap_spec *sp, cap_out *out);

/* The lamp factor at time t of a capture (1 at t = 0). */
double cap_lamp(const cap_spec *sp, double T, double t);

/* Remove a database with its -wal and -shm files. */
void cap_remove(const char *db);

/* The truth f(i, o) in sr⁻¹ of the model for light from (θi, 0) seen at (θo, φo). */
double cap_truth(const cap_spec *sp, double theta_i, double theta_o, double phi_o);

#endif
