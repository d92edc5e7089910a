/* test_record.c — the recording wrapper and the replay drivers (drivers/record.c,
 * replay.c). One scripted sequence of ops over every device class, with two injected sim
 * faults (a timeout on det_axis1, a garbled detector reply), is run three times:
 *   A: on sim devices wrapped by gn_record_wrap (the records are captured);
 *   B: on an identically seeded second world's devices, called directly — the reference;
 *   R: on replay devices fed A's records.
 * Checks: A's outputs equal B's bit for bit (recording changes nothing); every record
 * equals what the test expects by hand — device, op, the request text typed here, the
 * call's clock time, rc, and response fields equal to B's outputs (parsed with jansson
 * here); R's outputs equal A's bit for bit with nothing left and no divergence, and the
 * recorded errors come back with their codes and texts. Then the divergences (a changed
 * argument, a skipped op, an extra op, an early stop) with device, op and record time in
 * the text, and garbled records (truncated or byte-flipped JSON, wrong field types, more
 * readings than cap) refused or failed GN_EFORMAT without a crash. Virtual clock. */
#include "sim/simtest.h"

#include <jansson.h>
#include <math.h>
#include <stdint.h>

/* ---- captured records ---- */

typedef struct caprec {
    double t;
    char device[48], op[32];
    char *request, *response;
    int rc;
} caprec;

typedef struct capture {
    caprec v[128];
    size_t n;
} capture;

static char *sdup(const char *s)
{
    char *d = malloc(strlen(s) + 1);
    strcpy(d, s);
    return d;
}

static void on_rec(void *ctx, const gn_xrec *x)
{
    capture *c = ctx;
    if (c->n == 128)
        return;
    caprec *r = &c->v[c->n++];
    r->t = x->t;
    snprintf(r->device, sizeof r->device, "%s", x->device);
    snprintf(r->op, sizeof r->op, "%s", x->op);
    r->request = sdup(x->request);
    r->response = sdup(x->response);
    r->rc = x->rc;
}

static void capture_free(capture *c)
{
    for (size_t k = 0; k < c->n; k++) {
        free(c->v[k].request);
        free(c->v[k].response);
    }
    c->n = 0;
}

static gn_xrec as_xrec(const caprec *r)
{
    gn_xrec x = {r->t, r->device, r->op, r->request, r->response, r->rc, r->t};
    return x;
}

/* ---- the script ---- */

enum { K_NONE, K_AXST, K_SRCST, K_OPEN, K_READ, K_READS, K_VALUE };

typedef struct call {
    const char *dev, *op;
    char req[256]; /* the request text expected in the record, written by hand */
    double t;
    int rc;
    char msg[GN_ERR_MSG_MAX];
    int kind;
    gn_axis_status ax;
    gn_source_status src;
    int open;
    gn_reading rd;
    size_t nrds;
    double value;
} call;

typedef struct outs {
    call c[64];
    int n;
    gn_reading sbuf[256];
} outs;

typedef struct rig {
    gn_clock *clk;
    gn_dev ax[GN_NAXES], src, sh, det, mon;
} rig;

static call *begin(outs *o, rig *g, const char *dev, const char *op, const char *req)
{
    call *c = &o->c[o->n++];
    memset(c, 0, sizeof *c);
    c->dev = dev;
    c->op = op;
    snprintf(c->req, sizeof c->req, "%s", req);
    c->t = gn_clock_now(g->clk);
    return c;
}

static int end(call *c, int rc, gn_err *e, int kind)
{
    c->rc = rc;
    c->kind = rc ? K_NONE : kind;
    snprintf(c->msg, sizeof c->msg, "%s", rc ? e->msg : "");
    gn_err_clear(e);
    return rc;
}

/* jansson's text for a real at 17 digits: %.17g, with ".0" when it looks like an integer. */
static void fmt17(char *buf, size_t n, double v)
{
    snprintf(buf, n, "%.17g", v);
    if (!strpbrk(buf, ".eE"))
        snprintf(buf + strlen(buf), n - strlen(buf), ".0");
}

enum { V_NORMAL, V_MOVE31, V_SKIP, V_EXTRA, V_EARLY, V_EXTRA_MID };

