/* FMI 2.0 Co-Simulation plumbing for the drill-string model: the state machine,
 * argument checks, logging, variable access, internal sub-stepping, FMU states.
 * The physics is in drillstring/model.c; the variable table in the generated
 * model_variables.h.
 *
 * Time. The internal grid time is start + m dt (m integer, dt from the grid); the
 * FMU's time is the communication point the master gives, so neither drifts.
 * doStep(t, h) commits every whole internal step up to t + h and reports outputs at
 * t + h by linear interpolation between the last committed state and a provisional
 * next step computed with the same held inputs; that provisional step is scratch,
 * recomputed on demand and never committed.
 *
 * Errors. A call out of order returns fmi2Error, logs which call and state, and
 * changes nothing. A bad value (NaN, a parameter out of range, a fixed parameter
 * set after initialization) returns fmi2Error with a message naming the variable and
 * puts the instance in the error state, from which fmi2Reset, fmi2SetFMUstate or
 * fmi2FreeInstance continue (FMI 2.0 section 2.1.3).
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "model.h"

typedef enum { ST_INSTANTIATED = 1, ST_INIT_MODE = 2, ST_STEP_COMPLETE = 4, ST_TERMINATED = 8, ST_ERROR = 16 } State;
#define ANY_STATE (ST_INSTANTIATED | ST_INIT_MODE | ST_STEP_COMPLETE | ST_TERMINATED | ST_ERROR)
#define READABLE (ST_INIT_MODE | ST_STEP_COMPLETE | ST_TERMINATED | ST_ERROR)

/* Everything that defines where a simulation is: copied whole by fmi2GetFMUstate. */
typedef struct {
    State state;
    double reals[DS_N_REAL];
    int integers[DS_N_INTEGER];
    int booleans[DS_N_BOOLEAN];
    double start_time, stop_time, time;
    int stop_time_defined;
    long long steps;  /* internal steps committed since start_time */
    DsInputs held;    /* inputs of the last doStep */
    int initialized;  /* grid built and P, M valid */
} Snapshot;

typedef struct {
    fmi2CallbackFunctions callbacks;
    char *name;
    int logging_on;
    Snapshot s;
    DsGrid grid;
    double *P, *M, *P_next, *M_next; /* committed state and scratch */
    int outputs_valid, energies_valid;
    DsOutputs outputs;
    double kinetic_energy, strain_energy;
} Instance;

typedef struct {
    Snapshot s;
    double *P, *M; /* n_nodes each, or NULL when not initialized */
    int n_nodes;
} StateCopy;

static const char *state_name(State s) {
    switch (s) {
    case ST_INSTANTIATED: return "instantiated";
    case ST_INIT_MODE: return "initialization mode";
    case ST_STEP_COMPLETE: return "step complete";
    case ST_TERMINATED: return "terminated";
    default: return "error";
    }
}

static void log_message(const Instance *c, fmi2Status status, const char *category, const char *fmt, ...) {
    char text[1024], escaped[2048];
    size_t i, k = 0;
    va_list args;
    if (!c->callbacks.logger) return;
    if (status == fmi2OK && !c->logging_on) return;
    va_start(args, fmt);
    vsnprintf(text, sizeof text, fmt, args);
    va_end(args);
    for (i = 0; text[i] && k + 2 < sizeof escaped; i++) { /* the logger takes a format string */
        if (text[i] == '%') escaped[k++] = '%';
        escaped[k++] = text[i];
    }
    escaped[k] = 0;
    c->callbacks.logger(c->callbacks.componentEnvironment, c->name, status, category, escaped);
}

static fmi2Status error_out(Instance *c, const char *fmt, const char *detail) {
    log_message(c, fmi2Error, "logStatusError", fmt, detail);
    c->s.state = ST_ERROR;
    return fmi2Error;
}

static int allowed(Instance *c, const char *function, int states) {
    if (!c) return 0;
    if (c->s.state & states) return 1;
    log_message(c, fmi2Error, "logStatusError", "%s must not be called in state '%s'", function,
                state_name(c->s.state));
    return 0;
}

static int bad_pointer(Instance *c, const char *function, const char *argument, const void *p, size_t n) {
    if (n == 0 || p) return 0;
    log_message(c, fmi2Error, "logStatusError", "%s: argument %s is NULL", function, argument);
    return 1;
}

static void set_start_values(Snapshot *s) {
    int i;
    for (i = 0; i < DS_N_REAL; i++) s->reals[i] = DS_REAL_INFO[i].start;
    for (i = 0; i < DS_N_INTEGER; i++) s->integers[i] = (int)DS_INTEGER_INFO[i].start;
    for (i = 0; i < DS_N_BOOLEAN; i++) s->booleans[i] = (int)DS_BOOLEAN_INFO[i].start;
    s->start_time = s->time = 0;
    s->stop_time = 0;
    s->stop_time_defined = 0;
    s->steps = 0;
    s->initialized = 0;
}

static DsInputs current_inputs(const Snapshot *s) {
    DsInputs in;
    in.top_force = s->reals[DS_R_TOP_FORCE];
    in.bit_omega = s->reals[DS_R_BIT_OMEGA];
    in.intrinsic_energy = s->reals[DS_R_ROCK_INTRINSIC_ENERGY];
    return in;
}

