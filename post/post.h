/* post.h — the post-capture chain (DESIGN.md §7). For now: normalisation, which turns a
 * goniod run's raw detector streams into absolute BSDF streams of the same run, from
 * nothing but what the instrument recorded (darks at every gain range, beam-scan
 * references, the monitor, per-sample gain, integration time and flags).
 *
 * The physics (notes/pgii.md §5, BME's definition):
 *   dark(g, t)  mean of the dark step reads at gain g, linear in time between the two
 *               dark steps that bracket t (nearest outside); never another gain's dark
 *   I_k         integral of beam scan k: ∫∫ (v − dark) cos e da de (a, e in radians,
 *               trapezoid along each row of constant elevation, then across the rows)
 *   P(t)        with a monitor: interp_k(I_k / m_k)(t) · m(t); without: interp_k(I_k)(t)
 *   DSF         (v − dark(t, g)) / P(t);  BSDF = DSF / |cos θo|  (DESIGN.md §3)
 * The detector aperture Ω_det cancels: the scan integral is P_i·R·Ω_det and the scattered
 * signal Ω_det·f·cos θo·P_i·R.
 *
 * Uncertainty (1 σ, stored beside each value in sample.sigma):
 *   σ_v²      = σ_dark(g, t)² + shot·|v − dark| / max(1, integ / 1 ms)
 *   σ_P,rel²  = (σ_I / I)² interpolated + (half the relative difference of the two
 *               bracketing references' I/m)², σ_I propagated from σ_v over the scan points
 *   σ_BSDF    = sqrt(σ_v²/P² + (DSF·σ_P,rel)²) / |cos θo|
 * shot is run.meta "instrument"."shot" (µA² per µA at 1 ms); without it 0 (reported). */
#ifndef GN_POST_H
#define GN_POST_H

#include "base.h"
#include "store.h"

#include <stdint.h>

/* Samples flagged like this are kept and marked (flags copied) but left out of fits. */
#define GN_NORM_FLAGGED (GN_SAMPLE_SATURATED | GN_SAMPLE_AFTER_RESUME | GN_SAMPLE_INCOMPLETE)

/* The calibration of one run: dark table, beam integrals, monitor series (opaque). */
typedef struct gn_norm_cal gn_norm_cal;

/* What gn_normalise did. */
typedef struct gn_norm_report {
    int64_t run;
    int streams;             /* normalised streams written */
    int64_t samples;         /* normalised samples written */
    int64_t flagged;         /* of those, with a GN_NORM_FLAGGED bit */
    int64_t skipped_grazing; /* raw samples with |cos θo| < 1e-9 (no BSDF defined) */
    int references;          /* beam scans found */
    int darks;               /* dark steps found (all gain ranges) */
    int dark_gains;          /* gain ranges with a dark */
    int monitor;             /* 1: P followed the monitor between references */
    int shot_known;          /* 0: run.meta has no "instrument"."shot" (shot noise taken 0) */
    double shot;
    int replaced;                /* earlier normalised streams removed */
    double p_min_rel, p_max_rel; /* min and max of P over the samples, relative to its mean */
    double seconds;              /* wall time */
} gn_norm_report;

/* Normalise run `run` of an open read-write store in one transaction: its earlier
 * normalised streams (source 'normalise') are replaced, one BSDF stream is written per raw
 * primary stream, run.meta gets "normalise": {...}. Raw streams are never changed. A run
 * without darks, references, or a dark at a gain some sample needs is refused with a
 * message naming the run and what is missing; nothing is written then. */
int gn_normalise(gn_store *s, int64_t run, gn_norm_report *rep, gn_err *e);

/* The same on a database path (opened read-write, index built). */
int gn_normalise_path(const char *db, int64_t run, gn_norm_report *rep, gn_err *e);

/* Load the calibration of a run (dark, reference and monitor streams, run.meta). */
int gn_norm_cal_load(gn_store *s, int64_t run, gn_norm_cal **out, gn_err *e);
void gn_norm_cal_free(gn_norm_cal *c);

/* Figures of a loaded calibration, for reports. */
void gn_norm_cal_describe(const gn_norm_cal *c, gn_norm_report *rep);

/* Normalise n raw samples in place (v[0] → BSDF, sigma set, flags kept); samples with
 * |cos θo| < 1e-9 get v[0] = NAN. Samples whose gain has no dark get v[0] = NAN and are
 * counted in *missing (the gain of the first one in *missing_gain). P of each sample is
 * written to p_out when it is not NULL. Returns 0, or an error when a monitor value is
 * needed and none exists. Pure computation on the loaded tables: the throughput core. */
int gn_norm_cal_apply(const gn_norm_cal *c, gn_sample *x, size_t n, double *p_out, int64_t *missing,
                      int *missing_gain, gn_err *e);

#endif