static void script(rig *g, outs *o, int variant)
{
    gn_err e;
    gn_err_clear(&e);
    memset(o, 0, sizeof *o);
    gn_dev *ax = &g->ax[GN_AX_DET1];
    call *c;

    c = begin(o, g, "det_axis1", "set_limits", "{\"vmax\":20.0,\"amax\":40.0}");
    end(c, gn_axis_set_limits(ax, 20, 40, &e), &e, K_NONE);
    if (variant == V_EXTRA_MID) {
        c = begin(o, g, "det_axis1", "stop", "{}");
        end(c, gn_axis_stop(ax, &e), &e, K_NONE);
    }
    c = begin(o, g, "det_axis1", "move_abs",
              variant == V_MOVE31 ? "{\"target\":31.0}" : "{\"target\":30.0}");
    end(c, gn_axis_move(ax, variant == V_MOVE31 ? 31 : 30, &e), &e, K_NONE);
    c = begin(o, g, "det_axis1", "status", "{}");
    if (!end(c, gn_axis_status_get(ax, &c->ax, &e), &e, K_AXST))
        gn_clock_sleep_until(g->clk, c->ax.done_at);
    c = begin(o, g, "det_axis1", "status", "{}");
    end(c, gn_axis_status_get(ax, &c->ax, &e), &e, K_AXST);

    c = begin(o, g, "lamp", "set_on", "{\"on\":1}");
    end(c, gn_source_on(&g->src, 1, &e), &e, K_NONE);
    if (variant != V_SKIP) {
        c = begin(o, g, "lamp", "set_power", "{\"power\":0.75}");
        end(c, gn_source_power(&g->src, 0.75, &e), &e, K_NONE);
    }
    gn_clock_sleep_until(g->clk, gn_clock_now(g->clk) + 2);
    c = begin(o, g, "lamp", "status", "{}");
    end(c, gn_source_status_get(&g->src, &c->src, &e), &e, K_SRCST);

    c = begin(o, g, "shutter", "set_open", "{\"open\":1}");
    end(c, gn_shutter_open(&g->sh, 1, &e), &e, K_NONE);
    c = begin(o, g, "shutter", "state", "{}");
    end(c, gn_shutter_state(&g->sh, &c->open, &e), &e, K_OPEN);
    gn_clock_sleep_until(g->clk, gn_clock_now(g->clk) + 1);
    c = begin(o, g, "shutter", "state", "{}");
    end(c, gn_shutter_state(&g->sh, &c->open, &e), &e, K_OPEN);
    if (variant == V_EARLY)
        return;

    gn_detector_cfg dc = {-1, 0.01, 50};
    c = begin(o, g, "det", "configure", "{\"gain\":-1,\"integ\":0.01,\"rate_hz\":50.0}");
    end(c, gn_detector_configure(&g->det, &dc, &e), &e, K_NONE);
    c = begin(o, g, "det", "read", "{}");
    end(c, gn_detector_read(&g->det, &c->rd, &e), &e, K_READ);
    c = begin(o, g, "det", "stream_start", "{}");
    end(c, gn_detector_stream_start(&g->det, &e), &e, K_NONE);
    gn_clock_sleep_until(g->clk, gn_clock_now(g->clk) + 0.1);
    c = begin(o, g, "det", "stream_read", "{\"cap\":256}");
    end(c, gn_detector_stream_read(&g->det, o->sbuf, 256, &c->nrds, &e), &e, K_READS);
    c = begin(o, g, "det", "stream_stop", "{}");
    end(c, gn_detector_stream_stop(&g->det, &e), &e, K_NONE);
    c = begin(o, g, "monitor", "read", "{}");
    end(c, gn_monitor_read(&g->mon, &c->value, &e), &e, K_VALUE);

    /* the injected timeout (armed at t = 100): recorded with its code and text */
    gn_clock_sleep_until(g->clk, 100);
    c = begin(o, g, "det_axis1", "move_abs", "{\"target\":40.0}");
    end(c, gn_axis_move(ax, 40, &e), &e, K_NONE);
    c = begin(o, g, "det_axis1", "status", "{}");
    end(c, gn_axis_status_get(ax, &c->ax, &e), &e, K_AXST);
    double p0 = c->rc ? 30 : c->ax.position;
    double t0 = gn_clock_now(g->clk) + 1;
    double pos[3] = {p0, p0 + 1, p0 + 2};
    char req[256], a[32], b[32], d[32], f[32];
    fmt17(a, sizeof a, t0);
    fmt17(b, sizeof b, pos[0]);
    fmt17(d, sizeof d, pos[1]);
    fmt17(f, sizeof f, pos[2]);
    snprintf(req, sizeof req, "{\"t0\":%s,\"dt\":0.5,\"pos\":[%s,%s,%s]}", a, b, d, f);
    c = begin(o, g, "det_axis1", "move_profile", req);
    end(c, gn_axis_move_profile(ax, t0, 0.5, pos, 3, &e), &e, K_NONE);
    gn_clock_sleep_until(g->clk, t0 + 0.6);
    c = begin(o, g, "det_axis1", "status", "{}");
    end(c, gn_axis_status_get(ax, &c->ax, &e), &e, K_AXST);
    c = begin(o, g, "det_axis1", "stop", "{}");
    end(c, gn_axis_stop(ax, &e), &e, K_NONE);
    c = begin(o, g, "sample_theta", "status", "{}");
    end(c, gn_axis_status_get(&g->ax[GN_AX_SAMPLE_THETA], &c->ax, &e), &e, K_AXST);

    /* the injected garbled reply (armed at t = 150) */
    gn_clock_sleep_until(g->clk, 150);
    c = begin(o, g, "det", "read", "{}");
    end(c, gn_detector_read(&g->det, &c->rd, &e), &e, K_READ);
    if (variant == V_EXTRA) {
        c = begin(o, g, "monitor", "read", "{}");
        end(c, gn_monitor_read(&g->mon, &c->value, &e), &e, K_VALUE);
    }
}

