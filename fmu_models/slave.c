/* The co-simulation slave shared by the FMI 2.0 and 3.0 entry points (see slave.h). */
#include "slave.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "model.h"

/* Everything that defines where a simulation is: copied whole by sl_state_get. */
typedef struct {
    SlState state;
    double reals[DS_N_REAL];
    int integers[DS_N_INTEGER];
    int booleans[DS_N_BOOLEAN];
    double start_time, stop_time, time;
    int stop_time_defined;
    long long steps; /* internal steps committed since start_time */
    DsInputs held;   /* inputs of the last step */
    int initialized; /* grid built and P, M valid */
} Snapshot;

struct Slave {
    SlLogger logger;
    void *environment;
    char *name;
    int logging_on;
    Snapshot s;
    DsGrid grid;
    double *P, *M, *P_next, *M_next; /* committed state and scratch */
    int outputs_valid, energies_valid;
    DsOutputs outputs;
    double kinetic_energy, strain_energy;
};

struct SlaveState {
    Snapshot s;
    double *P, *M; /* n_nodes each, or NULL when not initialized */
    int n_nodes;
};

#define READABLE (ST_INIT_MODE | ST_STEP | ST_TERMINATED | ST_ERROR)
#define SETTABLE (ST_INSTANTIATED | ST_INIT_MODE | ST_STEP)

/* ---- Logging and checks. */

static const char *state_name(SlState s) {
    switch (s) {
    case ST_INSTANTIATED: return "instantiated";
    case ST_INIT_MODE: return "initialization mode";
    case ST_STEP: return "step complete";
    case ST_TERMINATED: return "terminated";
    default: return "error";
    }
}

void sl_log(const Slave *s, SlStatus status, const char *category, const char *fmt, ...) {
    char text[1024];
    va_list args;
    if (!s->logger || (status == SL_OK && !s->logging_on)) return;
    va_start(args, fmt);
    vsnprintf(text, sizeof text, fmt, args);
    va_end(args);
    s->logger(s->environment, s->name, status, category, text);
}

#define LOG_ERROR(s, ...) sl_log((s), SL_ERROR, "logStatusError", __VA_ARGS__)

static SlStatus fail_value(Slave *s, const char *fmt, const char *function, const char *detail) {
    LOG_ERROR(s, fmt, function, detail);
    s->s.state = ST_ERROR;
    return SL_ERROR;
}

int sl_allowed(Slave *s, const char *function, int states) {
    if (!s) return 0;
    if (s->s.state & states) return 1;
    LOG_ERROR(s, "%s must not be called in state '%s'", function, state_name(s->s.state));
    return 0;
}

int sl_bad_pointer(const Slave *s, const char *function, const char *argument, const void *p, size_t n) {
    if (n == 0 || p) return 0;
    LOG_ERROR(s, "%s: argument %s is NULL", function, argument);
    return 1;
}

/* ---- Life cycle. */