static void invalidate_outputs(Instance *c) { c->outputs_valid = c->energies_valid = 0; }

static void free_model(Instance *c) {
    ds_grid_free(&c->grid);
    free(c->P);
    free(c->M);
    free(c->P_next);
    free(c->M_next);
    c->P = c->M = c->P_next = c->M_next = NULL;
    c->s.initialized = 0;
    invalidate_outputs(c);
}

/* Build the grid from the current parameters. 0 on success; else logs and returns 1. */
static int build_model(Instance *c) {
    char msg[512];
    size_t n;
    free_model(c);
    if (ds_grid_build(&c->grid, c->s.reals, c->s.integers, msg, sizeof msg)) {
        ds_grid_free(&c->grid);
        log_message(c, fmi2Error, "logStatusError", "invalid parameter: %s", msg);
        return 1;
    }
    n = (size_t)c->grid.n_nodes;
    c->P = (double *)calloc(n, sizeof(double));
    c->M = (double *)calloc(n, sizeof(double));
    c->P_next = (double *)calloc(n, sizeof(double));
    c->M_next = (double *)calloc(n, sizeof(double));
    if (!c->P || !c->M || !c->P_next || !c->M_next) {
        free_model(c);
        log_message(c, fmi2Error, "logStatusError", "out of memory for %d grid nodes", (int)n);
        return 1;
    }
    c->s.initialized = 1;
    return 0;
}

static int initialize_model(Instance *c) {
    char msg[512];
    int i;
    DsInputs in = current_inputs(&c->s);
    if (build_model(c)) return 1;
    if (ds_inputs_check(&in, msg, sizeof msg)) {
        free_model(c);
        log_message(c, fmi2Error, "logStatusError", "invalid input at initialization: %s", msg);
        return 1;
    }
    ds_initial_state(&c->grid, &in, c->s.booleans[DS_B_START_AT_REST], c->P, c->M);
    c->s.held = in;
    c->s.steps = 0;
    c->s.reals[DS_R_TRAVEL_TIME] = c->grid.travel_time;
    c->s.reals[DS_R_TIME_STEP] = c->grid.dt;
    for (i = 0; i < DS_MAX_SECTIONS; i++) {
        int used = i < c->grid.n_sections;
        c->s.reals[DS_R_SECTION_CFL + i] = used ? c->grid.cfl[i] : 0;
        c->s.integers[DS_I_SECTION_CELLS + i] = used ? c->grid.first[i + 1] - c->grid.first[i] - 1 : 0;
    }
    for (i = 0; i < c->grid.n_sections; i++) {
        if (c->grid.cfl[i] < 0.9)
            log_message(c, fmi2Warning, "logStatusWarning",
                        "section[%d] runs at CFL = %.3f: its waves are diffused; raise cells for a finer grid", i + 1,
                        c->grid.cfl[i]);
        log_message(c, fmi2OK, "logEvents", "section[%d]: %d cells, dx = %g m, CFL = %.6f", i + 1,
                    c->grid.first[i + 1] - c->grid.first[i] - 1, c->grid.dx[i], c->grid.cfl[i]);
    }
    log_message(c, fmi2OK, "logEvents", "grid: %d nodes, dt = %.9g s, travel time %.9g s", c->grid.n_nodes,
                c->grid.dt, c->grid.travel_time);
    invalidate_outputs(c);
    return 0;
}

static double grid_time(const Instance *c, long long steps) { return c->s.start_time + (double)steps * c->grid.dt; }

/* Fraction of the internal step from the last committed grid time to the FMU's time. */
static double step_fraction(const Instance *c) { return (c->s.time - grid_time(c, c->s.steps)) / c->grid.dt; }

/* Outputs at the FMU's time: linear between the committed state and the provisional next
 * step, of which only the two ends are computed (O(1)). */
static void update_outputs(Instance *c) {
    DsInputs in = current_inputs(&c->s);
    DsEnds ends;
    double theta = step_fraction(c);
    if (c->outputs_valid) return;
    ds_ends(&c->grid, c->P, c->M, &ends);
    if (theta > 1e-9) {
        DsEnds next;
        ds_step_ends(&c->grid, &c->s.held, c->P, c->M, &next);
        ends.P_top += theta * (next.P_top - ends.P_top);
        ends.M_top += theta * (next.M_top - ends.M_top);
        ends.P_bit += theta * (next.P_bit - ends.P_bit);
        ends.M_bit += theta * (next.M_bit - ends.M_bit);
    }
    ds_outputs(&c->grid, &in, &ends, &c->outputs);
    c->outputs_valid = 1;
}

/* String energies at the FMU's time, from a full provisional step (O(n), on demand). */
static void update_energies(Instance *c) {
    double theta = step_fraction(c);
    if (c->energies_valid) return;
    ds_energies(&c->grid, c->P, c->M, &c->kinetic_energy, &c->strain_energy);
    if (theta > 1e-9) {
        double kinetic, strain;
        ds_step(&c->grid, &c->s.held, c->P, c->M, c->P_next, c->M_next);
        ds_energies(&c->grid, c->P_next, c->M_next, &kinetic, &strain);
        c->kinetic_energy += theta * (kinetic - c->kinetic_energy);
        c->strain_energy += theta * (strain - c->strain_energy);
    }
    c->energies_valid = 1;
}

