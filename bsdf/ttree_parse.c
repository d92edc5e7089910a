/* ttree_parse.c — RADIANCE tensor-tree ScatteringData text → gn_ttree (bsdf.h
 * gn_ttree_parse), the grammar of bsdf_t.c load_tree_data: a node is "{ … }"; when its first
 * token is "{" it is a branch of exactly 2^rank children, otherwise a leaf grid of
 * 2^(rank·k) values. Values are C floats separated by blanks, newlines or a comma (a comma
 * may also follow a "}"); negatives are stored as 0; nothing may follow the root. The
 * children of a branch are allocated as one contiguous block before they are read, as
 * gn_ttree requires. Errors name where:line and what was expected. */
#include "ttree_internal.h"

#include <ctype.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define MAX_DEPTH 60

typedef struct parser {
    gn_ttree *t;
    const char *text, *p;
    const char *where;
    int line0;
    gn_err *e;
} parser;

static int line_at(const parser *ps, const char *at)
{
    int l = ps->line0;
    for (const char *c = ps->text; c < at; c++)
        if (*c == '\n')
            l++;
    return l;
}

static int fail(parser *ps, const char *at, int code, const char *what)
{
    return gn_err_set(ps->e, code, "%s:%d: ScatteringData: %s", ps->where, line_at(ps, at), what);
}

static void skip_blanks(parser *ps)
{
    while (*ps->p && isspace((unsigned char)*ps->p))
        ps->p++;
}

/* An optional comma (with blanks around it). */
static void skip_comma(parser *ps)
{
    skip_blanks(ps);
    if (*ps->p == ',') {
        ps->p++;
        skip_blanks(ps);
    }
}

/* Smallest k with 2^(rank·k) == n, or -1. */
static int grid_lg(int rank, size_t n)
{
    for (int k = 0; rank * k < (int)(8 * sizeof(size_t)) - 1; k++) {
        size_t m = (size_t)1 << (rank * k);
        if (m == n)
            return k;
        if (m > n)
            break;
    }
    return -1;
}

/* Parse the node that starts at ps->p into node index n (already allocated). */
static int parse_node(parser *ps, size_t n, int depth)
{
    skip_blanks(ps);
    const char *open = ps->p;
    if (*ps->p != '{') {
        if (!*ps->p)
            return fail(ps, ps->p, GN_EFORMAT, "text ends where a node '{' was expected");
        return fail(ps, ps->p, GN_EFORMAT, "expected '{' (a node)");
    }
    if (depth > MAX_DEPTH)
        return fail(ps, ps->p, GN_EFORMAT, "nodes nested more than 60 deep");
    ps->p++;
    skip_blanks(ps);
    gn_ttree *t = ps->t;
    int nk = gn_tt_nkids(t);
    char msg[160];
    if (*ps->p == '{') { /* branch */
        size_t first;
        if (gn_tt_add_nodes(t, (size_t)nk, &first))
            return fail(ps, open, GN_ENOMEM, "out of memory");
        t->kid[n] = (int32_t)first;
        for (int c = 0; c < nk; c++) {
            skip_blanks(ps);
            if (*ps->p != '{') {
                snprintf(msg, sizeof msg,
                         "branch has %d children, a branch needs exactly %d (2^rank, rank %d)", c,
                         nk, t->rank);
                return fail(ps, ps->p, GN_EFORMAT, msg);
            }
            int rc = parse_node(ps, first + (size_t)c, depth + 1);
            if (rc)
                return rc;
        }
        skip_blanks(ps);
        if (*ps->p == '{') {
            snprintf(msg, sizeof msg, "branch has more than %d children (2^rank, rank %d)", nk,
                     t->rank);
            return fail(ps, ps->p, GN_EFORMAT, msg);
        }
        if (*ps->p != '}')
            return fail(ps, ps->p, GN_EFORMAT,
                        *ps->p ? "expected '}' closing a branch"
                               : "text ends inside a branch (missing '}')");
        ps->p++;
        skip_comma(ps);
        return 0;
    }
    /* leaf: values up to '}' */
    size_t off = t->nval, count = 0;
    while (*ps->p != '}') {
        if (!*ps->p)
            return fail(ps, open, GN_EFORMAT, "leaf not closed (missing '}')");
        if (*ps->p == '{')
            return fail(ps, ps->p, GN_EFORMAT, "'{' inside a leaf of values");
        char *end;
        double v = strtod(ps->p, &end);
        if (end == ps->p ||
            !(*end == '\0' || *end == ',' || *end == '}' || isspace((unsigned char)*end)) ||
            !isfinite(v)) {
            return fail(ps, ps->p, GN_EFORMAT, "expected a number or '}' in a leaf");
        }
        size_t at;
        if (gn_tt_add_values(t, 1, &at))
            return fail(ps, open, GN_ENOMEM, "out of memory");
        t->val[at] = v > 0 ? (float)v : 0.0f;
        count++;
        ps->p = end;
        skip_comma(ps);
    }
    int lg = grid_lg(t->rank, count);
    if (lg < 0 || lg > 20) {
        snprintf(msg, sizeof msg, "leaf has %zu values, a leaf needs 2^(%d·k) (1, %d, %d, …)",
                 count, t->rank, 1 << t->rank, 1 << (2 * t->rank));
        return fail(ps, open, GN_EFORMAT, msg);
    }
    t->kid[n] = -1;
    t->lg[n] = (uint8_t)lg;
    t->off[n] = off;
    ps->p++;
    skip_comma(ps);
    return 0;
}

int gn_ttree_parse(gn_ttree *t, int rank, const char *text, const char *where, int line0, gn_err *e)
{
    gn_ttree_free(t);
    if (rank < 1 || rank > 4)
        return gn_err_set(e, GN_EINVAL, "%s:%d: ScatteringData: rank %d (need 3 or 4)",
                          where ? where : "?", line0, rank);
    gn_ttree_init(t, rank);
    parser ps = {
        .t = t, .text = text ? text : "", .where = where ? where : "?", .line0 = line0, .e = e};
    ps.p = ps.text;
    skip_blanks(&ps);
    if (!*ps.p) {
        gn_ttree_free(t);
        return fail(&ps, ps.text, GN_EFORMAT, "empty (no tree)");
    }
    size_t root;
    int rc = gn_tt_add_nodes(t, 1, &root);
    if (rc)
        rc = fail(&ps, ps.p, GN_ENOMEM, "out of memory");
    if (!rc)
        rc = parse_node(&ps, root, 0);
    if (!rc) {
        skip_blanks(&ps);
        if (*ps.p)
            rc = fail(&ps, ps.p, GN_EFORMAT, "extra characters after the root node");
    }
    if (rc)
        gn_ttree_free(t);
    return rc;
}
