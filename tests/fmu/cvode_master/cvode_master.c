/* A CVode master for the two units as FMI 2.0 Model Exchange, in the closed loop
 * (tests/fmu/test_cvode_master.py builds it with gcc against libsundials and drives it).
 *
 * The joint state is the plant's 3 states then the controller's 14. At every right-hand
 * side: both times and states set, the plant's x read and set as the controller's
 * measurement, the controller's u read and set as the plant's input, both derivatives
 * read. CVODE BDF with a dense direct linear solver; its Jacobian either by CVODE's own
 * difference quotients (jacobian=cvode) or assembled from fmi2GetDirectionalDerivative of
 * both units (jacobian=fmu):
 *
 *   J = [ dfp/dxp + dfp/du du/dx   dfp/du du/dxc ]
 *       [ dfc/dx                   dfc/dxc       ]
 *
 * (x = xp: the plant's outputs are its states; dfc/dx and du/dx are the controller's
 * derivatives with respect to its measured inputs, u included). Time events stop the
 * integrator at the units' next event time; after every accepted step
 * fmi2CompletedIntegratorStep asks for step events (the projection of eq. 9, the fault
 * flags); at an event both units go through event mode and CVODE restarts. A Discard
 * from an evaluation is a recoverable error: CVODE retries with a smaller step.
 *
 * Usage: cvode_master key=value ...  (see `usage` below). Writes the CSV of the samples
 * and prints the statistics as one JSON object to stdout. */
#include <dlfcn.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include "fmi2Functions.h"

enum { NP = 3, NC = 14, N = NP + NC, NU = 3, MAX_RECORD = 16 };

/* The FMI 2.0 functions the master calls, of one unit. */
typedef struct {
    void *library;
    fmi2Component c;
    fmi2InstantiateTYPE *instantiate;
    fmi2FreeInstanceTYPE *free_instance;
    fmi2SetupExperimentTYPE *setup_experiment;
    fmi2EnterInitializationModeTYPE *enter_initialization_mode;
    fmi2ExitInitializationModeTYPE *exit_initialization_mode;
    fmi2TerminateTYPE *terminate;
    fmi2GetRealTYPE *get_real;
    fmi2SetRealTYPE *set_real;
    fmi2GetDirectionalDerivativeTYPE *get_directional_derivative;
    fmi2EnterEventModeTYPE *enter_event_mode;
    fmi2NewDiscreteStatesTYPE *new_discrete_states;
    fmi2EnterContinuousTimeModeTYPE *enter_continuous_time_mode;
    fmi2CompletedIntegratorStepTYPE *completed_integrator_step;
    fmi2SetTimeTYPE *set_time;
    fmi2SetContinuousStatesTYPE *set_continuous_states;
    fmi2GetDerivativesTYPE *get_derivatives;
    fmi2GetContinuousStatesTYPE *get_continuous_states;
} Unit;

typedef struct {
    Unit plant, controller;
    /* Value references: the plant's outputs x and inputs u, the controller's measured
     * inputs x and outputs u, the states and derivatives of both, the recorded outputs. */
    fmi2ValueReference plant_x[NP], plant_u[NU], ctrl_x[NP], ctrl_u[NU];
    fmi2ValueReference plant_states[NP], plant_ders[NP], ctrl_states[NC], ctrl_ders[NC];
    fmi2ValueReference record[MAX_RECORD];
    size_t n_record;
    long rhs, output_rhs, dd_calls, discards, events;
} Loop;

static void die(const char *format, ...) {
    va_list args;
    va_start(args, format);
    fprintf(stderr, "cvode_master: ");
    vfprintf(stderr, format, args);
    fprintf(stderr, "\n");
    va_end(args);
    exit(2);
}

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                   fmi2String message, ...) {
    va_list args;
    va_start(args, message);
    fprintf(stderr, "[%s %d %s] ", name, (int)status, category);
    vfprintf(stderr, message, args);
    fprintf(stderr, "\n");
    va_end(args);
}

static void *symbol(void *library, const char *name) {
    void *f = dlsym(library, name);
    if (!f) die("%s: %s", name, dlerror());
    return f;
}

static void load(Unit *u, const char *path) {
    u->library = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!u->library) die("%s", dlerror());
