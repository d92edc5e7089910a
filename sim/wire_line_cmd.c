/* wire_line_cmd.c — the command sets of the line-protocol simulators (documented in
 * drivers/serial/README.md), answered from the hub's sim devices under gn_wire_lock:
 * scpi-lamp over sim-source (nominal 8 A at relative power 1, 12 V), shutter over
 * sim-shutter (MOVING while the world's transmission is between 0 and 1), sr830 over
 * sim-detector (stop-and-go OUTP? 3, buffer filled from the sim stream as SPTS? is
 * polled) or sim-monitor (OUTP? 3 only). */
#include "wire_line_int.h"

#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#define LAMP_NOMINAL_A 8.0
#define LAMP_VOLT_V 12.0

int gn_wl_proto(const char *name)
{
    if (!name)
        return -1;
    if (strcmp(name, "scpi-lamp") == 0)
        return GN_WL_SCPI;
    if (strcmp(name, "shutter") == 0)
        return GN_WL_SHUTTER;
    if (strcmp(name, "sr830") == 0)
        return GN_WL_SR830;
    return -1;
}

int gn_wl_state_init(gn_wl_state *st, gn_wire *w, const char *device, int proto, gn_err *e)
{
    memset(st, 0, sizeof *st);
    st->proto = proto;
    st->w = w;
    snprintf(st->device, sizeof st->device, "%s", device);
    gn_wire_lock(w);
    gn_dev *d = gn_wire_device(w, device);
    gn_dev_class cls = d && d->drv ? d->drv->cls : GN_DEV_NCLASSES;
    gn_wire_unlock(w);
    int ok = (proto == GN_WL_SCPI && cls == GN_DEV_SOURCE) ||
             (proto == GN_WL_SHUTTER && cls == GN_DEV_SHUTTER) ||
             (proto == GN_WL_SR830 && (cls == GN_DEV_DETECTOR || cls == GN_DEV_MONITOR));
    if (!ok)
        return gn_err_set(e, GN_EINVAL,
                          "line simulator: no sim device '%s' of the class "
                          "this protocol serves",
                          device);
    const gn_sim_config *c = gn_sim_world_config(gn_wire_world(w));
    st->sens = c->model.det.ngains > 3 ? 3 : 0;
    st->oflt = 6;  /* 10 ms */
    st->srat = 10; /* 64 Hz */
    if (proto == GN_WL_SR830 && cls == GN_DEV_DETECTOR) {
        st->pts = malloc(GN_WL_BUFPTS * sizeof *st->pts);
        if (!st->pts)
            return gn_err_set(e, GN_ENOMEM, "line simulator: out of memory");
    }
    return 0;
}

void gn_wl_state_free(gn_wl_state *st)
{
    free(st->pts);
    st->pts = NULL;
}

/* ---- scpi-lamp ---- */

static const char *scpi_text(int code)
{
    switch (code) {
    case -104: return "Data type error";
    case -113: return "Undefined header";
    case -222: return "Data out of range";
    case -300: return "Device-specific error";
    case -350: return "Queue overflow";
    default: return "Error";
    }
}

static void scpi_push(gn_wl_state *st, int code)
{
    if (st->nerr < GN_WL_ERRQ)
        st->errq[st->nerr++] = code;
    else
        st->errq[GN_WL_ERRQ - 1] = -350;
}

/* A whole-string number after the header, or -1. */
static int arg_number(const char *s, double *v)
{
    char *end;
    while (*s == ' ')
        s++;
    double x = strtod(s, &end);
    while (*end == ' ')
        end++;
    if (end == s || *end || !isfinite(x))
        return -1;
    *v = x;
    return 0;
}

