/* FMI 3.0 Co-Simulation entry points: argument translation onto slave.c.
 * Reals are Float64, Integers Int32, Booleans Boolean; every other type has no
 * variables. No event mode, no intermediate update, no clocks; no input derivatives
 * either (FMI 3.0 has none for Co-Simulation), so inputs are held over each step. */
#include <stdlib.h>
#include <string.h>

#include "fmi3Functions.h"

/* This file is the whole FMU, as fmi2_functions.c is for FMI 2 (see there). */
#include "model.c"
#include "slave.c"
#include "slave_state.c"

/* The states in which each function may be called (FMI 3.0 section 4.2, the
 * Co-Simulation state machine, without event mode), checked first in each entry point
 * through SL_ALLOWED. Functions that refuse in every state, the instantiation
 * functions, fmi3FreeInstance and fmi3FreeFMUState have none. */
#define STATES_fmi3SetDebugLogging SL_ANY_STATE
#define STATES_fmi3EnterInitializationMode ST_INSTANTIATED
#define STATES_fmi3ExitInitializationMode ST_INIT_MODE
#define STATES_fmi3Terminate ST_STEP
#define STATES_fmi3Reset SL_ANY_STATE
#define STATES_fmi3GetFloat64 SL_READABLE
#define STATES_fmi3GetInt32 SL_READABLE
#define STATES_fmi3GetBoolean SL_READABLE
#define STATES_fmi3SetFloat64 SL_SETTABLE
#define STATES_fmi3SetInt32 SL_SETTABLE
#define STATES_fmi3SetBoolean SL_SETTABLE
#define STATES_fmi3DoStep ST_STEP
#define STATES_fmi3GetFMUState SL_ANY_STATE
#define STATES_fmi3SetFMUState SL_ANY_STATE
#define STATES_fmi3SerializedFMUStateSize SL_ANY_STATE
#define STATES_fmi3SerializeFMUState SL_ANY_STATE
#define STATES_fmi3DeserializeFMUState SL_ANY_STATE
/* Types without variables: every reference is unknown, in any state. */
#define STATES_NO_VARIABLES SL_ANY_STATE

typedef struct {
    Slave *slave;
    fmi3InstanceEnvironment environment;
    fmi3LogMessageCallback log_message;
} Component;

#define SLAVE(instance) ((instance) ? ((Component *)(instance))->slave : NULL)

static void fmi3_logger(void *environment, const char *instance, SlStatus status, const char *category,
                        const char *message) {
    const Component *c = (const Component *)environment;
    (void)instance;
    c->log_message(c->environment, (fmi3Status)status, category, message);
}

static fmi3Status refuse(fmi3Instance instance, const char *why) {
    if (instance) sl_log(SLAVE(instance), SL_ERROR, "logStatusError", "%s", why);
    return fmi3Error;
}

/* FMI 3 passes the number of values beside the number of value references; all our
 * variables are scalars, so the two must agree. */
static int scalar_counts(fmi3Instance instance, const char *function, size_t nvr, size_t n_values) {
    if (nvr == n_values) return 1;
    sl_log(SLAVE(instance), SL_ERROR, "logStatusError",
           "%s: nValues = %u differs from nValueReferences = %u (every variable is a scalar)", function,
           (unsigned)n_values, (unsigned)nvr);
    return 0;
}

const char *fmi3GetVersion(void) { return fmi3Version; }

fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean loggingOn, size_t nCategories,
                               const fmi3String categories[]) {
    Slave *s = SLAVE(instance);
    if (!SL_ALLOWED(s, fmi3SetDebugLogging)) return fmi3Error;
    if (sl_bad_pointer(s, "fmi3SetDebugLogging", "categories", categories, nCategories)) return fmi3Error;
    sl_set_logging(s, loggingOn);
    return fmi3OK;
}