static double output_value(Instance *c, int index) {
    if (index == DS_R_STRING_KINETIC_ENERGY || index == DS_R_STRING_STRAIN_ENERGY) {
        update_energies(c);
        return index == DS_R_STRING_KINETIC_ENERGY ? c->kinetic_energy : c->strain_energy;
    }
    update_outputs(c);
    switch (index) {
    case DS_R_TOP_VELOCITY: return c->outputs.top_velocity;
    case DS_R_TOP_FORCE_APPLIED: return c->outputs.top_force_applied;
    case DS_R_BIT_FORCE: return c->outputs.bit_force;
    case DS_R_BIT_VELOCITY: return c->outputs.bit_velocity;
    case DS_R_WEIGHT_ON_BIT: return c->outputs.weight_on_bit;
    case DS_R_DEPTH_OF_CUT: return c->outputs.depth_of_cut;
    default: return 0; /* unreachable: every output is listed above */
    }
}

/* ---- Common functions. */

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn) {
    Instance *c;
    (void)fmuResourceLocation;
    (void)visible;
    if (!functions || !functions->logger) return NULL;
    if (!instanceName || !instanceName[0]) {
        functions->logger(functions->componentEnvironment, "?", fmi2Error, "logStatusError",
                          "fmi2Instantiate: missing instance name");
        return NULL;
    }
    if (fmuType != fmi2CoSimulation) {
        functions->logger(functions->componentEnvironment, instanceName, fmi2Error, "logStatusError",
                          "fmi2Instantiate: DrillString supports Co-Simulation only");
        return NULL;
    }
    if (!fmuGUID || strcmp(fmuGUID, DS_GUID) != 0) {
        functions->logger(functions->componentEnvironment, instanceName, fmi2Error, "logStatusError",
                          "fmi2Instantiate: GUID does not match this binary (expected " DS_GUID ")");
        return NULL;
    }
    c = (Instance *)calloc(1, sizeof(Instance));
    if (!c) return NULL;
    c->name = (char *)malloc(strlen(instanceName) + 1);
    if (!c->name) {
        free(c);
        return NULL;
    }
    strcpy(c->name, instanceName);
    c->callbacks = *functions;
    c->logging_on = loggingOn ? 1 : 0;
    set_start_values(&c->s);
    c->s.state = ST_INSTANTIATED;
    return c;
}

void fmi2FreeInstance(fmi2Component component) {
    Instance *c = (Instance *)component;
    if (!c) return;
    free_model(c);
    free(c->name);
    free(c);
}

fmi2Status fmi2SetDebugLogging(fmi2Component component, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[]) {
    Instance *c = (Instance *)component;
    (void)categories;
    if (!allowed(c, "fmi2SetDebugLogging", ANY_STATE)) return fmi2Error;
    if (bad_pointer(c, "fmi2SetDebugLogging", "categories", categories, nCategories)) return fmi2Error;
    c->logging_on = loggingOn ? 1 : 0;
    return fmi2OK;
}

fmi2Status fmi2SetupExperiment(fmi2Component component, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
    Instance *c = (Instance *)component;
    (void)toleranceDefined;
    (void)tolerance;
    if (!allowed(c, "fmi2SetupExperiment", ST_INSTANTIATED)) return fmi2Error;
    if (!isfinite(startTime) || (stopTimeDefined && !(isfinite(stopTime) && stopTime >= startTime))) {
        log_message(c, fmi2Error, "logStatusError",
                    "fmi2SetupExperiment: startTime = %g, stopTime = %g (allowed: finite, stopTime >= startTime)",
                    startTime, stopTime);
        c->s.state = ST_ERROR;
        return fmi2Error;
    }
    c->s.start_time = c->s.time = startTime;
    c->s.stop_time_defined = stopTimeDefined ? 1 : 0;
    c->s.stop_time = stopTime;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component component) {
    Instance *c = (Instance *)component;
    if (!allowed(c, "fmi2EnterInitializationMode", ST_INSTANTIATED)) return fmi2Error;
    c->s.state = ST_INIT_MODE;
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component component) {
    Instance *c = (Instance *)component;
    if (!allowed(c, "fmi2ExitInitializationMode", ST_INIT_MODE)) return fmi2Error;
    if (initialize_model(c)) {
        c->s.state = ST_ERROR;
        return fmi2Error;
    }
    c->s.state = ST_STEP_COMPLETE;
    return fmi2OK;
}

fmi2Status fmi2Terminate(fmi2Component component) {
    Instance *c = (Instance *)component;
    if (!allowed(c, "fmi2Terminate", ST_STEP_COMPLETE)) return fmi2Error;
    c->s.state = ST_TERMINATED;
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component component) {
    Instance *c = (Instance *)component;
    if (!allowed(c, "fmi2Reset", ANY_STATE)) return fmi2Error;
    free_model(c);
    set_start_values(&c->s);
    c->s.state = ST_INSTANTIATED;
    return fmi2OK;
}

/* ---- Variable access. */

static int check_vr(Instance *c, const char *function, fmi2ValueReference vr, int base, int count) {
    if (vr >= (fmi2ValueReference)base && vr < (fmi2ValueReference)(base + count)) return 1;
    log_message(c, fmi2Error, "logStatusError", "%s: unknown value reference %u", function, (unsigned)vr);
    return 0;
}

