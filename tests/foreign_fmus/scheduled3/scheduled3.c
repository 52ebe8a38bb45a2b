/* FMI 3.0 Scheduled Execution: one model partition, activated by the Clock "tick", counts its activations. */
#include <stdlib.h>
#include "fmi3FunctionTypes.h"

typedef struct { double time; int ticks; } Instance;

fmi3GetVersionTYPE fmi3GetVersion;
const char *fmi3GetVersion(void) { return "3.0"; }
fmi3InstantiateScheduledExecutionTYPE fmi3InstantiateScheduledExecution;
fmi3Instance fmi3InstantiateScheduledExecution(fmi3String name, fmi3String token, fmi3String resources,
                                               fmi3Boolean visible, fmi3Boolean logging, fmi3InstanceEnvironment env,
                                               fmi3LogMessageCallback log, fmi3ClockUpdateCallback clock,
                                               fmi3LockPreemptionCallback lock, fmi3UnlockPreemptionCallback unlock) {
    return calloc(1, sizeof(Instance));
}
fmi3InstantiateCoSimulationTYPE fmi3InstantiateCoSimulation;
fmi3Instance fmi3InstantiateCoSimulation(fmi3String name, fmi3String token, fmi3String resources, fmi3Boolean visible,
                                         fmi3Boolean logging, fmi3Boolean event_mode, fmi3Boolean early_return,
                                         const fmi3ValueReference required[], size_t n_required,
                                         fmi3InstanceEnvironment env, fmi3LogMessageCallback log,
                                         fmi3IntermediateUpdateCallback update) {
    return NULL;    /* Scheduled Execution only */
}
fmi3InstantiateModelExchangeTYPE fmi3InstantiateModelExchange;
fmi3Instance fmi3InstantiateModelExchange(fmi3String name, fmi3String token, fmi3String resources, fmi3Boolean visible,
                                          fmi3Boolean logging, fmi3InstanceEnvironment env, fmi3LogMessageCallback log) {
    return NULL;
}
fmi3FreeInstanceTYPE fmi3FreeInstance;
void fmi3FreeInstance(fmi3Instance c) { free(c); }
fmi3ActivateModelPartitionTYPE fmi3ActivateModelPartition;
fmi3Status fmi3ActivateModelPartition(fmi3Instance c, fmi3ValueReference clock, fmi3Float64 time) {
    Instance *m = c;
    if (clock != 1) return fmi3Error;
    m->time = time;
    m->ticks++;
    return fmi3OK;
}
fmi3GetInt32TYPE fmi3GetInt32;
fmi3Status fmi3GetInt32(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3Int32 v[], size_t nv) {
    for (size_t i = 0; i < nvr; i++) {
        if (vr[i] != 2 || i >= nv) return fmi3Error;
        v[i] = ((Instance *)c)->ticks;
    }
    return fmi3OK;
}
fmi3Status fmi3EnterInitializationMode(fmi3Instance c, fmi3Boolean tol_defined, fmi3Float64 tol, fmi3Float64 start,
                                       fmi3Boolean stop_defined, fmi3Float64 stop) {
    ((Instance *)c)->time = start;
    return fmi3OK;
}
fmi3Status fmi3ExitInitializationMode(fmi3Instance c) { return fmi3OK; }
fmi3Status fmi3Terminate(fmi3Instance c) { return fmi3OK; }
fmi3Status fmi3Reset(fmi3Instance c) { ((Instance *)c)->ticks = 0; return fmi3OK; }
fmi3Status fmi3SetDebugLogging(fmi3Instance c, fmi3Boolean on, size_t n, const fmi3String cats[]) { return fmi3OK; }

/* the rest of the FMI 3.0 API: this model has none of it */
#define NOT_PROVIDED(f) fmi3Status f(void) { return fmi3Error; }
NOT_PROVIDED(fmi3EnterEventMode) NOT_PROVIDED(fmi3GetFloat32) NOT_PROVIDED(fmi3GetFloat64) NOT_PROVIDED(fmi3GetInt8)
NOT_PROVIDED(fmi3GetUInt8) NOT_PROVIDED(fmi3GetInt16) NOT_PROVIDED(fmi3GetUInt16) NOT_PROVIDED(fmi3GetUInt32)
NOT_PROVIDED(fmi3GetInt64) NOT_PROVIDED(fmi3GetUInt64) NOT_PROVIDED(fmi3GetBoolean) NOT_PROVIDED(fmi3GetString)
NOT_PROVIDED(fmi3GetBinary) NOT_PROVIDED(fmi3GetClock) NOT_PROVIDED(fmi3SetFloat32) NOT_PROVIDED(fmi3SetFloat64)
NOT_PROVIDED(fmi3SetInt8) NOT_PROVIDED(fmi3SetUInt8) NOT_PROVIDED(fmi3SetInt16) NOT_PROVIDED(fmi3SetUInt16)
NOT_PROVIDED(fmi3SetInt32) NOT_PROVIDED(fmi3SetUInt32) NOT_PROVIDED(fmi3SetInt64) NOT_PROVIDED(fmi3SetUInt64)
NOT_PROVIDED(fmi3SetBoolean) NOT_PROVIDED(fmi3SetString) NOT_PROVIDED(fmi3SetBinary) NOT_PROVIDED(fmi3SetClock)
NOT_PROVIDED(fmi3GetNumberOfVariableDependencies) NOT_PROVIDED(fmi3GetVariableDependencies)
NOT_PROVIDED(fmi3GetFMUState) NOT_PROVIDED(fmi3SetFMUState) NOT_PROVIDED(fmi3FreeFMUState)
NOT_PROVIDED(fmi3SerializedFMUStateSize) NOT_PROVIDED(fmi3SerializeFMUState) NOT_PROVIDED(fmi3DeserializeFMUState)
NOT_PROVIDED(fmi3GetDirectionalDerivative) NOT_PROVIDED(fmi3GetAdjointDerivative)
NOT_PROVIDED(fmi3EnterConfigurationMode) NOT_PROVIDED(fmi3ExitConfigurationMode)
NOT_PROVIDED(fmi3GetIntervalDecimal) NOT_PROVIDED(fmi3GetIntervalFraction) NOT_PROVIDED(fmi3GetShiftDecimal)
NOT_PROVIDED(fmi3GetShiftFraction) NOT_PROVIDED(fmi3SetIntervalDecimal) NOT_PROVIDED(fmi3SetIntervalFraction)
NOT_PROVIDED(fmi3SetShiftDecimal) NOT_PROVIDED(fmi3SetShiftFraction) NOT_PROVIDED(fmi3EvaluateDiscreteStates)
NOT_PROVIDED(fmi3UpdateDiscreteStates) NOT_PROVIDED(fmi3EnterContinuousTimeMode) NOT_PROVIDED(fmi3CompletedIntegratorStep)
NOT_PROVIDED(fmi3SetTime) NOT_PROVIDED(fmi3SetContinuousStates) NOT_PROVIDED(fmi3GetContinuousStateDerivatives)
NOT_PROVIDED(fmi3GetEventIndicators) NOT_PROVIDED(fmi3GetContinuousStates) NOT_PROVIDED(fmi3GetNominalsOfContinuousStates)
NOT_PROVIDED(fmi3GetNumberOfEventIndicators) NOT_PROVIDED(fmi3GetNumberOfContinuousStates)
NOT_PROVIDED(fmi3GetOutputDerivatives) NOT_PROVIDED(fmi3DoStep) NOT_PROVIDED(fmi3EnterStepMode)
