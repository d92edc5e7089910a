/* sc.c — the Shirley–Chiu concentric map between the unit disk and [0,1)², oriented and
 * split into quadrant regions as RADIANCE's src/common/disk2square.c (region 1 around
 * +x, 2 around +y, 3 around −x, 4 around −y; the same 0.9999999999999 guard on the
 * radius), so that tensor-tree grid positions equal the reader's. Written here from the
 * published map (Shirley & Chiu, JGT 1997).
 *
 * Unlike RADIANCE (atan2 of the point, then a region test), the disk → square direction
 * works on |x|, |y| and the signs: the square point (a, b) ∈ [−1,1]² of (−x, −y) is
 * exactly (−a, −b), so sq(−x,−y) = 1 − sq(x,y) up to the one rounding of 0.5 + s·a (the
 * cells of a tree, at dyadic boundaries, are mirrored exactly except within 1 ulp of a
 * boundary). TT4 reciprocity relies on this. */
#include "bsdf.h"

#include <math.h>

/* RADIANCE's guard factor: square2disk scales r by it, disk2square divides by it. */
#define SC_GUARD 0.9999999999999

void gn_sc_disk_to_square(double x, double y, double sq[2])
{
    double ax = fabs(x), ay = fabs(y), a, b;
    double r = sqrt(x * x + y * y);
    if (r == 0) {
        sq[0] = sq[1] = 0.5;
        return;
    }
    if (ax > ay) { /* regions 1 (x > 0) and 3 (x < 0): |a| = r, b/a = φ'/(π/4) */
        double t = atan(ay / ax) / (M_PI / 4); /* ∈ [0, 1) */
        a = x > 0 ? r : -r;
        b = (y >= 0 ? 1 : -1) * t * r;
    } else { /* regions 2 (y > 0) and 4 (y < 0): |b| = r */
        double t = atan(ax / ay) / (M_PI / 4); /* ∈ [0, 1] */
        b = y > 0 ? r : -r;
        a = (x >= 0 ? 1 : -1) * t * r;
    }
    sq[0] = a * (0.5 / SC_GUARD) + 0.5;
    sq[1] = b * (0.5 / SC_GUARD) + 0.5;
}

void gn_sc_square_to_disk(double u, double v, double d[2])
{
    double a = 2 * u - 1, b = 2 * v - 1, r, phi;
    if (a > -b) {
        if (a > b) { /* region 1 */
            r = a;
            phi = (M_PI / 4) * (b / a);
        } else { /* region 2 */
            r = b;
            phi = (M_PI / 4) * (2 - a / b);
        }
    } else {
        if (a < b) { /* region 3 */
            r = -a;
            phi = (M_PI / 4) * (4 + b / a);
        } else { /* region 4 (and the centre) */
            r = -b;
            phi = b != 0 ? (M_PI / 4) * (6 - a / b) : 0;
        }
    }
    r *= SC_GUARD;
    d[0] = r * cos(phi);
    d[1] = r * sin(phi);
}
