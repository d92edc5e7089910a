/* drivers.h — the device API every backend implements (the simulator today; libmodbus,
 * libserialport and libusb drivers later), the registry that makes devices from config,
 * and the instrument: four axes, source, shutter, detector and an optional monitor, with
 * the mapping between axis angles and sample-frame directions.
 *
 * Device classes are versioned operation tables (GN_DRV_API_VERSION); a device is an
 * opaque instance pointer plus its table, wrapped in a gn_dev that carries its name and
 * driver so every error says "device NAME (DRIVER): OPERATION: what went wrong".
 * Time comes from the gn_clock the instrument was opened with. */
#ifndef GN_DRIVERS_H
#define GN_DRIVERS_H

#include "base.h"

#include <stddef.h>
#include <stdint.h>

#define GN_DRV_API_VERSION 1

typedef enum {
    GN_DEV_AXIS = 0,
    GN_DEV_SOURCE,
    GN_DEV_SHUTTER,
    GN_DEV_DETECTOR,
    GN_DEV_MONITOR,
    GN_DEV_NCLASSES
} gn_dev_class;

/* ---- axis ---------------------------------------------------------------------- */

enum {
    GN_AXIS_MOVING = 1u << 0,
    GN_AXIS_HOMED = 1u << 1,
    GN_AXIS_LIMIT_LOW = 1u << 2,  /* a hard limit switch is active */
    GN_AXIS_LIMIT_HIGH = 1u << 3,
    GN_AXIS_FAULT = 1u << 4,      /* drive fault (stall, following error); needs home */
};

typedef struct gn_axis_status {
    double position; /* degrees */
    double velocity; /* degrees/s, signed */
    unsigned flags;  /* GN_AXIS_* */
    double done_at;  /* clock time the current move ends (with settle), or NAN if unknown */
} gn_axis_status;

typedef struct gn_axis_ops {
    int api_version;
    /* Find the home switch and set the position reference; completes like a move. */
    int (*home)(void *dev, gn_err *e);
    /* Start a move to target (degrees); returns at once. Refused beyond the soft limits. */
    int (*move_abs)(void *dev, double target, gn_err *e);
    /* Velocity (deg/s) and acceleration (deg/s²) limits for the following moves. */
    int (*set_limits)(void *dev, double vmax, double amax, gn_err *e);
    int (*status)(void *dev, gn_axis_status *st, gn_err *e);
    /* Decelerate to a stop now. Must work in every state (safe state). */
    int (*stop)(void *dev, gn_err *e);
    /* Optional (NULL if the controller has none): a contoured move through pos[k] at
     * clock time t0 + k·dt, linear in between (a PVT profile). Refused if it would exceed
     * the velocity limit or a soft limit, or if pos[0] is not the current position. */
    int (*move_profile)(void *dev, double t0, double dt, const double *pos, size_t n,
                        gn_err *e);
    void (*close)(void *dev);
} gn_axis_ops;

/* ---- source (lamp) -------------------------------------------------------------- */

enum {
    GN_SOURCE_ON = 1u << 0,
    GN_SOURCE_WARM = 1u << 1,    /* warm-up finished, output within band */
    GN_SOURCE_FAULT = 1u << 2,   /* lamp failed */
    GN_SOURCE_STANDBY = 1u << 3, /* reduced keep-warm power */
};

typedef struct gn_source_status {
    unsigned flags;
    double power;  /* relative output, 1 = nominal */
    double on_for; /* seconds since switched on */
} gn_source_status;

typedef struct gn_source_ops {
    int api_version;
    int (*set_on)(void *dev, int on, gn_err *e);
    /* Relative power setpoint; 0 < p ≤ 1 (standby is a low setpoint). */
    int (*set_power)(void *dev, double p, gn_err *e);
    int (*status)(void *dev, gn_source_status *st, gn_err *e);
    void (*close)(void *dev);
} gn_source_ops;

/* ---- shutter -------------------------------------------------------------------- */

typedef struct gn_shutter_ops {
    int api_version;
    int (*set_open)(void *dev, int open, gn_err *e);
    int (*state)(void *dev, int *open, gn_err *e);
    void (*close)(void *dev);
} gn_shutter_ops;

/* ---- detector ------------------------------------------------------------------- */

enum {
    GN_READ_SATURATED = 1u << 0, /* value clipped at the top of the gain range */
    GN_READ_RANGED = 1u << 1,    /* auto-range changed gain during this reading */
};

/* One reading. ax[] and monitor are filled by the instrument (gn_instr_*), not by the
 * detector driver: the driver time-stamps, the instrument tags. */