/* ---- comparisons ---- */

static int same_d(double a, double b)
{
    return memcmp(&a, &b, sizeof a) == 0 || (isnan(a) && isnan(b));
}

static int same_reading(const gn_reading *a, const gn_reading *b)
{
    int ok = same_d(a->t, b->t) && same_d(a->value, b->value) && a->gain == b->gain &&
             same_d(a->integ, b->integ) && a->flags == b->flags && same_d(a->monitor, b->monitor);
    for (int k = 0; k < 4; k++)
        ok = ok && same_d(a->ax[k], b->ax[k]);
    return ok;
}

/* The text after the "device NAME (DRIVER): OP: " prefix. */
static const char *inner_msg(const char *msg)
{
    const char *p = strstr(msg, "): ");
    p = p ? strstr(p + 3, ": ") : NULL;
    return p ? p + 2 : msg;
}

/* Outputs of two runs of the script equal bit for bit (error texts past the prefix);
 * with cmp_t also the clock times the script saw before each call (a replay restores time
 * spent inside a call only at the next call: drivers/replay.c). */
static void check_outs_equal(const outs *a, const outs *b, const char *what, int cmp_t)
{
    CHECK_MSG(a->n == b->n, "%s: %d vs %d calls", what, a->n, b->n);
    for (int k = 0; k < a->n && k < b->n; k++) {
        const call *x = &a->c[k], *y = &b->c[k];
        int ok = x->rc == y->rc && x->kind == y->kind && (!cmp_t || same_d(x->t, y->t)) &&
                 strcmp(inner_msg(x->msg), inner_msg(y->msg)) == 0;
        switch (x->kind) {
        case K_AXST:
            ok = ok && same_d(x->ax.position, y->ax.position) &&
                 same_d(x->ax.velocity, y->ax.velocity) && x->ax.flags == y->ax.flags &&
                 same_d(x->ax.done_at, y->ax.done_at);
            break;
        case K_SRCST:
            ok = ok && x->src.flags == y->src.flags && same_d(x->src.power, y->src.power) &&
                 same_d(x->src.on_for, y->src.on_for);
            break;
        case K_OPEN: ok = ok && x->open == y->open; break;
        case K_READ: ok = ok && same_reading(&x->rd, &y->rd); break;
        case K_READS:
            ok = ok && x->nrds == y->nrds;
            for (size_t j = 0; ok && j < x->nrds; j++)
                ok = same_reading(&a->sbuf[j], &b->sbuf[j]);
            break;
        case K_VALUE: ok = ok && same_d(x->value, y->value); break;
        default: break;
        }
        CHECK_MSG(ok, "%s: call %d (%s %s) differs: rc %d/%d '%s' / '%s'", what, k, x->dev, x->op,
                  x->rc, y->rc, x->msg, y->msg);
    }
}

