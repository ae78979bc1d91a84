"""C source of the FMI 2.0 wrapper: model exchange and co-simulation in one library.

The wrapper includes ``bl_config.h`` (sizes, value references, start values and the
static-equilibrium tables, written by :mod:`bondlift.fmu.csource`) and ``bl_model.h``
(CasADi's header of the generated functions ``bl_rhs``, ``bl_jac``, ``bl_out``,
``bl_x0``, ``bl_eq`` and ``bl_ind``, all of ``(t, x, p, u)``, and ``bl_dir``, which
takes the seeds of x and u after them).

Initialisation (``fmi2ExitInitializationMode``) does what
:func:`bondlift.scissor.simulation.starting_state` does: the states from the model's
initial values for the parameters and inputs now set (unless the importer set the
states), then
Gauss-Newton on the equilibrium's free states until the balanced rates vanish. The
event indicators are the model's switching functions of time alone (a reference step,
a timed load): model exchange restarts the importer's integrator there; co-simulation
steps exactly to them, as bondlift restarts CVODES. Switches that depend on the state
(limiters) are stepped over by the error control, as in bondlift. Stop events (a lift
near its singular configuration) follow as indicators: model exchange terminates at the
event, co-simulation at the end of the internal step that crossed it (``fmi2Discard``,
``fmi2Terminated`` true).
"""

from __future__ import annotations

