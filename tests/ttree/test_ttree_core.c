/* test_ttree_core.c — the tensor-tree core against hand-made references: the Shirley–Chiu
 * map against a separate transcription of disk2square.c's atan2 form, hand values, its
 * inverse and its oddness; lookups on a hand-made TT3 at positions whose cells are worked
 * out by hand; the text of that tree against a string written by hand; gn_ttree_pos for
 * TT3 and TT4 against hand-computed positions. */
#include "bsdf.h"
#include "check.h"
#include "../../bsdf/ttree_internal.h"

#include <stdint.h>

/* disk2square as RADIANCE writes it (atan2 of the point, then regions by angle): the
 * second implementation the library's |x|,|y| form is checked against. */
static void ref_d2s(double x, double y, double sq[2])
{
    double r = sqrt(x * x + y * y), phi = atan2(y, x), a, b;
    if (phi < -M_PI / 4)
        phi += 2 * M_PI;
    if (phi < M_PI / 4) {
        a = r;
        b = phi * a / (M_PI / 4);
    } else if (phi < 3 * M_PI / 4) {
        b = r;
        a = -(phi - M_PI / 2) * b / (M_PI / 4);
    } else if (phi < 5 * M_PI / 4) {
        a = -r;
        b = (phi - M_PI) * a / (M_PI / 4);
    } else {
        b = -r;
        a = -(phi - 3 * M_PI / 2) * b / (M_PI / 4);
    }
    sq[0] = a * (0.5 / 0.9999999999999) + 0.5;
    sq[1] = b * (0.5 / 0.9999999999999) + 0.5;
}

static uint64_t rs = 88172645463325252ull;
static double urand(void)
{
    rs ^= rs << 13;
    rs ^= rs >> 7;
    rs ^= rs << 17;
    return (double)(rs >> 11) / 9007199254740992.0;
}

