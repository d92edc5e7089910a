/* dev_shutter.c — the "serial" shutter: a shutter controller (protocol shutter,
 * README.md). set_open sends OPEN or CLOSE and polls STATE? until it says so, bounded
 * by the link's timeout in real seconds (option stroke_timeout overrides); ERR? names
 * what went wrong. */
#include "serial_int.h"

#include <stdio.h>
#include <stdlib.h>

typedef struct shutter {
    gn_serd s;
    double stroke_timeout; /* real s for the state to follow a command */
} shutter;

static const char *const shutter_keys[] = {"stroke_timeout", NULL};

static int read_state(shutter *d, int *st, gn_err *e)
{
    char reply[64];
    int rc = gn_serd_query(&d->s, "STATE?", reply, sizeof reply, e);
    if (rc)
        return rc;
    *st = gn_serp_shutter_state(reply);
    if (*st < 0)
        return gn_err_set(e, GN_EFORMAT, "'STATE?': unexpected reply '%s'", reply);
    return 0;
}

/* The controller's error register ("" when clear). */
static int read_err(shutter *d, char *msg, size_t n, gn_err *e)
{
    char reply[160];
    int code;
    int rc = gn_serd_query(&d->s, "ERR?", reply, sizeof reply, e);
    if (rc)
        return rc;
    if (gn_serp_shutter_err(reply, &code, msg, n))
        return gn_err_set(e, GN_EFORMAT, "'ERR?': unexpected reply '%s'", reply);
    if (code == 0)
        msg[0] = '\0';
    return 0;
}

static int sh_set_open(void *dev, int open, gn_err *e)
{
    shutter *d = dev;
    const char *cmd = open ? "OPEN" : "CLOSE";
    int want = open ? GN_SERP_OPEN : GN_SERP_CLOSED, st = -1, rc;
    char msg[160];
    if ((rc = gn_serd_send(&d->s, cmd, e)))
        return rc;
    double deadline = gn_serd_mono() + d->stroke_timeout;
    for (;;) {
        if ((rc = read_state(d, &st, e)))
            return rc;
        if (st == want)
            break;
        if (gn_serd_mono() > deadline)
            break;
        gn_clock_sleep_until(d->s.clk, gn_clock_now(d->s.clk) + 0.005);
    }
    if ((rc = read_err(d, msg, sizeof msg, e)))
        return rc;
    if (msg[0])
        return gn_err_set(e, GN_EIO, "'%s': controller error: %s", cmd, msg);
    if (st != want)
        return gn_err_set(e, GN_EIO, "'%s': still %s after %g s", cmd,
                          st == GN_SERP_MOVING ? "MOVING" : (st ? "OPEN" : "CLOSED"),
                          d->stroke_timeout);
    return 0;
}

static int sh_state(void *dev, int *open, gn_err *e)
{
    shutter *d = dev;
    int st, rc = read_state(d, &st, e);
    if (rc)
        return rc;
    *open = st == GN_SERP_OPEN;
    return 0;
}

static void sh_close(void *dev)
{
    shutter *d = dev;
    if (!d)
        return;
    gn_serd_close(&d->s);
    free(d);
}

int gn_serd_shutter_open(const gn_dev_config *cfg, gn_clock *clk, void *env, void **dev, gn_err *e)
{
    (void)env;
    shutter *d = calloc(1, sizeof *d);
    if (!d)
        return gn_err_set(e, GN_ENOMEM, "out of memory");
    double link_timeout;
    int rc = gn_dev_opt_double(cfg, "timeout", 1.0, &link_timeout, e);
    if (!rc)
        rc = gn_dev_opt_double(cfg, "stroke_timeout", 5 * link_timeout, &d->stroke_timeout, e);
    if (!rc && !(d->stroke_timeout > 0))
        rc = gn_err_set(e, GN_ERANGE, "%s: stroke_timeout = %g: must be > 0",
                        cfg->where ? cfg->where : cfg->name, d->stroke_timeout);
    if (!rc)
        rc = gn_serd_open(&d->s, cfg, clk, "shutter", shutter_keys, e);
    int st;
    if (!rc)
        rc = read_state(d, &st, e);
    if (rc) {
        gn_serd_close(&d->s);
        free(d);
        return rc;
    }
    *dev = d;
    return 0;
}

const gn_shutter_ops gn_serd_shutter_ops = {
    .api_version = GN_DRV_API_VERSION,
    .set_open = sh_set_open,
    .state = sh_state,
    .close = sh_close,
};
