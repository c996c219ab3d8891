/* A minimal FMI master in C, built by tests/fmu/test_platforms.py with gcc for Linux
 * (dlopen), with mingw for Windows (LoadLibrary, run under wine) and with zig for x86_64 and
 * aarch64 Linux at the FMUs' glibc floor (run under an older glibc and under qemu), so that
 * the same master flies every binary of the FMUs that runs here and the recordings can be
 * compared byte for byte.
 *
 *   master MODE LIBRARY PLANT_TOKEN CONTROLLER_TOKEN VR... OUT
 *
 * MODE: cs2, cs3 (both units as Co-Simulation, Gauss-Seidel in the SSP's order: the
 * plant steps first), me2, me3 (both units as Model Exchange under the classic RK4 of
 * fmu/tests/common/master.rs, time and step events handled in event mode), misuse2,
 * misuse3 (a fixed sequence of wrong calls; the statuses are recorded).
 * VR: twelve value references: the plant's V gamma chi (outputs) and T n mu (inputs),
 * the controller's V gamma chi (inputs) and T n mu (outputs).
 * OUT: the recording, raw little-endian doubles: per grid point t, V, gamma, chi, T, n,
 * mu (cs, me); one double per status (misuse).
 * The run is the paper's: 60 s at 1 ms. Exit status 0, or 1 with a message on stderr. */
#include <stdarg.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifdef _WIN32
#include <windows.h>
#define OPEN(path) ((void *)LoadLibraryA(path))
#define SYMBOL(lib, name) ((void *)GetProcAddress((HMODULE)(lib), name))
#define OPEN_ERROR() "LoadLibrary failed"
#else
#include <dlfcn.h>
#define OPEN(path) dlopen(path, RTLD_NOW | RTLD_LOCAL)
#define SYMBOL(lib, name) dlsym(lib, name)
#define OPEN_ERROR() dlerror()
#endif

#define DURATION 60.0
#define STEP 0.001
#define NP 3  /* plant states */
#define NC 14 /* controller states */
#define N (NP + NC)

typedef void *Instance;
typedef uint32_t Vr;

static void *library;
static FILE *out;

static void fail(const char *what, int status) {
  fprintf(stderr, "master: %s returned %d\n", what, status);
  exit(1);
}

static void *symbol(const char *name) {
  void *f = SYMBOL(library, name);
  if (!f) {
    fprintf(stderr, "master: %s not exported\n", name);
    exit(1);
  }
  return f;
}

#define CALL(type, name, ...) (((type)symbol(name))(__VA_ARGS__))
#define CHECK(type, name, ...)                       \
  do {                                               \
    int status_ = CALL(type, name, __VA_ARGS__);     \
    if (status_ != 0) fail(name, status_);           \
  } while (0)

static void record(double value) { fwrite(&value, sizeof value, 1, out); }

/* ---- FMI 2.0 ---- */
typedef struct {
  void (*logger)(void *, const char *, int, const char *, const char *, ...);
  void *(*allocate)(size_t, size_t);
  void (*free)(void *);
  void (*step_finished)(void *, int);
  void *environment;
} Callbacks2;

typedef struct {
  int new_discrete_states_needed, terminate, nominals_changed, values_changed, next_event_defined;
  double next_event_time;
} EventInfo2;

static void logger2(void *env, const char *name, int status, const char *category, const char *message, ...) {
  (void)env;
  va_list args;
  va_start(args, message);
  fprintf(stderr, "[%s %d %s] ", name, status, category);
  vfprintf(stderr, message, args);
  fputc('\n', stderr);
  va_end(args);
}

static const Callbacks2 callbacks2 = {logger2, calloc, free, NULL, NULL};

typedef Instance (*Instantiate2)(const char *, int, const char *, const char *, const Callbacks2 *, int, int);
typedef int (*Setup2)(Instance, int, double, double, int, double);
typedef int (*Call2)(Instance);
typedef int (*Real2)(Instance, const Vr *, size_t, double *);
typedef int (*SetReal2)(Instance, const Vr *, size_t, const double *);
typedef int (*Step2)(Instance, double, double, int);
typedef int (*Time2)(Instance, double);
typedef int (*States2)(Instance, double *, size_t);
typedef int (*SetStates2)(Instance, const double *, size_t);
typedef int (*Events2)(Instance, EventInfo2 *);
typedef int (*Completed2)(Instance, int, int *, int *);
typedef void (*Free2)(Instance);