/* May a variable with this causality be set now? Logs why not. */
static int settable(Instance *c, const char *function, const DsVariableInfo *info) {
    if (info->causality == DS_INPUT) return 1;
    if (info->causality == DS_PARAMETER) {
        if (c->s.state & (ST_INSTANTIATED | ST_INIT_MODE)) return 1;
        log_message(c, fmi2Error, "logStatusError",
                    "%s: %s is a fixed parameter and cannot be changed after initialization", function, info->name);
        return 0;
    }
    log_message(c, fmi2Error, "logStatusError", "%s: %s is an %s and cannot be set", function, info->name,
                info->causality == DS_OUTPUT ? "output" : "calculated parameter");
    return 0;
}

/* Outputs and calculated parameters need the model; in initialization mode it is set up
 * from the values set so far. 1 if available, else logs why and returns 0. */
static int computed_available(Instance *c, const char *function, const DsVariableInfo *info) {
    if (info->causality != DS_OUTPUT && info->causality != DS_CALCULATED_PARAMETER) return 1;
    if (c->s.initialized) return 1;
    if (c->s.state == ST_INIT_MODE && !initialize_model(c)) return 1;
    log_message(c, fmi2Error, "logStatusError", "%s: %s is not available: the model is not initialized", function,
                info->name);
    return 0;
}

fmi2Status fmi2GetReal(fmi2Component component, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
    Instance *c = (Instance *)component;
    size_t i;
    if (!allowed(c, "fmi2GetReal", READABLE)) return fmi2Error;
    if (bad_pointer(c, "fmi2GetReal", "vr", vr, nvr) || bad_pointer(c, "fmi2GetReal", "value", value, nvr))
        return fmi2Error;
    for (i = 0; i < nvr; i++) {
        int index;
        if (!check_vr(c, "fmi2GetReal", vr[i], DS_REAL_BASE, DS_N_REAL)) return fmi2Error;
        index = (int)vr[i] - DS_REAL_BASE;
        if (!computed_available(c, "fmi2GetReal", &DS_REAL_INFO[index])) return fmi2Error;
        value[i] = DS_REAL_INFO[index].causality == DS_OUTPUT ? output_value(c, index) : c->s.reals[index];
    }
    return fmi2OK;
}

fmi2Status fmi2GetInteger(fmi2Component component, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[]) {
    Instance *c = (Instance *)component;
    size_t i;
    if (!allowed(c, "fmi2GetInteger", READABLE)) return fmi2Error;
    if (bad_pointer(c, "fmi2GetInteger", "vr", vr, nvr) || bad_pointer(c, "fmi2GetInteger", "value", value, nvr))
        return fmi2Error;
    for (i = 0; i < nvr; i++) {
        if (!check_vr(c, "fmi2GetInteger", vr[i], DS_INTEGER_BASE, DS_N_INTEGER)) return fmi2Error;
        if (!computed_available(c, "fmi2GetInteger", &DS_INTEGER_INFO[vr[i] - DS_INTEGER_BASE])) return fmi2Error;
        value[i] = c->s.integers[vr[i] - DS_INTEGER_BASE];
    }
    return fmi2OK;
}

fmi2Status fmi2GetBoolean(fmi2Component component, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[]) {
    Instance *c = (Instance *)component;
    size_t i;
    if (!allowed(c, "fmi2GetBoolean", READABLE)) return fmi2Error;
    if (bad_pointer(c, "fmi2GetBoolean", "vr", vr, nvr) || bad_pointer(c, "fmi2GetBoolean", "value", value, nvr))
        return fmi2Error;
    for (i = 0; i < nvr; i++) {
        if (!check_vr(c, "fmi2GetBoolean", vr[i], DS_BOOLEAN_BASE, DS_N_BOOLEAN)) return fmi2Error;
        value[i] = c->s.booleans[vr[i] - DS_BOOLEAN_BASE] ? fmi2True : fmi2False;
    }
    return fmi2OK;
}

fmi2Status fmi2GetString(fmi2Component component, const fmi2ValueReference vr[], size_t nvr, fmi2String value[]) {
    Instance *c = (Instance *)component;
    (void)value;
    if (!allowed(c, "fmi2GetString", READABLE)) return fmi2Error;
    if (nvr == 0) return fmi2OK;
    log_message(c, fmi2Error, "logStatusError", "fmi2GetString: unknown value reference %u (the model has no strings)",
                vr ? (unsigned)vr[0] : 0u);
    return fmi2Error;
}

#define SETTABLE_STATES (ST_INSTANTIATED | ST_INIT_MODE | ST_STEP_COMPLETE)

