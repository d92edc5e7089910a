/* wire_modbus.c — Modbus TCP and RTU servers in front of one sim axis of the wire hub:
 * the controller a modbus-tcp / modbus-rtu driver talks to, on the default register map
 * (drivers/modbus/modbus_map.h) at 100000 counts per degree (10 µdeg).
 *
 * One thread per server: wait (poll, 50 ms, so stop is prompt) → modbus_receive → under
 * the hub lock refresh the input registers from the sim axis's status → modbus_reply →
 * act on the holding registers just written: a command code runs gn_axis_move / home /
 * stop / move_profile (t0 = hub clock now + the delay register), changed vmax/amax run
 * gn_axis_set_limits; the command register is cleared after acting. A refused command
 * latches the fault bit with a code (GN_MODBUS_FAULT_*: 1 state, 2 range, 3 invalid,
 * 4 unknown command, 5 device error; 6 drive fault while the axis reports one) until
 * cmd_home succeeds or cmd_clear. TCP serves one client at a time and accepts again after
 * a disconnect. RTU runs on the master of a pty pair (modbus_set_socket); the server
 * also holds the slave open so the line never hangs up between client sessions.
 *
 * Injected faults (gn_wire_modbus_inject), each for the next `count` requests: SILENCE
 * (no reply), EXCEPTION (slave device failure), CRC (RTU: the right reply frame with its
 * CRC inverted), DROP (TCP: close the client socket), GARBAGE (24 bytes that are not a
 * Modbus frame). */
#include "sim.h"
#include "modbus_map.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <modbus/modbus.h>
#include <netinet/in.h>
#include <poll.h>
#include <pthread.h>
#include <pty.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#define CPD 100000.0 /* counts per degree of the simulated controller (10 µdeg) */

struct gn_wire_modbus {
    gn_wire *w;
    char device[48];
    int unit, tcp;
    modbus_t *ctx;
    modbus_mapping_t *mb;
    gn_modbus_map map;
    int listen_fd, client_fd; /* TCP */
    int master_fd, slave_fd;  /* RTU */
    char link[256], path[128];
    int port;
    pthread_t th;
    int running;
    atomic_int stop;
    atomic_ulong requests;
    pthread_mutex_t mu; /* guards fault, fault_count */
    gn_wire_fault fault;
    int fault_count;
    /* server thread only */
    uint32_t last_vmax, last_amax;
    unsigned latched; /* fault code of a refused command, 0 = none */
    uint32_t rng;
};

static uint32_t next_rand(gn_wire_modbus *s)
{
    uint32_t x = s->rng;
    x ^= x << 13;
    x ^= x >> 17;
    x ^= x << 5;
    return s->rng = x;
}

static void put32(uint16_t *r, uint32_t v)
{
    r[0] = (uint16_t)(v >> 16);
    r[1] = (uint16_t)(v & 0xffffu);
}

static uint32_t get32(const uint16_t *r)
{
    return ((uint32_t)r[0] << 16) | r[1];
}

static uint16_t crc16(const uint8_t *p, size_t n)
{
    uint16_t c = 0xffff;
    for (size_t k = 0; k < n; k++) {
        c ^= p[k];
        for (int b = 0; b < 8; b++)
            c = (c & 1) ? (uint16_t)((c >> 1) ^ 0xa001) : (uint16_t)(c >> 1);
    }
    return c;
}

static int code_of(int rc)
{
    switch (rc) {
    case GN_ESTATE: return GN_MODBUS_FAULT_STATE;
    case GN_ERANGE: return GN_MODBUS_FAULT_RANGE;
    case GN_EINVAL: return GN_MODBUS_FAULT_INVALID;
    default: return GN_MODBUS_FAULT_DEVICE;
    }
}

