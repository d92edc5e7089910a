/* daemon.h — goniod's library: measurement plans (strict JSON), the plan compiler that
 * turns a plan into deterministic, travel-ordered steps checked against the kinematic
 * model, and (as they land) the sequencer, the store writer thread and the control
 * server. `gonio plan check` and goniod both use it. */
#ifndef GN_DAEMON_H
#define GN_DAEMON_H

#include "base.h"
#include "instrument.h"

#include <jansson.h>
#include <stddef.h>
#include <stdint.h>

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

/* The reference: a scan of the unscattered beam (the sample edge-on, out of the beam):
 * rows of constant head elevation from −radius to +radius around the beam at `step`,
 * each streamed along azimuth over ±radius with `dwell` seconds per `step`. */
typedef struct gn_beam_scan {
    double radius, step, dwell;
} gn_beam_scan;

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
    gn_cadence dark, reference; /* dark.reads: per gain range; reference.reads unused */
    gn_beam_scan beam;          /* how a reference scans the beam */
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
    char hash[17];            /* resume hash (gn_program_hash): goniod stores it with the
                                 run and refuses to resume when a recompile differs */
} gn_program;

/* Bump when the compiler's output for the same inputs changes (ordering, timing, scan
 * patterns): a run compiled by another version is then never resumed. */
#define GN_COMPILER_VERSION 2

/* Compiled-size limits, checked before the expensive work (the two-day example plans:
 * 28 and 72 directions, 14 000 and 21 500 steps, 106 and 137 MiB of waypoints).
 * Over a limit, the compile stops with a fatal problem naming the JSON path. */
#define GN_PLAN_MAX_DIRECTIONS 1000       /* incident directions ($.incident) */
#define GN_PLAN_MAX_STEPS 200000          /* program steps ($.scan) */
#define GN_PLAN_MAX_BYTES (512 << 20)     /* waypoint memory, 32 B per candidate direction
                                             of every scan, counted before reachability */

/* Compile a plan against an instrument (kinematics, limits, reachability). Problems do
 * not fail the compile: they are listed in prog->problem (fatal ones stop a submit);
 * only resource failures return an error. Deterministic: same plan → same program. */
int gn_plan_compile(const gn_plan *p, const gn_instr_model *instr, gn_program *prog, gn_err *e);
void gn_program_free(gn_program *prog);

/* 64-bit digest of the program as the sequencer executes it: every step (kind, scan,
 * track, estimated start and duration), every scan's tracks and waypoints, bit for bit,
 * and the totals. Equal digests ⟺ (up to collisions) the same program. */
uint64_t gn_program_digest(const gn_program *prog);

/* The resume hash (16 hex digits + NUL): GN_COMPILER_VERSION, the plan text, the
 * instrument model (axes, reach and collision zones, shutter time, lamp warm-up: what the
 * compiler and the executor's routes read, not simulator noise, faults or the sample) and
 * gn_program_digest. gn_plan_compile fills prog->hash with it. */
void gn_program_hash(const gn_program *prog, const gn_plan *p, const gn_instr_model *instr,
                     char out[17]);

const char *gn_step_kind_name(gn_step_kind k);

/* ---- executing steps (daemon/exec.c) ---------------------------------------------- */

/* Where a step's readings go. primary gets the readings of program scan `scan`; dark
 * and reference theirs. stop is polled between batches: non-zero interrupts the step
 * (gn_exec_step then returns GN_ECANCELED). Any callback may be NULL. */
typedef struct gn_exec_sink {
    void *ctx;
    int (*primary)(void *ctx, int scan, const gn_reading *r, size_t n, gn_err *e);
    int (*dark)(void *ctx, const gn_reading *r, size_t n, gn_err *e);
    int (*reference)(void *ctx, const gn_reading *r, size_t n, gn_err *e);
    int (*stop)(void *ctx);
} gn_exec_sink;

/* Run step k of the program on an instrument (instr: its kinematic and reachability
 * model, for routes). Device errors come back naming the device; an obstacle on the way
 * is GN_ERANGE; a lamp that fails or a shutter that closes during a track is GN_EIO. */
int gn_exec_step(gn_instr *in, const gn_instr_model *instr, const gn_plan *p,
                 const gn_program *g, size_t k, const gn_exec_sink *sink, gn_err *e);

/* What step k is, in words ("track 12/80 of 30,0 r"). */
void gn_exec_describe(const gn_plan *p, const gn_program *g, size_t k, char *buf, size_t n);

