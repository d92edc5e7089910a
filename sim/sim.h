/* sim.h — the simulated instrument (DESIGN.md §4): a world model on the injectable clock
 * and device drivers for it that implement the same API as the real ones (drivers.h).
 *
 * Devices compute their state from clock time (no threads): an axis knows its trapezoidal
 * move, so its position at any time is exact; sleeping on a virtual clock simply jumps.
 * The world holds what the devices share: the clock, a seeded random generator (same
 * seed → same bytes), the four axes by role so the detector can see the geometry, the
 * lamp (warm-up, drift, noise, failure) that both detector and monitor see, the sample's
 * BSDF, the reachability model and the injected faults. */
#ifndef GN_SIM_H
#define GN_SIM_H

#include "base.h"
#include "drivers.h"

#include <stdint.h>

/* ---- configuration ----------------------------------------------------------------- */

typedef struct gn_sim_axis_cfg {
    double vmax;          /* deg/s */
    double amax;          /* deg/s² */
    double settle;        /* s after each point-to-point move */
    double soft_lo, soft_hi; /* moves beyond are refused */
    double hard_lo, hard_hi; /* limit switches: motion stops here with LIMIT_* flag */
    double home_time;     /* s a homing run takes */
    double start_pos;     /* position at power-up (not homed) */
    double home_pos;      /* where a homing run leaves the axis (reference position) */
} gn_sim_axis_cfg;

typedef struct gn_sim_lamp_cfg {
    double warmup_tau;    /* s: output = 1 − exp(−t/tau) after switch-on */
    double warm_band;     /* relative: WARM once |output − setpoint| < band */
    double drift_per_h;   /* relative linear drift per hour of on-time */
    double noise;         /* relative rms noise per reading */
    double standby;       /* relative output in standby */
    double beam_sigma;    /* deg: rms angular spread of the beam (a Gaussian profile) */
} gn_sim_lamp_cfg;

#define GN_SIM_MAX_GAINS 8

typedef struct gn_sim_detector_cfg {
    int ngains;
    double full_scale[GN_SIM_MAX_GAINS]; /* µA at the top of each range, descending */
    double noise_floor[GN_SIM_MAX_GAINS];/* µA rms additive noise per range */
    double dark_offset;   /* µA added to every reading (dark current) */
    double shot;          /* shot-noise coefficient: rms = sqrt(shot · signal) µA */
    double scale;         /* µA per (sr⁻¹ · cos θo) at nominal lamp power: P·R·Ω_det, the
                             beam's power P times the responsivity R times the aperture */
    double rate_hz;       /* default streaming rate */
    double aperture_sr;   /* Ω_det: the detector aperture's solid angle, sr */
} gn_sim_detector_cfg;

/* Reachability (also used by the scan planner, so plans skip what cannot be measured). */
typedef struct gn_sim_zone {
    /* A forbidden box in head coordinates (det1 azimuth, det2 elevation), degrees. */
    double az_lo, az_hi, el_lo, el_hi;
    char name[32];
} gn_sim_zone;

#define GN_SIM_MAX_ZONES 8

typedef struct gn_sim_reach_cfg {
    double shadow_cone;   /* deg: head within this of the lamp shades the beam */
    double max_theta_o;   /* deg from the normal (either side) beyond which data is invalid */
    double column_cone;   /* deg around straight down: the sample-support column */
    int nzones;
    gn_sim_zone zones[GN_SIM_MAX_ZONES]; /* collisions: arm vs source optics and others */
} gn_sim_reach_cfg;

typedef enum {
    GN_FAULT_NONE = 0,
    GN_FAULT_STALL,      /* axis: a move stops short with FAULT */
    GN_FAULT_TIMEOUT,    /* any device: the operation times out (GN_EIO) */
    GN_FAULT_LAMP,       /* source: lamp fails (output 0, FAULT) */
    GN_FAULT_SATURATE,   /* detector: signal jumps beyond full scale */
    GN_FAULT_GARBAGE,    /* detector/monitor: a garbled reply (GN_EFORMAT) */
    GN_FAULT_GONE,       /* any device: unplugged, every later op fails (GN_EIO) */
    GN_FAULT_WEDGE,      /* axis: a move never reports done (moving until stopped) */
} gn_fault_kind;

