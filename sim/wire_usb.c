/* wire_usb.c — the tunnel simulator of the USB photometer head: a TCP server speaking
 * the tunnel messages of drivers/usb/seam_tunnel.c ([u8 'O'|'I'][u8 ep][u16 len][data])
 * that carry the head's bulk frames (drivers/usb/protocol.h), answered from the hub's
 * sim detector under the hub lock. One thread, one client at a time. Faults: SILENCE
 * (execute, send no reply), GARBAGE (a reply-sized run of bytes that is no frame),
 * PARTIAL (the first half of the reply frame as one short transfer), UNPLUG (drop the
 * client, refuse connections until gn_wire_usb_replug). inject and replug return once the
 * server thread has acted on them. */
#include "sim.h"
#include "usb/protocol.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

struct gn_wire_usb {
    gn_wire *w;
    char device[48], host[64];
    int port;
    int lfd, cfd;
    int wake[2]; /* self-pipe: inject/replug/stop wake the thread */
    pthread_t th;
    pthread_mutex_t mu;
    pthread_cond_t cv;
    /* under mu */
    int stop, unplugged, fault, fault_count;
    unsigned long requests, req_gen, done_gen;
    /* server thread only */
    unsigned last_err;
    int configured, streaming, have_first;
    double rate, first_t;
    uint8_t rx[GN_USB_FRAME_MAX], tx[4 + GN_USB_FRAME_MAX], pl[GN_USB_FRAME_MAX];
    gn_reading rd[GN_USB_STREAM_MAX];
    gn_usb_sample smp[GN_USB_STREAM_MAX];
};

