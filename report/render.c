/* render.c — report section (stub). */
#include "internal.h"

int rp_render(rp_ctx *c, gn_err *e)
{
    (void)c, (void)e;
    return 0;
}