#define GN_SIM_MAX_FAULTS 16

typedef struct gn_sim_fault {
    gn_fault_kind kind;
    char device[48]; /* device name it hits */
    double at;       /* clock time from which it is armed */
    double prob;     /* per-operation probability once armed (1 = the first op) */
    int once;        /* 1: fires once then disarms */
} gn_sim_fault;

typedef struct gn_sim_config {
    uint64_t seed;
    gn_sim_axis_cfg axis[GN_NAXES];
    gn_sim_lamp_cfg lamp;
    gn_sim_detector_cfg det;
    gn_sim_reach_cfg reach;
    double shutter_time; /* s to open or close */
    int nfaults;
    gn_sim_fault faults[GN_SIM_MAX_FAULTS];
} gn_sim_config;

/* The built-in default instrument (pgII-like figures, notes/pgii.md). */
void gn_sim_config_default(gn_sim_config *c);

/* Read an ini file over the defaults. Sections [sim], [axis.NAME], [lamp], [detector],
 * [reach], [zone.NAME], [fault.N], [sample]. Unknown sections or keys and bad values are
 * errors naming path:line. Keys of [sample] are handed to sample_kv (may be NULL → error). */
int gn_sim_config_load(gn_sim_config *c, const char *path,
                       int (*sample_kv)(void *ctx, const char *key, const char *value,
                                        gn_err *e),
                       void *ctx, gn_err *e);

/* Consistency of a config (limits ordered, gains descending, faults well formed); the
 * error names the section and key. gn_sim_world_new and gn_sim_config_load call it. */
int gn_sim_config_check(const gn_sim_config *c, gn_err *e);

/* ---- the world ----------------------------------------------------------------------- */

typedef struct gn_sim_world gn_sim_world;

/* The sample: BSDF (sr⁻¹) for sample-frame angles (degrees, pab-opto convention). */
typedef double (*gn_sim_bsdf_fn)(void *ctx, const gn_angles *a);

/* The same on sample-frame unit vectors (i towards the lamp, o towards the head, both
 * away from the surface); when set it is used instead of the angle form. */
typedef double (*gn_sim_bsdf_vec_fn)(void *ctx, const double i[3], const double o[3]);

int gn_sim_world_new(gn_sim_world **out, const gn_sim_config *cfg, gn_clock *clk, gn_err *e);
void gn_sim_world_free(gn_sim_world *w);
void gn_sim_world_set_sample(gn_sim_world *w, gn_sim_bsdf_fn fn, void *ctx);
void gn_sim_world_set_sample_vec(gn_sim_world *w, gn_sim_bsdf_vec_fn fn, void *ctx);
gn_clock *gn_sim_world_clock(gn_sim_world *w);
const gn_sim_config *gn_sim_world_config(const gn_sim_world *w);

/* The sim drivers: "sim-axis", "sim-source", "sim-shutter", "sim-detector", "sim-monitor".
 * Pass the world as env to gn_dev_open. An axis takes its role from option "role"
 * (one of gn_axis_names) or else from its device name. */
const gn_registry *gn_sim_registry(void);

/* True position of an axis at clock time t (for tests and the detector model). */
double gn_sim_axis_position(gn_sim_world *w, int role, double t);

/* ---- ground truth for tests (and the lead's checks); not part of the device API ---- */
/* Times t are exact from the latest command to the device concerned onwards. */

/* Signed axis velocity (deg/s) and all four positions at t. */
double gn_sim_axis_velocity(gn_sim_world *w, int role, double t);
void gn_sim_axes_at(gn_sim_world *w, double t, double ax[GN_NAXES]);
/* Lamp relative output at t without the per-reading noise (warm-up · drift; 0 when off
 * or failed). */
double gn_sim_lamp_output(gn_sim_world *w, double t);
/* Shutter transmission 0 (closed) … 1 (open) at t. */
double gn_sim_shutter_transmission(gn_sim_world *w, double t);
/* Noise-free signal per unit detector scale at t: lamp · shutter · BSDF · |cos θo|
 * (0 in the shadow cone or the column). A detector's mean reading is
 * scale · this + dark_offset. */