static void test_sc(void)
{
    const double G = 0.9999999999999;
    double sq[2], d[2];
    /* hand values: +x axis is region 1 (b = 0), +y region 2, −y region 4 */
    gn_sc_disk_to_square(0.5, 0, sq);
    CHECK_NEAR(sq[0], 0.5 + 0.25 / G, 1e-15, 0);
    CHECK_NEAR(sq[1], 0.5, 0, 1e-15);
    gn_sc_disk_to_square(0, 0.5, sq);
    CHECK_NEAR(sq[0], 0.5, 0, 1e-15);
    CHECK_NEAR(sq[1], 0.75, 1e-12, 0);
    gn_sc_disk_to_square(0, -0.5, sq);
    CHECK_NEAR(sq[1], 0.25, 1e-12, 0);
    /* the diagonal φ = 45° at r maps to the square corner direction: a = b = r */
    gn_sc_disk_to_square(0.6 / sqrt(2), 0.6 / sqrt(2), sq);
    CHECK_NEAR(sq[0], 0.8, 1e-12, 0);
    CHECK_NEAR(sq[1], 0.8, 1e-12, 0);
    /* φ = 22.5° in region 1: b = a/2 */
    gn_sc_disk_to_square(0.8 * cos(M_PI / 8), 0.8 * sin(M_PI / 8), sq);
    CHECK_NEAR(sq[0], 0.9, 1e-12, 0);
    CHECK_NEAR(sq[1], 0.7, 1e-12, 0);
    gn_sc_disk_to_square(0, 0, sq);
    CHECK(sq[0] == 0.5 && sq[1] == 0.5);
    gn_sc_square_to_disk(0.9, 0.7, d);
    CHECK_NEAR(d[0], 0.8 * G * cos(M_PI / 8), 1e-12, 0);
    CHECK_NEAR(d[1], 0.8 * G * sin(M_PI / 8), 1e-12, 0);

    double worst_ref = 0, worst_inv = 0;
    long nodd_exact = 0, nodd_cell = 0, n = 200000;
    for (long k = 0; k < n; k++) {
        double r = sqrt(urand()), ph = 2 * M_PI * urand();
        double x = r * cos(ph), y = r * sin(ph), s1[2], s2[2], s3[2], dd[2];
        gn_sc_disk_to_square(x, y, s1);
        ref_d2s(x, y, s2);
        worst_ref = fmax(worst_ref, fmax(fabs(s1[0] - s2[0]), fabs(s1[1] - s2[1])));
        gn_sc_square_to_disk(s1[0], s1[1], dd);
        worst_inv = fmax(worst_inv, fmax(fabs(dd[0] - x), fabs(dd[1] - y)));
        gn_sc_disk_to_square(-x, -y, s3);
        if (s3[0] == 1 - s1[0] && s3[1] == 1 - s1[1])
            nodd_exact++;
        /* the cells at 2^20 per side: mirrored? */
        for (int c = 0; c < 2; c++) {
            long i1 = (long)(s1[c] * 1048576), i3 = (long)(s3[c] * 1048576);
            if (i3 != 1048575 - i1)
                nodd_cell++;
        }
    }
    fprintf(stderr, "sc: |lib − ref d2s| ≤ %.3g, |inverse − x| ≤ %.3g, odd bitwise %ld/%ld, "
                    "mirrored 2^20 cells failed %ld\n",
            worst_ref, worst_inv, nodd_exact, n, nodd_cell);
    CHECK(worst_ref < 1e-14);
    CHECK(worst_inv < 1e-14);
    CHECK(nodd_cell == 0);
    /* equal area: uniform disk points fall into the 8×8 square cells in equal shares */
    int cnt[64] = { 0 };
    for (long k = 0; k < 640000; k++) {
        double r = sqrt(urand()), ph = 2 * M_PI * urand(), s[2];
        gn_sc_disk_to_square(r * cos(ph), r * sin(ph), s);
        int a = (int)(s[0] * 8), b = (int)(s[1] * 8);
        cnt[(a > 7 ? 7 : a) * 8 + (b > 7 ? 7 : b)]++;
    }
    for (int c = 0; c < 64; c++)
        CHECK_MSG(fabs(cnt[c] - 10000.0) < 500, "cell %d: %d of 10000", c, cnt[c]);
}

/* A hand-made TT3: root branch; child 0 (lower half of every dimension) a 2×2×2 grid
 * with values 1…8 in leaf order, child 2 (dim 1 upper) the constant 0.5, children with the
 * dim-0 bit set { 0 } except child 5, which holds −2 (read as 0), children 4 and 6 the
 * constants 3 and 7.25e-05. */
static void make_tree(gn_ttree *t)
{
    size_t root, kids, v;
    gn_ttree_init(t, 3);
    CHECK(gn_tt_add_nodes(t, 1, &root) == 0 && root == 0);
    CHECK(gn_tt_add_nodes(t, 8, &kids) == 0 && kids == 1);
    t->kid[0] = (int32_t)kids;
    CHECK(gn_tt_add_values(t, 8, &v) == 0);
    t->lg[1] = 1;
    t->off[1] = v;
    for (int k = 0; k < 8; k++)
        t->val[v + k] = (float)(k + 1);
    static const float c[8] = { 0, 0, 0.5f, 0, 3, 0, 7.25e-05f, 0 };
    for (int k = 1; k < 8; k++) {
        CHECK(gn_tt_add_values(t, 1, &v) == 0);
        t->off[1 + k] = v;
        t->val[v] = c[k];
    }
    t->val[t->off[6]] = -2; /* negative: read as 0, printed as is */
}

