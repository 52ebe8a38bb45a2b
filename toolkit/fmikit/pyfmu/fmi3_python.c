/*
 * FMI 3.0 Co-Simulation and Model Exchange binary that runs a pythonfmu `Fmi2Slave` object (fmikit's slave, fmikit/slave.py;
 * docs/FMI3.md): the FMI 3.0 face of the Python FMU layer (pyfmu_layer.h), the same slave methods as the
 * FMI 2.0 binary over the same runtime. It translates FMI 3.0's arguments and statuses, and its name
 * table (API3) gives the layer FMI 3.0's words.
 *
 * FMI 3.0 calls -> slave methods: fmi3EnterInitializationMode -> setup_experiment(start, stop, tolerance),
 * enter_initialization_mode(); fmi3Get/Set<T> -> the getter and setter of the rows of pyfmu_types.h whose
 * FMI 3.0 call is <T> (Float64: get_real/set_real; Int32: get_integer/set_integer; Float32, Int8 ... UInt64
 * and Binary: get_float32/set_float32 ... get_binary/set_binary, Int64 reading Enumerations too; Boolean,
 * String). The layer is compiled with FMI 3.0's own types for this binary (PF_FMI3_TYPES).
 * The layer checks each value reference first (typed): its type (the slave class's _META), its size (an
 * array variable reads and writes all its elements: _ELEMENTS), and the independent variable `time`, the
 * value reference after the slave's variables (as fmikit.modeldescription3 writes it), which reads the
 * slave's current time.
 *
 * State machine (FMI 3.0 Co-Simulation, no event mode): Instantiated -> Initialization Mode -> Step Mode
 * -> Terminated; fmi3Reset returns to Instantiated from any of them. Model Exchange (fmi3InstantiateModel-
 * Exchange, an FMU whose model description has it; FMI 3.0 section 3.2): Initialization Mode -> Event Mode
 * <-> Continuous-Time Mode, the calls of pyfmu_calls.h's PF_ME_CALLS and those below over the layer's
 * pf_me_* (the slave's fmikit/slave_me.py). Co-Simulation's event mode, early return, intermediate update
 * and clocks are not provided: instantiating with eventModeUsed or intermediate variables is refused, and
 * the functions of those features answer fmi3Error with the reason. resourcePath: the absolute path of the resources folder (trailing separator optional), or a
 * file URI. The binary's messages start with "<instance>: " (FMI 3.0's logger has no instance name).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi3Functions.h"
#include "pyfmu_resources.h"

#define PF_EXPORT FMI3_Export
#define PF_STATUS fmi3Status
#define PF_INSTANCE fmi3Instance
#define PF_STATE fmi3FMUState
#define PF_BYTE fmi3Byte
#define PF_VR fmi3ValueReference
#define PF_NAME(n2, n3) fmi3##n3
#define PF_TEXT(n2, n3) "fmi3" #n3
#define PF_N_VALUES_PARAM , size_t nValues
#define PF_N_VALUES nValues
#define PF_FLOAT64 fmi3Float64
#define PF_BOOL_T fmi3Boolean
#include "pyfmu_calls.h"

static void emit3(pf_instance *s, int status, const char *category, const char *message) {
    fmi3LogMessageCallback logger = (fmi3LogMessageCallback)s->logger;
    if (logger) logger(s->environment, (fmi3Status)status, category, message);
}

/* ---- the name table ------------------------------------------------------------------------------ */
/* the get/set functions with the standard's signature: <T>, its C type, how the layer converts it */
#define FMI3_VALUE_CALLS(X)                                                                              \
    X(Float64, fmi3Float64, PF_F64) X(Float32, fmi3Float32, PF_F32) X(Int8, fmi3Int8, PF_I8)               \
    X(UInt8, fmi3UInt8, PF_U8) X(Int16, fmi3Int16, PF_I16) X(UInt16, fmi3UInt16, PF_U16)                   \
    X(Int32, fmi3Int32, PF_I32) X(UInt32, fmi3UInt32, PF_U32) X(Int64, fmi3Int64, PF_I64)                  \
    X(UInt64, fmi3UInt64, PF_U64) X(Boolean, fmi3Boolean, PF_BOOL_C) X(String, fmi3String, PF_TEXT)
