/* outfile.c — writing an output file whole or not at all: the bytes go to a new file
 * beside the destination (created exclusively under a unique name) and are renamed over
 * it only when complete, so a failed or interrupted write leaves an older file as it was.
 * A destination that is a symbolic link is written through (the file it names is the one
 * replaced); one that exists and is not a regular file (/dev/null, a FIFO) is written in
 * place, since renaming over it would replace the device. A replaced file keeps its
 * permission bits. */
#include "base.h"

#include <errno.h>
#include <fcntl.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#define SUFFIX ".tmp-XXXXXX"

char *gn_out_begin(const char *path, gn_err *e)
{
    /* the file a link names (a dangling link: written in place, creating what it names) */
    struct stat lsb, sb;
    int islink = lstat(path, &lsb) == 0 && S_ISLNK(lsb.st_mode);
    char *dst = islink ? realpath(path, NULL) : NULL;
    int exists = !(islink && !dst) && stat(dst ? dst : path, &sb) == 0;
    if ((islink && !dst) || (exists && !S_ISREG(sb.st_mode))) {
        free(dst);
        char *same = strdup(path);
        if (!same)
            gn_err_set(e, GN_ENOMEM, "%s: out of memory", path);
        return same;
    }
    const char *base = dst ? dst : path;
    size_t n = strlen(base) + sizeof SUFFIX;
    char *tmp = malloc(n);
    if (!tmp) {
        free(dst);
        gn_err_set(e, GN_ENOMEM, "%s: out of memory", path);
        return NULL;
    }
    snprintf(tmp, n, "%s%s", base, SUFFIX);
    free(dst);
    int fd = mkstemp(tmp);
    if (fd < 0) {
        gn_err_set(e, GN_EIO, "%s: cannot create a file beside it: %s", path, strerror(errno));
        free(tmp);
        return NULL;
    }
    /* mkstemp makes it 0600: the old file's bits, else what a plain create would give */
    mode_t mode;
    if (exists)
        mode = sb.st_mode & 07777;
    else {
        mode_t um = umask(0);
        umask(um);
        mode = 0666 & ~um;
    }
    if (fchmod(fd, mode) != 0 || close(fd) != 0) {
        gn_err_set(e, GN_EIO, "%s: cannot create a file beside it: %s", path, strerror(errno));
        unlink(tmp);
        free(tmp);
        return NULL;
    }
    return tmp;
}

int gn_out_commit(char *tmp, const char *path, int ok, gn_err *e)
{
    int rc = 0;
    size_t n = strlen(tmp), k = sizeof SUFFIX - 1;
    if (strcmp(tmp, path) != 0 && n > k) {
        /* the destination is tmp without its suffix (the link's target for a link) */
        char *dst = strndup(tmp, n - k);
        if (ok && (!dst || rename(tmp, dst) != 0))
            rc = gn_err_set(e, GN_EIO, "%s: cannot replace: %s", path,
                            dst ? strerror(errno) : "out of memory");
        if (!ok || rc)
            unlink(tmp);
        free(dst);
    }
    free(tmp);
    return rc;
}
