/* sim_int.h — private to sim/ (not part of the API): the world's layout and the helpers
 * the sim files share — random numbers, axis trajectories, the lamp and shutter state,
 * fault bookkeeping and the detector signal model. Names are gn_simi_* so they never
 * clash with the public gn_sim_* API. */
#ifndef GN_SIM_INT_H
#define GN_SIM_INT_H

#include "sim.h"

#include <stddef.h>
#include <stdint.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

#define GN_SIMI_NAME 48    /* device name buffer, as gn_dev.name */
#define GN_SIMI_MAX_DETS 4 /* detector heads streaming in one world */

/* ---- random numbers (rng.c): xoshiro256** seeded by splitmix64 ----------------------- */

typedef struct gn_simi_rng {
    uint64_t s[4];
} gn_simi_rng;

void gn_simi_rng_seed(gn_simi_rng *r, uint64_t seed);
uint64_t gn_simi_rng_next(gn_simi_rng *r);
/* Uniform in [0, 1) with 53 random bits. */
double gn_simi_rng_uniform(gn_simi_rng *r);
/* Standard normal (Box–Muller, one value per call, no cached state). */
double gn_simi_rng_gauss(gn_simi_rng *r);

/* ---- trajectories (traj.c): piecewise quadratic position in time --------------------- */

/* Position p + v·τ + a·τ²/2 for τ = t − t0 until the next segment starts. */
typedef struct gn_simi_seg {
    double t, p, v, a;
} gn_simi_seg;

/* Before the first segment the position is the first segment's p; from t_end on the
 * axis rests at p_end. n == 0 is a rest at p_end. */
typedef struct gn_simi_traj {
    gn_simi_seg *s;
    size_t n, cap;
    double t_start, t_end, p_end;
} gn_simi_traj;

void gn_simi_traj_free(gn_simi_traj *tr);
void gn_simi_traj_rest(gn_simi_traj *tr, double t, double p);
/* Point-to-point move from rest at (t0, p0) to p1: trapezoidal velocity profile with
 * cruise at vmax, or triangular when the distance is too short to reach vmax. */
int gn_simi_traj_trapezoid(gn_simi_traj *tr, double t0, double p0, double p1, double vmax,
                           double amax);
/* Deceleration at amax from (t0, p0, v0) to rest. */
int gn_simi_traj_decel(gn_simi_traj *tr, double t0, double p0, double v0, double amax);
/* Linear through pos[k] at t0 + k·dt; a rest at pos[0] from `from` until t0. */
int gn_simi_traj_pvt(gn_simi_traj *tr, double from, double t0, double dt, const double *pos,
                     size_t n);
double gn_simi_traj_pos(const gn_simi_traj *tr, double t);
double gn_simi_traj_vel(const gn_simi_traj *tr, double t);
/* First time ≥ t_from at which the path leaves [lo, hi] (moving outward); returns 1 and
 * the time and the limit it crosses, or 0 if it stays inside. */
int gn_simi_traj_cross(const gn_simi_traj *tr, double t_from, double lo, double hi, double *t_hit,
                       double *p_hit);
/* End the path early at t (rest from then on at its position there). */
void gn_simi_traj_cut(gn_simi_traj *tr, double t, double p);

/* ---- world state ------------------------------------------------------------------- */

/* One physical axis. It belongs to the world (so it keeps its position when its driver is
 * closed and reopened); a driver instance claims it by role. */
typedef struct gn_simi_axis {
    gn_axis_model cfg; /* world config with the device's option overrides */
    double vmax, amax;   /* limits for the next moves (set_limits), ≤ cfg */
    gn_simi_traj tr;     /* the current motion */
    double t_done;       /* motion end plus settle (plus home dwell) */
    int homing;          /* the current motion is a homing run: HOMED at t_done */
    int stall_pending;   /* the current motion stalls at tr.t_end: FAULT then */
    int homed, fault;
    int opened_once;
    /* A head-axis contour (move_profile) waits for its partner head axis: the pair is
     * collision-checked together when the partner's profile with the same t0, dt and n
     * arrives (gn_instr_track always sends both). */
    int c_pending;
    double c_t0, c_dt;
    size_t c_n;
    char dev[GN_SIMI_NAME]; /* device holding it, "" if none */
} gn_simi_axis;

