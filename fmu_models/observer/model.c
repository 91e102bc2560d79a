/* The observer model (see model.h): its life cycle, the per-sample low-pass and ring buffer,
 * the FIR's dot product and the outputs. One translation unit with resource.c, which it
 * includes; the FMI entry points include this file. */
#define FMU_MATH_LAYER_ONLY /* no sqrt, sin, cos here (fmu_math.h, which the layer includes) */
#include "model.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "resource.c"

enum { SCALAR_SLOT, SCALAR_FILLED, SCALAR_STARTED, SCALARS };

struct Model {
    ObserverTable table;
    double scalars[SCALARS]; /* the buffer's next slot, the samples it holds (at most M), low-pass started */
    double *lowpass;         /* channels x sections x 2 */
    double *buffer;          /* channels x 2 M */
    /* The outputs at the output time (sample k taken from the inputs there), when ready. */
    int ready, valid;
    double estimate[OB_MAX_CHANNELS], estimate_time;
    double scratch[OB_MAX_CHANNELS * OB_MAX_LOWPASS_SECTIONS * 2];
};

static void model_free(Model *m) {
    if (!m) return;
    table_free(&m->table);
    free(m->lowpass);
    free(m->buffer);
    free(m);
}

static double model_step_size(const Model *m) { return m->table.dt; }

/* The parameters fixed by the build agree with the resource. */
static int check_build_parameters(const ObserverTable *t, const ModelValues *v, char *msg, size_t size) {
    double dt = v->reals[OB_R_SAMPLE_INTERVAL];
    int torsion = v->booleans[OB_B_TORSION] != 0;
    if (!(dt - t->dt <= 1e-12 * t->dt && t->dt - dt <= 1e-12 * t->dt)) {
        snprintf(msg, size, "invalid parameter: sample_interval = %.17g s (allowed: %.17g s, the sample interval "
                 "this observer was built for)", dt, t->dt);
        return 1;
    }
    if (torsion != (t->channels == OB_MAX_CHANNELS)) {
        snprintf(msg, size, "invalid parameter: torsion = %s (allowed: %s, as this observer was built)",
                 torsion ? "true" : "false", torsion ? "false" : "true");
        return 1;
    }
    return 0;
}

static Model *model_new(const ModelValues *v, const char *resource_dir, char *msg, size_t size) {
    Model *m = (Model *)calloc(1, sizeof(Model));
    size_t filter, buffer;
    if (!m) {
        snprintf(msg, size, "out of memory for the model");
        return NULL;
    }
    if (table_read(&m->table, resource_dir, msg, size) || check_build_parameters(&m->table, v, msg, size)) {
        model_free(m);
        return NULL;
    }
    filter = (size_t)m->table.channels * m->table.sections * 2;
    buffer = (size_t)m->table.channels * 2 * m->table.window;
    m->lowpass = (double *)calloc(filter > 0 ? filter : 1, sizeof(double));
    m->buffer = (double *)calloc(buffer, sizeof(double));
    if (!m->lowpass || !m->buffer) {
        model_free(m);
        snprintf(msg, size, "out of memory for the observer's buffer (%lu samples)", (unsigned long)buffer);
        return NULL;
    }
    return m;
}

static int model_check_inputs(const ModelValues *values, char *msg, size_t msg_size) {
    (void)values, (void)msg, (void)msg_size; /* any finite input is a sample (the layer refuses the others) */
    return 0;
}

static void model_initialize(Model *m, const ModelValues *values, ModelLogger log, void *environment) {
    const ObserverTable *t = &m->table;
    char text[400];
    (void)values;
    memset(m->scalars, 0, sizeof m->scalars);
    memset(m->lowpass, 0, (size_t)t->channels * t->sections * 2 * sizeof(double));
    memset(m->buffer, 0, (size_t)t->channels * 2 * t->window * sizeof(double));
    m->ready = 0;
    snprintf(text, sizeof text, "observer: %d channels, dt = %g s, FIR window %d samples (delay %d), low-pass %s",
             t->channels, t->dt, t->window, t->delay, t->sections ? "on" : "off");
    log(environment, MODEL_INFO, text);
}

static void model_calculated_parameters(const Model *m, double *reals, int *integers) {
    reals[OB_R_LATENCY] = m->table.latency;
    reals[OB_R_CUTOFF] = m->table.cutoff;
    integers[OB_I_DELAY_SAMPLES] = m->table.delay;
    integers[OB_I_WINDOW_SAMPLES] = m->table.window;
}

/* A scalar of the state as an index below n (a restored state's value out of range reads as 0). */
static int state_index(double x, int n) { return x >= 0 && x < n ? (int)x : 0; }

/* The inputs of `values` as a sample of the channels (v, w[, Omega, tau]), low-passed with the
 * state z (channels x sections x 2, started at rest at this sample when `started` is 0). */
static void take_sample(const ObserverTable *t, const ModelValues *values, int started, double *z, double *sample) {
    const double *u = values->reals;
    int c, k;
    sample[0] = u[OB_R_TOP_VELOCITY];
    sample[1] = u[OB_R_TOP_FORCE];
    if (t->channels == OB_MAX_CHANNELS) {
        sample[2] = u[OB_R_TOP_ANGULAR_VELOCITY];
        sample[3] = u[OB_R_TOP_TORQUE];
    }
    for (c = 0; c < t->channels; c++) {
        double x = sample[c];
        double *zc = z + (size_t)c * t->sections * 2;
        for (k = 0; k < t->sections; k++) {
            const double *q = t->sos + 6 * k;
            double *zk = zc + 2 * k, y;
            if (!started) zk[0] = t->zi[2 * k] * x, zk[1] = t->zi[2 * k + 1] * x;
            y = q[0] * x + zk[0];
            zk[0] = q[1] * x - q[4] * y + zk[1];
            zk[1] = q[2] * x - q[5] * y;
            x = y;
        }
        sample[c] = x;
    }
}

