/* FMI 2.0 Co-Simulation entry points: argument translation onto slave.c.
 *
 * This file is the whole FMU: the one source file to compile (with the FMI 2 headers and
 * this directory on the include path; C99, no library beyond the C library). It includes
 * the model and the slave, whose functions are all static, so the binary exports the
 * fmi2 functions only, and FMUs linked into one program (with FMI2_FUNCTION_PREFIX)
 * cannot clash. The variant data (GUID, state fingerprint, start values) come in through
 * model_variables.h as static data; the project's own build compiles them apart, hidden
 * (FMU_VARIANT_DATA_EXTERN, see model_variables.h), so that this unit's object serves
 * every set of start values and resources. */
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

#include "model_variables.h"
#if FMU_INPUT_DERIVATIVES
#define SL_WITH_INPUT_DERIVATIVES /* fmi2SetRealInputDerivatives (canInterpolateInputs) */
#endif
#include "model.c"
#include "slave.c"
#include "slave_state.c"

/* The states in which each function may be called (FMI 2.0.x section 4.2.4, the calling
 * sequence table), checked first in each entry point through SL_ALLOWED. Functions that
 * refuse in every state, and fmi2Instantiate, fmi2FreeInstance and fmi2FreeFMUstate,
 * have none. */
#define STATES_fmi2SetDebugLogging SL_ANY_STATE
#define STATES_fmi2SetupExperiment ST_INSTANTIATED
#define STATES_fmi2EnterInitializationMode ST_INSTANTIATED
#define STATES_fmi2ExitInitializationMode ST_INIT_MODE
#define STATES_fmi2Terminate ST_STEP
#define STATES_fmi2Reset SL_ANY_STATE
#define STATES_fmi2GetReal SL_READABLE
#define STATES_fmi2GetInteger SL_READABLE
#define STATES_fmi2GetBoolean SL_READABLE
#define STATES_fmi2GetString SL_ANY_STATE /* no String variables: every reference is unknown */
#define STATES_fmi2SetReal SL_SETTABLE
#define STATES_fmi2SetInteger SL_SETTABLE
#define STATES_fmi2SetBoolean SL_SETTABLE
#define STATES_fmi2SetString SL_ANY_STATE
#define STATES_fmi2SetRealInputDerivatives SL_SETTABLE
#define STATES_fmi2DoStep ST_STEP
#define STATES_fmi2GetStatus SL_STEPPED
#define STATES_fmi2GetRealStatus SL_STEPPED
#define STATES_fmi2GetBooleanStatus SL_STEPPED
#define STATES_fmi2GetFMUstate SL_ANY_STATE
#define STATES_fmi2SetFMUstate SL_ANY_STATE
#define STATES_fmi2SerializedFMUstateSize SL_ANY_STATE
#define STATES_fmi2SerializeFMUstate SL_ANY_STATE
#define STATES_fmi2DeSerializeFMUstate SL_ANY_STATE

typedef struct {
    Slave *slave;
    fmi2CallbackFunctions callbacks;
} Component;

#define SLAVE(component) ((component) ? ((Component *)(component))->slave : NULL)

/* The FMI 2 logger takes a printf format: escape the '%' of the finished message. */
static void fmi2_logger(void *environment, const char *instance, SlStatus status, const char *category,
                        const char *message) {
    const fmi2CallbackFunctions *cb = (const fmi2CallbackFunctions *)environment;
    char escaped[2048];
    size_t i, k = 0;
    for (i = 0; message[i] && k + 2 < sizeof escaped; i++) {
        if (message[i] == '%') escaped[k++] = '%';
        escaped[k++] = message[i];
    }
    escaped[k] = 0;
    cb->logger(cb->componentEnvironment, instance, (fmi2Status)status, category, escaped);
}

static int hex_digit(char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
}

/* The local path a file: URI names (FMI 2.0 section 2.1.5, fmuResourceLocation: file:///dir,
 * file://localhost/dir or file:/dir, percent-decoded) into out; 0 on success, 1 if it is no
 * such URI (another host, a relative path, an encoded NUL) or does not fit. */
