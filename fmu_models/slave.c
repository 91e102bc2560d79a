/* The co-simulation slave shared by the FMI 2.0 and 3.0 entry points (see slave.h): its
 * state machine, logging, variable access, input polynomials and internal sub-stepping. Its
 * FMU states and their serialization are in slave_state.c, which the entry points include
 * after this file. */
#include "slave.h"

#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmu_math.h"
#include "model.h"

/* Room for a message of the model (MODEL_TEXT) and for one with it inside (LONG_TEXT). */
#define MODEL_TEXT 1024
#define LONG_TEXT 1200

#define INPUT_SLOTS (FMU_N_REAL_INPUTS > 0 ? FMU_N_REAL_INPUTS : 1)

/* Real input k (index FMU_REAL_INPUTS[k]): u(t) = value + slope d + curvature d^2 / 2, d = t - anchor,
 * from the time `since` it was last set (value or derivatives). When that is inside the internal step
 * after the committed state (since > its start t_c), `carried` is the integral of the input's earlier
 * polynomials from t_c to since (its unit times s); otherwise carried is not used. */
typedef struct {
    double slope, curvature, anchor;
    double since, carried;
} InputPolynomial;

/* Everything that defines where a simulation is: copied whole by sl_state_get. */
typedef struct {
    SlState state;
    double reals[FMU_N_REAL];
    int integers[FMU_N_INTEGER];
    int booleans[FMU_N_BOOLEAN];
    InputPolynomial inputs[INPUT_SLOTS];
    double start_time, stop_time, time;
    int stop_time_defined;
    long long steps; /* internal steps committed since start_time */
    int initialized; /* model built and its state valid */
} Snapshot;

struct Slave {
    SlLogger logger;
    void *environment;
    char *name;
    char *resource_dir; /* the FMU's resources/ (no trailing separator), NULL if the importer gave none */
    int logging_on;
    Snapshot s;
    Model *model;                         /* NULL unless s.initialized */
    double now[FMU_N_REAL], next[FMU_N_REAL], at[FMU_N_REAL]; /* Reals with the inputs at some time */
    double next_means[FMU_N_REAL], at_means[FMU_N_REAL];      /* Reals with the inputs' step means */
    int values_ready;                     /* now_values, next_values are current */
    ModelValues now_values, next_values;  /* at the slave's time, at the next internal step */
};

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

