/* The interface between a model and the FMI layer (slave.c, slave_state.c and the fmi2/fmi3
 * entry points), which knows nothing of the model's variables. The slave keeps the value of
 * every variable in the arrays of the generated model_variables.h (ModelValues, indexed as
 * there); the model reads its parameters and inputs from them, writes its calculated
 * parameters into them, and evaluates its outputs by index.
 *
 * Each model (fmu_models/<model>/) has a model.h that defines the enum of its state arrays,
 * MODEL_STATE_<NAME> ... ending with MODEL_STATE_ARRAYS (their number), and then includes this
 * file; its model.c implements the functions below.
 *
 * Every function here is static: the FMU is one translation unit (fmi2_functions.c or
 * fmi3_functions.c includes model.c, which includes the model's other files, and the
 * slave), so its binary exports the fmi2/fmi3 functions only and two FMUs linked into one
 * program cannot clash. A model calls no libm function (importers do not link it): its
 * math is fmu_math.h's.
 */
#ifndef MODEL_INTERFACE_H
#define MODEL_INTERFACE_H

#include <stddef.h>

#include "model_variables.h"

/* The values of all variables at time `time` (s), indexed as in model_variables.h. `means` is reals
 * with each Real input replaced by its mean over the internal step that ends at `time` (the values
 * model_step and model_output's provisional step take): the exact integral of the input as the
 * master gave it, held or with derivatives from each communication point, piecewise where it was set
 * within the step, divided by dt. Elsewhere (and where that is the value) means is reals. */
typedef struct {
    const double *reals;
    const double *means;
    const int *integers;
    const int *booleans;
    double time;
} ModelValues;

typedef enum { MODEL_INFO, MODEL_WARNING } ModelMessageKind;
/* Receives the model's messages (finished text) during model_initialize. */
typedef void (*ModelLogger)(void *environment, ModelMessageKind kind, const char *message);

/* The model built from its parameters: grid, constants, state and scratch. */
typedef struct Model Model;

/* Validate the parameters and build the model. NULL on failure, with a message in msg
 * that names the variable and its allowed range (or says what memory ran out, or which
 * resource file is missing or corrupt). resource_dir is the directory of the FMU's
 * resources/ (no trailing separator), NULL when the importer gave none; the layer refuses
 * to instantiate a model that needs resources (FMU_NEEDS_RESOURCES) without it. */
static Model *model_new(const ModelValues *parameters, const char *resource_dir, char *msg, size_t msg_size);
static void model_free(Model *m);

/* The internal time step, s: the slave steps on the grid start + k dt. */
static double model_step_size(const Model *m);

/* Check the inputs in values. 0 if valid, else 1 with a message naming the input. */
static int model_check_inputs(const ModelValues *values, char *msg, size_t msg_size);

/* Set the initial state from the parameters and inputs in values (checked) and report
 * the grid through log. */
static void model_initialize(Model *m, const ModelValues *values, ModelLogger log, void *environment);

/* Write the calculated parameters (known once the model is built) into the arrays. */
static void model_calculated_parameters(const Model *m, double *reals, int *integers);

/* Commit one internal step of model_step_size from t to t + dt, with the inputs of
 * values at the step's new time t + dt (the scheme applies its boundary conditions at
 * the new time: see model.c) and their means over the step (values->means). */
static void model_step(Model *m, const ModelValues *values);

/* The state, the time or the inputs changed: outputs are recomputed when next asked for. */
static void model_outputs_changed(Model *m);

/* Real output `index` at the time a fraction theta in [0, 1) of the next internal step
 * past the committed state: linear between the committed state and a provisional step
 * taken with the inputs `next` (at the provisional step's new time), with the inputs
 * `now` (at the output time) where an output depends on an input directly. */
static double model_output(Model *m, int index, double theta, const ModelValues *next, const ModelValues *now);

#if FMU_N_BOOLEAN_OUTPUTS > 0
/* Boolean output `index` (among the Booleans) at the time of `now` (the inputs there), after
 * the committed state; only a model with Boolean outputs implements it. */
static int model_boolean_output(Model *m, int index, const ModelValues *now);
#endif

/* The state arrays (read and written in place) and their lengths. */
static void model_state(Model *m, double *arrays[MODEL_STATE_ARRAYS], size_t lengths[MODEL_STATE_ARRAYS]);

#endif