/* ... and Binary, whose functions have the values' sizes too (below) */
#define FMI3_CALLS(X) FMI3_VALUE_CALLS(X) X(Binary, fmi3Binary, PF_BYTES)
PF_DEFINE_CALLS(FMI3_CALLS)

/* the name table of both interfaces but the instantiation call (API3, API3_ME) */
#define API3_WORDS                                                                                         \
    .version = 3, .version_name = "FMI 3.0", .emit = emit3,                                                \
    .resources = pf_resources_from_path, .calls = CALLS, .n_calls = N_CALLS,                               \
    .state_names = {"Instantiated", "Initialization Mode", "Step Mode", "Step Mode", "Terminated", "fatal error", \
                    "Event Mode", "Continuous-Time Mode"},                                                 \
    .wrong_state = "%s: not allowed in state %s (FMI 3.0 %s state machine)",                               \
    .free_call = "fmi3FreeInstance", .do_step_call = "fmi3DoStep",                                         \
    .state_size_call = "fmi3SerializedFMUStateSize", .resources_argument = "resourcePath",                 \
    .token_argument = "instantiationToken", .token_attribute = "instantiationToken",                      \
    .token_patterns = {"instantiationToken=\"", NULL}, .token_mismatch = " (modelDescription.xml of another build?)", \
    .state_argument = "FMUState", .not_a_state_note = "; the instance is unchanged", .not_freed_note = "; not freed", \
    .state_magic = 0x464d4b33u,   /* "FMK3": distinct from the FMI 2.0 binary's states */                  \
    .prefix = 1, .typed = 1, .time_variable = 1, .step_failed_state = 0
static const pf_api API3 = {API3_WORDS, .instantiate_call = "fmi3InstantiateCoSimulation"};
static const pf_api API3_ME = {API3_WORDS, .instantiate_call = "fmi3InstantiateModelExchange"};

PF_SHARED_CALLS(PF_ENTRY)
PF_ME_CALLS(PF_ENTRY)
FMI3_VALUE_CALLS(PF_VALUE_ENTRIES)

FMI3_Export const char *fmi3GetVersion(void) { return fmi3Version; }

static const char *const LOG_CATEGORIES[] = {"logStatusWarning", "logStatusDiscard", "logStatusError",
                                             "logStatusFatal", "logAll", NULL};

FMI3_Export fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean loggingOn, size_t nCategories,
                                           const fmi3String categories[]) {
    PF_ENTER("fmi3SetDebugLogging", PF_ALIVE)
    s->logging_on = loggingOn;
    for (size_t i = 0; i < nCategories; i++) {
        int known = 0;
        for (int j = 0; LOG_CATEGORIES[j]; j++)
            known |= categories && categories[i] && strcmp(categories[i], LOG_CATEGORIES[j]) == 0;
        if (!known) {
            pf_say(s, PF_ERROR, "fmi3SetDebugLogging: unknown log category %s (known: logStatusWarning, "
                   "logStatusDiscard, logStatusError, logStatusFatal, logAll)",
                   categories && categories[i] ? categories[i] : "(null)");
            return fmi3Error;
        }
    }
    return fmi3OK;
}

/* ---- instances ----------------------------------------------------------------------------------- */
/* the refusal of an instantiation the standard describes but this binary does not provide */
static void only_co_simulation(fmi3LogMessageCallback logMessage, fmi3InstanceEnvironment env, const char *name,
                               const char *call) {
    if (!logMessage) return;
    char line[512];
    snprintf(line, sizeof line, "%.200s: %s: this FMU implements FMI 3.0 Co-Simulation only",
             name && name[0] ? name : "?", call);
    logMessage(env, fmi3Error, "logStatusError", line);
}