static void sl_log(const Slave *s, SlStatus status, const char *category, const char *fmt, ...) {
    char text[LONG_TEXT + 200];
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

/* A value the model computed is not finite: the parameters and inputs, each in its range,
 * combine beyond the range of a double. Never returned as a number. */
static SlStatus not_finite(Slave *s, const char *function, const FmuVariableInfo *info, double value) {
    LOG_ERROR(s, "%s: %s = %g: the model left the range of a double (its parameters and inputs combine beyond "
              "it); the instance is in the error state", function, info->name, value);
    s->s.state = ST_ERROR;
    return SL_ERROR;
}

static int sl_allowed(Slave *s, const char *function, int states) {
    if (!s) return 0;
    if (s->s.state & states) return 1;
    LOG_ERROR(s, "%s must not be called in state '%s'", function, state_name(s->s.state));
    return 0;
}

static int sl_bad_pointer(const Slave *s, const char *function, const char *argument, const void *p, size_t n) {
    if (n == 0 || p) return 0;
    LOG_ERROR(s, "%s: argument %s is NULL", function, argument);
    return 1;
}

static void model_logger(void *environment, ModelMessageKind kind, const char *message) {
    const Slave *s = (const Slave *)environment;
    if (kind == MODEL_WARNING) sl_log(s, SL_WARNING, "logStatusWarning", "%s", message);
    else sl_log(s, SL_OK, "logEvents", "%s", message);
}

/* ---- Inputs. */

/* The slot of Real index `index` among the Real inputs, or -1. */
static int input_slot(int index) {
    int k;
    for (k = 0; k < FMU_N_REAL_INPUTS; k++)
        if (FMU_REAL_INPUTS[k] == index) return k;
    return -1;
}

static int has_input_derivatives(const Snapshot *s) {
    int k;
    for (k = 0; k < FMU_N_REAL_INPUTS; k++)
        if (s->inputs[k].slope != 0 || s->inputs[k].curvature != 0) return 1;
    return 0;
}

/* The values of all variables at time t: the Reals as set, with the inputs from their
 * polynomials (written into buffer when any has a derivative). */
static ModelValues values_at(const Slave *s, double t, double *buffer) {
    ModelValues v;
    int k;
    v.reals = s->s.reals;
    v.integers = s->s.integers;
    v.booleans = s->s.booleans;
    v.time = t;
    v.means = v.reals;
    if (!has_input_derivatives(&s->s)) return v;
    memcpy(buffer, s->s.reals, sizeof s->s.reals);
    for (k = 0; k < FMU_N_REAL_INPUTS; k++) {
        const InputPolynomial *p = &s->s.inputs[k];
        double d = t - p->anchor;
        if (p->slope != 0 || p->curvature != 0) buffer[FMU_REAL_INPUTS[k]] += (p->slope + 0.5 * p->curvature * d) * d;
    }
    v.reals = v.means = buffer;
    return v;
}

/* The integral of input k's current polynomial from a to b (s), its unit times s. */
static double input_integral(const Snapshot *s, int k, double a, double b) {
    const InputPolynomial *p = &s->inputs[k];
    double da = a - p->anchor, db = b - p->anchor;
    return s->reals[FMU_REAL_INPUTS[k]] * (b - a) + p->slope * 0.5 * (db * db - da * da) +
           p->curvature * (db * db * db - da * da * da) / 6;
}

/* Input k is set anew at the slave's time: the integral of what held since the committed state
 * (t_c = start) is carried into the step (called before the polynomial changes). */
static void input_set(Snapshot *s, int k, double start) {
    InputPolynomial *p = &s->inputs[k];
    double from = p->since > start ? p->since : start;
    p->carried = (p->since > start ? p->carried : 0) + input_integral(s, k, from, s->time);
    p->since = s->time;
}

/* The values for the internal step after the committed state, from start to end (s): the Reals with
 * the inputs at end (values_at), and `means` with each input's mean over the step, the exact integral
 * of its polynomials, piecewise where it was set within the step. */
static ModelValues step_values(const Slave *s, double start, double end, double *buffer, double *means) {
    ModelValues v = values_at(s, end, buffer);
    int k = 0;
    while (k < FMU_N_REAL_INPUTS && !(s->s.inputs[k].since > start)) k++;
    if (k == FMU_N_REAL_INPUTS && v.reals == s->s.reals) return v; /* held since the step's start */
    memcpy(means, v.reals, sizeof s->s.reals);
    for (k = 0; k < FMU_N_REAL_INPUTS; k++) {
        const InputPolynomial *p = &s->s.inputs[k];
        double carried = p->since > start ? p->carried : 0, from = p->since > start ? p->since : start;
        means[FMU_REAL_INPUTS[k]] = (carried + input_integral(&s->s, k, from, end)) / (end - start);
    }
    v.means = means;
    return v;
}

#ifdef SL_WITH_INPUT_DERIVATIVES
/* Re-express input k's polynomial about time t (its value there becomes the set value). */
static void reanchor(Snapshot *s, int k, double t) {
    InputPolynomial *p = &s->inputs[k];
    double d = t - p->anchor;
    if (d != 0 && (p->slope != 0 || p->curvature != 0)) {
        s->reals[FMU_REAL_INPUTS[k]] += (p->slope + 0.5 * p->curvature * d) * d;
        p->slope += p->curvature * d;
    }
    p->anchor = t;
}
#endif

/* ---- Outputs. */

static double grid_time(const Slave *s, long long steps) {
    return s->s.start_time + (double)steps * model_step_size(s->model);
}

/* The time of the committed state: its grid time once the model is built, else the slave's time. */
static double committed_time(const Slave *s) { return s->s.initialized ? grid_time(s, s->s.steps) : s->s.time; }

static void prepare_values(Slave *s) {
    if (s->values_ready) return;
    s->now_values = values_at(s, s->s.time, s->now);
    s->next_values =
        step_values(s, grid_time(s, s->s.steps), grid_time(s, s->s.steps + 1), s->next, s->next_means);
    s->values_ready = 1;
}

static double output_value(Slave *s, int index) {
    double dt = model_step_size(s->model);
    double theta = (s->s.time - grid_time(s, s->s.steps)) / dt; /* fraction of the next internal step */
    prepare_values(s);
    return model_output(s->model, index, theta, &s->next_values, &s->now_values);
}

#if FMU_N_BOOLEAN_OUTPUTS > 0
static int boolean_output_value(Slave *s, int index) {
    prepare_values(s);
    return model_boolean_output(s->model, index, &s->now_values) ? 1 : 0;
}
#endif

/* ---- Life cycle. */

static void set_start_values(Snapshot *s) {
    int i;
    for (i = 0; i < FMU_N_REAL; i++) s->reals[i] = FMU_REAL_START[i];
    for (i = 0; i < FMU_N_INTEGER; i++) s->integers[i] = FMU_INTEGER_START[i];
    for (i = 0; i < FMU_N_BOOLEAN; i++) s->booleans[i] = FMU_BOOLEAN_START[i];
    memset(s->inputs, 0, sizeof s->inputs);
    s->start_time = s->time = s->stop_time = 0;
    s->stop_time_defined = 0;
    s->steps = 0;
    s->initialized = 0;
}

static void invalidate_outputs(Slave *s) {
    s->values_ready = 0;
    if (s->model) model_outputs_changed(s->model);
}

static void free_model(Slave *s) {
    model_free(s->model);
    s->model = NULL;
    s->s.initialized = 0;
    invalidate_outputs(s);
}

/* Build the model from the current parameters. 0 on success; else logs and returns 1. */
static int build_model(Slave *s) {
    char msg[MODEL_TEXT];
    ModelValues v;
    v.reals = v.means = s->s.reals;
    v.integers = s->s.integers;
    v.booleans = s->s.booleans;
    v.time = s->s.start_time;
    free_model(s);
    s->model = model_new(&v, s->resource_dir, msg, sizeof msg);
    if (!s->model) {
        LOG_ERROR(s, "%s", msg);
        return 1;
    }
    s->s.initialized = 1;
    return 0;
}

static int initialize_model(Slave *s) {
    char msg[MODEL_TEXT];
    ModelValues v;
    if (build_model(s)) return 1;
    v = values_at(s, s->s.time, s->at);
    if (model_check_inputs(&v, msg, sizeof msg)) {
        free_model(s);
        LOG_ERROR(s, "invalid input at initialization: %s", msg);
        return 1;
    }
    model_initialize(s->model, &v, model_logger, s);
    model_calculated_parameters(s->model, s->s.reals, s->s.integers);
    s->s.steps = 0;
    invalidate_outputs(s);
    return 0;
}

/* A copy of text, or of its first n characters; NULL if out of memory. */
static char *copy_text(const char *text, size_t n) {
    char *copy = (char *)malloc(n + 1);
    if (!copy) return NULL;
    memcpy(copy, text, n);
    copy[n] = 0;
    return copy;
}

static Slave *sl_new(const char *instance, const char *resource_dir, SlLogger logger, void *environment,
                     int logging_on) {
    Slave *s = (Slave *)calloc(1, sizeof(Slave));
    if (!s) return NULL;
    s->name = copy_text(instance, strlen(instance));
    if (resource_dir) {
        size_t n = strlen(resource_dir);
        while (n > 1 && resource_dir[n - 1] == '/') n--;
        s->resource_dir = copy_text(resource_dir, n);
    }
    if (!s->name || (resource_dir && !s->resource_dir)) {
        sl_free(s);
        return NULL;
    }
    s->logger = logger;
    s->environment = environment;
    s->logging_on = logging_on ? 1 : 0;
    set_start_values(&s->s);
    s->s.state = ST_INSTANTIATED;
    return s;
}

static void sl_free(Slave *s) {
    if (!s) return;
    free_model(s);
    free(s->name);
    free(s->resource_dir);
    free(s);
}

static void sl_set_logging(Slave *s, int on) { s->logging_on = on ? 1 : 0; }

static SlStatus sl_setup(Slave *s, const char *function, double start_time, int stop_time_defined, double stop_time) {
    int k;
    if (!isfinite(start_time) || (stop_time_defined && !(isfinite(stop_time) && stop_time >= start_time))) {
        LOG_ERROR(s, "%s: startTime = %g, stopTime = %g (allowed: finite, stopTime >= startTime)", function,
                  start_time, stop_time);
        s->s.state = ST_ERROR;
        return SL_ERROR;
    }
    s->s.start_time = s->s.time = start_time;
    s->s.stop_time_defined = stop_time_defined ? 1 : 0;
    s->s.stop_time = stop_time;
    for (k = 0; k < FMU_N_REAL_INPUTS; k++) s->s.inputs[k].anchor = s->s.inputs[k].since = start_time;
    return SL_OK;
}

static SlStatus sl_enter_initialization(Slave *s) {
    s->s.state = ST_INIT_MODE;
    return SL_OK;
}

static SlStatus sl_exit_initialization(Slave *s, const char *function) {
    int i;
    if (initialize_model(s)) {
        s->s.state = ST_ERROR;
        return SL_ERROR;
    }
    for (i = 0; i < FMU_N_REAL; i++) {
        double value = FMU_REAL_INFO[i].causality == FMU_OUTPUT ? output_value(s, i) : s->s.reals[i];
        if (!isfinite(value)) return not_finite(s, function, &FMU_REAL_INFO[i], value);
    }
    s->s.state = ST_STEP;
    return SL_OK;
}

static SlStatus sl_terminate(Slave *s) {
    s->s.state = ST_TERMINATED;
    return SL_OK;
}

static SlStatus sl_reset(Slave *s) {
    free_model(s);
    set_start_values(&s->s);
    s->s.state = ST_INSTANTIATED;
    return SL_OK;
}

static double sl_time(const Slave *s) { return s->s.time; }

/* ---- Variable access. */

static int check_vr(const Slave *s, const char *function, unsigned int vr, int base, int count) {
    if (vr >= (unsigned int)base && vr < (unsigned int)(base + count)) return 1;
    LOG_ERROR(s, "%s: unknown value reference %u", function, vr);
    return 0;
}

/* May a variable with this causality be set now? Logs why not. */
static int settable(const Slave *s, const char *function, const FmuVariableInfo *info) {
    if (info->causality == FMU_INPUT) return 1;
    if (info->causality == FMU_PARAMETER) {
        if (s->s.state & (ST_INSTANTIATED | ST_INIT_MODE)) return 1;
        LOG_ERROR(s, "%s: %s is a fixed parameter and cannot be changed after initialization", function, info->name);
        return 0;
    }
    LOG_ERROR(s, "%s: %s is an %s and cannot be set", function, info->name,
              info->causality == FMU_OUTPUT ? "output" : "calculated parameter");
    return 0;
}

/* Outputs and calculated parameters need the model; in initialization mode it is set up
 * from the values set so far. 1 if available, else logs why and returns 0. */
static int computed_available(Slave *s, const char *function, const FmuVariableInfo *info) {
    if (info->causality != FMU_OUTPUT && info->causality != FMU_CALCULATED_PARAMETER) return 1;
    if (s->s.initialized) return 1;
    if (s->s.state == ST_INIT_MODE && !initialize_model(s)) return 1;
    LOG_ERROR(s, "%s: %s is not available: the model is not initialized", function, info->name);
    return 0;
}

static int valid_arrays(const Slave *s, const char *function, const unsigned int *vr, size_t n, const void *value) {
    return !sl_bad_pointer(s, function, "vr", vr, n) && !sl_bad_pointer(s, function, "value", value, n);
}

static SlStatus sl_get_real(Slave *s, const char *function, const unsigned int *vr, size_t n, double *value) {
    size_t i;
    if (!valid_arrays(s, function, vr, n, value)) return SL_ERROR;
    for (i = 0; i < n; i++) {
        int index;
        if (!check_vr(s, function, vr[i], FMU_REAL_BASE, FMU_N_REAL)) return SL_ERROR;
        index = (int)vr[i] - FMU_REAL_BASE;
        if (!computed_available(s, function, &FMU_REAL_INFO[index])) return SL_ERROR;
        value[i] = FMU_REAL_INFO[index].causality == FMU_OUTPUT ? output_value(s, index) : s->s.reals[index];
        if (!isfinite(value[i])) return not_finite(s, function, &FMU_REAL_INFO[index], value[i]);
    }
    return SL_OK;
}

static SlStatus sl_get_integer(Slave *s, const char *function, const unsigned int *vr, size_t n, int *value) {
    size_t i;
    if (!valid_arrays(s, function, vr, n, value)) return SL_ERROR;
    for (i = 0; i < n; i++) {
        if (!check_vr(s, function, vr[i], FMU_INTEGER_BASE, FMU_N_INTEGER)) return SL_ERROR;
        if (!computed_available(s, function, &FMU_INTEGER_INFO[vr[i] - FMU_INTEGER_BASE])) return SL_ERROR;
        value[i] = s->s.integers[vr[i] - FMU_INTEGER_BASE];
    }
    return SL_OK;
}

static SlStatus sl_get_boolean(Slave *s, const char *function, const unsigned int *vr, size_t n, int *value) {
    size_t i;
    if (!valid_arrays(s, function, vr, n, value)) return SL_ERROR;
    for (i = 0; i < n; i++) {
        int index;
        if (!check_vr(s, function, vr[i], FMU_BOOLEAN_BASE, FMU_N_BOOLEAN)) return SL_ERROR;
        index = (int)vr[i] - FMU_BOOLEAN_BASE;
#if FMU_N_BOOLEAN_OUTPUTS > 0
        if (FMU_BOOLEAN_INFO[index].causality == FMU_OUTPUT) {
            if (!computed_available(s, function, &FMU_BOOLEAN_INFO[index])) return SL_ERROR;
            value[i] = boolean_output_value(s, index);
            continue;
        }
#endif
        value[i] = s->s.booleans[index];
    }
    return SL_OK;
}

/* After a successful set: in initialization mode the initial state follows the new values. */
static void values_changed(Slave *s) {
    if (s->s.state == ST_INIT_MODE) free_model(s);
    invalidate_outputs(s);
}

static SlStatus sl_set_real(Slave *s, const char *function, const unsigned int *vr, size_t n, const double *value) {
    size_t i;
    if (!valid_arrays(s, function, vr, n, value)) return SL_ERROR;
    for (i = 0; i < n; i++) { /* check all before changing any */
        const FmuVariableInfo *info;
        if (!check_vr(s, function, vr[i], FMU_REAL_BASE, FMU_N_REAL)) return SL_ERROR;
        info = &FMU_REAL_INFO[vr[i] - FMU_REAL_BASE];
        if (!settable(s, function, info)) return SL_ERROR;
        if (!isfinite(value[i])) {
            char detail[200];
            snprintf(detail, sizeof detail, "%s = %g (allowed: a finite number)", info->name, value[i]);
            return fail_value(s, "%s: %s", function, detail);
        }
    }
    for (i = 0; i < n; i++) {
        int index = (int)vr[i] - FMU_REAL_BASE, k = input_slot(index);
        if (k >= 0) input_set(&s->s, k, committed_time(s));
        s->s.reals[index] = value[i];
        if (k >= 0) { /* a new value, at the slave's time, with no derivatives */
            s->s.inputs[k].slope = s->s.inputs[k].curvature = 0;
            s->s.inputs[k].anchor = s->s.time;
        }
    }
    values_changed(s);
    return SL_OK;
}

static SlStatus sl_set_integer(Slave *s, const char *function, const unsigned int *vr, size_t n, const int *value) {
    size_t i;
    if (!valid_arrays(s, function, vr, n, value)) return SL_ERROR;
    for (i = 0; i < n; i++) {
        if (!check_vr(s, function, vr[i], FMU_INTEGER_BASE, FMU_N_INTEGER)) return SL_ERROR;
        if (!settable(s, function, &FMU_INTEGER_INFO[vr[i] - FMU_INTEGER_BASE])) return SL_ERROR;
    }
    for (i = 0; i < n; i++) s->s.integers[vr[i] - FMU_INTEGER_BASE] = value[i];
    values_changed(s);
    return SL_OK;
}

static SlStatus sl_set_boolean(Slave *s, const char *function, const unsigned int *vr, size_t n, const int *value) {
    size_t i;
    if (!valid_arrays(s, function, vr, n, value)) return SL_ERROR;
    for (i = 0; i < n; i++) {
        if (!check_vr(s, function, vr[i], FMU_BOOLEAN_BASE, FMU_N_BOOLEAN)) return SL_ERROR;
        if (!settable(s, function, &FMU_BOOLEAN_INFO[vr[i] - FMU_BOOLEAN_BASE])) return SL_ERROR;
    }
    for (i = 0; i < n; i++) s->s.booleans[vr[i] - FMU_BOOLEAN_BASE] = value[i] ? 1 : 0;
    values_changed(s);
    return SL_OK;
}

static SlStatus sl_no_variables(Slave *s, const char *function, const unsigned int *vr, size_t n, const char *type) {
    if (n == 0) return SL_OK;
    LOG_ERROR(s, "%s: unknown value reference %u (the model has no %s variables)", function, vr ? vr[0] : 0u, type);
    return SL_ERROR;
}

#ifdef SL_WITH_INPUT_DERIVATIVES
static SlStatus sl_set_input_derivatives(Slave *s, const char *function, const unsigned int *vr, size_t n,
                                  const int *order, const double *value) {
    size_t i;
    if (!valid_arrays(s, function, vr, n, value) || sl_bad_pointer(s, function, "order", order, n)) return SL_ERROR;
    for (i = 0; i < n; i++) { /* check all before changing any */
        const FmuVariableInfo *info;
        if (!check_vr(s, function, vr[i], FMU_REAL_BASE, FMU_N_REAL)) return SL_ERROR;
        info = &FMU_REAL_INFO[vr[i] - FMU_REAL_BASE];
        if (info->causality != FMU_INPUT) {
            LOG_ERROR(s, "%s: %s is not an input (derivatives are set for Real inputs only)", function, info->name);
            return SL_ERROR;
        }
        if (order[i] < 1 || order[i] > FMU_MAX_INPUT_ORDER) {
            LOG_ERROR(s, "%s: order = %d for %s is not supported (allowed: 1 to %d)", function, (int)order[i],
                      info->name, FMU_MAX_INPUT_ORDER);
            return SL_ERROR;
        }
        if (!isfinite(value[i])) {
            char detail[200];
            snprintf(detail, sizeof detail, "derivative of order %d of %s = %g (allowed: a finite number)",
                     (int)order[i], info->name, value[i]);
            return fail_value(s, "%s: %s", function, detail);
        }
    }
    for (i = 0; i < n; i++) {
        int k = input_slot((int)vr[i] - FMU_REAL_BASE);
        if (k < 0) continue; /* never: checked an input above (a model without Real inputs has no slot) */
        input_set(&s->s, k, committed_time(s));
        reanchor(&s->s, k, s->s.time);
        if (order[i] == 1) s->s.inputs[k].slope = value[i];
        else s->s.inputs[k].curvature = value[i];
    }
    invalidate_outputs(s); /* the initial state depends on the values only, not on their derivatives */
    return SL_OK;
}
#endif

/* ---- Stepping. */

/* 8 units of round-off of the times start and time (s): what an importer's start + n h, or its running sum of
 * steps, is off by. */
static double times_round_off(double start, double time) {
    return 8 * DBL_EPSILON * (fmu_fabs(start) + fmu_fabs(time));
}

/* The round-off (s) allowed between two times of a run from `start` now at `time`, internal step dt:
 * 1e-9 of the time run plus one internal step, and times_round_off. It does not grow with the start
 * time itself: a run started at 1e6 s, or at a date in seconds, still refuses a communication point a
 * millisecond off the FMU's time. */
static double time_tolerance(double start, double time, double dt) {
    return 1e-9 * (fmu_fabs(time - start) + dt) + times_round_off(start, time);
}

/* The internal steps committed by time t on the grid start + m dt (to round-off: 1e-9 of a step and
 * times_round_off), or -1 when that is not a count below FMU_MAX_STEPS: checked before it becomes an integer. */
static long long grid_steps(double start, double t, double dt) {
    double steps = fmu_floor((t - start) / dt + 1e-9 + times_round_off(start, t) / dt);
    return steps >= 0 && steps <= FMU_MAX_STEPS ? (long long)steps : -1;
}

static SlStatus sl_do_step(Slave *s, const char *function, double t, double h) {
    double target, tolerance, dt = model_step_size(s->model);
    long long steps_target, k;
    int held;
    char msg[MODEL_TEXT];
    ModelValues v;
    tolerance = time_tolerance(s->s.start_time, s->s.time, dt);
    if (!(h > 0) || !isfinite(h)) {
        LOG_ERROR(s, "%s: communicationStepSize = %g s is out of range (allowed: finite, > 0)", function, h);
        return SL_ERROR;
    }
    if (!(fmu_fabs(t - s->s.time) <= tolerance)) {
        LOG_ERROR(s, "%s: currentCommunicationPoint = %.17g s, but the FMU is at %.17g s", function, t, s->s.time);
        return SL_ERROR;
    }
    target = t + h;
    if (s->s.stop_time_defined && target > s->s.stop_time + tolerance) {
        LOG_ERROR(s, "%s: step to %.17g s goes past stopTime = %.17g s", function, target, s->s.stop_time);
        return SL_ERROR;
    }
    steps_target = grid_steps(s->s.start_time, target, dt);
    if (FMU_STEPS_ON_GRID && steps_target >= 0 && !(fmu_fabs(grid_time(s, steps_target) - target) <= tolerance)) {
        LOG_ERROR(s, "%s: communicationStepSize = %.17g s ends at %.17g s, between the model's samples (allowed: "
                  "steps ending on the grid start + k dt, dt = %.17g s: whole multiples of dt)", function, h, target,
                  dt);
        return SL_ERROR;
    }
    if (steps_target < 0) {
        LOG_ERROR(s, "%s: communicationStepSize = %g s takes the grid past %.0f internal steps of %g s from the "
                  "start time, beyond which grid times are not distinct doubles", function, h, FMU_MAX_STEPS, dt);
        return SL_ERROR;
    }
    v = values_at(s, s->s.time, s->at);
    if (model_check_inputs(&v, msg, sizeof msg)) return fail_value(s, "%s: invalid input: %s", function, msg);
    /* Inputs extrapolated with their derivatives are checked at the end of every internal
     * step before the first is committed: a refused step changes nothing. */
    for (k = s->s.steps + 1; has_input_derivatives(&s->s) && k <= steps_target; k++) {
        double end = grid_time(s, k);
        v = values_at(s, end, s->at);
        if (model_check_inputs(&v, msg, sizeof msg)) {
            char detail[LONG_TEXT];
            snprintf(detail, sizeof detail, "at t = %.17g s (extrapolated with the input derivatives): %s", end, msg);
            return fail_value(s, "%s: invalid input %s", function, detail);
        }
    }
    /* Commit every internal step whose end is at or before the target (to round-off), each with
     * the inputs at its end and their means over it. Only the first can hold a communication point
     * where an input was set; held inputs past it have their values for means. */
    held = !has_input_derivatives(&s->s);
    for (k = 0; s->s.steps < steps_target; k++, s->s.steps++) {
        double end = grid_time(s, s->s.steps + 1);
        v = k > 0 && held ? values_at(s, end, s->at)
                          : step_values(s, grid_time(s, s->s.steps), end, s->at, s->at_means);
        model_step(s->model, &v);
    }
    s->s.time = target;
    invalidate_outputs(s);
    return SL_OK;
}
