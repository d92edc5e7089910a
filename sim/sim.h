/* sim.h — the simulated instrument (DESIGN.md §4): a world model on the injectable clock
 * and device drivers for it that implement the same API as the real ones (drivers.h).
 *
 * Devices compute their state from clock time (no threads): an axis knows its trapezoidal
 * move, so its position at any time is exact; sleeping on a virtual clock simply jumps.
 * The world holds what the devices share: the clock, a seeded random generator (same
 * seed → same bytes), the four axes by role so the detector can see the geometry, the
 * lamp (warm-up, drift, noise, failure) that both detector and monitor see, the sample's
 * BSDF and the injected faults. The instrument model itself (kinematics, limits,
 * reachability, routes, scan patterns) is instrument/'s: the simulator obeys it, it does
 * not own it. */
#ifndef GN_SIM_H
#define GN_SIM_H

#include "base.h"
#include "drivers.h"
#include "instrument.h"

#include <stdint.h>

/* ---- configuration ----------------------------------------------------------------- */

/* What the simulator adds to the instrument model (instrument.h): the noise and the
 * signal scale of its lamp and detector. */
typedef struct gn_sim_lamp_cfg {
    double drift_per_h;   /* relative linear drift per hour of on-time */
    double noise;         /* relative rms noise per reading */
} gn_sim_lamp_cfg;

typedef struct gn_sim_detector_cfg {
    double noise_floor[GN_MAX_GAINS];/* µA rms additive noise per range */
    double dark_offset;   /* µA added to every reading (dark current) */
    double shot;          /* shot-noise coefficient: rms = sqrt(shot · signal) µA */
    double scale;         /* µA per (sr⁻¹ · cos θo) at nominal lamp power: P·R·Ω_det, the
                             beam's power P times the responsivity R times the aperture */
} gn_sim_detector_cfg;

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
    gn_instr_model model; /* the instrument being simulated (kinematics, zones, ranges) */
    gn_sim_lamp_cfg lamp;
    gn_sim_detector_cfg det;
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

/* ---- the USB head's tunnel simulator (sim/wire_usb.c) ------------------------------- */

typedef struct gn_wire_usb gn_wire_usb;
/* The USB head's frames over TCP (host:port, 0 = ephemeral), answered from the hub's sim
 * detector `device` under the hub lock. Own thread, one client at a time. */
int gn_wire_usb_tcp(gn_wire_usb **s, gn_wire *w, const char *device, const char *host,
                    int port, gn_err *e);
int gn_wire_usb_port(const gn_wire_usb *s);
/* SILENCE, GARBAGE, PARTIAL, UNPLUG (drop the connection and refuse new ones until
 * gn_wire_usb_replug). */
int gn_wire_usb_inject(gn_wire_usb *s, gn_wire_fault f, int count, gn_err *e);
void gn_wire_usb_replug(gn_wire_usb *s);
unsigned long gn_wire_usb_requests(const gn_wire_usb *s);
void gn_wire_usb_stop(gn_wire_usb *s);
/* ---- Modbus axis servers (sim/wire_modbus.c) ------------------------------------------ */

typedef struct gn_wire_modbus gn_wire_modbus;
/* Modbus TCP server on host:port (port 0: an ephemeral port, read it back) for the sim
 * device `device` of the hub, unit id `unit`, default register map. Own thread. */
int gn_wire_modbus_tcp(gn_wire_modbus **s, gn_wire *w, const char *device, int unit,
                       const char *host, int port, gn_err *e);
/* Modbus RTU over a pty pair: the server owns the master; the slave's path is published
 * as a symlink at `link` (replaced if it exists) so a client config can name a stable path. */
int gn_wire_modbus_rtu(gn_wire_modbus **s, gn_wire *w, const char *device, int unit,
                       const char *link, gn_err *e);
int gn_wire_modbus_port(const gn_wire_modbus *s);        /* TCP port, 0 for RTU */
const char *gn_wire_modbus_path(const gn_wire_modbus *s); /* RTU slave path (the pty) */
/* Inject a fault on the next count requests: SILENCE, EXCEPTION, CRC (RTU), DROP (TCP),
 * GARBAGE (answer bytes that are not Modbus). */
int gn_wire_modbus_inject(gn_wire_modbus *s, gn_wire_fault f, int count, gn_err *e);
/* Requests served so far (tests, benchmarks). */
unsigned long gn_wire_modbus_requests(const gn_wire_modbus *s);
void gn_wire_modbus_stop(gn_wire_modbus *s);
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