static Instance instantiate2(const char *name, int kind, const char *token) {
  Instance c = CALL(Instantiate2, "fmi2Instantiate", name, kind, token, "", &callbacks2, 0, 0);
  if (!c) fail("fmi2Instantiate", -1);
  return c;
}

static void initialize2(Instance c) {
  CHECK(Setup2, "fmi2SetupExperiment", c, 0, 0.0, 0.0, 0, 0.0);
  CHECK(Call2, "fmi2EnterInitializationMode", c);
  CHECK(Call2, "fmi2ExitInitializationMode", c);
}

/* ---- FMI 3.0 ---- */
static void logger3(void *env, int status, const char *category, const char *message) {
  (void)env;
  fprintf(stderr, "[%d %s] %s\n", status, category, message);
}

typedef void (*Logger3)(void *, int, const char *, const char *);
typedef Instance (*InstantiateCs3)(const char *, const char *, const char *, bool, bool, bool, bool, const Vr *,
                                   size_t, void *, Logger3, void *);
typedef Instance (*InstantiateMe3)(const char *, const char *, const char *, bool, bool, void *, Logger3);
typedef int (*Init3)(Instance, bool, double, double, bool, double);
typedef int (*Call3)(Instance);
typedef int (*Float3)(Instance, const Vr *, size_t, double *, size_t);
typedef int (*SetFloat3)(Instance, const Vr *, size_t, const double *, size_t);
typedef int (*Step3)(Instance, double, double, bool, bool *, bool *, bool *, double *);
typedef int (*Time3)(Instance, double);
typedef int (*States3)(Instance, double *, size_t);
typedef int (*SetStates3)(Instance, const double *, size_t);
typedef int (*Update3)(Instance, bool *, bool *, bool *, bool *, bool *, double *);
typedef int (*Completed3)(Instance, bool, bool *, bool *);
typedef void (*Free3)(Instance);

static void initialize3(Instance c) {
  CHECK(Init3, "fmi3EnterInitializationMode", c, false, 0.0, 0.0, false, 0.0);
  CHECK(Call3, "fmi3ExitInitializationMode", c);
}

/* ---- what both versions share ---- */
typedef struct {
  int version;
  Instance plant, controller;
  Vr plant_x[3], plant_u[3], ctrl_x[3], ctrl_u[3];
} Loop;

static void get(const Loop *lp, Instance c, const Vr *vr, double *v) {
  if (lp->version == 2)
    CHECK(Real2, "fmi2GetReal", c, vr, 3, v);
  else
    CHECK(Float3, "fmi3GetFloat64", c, vr, 3, v, 3);
}

static void set(const Loop *lp, Instance c, const Vr *vr, const double *v) {
  if (lp->version == 2)
    CHECK(SetReal2, "fmi2SetReal", c, vr, 3, v);
  else
    CHECK(SetFloat3, "fmi3SetFloat64", c, vr, 3, v, 3);
}

/* x from the plant to the controller, u from the controller to the plant. */
static void exchange(const Loop *lp, double *x, double *u) {
  get(lp, lp->plant, lp->plant_x, x);
  set(lp, lp->controller, lp->ctrl_x, x);
  get(lp, lp->controller, lp->ctrl_u, u);
  set(lp, lp->plant, lp->plant_u, u);
}

static void record_point(double t, const double *x, const double *u) {
  record(t);
  for (int i = 0; i < 3; i++) record(x[i]);
  for (int i = 0; i < 3; i++) record(u[i]);
}

static void free_both(const Loop *lp) {
  if (lp->version == 2) {
    CALL(Free2, "fmi2FreeInstance", lp->plant);
    CALL(Free2, "fmi2FreeInstance", lp->controller);
  } else {
    CALL(Free3, "fmi3FreeInstance", lp->plant);
    CALL(Free3, "fmi3FreeInstance", lp->controller);
  }
}

static void step(const Loop *lp, Instance c, double t, double h) {
  if (lp->version == 2) {
    CHECK(Step2, "fmi2DoStep", c, t, h, 1);
  } else {
    bool event = false, terminate = false, early = false;
    double last = 0.0;
    CHECK(Step3, "fmi3DoStep", c, t, h, true, &event, &terminate, &early, &last);
    if (terminate || early) fail("fmi3DoStep (terminate or early return)", -1);
  }
}

