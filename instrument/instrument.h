/* instrument.h — what is true of the goniophotometer whatever drives it (DESIGN.md §1):
 * the instrument model (axis kinematics and limits, lamp warm-up, detector ranges,
 * reachability and collision zones), the axis ↔ sample-frame geometry, collision-free
 * routes, scan patterns, the move procedures, and gn_instr — home, moves, on-the-fly
 * tracks and the safe state over the device API (drivers.h). goniod's plan compiler and
 * sequencer, the simulator and `gonio sim` all use this one model; the simulator adds
 * only what it simulates (sim.h). */
#ifndef GN_INSTRUMENT_H
#define GN_INSTRUMENT_H

#include "base.h"
#include "drivers.h"

#include <stddef.h>
#include <stdint.h>

/* ---- the instrument --------------------------------------------------------------- */

/* Device names the instrument looks for in its config list. */
#define GN_INSTR_SOURCE "source"
#define GN_INSTR_SHUTTER "shutter"
#define GN_INSTR_DETECTOR "detector"
#define GN_INSTR_MONITOR "monitor" /* optional */

typedef struct gn_instr {
    gn_dev axis[4]; /* by GN_AX_* role */
    gn_dev source, shutter, detector, monitor;
    int has_monitor;
    gn_clock *clk;
    double poll;     /* s between status polls while waiting */
    double rate_hz;  /* detector streaming rate: tracks start on its 1/rate grid, so a
                        track's reading count depends only on its length (0: no grid) */
    double standby;  /* lamp power setpoint of the safe state */
    /* Clock s between the start of a track's commands and the track's start: real
     * controllers need the contour before it starts (the commands' latency). 0 (the
     * simulator): sleep to the next detector tick, then command it to start at once. */
    double track_lead;
    double last[4];  /* last commanded axis positions */
    double travel[4];/* accumulated |Δ| per axis, degrees */
    /* Every wait for the axes has a deadline on the clock (s from the command): a move or
     * a settle move_timeout, homing home_timeout; past it the axes are stopped and the
     * wait fails naming the axis still moving. */
    double move_timeout, home_timeout;
    /* Polled while waiting (NULL: never): non-zero stops the axes and the wait returns
     * GN_ECANCELED. */
    int (*cancel)(void *ctx);
    void *cancel_ctx;
} gn_instr;

/* Open every device of the instrument from cfgs (matched by name: the four axis names of
 * gn_axis_names, "source", "shutter", "detector", optionally "monitor"). A missing
 * device is an error naming it; on failure nothing stays open. */
int gn_instr_open(gn_instr *in, const gn_registry *r, const gn_dev_config *cfgs, size_t n,
                  gn_clock *clk, void *env, gn_err *e);
void gn_instr_close(gn_instr *in);

/* Home all four axes and wait until every one reports HOMED. */
int gn_instr_home(gn_instr *in, gn_err *e);

/* Point-to-point: start all four moves, wait (sleeping on the clock) until all are done.
 * A fault or limit flag during the wait stops every axis and is an error naming the axis. */
int gn_instr_move(gn_instr *in, const double target[4], gn_err *e);

/* Called with each batch of tagged readings of a track. Non-zero stops the track. */
typedef int (*gn_reading_fn)(void *ctx, const gn_reading *r, size_t n, gn_err *e);

/* On the fly: move to way[0], then run the head axes (det_axis1, det_axis2) through
 * way[0..n) as one contoured profile at dt seconds per waypoint (sample axes hold),
 * streaming the detector meanwhile. Readings are tagged with the commanded axis
 * positions interpolated at their time stamps and the latest monitor value, and passed
 * to fn in batches. Readings before the profile starts or after it ends are dropped. */
int gn_instr_track(gn_instr *in, const double (*way)[4], size_t n, double dt, gn_reading_fn fn,
                   void *ctx, gn_err *e);

/* Stop-and-go: one detector read at the current position, tagged. */
int gn_instr_read(gn_instr *in, gn_reading *r, gn_err *e);

/* Safe state: stop all axes, close the shutter, lamp to standby. Tries every step even
 * when one fails; returns the first failure. Idempotent. */
int gn_instr_safe(gn_instr *in, gn_err *e);

/* Stop all axes and wait (up to move_timeout, not cancellable) until none is moving, so
 * the next command starts from rest. The lamp and shutter are left as they are. */
int gn_instr_halt(gn_instr *in, gn_err *e);