static int path_of_file_uri(const char *uri, char *out, size_t size) {
    const char *p;
    size_t n = 0;
    if (!uri || strncmp(uri, "file:", 5) != 0) return 1;
    p = uri + 5;
    if (strncmp(p, "///", 3) == 0) p += 2;
    else if (strncmp(p, "//localhost/", 12) == 0) p += 11;
    if (*p != '/') return 1; /* another host, or a relative path */
    for (; *p; p++) {
        int c = (unsigned char)*p;
        if (c == '%') {
            int high = hex_digit(p[1]), low = high < 0 ? -1 : hex_digit(p[2]);
            if (low < 0 || (high == 0 && low == 0)) return 1;
            c = 16 * high + low;
            p += 2;
        }
        if (n + 1 >= size) return 1;
        out[n++] = (char)c;
    }
    out[n] = 0;
    return 0;
}

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn) {
    Component *c;
    char resources[4096];
    int have_resources;
    (void)visible;
    if (!functions || !functions->logger) return NULL;
    if (!instanceName || !instanceName[0]) {
        functions->logger(functions->componentEnvironment, "?", fmi2Error, "logStatusError",
                          "fmi2Instantiate: missing instance name");
        return NULL;
    }
    if (fmuType != fmi2CoSimulation) {
        functions->logger(functions->componentEnvironment, instanceName, fmi2Error, "logStatusError",
                          "fmi2Instantiate: " FMU_MODEL_IDENTIFIER " supports Co-Simulation only");
        return NULL;
    }
    if (!fmuGUID || strcmp(fmuGUID, FMU_GUID) != 0) {
        functions->logger(functions->componentEnvironment, instanceName, fmi2Error, "logStatusError",
                          "fmi2Instantiate: GUID does not match this binary (expected %s)", FMU_GUID);
        return NULL;
    }
    have_resources = path_of_file_uri(fmuResourceLocation, resources, sizeof resources) == 0;
    if (FMU_NEEDS_RESOURCES && !have_resources) {
        functions->logger(functions->componentEnvironment, instanceName, fmi2Error, "logStatusError",
                          "fmi2Instantiate: fmuResourceLocation = '%s' is not a file: URI of a local directory; "
                          FMU_MODEL_IDENTIFIER " reads its resources/ there",
                          fmuResourceLocation ? fmuResourceLocation : "(null)");
        return NULL;
    }
    c = (Component *)calloc(1, sizeof(Component));
    if (!c) return NULL;
    c->callbacks = *functions;
    c->slave = sl_new(instanceName, have_resources ? resources : NULL, fmi2_logger, &c->callbacks, loggingOn);
    if (!c->slave) {
        free(c);
        return NULL;
    }
    return c;
}

void fmi2FreeInstance(fmi2Component component) {
    if (!component) return;
    sl_free(SLAVE(component));
    free(component);
}

fmi2Status fmi2SetDebugLogging(fmi2Component component, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[]) {
    Slave *s = SLAVE(component);
    if (!SL_ALLOWED(s, fmi2SetDebugLogging)) return fmi2Error;
    if (sl_bad_pointer(s, "fmi2SetDebugLogging", "categories", categories, nCategories)) return fmi2Error;
    sl_set_logging(s, loggingOn);
    return fmi2OK;
}

fmi2Status fmi2SetupExperiment(fmi2Component component, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
    Slave *s = SLAVE(component);
    (void)toleranceDefined;
    (void)tolerance;
    if (!SL_ALLOWED(s, fmi2SetupExperiment)) return fmi2Error;
    return (fmi2Status)sl_setup(s, "fmi2SetupExperiment", startTime, stopTimeDefined, stopTime);
}

fmi2Status fmi2EnterInitializationMode(fmi2Component component) {
    Slave *s = SLAVE(component);
    if (!SL_ALLOWED(s, fmi2EnterInitializationMode)) return fmi2Error;
    return (fmi2Status)sl_enter_initialization(s);
}

fmi2Status fmi2ExitInitializationMode(fmi2Component component) {
    Slave *s = SLAVE(component);
    if (!SL_ALLOWED(s, fmi2ExitInitializationMode)) return fmi2Error;
    return (fmi2Status)sl_exit_initialization(s, "fmi2ExitInitializationMode");
}

fmi2Status fmi2Terminate(fmi2Component component) {
    Slave *s = SLAVE(component);
    if (!SL_ALLOWED(s, fmi2Terminate)) return fmi2Error;
    return (fmi2Status)sl_terminate(s);
}

fmi2Status fmi2Reset(fmi2Component component) {
    Slave *s = SLAVE(component);
    if (!SL_ALLOWED(s, fmi2Reset)) return fmi2Error;
    return (fmi2Status)sl_reset(s);
}

/* ---- Variables. */

fmi2Status fmi2GetReal(fmi2Component component, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
    Slave *s = SLAVE(component);
    if (!SL_ALLOWED(s, fmi2GetReal)) return fmi2Error;
    return (fmi2Status)sl_get_real(s, "fmi2GetReal", vr, nvr, value);
}

fmi2Status fmi2GetInteger(fmi2Component component, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[]) {
    Slave *s = SLAVE(component);
    if (!SL_ALLOWED(s, fmi2GetInteger)) return fmi2Error;
    return (fmi2Status)sl_get_integer(s, "fmi2GetInteger", vr, nvr, value);
}