/* Input registers from the sim axis now (hub lock held by the caller). */
static void refresh(gn_wire_modbus *s, gn_dev *dev)
{
    uint16_t *in = s->mb->tab_input_registers;
    const gn_modbus_map *m = &s->map;
    gn_axis_status st;
    gn_err e;
    gn_err_clear(&e);
    if (!dev || gn_axis_status_get(dev, &st, &e)) {
        in[m->reg_status] |= (uint16_t)(1u << m->bit_fault);
        in[m->reg_fault] = GN_MODBUS_FAULT_DEVICE;
        return;
    }
    put32(in + m->reg_position, (uint32_t)(int32_t)llround(st.position * CPD));
    put32(in + m->reg_velocity, (uint32_t)(int32_t)llround(st.velocity * CPD));
    unsigned w = 0;
    if (st.flags & GN_AXIS_MOVING)
        w |= 1u << m->bit_moving;
    if (st.flags & GN_AXIS_HOMED)
        w |= 1u << m->bit_homed;
    if (st.flags & GN_AXIS_LIMIT_LOW)
        w |= 1u << m->bit_limit_low;
    if (st.flags & GN_AXIS_LIMIT_HIGH)
        w |= 1u << m->bit_limit_high;
    if ((st.flags & GN_AXIS_FAULT) || s->latched)
        w |= 1u << m->bit_fault;
    in[m->reg_status] = (uint16_t)w;
    in[m->reg_fault] = (uint16_t)(s->latched                   ? s->latched
                                  : (st.flags & GN_AXIS_FAULT) ? GN_MODBUS_FAULT_DRIVE
                                                               : 0);
}

/* The profile command: points from the buffer, the first snapped to the axis's exact
 * position when within one count (the registers hold whole counts). */
static int run_profile(gn_wire_modbus *s, gn_dev *dev, gn_err *e)
{
    const gn_modbus_map *m = &s->map;
    const uint16_t *h = s->mb->tab_registers;
    unsigned n = h[m->reg_profile_n];
    double dt = get32(h + m->reg_profile_dt) / 1e6, delay = get32(h + m->reg_profile_delay) / 1e6;
    if (n < 2 || n > (unsigned)m->profile_cap || !(dt > 0))
        return gn_err_set(e, GN_EINVAL, "profile n = %u, dt = %g", n, dt);
    double *p = malloc(n * sizeof *p);
    if (!p)
        return gn_err_set(e, GN_ENOMEM, "out of memory");
    for (unsigned k = 0; k < n; k++)
        p[k] = (int32_t)get32(h + m->reg_profile_base + 2 * k) / CPD;
    gn_axis_status st;
    int rc = gn_axis_status_get(dev, &st, e);
    if (!rc) {
        if (fabs(p[0] - st.position) <= 1.0 / CPD)
            p[0] = st.position;
        double t0 = gn_clock_now(gn_wire_clock(s->w)) + delay;
        rc = gn_axis_move_profile(dev, t0, dt, p, n, e);
    }
    free(p);
    return rc;
}

/* After a write: limits that changed, then the command (hub lock held). */
static void act(gn_wire_modbus *s, gn_dev *dev)
{
    const gn_modbus_map *m = &s->map;
    uint16_t *h = s->mb->tab_registers;
    gn_err e;
    gn_err_clear(&e);
    if (!dev) {
        s->latched = GN_MODBUS_FAULT_DEVICE;
        return;
    }
    uint32_t vm = get32(h + m->reg_vmax), am = get32(h + m->reg_amax);
    if ((vm != s->last_vmax || am != s->last_amax) && vm && am) {
        s->last_vmax = vm, s->last_amax = am;
        int rc = gn_axis_set_limits(dev, (int32_t)vm / CPD, (int32_t)am / CPD, &e);
        if (rc)
            s->latched = (unsigned)code_of(rc);
    }
    int cmd = h[m->reg_command];
    if (!cmd)
        return;
    h[m->reg_command] = 0;
    int rc = 0;
    if (cmd == m->cmd_move) {
        rc = gn_axis_move(dev, (int32_t)get32(h + m->reg_target) / CPD, &e);
    } else if (cmd == m->cmd_home) {
        rc = gn_axis_home(dev, &e);
        if (!rc)
            s->latched = 0;
    } else if (cmd == m->cmd_stop) {
        rc = gn_axis_stop(dev, &e);
    } else if (cmd == m->cmd_profile) {
        rc = run_profile(s, dev, &e);
    } else if (cmd == m->cmd_clear) {
        s->latched = 0;
    } else {
        s->latched = GN_MODBUS_FAULT_UNKNOWN;
    }
    if (rc) {
        s->latched = (unsigned)code_of(rc);
        /* The controller's own log: why it latched the fault. */
        gn_log(4, "wire modbus", "%s: command %d refused (fault code %u): %s", s->device, cmd,
               s->latched, e.msg);
    }
}