/* ---- the core: sequencer + store writer, as the control server sees it ------------ */

/* Run states (DESIGN.md §5). */
#define GN_STATE_IDLE "idle"
#define GN_STATE_RUNNING "running"
#define GN_STATE_PAUSED "paused"
#define GN_STATE_SUSPENDED "suspended"
#define GN_STATE_DONE "done"
#define GN_STATE_FAILED "failed"
#define GN_STATE_ABORTED "aborted"

typedef struct gn_core gn_core;

/* How goniod opens its core. */
typedef struct gn_core_cfg {
    const char *db_path;     /* session database (created if missing) */
    const char *sim_config;  /* INI of the instrument model and, for sim-* devices, of the
                                simulation (noise, faults, sample); NULL = built-in default */
    /* The eight devices (gn_instr_devices names) with their drivers and options, from
     * goniod.ini's [device.NAME] sections; NULL = every device simulated. Any mix of sim-*,
     * hardware (gn_drivers_registry) and replay-* drivers; sim-* ones share one world. */
    const gn_dev_config *devices;
    size_t ndevices;
    gn_replay *replay;       /* env of replay-* devices (gonio replay), else NULL */
    int record;              /* 1: every device exchange goes into the run's transcript */
    double track_lead;       /* clock s a track is commanded before it starts (gn_instr) */
    /* The simulated sample's BSDF (sample-frame unit vectors, both away from the surface,
     * sr⁻¹) instead of the instrument ini's [sample]: `gonio replay --sim` measures an
     * interpolant of a recorded run again. NULL: the ini's sample. */
    double (*sample_fn)(void *ctx, const double i[3], const double o[3]);
    void *sample_ctx;
    int clock_virtual;       /* 1: virtual clock (simulator runs as fast as it can) */
    double clock_speed;      /* virtual clock pacing, simulated s per wall s (0: unpaced);
                                with a wall clock, > 0 runs it that many times faster
                                (against wire-level simulators on the same speed) */
    double commit_interval;  /* s between durable commits (0.25–1) */
    double suspend_retry_s;  /* clock s a suspended run waits before retrying */
    int max_retries;         /* suspensions in a row before the run fails */
    size_t queue_cap;        /* samples the writer's queue holds (0: 65536) */
} gn_core_cfg;

/* Open the store (recovering an interrupted run into paused(recovered): it never moves
 * by itself), start the writer thread, open the instrument and start the sequencer. */
int gn_core_open(gn_core **out, const gn_core_cfg *cfg, gn_err *e);
/* Safe state, stop the sequencer and the writer (everything queued is committed). */
void gn_core_close(gn_core *c);
/* 1 while the sequencer shows progress: it waits for work, or its heartbeat (beaten on
 * every step, batch of readings, poll of a wait) is younger than max_age_s. The main loop
 * feeds the watchdog only then, so a sequencer stuck in a driver call gets the daemon
 * restarted (into paused(recovered)). */
int gn_core_alive(gn_core *c, double max_age_s);
/* One line for sd_notify STATUS=: "run 12: step 1234/48000 running". */
void gn_core_status_line(gn_core *c, char *buf, size_t n);

typedef struct gn_core_status {
    char state[16];       /* one of GN_STATE_* */
    char reason[128];     /* why paused/suspended/failed ("recovered", "lamp out of band") */
    long long run;        /* current run id, 0 if none */
    long step, steps;     /* next step to run / steps in the program */
    long long samples;    /* primary samples of the run so far */
    double progress;      /* 0..1 of the estimated program time */
    double eta_s;         /* remaining seconds from measured progress, NAN if unknown */
    char current[128];    /* what the current step does ("track 12 of 30,0 r") */
    char last_event[256]; /* the latest event, one line */
    double clock;         /* daemon clock now, s */
    double start_at;      /* Unix time a submitted run waits for, NAN if none */
} gn_core_status;

/* Submit a plan (JSON text). Compiles it; a plan with fatal problems is refused with
 * the first problem in e ("plan: $.path: ..."). Only one run at a time: GN_ESTATE when
 * a run is active (running, paused or suspended). start_at: Unix time or NAN. */
int gn_core_submit(gn_core *c, const char *plan_json, size_t len, double start_at,
                   long long *run, gn_err *e);