/* A response field equals the reference value exactly (null for a non-finite one). */
static int field_is(const json_t *o, const char *key, double want)
{
    const json_t *v = json_object_get(o, key);
    if (!isfinite(want))
        return json_is_null(v);
    return json_is_number(v) && same_d(json_number_value(v), want);
}

static int reading_is(const json_t *o, const gn_reading *r)
{
    return json_object_size(o) == 5 && field_is(o, "t", r->t) && field_is(o, "value", r->value) &&
           json_is_integer(json_object_get(o, "gain")) &&
           json_integer_value(json_object_get(o, "gain")) == r->gain &&
           field_is(o, "integ", r->integ) && json_is_integer(json_object_get(o, "flags")) &&
           json_integer_value(json_object_get(o, "flags")) == (json_int_t)r->flags;
}

/* Record k against reference call c (from the unwrapped world B). */
static void check_record(const caprec *r, const call *c, const outs *ref, int k)
{
    CHECK_MSG(strcmp(r->device, c->dev) == 0 && strcmp(r->op, c->op) == 0,
              "record %d: %s %s, want %s %s", k, r->device, r->op, c->dev, c->op);
    CHECK_MSG(strcmp(r->request, c->req) == 0, "record %d: request %s, want %s", k, r->request,
              c->req);
    CHECK_MSG(same_d(r->t, c->t), "record %d: t %.17g, want %.17g", k, r->t, c->t);
    CHECK_MSG(r->rc == c->rc, "record %d: rc %d, want %d", k, r->rc, c->rc);
    json_t *o = json_loads(r->response, 0, NULL);
    CHECK_MSG(json_is_object(o), "record %d: response %s", k, r->response);
    int ok = 1;
    if (c->rc) {
        const json_t *m = json_object_get(o, "error");
        ok = json_object_size(o) == 1 && json_is_string(m) &&
             strcmp(json_string_value(m), inner_msg(c->msg)) == 0;
    } else {
        switch (c->kind) {
        case K_NONE: ok = json_object_size(o) == 0 && strcmp(r->response, "{}") == 0; break;
        case K_AXST:
            ok = json_object_size(o) == 4 && field_is(o, "position", c->ax.position) &&
                 field_is(o, "velocity", c->ax.velocity) && field_is(o, "done_at", c->ax.done_at) &&
                 json_integer_value(json_object_get(o, "flags")) == (json_int_t)c->ax.flags;
            break;
        case K_SRCST:
            ok = json_object_size(o) == 3 && field_is(o, "power", c->src.power) &&
                 field_is(o, "on_for", c->src.on_for) &&
                 json_integer_value(json_object_get(o, "flags")) == (json_int_t)c->src.flags;
            break;
        case K_OPEN:
            ok = json_object_size(o) == 1 && json_is_integer(json_object_get(o, "open")) &&
                 json_integer_value(json_object_get(o, "open")) == c->open;
            break;
        case K_READ: ok = reading_is(o, &c->rd); break;
        case K_READS: {
            const json_t *a = json_object_get(o, "readings");
            ok = json_object_size(o) == 1 && json_is_array(a) && json_array_size(a) == c->nrds;
            for (size_t j = 0; ok && j < c->nrds; j++)
                ok = reading_is(json_array_get(a, j), &ref->sbuf[j]);
            break;
        }
        case K_VALUE: ok = json_object_size(o) == 1 && field_is(o, "value", c->value); break;
        }
    }
    CHECK_MSG(ok, "record %d (%s %s): response %s does not match the reference", k, r->device,
              r->op, r->response);
    json_decref(o);
}

/* ---- set-up ---- */

static void open_dev(rig *g, gn_dev *d, const gn_registry *reg, gn_dev_class cls, const char *name,
                     const char *drv, void *env)
{
    gn_dev_config c = {name, drv, NULL, 0, "test"};
    gn_err e;
    gn_err_clear(&e);
    if (gn_dev_open(d, reg, cls, &c, g->clk, env, &e)) {
        fprintf(stderr, "open %s: %s\n", name, e.msg);
        exit(1);
    }
}

