/* albedo.c — report section (stub). */
#include "internal.h"

int rp_albedo(rp_ctx *c, gn_err *e)
{
    (void)c, (void)e;
    return 0;
}