double gn_sim_signal_at(gn_sim_world *w, double t);
/* 1 if the instrument is safe now: no axis moving, shutter fully closed, lamp off,
 * failed or in standby; else 0 with the reason in why (may be NULL). */
int gn_sim_world_safe(gn_sim_world *w, char *why, size_t n);
/* The default sample: Lambertian reflector, BSDF = albedo/π on the lit side, 0 in
 * transmission. ctx points to the albedo (double), or NULL for 0.5. */
double gn_sim_bsdf_lambert(void *ctx, const gn_angles *a);

/* ---- reachability ---------------------------------------------------------------------- */

enum {
    GN_REACH_OK = 0,
    GN_REACH_SHADOW = 1,  /* head shades the incident beam */
    GN_REACH_GRAZING = 2, /* θo beyond max_theta_o */
    GN_REACH_COLUMN = 3,  /* inside the support column's cone */
    GN_REACH_ZONE = 4,    /* inside a collision zone */
};

/* Planning clearance (degrees) kept from the column and every zone by gn_sim_reach and
 * gn_sim_box_free; gn_sim_path_check (the simulator's own collision test) is exact. */
#define GN_SIM_PLAN_MARGIN 0.5

/* Classify axis positions (obstacles grown by GN_SIM_PLAN_MARGIN). */
int gn_sim_reach(const gn_sim_reach_cfg *r, const double ax[GN_NAXES]);

/* Check the straight-line joint path from a to b (sampled finely enough that no zone or
 * cone is jumped): GN_REACH_OK, or the first COLUMN/ZONE hit with *where = the fraction
 * of the path at which it happens. Shadow and grazing do not block motion. */
int gn_sim_path_check(const gn_sim_reach_cfg *r, const double a[GN_NAXES],
                      const double b[GN_NAXES], double *where);

const char *gn_sim_reach_name(int code);

/* Routes (sim/route.c). A move a → b is safe under any timing of the axes when the box
 * it spans in (det_axis1, det_axis2) holds no obstacle: gn_sim_box_free. gn_sim_route
 * gives the straight move (*nvia = 0) or a detour with 1 or 2 corners (via points);
 * -1 when none is free. gn_sim_route_time is what the route takes; gn_sim_goto drives it
 * on an instrument. */
int gn_sim_box_free(const gn_sim_reach_cfg *r, const double a[GN_NAXES],
                    const double b[GN_NAXES]);
int gn_sim_route(const gn_sim_reach_cfg *r, const double a[GN_NAXES], const double b[GN_NAXES],
                 double via[2][GN_NAXES], int *nvia);
double gn_sim_route_time(const gn_sim_config *c, const double a[GN_NAXES],
                         const double b[GN_NAXES], int *blocked);
int gn_sim_goto(gn_instr *in, const gn_sim_reach_cfg *r, const double target[GN_NAXES],
                gn_err *e);

/* ---- a whole simulated rig (sim/rig.c) -------------------------------------------------- */

/* The world plus an instrument whose eight devices are the sim drivers, named as
 * gn_instr_open expects. The sample must outlive the rig. */
typedef struct gn_sim_sample gn_sim_sample;
typedef struct gn_sim_rig {
    gn_sim_world *world;
    gn_instr instr;
} gn_sim_rig;

int gn_sim_rig_open(gn_sim_rig *rig, const gn_sim_config *cfg, gn_sim_sample *sample,
                    gn_clock *clk, gn_err *e);
void gn_sim_rig_close(gn_sim_rig *rig);

/* ---- the simulated sample (sim/sample.c) ------------------------------------------------- */

/* A sample whose BSDF is a bsdf/ model, with the paper's parameter set (bsdf.h). */

/* The default sample: the walter-iso parameters of ../shared/data/mountain (Lambert kd
 * 0.02, GGX reflection ksr 0.9 f0r 0.04 α 0.08, refraction kst 0.85 f0t 0.04 α 0.15,
 * η 1.5). */
gn_sim_sample *gn_sim_sample_new(void);
void gn_sim_sample_free(gn_sim_sample *s);