static void open_replay(rig *g, gn_replay *rp, double t0)
{
    memset(g, 0, sizeof *g);
    g->clk = gn_clock_virtual_new(t0);
    const gn_registry *reg = gn_replay_registry();
    for (int k = 0; k < GN_NAXES; k++)
        open_dev(g, &g->ax[k], reg, GN_DEV_AXIS, gn_axis_names[k], "replay-axis", rp);
    open_dev(g, &g->src, reg, GN_DEV_SOURCE, "lamp", "replay-source", rp);
    open_dev(g, &g->sh, reg, GN_DEV_SHUTTER, "shutter", "replay-shutter", rp);
    open_dev(g, &g->det, reg, GN_DEV_DETECTOR, "det", "replay-detector", rp);
    open_dev(g, &g->mon, reg, GN_DEV_MONITOR, "monitor", "replay-monitor", rp);
}

static void close_rig(rig *g)
{
    for (int k = 0; k < GN_NAXES; k++)
        gn_dev_close(&g->ax[k]);
    gn_dev_close(&g->src);
    gn_dev_close(&g->sh);
    gn_dev_close(&g->det);
    gn_dev_close(&g->mon);
    gn_clock_free(g->clk);
}

static rig of_simtest(simtest *s)
{
    rig g;
    g.clk = s->clk;
    memcpy(g.ax, s->ax, sizeof g.ax);
    g.src = s->src;
    g.sh = s->sh;
    g.det = s->det;
    g.mon = s->mon;
    return g;
}

static gn_replay *replay_of(const capture *cap)
{
    gn_replay *rp;
    gn_err e;
    gn_err_clear(&e);
    CHECK(gn_replay_new(&rp, &e) == 0);
    for (size_t k = 0; k < cap->n; k++) {
        gn_xrec x = as_xrec(&cap->v[k]);
        CHECK_MSG(gn_replay_add(rp, &x, &e) == 0, "%s", e.msg);
    }
    return rp;
}

/* Replay variant v of the script on cap; the divergence text in div. */
static double replay_end; /* clock time after the last replay's script */

static void run_variant(const capture *cap, double t0, int v, outs *o, char *div, size_t n,
                        size_t *left)
{
    gn_replay *rp = replay_of(cap);
    rig g;
    open_replay(&g, rp, t0);
    script(&g, o, v);
    int d = gn_replay_divergence(rp, div, n);
    if (!d)
        div[0] = '\0';
    *left = gn_replay_left(rp);
    replay_end = gn_clock_now(g.clk);
    close_rig(&g);
    gn_replay_free(rp);
}

static void fault(gn_sim_config *c, gn_fault_kind kind, const char *dev, double at)
{
    gn_sim_fault *f = &c->faults[c->nfaults++];
    f->kind = kind;
    snprintf(f->device, sizeof f->device, "%s", dev);
    f->at = at;
    f->prob = 1;
    f->once = 1;
}

/* The first call of o that failed, or NULL. */
static const call *first_failure(const outs *o)
{
    for (int k = 0; k < o->n; k++)
        if (o->c[k].rc)
            return &o->c[k];
    return NULL;
}

static void test_garbled(const capture *cap, double t0);

