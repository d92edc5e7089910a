/* daemon_int.h — what goniod's own files share and nothing outside daemon/ may use. */
#ifndef GN_DAEMON_INT_H
#define GN_DAEMON_INT_H

#include "daemon.h"
#include "store.h"

#include <jansson.h>

/* Strict JSON reading (jsonv.c): every problem is "NAME: $.path: what was expected". */
typedef struct gn_jv {
    const char *name; /* file name or "request" for messages */
    gn_err *e;
} gn_jv;

int gn_jv_fail(gn_jv *v, const char *path, const char *fmt, const char *detail);
void gn_jv_path(char *buf, size_t n, const char *parent, const char *key);
/* obj must be an object whose keys are all in the NULL-terminated list. */
int gn_jv_known(gn_jv *v, json_t *obj, const char *path, const char *const *keys);
/* Number in [lo, hi]; absent → dflt, or an error when dflt is NAN (required). */
int gn_jv_num(gn_jv *v, json_t *obj, const char *path, const char *key, double lo, double hi,
              double dflt, double *out);
int gn_jv_int(gn_jv *v, json_t *obj, const char *path, const char *key, long lo, long hi,
              long dflt, int required, long *out);
int gn_jv_bool(gn_jv *v, json_t *obj, const char *path, const char *key, int dflt, int *out);
/* A plan's incident directions hold no repeat (plan_dup.c): otherwise an error
 * "NAME: $.path: duplicates $.other (the same incident direction)". */
int gn_plan_check_duplicates(const gn_plan *p, gn_jv *v);
/* String; absent → *out = NULL (an error when required). */
int gn_jv_str(gn_jv *v, json_t *obj, const char *path, const char *key, int required,
              const char **out);
/* One of names (NULL-terminated); absent → dflt (an error when dflt < 0). */
int gn_jv_enum(gn_jv *v, json_t *obj, const char *path, const char *key,
               const char *const *names, int dflt, int *out);

/* The store writer thread and its bounded queue (wqueue.c). */
typedef struct gn_wq gn_wq;
enum { GN_WQ_SAMPLE, GN_WQ_CHECKPOINT, GN_WQ_STATE, GN_WQ_EVENT, GN_WQ_DISCARD, GN_WQ_CALL,
       GN_WQ_FLUSH, GN_WQ_MARK, GN_WQ_XREC };
struct gn_wq_sync;
typedef struct gn_wq_msg {
    int kind;
    gn_sample s;      /* SAMPLE; MARK: s.flags are or-ed into the unfinished step's samples */
    int64_t run;      /* CHECKPOINT, STATE, EVENT, DISCARD, MARK */
    long step;        /* CHECKPOINT: the step to resume at */
    double t;         /* EVENT: run clock; XREC: the call's time */
    double t_end;     /* XREC: when the call returned */
    char ev_kind[24]; /* EVENT */
    char from[16], to[16]; /* EVENT transitions; STATE: to */
    char *detail;     /* EVENT: malloc'd JSON text; XREC: device, op, request and response
                         as four NUL-terminated strings in one malloc'd block (t: the
                         call's time, step: its return code); freed by the writer */
    int (*fn)(gn_store *s, void *arg, gn_err *e); /* CALL */
    void *arg;
    struct gn_wq_sync *sync;
} gn_wq_msg;

/* cap: samples the queue holds (the record of states, events and checkpoints has a reserve
 * beyond it). A CHECKPOINT sets the run's resume step and covers every sample already in
 * the database; DISCARD deletes the run's samples above its checkpoint; MARK or-s flags
 * into them (an interrupted step that the plan keeps). */
int gn_wq_start(gn_wq **q, gn_store *s, size_t cap, double commit_interval, gn_err *e);
/* Queue a device exchange of run for its transcript (a copy is made). Counts against the
 * sample capacity; when the queue is full and the writer stalls on a lock, the record is
 * dropped and counted (gn_wq_info.xrec_dropped) rather than block the instrument. */
int gn_wq_push_xrec(gn_wq *q, int64_t run, const gn_xrec *x);
/* Queue a message (waits only while the queue is full). GN_EDB once the writer failed;
 * GN_EBUSY for a sample when the queue is full and the writer is stalled on a database
 * lock held by another connection (nothing queued: suspend and measure again later). */
