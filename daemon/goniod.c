/* goniod.c — the measurement daemon: reads goniod.ini, opens the core (store, recovery,
 * writer, instrument, sequencer) and the control server, then runs the main loop that
 * serves clients and speaks sd_notify (READY, STATUS, WATCHDOG, STOPPING) until SIGTERM
 * or SIGINT, leaving the instrument in its safe state. */
#include "daemon_int.h"

#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

static volatile sig_atomic_t stop_requested; /* the one global: set by the signal handler */

static void on_signal(int sig)
{
    (void)sig;
    stop_requested = 1;
}

static const char usage_text[] =
    "usage: goniod [-c CONFIG] [--socket PATH] [--db PATH] [--tcp PORT]\n"
    "              [--clock wall|virtual] [--speed X] [--sim-config INI]\n"
    "  Run measurement plans submitted with `gonio submit`, streaming every sample into\n"
    "  the session database. CONFIG defaults to /etc/gonio/goniod.ini (root, if present).\n"
    "  Flags override the config: socket and database paths (several daemons can run side\n"
    "  by side), TCP port on 127.0.0.1, the clock (virtual: the simulator runs as fast as\n"
    "  it can, or --speed simulated seconds per wall second; wall with --speed X: the wall\n"
    "  clock X times faster, against wire-level simulators at the same speed) and the\n"
    "  instrument INI.\n";