#define LOAD(field, name) u->field = symbol(u->library, name)
    LOAD(instantiate, "fmi2Instantiate");
    LOAD(free_instance, "fmi2FreeInstance");
    LOAD(setup_experiment, "fmi2SetupExperiment");
    LOAD(enter_initialization_mode, "fmi2EnterInitializationMode");
    LOAD(exit_initialization_mode, "fmi2ExitInitializationMode");
    LOAD(terminate, "fmi2Terminate");
    LOAD(get_real, "fmi2GetReal");
    LOAD(set_real, "fmi2SetReal");
    LOAD(get_directional_derivative, "fmi2GetDirectionalDerivative");
    LOAD(enter_event_mode, "fmi2EnterEventMode");
    LOAD(new_discrete_states, "fmi2NewDiscreteStates");
    LOAD(enter_continuous_time_mode, "fmi2EnterContinuousTimeMode");
    LOAD(completed_integrator_step, "fmi2CompletedIntegratorStep");
    LOAD(set_time, "fmi2SetTime");
    LOAD(set_continuous_states, "fmi2SetContinuousStates");
    LOAD(get_derivatives, "fmi2GetDerivatives");
    LOAD(get_continuous_states, "fmi2GetContinuousStates");
#undef LOAD
}

static const fmi2CallbackFunctions CALLBACKS = {logger, calloc, free, NULL, NULL};

static void ok(fmi2Status status, const char *what) {
    if (status != fmi2OK) die("%s returned status %d", what, (int)status);
}

/* Sets time and states of both units and exchanges x and u: what every evaluation
 * (derivatives, outputs, directional derivatives) starts from. Returns the worst status. */
static fmi2Status set_point(Loop *lp, double t, const double *y, double *x, double *u) {
    Unit *p = &lp->plant, *c = &lp->controller;
    ok(p->set_time(p->c, t), "plant fmi2SetTime");
    ok(c->set_time(c->c, t), "controller fmi2SetTime");
    ok(p->set_continuous_states(p->c, y, NP), "plant fmi2SetContinuousStates");
    ok(c->set_continuous_states(c->c, y + NP, NC), "controller fmi2SetContinuousStates");
    fmi2Status s = p->get_real(p->c, lp->plant_x, NP, x);
    if (s != fmi2OK) return s;
    ok(c->set_real(c->c, lp->ctrl_x, NP, x), "controller fmi2SetReal");
    s = c->get_real(c->c, lp->ctrl_u, NU, u);
    if (s != fmi2OK) return s;
    ok(p->set_real(p->c, lp->plant_u, NU, u), "plant fmi2SetReal");
    return fmi2OK;
}

/* The joint derivatives; a Discard is CVODE's recoverable error (a smaller step). */
static fmi2Status evaluate(Loop *lp, double t, const double *y, double *dy, double *x, double *u) {
    fmi2Status s = set_point(lp, t, y, x, u);
    if (s == fmi2OK) s = lp->plant.get_derivatives(lp->plant.c, dy, NP);
    if (s == fmi2OK) s = lp->controller.get_derivatives(lp->controller.c, dy + NP, NC);
    return s;
}

static int status_to_cvode(Loop *lp, fmi2Status s) {
    if (s == fmi2OK) return 0;
    if (s == fmi2Discard) {
        lp->discards++;
        return 1;
    }
    return -1;
}

static int rhs(realtype t, N_Vector y, N_Vector ydot, void *data) {
    Loop *lp = data;
    double x[NP], u[NU];
    lp->rhs++;
    return status_to_cvode(lp, evaluate(lp, t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot), x, u));
}

/* One column of a unit's Jacobian: d(unknowns)/d(known). */
static fmi2Status column(Loop *lp, Unit *unit, const fmi2ValueReference *unknowns, size_t n_unknown,
                         fmi2ValueReference known, double *out) {
    const double seed = 1.0;
    lp->dd_calls++;
    return unit->get_directional_derivative(unit->c, unknowns, n_unknown, &known, 1, &seed, out);
}