typedef struct gn_reading {
    double t;      /* clock time at the middle of the integration */
    double value;  /* detector units (µA for a photodiode head) */
    int gain;      /* gain range index used */
    double integ;  /* integration time, s */
    unsigned flags;/* GN_READ_* */
    double ax[4];  /* interpolated axis positions at t, degrees */
    double monitor;/* monitor reading at t, or NAN */
} gn_reading;

typedef struct gn_detector_cfg {
    int gain;          /* fixed gain range index, or -1 for auto-range */
    double integ;      /* integration time per reading, s */
    double rate_hz;    /* streaming rate (on the fly) */
} gn_detector_cfg;

typedef struct gn_detector_ops {
    int api_version;
    int (*configure)(void *dev, const gn_detector_cfg *cfg, gn_err *e);
    /* Stop-and-go: integrate once starting now (blocks for integ on the clock). */
    int (*read)(void *dev, gn_reading *r, gn_err *e);
    /* On the fly: readings at rate_hz from now on, collected with stream_read. */
    int (*stream_start)(void *dev, gn_err *e);
    /* Readings completed up to the clock's now: at most cap into buf, count in *n. */
    int (*stream_read)(void *dev, gn_reading *buf, size_t cap, size_t *n, gn_err *e);
    int (*stream_stop)(void *dev, gn_err *e);
    void (*close)(void *dev);
} gn_detector_ops;

/* ---- monitor (reference photodiode or lamp current) ----------------------------- */

typedef struct gn_monitor_ops {
    int api_version;
    int (*read)(void *dev, double *value, gn_err *e);
    void (*close)(void *dev);
} gn_monitor_ops;

/* ---- devices, registry and config ----------------------------------------------- */

/* Config of one device: its name, the driver, and "key = value" options (from the
 * [device.NAME] section of goniod.ini or a sim config). */
typedef struct gn_dev_opt {
    const char *key;
    const char *value;
} gn_dev_opt;

typedef struct gn_dev_config {
    const char *name;   /* e.g. "sample_theta" */
    const char *driver; /* e.g. "sim-axis" */
    const gn_dev_opt *opts;
    size_t nopts;
    const char *where;  /* for messages: "goniod.ini:[device.sample_theta]" */
} gn_dev_config;

/* A driver: makes instances of one device class. env is backend context the caller
 * passes through (the simulator world for sim-* drivers; NULL for hardware). */
typedef struct gn_driver {
    const char *name;
    gn_dev_class cls;
    int api_version;
    int (*open)(const gn_dev_config *cfg, gn_clock *clk, void *env, void **dev,
                gn_err *e);
    const void *ops; /* gn_axis_ops *, gn_source_ops *, ... matching cls */
} gn_driver;

/* A registry is a caller-owned list of drivers (no global table). */
typedef struct gn_registry {
    const gn_driver *const *drivers;
    size_t n;
} gn_registry;

/* The driver called name that makes class cls (one name, e.g. "serial", may serve
 * several classes); NULL if none. */
const gn_driver *gn_registry_find(const gn_registry *r, const char *name, gn_dev_class cls);

/* Every real (hardware) driver gonio ships, one static table (drivers/registry.c):
 * "modbus-tcp" and "modbus-rtu" (axis, drivers/modbus/), "serial" (source: SCPI lamp
 * supply; shutter: shutter controller; detector and monitor: SR830-style lock-in;
 * drivers/serial/), "usb" (detector and monitor: the USB photometer head, drivers/usb/).
 * Hardware drivers take env = NULL and ignore it. */
const gn_registry *gn_drivers_registry(void);

/* Two registries searched in order (e.g. the sim drivers, then the real ones): a
 * caller-owned table of n ≤ 64 drivers built into out->drivers from storage. */
int gn_registry_join(gn_registry *out, const gn_driver **storage, size_t cap,
                     const gn_registry *a, const gn_registry *b, gn_err *e);

typedef struct gn_dev {
    char name[48];
    const gn_driver *drv;
    void *dev;
} gn_dev;

/* Open one device from config: finds the driver, checks its class and API version. */
int gn_dev_open(gn_dev *d, const gn_registry *r, gn_dev_class want, const gn_dev_config *cfg,
                gn_clock *clk, void *env, gn_err *e);
void gn_dev_close(gn_dev *d);

/* Look an option up; NULL if absent. */
const char *gn_dev_opt_get(const gn_dev_config *cfg, const char *key);
/* Numeric option with default; a value that is not a number is an error naming
 * cfg->where and the key. */
int gn_dev_opt_double(const gn_dev_config *cfg, const char *key, double dflt, double *out,
                      gn_err *e);