static void co_simulation(Loop *lp, const char *plant_token, const char *ctrl_token) {
  if (lp->version == 2) {
    lp->plant = instantiate2("plant", 1, plant_token);
    lp->controller = instantiate2("controller", 1, ctrl_token);
    initialize2(lp->plant);
    initialize2(lp->controller);
  } else {
    lp->plant = CALL(InstantiateCs3, "fmi3InstantiateCoSimulation", "plant", plant_token, "", false, false, false,
                     false, NULL, 0, NULL, logger3, NULL);
    lp->controller = CALL(InstantiateCs3, "fmi3InstantiateCoSimulation", "controller", ctrl_token, "", false, false,
                          false, false, NULL, 0, NULL, logger3, NULL);
    if (!lp->plant || !lp->controller) fail("fmi3InstantiateCoSimulation", -1);
    initialize3(lp->plant);
    initialize3(lp->controller);
  }
  long steps = (long)(DURATION / STEP + 0.5);
  double x[3], u[3];
  for (long k = 0; k <= steps; k++) {
    double t = k * STEP;
    exchange(lp, x, u);
    record_point(t, x, u);
    if (k == steps) break;
    step(lp, lp->plant, t, STEP);
    step(lp, lp->controller, t, STEP);
  }
  free_both(lp);
}

/* ---- Model Exchange ---- */
static void set_time(const Loop *lp, double t) {
  if (lp->version == 2) {
    CHECK(Time2, "fmi2SetTime", lp->plant, t);
    CHECK(Time2, "fmi2SetTime", lp->controller, t);
  } else {
    CHECK(Time3, "fmi3SetTime", lp->plant, t);
    CHECK(Time3, "fmi3SetTime", lp->controller, t);
  }
}

static void set_states(const Loop *lp, const double *y) {
  const char *name = lp->version == 2 ? "fmi2SetContinuousStates" : "fmi3SetContinuousStates";
  CHECK(SetStates2, name, lp->plant, y, NP);
  CHECK(SetStates2, name, lp->controller, y + NP, NC);
}

static void get_states(const Loop *lp, double *y) {
  const char *name = lp->version == 2 ? "fmi2GetContinuousStates" : "fmi3GetContinuousStates";
  CHECK(States2, name, lp->plant, y, NP);
  CHECK(States2, name, lp->controller, y + NP, NC);
}

/* Sets time and states, exchanges x and u, and writes the derivatives. */
static void rhs(const Loop *lp, double t, const double *y, double *dy, double *x, double *u) {
  set_time(lp, t);
  set_states(lp, y);
  exchange(lp, x, u);
  const char *name = lp->version == 2 ? "fmi2GetDerivatives" : "fmi3GetContinuousStateDerivatives";
  CHECK(States2, name, lp->plant, dy, NP);
  CHECK(States2, name, lp->controller, dy + NP, NC);
}

/* Event mode's update, then continuous time: whether the states changed, and the next time event. */
static bool update(const Loop *lp, Instance c, bool *defined, double *next) {
  if (lp->version == 2) {
    EventInfo2 info = {0};
    CHECK(Events2, "fmi2NewDiscreteStates", c, &info);
    if (info.new_discrete_states_needed || info.terminate) fail("fmi2NewDiscreteStates (iterate or terminate)", -1);
    CHECK(Call2, "fmi2EnterContinuousTimeMode", c);
    *defined = info.next_event_defined;
    *next = info.next_event_time;
    return info.values_changed;
  }
  bool needed = false, terminate = false, nominals = false, changed = false;
  CHECK(Update3, "fmi3UpdateDiscreteStates", c, &needed, &terminate, &nominals, &changed, defined, next);
  if (needed || terminate) fail("fmi3UpdateDiscreteStates (iterate or terminate)", -1);
  CHECK(Call3, "fmi3EnterContinuousTimeMode", c);
  return changed;
}

static bool completed_step(const Loop *lp, Instance c) {
  if (lp->version == 2) {
    int enter = 0, terminate = 0;
    CHECK(Completed2, "fmi2CompletedIntegratorStep", c, 1, &enter, &terminate);
    return enter;
  }
  bool enter = false, terminate = false;
  CHECK(Completed3, "fmi3CompletedIntegratorStep", c, true, &enter, &terminate);
  return enter;
}

static void axpy(double *r, const double *y, const double *k, double a) {
  for (int i = 0; i < N; i++) r[i] = y[i] + k[i] * a;
}