fmi2Status fmi2SetReal(fmi2Component component, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) {
    Instance *c = (Instance *)component;
    size_t i;
    if (!allowed(c, "fmi2SetReal", SETTABLE_STATES)) return fmi2Error;
    if (bad_pointer(c, "fmi2SetReal", "vr", vr, nvr) || bad_pointer(c, "fmi2SetReal", "value", value, nvr))
        return fmi2Error;
    for (i = 0; i < nvr; i++) { /* check all before changing any */
        const DsVariableInfo *info;
        if (!check_vr(c, "fmi2SetReal", vr[i], DS_REAL_BASE, DS_N_REAL)) return fmi2Error;
        info = &DS_REAL_INFO[vr[i] - DS_REAL_BASE];
        if (!settable(c, "fmi2SetReal", info)) return fmi2Error;
        if (!isfinite(value[i])) {
            char detail[200];
            snprintf(detail, sizeof detail, "%s = %g (allowed: a finite number)", info->name, value[i]);
            return error_out(c, "fmi2SetReal: %s", detail);
        }
    }
    for (i = 0; i < nvr; i++) c->s.reals[vr[i] - DS_REAL_BASE] = value[i];
    if (c->s.state == ST_INIT_MODE) free_model(c); /* the initial state follows the new values */
    invalidate_outputs(c);
    return fmi2OK;
}

fmi2Status fmi2SetInteger(fmi2Component component, const fmi2ValueReference vr[], size_t nvr,
                          const fmi2Integer value[]) {
    Instance *c = (Instance *)component;
    size_t i;
    if (!allowed(c, "fmi2SetInteger", SETTABLE_STATES)) return fmi2Error;
    if (bad_pointer(c, "fmi2SetInteger", "vr", vr, nvr) || bad_pointer(c, "fmi2SetInteger", "value", value, nvr))
        return fmi2Error;
    for (i = 0; i < nvr; i++) {
        if (!check_vr(c, "fmi2SetInteger", vr[i], DS_INTEGER_BASE, DS_N_INTEGER)) return fmi2Error;
        if (!settable(c, "fmi2SetInteger", &DS_INTEGER_INFO[vr[i] - DS_INTEGER_BASE])) return fmi2Error;
    }
    for (i = 0; i < nvr; i++) c->s.integers[vr[i] - DS_INTEGER_BASE] = value[i];
    if (c->s.state == ST_INIT_MODE) free_model(c);
    return fmi2OK;
}

fmi2Status fmi2SetBoolean(fmi2Component component, const fmi2ValueReference vr[], size_t nvr,
                          const fmi2Boolean value[]) {
    Instance *c = (Instance *)component;
    size_t i;
    if (!allowed(c, "fmi2SetBoolean", SETTABLE_STATES)) return fmi2Error;
    if (bad_pointer(c, "fmi2SetBoolean", "vr", vr, nvr) || bad_pointer(c, "fmi2SetBoolean", "value", value, nvr))
        return fmi2Error;
    for (i = 0; i < nvr; i++) {
        if (!check_vr(c, "fmi2SetBoolean", vr[i], DS_BOOLEAN_BASE, DS_N_BOOLEAN)) return fmi2Error;
        if (!settable(c, "fmi2SetBoolean", &DS_BOOLEAN_INFO[vr[i] - DS_BOOLEAN_BASE])) return fmi2Error;
    }
    for (i = 0; i < nvr; i++) c->s.booleans[vr[i] - DS_BOOLEAN_BASE] = value[i] ? 1 : 0;
    if (c->s.state == ST_INIT_MODE) free_model(c);
    return fmi2OK;
}

fmi2Status fmi2SetString(fmi2Component component, const fmi2ValueReference vr[], size_t nvr,
                         const fmi2String value[]) {
    Instance *c = (Instance *)component;
    (void)value;
    if (!allowed(c, "fmi2SetString", SETTABLE_STATES)) return fmi2Error;
    if (nvr == 0) return fmi2OK;
    log_message(c, fmi2Error, "logStatusError", "fmi2SetString: unknown value reference %u (the model has no strings)",
                vr ? (unsigned)vr[0] : 0u);
    return fmi2Error;
}

/* ---- Stepping. */

fmi2Status fmi2DoStep(fmi2Component component, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    Instance *c = (Instance *)component;
    double target, tolerance;
    long long steps_target;
    char msg[512];
    DsInputs in;
    (void)noSetFMUStatePriorToCurrentPoint;
    if (!allowed(c, "fmi2DoStep", ST_STEP_COMPLETE)) return fmi2Error;
    tolerance = 1e-9 * (fabs(c->s.time) + c->grid.dt);
    if (!(communicationStepSize > 0) || !isfinite(communicationStepSize)) {
        log_message(c, fmi2Error, "logStatusError",
                    "fmi2DoStep: communicationStepSize = %g s is out of range (allowed: finite, > 0)",
                    communicationStepSize);
        return fmi2Error;
    }
    if (!(fabs(currentCommunicationPoint - c->s.time) <= tolerance)) {
        log_message(c, fmi2Error, "logStatusError",
                    "fmi2DoStep: currentCommunicationPoint = %.17g s, but the FMU is at %.17g s", currentCommunicationPoint,
                    c->s.time);
        return fmi2Error;
    }
    target = currentCommunicationPoint + communicationStepSize;
    if (c->s.stop_time_defined && target > c->s.stop_time + tolerance) {
        log_message(c, fmi2Error, "logStatusError", "fmi2DoStep: step to %.17g s goes past stopTime = %.17g s", target,
                    c->s.stop_time);
        return fmi2Error;
    }
    in = current_inputs(&c->s);
    if (ds_inputs_check(&in, msg, sizeof msg)) return error_out(c, "fmi2DoStep: invalid input: %s", msg);
    /* Commit every internal step whose end is at or before the target (to round-off). */
    steps_target = (long long)floor((target - c->s.start_time) / c->grid.dt + 1e-9);
    while (c->s.steps < steps_target) {
        double *swap;
        ds_step(&c->grid, &in, c->P, c->M, c->P_next, c->M_next);
        swap = c->P, c->P = c->P_next, c->P_next = swap;
        swap = c->M, c->M = c->M_next, c->M_next = swap;
        c->s.steps++;
    }
    c->s.held = in;
    c->s.time = target;
    invalidate_outputs(c);
    return fmi2OK;
}

