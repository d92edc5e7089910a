/* dev_lamp.c — the "serial" source: a SCPI-style lamp supply (protocol scpi-lamp,
 * README.md). Settings are followed by SYST:ERR? so a refused value is an error naming
 * the command and the supply's message; status combines OUTP? (on), STAT:LAMP? (warm,
 * fault, standby) and MEAS:CURR? / current_nominal (relative output). */
#include "serial_int.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct lamp {
    gn_serd s;
    double nominal; /* A at relative power 1 */
    int on;         /* last known output state */
    double t_on;    /* clock time it was seen switched on */
} lamp;

static const char *const lamp_keys[] = {"current_nominal", NULL};

/* After a setting: the error queue must be empty. Reads at most 8 entries, reports the
 * first error with the command that caused it. */
static int check_err(lamp *l, const char *cmd, gn_err *e)
{
    int first = 0;
    char first_msg[160] = "";
    for (int k = 0; k < 8; k++) {
        char reply[200], msg[160];
        int code;
        int rc = gn_serd_query(&l->s, "SYST:ERR?", reply, sizeof reply, e);
        if (rc)
            return rc;
        if (gn_serp_scpi_error(reply, &code, msg, sizeof msg))
            return gn_err_set(e, GN_EFORMAT, "'SYST:ERR?' after '%s': unexpected reply '%s'", cmd,
                              reply);
        if (code == 0)
            break;
        if (!first) {
            first = code;
            snprintf(first_msg, sizeof first_msg, "%s", msg);
        }
    }
    if (first)
        return gn_err_set(e, GN_EIO, "'%s': instrument error %d,\"%s\"", cmd, first, first_msg);
    return 0;
}

static int setting(lamp *l, const char *cmd, gn_err *e)
{
    int rc = gn_serd_send(&l->s, cmd, e);
    return rc ? rc : check_err(l, cmd, e);
}

static int lamp_set_on(void *dev, int on, gn_err *e)
{
    lamp *l = dev;
    int rc = setting(l, on ? "OUTP ON" : "OUTP OFF", e);
    if (rc)
        return rc;
    if (on && !l->on)
        l->t_on = gn_clock_now(l->s.clk);
    l->on = on;
    return 0;
}

/* The supply decides the upper limit (its error queue reports it); only values that
 * cannot be a current are refused here. */
static int lamp_set_power(void *dev, double p, gn_err *e)
{
    lamp *l = dev;
    if (!(p > 0) || !isfinite(p))
        return gn_err_set(e, GN_ERANGE, "power %g: must be > 0", p);
    char cmd[64];
    gn_serp_scpi_curr(cmd, sizeof cmd, p * l->nominal);
    return setting(l, cmd, e);
}

static int lamp_status(void *dev, gn_source_status *st, gn_err *e)
{
    lamp *l = dev;
    char reply[128];
    int on, rc;
    unsigned flags;
    double amps;
    if ((rc = gn_serd_query(&l->s, "OUTP?", reply, sizeof reply, e)))
        return rc;
    if (gn_serp_scpi_bool(reply, &on))
        return gn_err_set(e, GN_EFORMAT, "'OUTP?': unexpected reply '%s'", reply);
    if ((rc = gn_serd_query(&l->s, "STAT:LAMP?", reply, sizeof reply, e)))
        return rc;
    if (gn_serp_lamp_flags(reply, &flags))
        return gn_err_set(e, GN_EFORMAT, "'STAT:LAMP?': unexpected reply '%s'", reply);
    if ((rc = gn_serd_number(&l->s, "MEAS:CURR?", &amps, e)))
        return rc;
    double now = gn_clock_now(l->s.clk);
    if (on && !l->on)
        l->t_on = now; /* switched on behind our back (or before we opened) */
    l->on = on;
    st->flags = (flags & ~(unsigned)GN_SOURCE_ON) | (on ? GN_SOURCE_ON : 0);
    st->power = amps / l->nominal;
    st->on_for = on ? now - l->t_on : 0;
    return 0;
}

static void lamp_close(void *dev)
{
    lamp *l = dev;
    if (!l)
        return;
    gn_serd_close(&l->s);
    free(l);
}

int gn_serd_lamp_open(const gn_dev_config *cfg, gn_clock *clk, void *env, void **dev, gn_err *e)
{
    (void)env;
    lamp *l = calloc(1, sizeof *l);
    if (!l)
        return gn_err_set(e, GN_ENOMEM, "out of memory");
    int rc = gn_dev_opt_double(cfg, "current_nominal", 8.0, &l->nominal, e);
    if (!rc && !(l->nominal > 0 && l->nominal <= 1000))
        rc = gn_err_set(e, GN_ERANGE, "%s: current_nominal = %g: expected (0, 1000] A",
                        cfg->where ? cfg->where : cfg->name, l->nominal);
    if (!rc)
        rc = gn_serd_open(&l->s, cfg, clk, "scpi-lamp", lamp_keys, e);
    char idn[200];
    if (!rc)
        rc = gn_serd_query(&l->s, "*IDN?", idn, sizeof idn, e);
    if (rc) {
        gn_serd_close(&l->s);
        free(l);
        return rc;
    }
    *dev = l;
    return 0;
}

const gn_source_ops gn_serd_lamp_ops = {
    .api_version = GN_DRV_API_VERSION,
    .set_on = lamp_set_on,
    .set_power = lamp_set_power,
    .status = lamp_status,
    .close = lamp_close,
};