/* ---- geometry: axis angles ↔ sample-frame directions ----------------------------- */

/* The four axes, in this order everywhere (gn_reading.ax, plans, configs). */
enum { GN_AX_SAMPLE_THETA = 0, GN_AX_SAMPLE_PHI, GN_AX_DET1, GN_AX_DET2, GN_NAXES };
extern const char *const gn_axis_names[GN_NAXES];

/* Lab frame: the lamp sits at +x (the beam travels along −x onto the sample at the
 * origin), +z is up. sample_theta rotates the sample about z (θi = sample_theta; the
 * front normal is (cos θs, sin θs, 0)); sample_phi rotates it about its own normal (φi =
 * sample_phi); det1 is the head's azimuth about z, det2 its elevation above the
 * horizontal plane: head direction (cos e cos a, cos e sin a, sin e), a in [0, 360)
 * with the wrap at the lamp (a = 0), where the head never goes.
 * Sample frame and angles follow pab-opto (DESIGN.md §3), degrees. */
typedef struct gn_angles {
    double theta_i, phi_i, theta_o, phi_o;
} gn_angles;

/* Axis positions → the sample-frame incident and outgoing directions. */
void gn_geom_to_sample(const double ax[GN_NAXES], gn_angles *out);

/* The same as sample-frame unit vectors (pab-opto frame, both pointing away from the
 * surface): cheaper when the angles themselves are not needed. */
void gn_geom_vectors(const double ax[GN_NAXES], double i[3], double o[3]);

/* Sample-frame directions → axis positions. The head's azimuth is undefined straight
 * up or down (|elevation| = 90°): det1 then keeps prev_det1. Returns 0. */
int gn_geom_to_axes(const gn_angles *a, double prev_det1, double ax[GN_NAXES]);

/* gn_geom_to_axes in two halves for many outgoing directions of one incident direction
 * (the scan builder): the sample frame once, then per direction the sines and cosines of
 * θo and φo (st = sin θo, ct = cos θo, sp = sin φo, cp = cos φo, from sin()/cos() of the
 * angle in radians). Bit for bit the axes gn_geom_to_axes gives; d gets the head's lab
 * direction (a unit vector, lamp at +x) the axes were computed from. */
typedef struct gn_geom_frame {
    double theta_i, phi_i;
    double x[3], y[3], z[3]; /* sample frame in lab coordinates */
} gn_geom_frame;
void gn_geom_frame_init(gn_geom_frame *f, double theta_i, double phi_i);
void gn_geom_frame_to_axes(const gn_geom_frame *f, double st, double ct, double sp, double cp,
                           double prev_det1, double ax[GN_NAXES], double d[3]);

/* Angle in degrees between the head direction and the incident beam direction
 * (the lamp), for the shadow-cone test. */
double gn_geom_beam_angle(const double ax[GN_NAXES]);


/* ---- the instrument model --------------------------------------------------------- */

/* One axis: kinematics, limits and homing, as the controller is set up. */
typedef struct gn_axis_model {
    double vmax;          /* deg/s */
    double amax;          /* deg/s² */
    double settle;        /* s after each point-to-point move */
    double soft_lo, soft_hi; /* moves beyond are refused */
    double hard_lo, hard_hi; /* limit switches: motion stops here with LIMIT_* flag */
    double home_time;     /* s a homing run takes */
    double start_pos;     /* position at power-up (not homed) */
    double home_pos;      /* where a homing run leaves the axis (reference position) */
} gn_axis_model;

/* Reachability (also used by the scan planner, so plans skip what cannot be measured). */
typedef struct gn_zone {
    /* A forbidden box in head coordinates (det1 azimuth, det2 elevation), degrees. */
    double az_lo, az_hi, el_lo, el_hi;
    char name[32];
} gn_zone;

#define GN_MAX_ZONES 8

typedef struct gn_reach_cfg {
    double shadow_cone;   /* deg: head within this of the lamp shades the beam */
    double max_theta_o;   /* deg from the normal (either side) beyond which data is invalid */
    double column_cone;   /* deg around straight down: the sample-support column */
    int nzones;
    gn_zone zones[GN_MAX_ZONES]; /* collisions: arm vs source optics and others */
} gn_reach_cfg;

#define GN_MAX_GAINS 8

/* The lamp as the planner and the safe state need it. */
typedef struct gn_lamp_model {
    double warmup_tau; /* s: output = 1 − exp(−t/tau) after switch-on */
    double warm_band;  /* relative: WARM once |output − setpoint| < band */
    double standby;    /* relative output in standby (the safe state's setpoint) */
    double beam_sigma; /* deg: rms angular spread of the beam (a Gaussian profile) */
} gn_lamp_model;