fmi2Status fmi2CancelStep(fmi2Component component) {
    Instance *c = (Instance *)component;
    if (!c) return fmi2Error;
    log_message(c, fmi2Error, "logStatusError", "fmi2CancelStep: doStep is synchronous; there is nothing to cancel");
    return fmi2Error;
}

fmi2Status fmi2SetRealInputDerivatives(fmi2Component component, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[]) {
    Instance *c = (Instance *)component;
    (void)vr, (void)nvr, (void)order, (void)value;
    if (!c) return fmi2Error;
    log_message(c, fmi2Error, "logStatusError", "fmi2SetRealInputDerivatives: canInterpolateInputs is false");
    return fmi2Error;
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component component, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[]) {
    Instance *c = (Instance *)component;
    (void)vr, (void)nvr, (void)order, (void)value;
    if (!c) return fmi2Error;
    log_message(c, fmi2Error, "logStatusError", "fmi2GetRealOutputDerivatives: maxOutputDerivativeOrder is 0");
    return fmi2Error;
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component component, const fmi2ValueReference vUnknown_ref[],
                                        size_t nUnknown, const fmi2ValueReference vKnown_ref[], size_t nKnown,
                                        const fmi2Real dvKnown[], fmi2Real dvUnknown[]) {
    Instance *c = (Instance *)component;
    (void)vUnknown_ref, (void)nUnknown, (void)vKnown_ref, (void)nKnown, (void)dvKnown, (void)dvUnknown;
    if (!c) return fmi2Error;
    log_message(c, fmi2Error, "logStatusError", "fmi2GetDirectionalDerivative: not provided by this FMU");
    return fmi2Error;
}

fmi2Status fmi2GetStatus(fmi2Component component, const fmi2StatusKind s, fmi2Status *value) {
    Instance *c = (Instance *)component;
    if (!allowed(c, "fmi2GetStatus", ST_STEP_COMPLETE | ST_TERMINATED | ST_ERROR)) return fmi2Error;
    if (s == fmi2DoStepStatus && value) {
        *value = fmi2OK;
        return fmi2OK;
    }
    log_message(c, fmi2Error, "logStatusError", "fmi2GetStatus: status kind %d is not provided", (int)s);
    return fmi2Error;
}

fmi2Status fmi2GetRealStatus(fmi2Component component, const fmi2StatusKind s, fmi2Real *value) {
    Instance *c = (Instance *)component;
    if (!allowed(c, "fmi2GetRealStatus", ST_STEP_COMPLETE | ST_TERMINATED | ST_ERROR)) return fmi2Error;
    if (s == fmi2LastSuccessfulTime && value) {
        *value = c->s.time;
        return fmi2OK;
    }
    log_message(c, fmi2Error, "logStatusError", "fmi2GetRealStatus: status kind %d is not provided", (int)s);
    return fmi2Error;
}

fmi2Status fmi2GetIntegerStatus(fmi2Component component, const fmi2StatusKind s, fmi2Integer *value) {
    Instance *c = (Instance *)component;
    (void)value;
    if (!c) return fmi2Error;
    log_message(c, fmi2Error, "logStatusError", "fmi2GetIntegerStatus: status kind %d is not provided", (int)s);
    return fmi2Error;
}

fmi2Status fmi2GetBooleanStatus(fmi2Component component, const fmi2StatusKind s, fmi2Boolean *value) {
    Instance *c = (Instance *)component;
    if (!allowed(c, "fmi2GetBooleanStatus", ST_STEP_COMPLETE | ST_TERMINATED | ST_ERROR)) return fmi2Error;
    if (s == fmi2Terminated && value) {
        *value = fmi2False; /* the model never asks to stop */
        return fmi2OK;
    }
    log_message(c, fmi2Error, "logStatusError", "fmi2GetBooleanStatus: status kind %d is not provided", (int)s);
    return fmi2Error;
}

fmi2Status fmi2GetStringStatus(fmi2Component component, const fmi2StatusKind s, fmi2String *value) {
    Instance *c = (Instance *)component;
    (void)value;
    if (!c) return fmi2Error;
    log_message(c, fmi2Error, "logStatusError", "fmi2GetStringStatus: status kind %d is not provided", (int)s);
    return fmi2Error;
}

/* ---- FMU states. */

#define STATE_STATES (ST_INSTANTIATED | ST_INIT_MODE | ST_STEP_COMPLETE | ST_TERMINATED | ST_ERROR)

static StateCopy *new_copy(int n_nodes) {
    StateCopy *copy = (StateCopy *)calloc(1, sizeof(StateCopy));
    if (!copy) return NULL;
    copy->n_nodes = n_nodes;
    if (n_nodes > 0) {
        copy->P = (double *)malloc((size_t)n_nodes * sizeof(double));
        copy->M = (double *)malloc((size_t)n_nodes * sizeof(double));
        if (!copy->P || !copy->M) {
            free(copy->P);
            free(copy->M);
            free(copy);
            return NULL;
        }
    }
    return copy;
}