static int jacobian(realtype t, N_Vector y, N_Vector fy, SUNMatrix J, void *data, N_Vector t1, N_Vector t2,
                    N_Vector t3) {
    Loop *lp = data;
    double x[NP], u[NU];
    fmi2Status s = set_point(lp, t, N_VGetArrayPointer(y), x, u);
    if (s != fmi2OK) return status_to_cvode(lp, s);
    /* The plant: dfp/dxp and dfp/du, 3 x 3 each. */
    double dfp_dx[NP][NP], dfp_du[NU][NP]; /* [column][row] */
    for (int j = 0; j < NP && s == fmi2OK; j++) s = column(lp, &lp->plant, lp->plant_ders, NP, lp->plant_states[j], dfp_dx[j]);
    for (int j = 0; j < NU && s == fmi2OK; j++) s = column(lp, &lp->plant, lp->plant_ders, NP, lp->plant_u[j], dfp_du[j]);
    /* The controller: d(der(xc), u)/d(xc) and d(der(xc), u)/d(x). */
    fmi2ValueReference unknowns[NC + NU];
    memcpy(unknowns, lp->ctrl_ders, sizeof lp->ctrl_ders);
    memcpy(unknowns + NC, lp->ctrl_u, sizeof lp->ctrl_u);
    double dc_dxc[NC][NC + NU], dc_dx[NP][NC + NU];
    for (int j = 0; j < NC && s == fmi2OK; j++) s = column(lp, &lp->controller, unknowns, NC + NU, lp->ctrl_states[j], dc_dxc[j]);
    for (int j = 0; j < NP && s == fmi2OK; j++) s = column(lp, &lp->controller, unknowns, NC + NU, lp->ctrl_x[j], dc_dx[j]);
    if (s != fmi2OK) return status_to_cvode(lp, s);
    SUNMatZero(J);
    for (int i = 0; i < NP; i++) {
        for (int j = 0; j < NP; j++) {
            double v = dfp_dx[j][i];
            for (int k = 0; k < NU; k++) v += dfp_du[k][i] * dc_dx[j][NC + k];
            SM_ELEMENT_D(J, i, j) = v;
        }
        for (int j = 0; j < NC; j++) {
            double v = 0.0;
            for (int k = 0; k < NU; k++) v += dfp_du[k][i] * dc_dxc[j][NC + k];
            SM_ELEMENT_D(J, i, NP + j) = v;
        }
    }
    for (int i = 0; i < NC; i++) {
        for (int j = 0; j < NP; j++) SM_ELEMENT_D(J, NP + i, j) = dc_dx[j][i];
        for (int j = 0; j < NC; j++) SM_ELEMENT_D(J, NP + i, NP + j) = dc_dxc[j][i];
    }
    return 0;
}

/* Event mode for both units: the discrete updates until none is needed; returns whether
 * a state changed and sets the earliest next time event (INFINITY when none). */
static int event_update(Loop *lp, int enter, double *next_event) {
    int changed = 0;
    *next_event = INFINITY;
    Unit *units[2] = {&lp->plant, &lp->controller};
    for (int k = 0; k < 2; k++) {
        Unit *unit = units[k];
        if (enter) ok(unit->enter_event_mode(unit->c), "fmi2EnterEventMode");
        fmi2EventInfo info = {fmi2True};
        while (info.newDiscreteStatesNeeded) {
            ok(unit->new_discrete_states(unit->c, &info), "fmi2NewDiscreteStates");
            if (info.terminateSimulation) die("a unit asked to terminate");
        }
        changed |= info.valuesOfContinuousStatesChanged;
        if (info.nextEventTimeDefined && info.nextEventTime < *next_event) *next_event = info.nextEventTime;
        ok(unit->enter_continuous_time_mode(unit->c), "fmi2EnterContinuousTimeMode");
    }
    return changed;
}

static void states(Loop *lp, double *y) {
    ok(lp->plant.get_continuous_states(lp->plant.c, y, NP), "plant fmi2GetContinuousStates");
    ok(lp->controller.get_continuous_states(lp->controller.c, y + NP, NC), "controller fmi2GetContinuousStates");
}

/* A sample at (t, y): time, plant x, control u, the recorded controller outputs. */
static void sample(Loop *lp, FILE *csv, double t, const double *y) {
    double x[NP], u[NU], dy[N], rec[MAX_RECORD];
    lp->output_rhs++;
    ok(evaluate(lp, t, y, dy, x, u), "the evaluation of a sample");
    ok(lp->controller.get_real(lp->controller.c, lp->record, lp->n_record, rec), "controller fmi2GetReal");
    fprintf(csv, "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g", t, x[0], x[1], x[2], u[0], u[1], u[2]);
    for (size_t i = 0; i < lp->n_record; i++) fprintf(csv, ",%.17g", rec[i]);
    fprintf(csv, "\n");
}

/* key=value arguments. */
static const char *arg(int argc, char **argv, const char *key, const char *fallback) {
    size_t n = strlen(key);
    for (int i = 1; i < argc; i++)
        if (strncmp(argv[i], key, n) == 0 && argv[i][n] == '=') return argv[i] + n + 1;
    if (!fallback) die("missing argument %s=...", key);
    return fallback;
}

/* A comma-separated list of exactly `n` value references (at most MAX_RECORD when n is 0). */
static size_t vrs(const char *text, fmi2ValueReference *out, size_t n, const char *what) {
    size_t k = 0;
    char *end;
    while (*text) {
        if (k == (n ? n : MAX_RECORD)) die("%s: too many value references", what);
        out[k++] = (fmi2ValueReference)strtoul(text, &end, 10);
        if (end == text) die("%s: not a value reference list", what);
        text = *end == ',' ? end + 1 : end;
    }
    if (n && k != n) die("%s: expected %zu value references, got %zu", what, n, k);
    return k;
}

