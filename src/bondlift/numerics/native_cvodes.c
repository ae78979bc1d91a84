/*
 * bondlift's CVODES driver: integrates a right-hand side compiled to native code by
 * CasADi (bondlift.numerics.native) over an output grid, calling the CVODES that
 * CasADi's wheel ships (SUNDIALS 2.6.1, libcasadi_integrator_cvodes) directly.
 *
 * CasADi's own integrator calls the same CVODES, but every right-hand side and
 * Jacobian evaluation passes through its function layer (a timer read by a system
 * call, a mutex, a virtual-machine wrapper around the native call): on a small model
 * that costs as much as the evaluation itself. Here CVODES calls the generated C
 * directly.
 *
 * Newton iterations solve with GMRES preconditioned by the exact factorisation of
 * I - gamma J (the Jacobian J of the last setup, refactorised whenever gamma has
 * changed since), so GMRES converges in one iteration: a dense direct solve, which is
 * what CasADi's CVODES interface does too (its "direct" scheme). The build of CVODES
 * in CasADi's wheel has no dense linear solver of its own.
 *
 * BDF runs with CVODES' stability limit detection on (CasADi's interface cannot set
 * it): on lightly damped oscillators, such as rigid loops under feedback, BDF above
 * order 3 is stability-limited, and CVODES then lowers the order itself instead of
 * shrinking the step. (Without it, the paper's lift took 11619 steps at order 5 and
 * rtol 1e-6, 2169 at 1e-5; with it, 946 and 673; at order 3, 1562 and 908.)
 *
 * bl_lu and bl_lu_solve, the dense LU, come from dense_lu.c, which the build puts
 * before this file (bondlift.numerics.native_cvodes).
 *
 * The SUNDIALS declarations below are those of the 2.6.1 C API (its documented
 * prototypes and constants); the Python side checks that the library exports them
 * and falls back to CasADi's integrator where it does not.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef double realtype;
typedef int booleantype;
typedef struct _generic_N_Vector *N_Vector;
typedef long long casadi_int;

typedef int (*CVRhsFn)(realtype t, N_Vector y, N_Vector ydot, void *user_data);
typedef void (*CVErrHandlerFn)(int error_code, const char *module, const char *function,
                               char *msg, void *user_data);
typedef int (*CVSpilsPrecSetupFn)(realtype t, N_Vector y, N_Vector fy, booleantype jok,
                                  booleantype *jcurPtr, realtype gamma, void *user_data,
                                  N_Vector tmp1, N_Vector tmp2, N_Vector tmp3);
typedef int (*CVSpilsPrecSolveFn)(realtype t, N_Vector y, N_Vector fy, N_Vector r,
                                  N_Vector z, realtype gamma, realtype delta, int lr,
                                  void *user_data, N_Vector tmp);
typedef int (*CVSpilsJacTimesVecFn)(N_Vector v, N_Vector Jv, realtype t, N_Vector y,
                                    N_Vector fy, void *user_data, N_Vector tmp);

extern void *CVodeCreate(int lmm, int iter);
extern int CVodeInit(void *cvode_mem, CVRhsFn f, realtype t0, N_Vector y0);
extern int CVodeSStolerances(void *cvode_mem, realtype reltol, realtype abstol);
extern int CVodeSetErrHandlerFn(void *cvode_mem, CVErrHandlerFn ehfun, void *eh_data);
extern int CVodeSetUserData(void *cvode_mem, void *user_data);
extern int CVodeSetMaxOrd(void *cvode_mem, int maxord);
extern int CVodeSetMaxNumSteps(void *cvode_mem, long int mxsteps);
extern int CVodeSetStopTime(void *cvode_mem, realtype tstop);
extern int CVodeSetStabLimDet(void *cvode_mem, booleantype stldet);
extern int CVodeSetNonlinConvCoef(void *cvode_mem, realtype nlscoef);
extern int CVode(void *cvode_mem, realtype tout, N_Vector yout, realtype *tret, int itask);
extern int CVodeGetIntegratorStats(void *cvode_mem, long int *nsteps, long int *nfevals,
                                   long int *nlinsetups, long int *netfails, int *qlast,
                                   int *qcur, realtype *hinused, realtype *hlast,
                                   realtype *hcur, realtype *tcur);
extern int CVodeGetNonlinSolvStats(void *cvode_mem, long int *nniters, long int *nncfails);
extern void CVodeFree(void **cvode_mem);
extern int CVSpgmr(void *cvode_mem, int pretype, int maxl);
extern int CVSpilsSetPreconditioner(void *cvode_mem, CVSpilsPrecSetupFn pset,
                                    CVSpilsPrecSolveFn psolve);
extern int CVSpilsSetJacTimesVecFn(void *cvode_mem, CVSpilsJacTimesVecFn jtv);
extern int CVSpilsSetEpsLin(void *cvode_mem, realtype eplifac);
extern N_Vector N_VNew_Serial(long int vec_length);
extern void N_VDestroy_Serial(N_Vector v);
extern realtype *N_VGetArrayPointer(N_Vector v);

enum { CV_ADAMS = 1, CV_BDF = 2, CV_FUNCTIONAL = 1, CV_NEWTON = 2, CV_NORMAL = 1 };
enum { PREC_LEFT = 1 };
enum { KRYLOV_DIMENSION = 3 };  /* one iteration suffices; more refine an ill-posed solve */
/* GMRES' tolerance as a fraction of the Newton iteration's (CVODES' default 0.05). At
   the default, a Newton residual below 5 % of the tolerance skips the solve and is
   taken as the correction unpreconditioned: the parasitic 2-stage lift (stiff joints)
   took 9988 steps at rtol 1e-6 against 8219 here (CasADi's direct solve: 7293); the
   exact lift alike within 6 %. The exact preconditioner meets the tighter one in its
   first iteration. */
