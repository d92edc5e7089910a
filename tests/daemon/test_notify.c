/* test_notify.c — sd_notify without systemd: a datagram socket bound by the test (a path,
 * then an abstract "@name") stands in for systemd's; NOTIFY_SOCKET points at it and the
 * messages READY=1, STATUS=..., WATCHDOG=1, EXTEND_TIMEOUT_USEC, STOPPING=1 must arrive
 * exactly. Also: no NOTIFY_SOCKET is a no-op, an unsupported address is an error, and
 * the watchdog interval honours WATCHDOG_USEC and WATCHDOG_PID. */
#include "check.h"
#include "daemon.h"

#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

static char tmp[] = "/tmp/gn-test-notify-XXXXXX";

/* Bind a datagram socket at name ("@x": abstract). Returns the fd or -1. */
static int bind_dgram(const char *name)
{
    int fd = socket(AF_UNIX, SOCK_DGRAM, 0);
    struct sockaddr_un sa;
    memset(&sa, 0, sizeof sa);
    sa.sun_family = AF_UNIX;
    size_t n = strlen(name);
    memcpy(sa.sun_path, name, n);
    socklen_t len = (socklen_t)(offsetof(struct sockaddr_un, sun_path) + n);
    if (name[0] == '@')
        sa.sun_path[0] = '\0';
    else
        len++;
    if (fd < 0 || bind(fd, (struct sockaddr *)&sa, len) != 0) {
        perror("bind");
        if (fd >= 0)
            close(fd);
        return -1;
    }
    return fd;
}

/* The next datagram as a string ("" when none arrives within 1 s). */
static const char *next_msg(int fd, char *buf, size_t n)
{
    buf[0] = '\0';
    struct pollfd p = {.fd = fd, .events = POLLIN};
    if (poll(&p, 1, 1000) == 1) {
        ssize_t got = recv(fd, buf, n - 1, 0);
        buf[got > 0 ? got : 0] = '\0';
    }
    return buf;
}

static void run_sequence(int fd)
{
    char buf[2048];
    CHECK(gn_notify_ready() == 1);
    CHECK(strcmp(next_msg(fd, buf, sizeof buf), "READY=1") == 0);
    CHECK(gn_notify_status("run %d: step %d/%d\n(paused: %s)", 12, 1234, 48000, "lamp") == 1);
    CHECK_MSG(strcmp(next_msg(fd, buf, sizeof buf), "STATUS=run 12: step 1234/48000 (paused: lamp)") ==
                  0,
              "%s", buf);
    for (int k = 0; k < 3; k++) {
        CHECK(gn_notify_watchdog() == 1);
        CHECK(strcmp(next_msg(fd, buf, sizeof buf), "WATCHDOG=1") == 0);
    }
    CHECK(gn_notify_extend_timeout(30000000ULL) == 1);
    CHECK(strcmp(next_msg(fd, buf, sizeof buf), "EXTEND_TIMEOUT_USEC=30000000") == 0);
    CHECK(gn_notify_stopping() == 1);
    CHECK(strcmp(next_msg(fd, buf, sizeof buf), "STOPPING=1") == 0);
    CHECK(gn_notify("READY=1\nSTATUS=two lines") == 1);
    CHECK(strcmp(next_msg(fd, buf, sizeof buf), "READY=1\nSTATUS=two lines") == 0);
}

int main(void)
{
    if (!mkdtemp(tmp))
        return 1;
    unsetenv("NOTIFY_SOCKET");
    CHECK(gn_notify_ready() == 0); /* not under systemd: nothing to do */

    char path[300];
    snprintf(path, sizeof path, "%s/notify", tmp);
    int fd = bind_dgram(path);
    CHECK(fd >= 0);
    setenv("NOTIFY_SOCKET", path, 1);
    if (fd >= 0)
        run_sequence(fd);
    close(fd);
    unlink(path);
    CHECK(gn_notify_ready() == GN_EIO); /* the socket is gone */

    char abs[64];
    snprintf(abs, sizeof abs, "@gn-test-notify-%ld", (long)getpid());
    fd = bind_dgram(abs);
    CHECK(fd >= 0);
    setenv("NOTIFY_SOCKET", abs, 1);
    if (fd >= 0)
        run_sequence(fd);
    close(fd);

    setenv("NOTIFY_SOCKET", "vsock:2:1234", 1);
    CHECK(gn_notify_ready() == GN_EINVAL);
    unsetenv("NOTIFY_SOCKET");

    unsetenv("WATCHDOG_USEC");
    unsetenv("WATCHDOG_PID");
    CHECK(gn_notify_watchdog_usec() == 0);
    setenv("WATCHDOG_USEC", "200000", 1);
    CHECK(gn_notify_watchdog_usec() == 200000);
    char pid[32];
    snprintf(pid, sizeof pid, "%ld", (long)getpid());
    setenv("WATCHDOG_PID", pid, 1);
    CHECK(gn_notify_watchdog_usec() == 200000);
    snprintf(pid, sizeof pid, "%ld", (long)getpid() + 1);
    setenv("WATCHDOG_PID", pid, 1);
    CHECK(gn_notify_watchdog_usec() == 0); /* meant for another process */
    unsetenv("WATCHDOG_PID");
    setenv("WATCHDOG_USEC", "20x", 1);
    CHECK(gn_notify_watchdog_usec() == 0);
    setenv("WATCHDOG_USEC", "-5", 1);
    CHECK(gn_notify_watchdog_usec() == 0);
    unsetenv("WATCHDOG_USEC");
    rmdir(tmp);
    return check_done("test_notify");
}
