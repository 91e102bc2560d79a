/* The co-simulation slave shared by the FMI 2.0 and FMI 3.0 entry points
 * (fmi2_functions.c, fmi3_functions.c): the state machine, argument checks,
 * logging, variable access, internal sub-stepping and FMU states. The physics is
 * in drillstring/model.c; the variable table in the generated model_variables.h.
 *
 * Time. The internal grid time is start + m dt (m integer, dt from the grid); the
 * slave's time is the communication point the master gives, so neither drifts.
 * sl_do_step(t, h) commits every whole internal step up to t + h and reports outputs
 * at t + h by linear interpolation between the last committed state and a provisional
 * next step computed with the same held inputs; that provisional step is scratch,
 * recomputed on demand and never committed.
 *
 * Errors. A call out of order returns SL_ERROR, logs which call and state, and
 * changes nothing. A bad value (NaN, a parameter out of range, a fixed parameter set
 * after initialization) returns SL_ERROR with a message naming the variable and puts
 * the slave in the error state, from which reset, restoring an FMU state or freeing
 * continue (FMI 2.0 section 2.1.3; FMI 3.0 section 2.2.3).
 */
#ifndef DS_SLAVE_H
#define DS_SLAVE_H

#include <stddef.h>

/* The values of fmi2Status and fmi3Status that the slave returns. */
typedef enum { SL_OK = 0, SL_WARNING = 1, SL_ERROR = 3 } SlStatus;

typedef enum { ST_INSTANTIATED = 1, ST_INIT_MODE = 2, ST_STEP = 4, ST_TERMINATED = 8, ST_ERROR = 16 } SlState;
#define SL_ANY_STATE (ST_INSTANTIATED | ST_INIT_MODE | ST_STEP | ST_TERMINATED | ST_ERROR)

/* Receives each message, already formatted (no printf directives left). */
typedef void (*SlLogger)(void *environment, const char *instance, SlStatus status, const char *category,
                         const char *message);

typedef struct Slave Slave;
typedef struct SlaveState SlaveState;

Slave *sl_new(const char *instance, SlLogger logger, void *environment, int logging_on);
void sl_free(Slave *s);
void sl_set_logging(Slave *s, int on);
void sl_log(const Slave *s, SlStatus status, const char *category, const char *fmt, ...);

/* 1 if the slave is in one of `states`; otherwise logs that `function` is out of order. */
int sl_allowed(Slave *s, const char *function, int states);
/* 1 if a pointer argument is NULL while n > 0 (logged). */
int sl_bad_pointer(const Slave *s, const char *function, const char *argument, const void *p, size_t n);

SlStatus sl_setup(Slave *s, const char *function, double start_time, int stop_time_defined, double stop_time);
SlStatus sl_enter_initialization(Slave *s, const char *function);
SlStatus sl_exit_initialization(Slave *s, const char *function);
SlStatus sl_terminate(Slave *s, const char *function);
SlStatus sl_reset(Slave *s, const char *function);
SlStatus sl_do_step(Slave *s, const char *function, double t, double h);
double sl_time(const Slave *s);

/* Scalar variable access by value reference; `function` names the caller in messages. */
SlStatus sl_get_real(Slave *s, const char *function, const unsigned int *vr, size_t n, double *value);
SlStatus sl_get_integer(Slave *s, const char *function, const unsigned int *vr, size_t n, int *value);
SlStatus sl_get_boolean(Slave *s, const char *function, const unsigned int *vr, size_t n, int *value);
SlStatus sl_set_real(Slave *s, const char *function, const unsigned int *vr, size_t n, const double *value);
SlStatus sl_set_integer(Slave *s, const char *function, const unsigned int *vr, size_t n, const int *value);
SlStatus sl_set_boolean(Slave *s, const char *function, const unsigned int *vr, size_t n, const int *value);
/* For value references of types the model has none of (strings, other widths). */
SlStatus sl_no_variables(Slave *s, const char *function, const unsigned int *vr, size_t n, const char *type);

/* FMU states: *state is reused when it fits, else freed and replaced. */
SlStatus sl_state_get(Slave *s, const char *function, SlaveState **state);
SlStatus sl_state_set(Slave *s, const char *function, const SlaveState *state);
void sl_state_free(SlaveState *state);
SlStatus sl_state_size(Slave *s, const char *function, const SlaveState *state, size_t *size);
SlStatus sl_state_serialize(Slave *s, const char *function, const SlaveState *state, unsigned char *bytes,
                            size_t size);
SlStatus sl_state_deserialize(Slave *s, const char *function, const unsigned char *bytes, size_t size,
                              SlaveState **state);

#endif
