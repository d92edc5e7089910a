/* clock.c — wall (CLOCK_MONOTONIC) and virtual clocks behind one small interface. */
#include "base.h"

#include <errno.h>
#include <stdlib.h>
#include <time.h>

struct gn_clock {
    int is_virtual;
    double t;      /* virtual: current time (atomic: read by any thread, set by one) */
    double origin; /* wall: CLOCK_MONOTONIC at creation */
    double speed;  /* paced virtual: simulated s per wall s (0: unpaced); wall: the
                      scale of CLOCK_MONOTONIC (0 means 1) */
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

gn_clock *gn_clock_wall_at(double t0)
{
    gn_clock *c = calloc(1, sizeof *c);
    if (c)
        c->origin = mono() - t0;
    return c;
}

gn_clock *gn_clock_wall_scaled_new(double t0, double speed)
{
    gn_clock *c = calloc(1, sizeof *c);
    if (c) {
        c->origin = mono();
        c->speed = speed > 0 ? speed : 1;
        c->t = t0; /* wall: the offset added to the scaled elapsed time */
    }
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

gn_clock *gn_clock_paced_new(double t0, double speed)
{
    gn_clock *c = gn_clock_virtual_new(t0);
    if (c)
        c->speed = speed > 0 ? speed : 0;
    return c;
}

static void wall_sleep(double dt)
{
    if (dt <= 0)
        return;
    struct timespec ts = {(time_t)dt, (long)((dt - (double)(time_t)dt) * 1e9)};
    while (nanosleep(&ts, &ts) != 0 && errno == EINTR)
        ;
}

void gn_clock_free(gn_clock *c)
{
    free(c);
}

static double vt(gn_clock *c)
{
    double t;
    __atomic_load(&c->t, &t, __ATOMIC_RELAXED);
    return t;
}

double gn_clock_now(gn_clock *c)
{
    if (c->is_virtual)
        return vt(c);
    if (c->speed > 0)
        return c->t + (mono() - c->origin) * c->speed;
    return mono() - c->origin;
}

void gn_clock_sleep_until(gn_clock *c, double t)
{
    if (c->is_virtual) {
        double now = vt(c);
        if (t > now) {
            if (c->speed > 0)
                wall_sleep((t - now) / c->speed);
            __atomic_store(&c->t, &t, __ATOMIC_RELAXED);
        }
        return;
    }
    wall_sleep((t - gn_clock_now(c)) / (c->speed > 0 ? c->speed : 1));
}

int gn_clock_is_virtual(const gn_clock *c)
{
    return c->is_virtual;
}