#define LINEAR_TOLERANCE 1e-4

/* A function generated by CasADi: its evaluation, work sizes and output sparsity. */
typedef int (*casadi_eval)(const double **arg, double **res, casadi_int *iw, double *w,
                           int mem);
typedef int (*casadi_work)(casadi_int *sz_arg, casadi_int *sz_res, casadi_int *sz_iw,
                           casadi_int *sz_w);
typedef const casadi_int *(*casadi_sparsity)(casadi_int i);
/* Python's PyErr_CheckSignals: nonzero where a signal handler raised (Ctrl+C) */
typedef int (*signal_check)(void);
enum { SIGNAL_CHECK_INTERVAL = 256 };  /* right-hand side evaluations between checks */

typedef struct {
  int nx;
  double t0;                 /* the grid's times are relative to t0 (s) */
  const double *p;
  casadi_eval rhs, jacobian;
  const casadi_int *jacobian_pattern;  /* d rhs / dx, compressed column */
  const double **arg;
  double **res;
  casadi_int *iw;
  double *w;
  double *jacobian_values;   /* nonzeros of d rhs / dx */
  double *scratch;           /* the Jacobian's other (unused) outputs */
  double *J;                 /* dense, column-major, at the last setup */
  double *LU;                /* I - gamma J, factorised */
  int *pivots;
  double factored_gamma;
  int evaluation_failed, interrupted;
  signal_check check_signals;
  long evaluations;
  char *message;
  int message_size;
} Problem;

static int rhs(realtype tau, N_Vector y, N_Vector ydot, void *data) {
  Problem *P = (Problem *)data;
  if (P->check_signals && ++P->evaluations % SIGNAL_CHECK_INTERVAL == 0 &&
      P->check_signals()) {
    P->interrupted = 1;
    return -1;  /* unrecoverable: CVODES stops, the caller sees the raised exception */
  }
  double t = tau + P->t0;
  P->arg[0] = N_VGetArrayPointer(y);
  P->arg[1] = P->p;
  P->arg[2] = &t;
  P->res[0] = N_VGetArrayPointer(ydot);
  if (P->rhs(P->arg, P->res, P->iw, P->w, 0)) {
    P->evaluation_failed = 1;
    return -1;
  }
  return 0;
}

static int factorise_newton_matrix(Problem *P, double gamma) {
  int n = P->nx;
  for (int j = 0; j < n * n; ++j) P->LU[j] = -gamma * P->J[j];
  for (int i = 0; i < n; ++i) P->LU[i + i * n] += 1.0;
  P->factored_gamma = gamma;
  return bl_lu(n, P->LU, P->pivots) ? 1 : 0;  /* singular: CVODES retries smaller */
}

static int setup(realtype tau, N_Vector y, N_Vector fy, booleantype jok,
                 booleantype *jcurPtr, realtype gamma, void *data, N_Vector tmp1,
                 N_Vector tmp2, N_Vector tmp3) {
  (void)fy; (void)jok; (void)tmp1; (void)tmp2; (void)tmp3;
  Problem *P = (Problem *)data;
  int n = P->nx;
  double t = tau + P->t0;
  /* a fresh Jacobian at every setup, as CasADi's interface does */
  P->arg[0] = N_VGetArrayPointer(y);
  P->arg[1] = P->p;
  P->arg[2] = &t;
  P->arg[3] = 0;  /* the seed input of CasADi's Jacobian signature: unused */
  P->res[0] = P->jacobian_values;
  P->res[1] = P->scratch;
  P->res[2] = P->scratch;
  if (P->jacobian(P->arg, P->res, P->iw, P->w, 0)) {
    P->evaluation_failed = 1;
    return -1;
  }
  const casadi_int *colind = P->jacobian_pattern + 2, *row = colind + n + 1;
  if (colind[0] == 1) {  /* dense */
    memcpy(P->J, P->jacobian_values, sizeof(double) * n * n);
  } else {
    memset(P->J, 0, sizeof(double) * n * n);
    for (int c = 0; c < n; ++c)
      for (casadi_int k = colind[c]; k < colind[c + 1]; ++k)
        P->J[row[k] + c * n] = P->jacobian_values[k];
  }
  *jcurPtr = 1;
  return factorise_newton_matrix(P, gamma);
}

