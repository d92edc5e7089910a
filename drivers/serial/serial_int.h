/* serial_int.h — private to drivers/serial/: the pure protocol functions (command
 * formatting, reply parsing; protocol_*.c, unit-tested on their own) and the per-class
 * device code (dev_*.c) that api.c's gn_driver structs point to. */
#ifndef GN_SERIAL_INT_H
#define GN_SERIAL_INT_H

#include "drivers.h"

#include <stddef.h>

/* ---- shared reply parsing (protocol.c) ---- */

/* The whole reply is one finite number (surrounding blanks allowed): 0, else -1. */
int gn_serp_number(const char *reply, double *v);
/* The whole reply is one integer: 0, else -1. */
int gn_serp_int(const char *reply, long *v);

/* ---- SCPI lamp supply (protocol_scpi.c) ---- */

/* SYST:ERR? reply `<code>,"<message>"`: code and the message without quotes. -1 if it is
 * not of that form. */
int gn_serp_scpi_error(const char *reply, int *code, char *msg, size_t n);
/* OUTP? reply: "1"/"0"/"ON"/"OFF" → *on. -1 otherwise. */
int gn_serp_scpi_bool(const char *reply, int *on);
/* STAT:LAMP? reply: comma-separated flags from OFF, ON, WARM, FAULT, STANDBY → GN_SOURCE_*
 * bits (OFF is 0). -1 on an unknown or empty token. */
int gn_serp_lamp_flags(const char *reply, unsigned *flags);
/* "CURR <amps>" with enough digits (mA resolution and below). */
void gn_serp_scpi_curr(char *buf, size_t n, double amps);

/* ---- shutter controller (protocol_shutter.c) ---- */

enum { GN_SERP_CLOSED = 0, GN_SERP_OPEN = 1, GN_SERP_MOVING = 2 };
/* STATE? reply OPEN | CLOSED | MOVING → GN_SERP_*; -1 otherwise. */
int gn_serp_shutter_state(const char *reply);
/* ERR? reply: "0" → *code 0; "<code>,<text>" → code and text. -1 otherwise. */
int gn_serp_shutter_err(const char *reply, int *code, char *msg, size_t n);

/* ---- SR830-style lock-in (protocol_sr830.c) ---- */

#define GN_SERP_OFLT_N 20          /* time constants 10 µs … 30 ks */
#define GN_SERP_SRAT_N 14          /* buffer rates 62.5 mHz … 512 Hz */
#define GN_SERP_SR830_BUFPTS 16383 /* buffer size; it stops filling when full */
/* Time constant of OFLT index i: 10 µs, 30 µs, 100 µs, … (1-3-10 steps). */
double gn_serp_sr830_tc(int i);
/* The smallest time constant index whose tc ≥ integ (the last one if none). */
int gn_serp_sr830_oflt(double integ);
/* Buffer rate of SRAT index i: 2^(i−4) Hz. */
double gn_serp_sr830_rate(int i);
/* The index of the highest rate ≤ rate_hz (index 0 if rate_hz is below 62.5 mHz). */
int gn_serp_sr830_srat(double rate_hz);
/* TRCA? reply: comma-separated numbers (a trailing comma allowed) into v[0..cap): count
 * in *n. -1 on a malformed field or more than cap values. */
int gn_serp_sr830_values(const char *reply, double *v, size_t cap, size_t *n);
/* LIAS? bits meaning overload: input (bit 0), filter (bit 1), output (bit 2). */
#define GN_SERP_LIAS_OVERLOAD 0x7

/* ---- devices (dev_*.c) ---- */

/* What every serial device holds: the link, its name for messages, the clock. */
typedef struct gn_serd {
    gn_tr *tr;
    gn_clock *clk;
    char name[48];
    char port[200];
} gn_serd;

/* Parse the common options (port, protocol = want (the class's only protocol), link
 * options) and the class's own keys (extra, NULL-terminated; unknown keys are errors
 * naming the section and key), then open the link. eol defaults to lf. */
int gn_serd_open(gn_serd *d, const gn_dev_config *cfg, gn_clock *clk, const char *want,
                 const char *const *extra, gn_err *e);
void gn_serd_close(gn_serd *d);
/* A query whose reply must satisfy parse (0); else an error naming command and reply. */
int gn_serd_query(gn_serd *d, const char *cmd, char *reply, size_t cap, gn_err *e);
/* A command without reply. */
int gn_serd_send(gn_serd *d, const char *cmd, gn_err *e);
/* Query returning one number; "'CMD': unexpected reply 'X'" otherwise. */
int gn_serd_number(gn_serd *d, const char *cmd, double *v, gn_err *e);
/* Real seconds (CLOCK_MONOTONIC): deadlines of physical waits. */
double gn_serd_mono(void);

extern const gn_source_ops gn_serd_lamp_ops;
extern const gn_shutter_ops gn_serd_shutter_ops;
extern const gn_detector_ops gn_serd_lockin_ops;
extern const gn_monitor_ops gn_serd_monitor_ops;
int gn_serd_lamp_open(const gn_dev_config *cfg, gn_clock *clk, void *env, void **dev, gn_err *e);
int gn_serd_shutter_open(const gn_dev_config *cfg, gn_clock *clk, void *env, void **dev, gn_err *e);
int gn_serd_lockin_open(const gn_dev_config *cfg, gn_clock *clk, void *env, void **dev, gn_err *e);
int gn_serd_monitor_open(const gn_dev_config *cfg, gn_clock *clk, void *env, void **dev, gn_err *e);

#endif
