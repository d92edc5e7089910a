/* shutter.c — the beam shutter's transmission in time: a full stroke takes shutter_time
 * and runs linearly, a reversal mid-stroke starts from where the blade is. */
#include "sim_int.h"

#include <math.h>

double gn_simi_shutter_tr(const gn_simi_shutter *s, double t)
{
    if (t <= s->t_change)
        return s->tr0;
    if (s->time <= 0)
        return s->target ? 1 : 0;
    double x = s->tr0 + (s->target ? 1 : -1) * (t - s->t_change) / s->time;
    return fmin(1, fmax(0, x));
}

double gn_simi_shutter_set(gn_simi_shutter *s, int open, double now)
{
    s->tr0 = gn_simi_shutter_tr(s, now);
    s->t_change = now;
    s->target = open ? 1 : 0;
    return now + fabs(s->target - s->tr0) * s->time;
}