/* Class wrappers: call the op and prefix any error with device, driver and operation. */
int gn_axis_home(gn_dev *d, gn_err *e);
int gn_axis_move(gn_dev *d, double target, gn_err *e);
int gn_axis_set_limits(gn_dev *d, double vmax, double amax, gn_err *e);
int gn_axis_status_get(gn_dev *d, gn_axis_status *st, gn_err *e);
int gn_axis_stop(gn_dev *d, gn_err *e);
int gn_axis_move_profile(gn_dev *d, double t0, double dt, const double *pos, size_t n,
                         gn_err *e);
int gn_source_on(gn_dev *d, int on, gn_err *e);
int gn_source_power(gn_dev *d, double p, gn_err *e);
int gn_source_status_get(gn_dev *d, gn_source_status *st, gn_err *e);
int gn_shutter_open(gn_dev *d, int open, gn_err *e);
int gn_shutter_state(gn_dev *d, int *open, gn_err *e);
int gn_detector_configure(gn_dev *d, const gn_detector_cfg *cfg, gn_err *e);
int gn_detector_read(gn_dev *d, gn_reading *r, gn_err *e);
int gn_detector_stream_start(gn_dev *d, gn_err *e);
int gn_detector_stream_read(gn_dev *d, gn_reading *buf, size_t cap, size_t *n, gn_err *e);
int gn_detector_stream_stop(gn_dev *d, gn_err *e);
int gn_monitor_read(gn_dev *d, double *v, gn_err *e);

/* ---- transports (drivers/transport*.c) ------------------------------------------- */

/* A byte stream under the serial-style drivers, written once: TCP, a serial port through
 * libserialport, a tty through termios (ptys, which libserialport cannot open), or a
 * plain file descriptor (tests). Line framing, timeouts, pacing and reconnect live here,
 * not in the drivers. Timeouts are real (poll) seconds, whatever gn_clock the driver
 * runs on: a device's latency is physical. */
typedef enum {
    GN_TR_TCP = 0, /* host, port */
    GN_TR_SERIAL,  /* libserialport: path "/dev/ttyUSB0", or by USB id (usb_vid/pid/serial) */
    GN_TR_TTY,     /* termios on path (raw, baud): ptys and plain ttys */
    GN_TR_FD,      /* fd given by the caller; never reopened; closed only if own_fd */
} gn_tr_kind;

typedef struct gn_tr_cfg {
    gn_tr_kind kind;
    char host[64];
    int port;
    char path[160];
    int usb_vid, usb_pid; /* GN_TR_SERIAL without path: the port whose USB ids match */
    char usb_serial[64];  /* and serial number, when not empty */
    int baud;             /* default 9600 */
    int fd, own_fd;
    double timeout;       /* s to wait for a reply line or a read (default 1) */
    char eol[4];          /* line terminator written after commands and expected ("\n") */
    double pace;          /* s kept between the end of one write and the next (default 0) */
    int retries;          /* reconnects (TCP, serial, tty) after a lost link, per call
                             (default 2); 0: none */
} gn_tr_cfg;

/* Transport options of a device section: "port" is one of tcp:HOST:PORT,
 * serial:/dev/ttyUSB0, serial:usb:VID:PID[:SERIAL] (hex ids), tty:/path, fd:N; plus
 * "baud", "timeout", "eol" (lf, crlf, cr), "pace", "retries". eol_default is used when
 * "eol" is absent. A missing or malformed value is an error naming cfg->where and key. */
int gn_tr_cfg_from_dev(gn_tr_cfg *t, const gn_dev_config *cfg, const char *eol_default,
                       gn_err *e);

typedef struct gn_tr gn_tr;

/* Open (connect) the transport. who names it in every message (the serial drivers pass
 * the port, "tcp:127.0.0.1:5025"). A GN_TR_FD descriptor is switched to O_NONBLOCK. A
 * TCP peer that refuses the connection (nobody listening) is GN_ENOTFOUND, other
 * failures GN_EIO. */
int gn_tr_open(gn_tr **t, const gn_tr_cfg *c, const char *who, gn_err *e);
void gn_tr_close(gn_tr *t);
/* Close and open the link again (not for GN_TR_FD); any failure is GN_EIO (a refused
 * connection too: the link was there). */
int gn_tr_reconnect(gn_tr *t, gn_err *e);
/* Discard whatever input is pending (stale replies after a timeout). */
void gn_tr_flush_input(gn_tr *t);
/* Write all n bytes (honouring pace); GN_EIO on a lost link. */
int gn_tr_write(gn_tr *t, const void *buf, size_t n, gn_err *e);
/* Read what arrives: at least 1 byte, at most cap, within timeout s (< 0: the configured
 * one). Timeout → GN_EIO "timeout"; a closed link → GN_EIO "connection lost". */