fmi2Status fmi2GetBoolean(fmi2Component component, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[]) {
    Slave *s = SLAVE(component);
    if (!SL_ALLOWED(s, fmi2GetBoolean)) return fmi2Error;
    return (fmi2Status)sl_get_boolean(s, "fmi2GetBoolean", vr, nvr, value);
}

fmi2Status fmi2GetString(fmi2Component component, const fmi2ValueReference vr[], size_t nvr, fmi2String value[]) {
    Slave *s = SLAVE(component);
    (void)value;
    if (!SL_ALLOWED(s, fmi2GetString)) return fmi2Error;
    return (fmi2Status)sl_no_variables(s, "fmi2GetString", vr, nvr, "string");
}

fmi2Status fmi2SetReal(fmi2Component component, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) {
    Slave *s = SLAVE(component);
    if (!SL_ALLOWED(s, fmi2SetReal)) return fmi2Error;
    return (fmi2Status)sl_set_real(s, "fmi2SetReal", vr, nvr, value);
}

fmi2Status fmi2SetInteger(fmi2Component component, const fmi2ValueReference vr[], size_t nvr,
                          const fmi2Integer value[]) {
    Slave *s = SLAVE(component);
    if (!SL_ALLOWED(s, fmi2SetInteger)) return fmi2Error;
    return (fmi2Status)sl_set_integer(s, "fmi2SetInteger", vr, nvr, value);
}

fmi2Status fmi2SetBoolean(fmi2Component component, const fmi2ValueReference vr[], size_t nvr,
                          const fmi2Boolean value[]) {
    Slave *s = SLAVE(component);
    if (!SL_ALLOWED(s, fmi2SetBoolean)) return fmi2Error;
    return (fmi2Status)sl_set_boolean(s, "fmi2SetBoolean", vr, nvr, value);
}

fmi2Status fmi2SetString(fmi2Component component, const fmi2ValueReference vr[], size_t nvr,
                         const fmi2String value[]) {
    Slave *s = SLAVE(component);
    (void)value;
    if (!SL_ALLOWED(s, fmi2SetString)) return fmi2Error;
    return (fmi2Status)sl_no_variables(s, "fmi2SetString", vr, nvr, "string");
}

/* Derivatives of Real inputs at the current communication point (canInterpolateInputs):
 * see slave.h for the polynomial and when it ends. */
fmi2Status fmi2SetRealInputDerivatives(fmi2Component component, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[]) {
    Slave *s = SLAVE(component);
    if (!SL_ALLOWED(s, fmi2SetRealInputDerivatives)) return fmi2Error;
#ifdef SL_WITH_INPUT_DERIVATIVES
    return (fmi2Status)sl_set_input_derivatives(s, "fmi2SetRealInputDerivatives", vr, nvr, order, value);
#else
    (void)vr, (void)nvr, (void)order, (void)value;
    sl_log(s, SL_ERROR, "logStatusError",
           "fmi2SetRealInputDerivatives: " FMU_MODEL_IDENTIFIER " samples its inputs and takes no derivatives "
           "(canInterpolateInputs = false)");
    return fmi2Error;
#endif
}

/* ---- Stepping. */

fmi2Status fmi2DoStep(fmi2Component component, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    Slave *s = SLAVE(component);
    (void)noSetFMUStatePriorToCurrentPoint;
    if (!SL_ALLOWED(s, fmi2DoStep)) return fmi2Error;
    return (fmi2Status)sl_do_step(s, "fmi2DoStep", currentCommunicationPoint, communicationStepSize);
}

/* ---- Not provided: each logs why and returns fmi2Error. */

static fmi2Status refuse(fmi2Component component, const char *why) {
    if (component) sl_log(SLAVE(component), SL_ERROR, "logStatusError", "%s", why);
    return fmi2Error;
}

fmi2Status fmi2CancelStep(fmi2Component component) {
    return refuse(component, "fmi2CancelStep: doStep is synchronous; there is nothing to cancel");
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component component, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[]) {
    (void)vr, (void)nvr, (void)order, (void)value;
    return refuse(component, "fmi2GetRealOutputDerivatives: maxOutputDerivativeOrder is 0");
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component component, const fmi2ValueReference vUnknown_ref[],
                                        size_t nUnknown, const fmi2ValueReference vKnown_ref[], size_t nKnown,
                                        const fmi2Real dvKnown[], fmi2Real dvUnknown[]) {
    (void)vUnknown_ref, (void)nUnknown, (void)vKnown_ref, (void)nKnown, (void)dvKnown, (void)dvUnknown;
    return refuse(component, "fmi2GetDirectionalDerivative: not provided by this FMU");
}