static void free_copy(StateCopy *copy) {
    if (!copy) return;
    free(copy->P);
    free(copy->M);
    free(copy);
}

static void fill_copy(const Instance *c, StateCopy *copy) {
    copy->s = c->s;
    if (copy->n_nodes > 0) {
        memcpy(copy->P, c->P, (size_t)copy->n_nodes * sizeof(double));
        memcpy(copy->M, c->M, (size_t)copy->n_nodes * sizeof(double));
    }
}

fmi2Status fmi2GetFMUstate(fmi2Component component, fmi2FMUstate *FMUstate) {
    Instance *c = (Instance *)component;
    StateCopy *copy;
    int n_nodes;
    if (!allowed(c, "fmi2GetFMUstate", STATE_STATES)) return fmi2Error;
    if (bad_pointer(c, "fmi2GetFMUstate", "FMUstate", FMUstate, 1)) return fmi2Error;
    n_nodes = c->s.initialized ? c->grid.n_nodes : 0;
    copy = (StateCopy *)*FMUstate;
    if (copy && copy->n_nodes != n_nodes) { /* reuse the caller's state only if it fits */
        free_copy(copy);
        copy = NULL;
    }
    if (!copy) copy = new_copy(n_nodes);
    if (!copy) {
        log_message(c, fmi2Error, "logStatusError", "fmi2GetFMUstate: out of memory");
        return fmi2Error;
    }
    fill_copy(c, copy);
    *FMUstate = copy;
    return fmi2OK;
}

static fmi2Status restore(Instance *c, const Snapshot *s, const double *P, const double *M, int n_nodes) {
    c->s = *s;
    c->s.initialized = 0;
    free_model(c);
    if (s->initialized) {
        if (build_model(c) || c->grid.n_nodes != n_nodes) {
            free_model(c);
            log_message(c, fmi2Error, "logStatusError", "fmi2SetFMUstate: the state does not fit this FMU's grid");
            c->s.state = ST_ERROR;
            return fmi2Error;
        }
        memcpy(c->P, P, (size_t)n_nodes * sizeof(double));
        memcpy(c->M, M, (size_t)n_nodes * sizeof(double));
        c->s.initialized = 1;
    }
    invalidate_outputs(c);
    return fmi2OK;
}

fmi2Status fmi2SetFMUstate(fmi2Component component, fmi2FMUstate FMUstate) {
    Instance *c = (Instance *)component;
    const StateCopy *copy = (const StateCopy *)FMUstate;
    if (!allowed(c, "fmi2SetFMUstate", STATE_STATES)) return fmi2Error;
    if (bad_pointer(c, "fmi2SetFMUstate", "FMUstate", FMUstate, 1)) return fmi2Error;
    return restore(c, &copy->s, copy->P, copy->M, copy->n_nodes);
}

fmi2Status fmi2FreeFMUstate(fmi2Component component, fmi2FMUstate *FMUstate) {
    Instance *c = (Instance *)component;
    if (!c) return fmi2Error;
    if (!FMUstate) return fmi2OK;
    free_copy((StateCopy *)*FMUstate);
    *FMUstate = NULL;
    return fmi2OK;
}

/* Serialized layout: magic, format version, sizeof(Snapshot), n_nodes, Snapshot, P, M. */
#define STATE_MAGIC 0x44535354u /* "DSST" */
#define STATE_VERSION 1u
typedef struct {
    unsigned int magic, version, snapshot_size;
    int n_nodes;
} StateHeader;