FMI3_Export fmi3Instance fmi3InstantiateCoSimulation(
    fmi3String instanceName, fmi3String instantiationToken, fmi3String resourcePath, fmi3Boolean visible,
    fmi3Boolean loggingOn, fmi3Boolean eventModeUsed, fmi3Boolean earlyReturnAllowed,
    const fmi3ValueReference requiredIntermediateVariables[], size_t nRequiredIntermediateVariables,
    fmi3InstanceEnvironment instanceEnvironment, fmi3LogMessageCallback logMessage,
    fmi3IntermediateUpdateCallback intermediateUpdate) {
    (void)earlyReturnAllowed; (void)requiredIntermediateVariables; (void)intermediateUpdate;
    pf_instance *s = pf_new(&API3, instanceName ? instanceName : "", visible, loggingOn, (pf_logger)logMessage,
                            instanceEnvironment);
    if (!s) return NULL;
    if (!s->name[0]) return pf_refuse(s, "the instance name must be a non-empty string");
    if (!instantiationToken) return pf_refuse(s, "instantiationToken is NULL");
    if (eventModeUsed)
        return pf_refuse(s, "eventModeUsed requested, but this FMU has no event mode (hasEventMode is false)");
    if (nRequiredIntermediateVariables > 0)
        return pf_refuse(s, "%lu intermediate variables requested, but this FMU provides no intermediate update "
                         "(providesIntermediateUpdate is false)", (unsigned long)nRequiredIntermediateVariables);
    return pf_instantiate(s, instantiationToken, resourcePath);
}

FMI3_Export fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName, fmi3String instantiationToken,
                                                      fmi3String resourcePath, fmi3Boolean visible,
                                                      fmi3Boolean loggingOn, fmi3InstanceEnvironment instanceEnvironment,
                                                      fmi3LogMessageCallback logMessage) {
    pf_instance *s = pf_new(&API3_ME, instanceName ? instanceName : "", visible, loggingOn, (pf_logger)logMessage,
                            instanceEnvironment);
    if (!s) return NULL;
    s->model_exchange = 1;   /* the model description must have it (the layer checks) */
    if (!s->name[0]) return pf_refuse(s, "the instance name must be a non-empty string");
    if (!instantiationToken) return pf_refuse(s, "instantiationToken is NULL");
    return pf_instantiate(s, instantiationToken, resourcePath);
}

FMI3_Export fmi3Instance fmi3InstantiateScheduledExecution(fmi3String instanceName, fmi3String instantiationToken,
                                                           fmi3String resourcePath, fmi3Boolean visible,
                                                           fmi3Boolean loggingOn, fmi3InstanceEnvironment instanceEnvironment,
                                                           fmi3LogMessageCallback logMessage,
                                                           fmi3ClockUpdateCallback clockUpdate,
                                                           fmi3LockPreemptionCallback lockPreemption,
                                                           fmi3UnlockPreemptionCallback unlockPreemption) {
    (void)instantiationToken; (void)resourcePath; (void)visible; (void)loggingOn; (void)clockUpdate;
    (void)lockPreemption; (void)unlockPreemption;
    only_co_simulation(logMessage, instanceEnvironment, instanceName, "fmi3InstantiateScheduledExecution");
    return NULL;
}

FMI3_Export void fmi3FreeInstance(fmi3Instance instance) { pf_free((pf_instance *)instance); }

FMI3_Export fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean toleranceDefined,
                                                   fmi3Float64 tolerance, fmi3Float64 startTime,
                                                   fmi3Boolean stopTimeDefined, fmi3Float64 stopTime) {
    const char *call = "fmi3EnterInitializationMode";
    PF_ENTER(call, PF_IN(PF_INSTANTIATED))
    if (!isfinite(startTime)) {
        pf_say(s, PF_ERROR, "%s: start time %.17g s must be finite", call, startTime);
        return fmi3Error;
    }
    if (stopTimeDefined && !(stopTime >= startTime)) {
        pf_say(s, PF_ERROR, "%s: stop time %.17g s is before the start time %.17g s", call, stopTime, startTime);
        return fmi3Error;
    }
    int st = pf_setup_experiment(s, call, toleranceDefined, tolerance, startTime, stopTimeDefined, stopTime);
    return (fmi3Status)(st <= PF_WARNING ? pf_enter_initialization(s, call) : st);
}

