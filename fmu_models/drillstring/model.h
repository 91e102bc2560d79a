/* The drill-string model: multi-section string, survey, BHA and bit law; with torsion the
 * string's twist, the top drive, the torque on bit, sticking and lift-off; side friction.
 *
 * Physics: Auriol, Kazemi, Niculescu, MSSP 2021, section 3 (equations 3-9) and section 7
 * (docs/model.md), with the project's conventions: x is measured depth (0 at the top, L at
 * the bit), the axial force w is positive in compression, the velocity v is positive
 * downward, the angular velocity Omega and the torque tau positive in the drilling direction.
 *
 * State: the Riemann invariants P = v + w~/Z (travelling down at +c) and
 * M = v - w~/Z (travelling up) at the nodes of a characteristic grid (with torsion also
 * Omega +- tau/Zt), where
 * w~(x) = w(x) - W_g(x) is the force minus the buoyed weight of the string above x.
 * Because W_g' = A rho h(x) (h of eq. 4), w~ obeys eqs. 3-4 with no gravity source:
 * gravity is integrated exactly (the integral of cos(theta) is piecewise analytic)
 * and returns only through the bit balance (7), where w(L) = w~(L) + W_g(L).
 *
 * This header is the whole interface between the model and the FMI layer (slave.c and
 * the fmi2/fmi3 entry points), which knows nothing of the model's variables. The
 * slave keeps the value of every variable in the arrays of the generated
 * model_variables.h (ModelValues, indexed as there); the model reads its parameters
 * and inputs from them, writes its calculated parameters into them, and evaluates its
 * outputs by index. Adding a variable touches this model and the variable table only.
 *
 * Every function here is static: the FMU is one translation unit (fmi2_functions.c or
 * fmi3_functions.c includes model.c, which includes the model's other files, and the
 * slave), so its binary exports the fmi2/fmi3 functions only and two FMUs linked into one
 * program cannot clash. The model calls no libm function (importers do not link it): its
 * math is fmu_math.h's.
 */
#ifndef MODEL_H
#define MODEL_H

#include <stddef.h>

#include "model_variables.h"

/* The values of all variables, indexed as in model_variables.h. */
typedef struct {
    const double *reals;
    const int *integers;
    const int *booleans;
} ModelValues;

typedef enum { MODEL_INFO, MODEL_WARNING } ModelMessageKind;
/* Receives the model's messages (finished text) during model_initialize. */
typedef void (*ModelLogger)(void *environment, ModelMessageKind kind, const char *message);

/* The model built from its parameters: grid, constants, state and scratch. */
typedef struct Model Model;

/* The state arrays, in the order FMU states copy them and the serialized state ends with
 * them: the scalar state; the regenerative bit law's history of the bit's depth against its
 * angle (empty with the linear law); the energy dissipated (J) at each axial node by the axial
 * damping, at each torsional node by the torsional damping (empty without torsion), at each
 * axial node by the side friction of the axial motion and at each torsional node by that of the
 * rotation (empty without side friction, and the latter without torsion); the torsional
 * invariants Pt and Mt at the torsional nodes (empty without torsion); last the axial
 * invariants P and M at the axial nodes. MODEL_STATE_ARRAYS is their number. */
enum {
    MODEL_STATE_SCALARS,
    MODEL_STATE_HISTORY,
    MODEL_STATE_DAMPING,
    MODEL_STATE_TORSIONAL_DAMPING,
    MODEL_STATE_FRICTION,
    MODEL_STATE_TORSIONAL_FRICTION,
    MODEL_STATE_PT,
    MODEL_STATE_MT,
    MODEL_STATE_P,
    MODEL_STATE_M,
    MODEL_STATE_ARRAYS
};

/* Validate the parameters and build the model. NULL on failure, with a message in msg
 * that names the variable and its allowed range (or says what memory ran out). */
static Model *model_new(const ModelValues *parameters, char *msg, size_t msg_size);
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
 * the new time: see model.c). */
static void model_step(Model *m, const ModelValues *values);

/* The state, the time or the inputs changed: outputs are recomputed when next asked for. */
static void model_outputs_changed(Model *m);

/* Real output `index` at the time a fraction theta in [0, 1) of the next internal step
 * past the committed state: linear between the committed state and a provisional step
 * taken with the inputs `next` (at the provisional step's new time), with the inputs
 * `now` (at the output time) where an output depends on an input directly. */
static double model_output(Model *m, int index, double theta, const ModelValues *next, const ModelValues *now);

/* The state arrays (read and written in place) and their lengths. */
static void model_state(Model *m, double *arrays[MODEL_STATE_ARRAYS], size_t lengths[MODEL_STATE_ARRAYS]);

#endif
