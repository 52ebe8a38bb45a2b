/*
 * FMI 2.0 Co-Simulation and Model Exchange binary that runs a pythonfmu `Fmi2Slave` object (docs/RUNTIME.md): the FMI 2.0
 * face of the Python FMU layer (pyfmu_layer.h). It translates FMI 2.0's arguments and statuses, and its
 * name table (API2) gives the layer FMI 2.0's words; the state machine, the slave's calls, the FMU state
 * and the values by type are the layer's, shared with fmi3_python.c, and so are the functions both
 * versions pass straight to it (pyfmu_calls.h).
 *
 * FMI 2.0 specifics here: fmuResourceLocation is a file URI; the GUID is checked against the model
 * description's guid; fmi2SetupExperiment reaches the slave's setup_experiment; a discarded step leaves
 * the instance in "step failed" (only reading, fmi2Terminate, fmi2Reset and fmi2SetFMUstate then);
 * fmi2GetRealStatus gives fmi2LastSuccessfulTime; fmi2Instantiate takes fmi2ModelExchange too (an FMU
 * whose model description has it), fmi2NewDiscreteStates fills fmi2EventInfo; the binary's messages go to the logger without the
 * instance name in their text (the logger has it); the slave checks value references and their types.
 */
#include <stdlib.h>

#include "fmi2Functions.h"
#include "pyfmu_resources.h"

#define PF_EXPORT FMI2_Export
#define PF_STATUS fmi2Status
#define PF_INSTANCE fmi2Component
#define PF_STATE fmi2FMUstate
#define PF_BYTE fmi2Byte
#define PF_VR fmi2ValueReference
#define PF_NAME(n2, n3) fmi2##n2
#define PF_TEXT(n2, n3) "fmi2" #n2
#define PF_N_VALUES_PARAM
#define PF_N_VALUES nvr
#define PF_FLOAT64 fmi2Real
#define PF_BOOL_T fmi2Boolean
#include "pyfmu_calls.h"

/* the messages' instance name is the logger's argument, not part of their text */
static void emit2(pf_instance *s, int status, const char *category, const char *message) {
    fmi2CallbackLogger logger = (fmi2CallbackLogger)s->logger;
    if (logger) logger(s->environment, s->name, (fmi2Status)status, category, "%s", message);
}

/* the get/set functions: <T>, its C type, how the layer converts it */
#define FMI2_CALLS(X) X(Real, fmi2Real, PF_F64) X(Integer, fmi2Integer, PF_I32) \
                      X(Boolean, fmi2Boolean, PF_BOOL_INT) X(String, fmi2String, PF_TEXT)
PF_DEFINE_CALLS(FMI2_CALLS)

static const pf_api API2 = {
    .version = 2, .version_name = "FMI 2.0", .emit = emit2,
    .resources = pf_resources_from_uri, .calls = CALLS, .n_calls = N_CALLS,
    .state_names = {"instantiated", "initialization mode", "step complete", "step failed", "terminated",
                    "fatal error", "event mode", "continuous-time mode"},
    .wrong_state = "%s is not allowed in state \"%s\" (FMI 2.0 %s state machine)",
    .instantiate_call = "fmi2Instantiate", .free_call = "fmi2FreeInstance", .do_step_call = "fmi2DoStep",
    .state_size_call = "fmi2SerializedFMUstateSize", .resources_argument = "fmuResourceLocation",
    .token_argument = "fmuGUID", .token_attribute = "guid",
    .token_patterns = {" guid=\"", "\tguid=\"", "\nguid=\"", NULL}, .token_mismatch = "",
    .state_argument = "FMUstate", .not_a_state_note = "", .not_freed_note = "",
    .state_magic = 0x464d4b53u,   /* "FMKS" */
    .prefix = 0, .typed = 0, .time_variable = 0, .step_failed_state = 1,
};

PF_SHARED_CALLS(PF_ENTRY)
PF_ME_CALLS(PF_ENTRY)
FMI2_CALLS(PF_VALUE_ENTRIES)

FMI2_Export const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
FMI2_Export const char *fmi2GetVersion(void) { return fmi2Version; }

