/* test_tr_net.c — gn_tr over TCP and over a tty: a hand-written TCP server that answers
 * one query per connection and then hangs up, so the second query must reconnect and
 * retry (GN_TR_TCP); and a pty pair (openpty) whose master the test drives while the
 * transport opens the slave path raw (GN_TR_TTY). */
#include "check.h"
#include "drivers.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <pthread.h>
#include <pty.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

typedef struct server {
    int lfd, accepted;
    char got[2][32];
} server;

/* Two connections: each reads one command line, answers "R<n>", closes. */
static void *serve(void *arg)
{
    server *s = arg;
    for (int k = 0; k < 2; k++) {
        int c = accept(s->lfd, NULL, NULL);
        if (c < 0)
            return NULL;
        s->accepted++;
        ssize_t r = read(c, s->got[k], sizeof s->got[k] - 1);
        if (r > 0)
            s->got[k][r] = '\0';
        char reply[8];
        snprintf(reply, sizeof reply, "R%d\n", k + 1);
        (void)!write(c, reply, strlen(reply));
        close(c);
    }
    return NULL;
}

/* Answers one line on the pty master with a fixed identity. */
static void *instrument(void *arg)
{
    int m = *(int *)arg;
    char buf[64];
    size_t n = 0;
    while (n < sizeof buf - 1) {
        ssize_t r = read(m, buf + n, sizeof buf - 1 - n);
        if (r <= 0)
            return NULL;
        n += (size_t)r;
        if (memchr(buf, '\n', n))
            break;
    }
    buf[n] = '\0';
    const char *reply = strcmp(buf, "*IDN?\n") == 0 ? "SIM,PTY,1\n" : "WRONG\n";
    (void)!write(m, reply, strlen(reply));
    return NULL;
}

int main(void)
{
    gn_err e;
    char line[64];

    /* TCP: reconnect after the server closed. */
    server s = {0};
    struct sockaddr_in a = {.sin_family = AF_INET};
    inet_pton(AF_INET, "127.0.0.1", &a.sin_addr);
    socklen_t len = sizeof a;
    s.lfd = socket(AF_INET, SOCK_STREAM, 0);
    CHECK(bind(s.lfd, (struct sockaddr *)&a, sizeof a) == 0 && listen(s.lfd, 2) == 0);
    getsockname(s.lfd, (struct sockaddr *)&a, &len);
    pthread_t th;
    pthread_create(&th, NULL, serve, &s);
    gn_tr_cfg c = {.kind = GN_TR_TCP, .port = ntohs(a.sin_port), .timeout = 0.5, .retries = 2};
    snprintf(c.host, sizeof c.host, "127.0.0.1");
    gn_tr *t = NULL;
    gn_err_clear(&e);
    CHECK_MSG(gn_tr_open(&t, &c, "tcp-test", &e) == 0, "%s", e.msg);
    if (t) {
        CHECK(gn_tr_query(t, "A?", line, sizeof line, &e) == 0 && strcmp(line, "R1") == 0);
        gn_err_clear(&e);
        CHECK_MSG(gn_tr_query(t, "B?", line, sizeof line, &e) == 0, "%s", e.msg);
        CHECK(strcmp(line, "R2") == 0);
    }
    pthread_join(th, NULL);
    CHECK(s.accepted == 2);
    CHECK(strcmp(s.got[0], "A?\n") == 0 && strcmp(s.got[1], "B?\n") == 0);
    /* Nobody listens now: the next query fails clearly, after its retries. */
    close(s.lfd);
    gn_err_clear(&e);
    if (t) {
        CHECK(gn_tr_query(t, "C?", line, sizeof line, &e) == GN_EIO);
        CHECK_MSG(strstr(e.msg, "'C?'") && (strstr(e.msg, "connect") || strstr(e.msg, "lost")),
                  "%s", e.msg);
    }
    gn_tr_close(t);

    /* Refused connection at open (nobody listening: GN_ENOTFOUND) names host and port. */
    gn_err_clear(&e);
    CHECK(gn_tr_open(&t, &c, "tcp-test", &e) == GN_ENOTFOUND);
    CHECK_MSG(strstr(e.msg, "127.0.0.1") != NULL, "%s", e.msg);

    /* tty: a pty pair. */
    int m, sl;
    char name[128];
    CHECK(openpty(&m, &sl, name, NULL, NULL) == 0);
    struct termios tio;
    tcgetattr(sl, &tio);
    cfmakeraw(&tio);
    tcsetattr(sl, TCSANOW, &tio);
    gn_tr_cfg tc = {.kind = GN_TR_TTY, .baud = 115200, .timeout = 0.5};
    snprintf(tc.path, sizeof tc.path, "%s", name);
    gn_err_clear(&e);
    CHECK_MSG(gn_tr_open(&t, &tc, "tty-test", &e) == 0, "%s", e.msg);
    if (t) {
        pthread_create(&th, NULL, instrument, &m);
        gn_err_clear(&e);
        CHECK_MSG(gn_tr_query(t, "*IDN?", line, sizeof line, &e) == 0, "%s", e.msg);
        CHECK(strcmp(line, "SIM,PTY,1") == 0);
        pthread_join(th, NULL);
        gn_err_clear(&e);
        CHECK(gn_tr_read_line(t, line, sizeof line, &e) == GN_EIO); /* silent master */
        gn_tr_close(t);
    }
    tc.baud = 12345;
    gn_err_clear(&e);
    CHECK(gn_tr_open(&t, &tc, "tty-test", &e) == GN_EINVAL);
    close(sl);
    close(m);
    return check_done("test_tr_net");
}