/* The same without blocking the caller (the control server's loop): refuses at once
 * (GN_ESTATE) when a run is active or another submission is being compiled, else copies
 * the plan, compiles and creates the run on a worker thread and returns 0. The outcome
 * comes from gn_core_submit_poll; the event fd becomes readable when it is ready. */
int gn_core_submit_start(gn_core *c, const char *plan_json, size_t len, double start_at,
                         gn_err *e);
/* 1 once the started submission has finished: *rc is 0 with *run, or the refusal's code
 * with its message in e. 0 while it compiles or when none was started. */
int gn_core_submit_poll(gn_core *c, int *rc, long long *run, gn_err *e);
/* Deferred pause finishes the current step; immediate interrupts it (its samples are
 * discarded and it is measured again on resume). GN_ESTATE unless running/suspended. */
int gn_core_pause(gn_core *c, int immediate, gn_err *e);
/* From paused (including paused after recovery): re-home, re-reference, dark, continue,
 * flagging the first point. GN_ESTATE otherwise. */
int gn_core_resume(gn_core *c, gn_err *e);
/* Stop the run for good: safe state, state aborted. GN_ESTATE if no run is active. */
int gn_core_abort(gn_core *c, gn_err *e);
void gn_core_status_get(gn_core *c, gn_core_status *st);
/* Runs of the session database as a JSON array of objects (id, uuid, created, origin,
 * state, sample_name, streams, samples); caller owns it. */
int gn_core_runs_json(gn_core *c, json_t **runs, gn_err *e);

/* Events for watchers. The fd becomes readable when events are queued; the server
 * drains it with gn_core_next_event (1: *ev is a protocol event object the caller owns,
 * 0: none left). Events: STATE, PROGRESS, EVENT (proto.h). */
int gn_core_event_fd(gn_core *c);
int gn_core_next_event(gn_core *c, json_t **ev);

/* ---- default places (paths.c) ----------------------------------------------------- */

/* Control socket: $GONIO_SOCKET, else /run/gonio/goniod.sock as root, else
 * $XDG_RUNTIME_DIR/gonio/goniod.sock, else /tmp/gonio-UID/goniod.sock. */
const char *gn_default_socket(char *buf, size_t n);
/* Session database: /var/lib/gonio/session.db as root, else
 * $XDG_DATA_HOME/gonio/session.db or ~/.local/share/gonio/session.db. */
const char *gn_default_db(char *buf, size_t n);
/* /etc/gonio/goniod.ini when root and it exists, else NULL (built-in defaults). */
const char *gn_default_config(void);

/* ---- the control server (server*.c) -------------------------------------------------- */

/* JSON Lines over a Unix socket (mode 0660) and optionally TCP on 127.0.0.1 (proto.h,
 * proto/PROTOCOL.md). Single-threaded and non-blocking: goniod's main loop calls
 * gn_server_poll again and again (pinging the watchdog in between); the server calls
 * gn_core_* for requests and forwards the core's events to the clients that asked with
 * WATCH. A client never blocks it: one whose output queue overflows is dropped.
 *
 * Replies: SUBMIT → SUBMITTED {"run"}; PAUSE/RESUME/ABORT/WATCH → OK; RUNS → RUNS
 * {"runs": gn_core_runs_json}; a core refusal → ERROR with its message. STATUS → STATUS
 * {"state", "reason", "run", "step", "steps", "samples", "progress" (0..1), "eta_s",
 * "current", "last_event", "clock", "start_at" (UTC "YYYY-MM-DDTHH:MM:SSZ")}: unknown
 * values (NAN, "", no run) are left out, never null; step/steps/samples only with a run. */
typedef struct gn_server gn_server;

#define GN_SERVER_MAX_CLIENTS 64                   /* default max_clients */
#define GN_SERVER_QUEUE_BYTES (4u * 1024u * 1024u) /* default client_queue_bytes */
#define GN_SERVER_MAX_ERRORS 100                   /* consecutive bad lines before a drop */
#define GN_SERVER_RELEASE "0.1.0"                  /* default banner release */

typedef struct gn_server_cfg {
    const char *socket_path;   /* Unix socket; NULL or "" = none */
    int tcp_port;              /* 0 = none; > 0 = that port; < 0 = any free port (tests);
                                  always bound to 127.0.0.1 only */
    size_t max_clients;        /* 0 = GN_SERVER_MAX_CLIENTS; more connections get an
                                  ERROR line and are closed */
    size_t client_queue_bytes; /* 0 = GN_SERVER_QUEUE_BYTES; per-client output bound */
    const char *release;       /* banner "release"; NULL = GN_SERVER_RELEASE */
} gn_server_cfg;

