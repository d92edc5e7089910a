/* clock.c — wall (CLOCK_MONOTONIC) and virtual clocks behind one small interface. */
#include "base.h"

#include <errno.h>
#include <stdlib.h>
#include <time.h>

struct gn_clock {
    int is_virtual;
    double t;      /* virtual: current time */
    double origin; /* wall: CLOCK_MONOTONIC at creation */
};

static double mono(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

gn_clock *gn_clock_wall_new(void)
{
    gn_clock *c = calloc(1, sizeof *c);
    if (c)
        c->origin = mono();
    return c;
}

gn_clock *gn_clock_virtual_new(double t0)
{
    gn_clock *c = calloc(1, sizeof *c);
    if (c) {
        c->is_virtual = 1;
        c->t = t0;
    }
    return c;
}

void gn_clock_free(gn_clock *c)
{
    free(c);
}

double gn_clock_now(gn_clock *c)
{
    return c->is_virtual ? c->t : mono() - c->origin;
}

void gn_clock_sleep_until(gn_clock *c, double t)
{
    if (c->is_virtual) {
        if (t > c->t)
            c->t = t;
        return;
    }
    double dt = t - gn_clock_now(c);
    if (dt <= 0)
        return;
    struct timespec ts = {(time_t)dt, (long)((dt - (double)(time_t)dt) * 1e9)};
    while (nanosleep(&ts, &ts) != 0 && errno == EINTR)
        ;
}

int gn_clock_is_virtual(const gn_clock *c)
{
    return c->is_virtual;
}