static int fd_now(const gn_wire_modbus *s)
{
    return s->tcp ? s->client_fd : s->master_fd;
}

static void write_all(gn_wire_modbus *s, const uint8_t *b, size_t n)
{
    int fd = fd_now(s);
    while (n > 0) {
        ssize_t k = s->tcp ? send(fd, b, n, MSG_NOSIGNAL) : write(fd, b, n);
        if (k <= 0)
            return;
        b += k, n -= (size_t)k;
    }
}

static void drop_client(gn_wire_modbus *s)
{
    if (s->client_fd >= 0)
        close(s->client_fd);
    s->client_fd = -1;
    modbus_set_socket(s->ctx, -1);
}

/* The RTU reply to req (length len) built by hand, with its CRC inverted. */
static void bad_crc_reply(gn_wire_modbus *s, const uint8_t *req, int len)
{
    uint8_t r[260];
    size_t n = 0;
    int fc = len > 1 ? req[1] : 0;
    int addr = len >= 6 ? req[2] << 8 | req[3] : 0, cnt = len >= 6 ? req[4] << 8 | req[5] : 0;
    r[n++] = req[0];
    if ((fc == 3 || fc == 4) && cnt >= 1 && cnt <= 125 &&
        addr + cnt <= (fc == 3 ? s->mb->nb_registers : s->mb->nb_input_registers)) {
        const uint16_t *t = fc == 3 ? s->mb->tab_registers : s->mb->tab_input_registers;
        r[n++] = (uint8_t)fc;
        r[n++] = (uint8_t)(2 * cnt);
        for (int k = 0; k < cnt; k++) {
            r[n++] = (uint8_t)(t[addr + k] >> 8);
            r[n++] = (uint8_t)(t[addr + k] & 0xff);
        }
    } else if (fc == 6 || fc == 16) {
        memcpy(r + n, req + 1, 5); /* function, address, value or count */
        n += 5;
    } else {
        r[n++] = (uint8_t)(fc | 0x80);
        r[n++] = MODBUS_EXCEPTION_ILLEGAL_FUNCTION;
    }
    uint16_t c = (uint16_t)~crc16(r, n);
    r[n++] = (uint8_t)(c & 0xff); /* CRC low byte first */
    r[n++] = (uint8_t)(c >> 8);
    write_all(s, r, n);
}

/* Take one pending injected fault, or 0. */
static gn_wire_fault take_fault(gn_wire_modbus *s)
{
    gn_wire_fault f = 0;
    pthread_mutex_lock(&s->mu);
    if (s->fault_count > 0) {
        f = s->fault;
        if (--s->fault_count == 0)
            s->fault = 0;
    }
    pthread_mutex_unlock(&s->mu);
    return f;
}

/* Wait up to 50 ms for fd to be readable: 1 readable, 0 not yet, -1 hung up. */
static int wait_in(int fd)
{
    struct pollfd p = {.fd = fd, .events = POLLIN};
    int rc = poll(&p, 1, 50);
    if (rc <= 0)
        return 0;
    if (p.revents & POLLIN)
        return 1;
    return (p.revents & (POLLHUP | POLLERR | POLLNVAL)) ? -1 : 0;
}