static void model_exchange(Loop *lp, const char *plant_token, const char *ctrl_token) {
  if (lp->version == 2) {
    lp->plant = instantiate2("plant", 0, plant_token);
    lp->controller = instantiate2("controller", 0, ctrl_token);
    initialize2(lp->plant);
    initialize2(lp->controller);
  } else {
    lp->plant = CALL(InstantiateMe3, "fmi3InstantiateModelExchange", "plant", plant_token, "", false, false, NULL,
                     logger3);
    lp->controller = CALL(InstantiateMe3, "fmi3InstantiateModelExchange", "controller", ctrl_token, "", false, false,
                          NULL, logger3);
    if (!lp->plant || !lp->controller) fail("fmi3InstantiateModelExchange", -1);
    initialize3(lp->plant);
    initialize3(lp->controller);
  }
  Instance units[2] = {lp->plant, lp->controller};
  bool defined[2];
  double next[2];
  for (int i = 0; i < 2; i++) update(lp, units[i], &defined[i], &next[i]);
  double y[N], k1[N], k2[N], k3[N], k4[N], tmp[N], x[3], u[3];
  get_states(lp, y);
  long steps = (long)(DURATION / STEP + 0.5);
  for (long k = 0; k <= steps; k++) {
    double t = k == steps ? DURATION : k * STEP;
    rhs(lp, t, y, k1, x, u);
    record_point(t, x, u);
    if (k == steps) break;
    double t_next = k + 1 == steps ? DURATION : (k + 1) * STEP;
    double h = t_next - t;
    /* The classic RK4 step, in the arithmetic order of ftc::rk4. */
    axpy(tmp, y, k1, 0.5 * h);
    rhs(lp, t + 0.5 * h, tmp, k2, x, u);
    axpy(tmp, y, k2, 0.5 * h);
    rhs(lp, t + 0.5 * h, tmp, k3, x, u);
    axpy(tmp, y, k3, h);
    rhs(lp, t + h, tmp, k4, x, u);
    for (int i = 0; i < N; i++) tmp[i] = k1[i] + (k2[i] + k3[i]) * 2.0 + k4[i];
    axpy(y, y, tmp, h / 6.0);
    set_time(lp, t_next);
    set_states(lp, y);
    bool changed = false;
    for (int i = 0; i < 2; i++) {
      bool step_event = completed_step(lp, units[i]);
      bool due = defined[i] && next[i] <= t_next + 1e-9 * h;
      if (step_event || due) {
        if (lp->version == 2)
          CHECK(Call2, "fmi2EnterEventMode", units[i]);
        else
          CHECK(Call3, "fmi3EnterEventMode", units[i]);
        changed |= update(lp, units[i], &defined[i], &next[i]);
      }
    }
    if (changed) get_states(lp, y);
  }
  free_both(lp);
}

/* ---- misuse: each wrong call's status, recorded ---- */
static void misuse2(const Loop *lp, const char *plant_token, const char *ctrl_token) {
  Instance bad = CALL(Instantiate2, "fmi2Instantiate", "bad", 1, "{not-a-token}", "", &callbacks2, 0, 0);
  record(bad == NULL ? -1.0 : 0.0);
  Instance c = instantiate2("controller", 1, ctrl_token);
  double v[3] = {0};
  Vr outside[3] = {100000, 0, 1};
  record(CALL(Step2, "fmi2DoStep", c, 0.0, STEP, 1));             /* before initialization */
  record(CALL(Real2, "fmi2GetReal", c, outside, 3, v));           /* unknown value reference */
  initialize2(c);
  record(CALL(SetReal2, "fmi2SetReal", c, lp->ctrl_u, 3, v));     /* outputs are not settable */
  record(CALL(Step2, "fmi2DoStep", c, 0.0, -STEP, 1));            /* negative step */
  record(CALL(Step2, "fmi2DoStep", c, 1.0, STEP, 1));             /* not the current time */
  record(CALL(Call2, "fmi2EnterInitializationMode", c));          /* twice */
  double nan_input[3] = {0.0 / 0.0, 0.0, 0.0};
  record(CALL(SetReal2, "fmi2SetReal", c, lp->ctrl_x, 3, nan_input)); /* not a number */
  record(CALL(Step2, "fmi2DoStep", c, 0.0, STEP, 1));
  record(CALL(Call2, "fmi2Terminate", c));
  record(CALL(Step2, "fmi2DoStep", c, 0.0, STEP, 1));             /* after terminate */
  CALL(Free2, "fmi2FreeInstance", c);
  Instance me = instantiate2("plant", 0, plant_token);
  record(CALL(Step2, "fmi2DoStep", me, 0.0, STEP, 1));            /* Co-Simulation call on Model Exchange */
  CALL(Free2, "fmi2FreeInstance", me);
}