static int solve(realtype tau, N_Vector y, N_Vector fy, N_Vector r, N_Vector z,
                 realtype gamma, realtype delta, int lr, void *data, N_Vector tmp) {
  (void)tau; (void)y; (void)fy; (void)delta; (void)lr; (void)tmp;
  Problem *P = (Problem *)data;
  if (gamma != P->factored_gamma && factorise_newton_matrix(P, gamma)) return 1;
  double *x = N_VGetArrayPointer(z);
  if (x != N_VGetArrayPointer(r)) memcpy(x, N_VGetArrayPointer(r), sizeof(double) * P->nx);
  bl_lu_solve(P->nx, P->LU, P->pivots, x);
  return 0;
}

static int jacobian_times(N_Vector v, N_Vector Jv, realtype tau, N_Vector y, N_Vector fy,
                          void *data, N_Vector tmp) {
  (void)tau; (void)y; (void)fy; (void)tmp;
  Problem *P = (Problem *)data;
  int n = P->nx;
  const double *x = N_VGetArrayPointer(v);
  double *out = N_VGetArrayPointer(Jv);
  for (int i = 0; i < n; ++i) out[i] = 0.0;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) out[i] += P->J[i + j * n] * x[j];
  return 0;
}

static void on_error(int code, const char *module, const char *function, char *msg,
                     void *data) {
  (void)module;
  Problem *P = (Problem *)data;
  if (code >= 0 || P->message_size <= 0) return;  /* warnings are not kept */
  snprintf(P->message, (size_t)P->message_size, "%s: %s", function, msg);
}

static casadi_int larger(casadi_int a, casadi_int b) { return a > b ? a : b; }

/* Nonzeros of a pattern in CasADi's compressed form: [rows, columns, column offsets,
   row indices], or [rows, columns, 1] where it is dense (a real pattern's first
   offset is 0). */
static casadi_int nonzeros(const casadi_int *pattern) {
  return pattern[2] == 1 ? pattern[0] * pattern[1] : pattern[2 + pattern[1]];
}

/*
 * Integrate x' = rhs(x, p, t) from grid[0] = 0 to grid[count - 1] (times relative to
 * t0), the states at each grid time into states (count x nx, row-major).
 *
 * method: 2 BDF with Newton iteration, 1 Adams with functional iteration.
 * statistics (out): steps, right-hand side evaluations, linear setups, error test
 * failures, nonlinear iterations, nonlinear convergence failures.
 * Returns 0, or CVODES' (negative) flag, with *reached the number of grid times
 * filled and message the solver's last error. check_signals (or NULL) is called every
 * SIGNAL_CHECK_INTERVAL evaluations; where it returns nonzero the run stops.
 */