static double mono(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* --tcp PORT: a decimal integer 0-65535 (0: no TCP), the whole argument. 0 or -1. */
static int parse_port(const char *s, int *port)
{
    if ((unsigned)(s[0] - '0') >= 10)
        return -1;
    char *end;
    errno = 0;
    long v = strtol(s, &end, 10);
    if (errno || *end || v < 0 || v > 65535)
        return -1;
    *port = (int)v;
    return 0;
}

/* --speed X: a finite decimal number in [0, 1e9] (simulated seconds per wall second; 0:
 * as fast as possible), the whole argument. 0 or -1. */
static int parse_speed(const char *s, double *speed)
{
    if ((unsigned)(s[0] - '0') >= 10 && s[0] != '.')
        return -1;
    if (strchr(s, 'x') || strchr(s, 'X')) /* strtod would read hexadecimal */
        return -1;
    char *end;
    errno = 0;
    double v = strtod(s, &end);
    if (errno || *end || !(v >= 0 && v <= 1e9))
        return -1;
    *speed = v;
    return 0;
}

/* mkdir -p of the directory holding path (for the database). */
static void make_parent(const char *path)
{
    char dir[1024];
    snprintf(dir, sizeof dir, "%s", path);
    for (char *p = dir + 1; *p; p++) {
        if (*p != '/')
            continue;
        *p = 0;
        mkdir(dir, 0750);
        *p = '/';
    }
}

int main(int argc, char **argv)
{
    const char *config = NULL, *socket = NULL, *db = NULL, *tcp = NULL, *clock = NULL,
               *speed = NULL, *simcfg = NULL;
    for (int k = 1; k < argc; k++) {
        const char **dst = NULL;
        if (!strcmp(argv[k], "-c") || !strcmp(argv[k], "--config"))
            dst = &config;
        else if (!strcmp(argv[k], "--socket"))
            dst = &socket;
        else if (!strcmp(argv[k], "--db"))
            dst = &db;
        else if (!strcmp(argv[k], "--tcp"))
            dst = &tcp;
        else if (!strcmp(argv[k], "--clock"))
            dst = &clock;
        else if (!strcmp(argv[k], "--speed"))
            dst = &speed;
        else if (!strcmp(argv[k], "--sim-config"))
            dst = &simcfg;
        else if (!strcmp(argv[k], "-h") || !strcmp(argv[k], "--help")) {
            fputs(usage_text, stdout);
            return 0;
        } else {
            fprintf(stderr, "goniod: unknown argument '%s'\n%s", argv[k], usage_text);
            return 2;
        }
        if (k + 1 >= argc) {
            fprintf(stderr, "goniod: %s needs a value\n%s", argv[k], usage_text);
            return 2;
        }
        *dst = argv[++k];
    }
    /* Flag values are checked before anything else happens: a usage error is exit 2. */
    int tcp_port = 0;
    double speed_v = 0;
    if (tcp && parse_port(tcp, &tcp_port)) {
        fprintf(stderr, "goniod: --tcp: expected a port number 0-65535, found '%s'\n", tcp);
        return 2;
    }
    if (speed && parse_speed(speed, &speed_v)) {
        fprintf(stderr, "goniod: --speed: expected a number 0-1e9 (simulated seconds per wall "
                        "second), found '%s'\n", speed);
        return 2;
    }
    if (clock && strcmp(clock, "wall") && strcmp(clock, "virtual")) {
        fprintf(stderr, "goniod: --clock: expected wall or virtual, found '%s'\n", clock);
        return 2;
    }
    gn_err e;
    gn_err_clear(&e);
    gn_goniod_cfg cfg;
    gn_goniod_cfg_default(&cfg);
    if (!config)
        config = gn_default_config();
    if (config && gn_goniod_cfg_load(&cfg, config, &e)) {
        fprintf(stderr, "<3>goniod: %s\n", e.msg);
        return 1;
    }
    char buf[1024];
    if (socket)
        snprintf(cfg.socket, sizeof cfg.socket, "%s", socket);
    if (!cfg.socket[0])
        snprintf(cfg.socket, sizeof cfg.socket, "%s", gn_default_socket(buf, sizeof buf));
    if (db)
        snprintf(cfg.db, sizeof cfg.db, "%s", db);
    if (!cfg.db[0])
        snprintf(cfg.db, sizeof cfg.db, "%s", gn_default_db(buf, sizeof buf));
    if (tcp)
        cfg.tcp_port = tcp_port;
    if (clock)
        cfg.clock_virtual = !strcmp(clock, "virtual");
    if (speed)
        cfg.speed = speed_v;
    if (simcfg)
        snprintf(cfg.sim_config, sizeof cfg.sim_config, "%s", simcfg);

    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigaction(SIGTERM, &sa, NULL);
    sigaction(SIGINT, &sa, NULL);
    signal(SIGPIPE, SIG_IGN);

    make_parent(cfg.db);
    gn_dev_config devs[GN_INSTR_NDEVICES];
    gn_goniod_cfg_devices(&cfg, devs);
    gn_core_cfg cc = {.db_path = cfg.db,
                      .devices = devs,
                      .ndevices = GN_INSTR_NDEVICES,
                      .record = cfg.record,
                      .track_lead = cfg.track_lead,
                      .sim_config = cfg.sim_config[0] ? cfg.sim_config : NULL,
                      .clock_virtual = cfg.clock_virtual,
                      .clock_speed = cfg.speed,
                      .commit_interval = cfg.commit_interval,
                      .suspend_retry_s = cfg.suspend_retry_s,
                      .max_retries = cfg.max_retries};
    gn_core *core = NULL;
    gn_server *srv = NULL;
    /* Opening may take a while (recovery compiles the interrupted run's plan, the drivers
     * connect, the instrument goes to its safe state): ask systemd for the time. */
    gn_notify_extend_timeout(120ULL * 1000000ULL);
    if (gn_core_open(&core, &cc, &e)) {
        fprintf(stderr, "<3>goniod: %s\n", e.msg);
        return 1;
    }
    gn_server_cfg sc = {.socket_path = cfg.socket, .tcp_port = cfg.tcp_port};
    if (gn_server_open(&srv, core, &sc, &e)) {
        fprintf(stderr, "<3>goniod: %s\n", e.msg);
        gn_core_close(core);
        return 1;
    }
    gn_core_status_line(core, buf, sizeof buf);
    fprintf(stderr, "<6>goniod: listening on %s, database %s, %s clock; %s\n", cfg.socket,
            cfg.db, cfg.clock_virtual ? "virtual" : "wall", buf);
    gn_notify_ready();
    unsigned long long wd = gn_notify_watchdog_usec();
    double last_wd = 0, last_status = 0;
    int wedged = 0;
    int rc = 0;
    while (!stop_requested) {
        if (gn_server_poll(srv, 100, &e)) {
            fprintf(stderr, "<3>goniod: %s\n", e.msg);
            rc = 1;
            break;
        }
        double now = mono();
        /* The watchdog is fed only while the sequencer shows progress too: a sequencer
         * stuck in a driver call gets the daemon restarted into paused(recovered). */
        if (wd && now - last_wd >= (double)wd * 1e-6 / 2) {
            if (gn_core_alive(core, (double)wd * 1e-6 / 2)) {
                gn_notify_watchdog();
                last_wd = now;
                wedged = 0;
            } else if (!wedged) {
                fprintf(stderr, "<4>goniod: the sequencer shows no progress; not feeding the "
                                "watchdog\n");
                wedged = 1;
            }
        }
        if (now - last_status >= 1.0) {
            gn_core_status_line(core, buf, sizeof buf);
            gn_notify_status("%s", buf);
            last_status = now;
        }
    }
    gn_notify_stopping();
    fprintf(stderr, "<6>goniod: stopping: instrument to safe state\n");
    gn_server_close(srv);
    gn_core_close(core);
    return rc;
}