/* Binary values with their sizes; Clocks are no value of Co-Simulation: no variable of this FMU is one. */
FMI3_Export fmi3Status fmi3GetBinary(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                     size_t valueSizes[], fmi3Binary values[], size_t nValues) {
    PF_ENTER("fmi3GetBinary", PF_GET_STATES)
    return (fmi3Status)pf_get_binary(s, CALL_Binary, vr, nvr, valueSizes, values, nValues);
}

FMI3_Export fmi3Status fmi3SetBinary(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                     const size_t valueSizes[], const fmi3Binary values[], size_t nValues) {
    PF_ENTER("fmi3SetBinary", PF_SET_STATES)
    return (fmi3Status)pf_set_binary(s, CALL_Binary, vr, nvr, valueSizes, values, nValues);
}

FMI3_Export fmi3Status fmi3GetClock(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                    fmi3Clock values[]) {
    PF_ENTER("fmi3GetClock", PF_ALIVE)
    (void)values;
    return (fmi3Status)pf_no_such_type(s, "fmi3GetClock", "Clock", vr, nvr);
}

FMI3_Export fmi3Status fmi3SetClock(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                    const fmi3Clock values[]) {
    PF_ENTER("fmi3SetClock", PF_ALIVE)
    (void)values;
    return (fmi3Status)pf_no_such_type(s, "fmi3SetClock", "Clock", vr, nvr);
}

/* ---- Co-Simulation ---------------------------------------------------------------------------- */
FMI3_Export fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 currentCommunicationPoint,
                                  fmi3Float64 communicationStepSize, fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                  fmi3Boolean *eventHandlingNeeded, fmi3Boolean *terminateSimulation,
                                  fmi3Boolean *earlyReturn, fmi3Float64 *lastSuccessfulTime) {
    PF_ENTER("fmi3DoStep", PF_IN(PF_STEP))
    (void)noSetFMUStatePriorToCurrentPoint;
    if (eventHandlingNeeded) *eventHandlingNeeded = fmi3False;
    if (terminateSimulation) *terminateSimulation = fmi3False;
    if (earlyReturn) *earlyReturn = fmi3False;
    return (fmi3Status)pf_do_step(s, "fmi3DoStep", currentCommunicationPoint, communicationStepSize,
                                  lastSuccessfulTime);
}

/* ---- features this FMU does not have: fmi3Error with the reason -------------------------------- */
#define NOT_PROVIDED(call, reason)                                                \
    {                                                                             \
        PF_ENTER(call, PF_ALIVE)                                                  \
        pf_say(s, PF_ERROR, "%s: %s", call, reason);                              \
        return fmi3Error;                                                         \
    }

static const char NO_EVENT_MODE[] = "not available: this FMU has no event mode (hasEventMode is false)";
static const char NO_CLOCKS[] = "not available: this FMU has no clocks";
static const char NO_CONFIG[] = "not available: this FMU has no structural parameters";
static const char NO_DEPENDENCIES[] = "not provided (providesPerElementDependencies is false: see ModelStructure)";

/* Event Mode: Model Exchange's; Co-Simulation's is not provided */
FMI3_Export fmi3Status fmi3EnterEventMode(fmi3Instance instance) {
    if (instance && !((pf_instance *)instance)->model_exchange) NOT_PROVIDED("fmi3EnterEventMode", NO_EVENT_MODE)
    PF_ENTER("fmi3EnterEventMode", PF_ME_MODES)
    return (fmi3Status)pf_me_enter_mode(s, "fmi3EnterEventMode", PF_EVENT);
}
FMI3_Export fmi3Status fmi3EnterStepMode(fmi3Instance instance) NOT_PROVIDED("fmi3EnterStepMode", NO_EVENT_MODE)
FMI3_Export fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance instance)
    NOT_PROVIDED("fmi3EvaluateDiscreteStates", NO_EVENT_MODE)