static void scpi(gn_wl_state *st, const char *cmd, const char *arg, char *out, size_t cap, int *has)
{
    gn_dev *d = gn_wire_device(st->w, st->device);
    gn_err e;
    gn_err_clear(&e);
    gn_source_status s;
    double x;
    *has = 1;
    if (strcmp(cmd, "*IDN?") == 0) {
        snprintf(out, cap, "GONIO,SIM-LAMP-SUPPLY,SIM0001,1.0");
    } else if (strcmp(cmd, "SYST:ERR?") == 0) {
        int code = 0;
        if (st->nerr) {
            code = st->errq[0];
            memmove(st->errq, st->errq + 1, (size_t)(--st->nerr) * sizeof st->errq[0]);
        }
        snprintf(out, cap, "%d,\"%s\"", code, code ? scpi_text(code) : "No error");
    } else if (strcmp(cmd, "CURR") == 0) {
        *has = 0;
        if (arg_number(arg, &x))
            scpi_push(st, -104);
        else if (!(x > 0 && x <= LAMP_NOMINAL_A))
            scpi_push(st, -222);
        else if (gn_source_power(d, x / LAMP_NOMINAL_A, &e))
            scpi_push(st, -300);
        else
            st->curr_set = x;
    } else if (strcmp(cmd, "CURR?") == 0) {
        snprintf(out, cap, "%.6g", st->curr_set);
    } else if (strcmp(cmd, "OUTP") == 0) {
        *has = 0;
        int on = strcasecmp(arg, "ON") == 0 || strcmp(arg, "1") == 0;
        int off = strcasecmp(arg, "OFF") == 0 || strcmp(arg, "0") == 0;
        if (!on && !off)
            scpi_push(st, -104);
        else if (gn_source_on(d, on, &e))
            scpi_push(st, -300);
    } else if (strcmp(cmd, "OUTP?") == 0 || strcmp(cmd, "STAT:LAMP?") == 0 ||
               strcmp(cmd, "MEAS:CURR?") == 0 || strcmp(cmd, "MEAS:VOLT?") == 0) {
        if (gn_source_status_get(d, &s, &e)) {
            *has = 0; /* the supply lost its lamp controller: silence */
            scpi_push(st, -300);
        } else if (cmd[0] == 'O') {
            snprintf(out, cap, "%d", (s.flags & GN_SOURCE_ON) ? 1 : 0);
        } else if (cmd[0] == 'S') {
            size_t k = (size_t)snprintf(out, cap, "%s", (s.flags & GN_SOURCE_ON) ? "ON" : "OFF");
            if (s.flags & GN_SOURCE_WARM)
                k += (size_t)snprintf(out + k, cap - k, ",WARM");
            if (s.flags & GN_SOURCE_FAULT)
                k += (size_t)snprintf(out + k, cap - k, ",FAULT");
            if (s.flags & GN_SOURCE_STANDBY)
                snprintf(out + k, cap - k, ",STANDBY");
        } else {
            double scale = strcmp(cmd, "MEAS:CURR?") == 0 ? LAMP_NOMINAL_A : LAMP_VOLT_V;
            snprintf(out, cap, "%.6f", s.power * scale);
        }
    } else {
        *has = 0;
        scpi_push(st, -113);
    }
}

/* ---- shutter ---- */

static void shutter(gn_wl_state *st, const char *cmd, char *out, size_t cap, int *has)
{
    gn_dev *d = gn_wire_device(st->w, st->device);
    gn_err e;
    gn_err_clear(&e);
    *has = 1;
    if (strcmp(cmd, "OPEN") == 0 || strcmp(cmd, "CLOSE") == 0) {
        *has = 0;
        if (gn_shutter_open(d, cmd[0] == 'O', &e))
            snprintf(st->sh_err, sizeof st->sh_err, "%.120s", e.msg);
    } else if (strcmp(cmd, "STATE?") == 0) {
        double tr =
            gn_sim_shutter_transmission(gn_wire_world(st->w), gn_clock_now(gn_wire_clock(st->w)));
        snprintf(out, cap, "%s", tr <= 0 ? "CLOSED" : (tr >= 1 ? "OPEN" : "MOVING"));
    } else if (strcmp(cmd, "ERR?") == 0) {
        if (st->sh_err[0])
            snprintf(out, cap, "1,%s", st->sh_err);
        else
            snprintf(out, cap, "0");
        st->sh_err[0] = '\0';
    } else if (strcmp(cmd, "*IDN?") == 0) {
        snprintf(out, cap, "GONIO,SIM-SHUTTER,SIM0002,1.0");
    } else {
        snprintf(out, cap, "ERR unknown command '%.60s'", cmd);
    }
}

/* ---- sr830 ---- */

static double tc_of(int i)
{
    static const double tc[20] = {1e-5, 3e-5, 1e-4, 3e-4, 1e-3, 3e-3, 1e-2, 3e-2, 0.1, 0.3,
                                  1,    3,    10,   30,   100,  300,  1e3,  3e3,  1e4, 3e4};
    return tc[i];
}

static double rate_of(int i)
{
    return 0.0625 * (double)(1 << i);
}

/* Pull the readings the sim stream has completed into the buffer. */
static int drain(gn_wl_state *st, gn_dev *d, gn_err *e)
{
    gn_reading r[256];
    size_t n;
    do {
        int rc = gn_detector_stream_read(d, r, 256, &n, e);
        if (rc)
            return rc;
        for (size_t k = 0; k < n; k++) {
            if (r[k].flags & GN_READ_SATURATED)
                st->overload = 1;
            if (st->npts < GN_WL_BUFPTS)
                st->pts[st->npts++] = r[k].value;
        }
    } while (n == 256);
    return 0;
}

/* An integer parameter in [0, hi), or -1. */
static int arg_index(const char *arg, int hi)
{
    double x;
    if (arg_number(arg, &x) || x != floor(x) || x < 0 || x >= hi)
        return -1;
    return (int)x;
}