int main(void)
{
    gn_sim_config cfg;
    gn_sim_config_default(&cfg);
    fault(&cfg, GN_FAULT_TIMEOUT, "det_axis1", 100);
    fault(&cfg, GN_FAULT_GARBAGE, "det", 150);

    simtest sa, sb;
    st_init(&sa, &cfg, 1);
    st_init(&sb, &cfg, 1);
    double t0 = gn_clock_now(sa.clk);
    CHECK(t0 > 0 && t0 == gn_clock_now(sb.clk));

    capture cap = {0};
    gn_err e;
    gn_err_clear(&e);
    gn_dev *all[] = {&sa.ax[0], &sa.ax[1], &sa.ax[2], &sa.ax[3], &sa.src, &sa.sh, &sa.det, &sa.mon};
    for (size_t k = 0; k < 8; k++)
        CHECK_MSG(gn_record_wrap(all[k], sa.clk, on_rec, &cap, &e) == 0, "%s", e.msg);
    CHECK(strcmp(sa.ax[2].drv->name, "record(sim-axis)") == 0);
    CHECK(strcmp(sa.det.name, "det") == 0);

    static outs oa, ob, orp;
    rig ga = of_simtest(&sa), gb = of_simtest(&sb);
    script(&ga, &oa, V_NORMAL);
    script(&gb, &ob, V_NORMAL);

    /* recording changes nothing */
    check_outs_equal(&oa, &ob, "wrapped vs direct", 1);
    CHECK(ob.n == 23);
    /* the script went where it was meant to: moves done, both faults fired */
    CHECK(ob.c[3].ax.position == 30 && (ob.c[3].ax.flags & GN_AXIS_MOVING) == 0);
    CHECK(ob.c[9].open == 1);
    CHECK(ob.c[13].nrds >= 4 && ob.c[13].nrds <= 6); /* 0.1 s at 50 Hz */
    CHECK(ob.c[16].rc == GN_EIO &&
          strcmp(inner_msg(ob.c[16].msg), "timeout after 1 s waiting for a reply") == 0);
    CHECK_MSG(strcmp(oa.c[16].msg, "device det_axis1 (record(sim-axis)): move_abs: timeout after 1 "
                                   "s waiting for a reply") == 0,
              "%s", oa.c[16].msg);
    CHECK(ob.c[18].rc == 0); /* the profile was accepted */
    CHECK(ob.c[19].ax.position > 30 && ob.c[19].ax.position < 32);
    CHECK(ob.c[22].rc == GN_EFORMAT);
    CHECK(gn_sim_axis_position(sb.w, GN_AX_DET1, gn_clock_now(sb.clk)) ==
          gn_sim_axis_position(sa.w, GN_AX_DET1, gn_clock_now(sa.clk)));

    /* every record as expected by hand, in call order; close is not recorded */
    CHECK_MSG(cap.n == (size_t)ob.n, "%zu records, %d calls", cap.n, ob.n);
    for (int k = 0; k < ob.n && (size_t)k < cap.n; k++)
        check_record(&cap.v[k], &ob.c[k], &ob, k);

    /* replay: identical outputs, nothing left, no divergence */
    char div[1024];
    size_t left;
    run_variant(&cap, t0, V_NORMAL, &orp, div, sizeof div, &left);
    check_outs_equal(&orp, &oa, "replay vs recorded", 0);
    CHECK_MSG(left == 0 && div[0] == '\0', "left %zu, divergence '%s'", left, div);
    /* the clock went where it went in the recording: the last call at the same time, and
     * the script's sleeps in between the same */
    CHECK(replay_end == gn_clock_now(sa.clk));
    for (int k = 0; k < orp.n; k++)
        CHECK(orp.c[k].t <= oa.c[k].t); /* a call starts at most at its recorded time */
    CHECK(orp.c[22].t == oa.c[22].t && orp.c[18].t == oa.c[18].t);
    CHECK(orp.c[16].rc == GN_EIO);
    CHECK_MSG(
        strcmp(orp.c[16].msg,
               "device det_axis1 (replay-axis): move_abs: timeout after 1 s waiting for a reply") ==
            0,
        "%s", orp.c[16].msg);
    CHECK(orp.c[22].rc == GN_EFORMAT &&
          strcmp(inner_msg(orp.c[22].msg), inner_msg(ob.c[22].msg)) == 0);

    /* a changed argument: move to 31 instead of 30 (record 1, at t0) */
    char want[512];
    run_variant(&cap, t0, V_MOVE31, &orp, div, sizeof div, &left);
    snprintf(want, sizeof want,
             "device det_axis1: record 1 at t=%.17g: recorded op move_abs {\"target\":30.0}, "
             "got op move_abs {\"target\":31.0}",
             cap.v[1].t);
    CHECK_MSG(strcmp(div, want) == 0, "%s\nwant %s", div, want);
    CHECK(cap.v[1].t == t0);
    const call *f = first_failure(&orp);
    CHECK(f && f == &orp.c[1] && f->rc == GN_ESTATE);
    CHECK_MSG(f && strstr(f->msg, "device det_axis1 (replay-axis): move_abs: replay diverged: "
                                  "device det_axis1: record 1"),
              "%s", f ? f->msg : "");
    CHECK(left > 0);
    for (int k = 2; k < orp.n; k++) /* every later call fails with the same first divergence */
        CHECK(orp.c[k].rc == GN_ESTATE && strstr(orp.c[k].msg, want));

    /* a skipped op: lamp set_power left out; the lamp's status meets record 5 */
    run_variant(&cap, t0, V_SKIP, &orp, div, sizeof div, &left);
    snprintf(want, sizeof want,
             "device lamp: record 5 at t=%.17g: recorded op set_power {\"power\":0.75}, got op "
             "status {}",
             cap.v[5].t);
    CHECK_MSG(strcmp(div, want) == 0, "%s\nwant %s", div, want);
    f = first_failure(&orp);
    CHECK(f && strcmp(f->dev, "lamp") == 0 && strcmp(f->op, "status") == 0 && f->rc == GN_ESTATE);

    /* an extra op in the middle: det_axis1 stop before the move */
    run_variant(&cap, t0, V_EXTRA_MID, &orp, div, sizeof div, &left);
    snprintf(want, sizeof want,
             "device det_axis1: record 1 at t=%.17g: recorded op move_abs {\"target\":30.0}, "
             "got op stop {}",
             cap.v[1].t);
    CHECK_MSG(strcmp(div, want) == 0, "%s\nwant %s", div, want);

    /* an extra op at the end: the monitor has no record left */
    run_variant(&cap, t0, V_EXTRA, &orp, div, sizeof div, &left);
    CHECK_MSG(strcmp(div, "device monitor: op read {}: no record left for the device") == 0, "%s",
              div);
    CHECK(left == 0 && orp.n == 24 && orp.c[23].rc == GN_ESTATE);
    for (int k = 0; k < 23; k++) /* everything before it replayed as recorded */
        CHECK(orp.c[k].rc == oa.c[k].rc);

    /* an early stop: no divergence, but 13 records left (counted from the script) */
    run_variant(&cap, t0, V_EARLY, &orp, div, sizeof div, &left);
    CHECK(div[0] == '\0' && orp.n == 10);
    CHECK_MSG(left == 23 - 10, "left %zu", left);

    test_garbled(&cap, t0);

    capture_free(&cap);
    st_free(&sa);
    st_free(&sb);
    return check_done("test_record");
}

