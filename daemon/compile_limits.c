/* compile_limits.c — the compiled-size limits: a plan whose program would be too large
 * for goniod (directions, steps, bytes of waypoints) is refused before the expensive
 * work, with a fatal problem naming the JSON path ("$.incident: 6000 directions, limit
 * 1000"). The limits (daemon.h) leave the project's two-day plans a wide margin. */
#include "daemon_int.h"

#include <math.h>

int gn_compile_limits(const gn_plan *p, const gn_instr_model *c, gn_program *g)
{
    if (p->nincident > GN_PLAN_MAX_DIRECTIONS)
        return gn_program_problem(g, 1, "$.incident", "%zu directions, limit %d", p->nincident,
                                  GN_PLAN_MAX_DIRECTIONS);
    double per_scan = gn_scan_points(&p->scan, c);
    double nscan = (double)p->nincident * p->nhemis;
    double bytes = per_scan * nscan * sizeof(double[4]);
    if (!(bytes <= GN_PLAN_MAX_BYTES)) /* NAN (an invalid scan) is refused by the builder */
        return isnan(bytes) ? 0
                            : gn_program_problem(g, 1, "$.scan",
                                                 "%.0f directions in %.0f scans need %.0f MiB "
                                                 "of waypoints, limit %d MiB",
                                                 per_scan * nscan, nscan, bytes / 1048576.0,
                                                 GN_PLAN_MAX_BYTES >> 20);
    return 0;
}

int gn_compile_limit_steps(gn_program *g, size_t steps, const char *what)
{
    if (steps <= GN_PLAN_MAX_STEPS)
        return 0;
    return gn_program_problem(g, 1, "$.scan", "more than %zu steps (%s), limit %d", steps, what,
                              GN_PLAN_MAX_STEPS);
}
