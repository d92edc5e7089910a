/* core_int.h — the core's state, shared by core.c (control, status, events, recovery)
 * and seq.c (the sequencer thread). One mutex guards everything below it. */
#ifndef GN_CORE_INT_H
#define GN_CORE_INT_H

#include "core_msg.h"
#include "daemon_int.h"
#include "sim.h"

#include <pthread.h>

enum { REQ_NONE = 0, REQ_PAUSE, REQ_PAUSE_NOW, REQ_ABORT };

#define GN_CORE_EVQ 4096
#define GN_CORE_EXTRA_STREAMS 3 /* dark, reference, monitor after the primaries */

struct gn_core {
    gn_core_cfg cfg;
    char db_path[1024];
    gn_store *store;  /* the writer's connection (used only through wq) */
    gn_store *reader; /* read-only connection for listings (server thread) */
    gn_wq *wq;
    gn_clock *clk;
    gn_instr_model instr;  /* the model the compiler and the routes use (= sim.model) */
    gn_sim_config sim;     /* the instrument file as read (model + simulation) */
    gn_sim_sample *sample; /* the simulated sample, when a device is sim-* */
    gn_sim_world *world;   /* the world of the sim-* devices, else NULL */
    gn_instr ins;          /* the devices, opened from cfg.devices */
    int ins_open;
    gn_dev_config *devcfg; /* the device list in use (cfg.devices, or all sim) */
    size_t ndev;
    const gn_driver *regs[96];
    gn_registry reg;       /* sim, hardware and replay drivers */
    long long xrun;        /* run the transcript records go to, 0: none (atomic) */

    pthread_mutex_t mu;
    pthread_cond_t cv;
    pthread_t seq;
    int seq_started, quit;
    int lock_fd;          /* flock'ed "<db>.lock": one goniod per session database */
    long long beat_ms;    /* sequencer heartbeat, CLOCK_MONOTONIC ms (atomic) */
    int seq_idle;         /* the sequencer waits for work, or on the writer (atomic) */

    /* the current run */
    int have_run;
    long long run;
    gn_plan plan;
    gn_program prog;
    int64_t *stream_primary; /* per program scan */
    int64_t stream_dark, stream_ref, stream_mon;
    char state[16], reason[128];
    long step;
    long long samples, step_samples;
    int req;
    int prepare;       /* before the next step: warm-up, home, dark, reference */
    int flag_next;     /* flag the next primary sample (first after a resume) */
    int retries;
    long skipped;      /* steps skipped by the plan's on_fault */
    double start_at;   /* Unix time, NAN */
    double t_resume;   /* clock at the last (re)start, for the ETA */
    double est_resume; /* estimated program time at that point */
    char current[128], last_event[256];
    double last_progress_wall;
    double clock_t0; /* the clock continues from the recovered run's last sample time */
    /* suspenders: the monitor level of the last reference, the latest monitor value, and
     * saturated samples in the current step */
    double ref_sum, ref_monitor, last_monitor;
    long ref_n;
    long long step_saturated;

    /* a submission compiling on its worker thread (gn_core_submit_start) */
    int compiling, sub_done, sub_rc, sub_joinable;
    pthread_t sub_th;
    char *sub_text;
    size_t sub_len;
    double sub_start_at;
    long long sub_run;
    gn_err sub_err;

    /* events for watchers */
    json_t *evq[GN_CORE_EVQ];
    size_t ev_head, ev_count;
    int evpipe[2];
};

/* Lock held: change state, record the event row and tell watchers. */
void gn_core_transition(gn_core *c, const char *to, const char *reason);
/* Lock held (released while waiting): a terminal transition (done, failed, aborted). The
 * state row and event are committed with everything queued before them, and only then is
 * the new state visible in status and announced to watchers. */
void gn_core_finish(gn_core *c, const char *to, const char *reason);
/* The sequencer's heartbeat (any thread; lock not needed). */
void gn_core_beat(gn_core *c);
/* Polled by the executor and the instrument's waits: 1 when the current step must stop
 * (quit, immediate pause, abort). ctx is the core. */
int gn_core_seq_interrupted(void *ctx);
/* Lock held: an EVENT row + protocol EVENT. detail may be NULL. */
void gn_core_event(gn_core *c, const char *kind, const char *detail_json);
/* Lock held: queue a protocol event for watchers (steals ev). */
void gn_core_emit(gn_core *c, json_t *ev);
/* Lock held: PROGRESS to watchers (throttled unless force). */
void gn_core_progress(gn_core *c, int force);
/* The sequencer thread (seq.c). */
void *gn_core_seq_main(void *arg);

#endif
