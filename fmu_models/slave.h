/* The co-simulation slave shared by the FMI 2.0 and FMI 3.0 entry points
 * (fmi2_functions.c, fmi3_functions.c): the state machine, argument checks, logging,
 * variable access, input polynomials, internal sub-stepping and FMU states. It knows
 * no model variable: it keeps the value of every variable in the arrays of the
 * generated variable table (model_variables.h: names, causalities; the start values are
 * variant data, model_variant_data.h) and
 * calls the model through the interface of model.h.
 *
 * Time. The internal grid time is start + m dt (m integer, dt = model_step_size); the
 * slave's time is the communication point the master gives, so neither drifts.
 * sl_do_step(t, h) commits every whole internal step up to t + h; the model reports
 * outputs at t + h by interpolating between the last committed state and a
 * provisional next step, which is scratch, recomputed on demand and never committed.
 *
 * Inputs. Each Real input is a polynomial in time, u(t) = u + u' (t - t_a) + u''/2
 * (t - t_a)^2, anchored at the communication point t_a where it was last set; an
 * internal step takes the inputs at its new time and their means over the step
 * (ModelValues.means in model_interface.h: the exact integral of each polynomial, and
 * where the input was set at a communication point inside the internal step, of the
 * earlier one up to that point and the new one after it; the slave carries the earlier
 * part's integral until the step is committed). Without derivatives
 * the polynomial is the constant u: the input is held. Our reading of FMI 2.0.x
 * section 4.2.1 (fmi2SetRealInputDerivatives; the text leaves when derivatives end
 * open): derivatives are "set with respect to the beginning of a communication time
 * step", so setting one at the slave's time t re-anchors the polynomial at t (the
 * value continues) and replaces that order; fmi2SetReal of an input sets a new value
 * at t and resets its derivatives to 0 (a master that stops sending derivatives gets
 * held inputs again, not stale slopes); a polynomial otherwise stays until the input is
 * set again (also over several steps); fmi2SetupExperiment moves every anchor to the
 * start time, so derivatives set before it refer to the first communication point;
 * reset clears them. Orders 1 to FMU_MAX_INPUT_ORDER are accepted; FMI 3.0
 * Co-Simulation has no input derivatives (it replaced them by intermediate updates,
 * which this FMU does not provide), so its inputs are held.
 *
 * Errors. A call out of order returns SL_ERROR, logs which call and state, and
 * changes nothing. A bad value (NaN, a parameter out of range, a fixed parameter set
 * after initialization) returns SL_ERROR with a message naming the variable and puts
 * the slave in the error state, from which reset, restoring an FMU state or freeing
 * continue (FMI 2.0 section 2.1.3; FMI 3.0 section 2.2.3).
 *
 * States. Every entry point first checks that it is called in one of its allowed
 * states, SL_ALLOWED(slave, function), with the states of each function written once,
 * as STATES_<function> at the top of its entry point file; the sl_ functions below
 * assume an allowed state.
 *
 * Validation. Every value the slave takes in is checked before it changes anything: a
 * doStep that would take the grid past FMU_MAX_STEPS internal steps (where grid times are
 * no longer distinct in double precision) is refused before the count becomes an
 * integer; an output that is not finite (parameters or inputs each in range whose
 * combination leaves the range of a double) is an error, never a returned number; a
 * serialized state is checked field by field before it becomes an FMU state (see
 * sl_state_deserialize).
 *
 * Resources. The entry points give the slave the directory of the FMU's resources/ (FMI 2: the
 * file: URI fmuResourceLocation, decoded; FMI 3: resourcePath) and refuse to instantiate a model
 * that needs resources (FMU_NEEDS_RESOURCES in model_variables.h) without one; the model gets the
 * directory in model_new and reads its files there (a missing or corrupt file: model_new fails,
 * and with it the initialization, with the model's message).
 *
 * Files. slave.c holds the state machine, logging, variable access, inputs and stepping;
 * slave_state.c the FMU states and their serialization.
 *
 * Linkage. Every function is static: the FMU is one translation unit (fmi2_functions.c
 * or fmi3_functions.c includes model.c, slave.c and slave_state.c). The FMI 2 file defines
 * SL_WITH_INPUT_DERIVATIVES before including slave.c when the model takes them
 * (FMU_INPUT_DERIVATIVES); FMI 3 has no input derivatives. The variant data (GUID, state
 * fingerprint, start values) are static data of the same unit, except in the project's own
 * binary build (FMU_VARIANT_DATA_EXTERN), where they are hidden data of a unit of their own.
 *
 * Sampled models. A model with FMU_STEPS_ON_GRID takes communication steps that end on its
 * grid start + k dt only (to round-off; others are refused), so its outputs are always those
 * of a committed sample, never interpolated.
 */