static size_t serialized_size(int n_nodes) {
    return sizeof(StateHeader) + sizeof(Snapshot) + 2 * (size_t)n_nodes * sizeof(double);
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component component, fmi2FMUstate FMUstate, size_t *size) {
    Instance *c = (Instance *)component;
    if (!allowed(c, "fmi2SerializedFMUstateSize", STATE_STATES)) return fmi2Error;
    if (bad_pointer(c, "fmi2SerializedFMUstateSize", "FMUstate", FMUstate, 1) ||
        bad_pointer(c, "fmi2SerializedFMUstateSize", "size", size, 1))
        return fmi2Error;
    *size = serialized_size(((const StateCopy *)FMUstate)->n_nodes);
    return fmi2OK;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component component, fmi2FMUstate FMUstate, fmi2Byte serializedState[],
                                 size_t size) {
    Instance *c = (Instance *)component;
    const StateCopy *copy = (const StateCopy *)FMUstate;
    StateHeader header;
    char *p = (char *)serializedState;
    if (!allowed(c, "fmi2SerializeFMUstate", STATE_STATES)) return fmi2Error;
    if (bad_pointer(c, "fmi2SerializeFMUstate", "FMUstate", FMUstate, 1) ||
        bad_pointer(c, "fmi2SerializeFMUstate", "serializedState", serializedState, 1))
        return fmi2Error;
    if (size < serialized_size(copy->n_nodes)) {
        log_message(c, fmi2Error, "logStatusError", "fmi2SerializeFMUstate: buffer of %u bytes is too small (need %u)",
                    (unsigned)size, (unsigned)serialized_size(copy->n_nodes));
        return fmi2Error;
    }
    header.magic = STATE_MAGIC;
    header.version = STATE_VERSION;
    header.snapshot_size = (unsigned int)sizeof(Snapshot);
    header.n_nodes = copy->n_nodes;
    memcpy(p, &header, sizeof header);
    p += sizeof header;
    memcpy(p, &copy->s, sizeof(Snapshot));
    p += sizeof(Snapshot);
    if (copy->n_nodes > 0) {
        memcpy(p, copy->P, (size_t)copy->n_nodes * sizeof(double));
        p += (size_t)copy->n_nodes * sizeof(double);
        memcpy(p, copy->M, (size_t)copy->n_nodes * sizeof(double));
    }
    return fmi2OK;
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component component, const fmi2Byte serializedState[], size_t size,
                                   fmi2FMUstate *FMUstate) {
    Instance *c = (Instance *)component;
    StateHeader header;
    StateCopy *copy;
    const char *p = (const char *)serializedState;
    if (!allowed(c, "fmi2DeSerializeFMUstate", STATE_STATES)) return fmi2Error;
    if (bad_pointer(c, "fmi2DeSerializeFMUstate", "serializedState", serializedState, 1) ||
        bad_pointer(c, "fmi2DeSerializeFMUstate", "FMUstate", FMUstate, 1))
        return fmi2Error;
    if (size < sizeof header) {
        log_message(c, fmi2Error, "logStatusError", "fmi2DeSerializeFMUstate: %u bytes is not a DrillString state",
                    (unsigned)size);
        return fmi2Error;
    }
    memcpy(&header, p, sizeof header);
    if (header.magic != STATE_MAGIC || header.version != STATE_VERSION || header.snapshot_size != sizeof(Snapshot) ||
        header.n_nodes < 0 || header.n_nodes > 2 * DS_MAX_CELLS || size != serialized_size(header.n_nodes)) {
        log_message(c, fmi2Error, "logStatusError",
                    "fmi2DeSerializeFMUstate: the bytes are not a state of this DrillString version");
        return fmi2Error;
    }
    copy = new_copy(header.n_nodes);
    if (!copy) {
        log_message(c, fmi2Error, "logStatusError", "fmi2DeSerializeFMUstate: out of memory");
        return fmi2Error;
    }
    p += sizeof header;
    memcpy(&copy->s, p, sizeof(Snapshot));
    p += sizeof(Snapshot);
    if (header.n_nodes > 0) {
        memcpy(copy->P, p, (size_t)header.n_nodes * sizeof(double));
        p += (size_t)header.n_nodes * sizeof(double);
        memcpy(copy->M, p, (size_t)header.n_nodes * sizeof(double));
    }
    if (*FMUstate) free_copy((StateCopy *)*FMUstate);
    *FMUstate = copy;
    return fmi2OK;
}

/* ---- Model Exchange entry points: not supported (Co-Simulation only), exported so that
 * importers resolving every fmi2 symbol load the library. */

#define NOT_ME(call)                                                                                              \
    do {                                                                                                          \
        Instance *c = (Instance *)component;                                                                      \
        if (c) log_message(c, fmi2Error, "logStatusError", call ": DrillString is a Co-Simulation FMU only");     \
        return fmi2Error;                                                                                         \
    } while (0)

fmi2Status fmi2EnterEventMode(fmi2Component component) { NOT_ME("fmi2EnterEventMode"); }
fmi2Status fmi2NewDiscreteStates(fmi2Component component, fmi2EventInfo *info) {
    (void)info;
    NOT_ME("fmi2NewDiscreteStates");
}
fmi2Status fmi2EnterContinuousTimeMode(fmi2Component component) { NOT_ME("fmi2EnterContinuousTimeMode"); }
fmi2Status fmi2CompletedIntegratorStep(fmi2Component component, fmi2Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi2Boolean *enterEventMode, fmi2Boolean *terminateSimulation) {
    (void)noSetFMUStatePriorToCurrentPoint, (void)enterEventMode, (void)terminateSimulation;
    NOT_ME("fmi2CompletedIntegratorStep");
}
fmi2Status fmi2SetTime(fmi2Component component, fmi2Real time) {
    (void)time;
    NOT_ME("fmi2SetTime");
}
fmi2Status fmi2SetContinuousStates(fmi2Component component, const fmi2Real x[], size_t nx) {
    (void)x, (void)nx;
    NOT_ME("fmi2SetContinuousStates");
}
fmi2Status fmi2GetDerivatives(fmi2Component component, fmi2Real derivatives[], size_t nx) {
    (void)derivatives, (void)nx;
    NOT_ME("fmi2GetDerivatives");
}
fmi2Status fmi2GetEventIndicators(fmi2Component component, fmi2Real eventIndicators[], size_t ni) {
    (void)eventIndicators, (void)ni;
    NOT_ME("fmi2GetEventIndicators");
}
fmi2Status fmi2GetContinuousStates(fmi2Component component, fmi2Real x[], size_t nx) {
    (void)x, (void)nx;
    NOT_ME("fmi2GetContinuousStates");
}
fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component component, fmi2Real x_nominal[], size_t nx) {
    (void)x_nominal, (void)nx;
    NOT_ME("fmi2GetNominalsOfContinuousStates");
}