/* Set one [sample] key: model (walter, walter-cal, thin, aniso), kd, ksr, f0r, alpha_r,
 * alpha_rx, alpha_ry, kst, f0t, alpha_t, eta (= eta_o with eta_i 1), eta_i, eta_o, kdt; or
 * xml = PATH: the sample is that LBNL/RADIANCE XML BSDF (tensor tree or Klems, its frame
 * RADIANCE's: pab-opto φ + 90°; components the file lacks read 0), the model keys unused.
 * Matches gn_sim_config_load's sample_kv callback (ctx = the gn_sim_sample). */
int gn_sim_sample_kv(void *ctx, const char *key, const char *value, gn_err *e);

/* Validate the parameters and make the model ready (or load the XML file: its errors name
 * the file and line); call after the last kv. */
int gn_sim_sample_ready(gn_sim_sample *s, gn_err *e);

/* The gn_sim_bsdf_fn / gn_sim_bsdf_vec_fn of a ready sample (ctx = the gn_sim_sample). */
double gn_sim_sample_bsdf(void *ctx, const gn_angles *a);
double gn_sim_sample_bsdf_vec(void *ctx, const double i[3], const double o[3]);

/* 1 if the model scatters into the transmission hemisphere at all. */
int gn_sim_sample_transmits(const gn_sim_sample *s);

/* Model name and parameters as a one-line text for headers ("walter kd=0.02 ..."). */
void gn_sim_sample_describe(const gn_sim_sample *s, char *buf, size_t n);

/* ---- scan patterns (sim/scan.c) ---------------------------------------------------------- */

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
 * the head axes' velocity limits (sim->axis[].vmax) would otherwise be exceeded. */
int gn_scan_build(gn_scan *s, const gn_scan_cfg *c, const gn_sim_config *sim, double theta_i,
                  double phi_i, int hemisphere, gn_err *e);

void gn_scan_free(gn_scan *s);

/* The incident-independent part of a scan pattern (scan_pattern.c): the tracks' θo and
 * the sines and cosines of their φo, the peak patch's rows and tangents. Compute it once
 * for many scans of the same configuration and sim->reach.max_theta_o, and build each
 * scan from it: gn_scan_build_from gives exactly gn_scan_build's scan. */
typedef struct gn_scan_pattern gn_scan_pattern;
int gn_scan_pattern_new(gn_scan_pattern **p, const gn_scan_cfg *c, const gn_sim_config *sim,
                        gn_err *e);
void gn_scan_pattern_free(gn_scan_pattern *p);
int gn_scan_build_from(gn_scan *s, const gn_scan_pattern *p, const gn_scan_cfg *c,
                       const gn_sim_config *sim, double theta_i, double phi_i, int hemisphere,
                       gn_err *e);

/* Candidate directions of one scan of this configuration (an upper bound of its
 * waypoints: every track point and every patch point, reachable or not), counted without
 * allocating; NAN for an invalid configuration. For refusing oversized plans early. */
double gn_scan_points(const gn_scan_cfg *c, const gn_sim_config *sim);

/* Time (s) a point-to-point move a → b takes: per axis a trapezoidal (or triangular)
 * velocity profile at vmax/amax plus settle, the slowest axis decides. */
double gn_scan_move_time(const gn_sim_axis_cfg ax[GN_NAXES], const double a[GN_NAXES],
                         const double b[GN_NAXES]);

/* Duration of the scan from start in its current track order: moves + tracks. */
double gn_scan_duration(const gn_scan *s, const gn_sim_axis_cfg ax[GN_NAXES],
                        const double start[GN_NAXES]);

/* Reorder (and reverse) tracks to shorten the total time from start: greedy nearest
 * track end on the move-time metric, then 2-opt passes on the track sequence.
 * Deterministic. */
int gn_scan_order(gn_scan *s, const gn_sim_axis_cfg ax[GN_NAXES], const double start[GN_NAXES],
                  gn_err *e);

/* ---- measuring (sim/measure.c) ---------------------------------------------------------- */

/* Configure the detector, lamp on at full power, home all axes, wait until the lamp is
 * warm (error after 2 h or on lamp failure), then gn_sim_dark. */
int gn_sim_prepare(gn_instr *in, const gn_detector_cfg *dc, long dark_reads, double *dark,
                   gn_err *e);