FMI3_Export fmi3Status fmi3UpdateDiscreteStates(fmi3Instance instance, fmi3Boolean *discreteStatesNeedUpdate,
                                                fmi3Boolean *terminateSimulation,
                                                fmi3Boolean *nominalsOfContinuousStatesChanged,
                                                fmi3Boolean *valuesOfContinuousStatesChanged,
                                                fmi3Boolean *nextEventTimeDefined, fmi3Float64 *nextEventTime) {
    const char *call = "fmi3UpdateDiscreteStates";
    if (instance && !((pf_instance *)instance)->model_exchange) NOT_PROVIDED(call, NO_EVENT_MODE)
    PF_ENTER(call, PF_IN(PF_EVENT))
    pf_event_info e;
    int given = discreteStatesNeedUpdate && terminateSimulation && nominalsOfContinuousStatesChanged &&
                valuesOfContinuousStatesChanged && nextEventTimeDefined && nextEventTime;
    int st = pf_me_update(s, call, given ? &e : NULL);
    if (st > PF_WARNING) return (fmi3Status)st;
    *discreteStatesNeedUpdate = e.new_discrete_states_needed;
    *terminateSimulation = e.terminate_simulation;
    *nominalsOfContinuousStatesChanged = e.nominals_changed;
    *valuesOfContinuousStatesChanged = e.values_changed;
    *nextEventTimeDefined = e.next_event_time_defined;
    *nextEventTime = e.next_event_time;
    return (fmi3Status)st;
}
FMI3_Export fmi3Status fmi3EnterConfigurationMode(fmi3Instance instance)
    NOT_PROVIDED("fmi3EnterConfigurationMode", NO_CONFIG)
FMI3_Export fmi3Status fmi3ExitConfigurationMode(fmi3Instance instance)
    NOT_PROVIDED("fmi3ExitConfigurationMode", NO_CONFIG)