fmi2Status fmi2GetStatus(fmi2Component component, const fmi2StatusKind kind, fmi2Status *value) {
    Slave *s = SLAVE(component);
    if (!SL_ALLOWED(s, fmi2GetStatus)) return fmi2Error;
    if (kind == fmi2DoStepStatus && value) {
        *value = fmi2OK;
        return fmi2OK;
    }
    return refuse(component, "fmi2GetStatus: this status kind is not provided");
}

fmi2Status fmi2GetRealStatus(fmi2Component component, const fmi2StatusKind kind, fmi2Real *value) {
    Slave *s = SLAVE(component);
    if (!SL_ALLOWED(s, fmi2GetRealStatus)) return fmi2Error;
    if (kind == fmi2LastSuccessfulTime && value) {
        *value = sl_time(s);
        return fmi2OK;
    }
    return refuse(component, "fmi2GetRealStatus: this status kind is not provided");
}

fmi2Status fmi2GetIntegerStatus(fmi2Component component, const fmi2StatusKind kind, fmi2Integer *value) {
    (void)kind, (void)value;
    return refuse(component, "fmi2GetIntegerStatus: no integer status is provided");
}

fmi2Status fmi2GetBooleanStatus(fmi2Component component, const fmi2StatusKind kind, fmi2Boolean *value) {
    Slave *s = SLAVE(component);
    if (!SL_ALLOWED(s, fmi2GetBooleanStatus)) return fmi2Error;
    if (kind == fmi2Terminated && value) {
        *value = fmi2False; /* the model never asks to stop */
        return fmi2OK;
    }
    return refuse(component, "fmi2GetBooleanStatus: this status kind is not provided");
}

fmi2Status fmi2GetStringStatus(fmi2Component component, const fmi2StatusKind kind, fmi2String *value) {
    (void)kind, (void)value;
    return refuse(component, "fmi2GetStringStatus: no string status is provided");
}

/* ---- FMU states. */

fmi2Status fmi2GetFMUstate(fmi2Component component, fmi2FMUstate *FMUstate) {
    Slave *s = SLAVE(component);
    if (!SL_ALLOWED(s, fmi2GetFMUstate)) return fmi2Error;
    return (fmi2Status)sl_state_get(s, "fmi2GetFMUstate", (SlaveState **)FMUstate);
}

fmi2Status fmi2SetFMUstate(fmi2Component component, fmi2FMUstate FMUstate) {
    Slave *s = SLAVE(component);
    if (!SL_ALLOWED(s, fmi2SetFMUstate)) return fmi2Error;
    return (fmi2Status)sl_state_set(s, "fmi2SetFMUstate", (const SlaveState *)FMUstate);
}

fmi2Status fmi2FreeFMUstate(fmi2Component component, fmi2FMUstate *FMUstate) {
    if (!component) return fmi2Error;
    if (!FMUstate) return fmi2OK;
    sl_state_free((SlaveState *)*FMUstate);
    *FMUstate = NULL;
    return fmi2OK;
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component component, fmi2FMUstate FMUstate, size_t *size) {
    Slave *s = SLAVE(component);
    if (!SL_ALLOWED(s, fmi2SerializedFMUstateSize)) return fmi2Error;
    return (fmi2Status)sl_state_size(s, "fmi2SerializedFMUstateSize", (const SlaveState *)FMUstate,
                                     size);
}

fmi2Status fmi2SerializeFMUstate(fmi2Component component, fmi2FMUstate FMUstate, fmi2Byte serializedState[],
                                 size_t size) {
    Slave *s = SLAVE(component);
    if (!SL_ALLOWED(s, fmi2SerializeFMUstate)) return fmi2Error;
    return (fmi2Status)sl_state_serialize(s, "fmi2SerializeFMUstate", (const SlaveState *)FMUstate,
                                          (unsigned char *)serializedState, size);
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component component, const fmi2Byte serializedState[], size_t size,
                                   fmi2FMUstate *FMUstate) {
    Slave *s = SLAVE(component);
    if (!SL_ALLOWED(s, fmi2DeSerializeFMUstate)) return fmi2Error;
    return (fmi2Status)sl_state_deserialize(s, "fmi2DeSerializeFMUstate",
                                            (const unsigned char *)serializedState, size, (SlaveState **)FMUstate);
}

/* ---- Model Exchange entry points: not supported (Co-Simulation only), exported so that
 * importers resolving every fmi2 symbol load the library. */

#define NOT_ME(call) return refuse(component, call ": DrillString is a Co-Simulation FMU only")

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