static void start(Unit *unit, const char *library, const char *name, const char *guid) {
    load(unit, library);
    unit->c = unit->instantiate(name, fmi2ModelExchange, guid, "", &CALLBACKS, fmi2False, fmi2False);
    if (!unit->c) die("%s: fmi2Instantiate failed", name);
    ok(unit->setup_experiment(unit->c, fmi2False, 0.0, 0.0, fmi2False, 0.0), "fmi2SetupExperiment");
    ok(unit->enter_initialization_mode(unit->c), "fmi2EnterInitializationMode");
    ok(unit->exit_initialization_mode(unit->c), "fmi2ExitInitializationMode");
}

/* CVODE's counters, which CVodeReInit resets: summed over the restarts. */
typedef struct {
    long steps, rhs_for_jacobian, jacobians, newton, error_fails, setups;
} Counters;

static void add_counters(void *cvode, Counters *total) {
    long steps, rhs_ls, jac, newton, fails, setups;
    CVodeGetNumSteps(cvode, &steps);
    CVodeGetNumLinRhsEvals(cvode, &rhs_ls);
    CVodeGetNumJacEvals(cvode, &jac);
    CVodeGetNumNonlinSolvIters(cvode, &newton);
    CVodeGetNumErrTestFails(cvode, &fails);
    CVodeGetNumLinSolvSetups(cvode, &setups);
    total->steps += steps;
    total->rhs_for_jacobian += rhs_ls;
    total->jacobians += jac;
    total->newton += newton;
    total->error_fails += fails;
    total->setups += setups;
}

static const char *usage =
    "plant=LIB plant_guid=G controller=LIB controller_guid=G plant_x=VRS plant_u=VRS ctrl_x=VRS ctrl_u=VRS\n"
    "plant_states=VRS plant_ders=VRS ctrl_states=VRS ctrl_ders=VRS record=VRS csv=PATH\n"
    "[jacobian=cvode|fmu] [rtol=1e-6] [atol=1e-8] [duration=60] [interval=0.01]";