/* Shutter closed, mean of `reads` stop-and-go readings into *dark, shutter open. */
int gn_sim_dark(gn_instr *in, long reads, double *dark, gn_err *e);
/* The beam path before a track: the lamp not failed (GN_EIO naming the source), the
 * shutter open — opened when reopen, else GN_EIO naming the shutter. */
int gn_sim_beam_ok(gn_instr *in, int reopen, gn_err *e);
/* Every track of s in order: collision-free route to its start, then on the fly. */
int gn_sim_run_scan(gn_instr *in, const gn_sim_reach_cfg *r, const gn_scan *s, gn_reading_fn fn,
                    void *ctx, gn_err *e);


/* ---- wire-level simulators (sim/wire*.c) -------------------------------------------- */

/* The hub behind every wire-level simulator: one world with the eight sim devices
 * (a gn_sim_rig), and the lock that serialises the server threads' access to it. A
 * wire server speaks a real protocol (Modbus TCP/RTU, a line protocol, the USB head's
 * bulk frames) on one side and calls the sim device of its name on the other, holding
 * the lock for each call: the world model drives what the wire says. Use a wall clock
 * (optionally scaled, gn_clock_wall_scaled_new) so the client's timeouts mean
 * something. */
typedef struct gn_wire gn_wire;

int gn_wire_new(gn_wire **w, const gn_sim_config *cfg, gn_sim_sample *sample, gn_clock *clk,
                gn_err *e);
void gn_wire_free(gn_wire *w);
gn_sim_world *gn_wire_world(gn_wire *w);
gn_clock *gn_wire_clock(gn_wire *w);
/* The sim device named name (gn_axis_names, "source", ...), or NULL. Call it only
 * between gn_wire_lock and gn_wire_unlock. */
gn_dev *gn_wire_device(gn_wire *w, const char *name);
void gn_wire_lock(gn_wire *w);
void gn_wire_unlock(gn_wire *w);

/* Faults a wire server can be told to inject on its next `count` exchanges (tests, and
 * [wirefault.N] sections of `gonio sim --serve --config`). Each server documents the
 * ones its protocol has; others are refused with GN_EINVAL. */
typedef enum {
    GN_WF_SILENCE = 1, /* read the request, answer nothing (client timeout) */
    GN_WF_GARBAGE,     /* answer bytes that are not the protocol */
    GN_WF_PARTIAL,     /* answer half a reply, then nothing */
    GN_WF_EXCEPTION,   /* Modbus exception reply (slave device failure) */
    GN_WF_CRC,         /* Modbus RTU reply with a wrong CRC */
    GN_WF_DROP,        /* close the connection (TCP) instead of answering */
    GN_WF_UNPLUG,      /* USB: the device is gone until gn_wire_*_replug */
} gn_wire_fault;

/* ---- line-protocol instruments (sim/wire_line*.c) ------------------------------------- */

typedef struct gn_wire_line gn_wire_line;
/* A line-protocol instrument (protocol "scpi-lamp", "shutter" or "sr830") in front of the
 * hub's sim device `device`, listening on host:port (0: ephemeral), one client at a time,
 * going back to accept after a disconnect. Own thread. Command sets and faults:
 * drivers/serial/README.md. */
int gn_wire_line_tcp(gn_wire_line **s, gn_wire *w, const char *device, const char *protocol,
                     const char *host, int port, gn_err *e);
/* The same over a pty pair: the slave path is published as a symlink at link. */
int gn_wire_line_pty(gn_wire_line **s, gn_wire *w, const char *device, const char *protocol,
                     const char *link, gn_err *e);
int gn_wire_line_port(const gn_wire_line *s);
const char *gn_wire_line_path(const gn_wire_line *s);
/* SILENCE, GARBAGE, PARTIAL, DROP on the next count replies (commands that answer;
 * settings without a reply are executed and not counted). DROP only over TCP. */
int gn_wire_line_inject(gn_wire_line *s, gn_wire_fault f, int count, gn_err *e);
/* Command lines received so far. */
unsigned long gn_wire_line_requests(const gn_wire_line *s);
void gn_wire_line_stop(gn_wire_line *s);

#endif