static void sr830(gn_wl_state *st, const char *cmd, const char *arg, char *out, size_t cap,
                  int *has)
{
    gn_dev *d = gn_wire_device(st->w, st->device);
    int det = d->drv->cls == GN_DEV_DETECTOR;
    const gn_sim_config *c = gn_sim_world_config(gn_wire_world(st->w));
    gn_err e;
    gn_err_clear(&e);
    int i;
    *has = 1;
    if (strcmp(cmd, "*IDN?") == 0) {
        snprintf(out, cap, "GONIO,SIM-LOCKIN,SIM0003,1.07");
    } else if (strcmp(cmd, "SENS") == 0 || strcmp(cmd, "OFLT") == 0 || strcmp(cmd, "SRAT") == 0) {
        int hi = cmd[1] == 'E' ? c->model.det.ngains : (cmd[1] == 'F' ? 20 : 14);
        int *field = cmd[1] == 'E' ? &st->sens : (cmd[1] == 'F' ? &st->oflt : &st->srat);
        if ((i = arg_index(arg, hi)) < 0 || st->streaming) {
            snprintf(out, cap, "ERR %s: bad parameter '%.40s'%s", cmd, arg,
                     st->streaming ? " (streaming)" : "");
        } else {
            *field = i;
            *has = 0;
        }
    } else if (strcmp(cmd, "SENS?") == 0) {
        snprintf(out, cap, "%d", st->sens);
    } else if (strcmp(cmd, "OFLT?") == 0) {
        snprintf(out, cap, "%d", st->oflt);
    } else if (strcmp(cmd, "SRAT?") == 0) {
        snprintf(out, cap, "%d", st->srat);
    } else if (strcmp(cmd, "OUTP?") == 0) {
        double v = 0;
        int which = arg_index(arg, 5);
        gn_reading r;
        gn_detector_cfg dc = {st->sens, tc_of(st->oflt), rate_of(st->srat)};
        if (which < 1) {
            snprintf(out, cap, "ERR OUTP?: bad parameter '%.40s'", arg);
            return;
        }
        if (det && !st->streaming) {
            if (gn_detector_configure(d, &dc, &e) || gn_detector_read(d, &r, &e)) {
                *has = 0;
                return;
            }
            v = r.value;
            if (r.flags & GN_READ_SATURATED)
                st->overload = 1;
        } else if (!det && gn_monitor_read(d, &v, &e)) {
            *has = 0;
            return;
        }
        snprintf(out, cap, "%.7g", which == 2 || which == 4 ? 0.0 : v); /* X = R, Y = θ = 0 */
    } else if (strcmp(cmd, "LIAS?") == 0) {
        snprintf(out, cap, "%d", st->overload ? 4 : 0);
        st->overload = 0;
    } else if (det && strcmp(cmd, "REST") == 0) {
        *has = 0;
        if (st->streaming)
            gn_detector_stream_stop(d, &e);
        st->streaming = 0;
        st->npts = 0;
    } else if (det && strcmp(cmd, "STRT") == 0) {
        double rate = rate_of(st->srat), tc = tc_of(st->oflt);
        gn_detector_cfg dc = {st->sens, tc < 1 / rate ? tc : 1 / rate, rate};
        *has = 0;
        if (!st->streaming && !gn_detector_configure(d, &dc, &e) &&
            !gn_detector_stream_start(d, &e))
            st->streaming = 1;
    } else if (det && strcmp(cmd, "PAUS") == 0) {
        *has = 0;
        if (st->streaming) {
            drain(st, d, &e);
            gn_detector_stream_stop(d, &e);
            gn_err_clear(&e);
            drain(st, d, &e); /* what completed up to the stop */
        }
        st->streaming = 0;
    } else if (det && strcmp(cmd, "SPTS?") == 0) {
        if (st->streaming && drain(st, d, &e)) {
            *has = 0;
            return;
        }
        snprintf(out, cap, "%zu", st->npts);
    } else if (det && strcmp(cmd, "TRCA?") == 0) {
        long ch, j, n;
        char tail;
        if (sscanf(arg, "%ld,%ld,%ld%c", &ch, &j, &n, &tail) != 3 || ch < 1 || ch > 2 || j < 0 ||
            n < 1 || n > GN_WL_TRCA_MAX || (size_t)(j + n) > st->npts) {
            snprintf(out, cap, "ERR TRCA?: bad range '%.40s' (%zu points)", arg, st->npts);
            return;
        }
        size_t k = 0;
        for (long q = 0; q < n && k + 20 < cap; q++)
            k += (size_t)snprintf(out + k, cap - k, "%s%.6e", q ? "," : "", st->pts[j + q]);
    } else {
        snprintf(out, cap, "ERR unknown command '%.60s'", cmd);
    }
}

void gn_wl_handle(gn_wl_state *st, const char *line, char *out, size_t cap, int *has_reply)
{
    char cmd[64];
    size_t k = 0;
    while (*line == ' ')
        line++;
    for (; line[k] && line[k] != ' ' && k + 1 < sizeof cmd; k++)
        cmd[k] = (char)toupper((unsigned char)line[k]);
    cmd[k] = '\0';
    const char *arg = line + k;
    while (*arg == ' ')
        arg++;
    out[0] = '\0';
    gn_wire_lock(st->w);
    switch (st->proto) {
    case GN_WL_SCPI: scpi(st, cmd, arg, out, cap, has_reply); break;
    case GN_WL_SHUTTER: shutter(st, cmd, out, cap, has_reply); break;
    default: sr830(st, cmd, arg, out, cap, has_reply); break;
    }
    gn_wire_unlock(st->w);
}
