/* dev_common.c — what every serial device does the same way: strict options (the link
 * keys, protocol, the class's own keys), opening the transport, and queries whose
 * errors name the command and what came back. */
#include "serial_int.h"
#include "../transport_int.h"

#include <stdio.h>
#include <string.h>

static const char *const link_keys[] = {"port", "protocol", "baud",    "timeout",
                                        "eol",  "pace",     "retries", NULL};

static int known(const char *key, const char *const *list)
{
    for (size_t k = 0; list && list[k]; k++)
        if (strcmp(list[k], key) == 0)
            return 1;
    return 0;
}

int gn_serd_open(gn_serd *d, const gn_dev_config *cfg, gn_clock *clk, const char *want,
                 const char *const *extra, gn_err *e)
{
    memset(d, 0, sizeof *d);
    const char *w = cfg->where ? cfg->where : cfg->name;
    for (size_t k = 0; k < cfg->nopts; k++)
        if (!known(cfg->opts[k].key, link_keys) && !known(cfg->opts[k].key, extra))
            return gn_err_set(e, GN_EINVAL, "%s: unknown option '%s'", w, cfg->opts[k].key);
    const char *proto = gn_dev_opt_get(cfg, "protocol");
    if (proto && strcmp(proto, want) != 0)
        return gn_err_set(e, GN_EINVAL, "%s: protocol = '%s': this device class speaks '%s'", w,
                          proto, want);
    gn_tr_cfg tc;
    int rc = gn_tr_cfg_from_dev(&tc, cfg, "lf", e);
    if (rc)
        return rc;
    snprintf(d->name, sizeof d->name, "%s", cfg->name);
    snprintf(d->port, sizeof d->port, "%s", gn_dev_opt_get(cfg, "port"));
    d->clk = clk;
    return gn_tr_open(&d->tr, &tc, d->port, e);
}

void gn_serd_close(gn_serd *d)
{
    gn_tr_close(d->tr);
    d->tr = NULL;
}

int gn_serd_query(gn_serd *d, const char *cmd, char *reply, size_t cap, gn_err *e)
{
    return gn_tr_query(d->tr, cmd, reply, cap, e);
}

int gn_serd_send(gn_serd *d, const char *cmd, gn_err *e)
{
    gn_err in;
    gn_err_clear(&in);
    int rc = gn_tr_send_line(d->tr, cmd, &in);
    if (rc && gn_tr_reconnect(d->tr, NULL) == 0) { /* a lost link: once more */
        gn_err_clear(&in);
        rc = gn_tr_send_line(d->tr, cmd, &in);
    }
    return rc ? gn_err_set(e, rc, "'%s': %s", cmd, in.msg) : 0;
}

int gn_serd_number(gn_serd *d, const char *cmd, double *v, gn_err *e)
{
    char reply[128];
    int rc = gn_serd_query(d, cmd, reply, sizeof reply, e);
    if (rc)
        return rc;
    if (gn_serp_number(reply, v))
        return gn_err_set(e, GN_EFORMAT, "'%s': unexpected reply '%s' (a number expected)", cmd,
                          reply);
    return 0;
}

double gn_serd_mono(void)
{
    return gn_tri_mono();
}
