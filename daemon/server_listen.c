/* server_listen.c — the control server's listening sockets: the Unix socket (mode 0660,
 * a stale socket file replaced, a live daemon on it refused) and the optional TCP
 * listener bound to 127.0.0.1 only. Both are non-blocking and close-on-exec. */
#define GN_LOG_PREFIX "server"
#include "server_int.h"

#include <errno.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#define LISTEN_BACKLOG 64
#define SOCKET_MODE 0660
#define DIR_MODE 0750

/* Make fd non-blocking and close-on-exec: 0, or -1 with errno. */
static int set_flags(int fd)
{
    int fl = fcntl(fd, F_GETFL);
    if (fl < 0 || fcntl(fd, F_SETFL, fl | O_NONBLOCK) < 0 || fcntl(fd, F_SETFD, FD_CLOEXEC) < 0)
        return -1;
    return 0;
}

/* Report the failed call what (errno) on name, close fd and unlink the socket file
 * created at unlink_path (NULL: none yet); returns GN_EIO. */
static int fail(int fd, const char *unlink_path, const char *name, const char *what, gn_err *e)
{
    int rc = gn_err_set(e, GN_EIO, "%s: %s: %s", name, what, strerror(errno));
    close(fd);
    if (unlink_path)
        unlink(unlink_path);
    return rc;
}

/* Create path's parent directory when it is missing (one level only). */
static int make_parent(const char *path, gn_err *e)
{
    char dir[sizeof ((struct sockaddr_un *)0)->sun_path];
    snprintf(dir, sizeof dir, "%s", path);
    char *slash = strrchr(dir, '/');
    if (!slash || slash == dir)
        return 0;
    *slash = '\0';
    struct stat st;
    if (stat(dir, &st) == 0)
        return 0;
    if (mkdir(dir, DIR_MODE) != 0 && errno != EEXIST)
        return gn_err_set(e, GN_EIO, "%s: cannot create the socket directory: %s", dir,
                          strerror(errno));
    return 0;
}

/* Whether something accepts connections on the socket file at sa: 1 live, 0 stale
 * (nobody listening), negative GN_E* when it cannot tell. */
static int socket_live(const struct sockaddr_un *sa, const char *path, gn_err *e)
{
    int fd = socket(AF_UNIX, SOCK_STREAM, 0);
    if (fd < 0)
        return gn_err_set(e, GN_EIO, "%s: socket: %s", path, strerror(errno));
    if (set_flags(fd) < 0) {
        close(fd);
        return gn_err_set(e, GN_EIO, "%s: fcntl: %s", path, strerror(errno));
    }
    int r = connect(fd, (const struct sockaddr *)sa, sizeof *sa);
    int err = errno;
    close(fd);
    if (r == 0 || err == EAGAIN || err == EINPROGRESS) /* EAGAIN: live, backlog full */
        return 1;
    if (err == ECONNREFUSED)
        return 0;
    return gn_err_set(e, GN_EIO, "%s: cannot check the existing socket: %s", path,
                      strerror(err));
}

int gn_srv_listen_unix(const char *path, dev_t *dev, ino_t *ino, gn_err *e)
{
    struct sockaddr_un sa;
    memset(&sa, 0, sizeof sa);
    sa.sun_family = AF_UNIX;
    if (strlen(path) >= sizeof sa.sun_path)
        return gn_err_set(e, GN_EINVAL, "%s: socket path longer than %zu bytes", path,
                          sizeof sa.sun_path - 1);
    memcpy(sa.sun_path, path, strlen(path) + 1);
    int rc = make_parent(path, e);
    if (rc)
        return rc;
    struct stat st;
    if (lstat(path, &st) == 0) {
        if (!S_ISSOCK(st.st_mode))
            return gn_err_set(e, GN_EIO, "%s: exists and is not a socket (left alone)", path);
        rc = socket_live(&sa, path, e);
        if (rc < 0)
            return rc;
        if (rc == 1)
            return gn_err_set(e, GN_ESTATE, "%s: another daemon is listening on this socket",
                              path);
        if (unlink(path) != 0 && errno != ENOENT)
            return gn_err_set(e, GN_EIO, "%s: cannot remove the stale socket: %s", path,
                              strerror(errno));
        GN_LOG_INFO("%s: removed a stale socket file", path);
    }
    int fd = socket(AF_UNIX, SOCK_STREAM, 0);
    if (fd < 0)
        return gn_err_set(e, GN_EIO, "%s: socket: %s", path, strerror(errno));
    if (set_flags(fd) < 0)
        return fail(fd, NULL, path, "fcntl", e);
    if (bind(fd, (struct sockaddr *)&sa, sizeof sa) < 0)
        return fail(fd, NULL, path, "bind", e);
    /* Before listen(): nobody can connect while the mode is still the umask's. */
    if (chmod(path, SOCKET_MODE) < 0)
        return fail(fd, path, path, "chmod", e);
    if (stat(path, &st) < 0)
        return fail(fd, path, path, "stat", e);
    if (listen(fd, LISTEN_BACKLOG) < 0)
        return fail(fd, path, path, "listen", e);
    *dev = st.st_dev;
    *ino = st.st_ino;
    return fd;
}

int gn_srv_listen_tcp(int port, int *bound, gn_err *e)
{
    if (port > 65535)
        return gn_err_set(e, GN_EINVAL, "tcp port %d: must be 1-65535", port);
    int fd = socket(AF_INET, SOCK_STREAM, 0);
    if (fd < 0)
        return gn_err_set(e, GN_EIO, "tcp: socket: %s", strerror(errno));
    struct sockaddr_in sa;
    memset(&sa, 0, sizeof sa);
    sa.sin_family = AF_INET;
    sa.sin_port = htons((unsigned short)(port < 0 ? 0 : port));
    sa.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    socklen_t len = sizeof sa;
    int one = 1;
    char name[32];
    snprintf(name, sizeof name, "127.0.0.1:%d", port < 0 ? 0 : port);
    if (set_flags(fd) < 0)
        return fail(fd, NULL, name, "fcntl", e);
    if (setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one) < 0)
        return fail(fd, NULL, name, "setsockopt", e);
    if (bind(fd, (struct sockaddr *)&sa, sizeof sa) < 0)
        return fail(fd, NULL, name, "bind", e);
    if (listen(fd, LISTEN_BACKLOG) < 0)
        return fail(fd, NULL, name, "listen", e);
    if (getsockname(fd, (struct sockaddr *)&sa, &len) < 0)
        return fail(fd, NULL, name, "getsockname", e);
    *bound = ntohs(sa.sin_port);
    return fd;
}