static void test_lookup_text(void)
{
    gn_ttree t;
    make_tree(&t);
    /* child 0 covers [0,.5)³; its grid cell (i0,i1,i2) of side .25 holds value
     * 1 + 4 i0 + 2 i1 + i2 (dimension 0 most significant) */
    double p[4];
    p[0] = 0.1, p[1] = 0.1, p[2] = 0.1;
    CHECK(gn_ttree_lookup(&t, p) == 1);
    p[0] = 0.3, p[1] = 0.1, p[2] = 0.1;
    CHECK(gn_ttree_lookup(&t, p) == 5);
    p[0] = 0.1, p[1] = 0.3, p[2] = 0.1;
    CHECK(gn_ttree_lookup(&t, p) == 3);
    p[0] = 0.1, p[1] = 0.1, p[2] = 0.26;
    CHECK(gn_ttree_lookup(&t, p) == 2);
    p[0] = 0.49, p[1] = 0.26, p[2] = 0.25;
    CHECK(gn_ttree_lookup(&t, p) == 8);
    /* dim 1 upper only → child 2 */
    p[0] = 0.2, p[1] = 0.7, p[2] = 0.2;
    CHECK(gn_ttree_lookup(&t, p) == 0.5);
    /* dim 2 upper → child 4; dims 1, 2 → child 6; dim 0 upper → 0; child 5 negative → 0 */
    p[0] = 0.2, p[1] = 0.2, p[2] = 0.5;
    CHECK(gn_ttree_lookup(&t, p) == 3);
    p[0] = 0.2, p[1] = 0.99, p[2] = 0.99;
    CHECK(gn_ttree_lookup(&t, p) == (double)7.25e-05f);
    p[0] = 0.6, p[1] = 0.1, p[2] = 0.1;
    CHECK(gn_ttree_lookup(&t, p) == 0);
    p[0] = 0.6, p[1] = 0.1, p[2] = 0.6;
    CHECK(gn_ttree_lookup(&t, p) == 0);
    /* clamping: below 0 is 0, 1 and above the last cell */
    p[0] = -1, p[1] = -0.5, p[2] = 0.3;
    CHECK(gn_ttree_lookup(&t, p) == 2);
    p[0] = 0.3, p[1] = 0.3, p[2] = 1.5;
    CHECK(gn_ttree_lookup(&t, p) == 3);

    const char *want = "{ { 1 2 3 4 5 6 7 8 } { 0 } { 0.5 } { 0 } { 3 } { -2 } { 7.25e-05 } "
                       "{ 0 } }";
    size_t len = 0;
    char *s = gn_ttree_text(&t, &len);
    CHECK(s != NULL);
    if (s) {
        CHECK_MSG(strcmp(s, want) == 0, "text '%s'", s);
        CHECK(len == strlen(want));
        free(s);
    }
    CHECK(gn_ttree_text_bytes(&t) == strlen(want));
    /* a single constant root */
    gn_ttree c;
    gn_ttree_init(&c, 4);
    size_t r, v;
    CHECK(gn_tt_add_nodes(&c, 1, &r) == 0 && gn_tt_add_values(&c, 1, &v) == 0);
    c.val[v] = 0.123456f;
    s = gn_ttree_text(&c, NULL);
    CHECK(s && strcmp(s, "{ 0.1235 }") == 0);
    free(s);
    p[3] = 0.9;
    CHECK(gn_ttree_lookup(&c, p) == (double)0.123456f);
    gn_ttree_free(&c);
    gn_ttree_free(&t);
    CHECK(t.nnodes == 0 && t.kid == NULL && t.rank == 3);
}