int bondlift_cvodes_grid(casadi_eval rhs_eval, casadi_work rhs_work, casadi_eval jac_eval,
                         casadi_work jac_work, casadi_sparsity jac_sparsity, int nx,
                         const double *p, double t0, const double *grid, int count,
                         const double *x0, int method, double rtol, double atol,
                         long max_steps, int max_order, double nonlinear_coefficient,
                         double *states, long *statistics, int *reached, char *message,
                         int message_size, signal_check check_signals) {
  Problem P;
  memset(&P, 0, sizeof P);
  P.nx = nx;
  P.t0 = t0;
  P.p = p;
  P.rhs = rhs_eval;
  P.jacobian = jac_eval;
  P.message = message;
  P.message_size = message_size;
  P.check_signals = check_signals;
  if (message_size > 0) message[0] = 0;
  *reached = 1;
  memcpy(states, x0, sizeof(double) * nx);

  casadi_int sz_arg = 0, sz_res = 0, sz_iw = 0, sz_w = 0, a, r, i, w;
  rhs_work(&sz_arg, &sz_res, &sz_iw, &sz_w);
  jac_work(&a, &r, &i, &w);
  sz_arg = larger(larger(sz_arg, a), 4);
  sz_res = larger(larger(sz_res, r), 3);
  sz_iw = larger(sz_iw, i);
  sz_w = larger(sz_w, w);
  P.jacobian_pattern = jac_sparsity(0);
  casadi_int jacobian_nonzeros = nonzeros(P.jacobian_pattern);
  casadi_int scratch = larger(nonzeros(jac_sparsity(1)), nonzeros(jac_sparsity(2)));
  P.arg = calloc((size_t)sz_arg, sizeof(double *));
  P.res = calloc((size_t)sz_res, sizeof(double *));
  P.iw = calloc((size_t)larger(sz_iw, 1), sizeof(casadi_int));
  P.w = calloc((size_t)larger(sz_w, 1), sizeof(double));
  P.jacobian_values = calloc((size_t)larger(jacobian_nonzeros, 1), sizeof(double));
  P.scratch = calloc((size_t)scratch, sizeof(double));
  P.J = calloc((size_t)nx * nx, sizeof(double));
  P.LU = calloc((size_t)nx * nx, sizeof(double));
  P.pivots = calloc((size_t)nx, sizeof(int));
  N_Vector y = N_VNew_Serial(nx);
  void *mem = CVodeCreate(method == 1 ? CV_ADAMS : CV_BDF,
                          method == 1 ? CV_FUNCTIONAL : CV_NEWTON);
  int flag = -20;  /* CV_MEM_FAIL */
  if (!P.arg || !P.res || !P.iw || !P.w || !P.jacobian_values || !P.scratch || !P.J ||
      !P.LU || !P.pivots || !y || !mem) goto done;
  memcpy(N_VGetArrayPointer(y), x0, sizeof(double) * nx);
  if ((flag = CVodeSetErrHandlerFn(mem, on_error, &P))) goto done;
  if ((flag = CVodeSetUserData(mem, &P))) goto done;
  if ((flag = CVodeInit(mem, rhs, grid[0], y))) goto done;
  if ((flag = CVodeSStolerances(mem, rtol, atol))) goto done;
  if ((flag = CVodeSetMaxNumSteps(mem, max_steps))) goto done;
  if (max_order > 0 && (flag = CVodeSetMaxOrd(mem, max_order))) goto done;
  if (nonlinear_coefficient > 0 &&
      (flag = CVodeSetNonlinConvCoef(mem, nonlinear_coefficient))) goto done;
  if (method != 1) {
    if ((flag = CVSpgmr(mem, PREC_LEFT, KRYLOV_DIMENSION < nx ? KRYLOV_DIMENSION : nx)))
      goto done;
    if ((flag = CVSpilsSetJacTimesVecFn(mem, jacobian_times))) goto done;
    if ((flag = CVSpilsSetPreconditioner(mem, setup, solve))) goto done;
    if ((flag = CVSpilsSetEpsLin(mem, LINEAR_TOLERANCE))) goto done;
  }
  if (method != 1 && (flag = CVodeSetStabLimDet(mem, 1))) goto done;
  if ((flag = CVodeSetStopTime(mem, grid[count - 1]))) goto done;
  for (int k = 1; k < count; ++k) {
    double reached_time = grid[k - 1];
    if (fabs(grid[k] - grid[k - 1]) >= 1e-9) {  /* as CasADi: nothing to do closer */
      flag = CVode(mem, grid[k], y, &reached_time, CV_NORMAL);
      if (flag < 0) goto done;
    }
    memcpy(states + (size_t)k * nx, N_VGetArrayPointer(y), sizeof(double) * nx);
    *reached = k + 1;
  }
  flag = 0;

done:
  if (mem) {
    long int nsteps = 0, nfevals = 0, nlinsetups = 0, netfails = 0, nniters = 0,
             nncfails = 0;
    int qlast, qcur;
    realtype hinused, hlast, hcur, tcur;
    CVodeGetIntegratorStats(mem, &nsteps, &nfevals, &nlinsetups, &netfails, &qlast, &qcur,
                            &hinused, &hlast, &hcur, &tcur);
    CVodeGetNonlinSolvStats(mem, &nniters, &nncfails);
    statistics[0] = nsteps;
    statistics[1] = nfevals;
    statistics[2] = nlinsetups;
    statistics[3] = netfails;
    statistics[4] = nniters;
    statistics[5] = nncfails;
    CVodeFree(&mem);
  }
  if (y) N_VDestroy_Serial(y);
  if (P.interrupted && message_size > 0)
    snprintf(message, (size_t)message_size, "interrupted");
  else if (P.evaluation_failed && message_size > 0 && !message[0])
    snprintf(message, (size_t)message_size, "the right-hand side failed");
  free(P.arg); free(P.res); free(P.iw); free(P.w); free(P.jacobian_values);
  free(P.scratch); free(P.J); free(P.LU); free(P.pivots);
  return flag;
}