FMI2_Export fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                                          fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                                          fmi2Boolean visible, fmi2Boolean loggingOn) {
    pf_instance *s = pf_new(&API2, instanceName ? instanceName : "", visible, loggingOn,
                            functions ? (pf_logger)functions->logger : NULL,
                            functions ? functions->componentEnvironment : NULL);
    if (!s) return NULL;
    if (fmuType != fmi2CoSimulation && fmuType != fmi2ModelExchange)
        return pf_refuse(s, "fmuType = %d is neither fmi2ModelExchange (%d) nor fmi2CoSimulation (%d)", (int)fmuType,
                         (int)fmi2ModelExchange, (int)fmi2CoSimulation);
    s->model_exchange = fmuType == fmi2ModelExchange;   /* the model description must have it (the layer checks) */
    if (!fmuGUID) return pf_refuse(s, "fmuGUID is NULL");
    return pf_instantiate(s, fmuGUID, fmuResourceLocation);
}

FMI2_Export void fmi2FreeInstance(fmi2Component instance) { pf_free((pf_instance *)instance); }

FMI2_Export fmi2Status fmi2SetDebugLogging(fmi2Component instance, fmi2Boolean loggingOn, size_t nCategories,
                                           const fmi2String categories[]) {
    PF_ENTER("fmi2SetDebugLogging", PF_ALIVE)
    (void)nCategories; (void)categories;   /* categories are not filtered: fmi2OK messages follow loggingOn */
    s->logging_on = loggingOn;
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2SetupExperiment(fmi2Component instance, fmi2Boolean toleranceDefined,
                                           fmi2Real tolerance, fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
    PF_ENTER("fmi2SetupExperiment", PF_IN(PF_INSTANTIATED))
    return (fmi2Status)pf_setup_experiment(s, "fmi2SetupExperiment", toleranceDefined, tolerance, startTime,
                                           stopTimeDefined, stopTime);
}

FMI2_Export fmi2Status fmi2EnterInitializationMode(fmi2Component instance) {
    PF_ENTER("fmi2EnterInitializationMode", PF_IN(PF_INSTANTIATED))
    return (fmi2Status)pf_enter_initialization(s, "fmi2EnterInitializationMode");
}

FMI2_Export fmi2Status fmi2DoStep(fmi2Component instance, fmi2Real currentCommunicationPoint,
                                  fmi2Real communicationStepSize, fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    PF_ENTER("fmi2DoStep", PF_IN(PF_STEP))
    (void)noSetFMUStatePriorToCurrentPoint;
    return (fmi2Status)pf_do_step(s, "fmi2DoStep", currentCommunicationPoint, communicationStepSize, NULL);
}

/* ---- Model Exchange: the calls with FMI 2.0's own arguments (the others are PF_ME_CALLS) --------- */
FMI2_Export fmi2Status fmi2EnterEventMode(fmi2Component instance) {
    PF_ENTER("fmi2EnterEventMode", PF_ME_MODES)
    return (fmi2Status)pf_me_enter_mode(s, "fmi2EnterEventMode", PF_EVENT);
}

FMI2_Export fmi2Status fmi2NewDiscreteStates(fmi2Component instance, fmi2EventInfo *fmi2eventInfo) {
    PF_ENTER("fmi2NewDiscreteStates", PF_IN(PF_EVENT))
    pf_event_info e;
    int st = pf_me_update(s, "fmi2NewDiscreteStates", fmi2eventInfo ? &e : NULL);
    if (st > PF_WARNING) return (fmi2Status)st;
    fmi2eventInfo->newDiscreteStatesNeeded = e.new_discrete_states_needed ? fmi2True : fmi2False;
    fmi2eventInfo->terminateSimulation = e.terminate_simulation ? fmi2True : fmi2False;
    fmi2eventInfo->nominalsOfContinuousStatesChanged = e.nominals_changed ? fmi2True : fmi2False;
    fmi2eventInfo->valuesOfContinuousStatesChanged = e.values_changed ? fmi2True : fmi2False;
    fmi2eventInfo->nextEventTimeDefined = e.next_event_time_defined ? fmi2True : fmi2False;
    fmi2eventInfo->nextEventTime = e.next_event_time;
    return (fmi2Status)st;
}

PF_COMPLETED_INTEGRATOR_STEP

FMI2_Export fmi2Status fmi2CancelStep(fmi2Component instance) {
    PF_ENTER("fmi2CancelStep", 0)
    return fmi2Error;
}

/* ---- not provided (the model description says so) ---------------------------------------------- */
#define NOT_PROVIDED(call, reason)                                                \
    PF_ENTER(call, PF_ALIVE)                                                      \
    pf_say(s, PF_ERROR, "%s: not provided by this FMU (%s)", call, reason);       \
    return fmi2Error;

FMI2_Export fmi2Status fmi2GetDirectionalDerivative(fmi2Component instance, const fmi2ValueReference vUnknown_ref[],
                                                    size_t nUnknown, const fmi2ValueReference vKnown_ref[],
                                                    size_t nKnown, const fmi2Real dvKnown[], fmi2Real dvUnknown[]) {
    (void)vUnknown_ref; (void)nUnknown; (void)vKnown_ref; (void)nKnown; (void)dvKnown; (void)dvUnknown;
    NOT_PROVIDED("fmi2GetDirectionalDerivative", "providesDirectionalDerivative is false")
}

FMI2_Export fmi2Status fmi2SetRealInputDerivatives(fmi2Component instance, const fmi2ValueReference vr[], size_t nvr,
                                                   const fmi2Integer order[], const fmi2Real value[]) {
    (void)vr; (void)nvr; (void)order; (void)value;
    NOT_PROVIDED("fmi2SetRealInputDerivatives", "canInterpolateInputs is false")
}

FMI2_Export fmi2Status fmi2GetRealOutputDerivatives(fmi2Component instance, const fmi2ValueReference vr[], size_t nvr,
                                                    const fmi2Integer order[], fmi2Real value[]) {
    (void)vr; (void)nvr; (void)order; (void)value;
    NOT_PROVIDED("fmi2GetRealOutputDerivatives", "maxOutputDerivativeOrder is 0")
}

/* ---- status ------------------------------------------------------------------------------------ */
#define STATUS_STATES (PF_IN(PF_STEP) | PF_IN(PF_STEP_FAILED) | PF_IN(PF_TERMINATED))

FMI2_Export fmi2Status fmi2GetStatus(fmi2Component instance, const fmi2StatusKind s_kind, fmi2Status *value) {
    PF_ENTER("fmi2GetStatus", STATUS_STATES)
    (void)value;
    pf_say(s, PF_ERROR, "fmi2GetStatus(kind %d): this FMU never returns fmi2Pending (no asynchronous steps)",
           (int)s_kind);
    return fmi2Error;
}

FMI2_Export fmi2Status fmi2GetRealStatus(fmi2Component instance, const fmi2StatusKind s_kind, fmi2Real *value) {
    PF_ENTER("fmi2GetRealStatus", STATUS_STATES)
    if (s_kind != fmi2LastSuccessfulTime || !value) {
        pf_say(s, PF_ERROR, "fmi2GetRealStatus: only fmi2LastSuccessfulTime is provided (kind %d asked)", (int)s_kind);
        return fmi2Error;
    }
    *value = s->last_successful_time;
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2GetIntegerStatus(fmi2Component instance, const fmi2StatusKind s_kind, fmi2Integer *value) {
    PF_ENTER("fmi2GetIntegerStatus", STATUS_STATES)
    (void)value;
    pf_say(s, PF_ERROR, "fmi2GetIntegerStatus: FMI 2.0 defines no Integer status (kind %d asked)", (int)s_kind);
    return fmi2Error;
}

FMI2_Export fmi2Status fmi2GetBooleanStatus(fmi2Component instance, const fmi2StatusKind s_kind, fmi2Boolean *value) {
    PF_ENTER("fmi2GetBooleanStatus", STATUS_STATES)
    if (s_kind != fmi2Terminated || !value) {
        pf_say(s, PF_ERROR, "fmi2GetBooleanStatus: only fmi2Terminated is provided (kind %d asked)", (int)s_kind);
        return fmi2Error;
    }
    *value = fmi2False;   /* the model never asks to end the simulation */
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2GetStringStatus(fmi2Component instance, const fmi2StatusKind s_kind, fmi2String *value) {
    PF_ENTER("fmi2GetStringStatus", STATUS_STATES)
    (void)value;
    pf_say(s, PF_ERROR, "fmi2GetStringStatus: this FMU never returns fmi2Pending (kind %d asked)", (int)s_kind);
    return fmi2Error;
}