#ifndef SLAVE_H
#define SLAVE_H

#include <stddef.h>

/* The values of fmi2Status and fmi3Status that the slave returns. */
typedef enum { SL_OK = 0, SL_WARNING = 1, SL_ERROR = 3 } SlStatus;

typedef enum { ST_INSTANTIATED = 1, ST_INIT_MODE = 2, ST_STEP = 4, ST_TERMINATED = 8, ST_ERROR = 16 } SlState;
#define SL_ANY_STATE (ST_INSTANTIATED | ST_INIT_MODE | ST_STEP | ST_TERMINATED | ST_ERROR)
/* Variables can be read (outputs once the model is set up; in the error state for debugging). */
#define SL_READABLE (ST_INIT_MODE | ST_STEP | ST_TERMINATED | ST_ERROR)
/* Variables can be set (which ones depends on their causality and the state). */
#define SL_SETTABLE (ST_INSTANTIATED | ST_INIT_MODE | ST_STEP)
/* At least one step was possible: status queries. */
#define SL_STEPPED (ST_STEP | ST_TERMINATED | ST_ERROR)

/* Receives each message, already formatted (no printf directives left). */
typedef void (*SlLogger)(void *environment, const char *instance, SlStatus status, const char *category,
                         const char *message);

typedef struct Slave Slave;
typedef struct SlaveState SlaveState;

/* resource_dir: the directory of the FMU's resources/ (a trailing separator is dropped), or NULL. */
static Slave *sl_new(const char *instance, const char *resource_dir, SlLogger logger, void *environment,
                     int logging_on);
static void sl_free(Slave *s);
static void sl_set_logging(Slave *s, int on);
static void sl_log(const Slave *s, SlStatus status, const char *category, const char *fmt, ...);

/* 1 if the slave is in one of `states`; otherwise logs that `function` is out of order
 * (0 also for a NULL slave). */
static int sl_allowed(Slave *s, const char *function, int states);
#define SL_ALLOWED(slave, function) sl_allowed((slave), #function, STATES_##function)
/* 1 if a pointer argument is NULL while n > 0 (logged). */
static int sl_bad_pointer(const Slave *s, const char *function, const char *argument, const void *p, size_t n);

static SlStatus sl_setup(Slave *s, const char *function, double start_time, int stop_time_defined, double stop_time);
static SlStatus sl_enter_initialization(Slave *s);
static SlStatus sl_exit_initialization(Slave *s, const char *function);
static SlStatus sl_terminate(Slave *s);
static SlStatus sl_reset(Slave *s);
static SlStatus sl_do_step(Slave *s, const char *function, double t, double h);
static double sl_time(const Slave *s);

/* Scalar variable access by value reference; `function` names the caller in messages. */
static SlStatus sl_get_real(Slave *s, const char *function, const unsigned int *vr, size_t n, double *value);
static SlStatus sl_get_integer(Slave *s, const char *function, const unsigned int *vr, size_t n, int *value);
static SlStatus sl_get_boolean(Slave *s, const char *function, const unsigned int *vr, size_t n, int *value);
static SlStatus sl_set_real(Slave *s, const char *function, const unsigned int *vr, size_t n, const double *value);
static SlStatus sl_set_integer(Slave *s, const char *function, const unsigned int *vr, size_t n, const int *value);
static SlStatus sl_set_boolean(Slave *s, const char *function, const unsigned int *vr, size_t n, const int *value);
/* For value references of types the model has none of (strings, other widths). */
static SlStatus sl_no_variables(Slave *s, const char *function, const unsigned int *vr, size_t n, const char *type);
#ifdef SL_WITH_INPUT_DERIVATIVES
/* Time derivatives (order 1 to FMU_MAX_INPUT_ORDER) of Real inputs at the slave's time. */
static SlStatus sl_set_input_derivatives(Slave *s, const char *function, const unsigned int *vr, size_t n,
                                         const int *order, const double *value);
#endif

/* FMU states: *state is reused when it fits, else freed and replaced. */
static SlStatus sl_state_get(Slave *s, const char *function, SlaveState **state);
static SlStatus sl_state_set(Slave *s, const char *function, const SlaveState *state);
static void sl_state_free(SlaveState *state);
static SlStatus sl_state_size(Slave *s, const char *function, const SlaveState *state, size_t *size);
static SlStatus sl_state_serialize(Slave *s, const char *function, const SlaveState *state, unsigned char *bytes,
                                   size_t size);
static SlStatus sl_state_deserialize(Slave *s, const char *function, const unsigned char *bytes, size_t size,
                                     SlaveState **state);

#endif