static double mono(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* A listening socket on host:port (port 0: ephemeral); the port in *port. */
static int listen_on(const char *host, int *port, char *why, size_t wn)
{
    char ps[16];
    snprintf(ps, sizeof ps, "%d", *port);
    struct addrinfo hints = {0}, *ai = NULL;
    hints.ai_family = AF_UNSPEC;
    hints.ai_socktype = SOCK_STREAM;
    hints.ai_flags = AI_PASSIVE;
    int g = getaddrinfo(host, ps, &hints, &ai);
    if (g) {
        snprintf(why, wn, "%s:%d: %s", host, *port, gai_strerror(g));
        return -1;
    }
    int fd = socket(ai->ai_family, ai->ai_socktype | SOCK_CLOEXEC, ai->ai_protocol);
    int one = 1;
    if (fd >= 0)
        setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    if (fd < 0 || bind(fd, ai->ai_addr, ai->ai_addrlen) || listen(fd, 4)) {
        snprintf(why, wn, "%s:%d: %s", host, *port, strerror(errno));
        if (fd >= 0)
            close(fd);
        freeaddrinfo(ai);
        return -1;
    }
    freeaddrinfo(ai);
    struct sockaddr_storage ss;
    socklen_t sl = sizeof ss;
    getsockname(fd, (struct sockaddr *)&ss, &sl);
    *port = ntohs(ss.ss_family == AF_INET6 ? ((struct sockaddr_in6 *)&ss)->sin6_port
                                           : ((struct sockaddr_in *)&ss)->sin_port);
    return fd;
}

/* Exactly n bytes from fd within 1 s; 0, or -1 (EOF, error, timeout). */
static int recv_all(int fd, uint8_t *b, size_t n)
{
    double deadline = mono() + 1.0;
    size_t got = 0;
    while (got < n) {
        double left = deadline - mono();
        struct pollfd p = {fd, POLLIN, 0};
        if (left <= 0 || poll(&p, 1, (int)(left * 1000) + 1) <= 0)
            return -1;
        ssize_t r = recv(fd, b + got, n - got, 0);
        if (r <= 0)
            return -1;
        got += (size_t)r;
    }
    return 0;
}

static int send_all(int fd, const uint8_t *b, size_t n)
{
    size_t sent = 0;
    while (sent < n) {
        ssize_t r = send(fd, b + sent, n - sent, MSG_NOSIGNAL);
        if (r < 0 && errno == EINTR)
            continue;
        if (r <= 0)
            return -1;
        sent += (size_t)r;
    }
    return 0;
}

static unsigned status_of(int rc)
{
    return rc == 0                                ? GN_USB_ST_OK
           : (rc == GN_ERANGE || rc == GN_EINVAL) ? GN_USB_ST_RANGE
           : rc == GN_ESTATE                      ? GN_USB_ST_STATE
                                                  : GN_USB_ST_FAULT;
}

static unsigned wire_flags(unsigned f)
{
    return ((f & GN_READ_SATURATED) ? GN_USB_F_SATURATED : 0) |
           ((f & GN_READ_RANGED) ? GN_USB_F_RANGED : 0);
}

/* Execute one request on the sim detector (hub lock held by the caller); the reply
 * payload into s->pl, its length in *pn; returns the reply status. */
static unsigned execute(gn_wire_usb *s, gn_dev *dev, unsigned cmd, const uint8_t *p, size_t len,
                        size_t *pn)
{
    gn_err e;
    gn_err_clear(&e);
    *pn = 0;
    if (!dev)
        return GN_USB_ST_FAULT;
    switch (cmd) {
    case GN_USB_IDENT: {
        if (len)
            return GN_USB_ST_BADLEN;
        gn_usb_ident id = {.firmware = 0x00010000};
        snprintf(id.model, sizeof id.model, "GN-PH1 sim");
        snprintf(id.serial, sizeof id.serial, "SIM%.13s", s->device);
        *pn = gn_usb_ident_encode(s->pl, &id);
        return GN_USB_ST_OK;
    }
    case GN_USB_CONFIGURE: {
        gn_usb_config c;
        if (gn_usb_config_decode(p, len, &c))
            return GN_USB_ST_BADLEN;
        gn_detector_cfg dc = {c.gain, c.integ_us * 1e-6, c.rate_mhz * 1e-3};
        int rc = gn_detector_configure(dev, &dc, &e);
        if (rc == 0 && c.rate_mhz > 0)
            s->rate = c.rate_mhz * 1e-3;
        return status_of(rc);
    }
    case GN_USB_READ: {
        if (len)
            return GN_USB_ST_BADLEN;
        gn_reading r;
        int rc = gn_detector_read(dev, &r, &e);
        if (rc)
            return status_of(rc);
        gn_usb_sample sm = {0, r.value, r.gain, wire_flags(r.flags)};
        *pn = gn_usb_read_encode(s->pl, &sm);
        return GN_USB_ST_OK;
    }
    case GN_USB_STREAM_START: {
        if (len)
            return GN_USB_ST_BADLEN;
        int rc = gn_detector_stream_start(dev, &e);
        if (rc == 0) {
            s->streaming = 1;
            s->have_first = 0;
        }
        return status_of(rc);
    }
    case GN_USB_STREAM_READ: {
        unsigned max;
        if (gn_usb_sreq_decode(p, len, &max))
            return GN_USB_ST_BADLEN;
        if (max > GN_USB_STREAM_MAX)
            max = GN_USB_STREAM_MAX;
        size_t n = 0;
        int rc = gn_detector_stream_read(dev, s->rd, max, &n, &e);
        if (rc)
            return status_of(rc);
        /* Ticks: periods since the stream's first reading (the first period's). */
        for (size_t k = 0; k < n; k++) {
            if (!s->have_first) {
                s->first_t = s->rd[k].t;
                s->have_first = 1;
            }
            double tk = floor((s->rd[k].t - s->first_t) * s->rate + 0.5);
            s->smp[k] = (gn_usb_sample){tk > 0 ? (uint32_t)tk : 0, s->rd[k].value, s->rd[k].gain,
                                        wire_flags(s->rd[k].flags)};
        }
        *pn = gn_usb_stream_encode(s->pl, s->smp, n);
        return GN_USB_ST_OK;
    }
    case GN_USB_STREAM_STOP: {
        if (len)
            return GN_USB_ST_BADLEN;
        int rc = gn_detector_stream_stop(dev, &e);
        if (rc == 0)
            s->streaming = 0;
        return status_of(rc);
    }
    case GN_USB_STATUS:
        if (len)
            return GN_USB_ST_BADLEN;
        *pn = gn_usb_status_encode(s->pl, s->last_err, s->streaming);
        return GN_USB_ST_OK;
    default: return GN_USB_ST_BADCMD;
    }
}

/* One tunnel message from the client; -1 drops the connection. */
static int serve_one(gn_wire_usb *s)
{
    uint8_t h[4];
    if (recv_all(s->cfd, h, 4))
        return -1;
    size_t len = (size_t)h[2] | (size_t)h[3] << 8;
    if (h[0] != 'O' || h[1] != GN_USB_EP_OUT || len > sizeof s->rx)
        return -1;
    if (recv_all(s->cfd, s->rx, len))
        return -1;
    unsigned cmd, seq;
    const uint8_t *p;
    size_t pl, pn = 0;
    char why[128];
    unsigned st;
    if (gn_usb_req_parse(s->rx, len, &cmd, &seq, &p, &pl, why, sizeof why)) {
        if (len < 2)
            return 0; /* nothing to answer to */
        cmd = s->rx[0];
        seq = s->rx[1];
        st = GN_USB_ST_BADLEN;
    } else {
        gn_wire_lock(s->w);
        st = execute(s, gn_wire_device(s->w, s->device), cmd, p, pl, &pn);
        gn_wire_unlock(s->w);
    }
    if (st != GN_USB_ST_OK) {
        s->last_err = st;
        pn = 0;
    }
    int fault = 0;
    pthread_mutex_lock(&s->mu);
    s->requests++;
    if (s->fault_count > 0) {
        fault = s->fault;
        s->fault_count--;
    }
    pthread_mutex_unlock(&s->mu);
    size_t n = gn_usb_rep_build(s->tx + 4, sizeof s->tx - 4, cmd & 0x7f, seq, st, s->pl, pn);
    if (fault == GN_WF_SILENCE)
        return 0;
    if (fault == GN_WF_GARBAGE)
        for (size_t k = 0; k < n; k++)
            s->tx[4 + k] = (uint8_t)(0xa5 + 37 * k);
    if (fault == GN_WF_PARTIAL)
        n /= 2;
    s->tx[0] = 'I';
    s->tx[1] = GN_USB_EP_IN;
    s->tx[2] = (uint8_t)(n & 0xff);
    s->tx[3] = (uint8_t)(n >> 8);
    return send_all(s->cfd, s->tx, n + 4);
}

static void *run(void *arg)
{
    gn_wire_usb *s = arg;
    for (;;) {
        pthread_mutex_lock(&s->mu);
        int stop = s->stop;
        if (s->unplugged) {
            if (s->cfd >= 0)
                close(s->cfd);
            if (s->lfd >= 0)
                close(s->lfd);
            s->cfd = s->lfd = -1;
        } else if (s->lfd < 0) {
            char why[128];
            int port = s->port;
            s->lfd = listen_on(s->host, &port, why, sizeof why);
        }
        s->done_gen = s->req_gen;
        pthread_cond_broadcast(&s->cv);
        pthread_mutex_unlock(&s->mu);
        if (stop)
            break;
        struct pollfd p[2] = {{s->wake[0], POLLIN, 0}, {s->cfd >= 0 ? s->cfd : s->lfd, POLLIN, 0}};
        int np = p[1].fd >= 0 ? 2 : 1;
        if (poll(p, (nfds_t)np, 200) <= 0)
            continue;
        if (p[0].revents) {
            char c[16];
            while (read(s->wake[0], c, sizeof c) == (ssize_t)sizeof c)
                ;
            continue;
        }
        if (np < 2 || !p[1].revents)
            continue;
        if (s->cfd < 0) {
            int fd = accept(s->lfd, NULL, NULL);
            if (fd >= 0) {
                int one = 1;
                setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
                s->cfd = fd;
            }
        } else if (serve_one(s)) {
            close(s->cfd);
            s->cfd = -1;
        }
    }
    if (s->cfd >= 0)
        close(s->cfd);
    if (s->lfd >= 0)
        close(s->lfd);
    return NULL;
}

/* Tell the thread and wait until it has looked at the new state. Caller holds mu. */
static void kick(gn_wire_usb *s)
{
    unsigned long g = ++s->req_gen;
    char c = 1;
    if (write(s->wake[1], &c, 1) < 0) {
        /* pipe full: the thread is awake anyway */
    }
    while (s->done_gen < g)
        pthread_cond_wait(&s->cv, &s->mu);
}

int gn_wire_usb_tcp(gn_wire_usb **out, gn_wire *w, const char *device, const char *host, int port,
                    gn_err *e)
{
    *out = NULL;
    gn_wire_usb *s = calloc(1, sizeof *s);
    if (!s)
        return gn_err_set(e, GN_ENOMEM, "usb tunnel simulator: out of memory");
    s->w = w;
    snprintf(s->device, sizeof s->device, "%s", device);
    snprintf(s->host, sizeof s->host, "%s", host && *host ? host : "127.0.0.1");
    s->cfd = -1;
    s->rate = gn_sim_world_config(gn_wire_world(w))->model.det.rate_hz;
    char why[160];
    s->port = port;
    s->lfd = listen_on(s->host, &s->port, why, sizeof why);
    if (s->lfd < 0) {
        free(s);
        return gn_err_set(e, GN_EIO, "usb tunnel simulator: listen %s", why);
    }
    s->wake[0] = s->wake[1] = -1;
    if (pipe(s->wake) || fcntl(s->wake[0], F_SETFL, O_NONBLOCK) ||
        fcntl(s->wake[1], F_SETFL, O_NONBLOCK)) {
        int err = errno;
        for (int k = 0; k < 2; k++)
            if (s->wake[k] >= 0)
                close(s->wake[k]);
        close(s->lfd);
        free(s);
        return gn_err_set(e, GN_EIO, "usb tunnel simulator: pipe: %s", strerror(err));
    }
    pthread_mutex_init(&s->mu, NULL);
    pthread_cond_init(&s->cv, NULL);
    if (pthread_create(&s->th, NULL, run, s)) {
        close(s->lfd);
        close(s->wake[0]);
        close(s->wake[1]);
        pthread_mutex_destroy(&s->mu);
        pthread_cond_destroy(&s->cv);
        free(s);
        return gn_err_set(e, GN_EIO, "usb tunnel simulator: cannot start its thread");
    }
    *out = s;
    return 0;
}

int gn_wire_usb_port(const gn_wire_usb *s)
{
    return s->port;
}

int gn_wire_usb_inject(gn_wire_usb *s, gn_wire_fault f, int count, gn_err *e)
{
    if (f != GN_WF_SILENCE && f != GN_WF_GARBAGE && f != GN_WF_PARTIAL && f != GN_WF_UNPLUG)
        return gn_err_set(e, GN_EINVAL,
                          "usb tunnel simulator: fault %d: the USB head has SILENCE, GARBAGE, "
                          "PARTIAL and UNPLUG",
                          (int)f);
    if (count < 0)
        return gn_err_set(e, GN_EINVAL, "usb tunnel simulator: fault count %d < 0", count);
    pthread_mutex_lock(&s->mu);
    if (f == GN_WF_UNPLUG) {
        s->unplugged = 1;
        kick(s);
    } else {
        s->fault = f;
        s->fault_count = count;
    }
    pthread_mutex_unlock(&s->mu);
    return 0;
}

void gn_wire_usb_replug(gn_wire_usb *s)
{
    pthread_mutex_lock(&s->mu);
    s->unplugged = 0;
    kick(s);
    pthread_mutex_unlock(&s->mu);
}

unsigned long gn_wire_usb_requests(const gn_wire_usb *s)
{
    gn_wire_usb *m = (gn_wire_usb *)s;
    pthread_mutex_lock(&m->mu);
    unsigned long n = m->requests;
    pthread_mutex_unlock(&m->mu);
    return n;
}

void gn_wire_usb_stop(gn_wire_usb *s)
{
    if (!s)
        return;
    pthread_mutex_lock(&s->mu);
    s->stop = 1;
    kick(s);
    pthread_mutex_unlock(&s->mu);
    pthread_join(s->th, NULL);
    close(s->wake[0]);
    close(s->wake[1]);
    pthread_mutex_destroy(&s->mu);
    pthread_cond_destroy(&s->cv);
    free(s);
}