/* The detector's gain ranges and aperture (measurement facts recorded with a run). */
typedef struct gn_detector_model {
    int ngains;
    double full_scale[GN_MAX_GAINS]; /* µA at the top of each range, descending */
    double rate_hz;                  /* default streaming rate */
    double aperture_sr;              /* Ω_det: the aperture's solid angle, sr */
} gn_detector_model;

typedef struct gn_instr_model {
    gn_axis_model axis[GN_NAXES]; /* by GN_AX_* role */
    gn_lamp_model lamp;
    gn_detector_model det;
    gn_reach_cfg reach;
    double shutter_time; /* s to open or close */
} gn_instr_model;

/* The built-in pgII-like instrument (notes/pgii.md). */
void gn_instr_model_default(gn_instr_model *m);

/* The model is read from the instrument ini ([axis.NAME], [lamp], [detector], [reach],
 * [zone.NAME], shutter_time in [sim]) by gn_sim_config_load, which reads the simulator's
 * own keys of the same file in the same pass (sim.h). */

/* Consistency (limits ordered, gains descending, zones well formed); the error names
 * the section and key. */
int gn_instr_model_check(const gn_instr_model *m, gn_err *e);

/* The eight devices of the instrument, in one table (config, rig, wire server all use
 * it): name, class and the sim driver that stands in for it. */
typedef struct gn_instr_device {
    const char *name;
    gn_dev_class cls;
    const char *sim_driver;
    int optional;
} gn_instr_device;
#define GN_INSTR_NDEVICES 8
extern const gn_instr_device gn_instr_devices[GN_INSTR_NDEVICES];
/* The entry of that name, or NULL. */
const gn_instr_device *gn_instr_device_find(const char *name);

/* ---- reachability ---------------------------------------------------------------------- */

enum {
    GN_REACH_OK = 0,
    GN_REACH_SHADOW = 1,  /* head shades the incident beam */
    GN_REACH_GRAZING = 2, /* θo beyond max_theta_o */
    GN_REACH_COLUMN = 3,  /* inside the support column's cone */
    GN_REACH_ZONE = 4,    /* inside a collision zone */
};

/* Planning clearance (degrees) kept from the column and every zone by gn_reach and
 * gn_box_free; gn_path_check (the simulator's collision test) is exact. */
#define GN_PLAN_MARGIN 0.5

/* Classify axis positions (obstacles grown by GN_PLAN_MARGIN). */
int gn_reach(const gn_reach_cfg *r, const double ax[GN_NAXES]);

/* Check the straight-line joint path from a to b (sampled finely enough that no zone or
 * cone is jumped): GN_REACH_OK, or the first COLUMN/ZONE hit with *where = the fraction
 * of the path at which it happens. Shadow and grazing do not block motion. */
int gn_path_check(const gn_reach_cfg *r, const double a[GN_NAXES],
                      const double b[GN_NAXES], double *where);

const char *gn_reach_name(int code);

/* Routes (instrument/route.c). A move a → b is safe under any timing of the axes when the box
 * it spans in (det_axis1, det_axis2) holds no obstacle: gn_box_free. gn_route
 * gives the straight move (*nvia = 0) or a detour with 1 or 2 corners (via points);
 * -1 when none is free. gn_route_time is what the route takes; gn_goto drives it
 * on an instrument. */
int gn_box_free(const gn_reach_cfg *r, const double a[GN_NAXES],
                    const double b[GN_NAXES]);
int gn_route(const gn_reach_cfg *r, const double a[GN_NAXES], const double b[GN_NAXES],
                 double via[2][GN_NAXES], int *nvia);
double gn_route_time(const gn_instr_model *m, const double a[GN_NAXES],
                         const double b[GN_NAXES], int *blocked);
int gn_goto(gn_instr *in, const gn_reach_cfg *r, const double target[GN_NAXES],
                gn_err *e);

/* ---- scan patterns (instrument/scan.c) ---------------------------------------------------------- */

/* The standard pgII scan of one incident direction and hemisphere: tracks of constant θo
 * every track_step (first at theta_first), waypoints every along_step of arc along each
 * track; with peak mode, a patch of rows peak_step apart, points peak_step apart, within
 * peak_radius of the specular (reflection) or undeviated (transmission) direction. */
