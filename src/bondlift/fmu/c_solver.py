"""C source of the FMU's numerics: dense LU, least squares and the RODAS4 integrator.

Plain C99 on column-major arrays, no allocation (the caller passes the storage):

- ``bl_lu`` / ``bl_lu_solve``: LU with partial pivoting (the Rosenbrock matrix
  ``I/(h gamma) - J``, small and dense: at most a few hundred states), the same C as the
  native CVODES driver's (``numerics/dense_lu.c``);
- ``bl_lstsq``: Householder least squares, the minimum-norm solution where the matrix is
  wide (the Gauss-Newton step of the static equilibrium, as
  :func:`bondlift.numerics.equilibrium.equilibrium` takes it with ``numpy.linalg.lstsq``);
- ``bl_rodas4_step``: one step of RODAS4 (Hairer and Wanner, *Solving Ordinary
  Differential Equations II*, 2nd ed., Springer 1996, section IV.7: stiffly accurate,
  L-stable, order 4 with an embedded order-3 solution), written in the form
  ``(I/(h gamma) - J) K_i = f(t + alpha_i h, y + sum_j a_ij K_j) + sum_j c_ij/h K_j
  + h gamma_i f_t``, ``y1 = y + sum_i m_i K_i``, error ``sum_i e_i K_i``. The
  coefficients are the published ones of RODAS (Hairer and Wanner's code ``rodas``,
  method 1); the order is checked in ``tests/unit/fmu``.
"""

from __future__ import annotations

from bondlift.numerics.native_cvodes import c_source

