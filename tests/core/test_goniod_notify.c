/* test_goniod_notify.c — the real goniod binary and systemd's notification protocol,
 * with a datagram socket of the test standing in for systemd: goniod asks for more
 * start-up time (EXTEND_TIMEOUT_USEC) before it opens the core, says READY=1 only once
 * the instrument is in its safe state and the control socket listens, feeds the
 * watchdog (WATCHDOG_USEC) while its sequencer is alive, and says STOPPING=1 on SIGTERM.
 * A second goniod on the same database is refused with one clear line and exit 1. */
#include "check.h"

#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

static char tmp[] = "/tmp/gn-test-gnotify-XXXXXX";
static char conf[300]; /* an empty goniod.ini: the defaults and the flags below */

static int bind_dgram(const char *path)
{
    int fd = socket(AF_UNIX, SOCK_DGRAM, 0);
    struct sockaddr_un sa;
    memset(&sa, 0, sizeof sa);
    sa.sun_family = AF_UNIX;
    if (strlen(path) >= sizeof sa.sun_path)
        return -1;
    memcpy(sa.sun_path, path, strlen(path) + 1);
    if (fd < 0 || bind(fd, (struct sockaddr *)&sa, sizeof sa) != 0) {
        perror("bind");
        return -1;
    }
    return fd;
}

/* The next datagram ("" when none within timeout_ms). */
static const char *next_msg(int fd, char *buf, size_t n, int timeout_ms)
{
    buf[0] = '\0';
    struct pollfd p = {.fd = fd, .events = POLLIN};
    if (poll(&p, 1, timeout_ms) == 1) {
        ssize_t got = recv(fd, buf, n - 1, 0);
        buf[got > 0 ? got : 0] = '\0';
    }
    return buf;
}

static pid_t start(const char *sock, const char *db, const char *notify, const char *log)
{
    pid_t pid = fork();
    if (pid == 0) {
        if (notify) {
            setenv("NOTIFY_SOCKET", notify, 1);
            setenv("WATCHDOG_USEC", "400000", 1);
        }
        freopen(log, "w", stderr);
        execl(GN_BINARY_DIR "/daemon/goniod", "goniod", "-c", conf, "--socket", sock,
              "--db", db, "--clock", "virtual", (char *)NULL);
        _exit(127);
    }
    return pid;
}

int main(void)
{
    if (!mkdtemp(tmp))
        return 1;
    char ns[300], sock[300], sock2[300], db[300], log[300], log2[300], buf[512];
    snprintf(ns, sizeof ns, "%s/notify", tmp);
    snprintf(sock, sizeof sock, "%s/g.sock", tmp);
    snprintf(sock2, sizeof sock2, "%s/g2.sock", tmp);
    snprintf(db, sizeof db, "%s/s.db", tmp);
    snprintf(log, sizeof log, "%s/g.log", tmp);
    snprintf(log2, sizeof log2, "%s/g2.log", tmp);
    snprintf(conf, sizeof conf, "%s/goniod.ini", tmp);
    FILE *cf = fopen(conf, "w");
    fclose(cf);
    int fd = bind_dgram(ns);
    CHECK(fd >= 0);
    pid_t pid = start(sock, db, ns, log);
    CHECK_MSG(strncmp(next_msg(fd, buf, sizeof buf, 10000), "EXTEND_TIMEOUT_USEC=", 20) == 0,
              "first message: '%s'", buf);
    CHECK_MSG(strcmp(next_msg(fd, buf, sizeof buf, 10000), "READY=1") == 0, "then: '%s'", buf);
    struct stat sb;
    CHECK(stat(sock, &sb) == 0 && S_ISSOCK(sb.st_mode)); /* listening before READY */
    int watchdog = 0;
    for (int k = 0; k < 40 && !watchdog; k++)
        watchdog = strcmp(next_msg(fd, buf, sizeof buf, 100), "WATCHDOG=1") == 0;
    CHECK_MSG(watchdog, "no WATCHDOG=1 from an idle, healthy goniod");

    /* A second daemon on the same database: refused, the first one unharmed. */
    pid_t p2 = start(sock2, db, NULL, log2);
    int st2 = 0;
    waitpid(p2, &st2, 0);
    CHECK(WIFEXITED(st2) && WEXITSTATUS(st2) == 1);
    FILE *f = fopen(log2, "r");
    char line[1024] = "";
    if (f) {
        if (!fgets(line, sizeof line, f))
            line[0] = 0;
        fclose(f);
    }
    CHECK_MSG(strstr(line, "another goniod") && strstr(line, db), "second goniod said: %s", line);
    CHECK(kill(pid, 0) == 0);

    kill(pid, SIGTERM);
    int stopping = 0;
    for (int k = 0; k < 40 && !stopping; k++)
        stopping = strcmp(next_msg(fd, buf, sizeof buf, 100), "STOPPING=1") == 0;
    CHECK(stopping);
    int st = 0;
    waitpid(pid, &st, 0);
    CHECK(WIFEXITED(st) && WEXITSTATUS(st) == 0);
    close(fd);
    char cmd[400];
    snprintf(cmd, sizeof cmd, "rm -rf %s", tmp);
    CHECK(system(cmd) == 0);
    return check_done("test_goniod_notify");
}
