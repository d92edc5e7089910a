/* linalg.c — the small dense linear algebra of the covariance stage: JᵀJ of a tall
 * Jacobian with Jacobi column scaling (accumulated in parallel), symmetric eigenvalues by
 * cyclic Jacobi rotations (the reciprocal condition that exposes the naive problem's
 * rank deficiency), and an SPD inverse by Cholesky. n ≤ GN_FP_N + 1, so simplicity wins. */
#include "internal.h"

#include <string.h>

void gn_sym_eig(int n, double *A, double *ev)
{
    for (int sweep = 0; sweep < 100; sweep++) {
        double off = 0, diag = 0;
        for (int p = 0; p < n; p++) {
            diag += A[p * n + p] * A[p * n + p];
            for (int q = p + 1; q < n; q++)
                off += A[p * n + q] * A[p * n + q];
        }
        if (off <= 1e-34 * diag || off == 0)
            break;
        for (int p = 0; p < n; p++)
            for (int q = p + 1; q < n; q++) {
                double apq = A[p * n + q];
                if (apq == 0)
                    continue;
                double th = (A[q * n + q] - A[p * n + p]) / (2 * apq);
                double t = (th >= 0 ? 1 : -1) / (fabs(th) + sqrt(th * th + 1));
                double c = 1 / sqrt(t * t + 1), s = t * c;
                for (int k = 0; k < n; k++) { /* columns p, q */
                    double akp = A[k * n + p], akq = A[k * n + q];
                    A[k * n + p] = c * akp - s * akq;
                    A[k * n + q] = s * akp + c * akq;
                }
                for (int k = 0; k < n; k++) { /* rows p, q */
                    double apk = A[p * n + k], aqk = A[q * n + k];
                    A[p * n + k] = c * apk - s * aqk;
                    A[q * n + k] = s * apk + c * aqk;
                }
            }
    }
    for (int k = 0; k < n; k++)
        ev[k] = A[k * n + k];
    for (int a = 1; a < n; a++) /* insertion sort */
        for (int b = a; b > 0 && ev[b - 1] > ev[b]; b--) {
            double t = ev[b];
            ev[b] = ev[b - 1];
            ev[b - 1] = t;
        }
}

int gn_spd_inverse(int n, double *A)
{
    double L[(GN_FP_N + 2) * (GN_FP_N + 2)], X[(GN_FP_N + 2) * (GN_FP_N + 2)];
    if (n > GN_FP_N + 2)
        return -1;
    for (int r = 0; r < n; r++)
        for (int c = 0; c <= r; c++) {
            double v = A[r * n + c];
            for (int k = 0; k < c; k++)
                v -= L[r * n + k] * L[c * n + k];
            if (r == c) {
                if (!(v > 0))
                    return -1;
                L[r * n + r] = sqrt(v);
            } else {
                L[r * n + c] = v / L[c * n + c];
            }
        }
    for (int col = 0; col < n; col++) { /* solve L Lᵀ x = e_col */
        double y[GN_FP_N + 2];
        for (int r = 0; r < n; r++) {
            double v = r == col ? 1.0 : 0.0;
            for (int k = 0; k < r; k++)
                v -= L[r * n + k] * y[k];
            y[r] = v / L[r * n + r];
        }
        for (int r = n - 1; r >= 0; r--) {
            double v = y[r];
            for (int k = r + 1; k < n; k++)
                v -= L[k * n + r] * X[k * n + col];
            X[r * n + col] = v / L[r * n + r];
        }
    }
    memcpy(A, X, (size_t)n * n * sizeof *A);
    return 0;
}

typedef struct jtj_ctx {
    const double *J;
    int np;
    double part[8][(GN_FP_N + 2) * (GN_FP_N + 2)];
} jtj_ctx;

static void jtj_slice(void *ctx, int t, size_t b, size_t e)
{
    jtj_ctx *c = ctx;
    int np = c->np;
    double A[(GN_FP_N + 2) * (GN_FP_N + 2)] = {0};
    for (size_t j = b; j < e; j++) {
        const double *row = &c->J[j * (size_t)np];
        for (int r = 0; r < np; r++)
            for (int q = 0; q <= r; q++)
                A[r * np + q] += row[r] * row[q];
    }
    for (int k = 0; k < np * np; k++)
        c->part[t][k] += A[k];
}

void gn_jtj(const double *J, size_t n, int np, double *A, double *d, int nthreads)
{
    jtj_ctx c;
    memset(&c, 0, sizeof c);
    c.J = J;
    c.np = np;
    if (nthreads > 8)
        nthreads = 8;
    if (nthreads < 1 || n < 2048)
        nthreads = 1;
    gn_par_for(nthreads, n, jtj_slice, &c);
    for (int k = 0; k < np * np; k++) {
        A[k] = 0;
        for (int t = 0; t < nthreads; t++)
            A[k] += c.part[t][k];
    }
    for (int r = 0; r < np; r++)
        for (int q = r + 1; q < np; q++)
            A[r * np + q] = A[q * np + r];
    for (int k = 0; k < np; k++)
        d[k] = A[k * np + k] > 0 ? 1.0 / sqrt(A[k * np + k]) : 0.0;
    for (int r = 0; r < np; r++)
        for (int q = 0; q < np; q++)
            A[r * np + q] *= (d[r] > 0 ? d[r] : 1.0) * (d[q] > 0 ? d[q] : 1.0);
}
