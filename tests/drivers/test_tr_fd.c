/* test_tr_fd.c — gn_tr over a socketpair (GN_TR_FD), the test playing the instrument on
 * the other end with bytes written by hand: framing across and within writes, the three
 * terminators, over-long lines, garbage, silence and partial lines at the timeout, the
 * query's stale-input flush, pacing seen by the peer as separate writes, byte counts and
 * a lost link. */
#include "check.h"
#include "drivers.h"

#include <pthread.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

static void nap(double s)
{
    struct timespec ts = {(time_t)s, (long)((s - (double)(time_t)s) * 1e9)};
    nanosleep(&ts, NULL);
}

static gn_tr *open_fd(int fd, const char *eol, double pace)
{
    gn_tr_cfg c = {.kind = GN_TR_FD, .fd = fd, .timeout = 0.2, .pace = pace};
    snprintf(c.eol, sizeof c.eol, "%s", eol);
    gn_tr *t = NULL;
    gn_err e;
    gn_err_clear(&e);
    int rc = gn_tr_open(&t, &c, "fd-test", &e);
    CHECK_MSG(rc == 0, "%s", e.msg);
    return t;
}

static void put(int fd, const char *s, size_t n)
{
    CHECK(write(fd, s, n) == (ssize_t)n);
}

/* Writes chunks with a gap before each, from its own thread. */
typedef struct chunks {
    int fd;
    const char *part[4];
} chunks;

static void *write_chunks(void *arg)
{
    chunks *c = arg;
    for (int k = 0; k < 4 && c->part[k]; k++) {
        nap(0.03);
        if (write(c->fd, c->part[k], strlen(c->part[k])) < 0)
            break;
    }
    return NULL;
}

/* Reads each arrival separately until `lines` newlines came. */
typedef struct peer_reads {
    int fd, lines;
    char got[8][64];
    int n;
} peer_reads;

static void *read_arrivals(void *arg)
{
    peer_reads *p = arg;
    int nl = 0;
    while (nl < p->lines && p->n < 8) {
        ssize_t r = read(p->fd, p->got[p->n], sizeof p->got[0] - 1);
        if (r <= 0)
            break;
        p->got[p->n][r] = '\0';
        for (ssize_t k = 0; k < r; k++)
            nl += p->got[p->n][k] == '\n';
        p->n++;
    }
    return NULL;
}

/* Answers one query line with "ANS" after checking what it received. */
static void *answer(void *arg)
{
    int fd = *(int *)arg;
    char buf[64];
    ssize_t r = read(fd, buf, sizeof buf - 1);
    if (r > 0) {
        buf[r] = '\0';
        if (strcmp(buf, "Q?\n") == 0)
            (void)!write(fd, "ANS\n", 4);
        else
            (void)!write(fd, "WRONG\n", 6);
    }
    return NULL;
}

