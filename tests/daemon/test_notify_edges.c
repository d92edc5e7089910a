/* test_notify_edges.c — sd_notify corners test_notify leaves: an empty NOTIFY_SOCKET is
 * "not under systemd" (0); a path that does not fit a socket address is refused
 * (GN_EINVAL) without sending; a carriage return in a status becomes a space like a
 * newline (one STATUS= line); WATCHDOG_USEC that is not a whole decimal number (a suffix,
 * an overflow, a sign) means no watchdog, as does a WATCHDOG_PID that is not a number. */
#include "check.h"
#include "daemon.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

static char tmp[] = "/tmp/gn-test-notify2-XXXXXX";

int main(void)
{
    if (!mkdtemp(tmp))
        return 1;
    setenv("NOTIFY_SOCKET", "", 1);
    CHECK(gn_notify_ready() == 0);
    char longp[200];
    memset(longp, 'n', sizeof longp - 1);
    longp[0] = '/';
    longp[sizeof longp - 1] = 0;
    setenv("NOTIFY_SOCKET", longp, 1);
    CHECK(gn_notify_ready() == GN_EINVAL);

    /* A listening datagram socket. */
    char path[256];
    snprintf(path, sizeof path, "%s/notify.sock", tmp);
    int fd = socket(AF_UNIX, SOCK_DGRAM, 0);
    struct sockaddr_un sa = {.sun_family = AF_UNIX};
    memcpy(sa.sun_path, path, strlen(path) + 1);
    CHECK(fd >= 0 && bind(fd, (struct sockaddr *)&sa, sizeof sa) == 0);
    setenv("NOTIFY_SOCKET", path, 1);
    CHECK(gn_notify_status("a\rb\r\nc %d", 7) == 1);
    char buf[256];
    ssize_t n = recv(fd, buf, sizeof buf - 1, 0);
    buf[n > 0 ? n : 0] = 0;
    CHECK_MSG(strcmp(buf, "STATUS=a b  c 7") == 0, "'%s'", buf);
    close(fd);
    unsetenv("NOTIFY_SOCKET");

    const char *bad[] = {"12x", "99999999999999999999999", "-5", "+5", " 5", ""};
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        setenv("WATCHDOG_USEC", bad[k], 1);
        CHECK_MSG(gn_notify_watchdog_usec() == 0, "WATCHDOG_USEC='%s'", bad[k]);
    }
    setenv("WATCHDOG_USEC", "5000", 1);
    unsetenv("WATCHDOG_PID");
    CHECK(gn_notify_watchdog_usec() == 5000);
    setenv("WATCHDOG_PID", "self", 1); /* not a number: not this process */
    CHECK(gn_notify_watchdog_usec() == 0);
    char pid[32];
    snprintf(pid, sizeof pid, "%ldx", (long)getpid());
    setenv("WATCHDOG_PID", pid, 1);
    CHECK(gn_notify_watchdog_usec() == 0);
    unsetenv("WATCHDOG_PID");
    unsetenv("WATCHDOG_USEC");

    char cmd[128];
    snprintf(cmd, sizeof cmd, "rm -rf %s", tmp);
    CHECK(system(cmd) == 0);
    return check_done("test_notify_edges");
}