fmi3Instance fmi3InstantiateCoSimulation(fmi3String instanceName, fmi3String instantiationToken,
                                         fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                         fmi3Boolean eventModeUsed, fmi3Boolean earlyReturnAllowed,
                                         const fmi3ValueReference requiredIntermediateVariables[],
                                         size_t nRequiredIntermediateVariables,
                                         fmi3InstanceEnvironment instanceEnvironment,
                                         fmi3LogMessageCallback logMessage,
                                         fmi3IntermediateUpdateCallback intermediateUpdate) {
    Component *c;
    const char *resources = resourcePath && resourcePath[0] ? resourcePath : NULL;
    (void)visible, (void)earlyReturnAllowed, (void)requiredIntermediateVariables;
    (void)intermediateUpdate;
    if (!logMessage) return NULL;
    if (!instanceName || !instanceName[0]) {
        logMessage(instanceEnvironment, fmi3Error, "logStatusError", "fmi3InstantiateCoSimulation: missing name");
        return NULL;
    }
    if (!instantiationToken || strcmp(instantiationToken, FMU_GUID) != 0) {
        char message[96 + FMU_GUID_SIZE]; /* logMessage takes a message, not a format */
        snprintf(message, sizeof message,
                 "fmi3InstantiateCoSimulation: instantiationToken does not match this binary (expected %s)", FMU_GUID);
        logMessage(instanceEnvironment, fmi3Error, "logStatusError", message);
        return NULL;
    }
    if (eventModeUsed || nRequiredIntermediateVariables > 0) {
        logMessage(instanceEnvironment, fmi3Error, "logStatusError",
                   "fmi3InstantiateCoSimulation: hasEventMode is false and no intermediate variables exist");
        return NULL;
    }
    if (FMU_NEEDS_RESOURCES && !resources) {
        logMessage(instanceEnvironment, fmi3Error, "logStatusError",
                   "fmi3InstantiateCoSimulation: resourcePath is missing: " FMU_MODEL_IDENTIFIER
                   " reads its resources/ and needs the path of that directory");
        return NULL;
    }
    c = (Component *)calloc(1, sizeof(Component));
    if (!c) return NULL;
    c->environment = instanceEnvironment;
    c->log_message = logMessage;
    c->slave = sl_new(instanceName, resources, fmi3_logger, c, loggingOn);
    if (!c->slave) {
        free(c);
        return NULL;
    }
    return c;
}

fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName, fmi3String instantiationToken,
                                          fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                          fmi3InstanceEnvironment instanceEnvironment,
                                          fmi3LogMessageCallback logMessage) {
    (void)instantiationToken, (void)resourcePath, (void)visible, (void)loggingOn;
    if (logMessage)
        logMessage(instanceEnvironment, fmi3Error, "logStatusError",
                   "fmi3InstantiateModelExchange: " FMU_MODEL_IDENTIFIER " is a Co-Simulation FMU only");
    (void)instanceName;
    return NULL;
}

fmi3Instance fmi3InstantiateScheduledExecution(fmi3String instanceName, fmi3String instantiationToken,
                                               fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                               fmi3InstanceEnvironment instanceEnvironment,
                                               fmi3LogMessageCallback logMessage, fmi3ClockUpdateCallback clockUpdate,
                                               fmi3LockPreemptionCallback lockPreemption,
                                               fmi3UnlockPreemptionCallback unlockPreemption) {
    (void)instanceName, (void)instantiationToken, (void)resourcePath, (void)visible, (void)loggingOn;
    (void)clockUpdate, (void)lockPreemption, (void)unlockPreemption;
    if (logMessage)
        logMessage(instanceEnvironment, fmi3Error, "logStatusError",
                   "fmi3InstantiateScheduledExecution: " FMU_MODEL_IDENTIFIER " is a Co-Simulation FMU only");
    return NULL;
}

void fmi3FreeInstance(fmi3Instance instance) {
    if (!instance) return;
    sl_free(SLAVE(instance));
    free(instance);
}

fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean toleranceDefined, fmi3Float64 tolerance,
                                       fmi3Float64 startTime, fmi3Boolean stopTimeDefined, fmi3Float64 stopTime) {
    Slave *s = SLAVE(instance);
    (void)toleranceDefined, (void)tolerance;
    if (!SL_ALLOWED(s, fmi3EnterInitializationMode)) return fmi3Error;
    if (sl_setup(s, "fmi3EnterInitializationMode", startTime, stopTimeDefined, stopTime) != SL_OK) return fmi3Error;
    return (fmi3Status)sl_enter_initialization(s);
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance instance) {
    Slave *s = SLAVE(instance);
    if (!SL_ALLOWED(s, fmi3ExitInitializationMode)) return fmi3Error;
    return (fmi3Status)sl_exit_initialization(s, "fmi3ExitInitializationMode");
}