int main(void)
{
    int sv[2];
    char line[64];
    gn_err e;
    CHECK(socketpair(AF_UNIX, SOCK_STREAM, 0, sv) == 0);
    gn_tr *t = open_fd(sv[0], "\n", 0);

    /* A line split across writes. */
    chunks ch = {sv[1], {"HEL", "LO", "\n", NULL}};
    pthread_t th;
    pthread_create(&th, NULL, write_chunks, &ch);
    gn_err_clear(&e);
    CHECK_MSG(gn_tr_read_line(t, line, sizeof line, &e) == 0, "%s", e.msg);
    CHECK(strcmp(line, "HELLO") == 0);
    pthread_join(th, NULL);

    /* Two lines in one write. */
    put(sv[1], "A1\nB2\n", 6);
    CHECK(gn_tr_read_line(t, line, sizeof line, &e) == 0 && strcmp(line, "A1") == 0);
    CHECK(gn_tr_read_line(t, line, sizeof line, &e) == 0 && strcmp(line, "B2") == 0);

    /* Over-long line: GN_EFORMAT, and the next line works. */
    put(sv[1], "0123456789ABCDEF\n", 17);
    gn_err_clear(&e);
    CHECK(gn_tr_read_line(t, line, 8, &e) == GN_EFORMAT);
    CHECK_MSG(strstr(e.msg, "too long") != NULL, "%s", e.msg);
    put(sv[1], "OK\n", 3);
    CHECK(gn_tr_read_line(t, line, sizeof line, &e) == 0 && strcmp(line, "OK") == 0);

    /* Over-long with its tail still arriving: the tail is not taken for the next line. */
    chunks lc = {sv[1], {"AAAAAAAAAAAAAAAAAAAA", "BBB\nOK3\n", NULL, NULL}};
    pthread_create(&th, NULL, write_chunks, &lc);
    gn_err_clear(&e);
    CHECK(gn_tr_read_line(t, line, 8, &e) == GN_EFORMAT);
    pthread_join(th, NULL);
    CHECK(gn_tr_read_line(t, line, sizeof line, &e) == 0 && strcmp(line, "OK3") == 0);

    /* Garbage bytes. */
    put(sv[1],
        "AB\x01\xff"
        "CD\n",
        7);
    gn_err_clear(&e);
    CHECK(gn_tr_read_line(t, line, sizeof line, &e) == GN_EFORMAT);
    CHECK_MSG(strstr(e.msg, "garbage") && strstr(e.msg, "0x01"), "%s", e.msg);
    put(sv[1], "OK2\n", 4);
    CHECK(gn_tr_read_line(t, line, sizeof line, &e) == 0 && strcmp(line, "OK2") == 0);

    /* Silence, then a partial line, at the timeout. */
    gn_err_clear(&e);
    CHECK(gn_tr_read_line(t, line, sizeof line, &e) == GN_EIO);
    CHECK_MSG(strstr(e.msg, "timeout") && strstr(e.msg, "no reply"), "%s", e.msg);
    put(sv[1], "XY", 2);
    gn_err_clear(&e);
    CHECK(gn_tr_read_line(t, line, sizeof line, &e) == GN_EIO);
    CHECK_MSG(strstr(e.msg, "partial line 'XY'") != NULL, "%s", e.msg);
    put(sv[1], "Z\n", 2); /* the partial bytes were dropped: only the new line comes */
    CHECK(gn_tr_read_line(t, line, sizeof line, &e) == 0 && strcmp(line, "Z") == 0);

    /* Query: stale input flushed, the command goes out with its terminator. */
    put(sv[1], "STALE\n", 6);
    nap(0.02);
    pthread_create(&th, NULL, answer, &sv[1]);
    gn_err_clear(&e);
    CHECK_MSG(gn_tr_query(t, "Q?", line, sizeof line, &e) == 0, "%s", e.msg);
    CHECK(strcmp(line, "ANS") == 0);
    pthread_join(th, NULL);

    /* Counts, by hand: the peer wrote 3+2+1 +6 +17 +3 +20+8 +7 +4 +2 +2 +6 +4 = 85 bytes;
     * we wrote "Q?\n" = 3. */
    unsigned long long nw, nr;
    gn_tr_counts(t, &nw, &nr);
    CHECK(nw == 3);
    CHECK_MSG(nr == 85, "read %llu", nr);
    gn_tr_close(t);

    /* Terminators: CR LF and CR, both ways. */
    t = open_fd(sv[0], "\r\n", 0);
    CHECK(gn_tr_send_line(t, "CMD", &e) == 0);
    char raw[16] = {0};
    CHECK(read(sv[1], raw, sizeof raw - 1) == 5 && memcmp(raw, "CMD\r\n", 5) == 0);
    put(sv[1], "X1\r\n", 4);
    CHECK(gn_tr_read_line(t, line, sizeof line, &e) == 0 && strcmp(line, "X1") == 0);
    gn_tr_close(t);
    t = open_fd(sv[0], "\r", 0);
    put(sv[1], "Y1\rY2\r", 6);
    CHECK(gn_tr_read_line(t, line, sizeof line, &e) == 0 && strcmp(line, "Y1") == 0);
    CHECK(gn_tr_read_line(t, line, sizeof line, &e) == 0 && strcmp(line, "Y2") == 0);
    put(sv[1], "W\n", 2); /* LF is not the terminator here: a control byte */
    gn_err_clear(&e);
    CHECK(gn_tr_read_line(t, line, sizeof line, &e) == GN_EFORMAT);
    gn_tr_close(t);

    /* Pacing: with pace the peer sees each line arrive alone; without, a peer that reads
     * after the writes gets them in one read (so the first check can fail). */
    t = open_fd(sv[0], "\n", 0.25);
    peer_reads pr = {.fd = sv[1], .lines = 3};
    pthread_create(&th, NULL, read_arrivals, &pr);
    CHECK(gn_tr_send_line(t, "L1", &e) == 0);
    CHECK(gn_tr_send_line(t, "L2", &e) == 0);
    CHECK(gn_tr_send_line(t, "L3", &e) == 0);
    pthread_join(th, NULL);
    CHECK_MSG(pr.n == 3, "peer saw %d reads", pr.n);
    CHECK(strcmp(pr.got[0], "L1\n") == 0 && strcmp(pr.got[1], "L2\n") == 0 &&
          strcmp(pr.got[2], "L3\n") == 0);
    gn_tr_close(t);
    t = open_fd(sv[0], "\n", 0);
    CHECK(gn_tr_send_line(t, "L1", &e) == 0 && gn_tr_send_line(t, "L2", &e) == 0 &&
          gn_tr_send_line(t, "L3", &e) == 0);
    peer_reads pr2 = {.fd = sv[1], .lines = 3};
    read_arrivals(&pr2);
    CHECK(pr2.n == 1 && strcmp(pr2.got[0], "L1\nL2\nL3\n") == 0);

    /* A lost link. */
    close(sv[1]);
    gn_err_clear(&e);
    CHECK(gn_tr_read_line(t, line, sizeof line, &e) == GN_EIO);
    CHECK_MSG(strstr(e.msg, "connection lost") != NULL, "%s", e.msg);
    gn_err_clear(&e);
    CHECK(gn_tr_reconnect(t, &e) == GN_ESTATE); /* a caller's fd is never reopened */
    gn_tr_close(t);
    close(sv[0]);
    return check_done("test_tr_fd");
}
