/* notify.c — the sd_notify protocol without libsystemd: one datagram per message to the
 * Unix socket named by $NOTIFY_SOCKET (a path, or "@name" in the abstract namespace),
 * and the watchdog interval from $WATCHDOG_USEC/$WATCHDOG_PID (sd_watchdog_enabled(3)).
 * Outside systemd NOTIFY_SOCKET is unset and every call is a cheap no-op. */
#include "daemon.h"

#include <errno.h>
#include <fcntl.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#define STATUS_MAX 1024

int gn_notify(const char *msg)
{
    const char *name = getenv("NOTIFY_SOCKET");
    if (!name || !*name)
        return 0;
    struct sockaddr_un sa;
    memset(&sa, 0, sizeof sa);
    sa.sun_family = AF_UNIX;
    size_t n = strlen(name);
    if ((name[0] != '/' && name[0] != '@') || n >= sizeof sa.sun_path)
        return GN_EINVAL; /* e.g. "vsock:..." — not supported here */
    memcpy(sa.sun_path, name, n);
    if (name[0] == '@')
        sa.sun_path[0] = '\0'; /* abstract: the address length counts the bytes, no NUL */
    socklen_t len = (socklen_t)(offsetof(struct sockaddr_un, sun_path) + n + (name[0] == '/'));
    int fd = socket(AF_UNIX, SOCK_DGRAM, 0);
    if (fd < 0)
        return GN_EIO;
    int rc = 1;
    if (fcntl(fd, F_SETFD, FD_CLOEXEC) < 0 || fcntl(fd, F_SETFL, O_NONBLOCK) < 0)
        rc = GN_EIO;
    while (rc == 1 && sendto(fd, msg, strlen(msg), MSG_NOSIGNAL, (struct sockaddr *)&sa, len) < 0)
        if (errno != EINTR)
            rc = GN_EIO;
    close(fd);
    return rc;
}

int gn_notify_ready(void)
{
    return gn_notify("READY=1");
}

int gn_notify_stopping(void)
{
    return gn_notify("STOPPING=1");
}

int gn_notify_watchdog(void)
{
    return gn_notify("WATCHDOG=1");
}

int gn_notify_status(const char *fmt, ...)
{
    char buf[STATUS_MAX];
    memcpy(buf, "STATUS=", 7);
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf + 7, sizeof buf - 7, fmt, ap);
    va_end(ap);
    for (char *p = buf; *p; p++) /* one status line: a newline would start a new key */
        if (*p == '\n' || *p == '\r')
            *p = ' ';
    return gn_notify(buf);
}

int gn_notify_extend_timeout(unsigned long long usec)
{
    char buf[64];
    snprintf(buf, sizeof buf, "EXTEND_TIMEOUT_USEC=%llu", usec);
    return gn_notify(buf);
}

/* A positive decimal integer from the environment variable name, or 0. */
static unsigned long long env_ull(const char *name)
{
    const char *s = getenv(name);
    if (!s || *s < '0' || *s > '9')
        return 0;
    char *end;
    errno = 0;
    unsigned long long v = strtoull(s, &end, 10);
    return errno || *end ? 0 : v;
}

unsigned long long gn_notify_watchdog_usec(void)
{
    unsigned long long usec = env_ull("WATCHDOG_USEC");
    if (!usec)
        return 0;
    if (getenv("WATCHDOG_PID")) {
        unsigned long long pid = env_ull("WATCHDOG_PID");
        if (pid != (unsigned long long)getpid())
            return 0;
    }
    return usec;
}