FMI3_Export fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance instance, fmi3ValueReference valueReference,
                                                           size_t *nDependencies) {
    (void)valueReference; (void)nDependencies;
    NOT_PROVIDED("fmi3GetNumberOfVariableDependencies", NO_DEPENDENCIES)
}
FMI3_Export fmi3Status fmi3GetVariableDependencies(fmi3Instance instance, fmi3ValueReference dependent,
                                                   size_t elementIndicesOfDependent[], fmi3ValueReference independents[],
                                                   size_t elementIndicesOfIndependents[],
                                                   fmi3DependencyKind dependencyKinds[], size_t nDependencies) {
    (void)dependent; (void)elementIndicesOfDependent; (void)independents; (void)elementIndicesOfIndependents;
    (void)dependencyKinds; (void)nDependencies;
    NOT_PROVIDED("fmi3GetVariableDependencies", NO_DEPENDENCIES)
}
FMI3_Export fmi3Status fmi3GetDirectionalDerivative(fmi3Instance instance, const fmi3ValueReference unknowns[],
                                                    size_t nUnknowns, const fmi3ValueReference knowns[], size_t nKnowns,
                                                    const fmi3Float64 seed[], size_t nSeed, fmi3Float64 sensitivity[],
                                                    size_t nSensitivity) {
    (void)unknowns; (void)nUnknowns; (void)knowns; (void)nKnowns; (void)seed; (void)nSeed; (void)sensitivity;
    (void)nSensitivity;
    NOT_PROVIDED("fmi3GetDirectionalDerivative", "not provided (providesDirectionalDerivative is false)")
}
FMI3_Export fmi3Status fmi3GetAdjointDerivative(fmi3Instance instance, const fmi3ValueReference unknowns[],
                                                size_t nUnknowns, const fmi3ValueReference knowns[], size_t nKnowns,
                                                const fmi3Float64 seed[], size_t nSeed, fmi3Float64 sensitivity[],
                                                size_t nSensitivity) {
    (void)unknowns; (void)nUnknowns; (void)knowns; (void)nKnowns; (void)seed; (void)nSeed; (void)sensitivity;
    (void)nSensitivity;
    NOT_PROVIDED("fmi3GetAdjointDerivative", "not provided (providesAdjointDerivatives is false)")
}
FMI3_Export fmi3Status fmi3GetOutputDerivatives(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                                const fmi3Int32 orders[], fmi3Float64 values[], size_t nValues) {
    (void)vr; (void)nvr; (void)orders; (void)values; (void)nValues;
    NOT_PROVIDED("fmi3GetOutputDerivatives", "not provided (maxOutputDerivativeOrder is 0)")
}
FMI3_Export fmi3Status fmi3GetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                              fmi3Float64 intervals[], fmi3IntervalQualifier qualifiers[]) {
    (void)vr; (void)nvr; (void)intervals; (void)qualifiers;
    NOT_PROVIDED("fmi3GetIntervalDecimal", NO_CLOCKS)
}
FMI3_Export fmi3Status fmi3GetIntervalFraction(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                               fmi3UInt64 counters[], fmi3UInt64 resolutions[],
                                               fmi3IntervalQualifier qualifiers[]) {
    (void)vr; (void)nvr; (void)counters; (void)resolutions; (void)qualifiers;
    NOT_PROVIDED("fmi3GetIntervalFraction", NO_CLOCKS)
}
FMI3_Export fmi3Status fmi3GetShiftDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                           fmi3Float64 shifts[]) {
    (void)vr; (void)nvr; (void)shifts;
    NOT_PROVIDED("fmi3GetShiftDecimal", NO_CLOCKS)
}
FMI3_Export fmi3Status fmi3GetShiftFraction(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                            fmi3UInt64 counters[], fmi3UInt64 resolutions[]) {
    (void)vr; (void)nvr; (void)counters; (void)resolutions;
    NOT_PROVIDED("fmi3GetShiftFraction", NO_CLOCKS)
}
FMI3_Export fmi3Status fmi3SetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                              const fmi3Float64 intervals[]) {
    (void)vr; (void)nvr; (void)intervals;
    NOT_PROVIDED("fmi3SetIntervalDecimal", NO_CLOCKS)
}
FMI3_Export fmi3Status fmi3SetIntervalFraction(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                               const fmi3UInt64 counters[], const fmi3UInt64 resolutions[]) {
    (void)vr; (void)nvr; (void)counters; (void)resolutions;
    NOT_PROVIDED("fmi3SetIntervalFraction", NO_CLOCKS)
}
FMI3_Export fmi3Status fmi3SetShiftDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                           const fmi3Float64 shifts[]) {
    (void)vr; (void)nvr; (void)shifts;
    NOT_PROVIDED("fmi3SetShiftDecimal", NO_CLOCKS)
}
FMI3_Export fmi3Status fmi3SetShiftFraction(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                            const fmi3UInt64 counters[], const fmi3UInt64 resolutions[]) {
    (void)vr; (void)nvr; (void)counters; (void)resolutions;
    NOT_PROVIDED("fmi3SetShiftFraction", NO_CLOCKS)
}
FMI3_Export fmi3Status fmi3ActivateModelPartition(fmi3Instance instance, fmi3ValueReference clockReference,
                                                  fmi3Float64 activationTime) {
    (void)clockReference; (void)activationTime;
    NOT_PROVIDED("fmi3ActivateModelPartition", NO_CLOCKS)
}

/* ---- Model Exchange: the calls with FMI 3.0's own arguments (the others are PF_ME_CALLS) --------- */
PF_COMPLETED_INTEGRATOR_STEP

FMI3_Export fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance instance, size_t *nEventIndicators) {
    PF_ENTER("fmi3GetNumberOfEventIndicators", PF_ALIVE)
    return (fmi3Status)pf_me_count(s, "fmi3GetNumberOfEventIndicators", 1, nEventIndicators);
}

FMI3_Export fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance instance, size_t *nContinuousStates) {
    PF_ENTER("fmi3GetNumberOfContinuousStates", PF_ALIVE)
    return (fmi3Status)pf_me_count(s, "fmi3GetNumberOfContinuousStates", 0, nContinuousStates);
}