static void serve_one(gn_wire_modbus *s)
{
    uint8_t req[MODBUS_TCP_MAX_ADU_LENGTH > MODBUS_RTU_MAX_ADU_LENGTH ? MODBUS_TCP_MAX_ADU_LENGTH
                                                                      : MODBUS_RTU_MAX_ADU_LENGTH];
    int len = modbus_receive(s->ctx, req);
    if (len < 0) {
        if (s->tcp)
            drop_client(s); /* gone or out of step: accept the next client */
        else
            modbus_flush(s->ctx);
        return;
    }
    if (len == 0)
        return; /* for another unit */
    atomic_fetch_add(&s->requests, 1);
    gn_dev *dev;
    switch (take_fault(s)) {
    case GN_WF_SILENCE: return;
    case GN_WF_EXCEPTION:
        modbus_reply_exception(s->ctx, req, MODBUS_EXCEPTION_SLAVE_OR_SERVER_FAILURE);
        return;
    case GN_WF_DROP: drop_client(s); return;
    case GN_WF_GARBAGE: {
        uint8_t g[24];
        for (size_t k = 0; k < sizeof g; k++)
            g[k] = (uint8_t)next_rand(s);
        g[0] = (uint8_t)(req[0] ^ 0x5a); /* never the transaction id / unit echoed back */
        write_all(s, g, sizeof g);
        return;
    }
    case GN_WF_CRC:
        gn_wire_lock(s->w);
        refresh(s, gn_wire_device(s->w, s->device));
        gn_wire_unlock(s->w);
        bad_crc_reply(s, req, len);
        return;
    default: break;
    }
    gn_wire_lock(s->w);
    dev = gn_wire_device(s->w, s->device);
    refresh(s, dev);
    gn_wire_unlock(s->w);
    if (modbus_reply(s->ctx, req, len, s->mb) < 0 && s->tcp) {
        drop_client(s);
        return;
    }
    int fc = req[modbus_get_header_length(s->ctx)];
    if (fc == 6 || fc == 16) {
        gn_wire_lock(s->w);
        act(s, gn_wire_device(s->w, s->device));
        gn_wire_unlock(s->w);
    }
}

static void *loop(void *arg)
{
    gn_wire_modbus *s = arg;
    while (!atomic_load(&s->stop)) {
        if (s->tcp && s->client_fd < 0) {
            if (wait_in(s->listen_fd) == 1)
                s->client_fd = modbus_tcp_accept(s->ctx, &s->listen_fd);
            continue;
        }
        int r = wait_in(fd_now(s));
        if (r < 0 && s->tcp)
            drop_client(s);
        if (r == 1)
            serve_one(s);
    }
    return NULL;
}

static int setup(gn_wire_modbus **out, gn_wire *w, const char *device, int unit, int tcp, gn_err *e)
{
    *out = NULL;
    if (!w || !device || strlen(device) >= 48)
        return gn_err_set(e, GN_EINVAL, "modbus server: bad hub or device name");
    gn_wire_lock(w);
    gn_dev *d = gn_wire_device(w, device);
    int is_axis = d && d->drv && d->drv->cls == GN_DEV_AXIS;
    gn_wire_unlock(w);
    if (!is_axis)
        return gn_err_set(e, GN_ENOTFOUND, "modbus server: '%s' is not an axis of the hub", device);
    gn_wire_modbus *s = calloc(1, sizeof *s);
    if (!s)
        return gn_err_set(e, GN_ENOMEM, "modbus server: out of memory");
    s->w = w;
    snprintf(s->device, sizeof s->device, "%s", device);
    s->unit = unit;
    s->tcp = tcp;
    s->listen_fd = s->client_fd = s->master_fd = s->slave_fd = -1;
    s->rng = 0x9e3779b9u ^ (uint32_t)unit;
    pthread_mutex_init(&s->mu, NULL);
    gn_modbus_map_default(&s->map);
    s->mb =
        modbus_mapping_new(0, 0, gn_modbus_map_holdings(&s->map), gn_modbus_map_inputs(&s->map));
    if (!s->mb) {
        gn_wire_modbus_stop(s);
        return gn_err_set(e, GN_ENOMEM, "modbus server %s: register mapping: %s", device,
                          modbus_strerror(errno));
    }
    *out = s;
    return 0;
}

static int start(gn_wire_modbus *s, gn_err *e)
{
    if (pthread_create(&s->th, NULL, loop, s)) {
        gn_wire_modbus_stop(s);
        return gn_err_set(e, GN_EIO, "modbus server: cannot start its thread");
    }
    s->running = 1;
    return 0;
}

int gn_wire_modbus_tcp(gn_wire_modbus **out, gn_wire *w, const char *device, int unit,
                       const char *host, int port, gn_err *e)
{
    gn_wire_modbus *s;
    int rc = setup(&s, w, device, unit, 1, e);
    if (rc)
        return rc;
    *out = NULL;
    s->ctx = modbus_new_tcp(host ? host : "127.0.0.1", port);
    if (!s->ctx || modbus_set_slave(s->ctx, unit) == -1 ||
        (s->listen_fd = modbus_tcp_listen(s->ctx, 1)) < 0) {
        rc = gn_err_set(e, GN_EIO, "modbus server %s: listen on %s:%d: %s", device,
                        host ? host : "127.0.0.1", port, modbus_strerror(errno));
        gn_wire_modbus_stop(s);
        return rc;
    }
    struct sockaddr_in a;
    socklen_t al = sizeof a;
    if (getsockname(s->listen_fd, (struct sockaddr *)&a, &al) == 0)
        s->port = ntohs(a.sin_port);
    if ((rc = start(s, e)))
        return rc;
    *out = s;
    return 0;
}

