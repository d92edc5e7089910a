/* src_walter.c — a gn_walter model as a gn_bsdf_src, so that the tensor-tree and Klems
 * builders can tabulate any model. Stateless apart from the model pointer: safe from any
 * number of threads. The slice path only fixes i (no precomputation worth having). */
#include "bsdf.h"

#include <stdlib.h>

typedef struct walter_slice {
    const gn_walter *m;
    double i[3];
} walter_slice;

static double walter_eval(void *ctx, const double i[3], const double o[3])
{
    return gn_walter_value((const gn_walter *)ctx, i, o);
}

static void *walter_slice_new(void *ctx, const double i[3])
{
    walter_slice *s = malloc(sizeof *s);
    if (!s)
        return NULL; /* the caller falls back to eval */
    s->m = ctx;
    s->i[0] = i[0];
    s->i[1] = i[1];
    s->i[2] = i[2];
    return s;
}

static double walter_slice_eval(void *slice, const double o[3])
{
    walter_slice *s = slice;
    return gn_walter_value(s->m, s->i, o);
}

static void walter_slice_free(void *slice)
{
    free(slice);
}

void gn_walter_src(const gn_walter *m, gn_bsdf_src *src)
{
    src->ctx = (void *)m;
    src->eval = walter_eval;
    src->slice_new = walter_slice_new;
    src->slice_eval = walter_slice_eval;
    src->slice_free = walter_slice_free;
    src->recip_refl = 0; /* no bitwise promise: every field set, whatever src held */
}