typedef struct gn_scan_cfg {
    double track_step, theta_first, along_step;
    int peak;
    double peak_radius, peak_step;
    double rate_hz; /* detector rate: one waypoint per reading where the axes allow */
} gn_scan_cfg;

void gn_scan_cfg_default(gn_scan_cfg *c);

/* One on-the-fly track: waypoints way[first .. first+n) run at dt s per waypoint. */
typedef struct gn_scan_track {
    size_t first, n;
    double dt;
    int peak;
} gn_scan_track;

typedef struct gn_scan {
    double (*way)[4]; /* axis positions of every waypoint */
    size_t nway, cap_way;
    gn_scan_track *track;
    size_t ntrack, cap_track;
    size_t skipped[5]; /* unreachable waypoints left out, by GN_REACH_* code */
} gn_scan;

/* Build the scan of incident (theta_i, phi_i) for hemisphere 'r' or 't'. Waypoints that
 * are unreachable are skipped (never faked): a track is cut into runs at every gap and
 * wherever the head azimuth would wrap. Each track's dt is 1/rate_hz, or longer where
 * the head axes' velocity limits (m->axis[].vmax) would otherwise be exceeded. */
int gn_scan_build(gn_scan *s, const gn_scan_cfg *c, const gn_instr_model *m, double theta_i,
                  double phi_i, int hemisphere, gn_err *e);

void gn_scan_free(gn_scan *s);

/* The incident-independent part of a scan pattern (scan_pattern.c): the tracks' θo and
 * the sines and cosines of their φo, the peak patch's rows and tangents. Compute it once
 * for many scans of the same configuration and m->reach.max_theta_o, and build each
 * scan from it: gn_scan_build_from gives exactly gn_scan_build's scan. */
typedef struct gn_scan_pattern gn_scan_pattern;
int gn_scan_pattern_new(gn_scan_pattern **p, const gn_scan_cfg *c, const gn_instr_model *m,
                        gn_err *e);
void gn_scan_pattern_free(gn_scan_pattern *p);
int gn_scan_build_from(gn_scan *s, const gn_scan_pattern *p, const gn_scan_cfg *c,
                       const gn_instr_model *m, double theta_i, double phi_i, int hemisphere,
                       gn_err *e);

/* Candidate directions of one scan of this configuration (an upper bound of its
 * waypoints: every track point and every patch point, reachable or not), counted without
 * allocating; NAN for an invalid configuration. For refusing oversized plans early. */
double gn_scan_points(const gn_scan_cfg *c, const gn_instr_model *m);

/* Time (s) a point-to-point move a → b takes: per axis a trapezoidal (or triangular)
 * velocity profile at vmax/amax plus settle, the slowest axis decides. */
double gn_scan_move_time(const gn_axis_model ax[GN_NAXES], const double a[GN_NAXES],
                         const double b[GN_NAXES]);

/* Duration of the scan from start in its current track order: moves + tracks. */
double gn_scan_duration(const gn_scan *s, const gn_axis_model ax[GN_NAXES],
                        const double start[GN_NAXES]);

/* Reorder (and reverse) tracks to shorten the total time from start: greedy nearest
 * track end on the move-time metric, then 2-opt passes on the track sequence.
 * Deterministic. */
int gn_scan_order(gn_scan *s, const gn_axis_model ax[GN_NAXES], const double start[GN_NAXES],
                  gn_err *e);

/* ---- measuring (instrument/measure.c) ---------------------------------------------------------- */

/* Configure the detector, lamp on at full power, home all axes, wait until the lamp is
 * warm (error after 2 h or on lamp failure), then gn_instr_dark. */
int gn_instr_prepare(gn_instr *in, const gn_detector_cfg *dc, long dark_reads, double *dark,
                   gn_err *e);
/* Shutter closed, mean of `reads` stop-and-go readings into *dark, shutter open. */
int gn_instr_dark(gn_instr *in, long reads, double *dark, gn_err *e);
/* The beam path before a track: the lamp not failed (GN_EIO naming the source), the
 * shutter open — opened when reopen, else GN_EIO naming the shutter. */
int gn_instr_beam_ok(gn_instr *in, int reopen, gn_err *e);
/* Every track of s in order: collision-free route to its start, then on the fly. */
int gn_instr_run_scan(gn_instr *in, const gn_reach_cfg *r, const gn_scan *s, gn_reading_fn fn,
                    void *ctx, gn_err *e);

#endif