static void model_step(Model *m, const ModelValues *values) {
    const ObserverTable *t = &m->table;
    double sample[OB_MAX_CHANNELS];
    int slot = state_index(m->scalars[SCALAR_SLOT], t->window), filled, c;
    take_sample(t, values, m->scalars[SCALAR_STARTED] != 0, m->lowpass, sample);
    for (c = 0; c < t->channels; c++) {
        double *b = m->buffer + (size_t)c * 2 * t->window;
        b[slot] = b[slot + t->window] = sample[c];
    }
    m->scalars[SCALAR_SLOT] = slot + 1 < t->window ? slot + 1 : 0;
    filled = state_index(m->scalars[SCALAR_FILLED], t->window + 1);
    m->scalars[SCALAR_FILLED] = filled < t->window ? filled + 1 : t->window;
    m->scalars[SCALAR_STARTED] = 1;
    m->ready = 0;
}

static void model_outputs_changed(Model *m) { m->ready = 0; }

/* sum a[k] b[k], k in [0, n), in four running sums (independent: the compiler can pipeline them). */
static double dot(const double *a, const double *b, int n) {
    double s0 = 0, s1 = 0, s2 = 0, s3 = 0;
    int k = 0;
    for (; k + 4 <= n; k += 4) {
        s0 += a[k] * b[k];
        s1 += a[k + 1] * b[k + 1];
        s2 += a[k + 2] * b[k + 2];
        s3 += a[k + 3] * b[k + 3];
    }
    for (; k < n; k++) s0 += a[k] * b[k];
    return (s0 + s1) + (s2 + s3);
}

/* The estimates after sample k taken from `now`: the committed filter advanced on a copy, the
 * sample written where the window's newest sample is read (slot + M, a copy the next commit
 * rewrites), the dot product over the window slot + 1 .. slot + M. */
static void compute_outputs(Model *m, const ModelValues *now) {
    const ObserverTable *t = &m->table;
    double sample[OB_MAX_CHANNELS];
    int slot = state_index(m->scalars[SCALAR_SLOT], t->window), i, j;
    memcpy(m->scratch, m->lowpass, (size_t)t->channels * t->sections * 2 * sizeof(double));
    take_sample(t, now, m->scalars[SCALAR_STARTED] != 0, m->scratch, sample);
    for (j = 0; j < t->channels; j++) m->buffer[(size_t)j * 2 * t->window + slot + t->window] = sample[j];
    m->valid = m->scalars[SCALAR_FILLED] + 1 >= t->window;
    for (i = 0; i < t->channels; i++) {
        double sum = 0;
        for (j = 0; j < t->channels; j++) {
            int first = t->first[i][j], last = t->last[i][j];
            const double *w = t->weights + ((size_t)i * t->channels + j) * t->window;
            const double *x = m->buffer + (size_t)j * 2 * t->window + slot + 1;
            if (last > first) sum += dot(w + first, x + first, last - first);
        }
        m->estimate[i] = m->valid ? sum : 0;
    }
    m->estimate_time = now->time - t->delay * t->dt;
    m->ready = 1;
}

static double model_output(Model *m, int index, double theta, const ModelValues *next, const ModelValues *now) {
    (void)theta, (void)next; /* steps end on the grid (FMU_STEPS_ON_GRID): theta is 0 */
    if (!m->ready) compute_outputs(m, now);
    switch (index) {
    case OB_R_BIT_VELOCITY: return m->estimate[0];
    case OB_R_BIT_FORCE: return m->valid ? m->estimate[1] + m->table.gravity : 0;
    case OB_R_BIT_ANGULAR_VELOCITY: return m->table.channels == OB_MAX_CHANNELS ? m->estimate[2] : 0;
    case OB_R_BIT_TORQUE: return m->table.channels == OB_MAX_CHANNELS ? m->estimate[3] : 0;
    case OB_R_ESTIMATE_TIME: return m->estimate_time;
    default: return 0;
    }
}

static int model_boolean_output(Model *m, int index, const ModelValues *now) {
    if (!m->ready) compute_outputs(m, now);
    return index == OB_B_VALID && m->valid;
}

static void model_state(Model *m, double *arrays[MODEL_STATE_ARRAYS], size_t lengths[MODEL_STATE_ARRAYS]) {
    const ObserverTable *t = &m->table;
    arrays[MODEL_STATE_SCALARS] = m->scalars;
    lengths[MODEL_STATE_SCALARS] = SCALARS;
    arrays[MODEL_STATE_LOWPASS] = m->lowpass;
    lengths[MODEL_STATE_LOWPASS] = (size_t)t->channels * t->sections * 2;
    arrays[MODEL_STATE_BUFFER] = m->buffer;
    lengths[MODEL_STATE_BUFFER] = (size_t)t->channels * 2 * t->window;
    m->ready = 0; /* the arrays may be written */
}
