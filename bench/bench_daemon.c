/* bench_daemon.c — goniod's CPU cost while it streams on the wall clock: starts the real
 * goniod (simulated instrument with a fast lamp so the scanning starts at once), submits
 * etc/plans/quick.json, and reads the daemon's CPU time from /proc while the detector
 * streams at 1 kHz into SQLite. Prints CPU as a percentage of one core and the sample rate.
 * usage: bench_daemon [seconds=15] */
#include <signal.h>
#include <sqlite3.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

static double wall(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* utime + stime of pid, seconds. */
static double cpu_of(pid_t pid)
{
    char path[64], buf[2048];
    snprintf(path, sizeof path, "/proc/%ld/stat", (long)pid);
    FILE *f = fopen(path, "r");
    if (!f)
        return -1;
    size_t n = fread(buf, 1, sizeof buf - 1, f);
    fclose(f);
    buf[n] = 0;
    char *p = strrchr(buf, ')'); /* fields after the command name */
    unsigned long ut = 0, st = 0;
    if (!p || sscanf(p + 2, "%*c %*d %*d %*d %*d %*d %*u %*u %*u %*u %*u %lu %lu", &ut, &st) != 2)
        return -1;
    return (double)(ut + st) / (double)sysconf(_SC_CLK_TCK);
}

static long long samples(const char *db)
{
    sqlite3 *d;
    sqlite3_stmt *st;
    long long v = -1;
    if (sqlite3_open_v2(db, &d, SQLITE_OPEN_READONLY, NULL) == SQLITE_OK &&
        sqlite3_prepare_v2(d, "SELECT count(*) FROM sample", -1, &st, NULL) == SQLITE_OK) {
        if (sqlite3_step(st) == SQLITE_ROW)
            v = sqlite3_column_int64(st, 0);
        sqlite3_finalize(st);
    }
    sqlite3_close(d);
    return v;
}

static void nap(double s)
{
    struct timespec ts = {(time_t)s, (long)((s - (double)(time_t)s) * 1e9)};
    nanosleep(&ts, NULL);
}

int main(int argc, char **argv)
{
    double secs = argc > 1 ? atof(argv[1]) : 15;
    char dir[] = "/tmp/gonio-bench-daemon-XXXXXX";
    if (!mkdtemp(dir))
        return 1;
    char ini[128], db[128], sock[128], cmd[1024];
    snprintf(ini, sizeof ini, "%s/sim.ini", dir);
    snprintf(db, sizeof db, "%s/s.db", dir);
    snprintf(sock, sizeof sock, "%s/s.sock", dir);
    FILE *f = fopen(ini, "w");
    fputs("[lamp]\nwarmup_tau = 1\n", f);
    fclose(f);
    pid_t pid = fork();
    if (pid == 0) {
        freopen("/dev/null", "w", stderr);
        execl(GN_BINARY_DIR "/daemon/goniod", "goniod", "--socket", sock, "--db", db, "--clock",
              "wall", "--sim-config", ini, (char *)NULL);
        _exit(127);
    }
    for (int k = 0; k < 300 && access(sock, F_OK) != 0; k++)
        nap(0.01);
    snprintf(cmd, sizeof cmd, "%s/cli/gonio submit %s/etc/plans/quick.json --socket %s >/dev/null",
             GN_BINARY_DIR, GN_SOURCE_DIR, sock);
    if (system(cmd) != 0) {
        fprintf(stderr, "bench_daemon: submit failed\n");
        kill(pid, SIGTERM);
        return 1;
    }
    /* Wait for the streaming to start (warm-up, homing, first dark and reference). */
    double t_start = wall();
    long long n0;
    while ((n0 = samples(db)) < 1000 && wall() - t_start < 120)
        nap(0.1);
    double c0 = cpu_of(pid), w0 = wall();
    nap(secs);
    double c1 = cpu_of(pid), w1 = wall();
    long long n1 = samples(db);
    kill(pid, SIGTERM);
    waitpid(pid, NULL, 0);
    printf("bench_daemon: goniod on the wall clock, %.1f s while streaming: %.2f %% of one core "
           "(%.3f s CPU), %lld samples stored = %.0f samples/s\n",
           w1 - w0, 100 * (c1 - c0) / (w1 - w0), c1 - c0, n1 - n0, (double)(n1 - n0) / (w1 - w0));
    snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
    return system(cmd) == 0 ? 0 : 1;
}