WRAPPER_SOURCE = r"""
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* bl_config.h and bl_model.h are included before this part (bondlift.fmu.csource) */

#define MAX(a, b) ((a) > (b) ? (a) : (b))
#define NXA MAX(NX, 1)
#define NPA MAX(NP, 1)
#define NUA MAX(NU, 1)
#define NYA MAX(NY, 1)
#define NZA MAX(NZ, 1)
#define NBA MAX(NB, 1)
#define NFA MAX(NF, 1)

enum { MODE_INSTANTIATED, MODE_INITIALIZATION, MODE_EVENT, MODE_CONTINUOUS, MODE_STEP,
       MODE_TERMINATED };

typedef struct {
    fmi2CallbackFunctions callbacks;
    char name[128];
    fmi2Type type;
    int logging, mode, states_set, terminated, dirty;
    double t, start_time, rtol, atol, step_size;
    double x[NXA], p[NPA], u[NUA], dx[NXA], y[NYA], z[NZA];
    /* scratch of the generated functions */
    const double *arg[SZ_ARG];
    double *res[SZ_RES];
    long long iw[SZ_IW];
    double w[SZ_W];
    /* integrator and equilibrium */
    double jac[NXA * NXA], ft[NXA], f0[NXA], y1[NXA];
    double work[NXA * NXA + 8 * NXA];
    int pivot[NXA];
    double r[NBA], jr[NBA * NFA], step[NFA], lwork[NBA * NFA + NBA + NFA];
    double sw0[NZA], sw1[NZA], zprev[NZA];
    long steps, rejected;
} Instance;

static const double P_START[NPA] = P_START_VALUES;
static const double X_START[NXA] = X_START_VALUES;
static const int FREE[NFA] = FREE_STATES;
static const double P_MIN[NPA] = P_MINIMA;
static const int P_MIN_STRICT[NPA] = P_MINIMA_STRICT;
static const char *P_NAMES[NPA] = P_NAME_LIST;
static const int STOP_DIRECTION[MAX(NSTOP, 1)] = STOP_DIRECTIONS;
static const char *STOP_NAME[MAX(NSTOP, 1)] = STOP_NAMES;

static void say(Instance *m, fmi2Status status, const char *category, const char *format,
                ...) {
    char text[512];
    va_list args;
    if (!m->callbacks.logger || (status == fmi2OK && !m->logging)) return;
    va_start(args, format);
    vsnprintf(text, sizeof text, format, args);
    va_end(args);
    m->callbacks.logger(m->callbacks.componentEnvironment, m->name, status, category, "%s",
                        text);
}

static int call(Instance *m, int (*f)(const double **, double **, long long *, double *,
                                      int), double t, const double *x, double *r0,
                double *r1) {
    double time = t;
    m->arg[0] = &time;
    m->arg[1] = x;
    m->arg[2] = m->p;
    m->arg[3] = m->u;
    m->res[0] = r0;
    m->res[1] = r1;
    return f(m->arg, m->res, m->iw, m->w, 0);
}

static int rates(void *context, double t, const double *x, double *f) {
    Instance *m = (Instance *)context;
    if (call(m, bl_rhs, t, x, f, NULL)) return 1;
    for (int i = 0; i < NX; ++i)
        if (!isfinite(f[i])) return 1;
    return 0;
}

static void refresh(Instance *m) {
    if (!m->dirty) return;
    call(m, bl_rhs, m->t, m->x, m->dx, NULL);
    call(m, bl_out, m->t, m->x, m->y, NULL);
    if (NZ) call(m, bl_ind, m->t, m->x, m->z, NULL);
    m->dirty = 0;
}

/* whether a stop event's indicator crossed zero (in its direction) since the last check,
   where z holds every indicator; the last values are kept for the next check */
static int stop_crossed(Instance *m, const double *z) {
    int crossed = 0;
    for (int k = 0; k < NSTOP; ++k) {
        int i = NZ_SWITCH + k, direction = STOP_DIRECTION[k];
        double before = m->zprev[i], now = z[i];
        if (!crossed && ((before > 0 && now <= 0 && direction <= 0) ||
                         (before < 0 && now >= 0 && direction >= 0))) {
            say(m, fmi2Warning, "logEvents", "stop event '%s' at t = %g: the run ends here "
                "(as bondlift stops it)", STOP_NAME[k], m->t);
            crossed = 1;
        }
        m->zprev[i] = now;
    }
    return crossed;
}

/* ---------------------------------------------------------------- initialisation */
static int check_parameters(Instance *m) {
    for (int k = 0; k < NP; ++k) {
        double v = m->p[k];
        if (!isfinite(v)) {
            say(m, fmi2Error, "logStatusError", "parameter %s must be finite", P_NAMES[k]);
            return 1;
        }
        if (!isnan(P_MIN[k]) && (v < P_MIN[k] || (P_MIN_STRICT[k] && v == P_MIN[k]))) {
            say(m, fmi2Error, "logStatusError", "parameter %s must be %s %g, got %g",
                P_NAMES[k], P_MIN_STRICT[k] ? ">" : ">=", P_MIN[k], v);
            return 1;
        }
    }
    return 0;
}

static int equilibrate(Instance *m) {
    double scale = 1.0;
    for (int iteration = 0; iteration < EQ_ITERATIONS; ++iteration) {
        call(m, bl_eq, EQ_TIME, m->x, m->r, m->jr);
        double largest = 0.0;
        for (int i = 0; i < NB; ++i) largest = fmax(largest, fabs(m->r[i]));
        if (!isfinite(largest)) break;
        scale = fmax(scale, largest);
        if (largest <= EQ_TOLERANCE * scale) {
            say(m, fmi2OK, "logEvents", "static equilibrium after %d iterations", iteration);
            return 0;
        }
        for (int i = 0; i < NB; ++i) m->r[i] = -m->r[i];
        if (bl_lstsq(NB, NF, m->jr, m->r, m->step, m->lwork)) {
            say(m, fmi2Error, "logStatusError", "static equilibrium: the free states do not "
                "determine the balanced rates (rank-deficient Jacobian)");
            return 1;
        }
        for (int k = 0; k < NF; ++k) m->x[FREE[k]] += m->step[k];
    }
    say(m, fmi2Error, "logStatusError", "no static equilibrium found from the start values");
    return 1;
}

static int initialize(Instance *m) {
    if (check_parameters(m)) return 1;
    if (!m->states_set && HAS_X0) {
        double start[NXA];
        call(m, bl_x0, m->t, m->x, start, NULL);
        memcpy(m->x, start, sizeof start);
    }
    if (NF && equilibrate(m)) return 1;
    m->dirty = 1;
    refresh(m);
    memcpy(m->zprev, m->z, sizeof m->zprev);
    for (int i = 0; i < NX; ++i)
        if (!isfinite(m->dx[i])) {
            say(m, fmi2Error, "logStatusError", "the rates are not finite at the start");
            return 1;
        }
    return 0;
}

/* ---------------------------------------------------------------- co-simulation */
static int sign_of(double v) { return (v > 0) - (v < 0); }

/* the first time in (t0, t1] where a switching function of time alone changes sign,
   located by bisection (the time just after it), or t1 */
static double next_switch(Instance *m, double t0, double t1, int *found) {
    *found = 0;
    if (!NZ_SWITCH) return t1;
    call(m, bl_ind, t0, m->x, m->sw0, NULL);
    call(m, bl_ind, t1, m->x, m->sw1, NULL);
    double earliest = t1;
    for (int k = 0; k < NZ_SWITCH; ++k) {
        int s0 = sign_of(m->sw0[k]), s1 = sign_of(m->sw1[k]);
        if (s0 == 0 || s0 == s1) continue;
        double low = t0, high = t1;
        for (int i = 0; i < 200 && high - low > 1e-13 * fmax(1.0, fabs(high)); ++i) {
            double middle = 0.5 * (low + high);
            call(m, bl_ind, middle, m->x, m->sw1, NULL);
            if (sign_of(m->sw1[k]) == s0) low = middle; else high = middle;
        }
        if (high < earliest) { earliest = high; *found = 1; }
    }
    return earliest;
}

static double initial_step(Instance *m, double span) {
    double d0 = 0.0, d1 = 0.0;
    for (int i = 0; i < NX; ++i) {
        double scale = m->atol + m->rtol * fabs(m->x[i]);
        d0 += (m->x[i] / scale) * (m->x[i] / scale);
        d1 += (m->f0[i] / scale) * (m->f0[i] / scale);
    }
    double h = (d0 < 1e-10 || d1 < 1e-10) ? 1e-6 : 0.01 * sqrt(d0 / d1);
    return fmin(h, span);
}

static fmi2Status integrate(Instance *m, double t_end) {
    double h = m->step_size;
    int last_rejected = 0;
    long first = m->steps;
    while (m->t < t_end - 1e-13 * fmax(1.0, fabs(t_end))) {
        if (m->steps - first > MAX_STEPS) {
            say(m, fmi2Error, "logStatusError", "more than %d internal steps in one "
                "communication step, at t = %g", MAX_STEPS, m->t);
            return fmi2Error;
        }
        if (rates(m, m->t, m->x, m->f0)) {
            say(m, fmi2Error, "logStatusError", "rates not finite at t = %g", m->t);
            return fmi2Error;
        }
        if (h <= 0) h = initial_step(m, t_end - m->t);
        call(m, bl_jac, m->t, m->x, m->jac, m->ft);
        for (;;) {
            double target = m->t + h;
            int truncated = 0, found = 0;
            if (target > t_end || t_end - target < 1e-3 * h) { target = t_end; truncated = 1; }
            target = next_switch(m, m->t, target, &found);
            double size = target - m->t, error = 0.0;
            int failed = bl_rodas4_step(NX, rates, m, m->t, size, m->x, m->f0, m->jac,
                                        m->ft, m->rtol, m->atol, m->y1, &error, m->work,
                                        m->pivot);
            ++m->steps;
            if (failed) error = 1e10;
            double factor = 0.9 * pow(fmax(error, 1e-10), -0.25);
            factor = fmin(last_rejected ? 1.0 : 6.0, fmax(0.2, factor));
            if (error <= 1.0) {
                memcpy(m->x, m->y1, sizeof(double) * NX);
                m->t = target;
                if (NSTOP) {
                    call(m, bl_ind, m->t, m->x, m->sw1, NULL);
                    if (stop_crossed(m, m->sw1)) {
                        m->terminated = 1;
                        m->dirty = 1;
                        return fmi2Discard;
                    }
                }
                /* after a time switch the rates jump: estimate a first step again */
                double proposed = size * factor;
                if (truncated && !found) proposed = fmax(proposed, h);
                h = found ? 0.0 : proposed;
                last_rejected = 0;
                break;
            }
            ++m->rejected;
            last_rejected = 1;
            h = size * fmax(0.1, factor);
            if (h < 1e-14 * fmax(1.0, fabs(m->t))) {
                say(m, fmi2Error, "logStatusError", "step size too small at t = %g", m->t);
                return fmi2Error;
            }
        }
    }
    m->t = t_end;
    m->step_size = h;
    m->dirty = 1;
    return fmi2OK;
}

/* ---------------------------------------------------------------- FMI 2.0 functions */
#define INSTANCE Instance *m = (Instance *)c; if (!m) return fmi2Error

FMI2_EXPORT const char *fmi2GetTypesPlatform(void) { return "default"; }
FMI2_EXPORT const char *fmi2GetVersion(void) { return "2.0"; }

FMI2_EXPORT fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n,
                                           const fmi2String categories[]) {
    INSTANCE;
    (void)n; (void)categories;
    m->logging = on;
    return fmi2OK;
}

static void reset(Instance *m) {
    memcpy(m->p, P_START, sizeof m->p);
    memcpy(m->x, X_START, sizeof m->x);
    memset(m->u, 0, sizeof m->u);
    m->rtol = RTOL_START;
    m->atol = ATOL_START;
    m->t = 0.0;
    m->start_time = 0.0;
    m->step_size = 0.0;
    m->states_set = 0;
    m->terminated = 0;
    m->dirty = 1;
    m->steps = m->rejected = 0;
    m->mode = MODE_INSTANTIATED;
}

FMI2_EXPORT fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid,
                                          fmi2String location,
                                          const fmi2CallbackFunctions *callbacks,
                                          fmi2Boolean visible, fmi2Boolean logging) {
    (void)location; (void)visible;
    Instance *m = (Instance *)calloc(1, sizeof(Instance));
    if (!m) return NULL;
    if (callbacks) m->callbacks = *callbacks;
    snprintf(m->name, sizeof m->name, "%s", name ? name : MODEL_IDENTIFIER);
    m->type = type;
    m->logging = logging;
    if (!guid || strcmp(guid, MODEL_GUID) != 0) {
        say(m, fmi2Error, "logStatusError", "wrong GUID %s (expected %s)",
            guid ? guid : "(none)", MODEL_GUID);
        free(m);
        return NULL;
    }
    reset(m);
    return m;
}

FMI2_EXPORT void fmi2FreeInstance(fmi2Component c) { free(c); }

FMI2_EXPORT fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined,
                                           fmi2Real tolerance, fmi2Real startTime,
                                           fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
    INSTANCE;
    (void)stopTimeDefined; (void)stopTime;
    if (toleranceDefined && tolerance > 0) {
        m->rtol = tolerance;
        m->atol = tolerance * ATOL_PER_RTOL;
    }
    m->t = m->start_time = startTime;
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    INSTANCE;
    m->mode = MODE_INITIALIZATION;
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    INSTANCE;
    if (initialize(m)) return fmi2Error;
    m->mode = m->type == fmi2ModelExchange ? MODE_EVENT : MODE_STEP;
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2Terminate(fmi2Component c) {
    INSTANCE;
    say(m, fmi2OK, "logEvents", "%ld internal steps, %ld rejected", m->steps, m->rejected);
    m->mode = MODE_TERMINATED;
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2Reset(fmi2Component c) {
    INSTANCE;
    reset(m);
    return fmi2OK;
}

static double *slot(Instance *m, fmi2ValueReference vr, int writing) {
    if (vr < VR_RTOL) return &m->p[vr];
    if (vr == VR_RTOL) return &m->rtol;
    if (vr == VR_ATOL) return &m->atol;
    if (vr < VR_X) return &m->u[vr - VR_U];
    if (vr < VR_DX) {
        if (writing) m->states_set = 1;
        return &m->x[vr - VR_X];
    }
    if (writing) return NULL;
    refresh(m);
    if (vr < VR_Y) return &m->dx[vr - VR_DX];
    if (vr < VR_END) return &m->y[vr - VR_Y];
    return NULL;
}

FMI2_EXPORT fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                   fmi2Real value[]) {
    INSTANCE;
    for (size_t i = 0; i < n; ++i) {
        double *v = slot(m, vr[i], 0);
        if (!v) { say(m, fmi2Error, "logStatusError", "no real vr %u", vr[i]); return fmi2Error; }
        value[i] = *v;
    }
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                   const fmi2Real value[]) {
    INSTANCE;
    for (size_t i = 0; i < n; ++i) {
        double *v = slot(m, vr[i], 1);
        if (!v) {
            say(m, fmi2Error, "logStatusError", "real vr %u cannot be set", vr[i]);
            return fmi2Error;
        }
        *v = value[i];
    }
    m->dirty = 1;
    return fmi2OK;
}

static fmi2Status none(Instance *m, size_t n, const char *what) {
    if (n == 0) return fmi2OK;
    say(m, fmi2Error, "logStatusError", "the model has no %s variables", what);
    return fmi2Error;
}

FMI2_EXPORT fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[],
                                      size_t n, fmi2Integer value[]) {
    INSTANCE; (void)vr; (void)value; return none(m, n, "integer");
}
FMI2_EXPORT fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[],
                                      size_t n, const fmi2Integer value[]) {
    INSTANCE; (void)vr; (void)value; return none(m, n, "integer");
}
FMI2_EXPORT fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[],
                                      size_t n, fmi2Boolean value[]) {
    INSTANCE; (void)vr; (void)value; return none(m, n, "boolean");
}
FMI2_EXPORT fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[],
                                      size_t n, const fmi2Boolean value[]) {
    INSTANCE; (void)vr; (void)value; return none(m, n, "boolean");
}
FMI2_EXPORT fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[],
                                     size_t n, fmi2String value[]) {
    INSTANCE; (void)vr; (void)value; return none(m, n, "string");
}
FMI2_EXPORT fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[],
                                     size_t n, const fmi2String value[]) {
    INSTANCE; (void)vr; (void)value; return none(m, n, "string");
}

static fmi2Status unsupported(fmi2Component c, const char *what) {
    Instance *m = (Instance *)c;
    if (m) say(m, fmi2Error, "logStatusError", "%s is not supported", what);
    return fmi2Error;
}

/* an FMU state is a copy of the instance (its callbacks and name stay the instance's) */
FMI2_EXPORT fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *s) {
    INSTANCE;
    if (!*s) *s = malloc(sizeof(Instance));
    if (!*s) return fmi2Error;
    memcpy(*s, m, sizeof(Instance));
    return fmi2OK;
}
FMI2_EXPORT fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate s) {
    INSTANCE;
    if (!s) return fmi2Error;
    fmi2CallbackFunctions callbacks = m->callbacks;
    char name[sizeof m->name];
    memcpy(name, m->name, sizeof name);
    memcpy(m, s, sizeof(Instance));
    m->callbacks = callbacks;
    memcpy(m->name, name, sizeof name);
    m->dirty = 1;
    return fmi2OK;
}
FMI2_EXPORT fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *s) {
    (void)c;
    if (s) { free(*s); *s = NULL; }
    return fmi2OK;
}
FMI2_EXPORT fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate s,
                                                  size_t *size) {
    (void)c; (void)s;
    *size = sizeof(Instance) + sizeof(MODEL_GUID);
    return fmi2OK;
}
FMI2_EXPORT fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate s,
                                             fmi2Byte data[], size_t size) {
    INSTANCE;
    if (!s || size < sizeof(Instance) + sizeof(MODEL_GUID)) return fmi2Error;
    memcpy(data, MODEL_GUID, sizeof(MODEL_GUID));
    memcpy(data + sizeof(MODEL_GUID), s, sizeof(Instance));
    return fmi2OK;
}
FMI2_EXPORT fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte data[],
                                               size_t size, fmi2FMUstate *s) {
    INSTANCE;
    if (size != sizeof(Instance) + sizeof(MODEL_GUID) ||
        memcmp(data, MODEL_GUID, sizeof(MODEL_GUID)) != 0) {
        say(m, fmi2Error, "logStatusError", "not a state of this FMU (its GUID and size)");
        return fmi2Error;
    }
    if (!*s) *s = malloc(sizeof(Instance));
    if (!*s) return fmi2Error;
    memcpy(*s, data + sizeof(MODEL_GUID), sizeof(Instance));
    return fmi2OK;
}
/* derivatives of state derivatives and outputs along states and inputs (exact, CasADi's
   forward mode); parameters are no knowns here */
FMI2_EXPORT fmi2Status fmi2GetDirectionalDerivative(
        fmi2Component c, const fmi2ValueReference unknown[], size_t nu,
        const fmi2ValueReference known[], size_t nk, const fmi2Real dv_known[],
        fmi2Real dv_unknown[]) {
    INSTANCE;
    double seed_x[NXA] = {0}, seed_u[NUA] = {0}, rates[NXA], outputs[NYA], time = m->t;
    for (size_t k = 0; k < nk; ++k) {
        fmi2ValueReference vr = known[k];
        if (vr >= VR_X && vr < VR_DX) seed_x[vr - VR_X] += dv_known[k];
        else if (vr >= VR_U && vr < VR_X) seed_u[vr - VR_U] += dv_known[k];
        else {
            say(m, fmi2Error, "logStatusError", "directional derivative: vr %u is not a "
                "state or an input", vr);
            return fmi2Error;
        }
    }
    m->arg[0] = &time; m->arg[1] = m->x; m->arg[2] = m->p; m->arg[3] = m->u;
    m->arg[4] = seed_x; m->arg[5] = seed_u;
    m->res[0] = rates; m->res[1] = outputs;
    if (bl_dir(m->arg, m->res, m->iw, m->w, 0)) return fmi2Error;
    for (size_t i = 0; i < nu; ++i) {
        fmi2ValueReference vr = unknown[i];
        if (vr >= VR_DX && vr < VR_Y) dv_unknown[i] = rates[vr - VR_DX];
        else if (vr >= VR_Y && vr < VR_END) dv_unknown[i] = outputs[vr - VR_Y];
        else if (vr >= VR_X && vr < VR_DX) dv_unknown[i] = seed_x[vr - VR_X];
        else {
            say(m, fmi2Error, "logStatusError", "directional derivative: vr %u is not a "
                "derivative or an output", vr);
            return fmi2Error;
        }
    }
    return fmi2OK;
}

/* model exchange */
FMI2_EXPORT fmi2Status fmi2EnterEventMode(fmi2Component c) {
    INSTANCE; m->mode = MODE_EVENT; return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo *info) {
    INSTANCE;
    /* the switches change no discrete state: the importer only restarts its integrator;
       a stop event ends the run */
    refresh(m);
    info->newDiscreteStatesNeeded = fmi2False;
    info->terminateSimulation = NSTOP && stop_crossed(m, m->z);
    info->nominalsOfContinuousStatesChanged = fmi2False;
    info->valuesOfContinuousStatesChanged = fmi2False;
    info->nextEventTimeDefined = fmi2False;
    info->nextEventTime = 0.0;
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c) {
    INSTANCE; m->mode = MODE_CONTINUOUS; return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2CompletedIntegratorStep(fmi2Component c,
                                                   fmi2Boolean noSetFMUStatePriorToCurrentPoint,
                                                   fmi2Boolean *enterEventMode,
                                                   fmi2Boolean *terminateSimulation) {
    INSTANCE;
    (void)noSetFMUStatePriorToCurrentPoint;
    *enterEventMode = fmi2False;
    refresh(m);
    *terminateSimulation = NSTOP && stop_crossed(m, m->z);
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2SetTime(fmi2Component c, fmi2Real time) {
    INSTANCE; m->t = time; m->dirty = 1; return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t n) {
    INSTANCE;
    if (n != NX) return fmi2Error;
    memcpy(m->x, x, sizeof(double) * n);
    m->dirty = 1;
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real dx[], size_t n) {
    INSTANCE;
    if (n != NX) return fmi2Error;
    refresh(m);
    memcpy(dx, m->dx, sizeof(double) * n);
    for (size_t i = 0; i < n; ++i)
        if (!isfinite(dx[i])) {
            say(m, fmi2Error, "logStatusError", "rates not finite at t = %g", m->t);
            return fmi2Error;
        }
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real z[], size_t n) {
    INSTANCE;
    if (n != NZ) return fmi2Error;
    refresh(m);
    memcpy(z, m->z, sizeof(double) * n);
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t n) {
    INSTANCE;
    if (n != NX) return fmi2Error;
    memcpy(x, m->x, sizeof(double) * n);
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x[],
                                                         size_t n) {
    INSTANCE;
    /* FMI's default nominal, 1 in SI: an importer's absolute tolerance rtol * nominal
       then resolves a pin gap of 1e-7 m at rtol 1e-10 to 1e-10 m, not to 1e-17 m */
    if (n != NX) return fmi2Error;
    for (size_t i = 0; i < n; ++i) x[i] = 1.0;
    return fmi2OK;
}

/* co-simulation */
FMI2_EXPORT fmi2Status fmi2SetRealInputDerivatives(fmi2Component c,
                                                   const fmi2ValueReference vr[], size_t n,
                                                   const fmi2Integer order[],
                                                   const fmi2Real value[]) {
    (void)vr; (void)order; (void)value;
    if (n == 0) return fmi2OK;
    return unsupported(c, "fmi2SetRealInputDerivatives (canInterpolateInputs is false)");
}

FMI2_EXPORT fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c,
                                                    const fmi2ValueReference vr[], size_t n,
                                                    const fmi2Integer order[],
                                                    fmi2Real value[]) {
    (void)vr; (void)order; (void)value;
    if (n == 0) return fmi2OK;
    return unsupported(c, "fmi2GetRealOutputDerivatives (maxOutputDerivativeOrder is 0)");
}

FMI2_EXPORT fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint,
                                  fmi2Real communicationStepSize,
                                  fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    INSTANCE;
    (void)noSetFMUStatePriorToCurrentPoint;
    if (m->terminated) return fmi2Error;
    if (fabs(currentCommunicationPoint - m->t) > 1e-9 * fmax(1.0, fabs(m->t))) {
        say(m, fmi2Error, "logStatusError", "doStep from %g, but the FMU is at %g",
            currentCommunicationPoint, m->t);
        return fmi2Error;
    }
    m->t = currentCommunicationPoint;
    fmi2Status status = integrate(m, currentCommunicationPoint + communicationStepSize);
    if (status != fmi2OK) m->terminated = 1;
    return status;
}

FMI2_EXPORT fmi2Status fmi2CancelStep(fmi2Component c) {
    return unsupported(c, "fmi2CancelStep (doStep is synchronous)");
}

FMI2_EXPORT fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s,
                                     fmi2Status *value) {
    INSTANCE;
    if (s != fmi2DoStepStatus) return fmi2Discard;
    *value = m->terminated ? fmi2Error : fmi2OK;
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s,
                                         fmi2Real *value) {
    INSTANCE;
    if (s != fmi2LastSuccessfulTime) return fmi2Discard;
    *value = m->t;
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s,
                                            fmi2Integer *value) {
    (void)c; (void)s; (void)value; return fmi2Discard;
}

FMI2_EXPORT fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s,
                                            fmi2Boolean *value) {
    INSTANCE;
    if (s != fmi2Terminated) return fmi2Discard;
    *value = m->terminated;
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s,
                                           fmi2String *value) {
    (void)c; (void)s; (void)value; return fmi2Discard;
}
"""
"""C source of the FMI 2.0 functions (model exchange and co-simulation)."""
