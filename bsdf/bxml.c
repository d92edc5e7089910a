/* bxml.c — the gn_bxml container (one BSDF XML file in memory: its kind, the components it
 * holds as tensor trees or Klems matrices, a few Material fields): init and free. Reading is
 * in bxml_read.c, writing in bxml_write.c, RADIANCE's query in bxml_eval.c. */
#include "bsdf.h"

#include <string.h>

void gn_bxml_init(gn_bxml *x, gn_bxml_kind kind)
{
    memset(x, 0, sizeof *x);
    x->kind = kind;
    int rank = kind == GN_BXML_TT4 ? 4 : 3;
    for (int p = 0; p < 4; p++)
        gn_ttree_init(&x->tt[p], rank);
}

void gn_bxml_free(gn_bxml *x)
{
    if (!x)
        return;
    for (int p = 0; p < 4; p++) {
        gn_ttree_free(&x->tt[p]);
        gn_klems_free(&x->kl[p]);
    }
    gn_bxml_init(x, x->kind);
}