int gn_wq_push(gn_wq *q, const gn_wq_msg *m);
/* Run fn on the writer's connection inside a savepoint (all of it or nothing), commit
 * durably, and return its result; fn's message reaches e. */
int gn_wq_call(gn_wq *q, int (*fn)(gn_store *s, void *arg, gn_err *e), void *arg, gn_err *e);
/* Commit everything queued so far, durably. */
int gn_wq_flush(gn_wq *q, gn_err *e);
/* 1 (with the message) once a database error stopped the writer. */
int gn_wq_failed(gn_wq *q, gn_err *e);
/* The queue's fill and whether the writer is waiting for another connection's lock. */
typedef struct gn_wq_info {
    size_t queued, capacity;
    int stalled;
    double stalled_s;
    long long busy_retries, full_waits;
    long long xrec_dropped;
} gn_wq_info;
void gn_wq_backlog(gn_wq *q, gn_wq_info *info);
/* Drain, commit and join. */
void gn_wq_stop(gn_wq *q);

/* The reference step (beamscan.c): the unscattered beam scanned with the sample edge-on.
 * Readings go to sink->reference. gn_beam_scan_time: its duration from axis position
 * `from` on the kinematic model, and where it ends (end). */
int gn_exec_beam_scan(gn_instr *in, const gn_instr_model *instr, const gn_plan *p,
                      const gn_exec_sink *sink, gn_err *e);
double gn_beam_scan_time(const gn_plan *p, const gn_instr_model *instr, const double from[4],
                         double end[4]);

/* goniod.ini (config.c). */
#define GN_GONIOD_MAX_OPTS 40 /* options per [device.NAME] section */

/* One [device.NAME] section: the driver and its options, as gn_dev_config wants them. */
typedef struct gn_goniod_dev {
    char name[48], driver[48], where[600];
    char key[GN_GONIOD_MAX_OPTS][48], value[GN_GONIOD_MAX_OPTS][160];
    gn_dev_opt opt[GN_GONIOD_MAX_OPTS];
    size_t nopts;
} gn_goniod_dev;

typedef struct gn_goniod_cfg {
    char socket[512], db[512], sim_config[512];
    /* The devices in gn_instr_devices order; driver "" = the sim driver (not configured). */
    gn_goniod_dev dev[GN_INSTR_NDEVICES];
    int record; /* [instrument] record = 1: keep the device transcript of every run */
    double track_lead; /* [instrument] track_lead: clock s a track is commanded ahead */
    int tcp_port;         /* 0: no TCP listener (127.0.0.1 only otherwise) */
    int clock_virtual;
    double speed;         /* paced virtual clock (0: as fast as possible) */
    double commit_interval, suspend_retry_s;
    int max_retries;
} gn_goniod_cfg;

void gn_goniod_cfg_default(gn_goniod_cfg *c);
/* The device list for gn_core_cfg.devices: every device of gn_instr_devices, its
 * configured driver and options, or its sim driver when the ini names none. */
void gn_goniod_cfg_devices(gn_goniod_cfg *c, gn_dev_config out[GN_INSTR_NDEVICES]);
int gn_goniod_cfg_load(gn_goniod_cfg *c, const char *path, gn_err *e);

/* The plan compiler's own (compile.c, compile_limits.c). */
/* Add a problem to the program (fatal: the plan cannot run). 0, or GN_ENOMEM. */
int gn_program_problem(gn_program *g, int fatal, const char *path, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));
/* Directions and bytes of the program p would compile to, counted before any scan is
 * built: over a limit adds a fatal problem naming the JSON path. 0, or GN_ENOMEM. */
int gn_compile_limits(const gn_plan *p, const gn_instr_model *c, gn_program *g);
/* Build scans [from, to) of g (incident and hemisphere set, scans zeroed) from the plan's
 * pattern on up to GN_COMPILE_THREADS threads (compile_scans.c). The result does not
 * depend on the threads. 0, or the error of the lowest failing scan (left empty). */
#define GN_COMPILE_THREADS 2
int gn_compile_build_scans(gn_program *g, size_t from, size_t to, const gn_plan *p,
                           const gn_instr_model *c, const gn_scan_pattern *pat, gn_err *e);
/* steps (what: how they were counted) over GN_PLAN_MAX_STEPS adds a fatal problem. */
int gn_compile_limit_steps(gn_program *g, size_t steps, const char *what);

#endif