fmi3Status fmi3EnterEventMode(fmi3Instance instance) { return refuse(instance, "fmi3EnterEventMode: no event mode"); }

fmi3Status fmi3Terminate(fmi3Instance instance) {
    Slave *s = SLAVE(instance);
    if (!SL_ALLOWED(s, fmi3Terminate)) return fmi3Error;
    return (fmi3Status)sl_terminate(s);
}

fmi3Status fmi3Reset(fmi3Instance instance) {
    Slave *s = SLAVE(instance);
    if (!SL_ALLOWED(s, fmi3Reset)) return fmi3Error;
    return (fmi3Status)sl_reset(s);
}

/* ---- Variables. */

fmi3Status fmi3GetFloat64(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, fmi3Float64 values[],
                          size_t nValues) {
    Slave *s = SLAVE(instance);
    size_t i;
    if (!SL_ALLOWED(s, fmi3GetFloat64) || !scalar_counts(instance, "fmi3GetFloat64", nvr, nValues)) return fmi3Error;
    if (sl_bad_pointer(s, "fmi3GetFloat64", "vr", vr, nvr) || sl_bad_pointer(s, "fmi3GetFloat64", "values", values, nvr))
        return fmi3Error;
    for (i = 0; i < nvr; i++) { /* the independent variable is not in the slave's table */
        fmi3Status status = vr[i] == FMU_VR_TIME ? (values[i] = sl_time(s), fmi3OK)
                                                 : (fmi3Status)sl_get_real(s, "fmi3GetFloat64", &vr[i], 1, &values[i]);
        if (status != fmi3OK) return status;
    }
    return fmi3OK;
}

fmi3Status fmi3SetFloat64(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                          const fmi3Float64 values[], size_t nValues) {
    Slave *s = SLAVE(instance);
    if (!SL_ALLOWED(s, fmi3SetFloat64) || !scalar_counts(instance, "fmi3SetFloat64", nvr, nValues)) return fmi3Error;
    return (fmi3Status)sl_set_real(s, "fmi3SetFloat64", vr, nvr, values);
}

fmi3Status fmi3GetInt32(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, fmi3Int32 values[],
                        size_t nValues) {
    Slave *s = SLAVE(instance);
    if (!SL_ALLOWED(s, fmi3GetInt32) || !scalar_counts(instance, "fmi3GetInt32", nvr, nValues)) return fmi3Error;
    return (fmi3Status)sl_get_integer(s, "fmi3GetInt32", vr, nvr, values);
}

fmi3Status fmi3SetInt32(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, const fmi3Int32 values[],
                        size_t nValues) {
    Slave *s = SLAVE(instance);
    if (!SL_ALLOWED(s, fmi3SetInt32) || !scalar_counts(instance, "fmi3SetInt32", nvr, nValues)) return fmi3Error;
    return (fmi3Status)sl_set_integer(s, "fmi3SetInt32", vr, nvr, values);
}

/* Booleans are C bool in FMI 3 and int in the slave: one value at a time. */
fmi3Status fmi3GetBoolean(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, fmi3Boolean values[],
                          size_t nValues) {
    size_t i;
    Slave *s = SLAVE(instance);
    if (!SL_ALLOWED(s, fmi3GetBoolean) || !scalar_counts(instance, "fmi3GetBoolean", nvr, nValues)) return fmi3Error;
    if (sl_bad_pointer(s, "fmi3GetBoolean", "vr", vr, nvr) || sl_bad_pointer(s, "fmi3GetBoolean", "values", values, nvr))
        return fmi3Error;
    for (i = 0; i < nvr; i++) {
        int value;
        if (sl_get_boolean(s, "fmi3GetBoolean", &vr[i], 1, &value) != SL_OK) return fmi3Error;
        values[i] = value ? fmi3True : fmi3False;
    }
    return fmi3OK;
}