/* ---- garbled records ---- */

/* A one-record transcript for device det_axis1 / op status with this response. */
static int replay_status(const char *response, int add_rc_want, gn_axis_status *st, char *msg,
                         size_t n)
{
    gn_replay *rp;
    gn_err e;
    gn_err_clear(&e);
    gn_replay_new(&rp, &e);
    gn_xrec x = {5, "det_axis1", "status", "{}", response, 0, 5};
    int rc = gn_replay_add(rp, &x, &e);
    CHECK_MSG(add_rc_want == 2 || rc == add_rc_want, "add %s: %d %s", response, rc, e.msg);
    if (rc) {
        snprintf(msg, n, "%s", e.msg);
        gn_replay_free(rp);
        return rc;
    }
    rig g;
    memset(&g, 0, sizeof g);
    g.clk = gn_clock_virtual_new(0);
    open_dev(&g, &g.ax[GN_AX_DET1], gn_replay_registry(), GN_DEV_AXIS, "det_axis1", "replay-axis",
             rp);
    rc = gn_axis_status_get(&g.ax[GN_AX_DET1], st, &e);
    snprintf(msg, n, "%s", e.msg);
    close_rig(&g);
    gn_replay_free(rp);
    return rc;
}

static void test_garbled(const capture *cap, double t0)
{
    char msg[GN_ERR_MSG_MAX];
    gn_axis_status st;
    gn_err e;
    gn_err_clear(&e);

    /* truncated JSON is refused when added, naming the record */
    CHECK(replay_status("{\"position\":1.0,", GN_EFORMAT, &st, msg, sizeof msg) == GN_EFORMAT);
    CHECK_MSG(strcmp(msg, "replay: record 0 (device det_axis1, op status): response is not a "
                          "JSON object") == 0,
              "%s", msg);
    /* a well-formed object with a wrong field type fails the call, naming the field */
    CHECK(replay_status("{\"position\":\"x\",\"velocity\":0.0,\"flags\":2,\"done_at\":null}", 0,
                        &st, msg, sizeof msg) == GN_EFORMAT);
    CHECK_MSG(strcmp(msg, "device det_axis1 (replay-axis): status: replay diverged: device "
                          "det_axis1: op status: record 0 at t=5: response field \"position\": "
                          "not a number") == 0,
              "%s", msg);
    CHECK(replay_status("{\"position\":1.0,\"velocity\":0.0,\"done_at\":null}", 0, &st, msg,
                        sizeof msg) == GN_EFORMAT);
    CHECK_MSG(strstr(msg, "field \"flags\": missing"), "%s", msg);
    CHECK(replay_status("[1,2]", GN_EFORMAT, &st, msg, sizeof msg) == GN_EFORMAT);
    /* null reads back as NaN; a good one decodes exactly */
    CHECK(replay_status("{\"position\":1.25,\"velocity\":-0.5,\"flags\":2,\"done_at\":null}", 0,
                        &st, msg, sizeof msg) == 0);
    CHECK(st.position == 1.25 && st.velocity == -0.5 && st.flags == 2 && isnan(st.done_at));

    /* more readings recorded than the caller has room for */
    {
        gn_replay *rp;
        gn_replay_new(&rp, &e);
        gn_xrec x = {5,
                     "det",
                     "stream_read",
                     "{\"cap\":1}",
                     "{\"readings\":[{\"t\":1.0,\"value\":2.0,\"gain\":0,\"integ\":0.01,"
                     "\"flags\":0},{\"t\":1.0,\"value\":2.0,\"gain\":0,\"integ\":0.01,"
                     "\"flags\":0}]}",
                     0,
                     5};
        CHECK(gn_replay_add(rp, &x, &e) == 0);
        rig g;
        memset(&g, 0, sizeof g);
        g.clk = gn_clock_virtual_new(0);
        open_dev(&g, &g.det, gn_replay_registry(), GN_DEV_DETECTOR, "det", "replay-detector", rp);
        gn_reading buf[1];
        size_t n = 99;
        CHECK(gn_detector_stream_read(&g.det, buf, 1, &n, &e) == GN_EFORMAT && n == 0);
        CHECK_MSG(strstr(e.msg, "2 readings recorded, room for 1"), "%s", e.msg);
        close_rig(&g);
        gn_replay_free(rp);
    }

    /* every prefix and many byte flips of each recorded response: refused or replayed,
     * never a crash (the whole transcript replayed with one record damaged) */
    uint64_t seed = 88172645463325252ull;
    for (size_t k = 0; k < cap->n; k++) {
        const char *resp = cap->v[k].response;
        size_t len = strlen(resp);
        for (size_t cut = 0; cut <= len + 8; cut++) {
            char *bad = sdup(resp);
            if (cut < len) {
                bad[cut] = '\0';
            } else { /* flip a random byte to a random printable character */
                seed ^= seed << 13, seed ^= seed >> 7, seed ^= seed << 17;
                bad[seed % len] = (char)(' ' + (seed >> 32) % 95);
            }
            gn_replay *rp;
            gn_replay_new(&rp, &e);
            int add_ok = 1;
            for (size_t j = 0; j < cap->n; j++) {
                gn_xrec x = as_xrec(&cap->v[j]);
                if (j == k)
                    x.response = bad;
                int rc = gn_replay_add(rp, &x, &e);
                if (j == k && cut < len)
                    CHECK(rc == GN_EFORMAT); /* a proper prefix of an object never parses */
                add_ok = add_ok && rc == 0;
                gn_err_clear(&e);
            }
            if (add_ok) {
                rig g;
                static outs o;
                open_replay(&g, rp, t0);
                script(&g, &o, V_NORMAL);
                for (int c = 0; c < o.n && (size_t)c < cap->n; c++)
                    CHECK(o.c[c].rc == 0 || o.c[c].rc == GN_EFORMAT || o.c[c].rc == GN_ESTATE ||
                          o.c[c].rc == cap->v[c].rc);
                close_rig(&g);
            }
            gn_replay_free(rp);
            free(bad);
        }
    }
}
