/* nnls.c — the exact small non-negative least squares inside the projected cost
 * (notes §4): min ½cᵀGc − bᵀc, c ≥ 0, for at most GN_NNLS_MAX columns, by enumerating
 * every support (≤ 63), solving its normal equations by Cholesky and keeping the feasible
 * solution with the lowest objective. The optimum's support is among them, so this is exact
 * (no active-set iteration, no tolerance on the KKT conditions), and in microseconds.
 * Columns are Jacobi-scaled first: peaks of 1e6 × the diffuse level otherwise ruin the
 * Gram's conditioning. */
#include "internal.h"

#include <string.h>

/* Solve the support's system Ĝ_SS x = b̂_S by Cholesky; 0 if positive definite. */
static int solve_support(int m, const double *G, const double *b, const int *sup, int ns,
                         double *x)
{
    double L[GN_NNLS_MAX * GN_NNLS_MAX];
    for (int r = 0; r < ns; r++) {
        for (int c = 0; c <= r; c++) {
            double v = G[sup[r] * m + sup[c]];
            for (int k = 0; k < c; k++)
                v -= L[r * ns + k] * L[c * ns + k];
            if (r == c) {
                if (!(v > 1e-12)) /* scaled diagonal is 1: relative pivot threshold */
                    return -1;
                L[r * ns + r] = sqrt(v);
            } else {
                L[r * ns + c] = v / L[c * ns + c];
            }
        }
    }
    for (int r = 0; r < ns; r++) { /* forward */
        double v = b[sup[r]];
        for (int k = 0; k < r; k++)
            v -= L[r * ns + k] * x[k];
        x[r] = v / L[r * ns + r];
    }
    for (int r = ns - 1; r >= 0; r--) { /* back */
        double v = x[r];
        for (int k = r + 1; k < ns; k++)
            v -= L[k * ns + r] * x[k];
        x[r] = v / L[r * ns + r];
    }
    return 0;
}

double gn_nnls(int m, const double *G, const double *b, double *c)
{
    double d[GN_NNLS_MAX], Gs[GN_NNLS_MAX * GN_NNLS_MAX], bs[GN_NNLS_MAX];
    int live[GN_NNLS_MAX], nlive = 0;
    for (int j = 0; j < m; j++) {
        c[j] = 0.0;
        double gjj = G[j * m + j];
        d[j] = gjj > 0.0 && isfinite(gjj) ? 1.0 / sqrt(gjj) : 0.0;
        if (d[j] > 0.0)
            live[nlive++] = j;
    }
    for (int r = 0; r < m; r++) {
        bs[r] = d[r] * b[r];
        for (int q = 0; q < m; q++)
            Gs[r * m + q] = d[r] * d[q] * G[r * m + q];
    }
    double best = 0.0; /* the empty support */
    double xbest[GN_NNLS_MAX] = {0};
    int supbest[GN_NNLS_MAX], nbest = 0;
    for (unsigned mask = 1; mask < (1u << nlive); mask++) {
        int sup[GN_NNLS_MAX], ns = 0;
        for (int k = 0; k < nlive; k++)
            if (mask & (1u << k))
                sup[ns++] = live[k];
        double x[GN_NNLS_MAX];
        if (solve_support(m, Gs, bs, sup, ns, x))
            continue;
        int feasible = 1;
        double obj = 0.0;
        for (int k = 0; k < ns; k++) {
            if (!(x[k] >= 0.0))
                feasible = 0;
            obj -= 0.5 * bs[sup[k]] * x[k];
        }
        if (feasible && obj < best) {
            best = obj;
            nbest = ns;
            memcpy(supbest, sup, sizeof sup);
            memcpy(xbest, x, sizeof x);
        }
    }
    for (int k = 0; k < nbest; k++)
        c[supbest[k]] = d[supbest[k]] * xbest[k];
    return best;
}