int gn_tr_read(gn_tr *t, void *buf, size_t cap, size_t *got, double timeout, gn_err *e);
/* Write line + eol. */
int gn_tr_send_line(gn_tr *t, const char *line, gn_err *e);
/* Read one line up to eol (terminator stripped, NUL-terminated) within the timeout. A
 * line longer than cap − 1, bytes that are not printable ASCII or tab (garbage) →
 * GN_EFORMAT, and the rest of that line is discarded (waiting for its terminator at most
 * until the timeout); silence or a partial line at the timeout → GN_EIO "timeout (no
 * reply)" / "timeout (partial line 'XY')" (the partial bytes are dropped). */
int gn_tr_read_line(gn_tr *t, char *buf, size_t cap, gn_err *e);
/* One exchange: flush stale input, send cmd, read the reply line. A lost link is
 * reconnected and the exchange tried again up to retries times. */
int gn_tr_query(gn_tr *t, const char *cmd, char *reply, size_t cap, gn_err *e);
/* 1 once the link was found lost (EOF, reset, not connected) and not reconnected since:
 * tells a lost link from a timeout, both GN_EIO. */
int gn_tr_lost(const gn_tr *t);
/* Bytes written and read so far (benchmarks, transcripts). */
void gn_tr_counts(const gn_tr *t, unsigned long long *written, unsigned long long *read);

/* ---- recording and replay (drivers/record.c, drivers/replay.c) --------------------- */

/* One device exchange as the transcript keeps it: the clock time of the call, device
 * and operation names, the arguments and the results as compact JSON objects
 * ({"target":30} / {"position":29.99,"flags":2}), and the return code. */
typedef struct gn_xrec {
    double t;
    const char *device;
    const char *op;
    const char *request;  /* JSON object text */
    const char *response; /* JSON object text ("{}" when the op returns nothing) */
    int rc;               /* 0 or the GN_E* code; the error text is in response "error" */
    double t_end;         /* clock time the call returned (a replay on a virtual clock
                             makes the call take as long as it did) */
} gn_xrec;

/* Receives each exchange (called on the thread that made the call). Non-zero return
 * is ignored by the wrapper: recording never changes what the driver does. */
typedef void (*gn_xrec_fn)(void *ctx, const gn_xrec *r);

/* Put a recording wrapper around an open device: every op is passed to the driver,
 * then written to fn with its clock time (d's clock, clk). The device keeps its name;
 * its driver name becomes "record(INNER)" in messages. gn_dev_close closes both. */
int gn_record_wrap(gn_dev *d, gn_clock *clk, gn_xrec_fn fn, void *ctx, gn_err *e);

/* A transcript to replay: records in call order (all devices interleaved). */
typedef struct gn_replay gn_replay;
int gn_replay_new(gn_replay **r, gn_err *e);
/* Append one record (strings are copied). */
int gn_replay_add(gn_replay *r, const gn_xrec *x, gn_err *e);
void gn_replay_free(gn_replay *r);
/* The replay drivers ("replay-axis", ..., "replay-monitor", registry below; pass the
 * gn_replay as env): each op call takes the next record of its device, and must match
 * it — same op, same request — and returns the recorded response and code. A call that
 * does not match (or has no record left) is the divergence: the first one is kept,
 * and the call fails GN_ESTATE "replay diverged". */
const gn_registry *gn_replay_registry(void);
/* 1 and the first divergence in words ("step?: device det_axis1: op move_abs:
 * recorded {"target":30} at t=12.5, got {"target":31}") if any, else 0. */
int gn_replay_divergence(const gn_replay *r, char *buf, size_t n);
/* While held (hold = 1), replay devices answer the calls a core makes as it opens, before
 * the recorded run (axis status — with the device's first recorded status —, the safe
 * state), without consuming or checking records; hold = 0, just before the recorded plan
 * is submitted again, starts the matching. A new gn_replay is not held. */
void gn_replay_hold(gn_replay *r, int hold);
/* A start time "t0" in a request (move_profile) may differ from the recorded one by up to
 * s clock seconds (default 0: exact). For sessions recorded on a wall clock, where the
 * sequencer reads the time between calls; everything else must still be equal. */
void gn_replay_time_tolerance(gn_replay *r, double s);
/* Records not consumed (a sequencer that stopped early also diverges). */
size_t gn_replay_left(const gn_replay *r);

#endif
