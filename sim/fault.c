/* fault.c — injected faults (config [fault.N]): each is armed from clock time `at` for
 * the device it names and fires on an operation with probability prob (drawn from the
 * world RNG, so runs repeat exactly), once or every time. Link faults turn into the errors
 * a real driver would see: a timeout, a garbled reply, a device that has gone. */
#include "sim_int.h"

#include <stdio.h>
#include <string.h>

int gn_simi_gone(const gn_sim_world *w, const char *dev)
{
    for (int k = 0; k < w->ngone; k++)
        if (strcmp(w->gone[k], dev) == 0)
            return 1;
    return 0;
}

gn_fault_kind gn_simi_fault_fire(gn_sim_world *w, const char *dev, unsigned mask, double t)
{
    for (int k = 0; k < w->cfg.nfaults; k++) {
        const gn_sim_fault *f = &w->cfg.faults[k];
        if (w->fault_spent[k] || !(mask & GN_SIMI_F(f->kind)) || t < f->at)
            continue;
        if (f->device[0] && strcmp(f->device, dev) != 0)
            continue;
        if (f->prob < 1 && !(gn_simi_rng_uniform(&w->rng) < f->prob))
            continue;
        if (f->once)
            w->fault_spent[k] = 1;
        return f->kind;
    }
    return GN_FAULT_NONE;
}

/* A few bytes of line noise, escaped for the message. */
static void garble(gn_sim_world *w, char *out, size_t n)
{
    size_t at = 0;
    out[0] = '\0';
    for (int k = 0; k < 6 && at + 5 < n; k++) {
        unsigned c = (unsigned)(gn_simi_rng_next(&w->rng) >> 56);
        int len = (c >= 0x20 && c < 0x7f && c != '"' && c != '\\')
                      ? snprintf(out + at, n - at, "%c", (char)c)
                      : snprintf(out + at, n - at, "\\x%02x", c);
        at += (size_t)len;
    }
}

int gn_simi_fault_link(gn_sim_world *w, const char *dev, unsigned mask, double timeout,
                       int *went_gone, gn_err *e)
{
    if (went_gone)
        *went_gone = 0;
    if (gn_simi_gone(w, dev))
        return gn_err_set(e, GN_EIO, "device gone (no response since it was unplugged)");
    double now = gn_clock_now(w->clk);
    gn_fault_kind k = gn_simi_fault_fire(w, dev, mask & GN_SIMI_F_LINK, now);
    switch (k) {
    case GN_FAULT_TIMEOUT:
        gn_clock_sleep_until(w->clk, now + timeout);
        return gn_err_set(e, GN_EIO, "timeout after %g s waiting for a reply", timeout);
    case GN_FAULT_GARBAGE: {
        char junk[40];
        garble(w, junk, sizeof junk);
        return gn_err_set(e, GN_EFORMAT, "garbled reply \"%s\"", junk);
    }
    case GN_FAULT_GONE:
        if (w->ngone < GN_SIM_MAX_FAULTS)
            snprintf(w->gone[w->ngone++], GN_SIMI_NAME, "%s", dev);
        if (went_gone)
            *went_gone = 1;
        return gn_err_set(e, GN_EIO, "device gone (unplugged)");
    default: return 0;
    }
}