static void set_start_values(Snapshot *s) {
    int i;
    for (i = 0; i < DS_N_REAL; i++) s->reals[i] = DS_REAL_INFO[i].start;
    for (i = 0; i < DS_N_INTEGER; i++) s->integers[i] = (int)DS_INTEGER_INFO[i].start;
    for (i = 0; i < DS_N_BOOLEAN; i++) s->booleans[i] = (int)DS_BOOLEAN_INFO[i].start;
    s->start_time = s->time = s->stop_time = 0;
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

static void invalidate_outputs(Slave *s) { s->outputs_valid = s->energies_valid = 0; }

static void free_model(Slave *s) {
    ds_grid_free(&s->grid);
    free(s->P);
    free(s->M);
    free(s->P_next);
    free(s->M_next);
    s->P = s->M = s->P_next = s->M_next = NULL;
    s->s.initialized = 0;
    invalidate_outputs(s);
}

/* Build the grid from the current parameters. 0 on success; else logs and returns 1. */
static int build_model(Slave *s) {
    char msg[512];
    size_t n;
    free_model(s);
    if (ds_grid_build(&s->grid, s->s.reals, s->s.integers, msg, sizeof msg)) {
        ds_grid_free(&s->grid);
        LOG_ERROR(s, "invalid parameter: %s", msg);
        return 1;
    }
    n = (size_t)s->grid.n_nodes;
    s->P = (double *)calloc(n, sizeof(double));
    s->M = (double *)calloc(n, sizeof(double));
    s->P_next = (double *)calloc(n, sizeof(double));
    s->M_next = (double *)calloc(n, sizeof(double));
    if (!s->P || !s->M || !s->P_next || !s->M_next) {
        free_model(s);
        LOG_ERROR(s, "out of memory for %d grid nodes", (int)n);
        return 1;
    }
    s->s.initialized = 1;
    return 0;
}

static int initialize_model(Slave *s) {
    char msg[512];
    int i;
    DsInputs in = current_inputs(&s->s);
    if (build_model(s)) return 1;
    if (ds_inputs_check(&in, msg, sizeof msg)) {
        free_model(s);
        LOG_ERROR(s, "invalid input at initialization: %s", msg);
        return 1;
    }
    ds_initial_state(&s->grid, &in, s->s.booleans[DS_B_START_AT_REST], s->P, s->M);
    s->s.held = in;
    s->s.steps = 0;
    s->s.reals[DS_R_TRAVEL_TIME] = s->grid.travel_time;
    s->s.reals[DS_R_TIME_STEP] = s->grid.dt;
    for (i = 0; i < DS_MAX_SECTIONS; i++) {
        int used = i < s->grid.n_sections;
        s->s.reals[DS_R_SECTION_CFL + i] = used ? s->grid.cfl[i] : 0;
        s->s.integers[DS_I_SECTION_CELLS + i] = used ? s->grid.first[i + 1] - s->grid.first[i] - 1 : 0;
    }
    for (i = 0; i < s->grid.n_sections; i++) {
        if (s->grid.cfl[i] < 0.9)
            sl_log(s, SL_WARNING, "logStatusWarning",
                   "section[%d] runs at CFL = %.3f: its waves are diffused; raise cells for a finer grid", i + 1,
                   s->grid.cfl[i]);
        sl_log(s, SL_OK, "logEvents", "section[%d]: %d cells, dx = %g m, CFL = %.6f", i + 1,
               s->grid.first[i + 1] - s->grid.first[i] - 1, s->grid.dx[i], s->grid.cfl[i]);
    }
    sl_log(s, SL_OK, "logEvents", "grid: %d nodes, dt = %.9g s, travel time %.9g s", s->grid.n_nodes, s->grid.dt,
           s->grid.travel_time);
    invalidate_outputs(s);
    return 0;
}

Slave *sl_new(const char *instance, SlLogger logger, void *environment, int logging_on) {
    Slave *s = (Slave *)calloc(1, sizeof(Slave));
    if (!s) return NULL;
    s->name = (char *)malloc(strlen(instance) + 1);
    if (!s->name) {
        free(s);
        return NULL;
    }
    strcpy(s->name, instance);
    s->logger = logger;
    s->environment = environment;
    s->logging_on = logging_on ? 1 : 0;
    set_start_values(&s->s);
    s->s.state = ST_INSTANTIATED;
    return s;
}

void sl_free(Slave *s) {
    if (!s) return;
    free_model(s);
    free(s->name);
    free(s);
}

void sl_set_logging(Slave *s, int on) { s->logging_on = on ? 1 : 0; }

SlStatus sl_setup(Slave *s, const char *function, double start_time, int stop_time_defined, double stop_time) {
    if (!sl_allowed(s, function, ST_INSTANTIATED)) return SL_ERROR;
    if (!isfinite(start_time) || (stop_time_defined && !(isfinite(stop_time) && stop_time >= start_time))) {
        LOG_ERROR(s, "%s: startTime = %g, stopTime = %g (allowed: finite, stopTime >= startTime)", function,
                  start_time, stop_time);
        s->s.state = ST_ERROR;
        return SL_ERROR;
    }
    s->s.start_time = s->s.time = start_time;
    s->s.stop_time_defined = stop_time_defined ? 1 : 0;
    s->s.stop_time = stop_time;
    return SL_OK;
}

SlStatus sl_enter_initialization(Slave *s, const char *function) {
    if (!sl_allowed(s, function, ST_INSTANTIATED)) return SL_ERROR;
    s->s.state = ST_INIT_MODE;
    return SL_OK;
}

SlStatus sl_exit_initialization(Slave *s, const char *function) {
    if (!sl_allowed(s, function, ST_INIT_MODE)) return SL_ERROR;
    if (initialize_model(s)) {
        s->s.state = ST_ERROR;
        return SL_ERROR;
    }
    s->s.state = ST_STEP;
    return SL_OK;
}

SlStatus sl_terminate(Slave *s, const char *function) {
    if (!sl_allowed(s, function, ST_STEP)) return SL_ERROR;
    s->s.state = ST_TERMINATED;
    return SL_OK;
}

SlStatus sl_reset(Slave *s, const char *function) {
    if (!sl_allowed(s, function, SL_ANY_STATE)) return SL_ERROR;
    free_model(s);
    set_start_values(&s->s);
    s->s.state = ST_INSTANTIATED;
    return SL_OK;
}

double sl_time(const Slave *s) { return s->s.time; }

/* ---- Outputs. */

static double grid_time(const Slave *s, long long steps) { return s->s.start_time + (double)steps * s->grid.dt; }

/* Fraction of the internal step from the last committed grid time to the slave's time. */
static double step_fraction(const Slave *s) { return (s->s.time - grid_time(s, s->s.steps)) / s->grid.dt; }

/* Outputs at the slave's time: linear between the committed state and the provisional
 * next step, of which only the two ends are computed (O(1)). */
static void update_outputs(Slave *s) {
    DsInputs in = current_inputs(&s->s);
    DsEnds ends;
    double theta = step_fraction(s);
    if (s->outputs_valid) return;
    ds_ends(&s->grid, s->P, s->M, &ends);
    if (theta > 1e-9) {
        DsEnds next;
        ds_step_ends(&s->grid, &s->s.held, s->P, s->M, &next);
        ends.P_top += theta * (next.P_top - ends.P_top);
        ends.M_top += theta * (next.M_top - ends.M_top);
        ends.P_bit += theta * (next.P_bit - ends.P_bit);
        ends.M_bit += theta * (next.M_bit - ends.M_bit);
    }
    ds_outputs(&s->grid, &in, &ends, &s->outputs);
    s->outputs_valid = 1;
}

/* String energies at the slave's time, from a full provisional step (O(n), on demand). */
static void update_energies(Slave *s) {
    double theta = step_fraction(s);
    if (s->energies_valid) return;
    ds_energies(&s->grid, s->P, s->M, &s->kinetic_energy, &s->strain_energy);
    if (theta > 1e-9) {
        double kinetic, strain;
        ds_step(&s->grid, &s->s.held, s->P, s->M, s->P_next, s->M_next);
        ds_energies(&s->grid, s->P_next, s->M_next, &kinetic, &strain);
        s->kinetic_energy += theta * (kinetic - s->kinetic_energy);
        s->strain_energy += theta * (strain - s->strain_energy);
    }
    s->energies_valid = 1;
}

static double output_value(Slave *s, int index) {
    if (index == DS_R_STRING_KINETIC_ENERGY || index == DS_R_STRING_STRAIN_ENERGY) {
        update_energies(s);
        return index == DS_R_STRING_KINETIC_ENERGY ? s->kinetic_energy : s->strain_energy;
    }
    update_outputs(s);
    switch (index) {
    case DS_R_TOP_VELOCITY: return s->outputs.top_velocity;
    case DS_R_TOP_FORCE_APPLIED: return s->outputs.top_force_applied;
    case DS_R_BIT_FORCE: return s->outputs.bit_force;
    case DS_R_BIT_VELOCITY: return s->outputs.bit_velocity;
    case DS_R_WEIGHT_ON_BIT: return s->outputs.weight_on_bit;
    case DS_R_DEPTH_OF_CUT: return s->outputs.depth_of_cut;
    default: return 0; /* unreachable: every output is listed above */
    }
}

/* ---- Variable access. */

static int check_vr(const Slave *s, const char *function, unsigned int vr, int base, int count) {
    if (vr >= (unsigned int)base && vr < (unsigned int)(base + count)) return 1;
    LOG_ERROR(s, "%s: unknown value reference %u", function, vr);
    return 0;
}

/* May a variable with this causality be set now? Logs why not. */
static int settable(const Slave *s, const char *function, const DsVariableInfo *info) {
    if (info->causality == DS_INPUT) return 1;
    if (info->causality == DS_PARAMETER) {
        if (s->s.state & (ST_INSTANTIATED | ST_INIT_MODE)) return 1;
        LOG_ERROR(s, "%s: %s is a fixed parameter and cannot be changed after initialization", function, info->name);
        return 0;
    }
    LOG_ERROR(s, "%s: %s is an %s and cannot be set", function, info->name,
              info->causality == DS_OUTPUT ? "output" : "calculated parameter");
    return 0;
}

/* Outputs and calculated parameters need the model; in initialization mode it is set up
 * from the values set so far. 1 if available, else logs why and returns 0. */
static int computed_available(Slave *s, const char *function, const DsVariableInfo *info) {
    if (info->causality != DS_OUTPUT && info->causality != DS_CALCULATED_PARAMETER) return 1;
    if (s->s.initialized) return 1;
    if (s->s.state == ST_INIT_MODE && !initialize_model(s)) return 1;
    LOG_ERROR(s, "%s: %s is not available: the model is not initialized", function, info->name);
    return 0;
}

static int readable(Slave *s, const char *function, const unsigned int *vr, size_t n, const void *value) {
    return sl_allowed(s, function, READABLE) && !sl_bad_pointer(s, function, "vr", vr, n) &&
           !sl_bad_pointer(s, function, "value", value, n);
}

SlStatus sl_get_real(Slave *s, const char *function, const unsigned int *vr, size_t n, double *value) {
    size_t i;
    if (!readable(s, function, vr, n, value)) return SL_ERROR;
    for (i = 0; i < n; i++) {
        int index;
        if (!check_vr(s, function, vr[i], DS_REAL_BASE, DS_N_REAL)) return SL_ERROR;
        index = (int)vr[i] - DS_REAL_BASE;
        if (!computed_available(s, function, &DS_REAL_INFO[index])) return SL_ERROR;
        value[i] = DS_REAL_INFO[index].causality == DS_OUTPUT ? output_value(s, index) : s->s.reals[index];
    }
    return SL_OK;
}

SlStatus sl_get_integer(Slave *s, const char *function, const unsigned int *vr, size_t n, int *value) {
    size_t i;
    if (!readable(s, function, vr, n, value)) return SL_ERROR;
    for (i = 0; i < n; i++) {
        if (!check_vr(s, function, vr[i], DS_INTEGER_BASE, DS_N_INTEGER)) return SL_ERROR;
        if (!computed_available(s, function, &DS_INTEGER_INFO[vr[i] - DS_INTEGER_BASE])) return SL_ERROR;
        value[i] = s->s.integers[vr[i] - DS_INTEGER_BASE];
    }
    return SL_OK;
}

SlStatus sl_get_boolean(Slave *s, const char *function, const unsigned int *vr, size_t n, int *value) {
    size_t i;
    if (!readable(s, function, vr, n, value)) return SL_ERROR;
    for (i = 0; i < n; i++) {
        if (!check_vr(s, function, vr[i], DS_BOOLEAN_BASE, DS_N_BOOLEAN)) return SL_ERROR;
        value[i] = s->s.booleans[vr[i] - DS_BOOLEAN_BASE];
    }
    return SL_OK;
}

static int writable(Slave *s, const char *function, const unsigned int *vr, size_t n, const void *value) {
    return sl_allowed(s, function, SETTABLE) && !sl_bad_pointer(s, function, "vr", vr, n) &&
           !sl_bad_pointer(s, function, "value", value, n);
}

/* After a successful set: in initialization mode the initial state follows the new values. */
static void values_changed(Slave *s) {
    if (s->s.state == ST_INIT_MODE) free_model(s);
    invalidate_outputs(s);
}

SlStatus sl_set_real(Slave *s, const char *function, const unsigned int *vr, size_t n, const double *value) {
    size_t i;
    if (!writable(s, function, vr, n, value)) return SL_ERROR;
    for (i = 0; i < n; i++) { /* check all before changing any */
        const DsVariableInfo *info;
        if (!check_vr(s, function, vr[i], DS_REAL_BASE, DS_N_REAL)) return SL_ERROR;
        info = &DS_REAL_INFO[vr[i] - DS_REAL_BASE];
        if (!settable(s, function, info)) return SL_ERROR;
        if (!isfinite(value[i])) {
            char detail[200];
            snprintf(detail, sizeof detail, "%s = %g (allowed: a finite number)", info->name, value[i]);
            return fail_value(s, "%s: %s", function, detail);
        }
    }
    for (i = 0; i < n; i++) s->s.reals[vr[i] - DS_REAL_BASE] = value[i];
    values_changed(s);
    return SL_OK;
}

SlStatus sl_set_integer(Slave *s, const char *function, const unsigned int *vr, size_t n, const int *value) {
    size_t i;
    if (!writable(s, function, vr, n, value)) return SL_ERROR;
    for (i = 0; i < n; i++) {
        if (!check_vr(s, function, vr[i], DS_INTEGER_BASE, DS_N_INTEGER)) return SL_ERROR;
        if (!settable(s, function, &DS_INTEGER_INFO[vr[i] - DS_INTEGER_BASE])) return SL_ERROR;
    }
    for (i = 0; i < n; i++) s->s.integers[vr[i] - DS_INTEGER_BASE] = value[i];
    values_changed(s);
    return SL_OK;
}

SlStatus sl_set_boolean(Slave *s, const char *function, const unsigned int *vr, size_t n, const int *value) {
    size_t i;
    if (!writable(s, function, vr, n, value)) return SL_ERROR;
    for (i = 0; i < n; i++) {
        if (!check_vr(s, function, vr[i], DS_BOOLEAN_BASE, DS_N_BOOLEAN)) return SL_ERROR;
        if (!settable(s, function, &DS_BOOLEAN_INFO[vr[i] - DS_BOOLEAN_BASE])) return SL_ERROR;
    }
    for (i = 0; i < n; i++) s->s.booleans[vr[i] - DS_BOOLEAN_BASE] = value[i] ? 1 : 0;
    values_changed(s);
    return SL_OK;
}

SlStatus sl_no_variables(Slave *s, const char *function, const unsigned int *vr, size_t n, const char *type) {
    if (!sl_allowed(s, function, SL_ANY_STATE)) return SL_ERROR;
    if (n == 0) return SL_OK;
    LOG_ERROR(s, "%s: unknown value reference %u (the model has no %s variables)", function, vr ? vr[0] : 0u, type);
    return SL_ERROR;
}

/* ---- Stepping. */

SlStatus sl_do_step(Slave *s, const char *function, double t, double h) {
    double target, tolerance;
    long long steps_target;
    char msg[512];
    DsInputs in;
    if (!sl_allowed(s, function, ST_STEP)) return SL_ERROR;
    tolerance = 1e-9 * (fabs(s->s.time) + s->grid.dt);
    if (!(h > 0) || !isfinite(h)) {
        LOG_ERROR(s, "%s: communicationStepSize = %g s is out of range (allowed: finite, > 0)", function, h);
        return SL_ERROR;
    }
    if (!(fabs(t - s->s.time) <= tolerance)) {
        LOG_ERROR(s, "%s: currentCommunicationPoint = %.17g s, but the FMU is at %.17g s", function, t, s->s.time);
        return SL_ERROR;
    }
    target = t + h;
    if (s->s.stop_time_defined && target > s->s.stop_time + tolerance) {
        LOG_ERROR(s, "%s: step to %.17g s goes past stopTime = %.17g s", function, target, s->s.stop_time);
        return SL_ERROR;
    }
    in = current_inputs(&s->s);
    if (ds_inputs_check(&in, msg, sizeof msg)) return fail_value(s, "%s: invalid input: %s", function, msg);
    /* Commit every internal step whose end is at or before the target (to round-off). */
    steps_target = (long long)floor((target - s->s.start_time) / s->grid.dt + 1e-9);
    while (s->s.steps < steps_target) {
        double *swap;
        ds_step(&s->grid, &in, s->P, s->M, s->P_next, s->M_next);
        swap = s->P, s->P = s->P_next, s->P_next = swap;
        swap = s->M, s->M = s->M_next, s->M_next = swap;
        s->s.steps++;
    }
    s->s.held = in;
    s->s.time = target;
    invalidate_outputs(s);
    return SL_OK;
}

/* ---- FMU states. */

static SlaveState *new_state(int n_nodes) {
    SlaveState *copy = (SlaveState *)calloc(1, sizeof(SlaveState));
    if (!copy) return NULL;
    copy->n_nodes = n_nodes;
    if (n_nodes > 0) {
        copy->P = (double *)malloc((size_t)n_nodes * sizeof(double));
        copy->M = (double *)malloc((size_t)n_nodes * sizeof(double));
        if (!copy->P || !copy->M) {
            sl_state_free(copy);
            return NULL;
        }
    }
    return copy;
}

void sl_state_free(SlaveState *copy) {
    if (!copy) return;
    free(copy->P);
    free(copy->M);
    free(copy);
}

SlStatus sl_state_get(Slave *s, const char *function, SlaveState **state) {
    SlaveState *copy;
    int n_nodes;
    if (!sl_allowed(s, function, SL_ANY_STATE)) return SL_ERROR;
    if (sl_bad_pointer(s, function, "FMUstate", state, 1)) return SL_ERROR;
    n_nodes = s->s.initialized ? s->grid.n_nodes : 0;
    copy = *state;
    if (copy && copy->n_nodes != n_nodes) { /* reuse the caller's state only if it fits */
        sl_state_free(copy);
        copy = NULL;
    }
    if (!copy) copy = new_state(n_nodes);
    if (!copy) {
        LOG_ERROR(s, "%s: out of memory", function);
        return SL_ERROR;
    }
    copy->s = s->s;
    if (n_nodes > 0) {
        memcpy(copy->P, s->P, (size_t)n_nodes * sizeof(double));
        memcpy(copy->M, s->M, (size_t)n_nodes * sizeof(double));
    }
    *state = copy;
    return SL_OK;
}

SlStatus sl_state_set(Slave *s, const char *function, const SlaveState *copy) {
    if (!sl_allowed(s, function, SL_ANY_STATE)) return SL_ERROR;
    if (sl_bad_pointer(s, function, "FMUstate", copy, 1)) return SL_ERROR;
    free_model(s);
    s->s = copy->s;
    s->s.initialized = 0;
    if (copy->s.initialized) {
        if (build_model(s) || s->grid.n_nodes != copy->n_nodes) {
            free_model(s);
            LOG_ERROR(s, "%s: the state does not fit this FMU's grid", function);
            s->s.state = ST_ERROR;
            return SL_ERROR;
        }
        memcpy(s->P, copy->P, (size_t)copy->n_nodes * sizeof(double));
        memcpy(s->M, copy->M, (size_t)copy->n_nodes * sizeof(double));
    }
    invalidate_outputs(s);
    return SL_OK;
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

SlStatus sl_state_size(Slave *s, const char *function, const SlaveState *state, size_t *size) {
    if (!sl_allowed(s, function, SL_ANY_STATE)) return SL_ERROR;
    if (sl_bad_pointer(s, function, "FMUstate", state, 1) || sl_bad_pointer(s, function, "size", size, 1))
        return SL_ERROR;
    *size = serialized_size(state->n_nodes);
    return SL_OK;
}

SlStatus sl_state_serialize(Slave *s, const char *function, const SlaveState *copy, unsigned char *bytes,
                            size_t size) {
    StateHeader header;
    unsigned char *p = bytes;
    if (!sl_allowed(s, function, SL_ANY_STATE)) return SL_ERROR;
    if (sl_bad_pointer(s, function, "FMUstate", copy, 1) || sl_bad_pointer(s, function, "serializedState", bytes, 1))
        return SL_ERROR;
    if (size < serialized_size(copy->n_nodes)) {
        LOG_ERROR(s, "%s: buffer of %u bytes is too small (need %u)", function, (unsigned)size,
                  (unsigned)serialized_size(copy->n_nodes));
        return SL_ERROR;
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
    return SL_OK;
}

SlStatus sl_state_deserialize(Slave *s, const char *function, const unsigned char *bytes, size_t size,
                              SlaveState **state) {
    StateHeader header;
    SlaveState *copy;
    const unsigned char *p = bytes;
    if (!sl_allowed(s, function, SL_ANY_STATE)) return SL_ERROR;
    if (sl_bad_pointer(s, function, "serializedState", bytes, 1) || sl_bad_pointer(s, function, "FMUstate", state, 1))
        return SL_ERROR;
    if (size < sizeof header) {
        LOG_ERROR(s, "%s: %u bytes is not a DrillString state", function, (unsigned)size);
        return SL_ERROR;
    }
    memcpy(&header, p, sizeof header);
    if (header.magic != STATE_MAGIC || header.version != STATE_VERSION || header.snapshot_size != sizeof(Snapshot) ||
        header.n_nodes < 0 || header.n_nodes > 2 * DS_MAX_CELLS || size != serialized_size(header.n_nodes)) {
        LOG_ERROR(s, "%s: the bytes are not a state of this DrillString version", function);
        return SL_ERROR;
    }
    copy = new_state(header.n_nodes);
    if (!copy) {
        LOG_ERROR(s, "%s: out of memory", function);
        return SL_ERROR;
    }
    p += sizeof header;
    memcpy(&copy->s, p, sizeof(Snapshot));
    p += sizeof(Snapshot);
    if (header.n_nodes > 0) {
        memcpy(copy->P, p, (size_t)header.n_nodes * sizeof(double));
        p += (size_t)header.n_nodes * sizeof(double);
        memcpy(copy->M, p, (size_t)header.n_nodes * sizeof(double));
    }
    sl_state_free(*state);
    *state = copy;
    return SL_OK;
}
