/*
 * Dense LU with partial pivoting, plain C99 on column-major arrays, no allocation:
 * shared by the native CVODES driver (native_cvodes.c, which the build prepends this
 * to) and the FMU's RODAS4 (bondlift.fmu.c_solver, which embeds it).
 *
 * bl_lu swaps whole rows, the stored multipliers of the earlier columns too (LAPACK's
 * convention), so bl_lu_solve applies every interchange before the forward
 * substitution. (Applying them one by one between the eliminations, LINPACK's order,
 * fits a factorisation that swaps only the trailing columns; with this one it solved
 * another system wherever a later pivot moved a row: found in review, session 8.)
 */
#include <math.h>

/* LU of the n x n column-major a in place, row interchanges in pivot; 0, or k + 1 where
   the k-th pivot is zero or not finite */
static int bl_lu(int n, double *a, int *pivot) {
    for (int k = 0; k < n; ++k) {
        int p = k;
        double best = fabs(a[k + n * k]);
        for (int i = k + 1; i < n; ++i)
            if (fabs(a[i + n * k]) > best) { best = fabs(a[i + n * k]); p = i; }
        pivot[k] = p;
        if (best == 0.0 || !isfinite(best)) return k + 1;
        if (p != k)
            for (int j = 0; j < n; ++j) {
                double s = a[k + n * j]; a[k + n * j] = a[p + n * j]; a[p + n * j] = s;
            }
        double inverse = 1.0 / a[k + n * k];
        for (int i = k + 1; i < n; ++i) a[i + n * k] *= inverse;
        for (int j = k + 1; j < n; ++j) {
            double f = a[k + n * j];
            if (f != 0.0)
                for (int i = k + 1; i < n; ++i) a[i + n * j] -= a[i + n * k] * f;
        }
    }
    return 0;
}

/* b := A^-1 b from bl_lu's factors */
static void bl_lu_solve(int n, const double *lu, const int *pivot, double *b) {
    for (int k = 0; k < n; ++k) {
        int p = pivot[k];
        if (p != k) { double s = b[k]; b[k] = b[p]; b[p] = s; }
    }
    for (int k = 0; k < n; ++k)
        for (int i = k + 1; i < n; ++i) b[i] -= lu[i + n * k] * b[k];
    for (int k = n - 1; k >= 0; --k) {
        b[k] /= lu[k + n * k];
        for (int i = 0; i < k; ++i) b[i] -= lu[i + n * k] * b[k];
    }
}