int gn_wire_modbus_rtu(gn_wire_modbus **out, gn_wire *w, const char *device, int unit,
                       const char *link, gn_err *e)
{
    gn_wire_modbus *s;
    int rc = setup(&s, w, device, unit, 0, e);
    if (rc)
        return rc;
    *out = NULL;
    char name[128];
    struct termios t;
    if (openpty(&s->master_fd, &s->slave_fd, name, NULL, NULL) == -1) {
        rc = gn_err_set(e, GN_EIO, "modbus server %s: openpty: %s", device, strerror(errno));
        gn_wire_modbus_stop(s);
        return rc;
    }
    snprintf(s->path, sizeof s->path, "%s", name);
    if (tcgetattr(s->slave_fd, &t) == 0) {
        cfmakeraw(&t);
        tcsetattr(s->slave_fd, TCSANOW, &t);
    }
    if (link && *link) {
        snprintf(s->link, sizeof s->link, "%s", link);
        unlink(link);
        if (symlink(s->path, link) == -1) {
            rc = gn_err_set(e, GN_EIO, "modbus server %s: symlink %s -> %s: %s", device, link,
                            s->path, strerror(errno));
            s->link[0] = '\0';
            gn_wire_modbus_stop(s);
            return rc;
        }
    }
    s->ctx = modbus_new_rtu("wire-modbus-pty", 19200, 'N', 8, 1);
    if (!s->ctx || modbus_set_slave(s->ctx, unit) == -1 ||
        modbus_set_socket(s->ctx, s->master_fd) == -1) {
        rc = gn_err_set(e, GN_EIO, "modbus server %s: RTU context: %s", device,
                        modbus_strerror(errno));
        gn_wire_modbus_stop(s);
        return rc;
    }
    if ((rc = start(s, e)))
        return rc;
    *out = s;
    return 0;
}

int gn_wire_modbus_port(const gn_wire_modbus *s)
{
    return s->tcp ? s->port : 0;
}

const char *gn_wire_modbus_path(const gn_wire_modbus *s)
{
    return s->path;
}

int gn_wire_modbus_inject(gn_wire_modbus *s, gn_wire_fault f, int count, gn_err *e)
{
    int ok = f == GN_WF_SILENCE || f == GN_WF_EXCEPTION || f == GN_WF_GARBAGE ||
             (f == GN_WF_CRC && !s->tcp) || (f == GN_WF_DROP && s->tcp);
    if (!ok)
        return gn_err_set(e, GN_EINVAL, "modbus server %s (%s): fault %d is not one it injects",
                          s->device, s->tcp ? "TCP" : "RTU", (int)f);
    if (count < 0)
        return gn_err_set(e, GN_EINVAL, "modbus server %s: fault count %d", s->device, count);
    pthread_mutex_lock(&s->mu);
    s->fault = f;
    s->fault_count = count;
    pthread_mutex_unlock(&s->mu);
    return 0;
}

unsigned long gn_wire_modbus_requests(const gn_wire_modbus *s)
{
    return atomic_load(&((gn_wire_modbus *)s)->requests);
}

void gn_wire_modbus_stop(gn_wire_modbus *s)
{
    if (!s)
        return;
    if (s->running) {
        atomic_store(&s->stop, 1);
        pthread_join(s->th, NULL);
    }
    if (s->client_fd >= 0)
        close(s->client_fd);
    if (s->listen_fd >= 0)
        close(s->listen_fd);
    if (s->master_fd >= 0)
        close(s->master_fd);
    if (s->slave_fd >= 0)
        close(s->slave_fd);
    if (s->link[0])
        unlink(s->link);
    if (s->ctx)
        modbus_free(s->ctx);
    if (s->mb)
        modbus_mapping_free(s->mb);
    pthread_mutex_destroy(&s->mu);
    free(s);
}