/* Open the listeners. The Unix socket gets mode 0660 (its parent directory is created,
 * mode 0750, when missing); a socket file nobody listens on is replaced, a live one
 * (another goniod) is refused with GN_ESTATE, and a path that is not a socket is left
 * alone (GN_EIO). At least one listener is required (GN_EINVAL). core must outlive *s.
 * Returns 0 and *s, or a negative GN_E* code with the message in e. */
int gn_server_open(gn_server **s, gn_core *core, const gn_server_cfg *cfg, gn_err *e);

/* One iteration: poll() up to timeout_ms (0: do not wait; negative: wait for activity)
 * on the listeners, the clients and gn_core_event_fd; accept, read and answer requests
 * (one reply each, with its id), drain the core's events to watchers, send what the
 * sockets take. Never blocks on a client. Returns 0 (also when interrupted by a signal),
 * or a negative code when poll() itself fails. */
int gn_server_poll(gn_server *s, int timeout_ms, gn_err *e);

/* The TCP port actually bound (useful with tcp_port < 0), 0 without TCP. */
int gn_server_tcp_port(const gn_server *s);

/* Clients connected now. */
size_t gn_server_clients(const gn_server *s);

/* Close every connection and the listeners; unlink the Unix socket if it is still the
 * one this server created. NULL is fine. */
void gn_server_close(gn_server *s);

/* ---- sd_notify without libsystemd (notify.c) -------------------------------------- */

/* Send msg ("READY=1", "STATUS=...", several lines allowed) as one datagram to
 * $NOTIFY_SOCKET (a path, or "@name" for the abstract namespace). Returns 1 sent, 0 when
 * NOTIFY_SOCKET is unset (not under systemd), or GN_EINVAL / GN_EIO. Never blocks. */
int gn_notify(const char *msg);
int gn_notify_ready(void);    /* "READY=1" */
int gn_notify_stopping(void); /* "STOPPING=1" */
int gn_notify_watchdog(void); /* "WATCHDOG=1" */
/* "STATUS=" + the formatted text (newlines become spaces). */
int gn_notify_status(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
/* "EXTEND_TIMEOUT_USEC=usec": more time for a long start (homing) or stop. */
int gn_notify_extend_timeout(unsigned long long usec);

/* The watchdog interval in microseconds from $WATCHDOG_USEC when it applies to this
 * process ($WATCHDOG_PID unset or equal to getpid()), else 0 (no watchdog). Ping with
 * gn_notify_watchdog at least every half of it, from the main loop. */
unsigned long long gn_notify_watchdog_usec(void);

/* ---- measuring a plan on the simulator in-process (daemon/simmeasure.c) ------------ */

/* Where the run goes and what is measured: every device simulated, a virtual clock. */
typedef struct gn_sim_measure_cfg {
    const char *db_path;    /* session database the run goes into (created if missing) */
    const char *sim_config; /* instrument + simulation INI; NULL: the built-in default */
    /* The sample's BSDF (sample-frame unit vectors, both away from the surface, sr⁻¹). */
    double (*sample_fn)(void *ctx, const double i[3], const double o[3]);
    void *sample_ctx;
    void (*progress)(void *ctx, double frac); /* the run's progress 0..1, polled; may be NULL */
    void *progress_ctx;
} gn_sim_measure_cfg;

typedef struct gn_sim_measure_result {
    long long run;      /* the new run's id in db_path */
    long long samples;  /* primary samples measured */
    double duration_s;  /* instrument (virtual) seconds from the run's start to its end */
    double estimated_s; /* the compiler's estimate of it */
    double wall_s;      /* wall seconds the whole call took */
    char state[16];     /* GN_STATE_DONE, or how else the run ended */
    char reason[128];
} gn_sim_measure_result;

/* Submit plan_json (goniod's checks: a plan with fatal problems is refused with the first
 * one) to a core on cfg->db_path with the sample cfg->sample_fn, wait until the run ends,
 * close the core (everything committed) and read the run's duration from its event rows.
 * Returns 0 once the run ended, done or not (r->state says which); an error when the core
 * cannot open, the plan is refused or the times cannot be read. */
int gn_sim_measure(const gn_sim_measure_cfg *cfg, const char *plan_json, size_t len,
                   gn_sim_measure_result *r, gn_err *e);

#endif
