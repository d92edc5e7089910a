/* bench_util.h — what the benchmark programs share: removing a scratch session database
 * together with its WAL and shared-memory files. */
#ifndef GN_BENCH_UTIL_H
#define GN_BENCH_UTIL_H

#include <stdio.h>
#include <unistd.h>

static inline void bench_remove_db(const char *path)
{
    char side[1100];
    unlink(path);
    snprintf(side, sizeof side, "%s-wal", path);
    unlink(side);
    snprintf(side, sizeof side, "%s-shm", path);
    unlink(side);
}

#endif