typedef struct gn_simi_lamp {
    gn_sim_lamp_cfg cfg; /* noise and drift */
    gn_lamp_model m;     /* warm-up, band, standby, beam */
    int on;
    double sp;           /* relative power setpoint */
    double t_on;         /* switch-on time (drift and on_for count from here) */
    double t_ref, l_ref; /* warm-up: level l_ref at t_ref, relaxing to sp with tau */
    double t_fail;       /* the bulb is dead from this time on (INFINITY: never) */
    char dev[GN_SIMI_NAME];
} gn_simi_lamp;

typedef struct gn_simi_shutter {
    double time;     /* s for a full stroke */
    int target;      /* 1 opening/open, 0 closing/closed */
    double t_change; /* last command */
    double tr0;      /* transmission at t_change */
    char dev[GN_SIMI_NAME];
} gn_simi_shutter;

/* A streaming detector registers here so world state changes first let it compute the
 * readings it owes with the state they were taken in. */
typedef struct gn_simi_det_hook {
    void *det;
    void (*catch_up)(void *det);
} gn_simi_det_hook;

struct gn_sim_world {
    gn_sim_config cfg;
    gn_clock *clk;
    gn_simi_rng rng;
    gn_simi_axis ax[GN_NAXES];
    gn_simi_lamp lamp;
    gn_simi_shutter sh;
    gn_sim_bsdf_fn bsdf;
    void *bsdf_ctx;
    gn_sim_bsdf_vec_fn bsdf_vec; /* preferred when set */
    gn_simi_det_hook dets[GN_SIMI_MAX_DETS];
    int fault_spent[GN_SIM_MAX_FAULTS];
    char gone[GN_SIM_MAX_FAULTS][GN_SIMI_NAME]; /* devices unplugged by a fault */
    int ngone;
};

/* Before any change of world state (a command to an axis, lamp, shutter or sample):
 * streaming detectors take the readings due up to now with the old state. */
void gn_simi_world_changing(gn_sim_world *w);
int gn_simi_world_add_det(gn_sim_world *w, void *det, void (*catch_up)(void *), gn_err *e);
void gn_simi_world_del_det(gn_sim_world *w, void *det);

/* Claim a world resource for device `dev` (name buffer `slot`, "" when free). */
int gn_simi_claim(char slot[GN_SIMI_NAME], const char *what, const char *dev, gn_err *e);

/* ---- axes (motion.c, collide.c) ----------------------------------------------------- */

void gn_simi_axis_init(gn_simi_axis *a, const gn_axis_model *cfg, double now);
/* Apply events that happened by now (homing done, stall fault). */
void gn_simi_axis_sync(gn_simi_axis *a, double now);
/* Install a new motion for role (after hard-limit and collision checks); settle is added
 * to its end. Refuses with an error naming `what` when the path hits an obstacle. */
int gn_simi_axis_command(gn_sim_world *w, int role, gn_simi_traj *tr, double settle, int stall,
                         int check, const char *what, gn_err *e);
/* Decelerate role to a stop from now (always works). */
void gn_simi_axis_halt(gn_sim_world *w, int role);
/* The joint path of all four axes from now to the end of every motion, with role
 * following tr: 0, or GN_ERANGE naming the zone or column it enters. */
int gn_simi_collide_check(gn_sim_world *w, int role, const gn_simi_traj *tr, const char *what,
                          gn_err *e);

/* ---- lamp (lamp.c) and shutter (shutter.c) ------------------------------------------ */

