/* file.c — opening the files a user names (plans, INI files) for reading, refusing
 * anything that is not a regular file: /dev/zero would be read forever, a FIFO would
 * block the open, a directory gives a confusing read error. */
#include "base.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static const char *kind_name(mode_t m)
{
    if (S_ISDIR(m))
        return "a directory";
    if (S_ISCHR(m))
        return "a character device";
    if (S_ISBLK(m))
        return "a block device";
    if (S_ISFIFO(m))
        return "a FIFO";
    if (S_ISSOCK(m))
        return "a socket";
    return "not a plain file";
}

FILE *gn_fopen_regular(const char *path, gn_err *e)
{
    /* O_NONBLOCK so that opening a FIFO does not wait for a writer; cleared again below. */
    int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) {
        gn_err_set(e, GN_EIO, "%s: cannot open: %s", path, strerror(errno));
        return NULL;
    }
    struct stat st;
    if (fstat(fd, &st) != 0) {
        gn_err_set(e, GN_EIO, "%s: cannot stat: %s", path, strerror(errno));
        close(fd);
        return NULL;
    }
    if (!S_ISREG(st.st_mode)) {
        gn_err_set(e, GN_EINVAL, "%s: not a regular file (%s)", path, kind_name(st.st_mode));
        close(fd);
        return NULL;
    }
    int fl = fcntl(fd, F_GETFL);
    FILE *f = fl < 0 || fcntl(fd, F_SETFL, fl & ~O_NONBLOCK) < 0 ? NULL : fdopen(fd, "r");
    if (!f) {
        gn_err_set(e, GN_EIO, "%s: cannot open: %s", path, strerror(errno));
        close(fd);
    }
    return f;
}