static double now(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

int main(int argc, char **argv) {
    if (argc < 2) die("usage: cvode_master %s", usage);
    static Loop lp;
    vrs(arg(argc, argv, "plant_x", NULL), lp.plant_x, NP, "plant_x");
    vrs(arg(argc, argv, "plant_u", NULL), lp.plant_u, NU, "plant_u");
    vrs(arg(argc, argv, "ctrl_x", NULL), lp.ctrl_x, NP, "ctrl_x");
    vrs(arg(argc, argv, "ctrl_u", NULL), lp.ctrl_u, NU, "ctrl_u");
    vrs(arg(argc, argv, "plant_states", NULL), lp.plant_states, NP, "plant_states");
    vrs(arg(argc, argv, "plant_ders", NULL), lp.plant_ders, NP, "plant_ders");
    vrs(arg(argc, argv, "ctrl_states", NULL), lp.ctrl_states, NC, "ctrl_states");
    vrs(arg(argc, argv, "ctrl_ders", NULL), lp.ctrl_ders, NC, "ctrl_ders");
    lp.n_record = vrs(arg(argc, argv, "record", ""), lp.record, 0, "record");
    const char *jac = arg(argc, argv, "jacobian", "cvode");
    if (strcmp(jac, "cvode") != 0 && strcmp(jac, "fmu") != 0) die("jacobian=%s is neither cvode nor fmu", jac);
    double rtol = atof(arg(argc, argv, "rtol", "1e-6")), atol = atof(arg(argc, argv, "atol", "1e-8"));
    double duration = atof(arg(argc, argv, "duration", "60")), interval = atof(arg(argc, argv, "interval", "0.01"));
    if (!(rtol > 0 && atol > 0 && duration > 0 && interval > 0)) die("rtol, atol, duration, interval must be > 0");
    FILE *csv = fopen(arg(argc, argv, "csv", NULL), "w");
    if (!csv) die("cannot write the CSV");

    double wall = now();
    start(&lp.plant, arg(argc, argv, "plant", NULL), "plant", arg(argc, argv, "plant_guid", NULL));
    start(&lp.controller, arg(argc, argv, "controller", NULL), "controller", arg(argc, argv, "controller_guid", NULL));
    double next_event;
    event_update(&lp, 0, &next_event);

    SUNContext ctx;
    if (SUNContext_Create(NULL, &ctx)) die("SUNContext_Create");
    N_Vector y = N_VNew_Serial(N, ctx), out = N_VNew_Serial(N, ctx);
    double *yv = N_VGetArrayPointer(y);
    states(&lp, yv);
    void *cvode = CVodeCreate(CV_BDF, ctx);
    SUNMatrix A = SUNDenseMatrix(N, N, ctx);
    SUNLinearSolver LS = SUNLinSol_Dense(y, A, ctx);
    if (!cvode || CVodeInit(cvode, rhs, 0.0, y) || CVodeSStolerances(cvode, rtol, atol) ||
        CVodeSetUserData(cvode, &lp) || CVodeSetLinearSolver(cvode, LS, A) || CVodeSetMaxNumSteps(cvode, 1000000))
        die("CVODE setup");
    if (strcmp(jac, "fmu") == 0 && CVodeSetJacFn(cvode, jacobian)) die("CVodeSetJacFn");

    fprintf(csv, "time,V,gamma,chi,T,n,mu");
    const char *names = arg(argc, argv, "record_names", "");
    if (*names) fprintf(csv, ",%s", names);
    fprintf(csv, "\n");
    long k = 0; /* the next sample is at k * interval */
    long samples = (long)ceil(duration / interval - 1e-9);
    double t = 0.0;
    Counters total = {0};
    sample(&lp, csv, 0.0, yv);
    k = 1;
    while (t < duration) {
        double stop = fmin(duration, next_event);
        if (CVodeSetStopTime(cvode, stop)) die("CVodeSetStopTime");
        int flag = CVode(cvode, stop, y, &t, CV_ONE_STEP);
        if (flag < 0) die("CVode failed at t = %g s with flag %d", t, flag);
        /* The samples inside this step, from CVODE's interpolant. */
        for (; k <= samples; k++) {
            double tk = k == samples ? duration : k * interval;
            if (tk >= t * (1 - 1e-12)) break;
            if (CVodeGetDky(cvode, tk, 0, out)) die("CVodeGetDky at %g", tk);
            sample(&lp, csv, tk, N_VGetArrayPointer(out));
        }
        /* The accepted step: the units see its end point, then step and time events. */
        double x[NP], u[NU];
        ok(set_point(&lp, t, yv, x, u), "the end point of a step");
        fmi2Boolean enter_p = fmi2False, enter_c = fmi2False, term = fmi2False;
        ok(lp.plant.completed_integrator_step(lp.plant.c, fmi2True, &enter_p, &term), "plant fmi2CompletedIntegratorStep");
        ok(lp.controller.completed_integrator_step(lp.controller.c, fmi2True, &enter_c, &term),
           "controller fmi2CompletedIntegratorStep");
        int time_event = t >= next_event * (1 - 1e-12);
        if ((enter_p || enter_c || time_event) && t < duration) {
            lp.events++;
            if (event_update(&lp, 1, &next_event)) states(&lp, yv);
            add_counters(cvode, &total);
            if (CVodeReInit(cvode, t, y)) die("CVodeReInit");
        }
        /* A sample at the step's end is taken after its events (the right limit at a fault jump). */
        if (k <= samples && fabs((k == samples ? duration : k * interval) - t) <= 1e-12 * t) sample(&lp, csv, t, yv), k++;
    }
    wall = now() - wall;
    fclose(csv);

    add_counters(cvode, &total);
    printf("{\"jacobian\": \"%s\", \"rtol\": %g, \"atol\": %g, \"rhs_evaluations\": %ld, \"rhs_for_jacobian\": %ld, "
           "\"rhs_for_samples\": %ld, \"jacobian_evaluations\": %ld, \"directional_derivative_calls\": %ld, "
           "\"steps\": %ld, \"newton_iterations\": %ld, \"error_test_failures\": %ld, \"linear_solver_setups\": %ld, "
           "\"discards\": %ld, \"events\": %ld, \"wall_s\": %.6f}\n",
           jac, rtol, atol, lp.rhs - total.rhs_for_jacobian, total.rhs_for_jacobian, lp.output_rhs, total.jacobians,
           lp.dd_calls, total.steps, total.newton, total.error_fails, total.setups, lp.discards, lp.events, wall);

    ok(lp.plant.terminate(lp.plant.c), "plant fmi2Terminate");
    ok(lp.controller.terminate(lp.controller.c), "controller fmi2Terminate");
    lp.plant.free_instance(lp.plant.c);
    lp.controller.free_instance(lp.controller.c);
    CVodeFree(&cvode);
    SUNLinSolFree(LS);
    SUNMatDestroy(A);
    N_VDestroy(y);
    N_VDestroy(out);
    SUNContext_Free(&ctx);
    return 0;
}
