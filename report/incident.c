/* incident.c — report section (stub). */
#include "internal.h"

int rp_incident(rp_ctx *c, gn_err *e)
{
    (void)c, (void)e;
    return 0;
}