void gn_simi_lamp_init(gn_simi_lamp *l, const gn_sim_config *c);
double gn_simi_lamp_level(const gn_simi_lamp *l, double t); /* warm-up level, no drift */
double gn_simi_lamp_output(const gn_simi_lamp *l, double t);
unsigned gn_simi_lamp_flags(const gn_simi_lamp *l, double t);
void gn_simi_lamp_set_on(gn_simi_lamp *l, int on, double now);
void gn_simi_lamp_set_power(gn_simi_lamp *l, double p, double now);
/* Lamp output with the per-reading multiplicative noise drawn from the world RNG. */
double gn_simi_lamp_sample(gn_sim_world *w, double t);

double gn_simi_shutter_tr(const gn_simi_shutter *s, double t);
/* Start moving to open/closed at now; returns the time the stroke ends. */
double gn_simi_shutter_set(gn_simi_shutter *s, int open, double now);

/* ---- faults (fault.c) ---------------------------------------------------------------- */

#define GN_SIMI_F(kind) (1u << (kind))
#define GN_SIMI_F_LINK                                                                             \
    (GN_SIMI_F(GN_FAULT_TIMEOUT) | GN_SIMI_F(GN_FAULT_GONE) | GN_SIMI_F(GN_FAULT_GARBAGE))

int gn_simi_gone(const gn_sim_world *w, const char *dev);
/* The first armed fault of a kind in mask for device dev at time t that fires (per its
 * probability, drawn from the world RNG); GN_FAULT_NONE if none. Spends once-faults. */
gn_fault_kind gn_simi_fault_fire(gn_sim_world *w, const char *dev, unsigned mask, double t);
/* The link check every operation starts with: a gone device fails; then the faults of
 * the link kinds in mask may fire — timeout (the clock advances by `timeout`), garbage,
 * gone (recorded; *went_gone = 1 so the caller puts its device in its fail-safe state).
 * Returns 0 or the error. */
int gn_simi_fault_link(gn_sim_world *w, const char *dev, unsigned mask, double timeout,
                       int *went_gone, gn_err *e);

/* ---- the detector signal (signal.c) -------------------------------------------------- */

/* The direct beam's angular profile (sr⁻¹, integrating to 1 over solid angle) at the head
 * direction of the axis positions ax: the sample edge-on lets it through (signal.c). */
double gn_simi_beam_profile(const gn_sim_world *w, const double ax[GN_NAXES]);
/* Noise-free scattered signal per unit detector scale at t: lamp · shutter · BSDF · |cos θo|,
 * 0 while the head shades the beam or sits in the column; lamp_rel is the lamp output to
 * use (the caller draws its noise). */
double gn_simi_signal(gn_sim_world *w, double t, double lamp_rel);

/* One reading's electronics: dark offset, floor and shot noise reduced by the
 * integration, gain choice (fixed, or auto from the previous gain *cur), clipping. */
typedef struct gn_simi_read_in {
    double signal; /* µA before offset and noise */
    double integ;
    int gain; /* fixed index or -1 for auto */
} gn_simi_read_in;
void gn_simi_electronics(gn_sim_world *w, const gn_detector_model *dm, const gn_sim_detector_cfg *dc,
                         const gn_simi_read_in *in, int *cur, gn_reading *r);

/* ---- device options (options.c) ------------------------------------------------------ */

/* Refuse options not in the NULL-terminated list known (naming cfg->where). */
int gn_simi_opts_known(const gn_dev_config *cfg, const char *drv, const char *const *known,
                       gn_err *e);

/* ---- the drivers (drv_*.c), collected by registry.c --------------------------------- */

extern const gn_driver gn_simi_drv_axis;
extern const gn_driver gn_simi_drv_source;
extern const gn_driver gn_simi_drv_shutter;
extern const gn_driver gn_simi_drv_detector;
extern const gn_driver gn_simi_drv_monitor;

#endif