static void misuse3(const Loop *lp, const char *plant_token, const char *ctrl_token) {
  Instance bad = CALL(InstantiateCs3, "fmi3InstantiateCoSimulation", "bad", "{not-a-token}", "", false, false, false,
                      false, NULL, 0, NULL, logger3, NULL);
  record(bad == NULL ? -1.0 : 0.0);
  Instance c = CALL(InstantiateCs3, "fmi3InstantiateCoSimulation", "controller", ctrl_token, "", false, false, false,
                    false, NULL, 0, NULL, logger3, NULL);
  if (!c) fail("fmi3InstantiateCoSimulation", -1);
  double v[3] = {0}, last = 0.0;
  bool event, terminate, early;
  Vr outside[3] = {100000, 0, 1};
  record(CALL(Step3, "fmi3DoStep", c, 0.0, STEP, true, &event, &terminate, &early, &last));
  record(CALL(Float3, "fmi3GetFloat64", c, outside, 3, v, 3));
  record(CALL(Float3, "fmi3GetFloat64", c, lp->ctrl_u, 3, v, 2)); /* too few values */
  initialize3(c);
  record(CALL(SetFloat3, "fmi3SetFloat64", c, lp->ctrl_u, 3, v, 3));
  record(CALL(Step3, "fmi3DoStep", c, 0.0, -STEP, true, &event, &terminate, &early, &last));
  record(CALL(Step3, "fmi3DoStep", c, 1.0, STEP, true, &event, &terminate, &early, &last));
  double nan_input[3] = {0.0 / 0.0, 0.0, 0.0};
  record(CALL(SetFloat3, "fmi3SetFloat64", c, lp->ctrl_x, 3, nan_input, 3));
  record(CALL(Step3, "fmi3DoStep", c, 0.0, STEP, true, &event, &terminate, &early, &last));
  record(CALL(Call3, "fmi3Terminate", c));
  record(CALL(Step3, "fmi3DoStep", c, 0.0, STEP, true, &event, &terminate, &early, &last));
  CALL(Free3, "fmi3FreeInstance", c);
  Instance me = CALL(InstantiateMe3, "fmi3InstantiateModelExchange", "plant", plant_token, "", false, false, NULL,
                     logger3);
  if (!me) fail("fmi3InstantiateModelExchange", -1);
  record(CALL(Step3, "fmi3DoStep", me, 0.0, STEP, true, &event, &terminate, &early, &last));
  CALL(Free3, "fmi3FreeInstance", me);
}

int main(int argc, char **argv) {
  if (argc != 18) {
    fprintf(stderr, "usage: master MODE LIBRARY PLANT_TOKEN CONTROLLER_TOKEN VR*12 OUT\n");
    return 2;
  }
  const char *mode = argv[1];
  library = OPEN(argv[2]);
  if (!library) {
    fprintf(stderr, "master: cannot load %s: %s\n", argv[2], OPEN_ERROR());
    return 1;
  }
  Loop lp = {.version = mode[strlen(mode) - 1] - '0'};
  Vr *vrs[4] = {lp.plant_x, lp.plant_u, lp.ctrl_x, lp.ctrl_u};
  for (int i = 0; i < 12; i++) vrs[i / 3][i % 3] = (Vr)strtoul(argv[5 + i], NULL, 10);
  out = fopen(argv[17], "wb");
  if (!out) {
    fprintf(stderr, "master: cannot write %s\n", argv[17]);
    return 1;
  }
  if (!strcmp(mode, "cs2") || !strcmp(mode, "cs3"))
    co_simulation(&lp, argv[3], argv[4]);
  else if (!strcmp(mode, "me2") || !strcmp(mode, "me3"))
    model_exchange(&lp, argv[3], argv[4]);
  else if (!strcmp(mode, "misuse2"))
    misuse2(&lp, argv[3], argv[4]);
  else if (!strcmp(mode, "misuse3"))
    misuse3(&lp, argv[3], argv[4]);
  else {
    fprintf(stderr, "master: unknown mode %s\n", mode);
    return 2;
  }
  return fclose(out) == 0 ? 0 : 1;
}