SOLVER_SOURCE = c_source("dense_lu.c") + r"""
#include <string.h>

/* Householder QR of the m x n (m >= n) column-major a in place; tau[n]; 0, or 1 if the
   rank is below n (|R_kk| <= 1e-13 max |R_jj|) */
static int bl_qr(int m, int n, double *a, double *tau) {
    double largest = 0.0;
    for (int k = 0; k < n; ++k) {
        double norm = 0.0;
        for (int i = k; i < m; ++i) norm = hypot(norm, a[i + m * k]);
        double alpha = a[k + m * k] > 0 ? -norm : norm;
        double v0 = a[k + m * k] - alpha;
        tau[k] = 0.0;
        if (norm > 0.0 && v0 != 0.0) {
            for (int i = k + 1; i < m; ++i) a[i + m * k] /= v0;
            tau[k] = -v0 / alpha;
            for (int j = k + 1; j < n; ++j) {
                double s = a[k + m * j];
                for (int i = k + 1; i < m; ++i) s += a[i + m * k] * a[i + m * j];
                s *= tau[k];
                a[k + m * j] -= s;
                for (int i = k + 1; i < m; ++i) a[i + m * j] -= s * a[i + m * k];
            }
        }
        a[k + m * k] = alpha;
        if (fabs(alpha) > largest) largest = fabs(alpha);
    }
    for (int k = 0; k < n; ++k)
        if (!(fabs(a[k + m * k]) > 1e-13 * largest)) return 1;
    return 0;
}

/* b (length m) <- Q^T b for the factors of bl_qr */
static void bl_qr_apply_transpose(int m, int n, const double *qr, const double *tau,
                                  double *b) {
    for (int k = 0; k < n; ++k) {
        double s = b[k];
        for (int i = k + 1; i < m; ++i) s += qr[i + m * k] * b[i];
        s *= tau[k];
        b[k] -= s;
        for (int i = k + 1; i < m; ++i) b[i] -= s * qr[i + m * k];
    }
}

/* b (length m) <- Q b, for the factors of bl_qr */
static void bl_qr_apply(int m, int n, const double *qr, const double *tau, double *b) {
    for (int k = n - 1; k >= 0; --k) {
        double s = b[k];
        for (int i = k + 1; i < m; ++i) s += qr[i + m * k] * b[i];
        s *= tau[k];
        b[k] -= s;
        for (int i = k + 1; i < m; ++i) b[i] -= s * qr[i + m * k];
    }
}

/* Least-squares (m >= n) or minimum-norm (m < n) solution of a x = b, a m x n
   column-major (overwritten), b of length m (overwritten); x of length n. work has
   m * n + m + n doubles. 0, or 1 where a is rank deficient. */
static int bl_lstsq(int m, int n, double *a, double *b, double *x, double *work) {
    double *tau = work, *t = work + (m > n ? m : n);
    if (m >= n) {
        if (bl_qr(m, n, a, tau)) return 1;
        bl_qr_apply_transpose(m, n, a, tau, b);
        for (int k = n - 1; k >= 0; --k) {
            double s = b[k];
            for (int j = k + 1; j < n; ++j) s -= a[k + m * j] * x[j];
            x[k] = s / a[k + m * k];
        }
        return 0;
    }
    /* a^T = Q R (n x m); x = Q [R^-T b; 0] */
    for (int i = 0; i < m; ++i)
        for (int j = 0; j < n; ++j) t[j + n * i] = a[i + m * j];
    if (bl_qr(n, m, t, tau)) return 1;
    for (int k = 0; k < n; ++k) x[k] = 0.0;
    for (int k = 0; k < m; ++k) {
        double s = b[k];
        for (int j = 0; j < k; ++j) s -= t[j + n * k] * x[j];
        x[k] = s / t[k + n * k];
    }
    bl_qr_apply(n, m, t, tau, x);
    return 0;
}

/* RODAS4 (Hairer & Wanner 1996), six stages, in the form of the module notes */
#define BL_STAGES 6
static const double BL_GAMMA = 0.25;
static const double BL_ALPHA[BL_STAGES] = {0.0, 0.386, 0.21, 0.63, 1.0, 1.0};
static const double BL_GAMMAS[BL_STAGES] = {0.25, -0.1043, 0.1035, -0.0362, 0.0, 0.0};
static const double BL_A[15] = {
    1.544, 0.9466785280815826, 0.2557011698983284, 3.314825187068521,
    2.896124015972201, 0.9986419139977817, 1.221224509226641, 6.019134481288629,
    12.53708332932087, -0.687886036105895, 1.221224509226641, 6.019134481288629,
    12.53708332932087, -0.687886036105895, 1.0};
static const double BL_C[15] = {
    -5.6688, -2.430093356833875, -0.2063599157091915, -0.1073529058151375,
    -9.594562251023355, -20.47028614809616, 7.496443313967647, -10.24680431464352,
    -33.99990352819905, 11.7089089320616, 8.083246795921522, -7.981132988064893,
    -31.52159432874371, 16.31930543123136, -6.058818238834054};
static const double BL_M[BL_STAGES] = {
    1.221224509226641, 6.019134481288629, 12.53708332932087, -0.687886036105895, 1.0, 1.0};
static const double BL_E[BL_STAGES] = {0.0, 0.0, 0.0, 0.0, 0.0, 1.0};

typedef int (*bl_rates)(void *context, double t, const double *x, double *f);

/* One RODAS4 step of size h from (t, y) with rates f0 = f(t, y), Jacobian jac (n x n,
   column-major) and time derivative ft. Writes y1 and the weighted RMS error estimate;
   returns 0, 1 if the matrix is singular, 2 if a rate evaluation failed.
   work: n * n + 8 n doubles, pivot: n ints. */
static int bl_rodas4_step(int n, bl_rates rates, void *context, double t, double h,
                          const double *y, const double *f0, const double *jac,
                          const double *ft, double rtol, double atol, double *y1,
                          double *error, double *work, int *pivot) {
    double *g = work, *k = work + n * n, *stage = k + BL_STAGES * n, *f = stage + n;
    double diagonal = 1.0 / (h * BL_GAMMA);
    for (int i = 0; i < n * n; ++i) g[i] = -jac[i];
    for (int i = 0; i < n; ++i) g[i + n * i] += diagonal;
    if (bl_lu(n, g, pivot)) return 1;
    for (int s = 0; s < BL_STAGES; ++s) {
        double *ks = k + s * n;
        const int first = s * (s - 1) / 2;
        if (s == 0) {
            memcpy(ks, f0, sizeof(double) * n);
        } else {
            memcpy(stage, y, sizeof(double) * n);
            for (int j = 0; j < s; ++j)
                for (int i = 0; i < n; ++i) stage[i] += BL_A[first + j] * k[j * n + i];
            if (rates(context, t + BL_ALPHA[s] * h, stage, f)) return 2;
            memcpy(ks, f, sizeof(double) * n);
            for (int j = 0; j < s; ++j)
                for (int i = 0; i < n; ++i) ks[i] += BL_C[first + j] / h * k[j * n + i];
        }
        if (BL_GAMMAS[s] != 0.0)
            for (int i = 0; i < n; ++i) ks[i] += h * BL_GAMMAS[s] * ft[i];
        bl_lu_solve(n, g, pivot, ks);
    }
    double sum = 0.0;
    for (int i = 0; i < n; ++i) {
        double value = y[i], estimate = 0.0;
        for (int s = 0; s < BL_STAGES; ++s) {
            value += BL_M[s] * k[s * n + i];
            estimate += BL_E[s] * k[s * n + i];
        }
        y1[i] = value;
        double scale = atol + rtol * fmax(fabs(y[i]), fabs(value));
        sum += (estimate / scale) * (estimate / scale);
    }
    *error = n ? sqrt(sum / n) : 0.0;
    if (!isfinite(*error)) return 2;
    return 0;
}
"""
"""C source of the linear algebra and the RODAS4 step (static functions)."""