static void test_pos(void)
{
    const double G = 0.9999999999999;
    double pos[4];
    double s = 0.6, c = 0.8;
    /* TT4: pos[0..1] from −in, pos[2..3] from out */
    double in[3] = { -s, 0, c }, out[3] = { s, 0, c };
    gn_ttree_pos(4, in, out, pos);
    CHECK_NEAR(pos[0], 0.5 + 0.3 / G, 1e-14, 0);
    CHECK_NEAR(pos[1], 0.5, 0, 1e-15);
    CHECK_NEAR(pos[2], 0.5 + 0.3 / G, 1e-14, 0);
    CHECK_NEAR(pos[3], 0.5, 0, 1e-15);
    double in2[3] = { 0, s, c }, out2[3] = { 0, -0.5, -sqrt(0.75) };
    gn_ttree_pos(4, in2, out2, pos);
    CHECK_NEAR(pos[0], 0.5, 0, 1e-15);
    CHECK_NEAR(pos[1], 0.5 - 0.3 / G, 1e-14, 0);
    CHECK_NEAR(pos[2], 0.5, 0, 1e-15);
    CHECK_NEAR(pos[3], 0.5 - 0.25 / G, 1e-14, 0);
    /* TT3: in = (−sinθ, 0, cosθ) needs no rotation; pos[0] = 0.5 − 1e-6 − sinθ/2 */
    gn_ttree_pos(3, in, out, pos);
    CHECK_NEAR(pos[0], 0.5 - 1e-6 - 0.3, 1e-14, 0);
    CHECK_NEAR(pos[1], 0.5 + 0.3 / G, 1e-14, 0);
    CHECK_NEAR(pos[2], 0.5, 0, 1e-15);
    /* in from azimuth −90° (−in points to +y): out is turned by −90°, so the specular
     * (0, s, c) lands where (s, 0, c) does and (−s, 0, c) where (0, s, c) would */
    double in3[3] = { 0, -s, c }, spec[3] = { 0, s, c }, side[3] = { -s, 0, c };
    gn_ttree_pos(3, in3, spec, pos);
    CHECK_NEAR(pos[0], 0.5 - 1e-6 - 0.3, 1e-14, 0);
    CHECK_NEAR(pos[1], 0.5 + 0.3 / G, 1e-14, 0);
    CHECK_NEAR(pos[2], 0.5, 0, 1e-14);
    gn_ttree_pos(3, in3, side, pos);
    CHECK_NEAR(pos[1], 0.5, 0, 1e-14);
    CHECK_NEAR(pos[2], 0.5 + 0.3 / G, 1e-14, 0);
    /* normal incidence stays in the lower half of dimension 0 */
    double nz[3] = { 0, 0, 1 };
    gn_ttree_pos(3, nz, out, pos);
    CHECK(pos[0] < 0.5 && pos[0] > 0.4999);
    /* back side: sin θ from the xy length, z sign ignored */
    double inb[3] = { -s, 0, -c }, outb[3] = { s, 0, -c };
    gn_ttree_pos(3, inb, outb, pos);
    CHECK_NEAR(pos[0], 0.5 - 1e-6 - 0.3, 1e-14, 0);
    CHECK_NEAR(pos[1], 0.5 + 0.3 / G, 1e-14, 0);
}

static void test_walter_src(void)
{
    gn_walter_params p = { .model = GN_MODEL_WALTER, .kd = 0.02, .ksr = 0.9, .f0r = 0.04,
                           .alpha_r = 0.08, .alpha_rx = 0.08, .alpha_ry = 0.08, .kst = 0.85,
                           .f0t = 0.04, .alpha_t = 0.15, .eta_i = 1, .eta_o = 1.5, .kdt = 0 };
    gn_walter w;
    CHECK(gn_walter_init(&w, &p, NULL) == 0);
    gn_bsdf_src src;
    gn_walter_src(&w, &src);
    double i[3] = { -0.6, 0, 0.8 }, o[3] = { 0.5, 0.1, sqrt(1 - 0.26) };
    double f = 0;
    CHECK(gn_walter_eval(&p, i, o, &f, NULL) == 0);
    CHECK(src.eval(src.ctx, i, o) == f);
    void *sl = src.slice_new(src.ctx, i);
    CHECK(sl != NULL);
    if (sl) {
        CHECK(src.slice_eval(sl, o) == f);
        src.slice_free(sl);
    }
}

int main(void)
{
    test_sc();
    test_lookup_text();
    test_pos();
    test_walter_src();
    return check_done("test_ttree_core");
}
