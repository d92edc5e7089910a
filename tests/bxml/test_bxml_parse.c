/* test_bxml_parse.c — gn_ttree_parse on tree texts written by hand: the node structure
 * (branch children contiguous, leaf sizes), values at grid positions whose cells are worked
 * out by hand (branch child bit d = upper half of dimension d; leaf index with dimension 0
 * most significant), commas and newlines as separators, negatives as 0, and the errors
 * (wrong value counts, wrong child counts, extra characters, unbalanced braces, not a
 * number) with the line number of the problem. */
#include "bsdf.h"
#include "check.h"

#include <string.h>

static double at3(const gn_ttree *t, double a, double b, double c)
{
    double p[3] = {a, b, c};
    return gn_ttree_lookup(t, p);
}

/* Parse must fail with GN_EFORMAT and a message holding ":line:" and what. */
static void check_error(int rank, const char *text, int line0, int line, const char *what)
{
    gn_ttree t;
    gn_ttree_init(&t, rank);
    gn_err e;
    gn_err_clear(&e);
    int rc = gn_ttree_parse(&t, rank, text, "f.xml", line0, &e);
    char want[32];
    snprintf(want, sizeof want, "f.xml:%d:", line);
    CHECK_MSG(rc == GN_EFORMAT, "rc %d for \"%s\"", rc, text);
    CHECK_MSG(strstr(e.msg, want) != NULL, "\"%s\": want %s in \"%s\"", text, want, e.msg);
    CHECK_MSG(strstr(e.msg, what) != NULL, "\"%s\": want \"%s\" in \"%s\"", text, what, e.msg);
    CHECK(t.nnodes == 0);
    gn_ttree_free(&t);
}

int main(void)
{
    gn_ttree t;
    gn_err e;
    gn_err_clear(&e);
    gn_ttree_init(&t, 3);

    /* a constant */
    CHECK(gn_ttree_parse(&t, 3, "  { 5 }\n", "f", 1, &e) == 0);
    CHECK(t.nnodes == 1 && t.kid[0] < 0 && t.lg[0] == 0 && t.nval == 1);
    CHECK(at3(&t, 0.1, 0.9, 0.4) == 5);

    /* one leaf grid of 8: index = 4·i0 + 2·i1 + i2 */
    CHECK(gn_ttree_parse(&t, 3, "{1, 2,3 ,4\n5\t6 7,8}", "f", 1, &e) == 0);
    CHECK(t.nnodes == 1 && t.lg[0] == 1 && t.nval == 8);
    CHECK(at3(&t, 0.2, 0.7, 0.2) == 3); /* (0,1,0) → 2 */
    CHECK(at3(&t, 0.7, 0.2, 0.9) == 6); /* (1,0,1) → 5 */
    CHECK(at3(&t, 0.9, 0.9, 0.9) == 8);

    /* a branch: child c covers the upper half of dimension d where bit d of c is set */
    const char *br = "{\n {1} {2} {3} {4}\n {5} {6} {7}\n { 10 11 12 13 14 15 16 17 },\n}\n";
    CHECK(gn_ttree_parse(&t, 3, br, "f", 1, &e) == 0);
    CHECK(t.nnodes == 9 && t.kid[0] == 1 && t.nval == 15);
    CHECK(t.kid[8] < 0 && t.lg[8] == 1);
    CHECK(at3(&t, 0.1, 0.1, 0.1) == 1);
    CHECK(at3(&t, 0.6, 0.1, 0.1) == 2);  /* c = 1 */
    CHECK(at3(&t, 0.1, 0.6, 0.1) == 3);  /* c = 2 */
    CHECK(at3(&t, 0.1, 0.1, 0.6) == 5);  /* c = 4 */
    CHECK(at3(&t, 0.9, 0.9, 0.9) == 17); /* c = 7, inner (0.8,0.8,0.8) → (1,1,1) */
    CHECK(at3(&t, 0.6, 0.6, 0.9) == 11); /* c = 7, inner (0.2,0.2,0.8) → (0,0,1) */
    CHECK(at3(&t, 0.6, 0.9, 0.6) == 12); /* c = 7, inner (0.2,0.8,0.2) → (0,1,0) → 2 */

    /* two levels; negatives are 0; exponents */
    const char *deep =
        "{ { {-1} {2e0} {3} {4} {5} {6} {7} {8} } {0} {0} {0} {0} {0} {0} {9.5E-1} }";
    CHECK(gn_ttree_parse(&t, 3, deep, "f", 1, &e) == 0);
    CHECK(t.nnodes == 17);
    CHECK(at3(&t, 0.1, 0.1, 0.1) == 0); /* −1 → 0 */
    CHECK(at3(&t, 0.3, 0.1, 0.1) == 2); /* inner child 1 */
    CHECK(at3(&t, 0.3, 0.3, 0.3) == 8); /* inner child 7 */
    CHECK(fabs(at3(&t, 0.9, 0.9, 0.9) - 0.95) < 1e-7);

    /* rank 4: leaf of 16, index = 8·i0 + 4·i1 + 2·i2 + i3 */
    gn_ttree t4;
    gn_ttree_init(&t4, 4);
    CHECK(gn_ttree_parse(&t4, 4, "{0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15}", "f", 1, &e) == 0);
    double p4[4] = {0.7, 0.2, 0.7, 0.7}; /* (1,0,1,1) → 11 */
    CHECK(gn_ttree_lookup(&t4, p4) == 11);
    /* rank 4 branch needs 16 children */
    check_error(4, "{ {1} {2} {3} {4} {5} {6} {7} {8} }", 3, 3, "8 children");
    gn_ttree_free(&t4);

    /* errors, with the line (line0 + newlines before the problem) */
    check_error(3, "{ 1 2 3 }", 10, 10, "3 values");
    check_error(3, "{\n 1 2 3 4\n 5 6 7 8 9\n}", 10, 10, "9 values");
    check_error(3, "{\n{1}\n{2}\n}", 10, 13, "2 children");
    check_error(3, "{ {1} {2} {3} {4} {5} {6} {7} {8}\n {9} }", 1, 2, "more than 8 children");
    check_error(3, "{ 1 }\n x", 5, 6, "extra characters");
    check_error(3, "{1} {2}", 5, 5, "extra characters");
    check_error(3, "{ {1} {2} {3} {4} {5} {6} {7} {8}", 1, 1, "missing '}'");
    check_error(3, "{ 1 2\n", 7, 7, "missing '}'");
    check_error(3, "{ 1 }}", 1, 1, "extra characters");
    check_error(3, "{ 1 abc }", 1, 1, "number");
    check_error(3, "{ 1 2x }", 1, 1, "number");
    check_error(3, "1 2 3", 4, 4, "expected '{'");
    check_error(3, "  \n ", 4, 4, "empty");
    check_error(3, "{ }", 1, 1, "0 values");
    check_error(3, "{\n\n { 1 { 2 } } }", 1, 3, "'{' inside a leaf");

    /* a failed parse leaves an empty tree; a later parse works */
    CHECK(gn_ttree_parse(&t, 3, "{ 4 }", "f", 1, &e) == 0);
    CHECK(at3(&t, 0.5, 0.5, 0.5) == 4);
    gn_ttree_free(&t);
    return check_done("test_bxml_parse");
}