fmi3Status fmi3SetBoolean(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                          const fmi3Boolean values[], size_t nValues) {
    size_t i;
    Slave *s = SLAVE(instance);
    if (!SL_ALLOWED(s, fmi3SetBoolean) || !scalar_counts(instance, "fmi3SetBoolean", nvr, nValues)) return fmi3Error;
    if (sl_bad_pointer(s, "fmi3SetBoolean", "vr", vr, nvr) || sl_bad_pointer(s, "fmi3SetBoolean", "values", values, nvr))
        return fmi3Error;
    for (i = 0; i < nvr; i++) {
        int value = values[i] ? 1 : 0;
        if (sl_set_boolean(s, "fmi3SetBoolean", &vr[i], 1, &value) != SL_OK) return fmi3Error;
    }
    return fmi3OK;
}

/* Types the model has no variables of. */
#define NO_VARIABLES(name, values_type, label)                                                              \
    fmi3Status name(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, values_type values[],        \
                    size_t nValues) {                                                                             \
        Slave *s = SLAVE(instance);                                                                               \
        (void)values, (void)nValues;                                                                              \
        if (!sl_allowed(s, #name, STATES_NO_VARIABLES)) return fmi3Error;                                         \
        return (fmi3Status)sl_no_variables(s, #name, vr, nvr, label);                                             \
    }
NO_VARIABLES(fmi3GetFloat32, fmi3Float32, "Float32")
NO_VARIABLES(fmi3GetInt8, fmi3Int8, "Int8")
NO_VARIABLES(fmi3GetUInt8, fmi3UInt8, "UInt8")
NO_VARIABLES(fmi3GetInt16, fmi3Int16, "Int16")
NO_VARIABLES(fmi3GetUInt16, fmi3UInt16, "UInt16")
NO_VARIABLES(fmi3GetUInt32, fmi3UInt32, "UInt32")
NO_VARIABLES(fmi3GetInt64, fmi3Int64, "Int64")
NO_VARIABLES(fmi3GetUInt64, fmi3UInt64, "UInt64")
NO_VARIABLES(fmi3GetString, fmi3String, "String")
NO_VARIABLES(fmi3SetFloat32, const fmi3Float32, "Float32")
NO_VARIABLES(fmi3SetInt8, const fmi3Int8, "Int8")
NO_VARIABLES(fmi3SetUInt8, const fmi3UInt8, "UInt8")
NO_VARIABLES(fmi3SetInt16, const fmi3Int16, "Int16")
NO_VARIABLES(fmi3SetUInt16, const fmi3UInt16, "UInt16")
NO_VARIABLES(fmi3SetUInt32, const fmi3UInt32, "UInt32")
NO_VARIABLES(fmi3SetInt64, const fmi3Int64, "Int64")
NO_VARIABLES(fmi3SetUInt64, const fmi3UInt64, "UInt64")
NO_VARIABLES(fmi3SetString, const fmi3String, "String")

fmi3Status fmi3GetBinary(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, size_t valueSizes[],
                         fmi3Binary values[], size_t nValues) {
    (void)valueSizes, (void)values, (void)nValues;
    if (!sl_allowed(SLAVE(instance), "fmi3GetBinary", STATES_NO_VARIABLES)) return fmi3Error;
    return (fmi3Status)sl_no_variables(SLAVE(instance), "fmi3GetBinary", vr, nvr, "Binary");
}

fmi3Status fmi3SetBinary(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, const size_t valueSizes[],
                         const fmi3Binary values[], size_t nValues) {
    (void)valueSizes, (void)values, (void)nValues;
    if (!sl_allowed(SLAVE(instance), "fmi3SetBinary", STATES_NO_VARIABLES)) return fmi3Error;
    return (fmi3Status)sl_no_variables(SLAVE(instance), "fmi3SetBinary", vr, nvr, "Binary");
}

fmi3Status fmi3GetClock(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, fmi3Clock values[]) {
    (void)values;
    if (!sl_allowed(SLAVE(instance), "fmi3GetClock", STATES_NO_VARIABLES)) return fmi3Error;
    return (fmi3Status)sl_no_variables(SLAVE(instance), "fmi3GetClock", vr, nvr, "Clock");
}

fmi3Status fmi3SetClock(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, const fmi3Clock values[]) {
    (void)values;
    if (!sl_allowed(SLAVE(instance), "fmi3SetClock", STATES_NO_VARIABLES)) return fmi3Error;
    return (fmi3Status)sl_no_variables(SLAVE(instance), "fmi3SetClock", vr, nvr, "Clock");
}

fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance instance, fmi3ValueReference valueReference,
                                               size_t *nDependencies) {
    (void)valueReference, (void)nDependencies;
    return refuse(instance, "fmi3GetNumberOfVariableDependencies: providesPerElementDependencies is false");
}

fmi3Status fmi3GetVariableDependencies(fmi3Instance instance, fmi3ValueReference dependent,
                                       size_t elementIndicesOfDependent[], fmi3ValueReference independents[],
                                       size_t elementIndicesOfIndependents[], fmi3DependencyKind dependencyKinds[],
                                       size_t nDependencies) {
    (void)dependent, (void)elementIndicesOfDependent, (void)independents, (void)elementIndicesOfIndependents;
    (void)dependencyKinds, (void)nDependencies;
    return refuse(instance, "fmi3GetVariableDependencies: providesPerElementDependencies is false");
}

/* ---- FMU states. */

fmi3Status fmi3GetFMUState(fmi3Instance instance, fmi3FMUState *FMUState) {
    Slave *s = SLAVE(instance);
    if (!SL_ALLOWED(s, fmi3GetFMUState)) return fmi3Error;
    return (fmi3Status)sl_state_get(s, "fmi3GetFMUState", (SlaveState **)FMUState);
}

fmi3Status fmi3SetFMUState(fmi3Instance instance, fmi3FMUState FMUState) {
    Slave *s = SLAVE(instance);
    if (!SL_ALLOWED(s, fmi3SetFMUState)) return fmi3Error;
    return (fmi3Status)sl_state_set(s, "fmi3SetFMUState", (const SlaveState *)FMUState);
}

fmi3Status fmi3FreeFMUState(fmi3Instance instance, fmi3FMUState *FMUState) {
    if (!instance) return fmi3Error;
    if (!FMUState) return fmi3OK;
    sl_state_free((SlaveState *)*FMUState);
    *FMUState = NULL;
    return fmi3OK;
}

fmi3Status fmi3SerializedFMUStateSize(fmi3Instance instance, fmi3FMUState FMUState, size_t *size) {
    Slave *s = SLAVE(instance);
    if (!SL_ALLOWED(s, fmi3SerializedFMUStateSize)) return fmi3Error;
    return (fmi3Status)sl_state_size(s, "fmi3SerializedFMUStateSize", (const SlaveState *)FMUState,
                                     size);
}

fmi3Status fmi3SerializeFMUState(fmi3Instance instance, fmi3FMUState FMUState, fmi3Byte serializedState[],
                                 size_t size) {
    Slave *s = SLAVE(instance);
    if (!SL_ALLOWED(s, fmi3SerializeFMUState)) return fmi3Error;
    return (fmi3Status)sl_state_serialize(s, "fmi3SerializeFMUState", (const SlaveState *)FMUState,
                                          serializedState, size);
}

fmi3Status fmi3DeserializeFMUState(fmi3Instance instance, const fmi3Byte serializedState[], size_t size,
                                   fmi3FMUState *FMUState) {
    Slave *s = SLAVE(instance);
    if (!SL_ALLOWED(s, fmi3DeserializeFMUState)) return fmi3Error;
    return (fmi3Status)sl_state_deserialize(s, "fmi3DeserializeFMUState", serializedState, size,
                                            (SlaveState **)FMUState);
}

/* ---- Stepping. */

fmi3Status fmi3EnterStepMode(fmi3Instance instance) {
    return refuse(instance, "fmi3EnterStepMode: only for FMUs with event mode (hasEventMode is false)");
}

fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 currentCommunicationPoint,
                      fmi3Float64 communicationStepSize, fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                      fmi3Boolean *eventHandlingNeeded, fmi3Boolean *terminateSimulation, fmi3Boolean *earlyReturn,
                      fmi3Float64 *lastSuccessfulTime) {
    Slave *s = SLAVE(instance);
    SlStatus status;
    (void)noSetFMUStatePriorToCurrentPoint;
    if (!instance) return fmi3Error;
    status = SL_ALLOWED(s, fmi3DoStep) ? sl_do_step(s, "fmi3DoStep", currentCommunicationPoint, communicationStepSize)
                                       : SL_ERROR;
    if (eventHandlingNeeded) *eventHandlingNeeded = fmi3False;
    if (terminateSimulation) *terminateSimulation = fmi3False;
    if (earlyReturn) *earlyReturn = fmi3False;
    if (lastSuccessfulTime) *lastSuccessfulTime = sl_time(s);
    return (fmi3Status)status;
}

/* ---- Not provided: each logs why and returns fmi3Error. */

fmi3Status fmi3GetOutputDerivatives(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                    const fmi3Int32 orders[], fmi3Float64 values[], size_t nValues) {
    (void)vr, (void)nvr, (void)orders, (void)values, (void)nValues;
    return refuse(instance, "fmi3GetOutputDerivatives: maxOutputDerivativeOrder is 0");
}

fmi3Status fmi3GetDirectionalDerivative(fmi3Instance instance, const fmi3ValueReference unknowns[], size_t nUnknowns,
                                        const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[],
                                        size_t nSeed, fmi3Float64 sensitivity[], size_t nSensitivity) {
    (void)unknowns, (void)nUnknowns, (void)knowns, (void)nKnowns, (void)seed, (void)nSeed, (void)sensitivity;
    (void)nSensitivity;
    return refuse(instance, "fmi3GetDirectionalDerivative: not provided by this FMU");
}

fmi3Status fmi3GetAdjointDerivative(fmi3Instance instance, const fmi3ValueReference unknowns[], size_t nUnknowns,
                                    const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[],
                                    size_t nSeed, fmi3Float64 sensitivity[], size_t nSensitivity) {
    (void)unknowns, (void)nUnknowns, (void)knowns, (void)nKnowns, (void)seed, (void)nSeed, (void)sensitivity;
    (void)nSensitivity;
    return refuse(instance, "fmi3GetAdjointDerivative: not provided by this FMU");
}

fmi3Status fmi3EnterConfigurationMode(fmi3Instance instance) {
    return refuse(instance, "fmi3EnterConfigurationMode: the FMU has no structural parameters");
}

fmi3Status fmi3ExitConfigurationMode(fmi3Instance instance) {
    return refuse(instance, "fmi3ExitConfigurationMode: the FMU has no structural parameters");
}

#define NO_CLOCKS(call) return refuse(instance, call ": the FMU has no clocks")

fmi3Status fmi3GetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                  fmi3Float64 intervals[], fmi3IntervalQualifier qualifiers[]) {
    (void)vr, (void)nvr, (void)intervals, (void)qualifiers;
    NO_CLOCKS("fmi3GetIntervalDecimal");
}
fmi3Status fmi3GetIntervalFraction(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                   fmi3UInt64 counters[], fmi3UInt64 resolutions[], fmi3IntervalQualifier qualifiers[]) {
    (void)vr, (void)nvr, (void)counters, (void)resolutions, (void)qualifiers;
    NO_CLOCKS("fmi3GetIntervalFraction");
}
fmi3Status fmi3GetShiftDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, fmi3Float64 shifts[]) {
    (void)vr, (void)nvr, (void)shifts;
    NO_CLOCKS("fmi3GetShiftDecimal");
}
fmi3Status fmi3GetShiftFraction(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                fmi3UInt64 counters[], fmi3UInt64 resolutions[]) {
    (void)vr, (void)nvr, (void)counters, (void)resolutions;
    NO_CLOCKS("fmi3GetShiftFraction");
}
fmi3Status fmi3SetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                  const fmi3Float64 intervals[]) {
    (void)vr, (void)nvr, (void)intervals;
    NO_CLOCKS("fmi3SetIntervalDecimal");
}
fmi3Status fmi3SetIntervalFraction(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                   const fmi3UInt64 counters[], const fmi3UInt64 resolutions[]) {
    (void)vr, (void)nvr, (void)counters, (void)resolutions;
    NO_CLOCKS("fmi3SetIntervalFraction");
}
fmi3Status fmi3SetShiftDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                               const fmi3Float64 shifts[]) {
    (void)vr, (void)nvr, (void)shifts;
    NO_CLOCKS("fmi3SetShiftDecimal");
}
fmi3Status fmi3SetShiftFraction(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                const fmi3UInt64 counters[], const fmi3UInt64 resolutions[]) {
    (void)vr, (void)nvr, (void)counters, (void)resolutions;
    NO_CLOCKS("fmi3SetShiftFraction");
}
fmi3Status fmi3ActivateModelPartition(fmi3Instance instance, fmi3ValueReference clockReference,
                                      fmi3Float64 activationTime) {
    (void)clockReference, (void)activationTime;
    NO_CLOCKS("fmi3ActivateModelPartition");
}

fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance instance) {
    return refuse(instance, "fmi3EvaluateDiscreteStates: no event mode");
}

fmi3Status fmi3UpdateDiscreteStates(fmi3Instance instance, fmi3Boolean *discreteStatesNeedUpdate,
                                    fmi3Boolean *terminateSimulation, fmi3Boolean *nominalsOfContinuousStatesChanged,
                                    fmi3Boolean *valuesOfContinuousStatesChanged, fmi3Boolean *nextEventTimeDefined,
                                    fmi3Float64 *nextEventTime) {
    (void)discreteStatesNeedUpdate, (void)terminateSimulation, (void)nominalsOfContinuousStatesChanged;
    (void)valuesOfContinuousStatesChanged, (void)nextEventTimeDefined, (void)nextEventTime;
    return refuse(instance, "fmi3UpdateDiscreteStates: no event mode");
}

/* ---- Model Exchange entry points: Co-Simulation only. */

#define NOT_ME(call) return refuse(instance, call ": " FMU_MODEL_IDENTIFIER " is a Co-Simulation FMU only")

fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance instance) { NOT_ME("fmi3EnterContinuousTimeMode"); }
fmi3Status fmi3CompletedIntegratorStep(fmi3Instance instance, fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi3Boolean *enterEventMode, fmi3Boolean *terminateSimulation) {
    (void)noSetFMUStatePriorToCurrentPoint, (void)enterEventMode, (void)terminateSimulation;
    NOT_ME("fmi3CompletedIntegratorStep");
}
fmi3Status fmi3SetTime(fmi3Instance instance, fmi3Float64 time) {
    (void)time;
    NOT_ME("fmi3SetTime");
}
fmi3Status fmi3SetContinuousStates(fmi3Instance instance, const fmi3Float64 continuousStates[],
                                   size_t nContinuousStates) {
    (void)continuousStates, (void)nContinuousStates;
    NOT_ME("fmi3SetContinuousStates");
}
fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance instance, fmi3Float64 derivatives[],
                                             size_t nContinuousStates) {
    (void)derivatives, (void)nContinuousStates;
    NOT_ME("fmi3GetContinuousStateDerivatives");
}
fmi3Status fmi3GetEventIndicators(fmi3Instance instance, fmi3Float64 eventIndicators[], size_t nEventIndicators) {
    (void)eventIndicators, (void)nEventIndicators;
    NOT_ME("fmi3GetEventIndicators");
}
fmi3Status fmi3GetContinuousStates(fmi3Instance instance, fmi3Float64 continuousStates[], size_t nContinuousStates) {
    (void)continuousStates, (void)nContinuousStates;
    NOT_ME("fmi3GetContinuousStates");
}
fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance instance, fmi3Float64 nominals[],
                                             size_t nContinuousStates) {
    (void)nominals, (void)nContinuousStates;
    NOT_ME("fmi3GetNominalsOfContinuousStates");
}
fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance instance, size_t *nEventIndicators) {
    (void)nEventIndicators;
    NOT_ME("fmi3GetNumberOfEventIndicators");
}
fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance instance, size_t *nContinuousStates) {
    (void)nContinuousStates;
    NOT_ME("fmi3GetNumberOfContinuousStates");
}
