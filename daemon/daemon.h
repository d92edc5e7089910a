/* daemon.h — goniod's library: measurement plans (strict JSON), the plan compiler that
 * turns a plan into deterministic, travel-ordered steps checked against the kinematic
 * model, and (as they land) the sequencer, the store writer thread and the control
 * server. `gonio plan check` and goniod both use it. */
#ifndef GN_DAEMON_H
#define GN_DAEMON_H

#include "base.h"
#include "sim.h"

#include <stddef.h>

/* ---- plans ----------------------------------------------------------------------- */

typedef enum {
    GN_SYM_ISOTROPIC = 0,
    GN_SYM_BILATERAL,
    GN_SYM_QUADRILATERAL,
    GN_SYM_ANISOTROPIC,
} gn_symmetry;

/* Fault classes a plan says what to do about, and the actions. */
enum { GN_FC_LAMP = 0, GN_FC_DRIFT, GN_FC_SATURATION, GN_FC_DEVICE, GN_FC_N };
enum { GN_ACT_SUSPEND = 0, GN_ACT_FAIL, GN_ACT_FLAG, GN_ACT_SKIP };

typedef struct gn_cadence {
    double every_s;   /* at least this often in time (0: never by time) */
    long every_steps; /* at least every this many scan steps (0: never by step) */
    long reads;       /* stop-and-go reads per measurement */
} gn_cadence;

typedef struct gn_plan {
    char sample_name[128], sample_label[64];
    gn_symmetry symmetry;
    char instrument[1024]; /* instrument (kinematics) config path, "" = built-in */
    double (*incident)[2]; /* θi, φi in degrees, plan order */
    size_t nincident;
    char (*incident_path)[48]; /* JSON path of each incident direction, for messages */
    int hemis[2], nhemis;  /* 'r', 't' */
    gn_scan_cfg scan;
    gn_detector_cfg detector;
    gn_cadence dark, reference;
    double warmup_s;       /* minimum lamp on-time before the first reading */
    double start_at;       /* Unix time to start, NAN = as soon as submitted */
    double max_hours;      /* the compiled plan must fit (0: no limit) */
    double lamp_band;      /* relative: lamp output outside 1 ± band → lamp fault class */
    double monitor_drift;  /* relative: monitor change since the last reference → drift */
    int on_fault[GN_FC_N]; /* GN_ACT_* per GN_FC_* */
    char *json;            /* the plan as submitted (compact), stored with the run */
} gn_plan;

/* Parse and validate a plan. name labels messages ("plan.json"). Unknown keys, wrong
 * types and values out of range are errors "NAME: $.json.path: what was expected";
 * JSON syntax errors carry line and column. On success free with gn_plan_free. */
int gn_plan_parse(gn_plan *p, const char *text, size_t len, const char *name, gn_err *e);
int gn_plan_load(gn_plan *p, const char *path, gn_err *e);
void gn_plan_free(gn_plan *p);

/* ---- compiled programs ------------------------------------------------------------ */

typedef enum {
    GN_STEP_WARMUP = 0, /* lamp on, wait until warm and warmup_s */
    GN_STEP_HOME,       /* home all axes */
    GN_STEP_DARK,       /* shutter closed, reads into the dark stream */
    GN_STEP_REFERENCE,  /* shutter open, monitor + detector reads into the reference stream */
    GN_STEP_TRACK,      /* one on-the-fly track of one scan */
} gn_step_kind;

typedef struct gn_step {
    gn_step_kind kind;
    int scan;       /* TRACK: index into program scans */
    size_t track;   /* TRACK: track index in that scan (after ordering) */
    double t_start; /* estimated start, s from the program start */
    double t_dur;   /* estimated duration incl. the move to it */
} gn_step;

/* One scan of the program: incident direction k of the plan, one hemisphere. */
typedef struct gn_prog_scan {
    size_t incident; /* index into plan->incident */
    int hemisphere;
    gn_scan scan;
} gn_prog_scan;

typedef struct gn_problem {
    char path[96];    /* JSON path it concerns */
    char what[224];
    int fatal;        /* 1: the plan cannot run; 0: a warning */
} gn_problem;

typedef struct gn_program {
    gn_step *step;
    size_t nstep;
    gn_prog_scan *scan;
    size_t nscan;
    double duration;          /* s, estimated with the kinematic model */
    double literal_duration;  /* the same steps in the plan's literal order */
    long long samples;        /* expected primary samples */
    double travel[GN_NAXES];  /* degrees per axis */
    size_t ndark, nref, ntrack;
    gn_problem *problem;
    size_t nproblem;
    int fatal;                /* number of fatal problems */
    char hash[17];            /* FNV-1a of the plan text: resume checks it */
} gn_program;

/* Compile a plan against an instrument (kinematics, limits, reachability). Problems do
 * not fail the compile: they are listed in prog->problem (fatal ones stop a submit);
 * only resource failures return an error. Deterministic: same plan → same program. */
int gn_plan_compile(const gn_plan *p, const gn_sim_config *instr, gn_program *prog, gn_err *e);
void gn_program_free(gn_program *prog);

const char *gn_step_kind_name(gn_step_kind k);

#endif
