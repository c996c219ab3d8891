/* A fixed-gain PI flight controller as an FMI 2.0 Co-Simulation FMU: not ours, for
 * scoring on the benchmark suite (tests/fmu/test_benchmark.py builds it with gcc).
 *
 * Inputs V gamma chi (measured) and r_V r_gamma r_chi (the mission's reference);
 * outputs T n mu. With e = r - x and I the integral of e (Euler over each step):
 *   T  = T0 + kp_V e_V + ki_V I_V
 *   a_gamma = cos(gamma) + V / g (kp_gamma e_gamma + ki_gamma I_gamma)   (load along the lift)
 *   a_chi   = V cos(gamma) / g (kp_chi e_chi + ki_chi I_chi)             (load across it)
 *   n  = hypot(a_chi, a_gamma),  mu = atan2(a_chi, a_gamma)
 * No fault estimation: it outputs no sigma_hat. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

enum { V, GAMMA, CHI, R_V, R_GAMMA, R_CHI, T, N, MU, KP_V, KI_V, KP_GAMMA, KI_GAMMA, KP_CHI, KI_CHI, T0, COUNT };

static const double START[COUNT] = {300, 0, 0, 300, 0, 0, 0, 0, 0, 2000, 200, 2, 0.5, 1, 0.1, 41000};

typedef struct {
    double r[COUNT];
    double integral[3];
    double time;
    fmi2CallbackFunctions cb;
    fmi2String name;
} Pi;

static void outputs(Pi *p) {
    const double g = 9.81;
    double e_v = p->r[R_V] - p->r[V], e_g = p->r[R_GAMMA] - p->r[GAMMA], e_c = p->r[R_CHI] - p->r[CHI];
    double a_gamma = cos(p->r[GAMMA]) + p->r[V] / g * (p->r[KP_GAMMA] * e_g + p->r[KI_GAMMA] * p->integral[1]);
    double a_chi = p->r[V] * cos(p->r[GAMMA]) / g * (p->r[KP_CHI] * e_c + p->r[KI_CHI] * p->integral[2]);
    p->r[T] = p->r[T0] + p->r[KP_V] * e_v + p->r[KI_V] * p->integral[0];
    p->r[N] = hypot(a_chi, a_gamma);
    p->r[MU] = atan2(a_chi, a_gamma);
}

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }
fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cats[]) { return fmi2OK; }

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String location,
                              const fmi2CallbackFunctions *cb, fmi2Boolean visible, fmi2Boolean logging) {
    if (type != fmi2CoSimulation) return NULL;
    Pi *p = calloc(1, sizeof(Pi));
    if (!p) return NULL;
    memcpy(p->r, START, sizeof START);
    p->cb = *cb;
    p->name = name;
    return p;
}

void fmi2FreeInstance(fmi2Component c) { free(c); }
fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tol, fmi2Real tolerance, fmi2Real start, fmi2Boolean stop,
                               fmi2Real stop_time) {
    ((Pi *)c)->time = start;
    return fmi2OK;
}
fmi2Status fmi2EnterInitializationMode(fmi2Component c) { return fmi2OK; }
fmi2Status fmi2ExitInitializationMode(fmi2Component c) { return fmi2OK; }
fmi2Status fmi2Terminate(fmi2Component c) { return fmi2OK; }
fmi2Status fmi2Reset(fmi2Component c) {
    Pi *p = c;
    memcpy(p->r, START, sizeof START);
    memset(p->integral, 0, sizeof p->integral);
    return fmi2OK;
}

static fmi2Status bad(Pi *p, const char *message) {
    if (p->cb.logger) p->cb.logger(p->cb.componentEnvironment, p->name, fmi2Error, "logStatusError", message);
    return fmi2Error;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real value[]) {
    Pi *p = c;
    outputs(p);
    for (size_t i = 0; i < n; i++) {
        if (vr[i] >= COUNT) return bad(p, "unknown value reference");
        value[i] = p->r[vr[i]];
    }
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real value[]) {
    Pi *p = c;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] >= COUNT || (vr[i] >= T && vr[i] <= MU)) return bad(p, "not an input or parameter");
        p->r[vr[i]] = value[i];
    }
    return fmi2OK;
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean no_prior) {
    Pi *p = c;
    if (!(h > 0)) return bad(p, "the step must be positive");
    p->integral[0] += (p->r[R_V] - p->r[V]) * h;
    p->integral[1] += (p->r[R_GAMMA] - p->r[GAMMA]) * h;
    p->integral[2] += (p->r[R_CHI] - p->r[CHI]) * h;
    p->time = t + h;
    return fmi2OK;
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value) {
    if (s != fmi2LastSuccessfulTime) return fmi2Discard;
    *value = ((Pi *)c)->time;
    return fmi2OK;
}

/* What this FMU does not have: no Integer, Boolean or String variables, no FMU state,
 * no derivatives, no asynchronous steps. */
#define UNSUPPORTED(name, ...) \
    fmi2Status name(__VA_ARGS__) { return bad((Pi *)c, #name " is not supported"); }
UNSUPPORTED(fmi2GetInteger, fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[])
UNSUPPORTED(fmi2GetBoolean, fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[])
UNSUPPORTED(fmi2GetString, fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[])
UNSUPPORTED(fmi2SetInteger, fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[])
UNSUPPORTED(fmi2SetBoolean, fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean v[])
UNSUPPORTED(fmi2SetString, fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String v[])
UNSUPPORTED(fmi2GetFMUstate, fmi2Component c, fmi2FMUstate *s)
UNSUPPORTED(fmi2SetFMUstate, fmi2Component c, fmi2FMUstate s)
UNSUPPORTED(fmi2FreeFMUstate, fmi2Component c, fmi2FMUstate *s)
UNSUPPORTED(fmi2SerializedFMUstateSize, fmi2Component c, fmi2FMUstate s, size_t *n)
UNSUPPORTED(fmi2SerializeFMUstate, fmi2Component c, fmi2FMUstate s, fmi2Byte b[], size_t n)
UNSUPPORTED(fmi2DeSerializeFMUstate, fmi2Component c, const fmi2Byte b[], size_t n, fmi2FMUstate *s)
UNSUPPORTED(fmi2GetDirectionalDerivative, fmi2Component c, const fmi2ValueReference u[], size_t nu,
            const fmi2ValueReference z[], size_t nz, const fmi2Real dv[], fmi2Real dz[])
UNSUPPORTED(fmi2SetRealInputDerivatives, fmi2Component c, const fmi2ValueReference vr[], size_t n,
            const fmi2Integer order[], const fmi2Real v[])
UNSUPPORTED(fmi2GetRealOutputDerivatives, fmi2Component c, const fmi2ValueReference vr[], size_t n,
            const fmi2Integer order[], fmi2Real v[])
UNSUPPORTED(fmi2CancelStep, fmi2Component c)
UNSUPPORTED(fmi2GetStatus, fmi2Component c, const fmi2StatusKind s, fmi2Status *v)
UNSUPPORTED(fmi2GetIntegerStatus, fmi2Component c, const fmi2StatusKind s, fmi2Integer *v)
UNSUPPORTED(fmi2GetBooleanStatus, fmi2Component c, const fmi2StatusKind s, fmi2Boolean *v)
UNSUPPORTED(fmi2GetStringStatus, fmi2Component c, const fmi2StatusKind s, fmi2String *v)
