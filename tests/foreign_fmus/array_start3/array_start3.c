/* FMI 3.0 Co-Simulation: y = A x (A 3x3, row-major; x, y of 3), computed when y is read. No checks, as many
   tools' FMUs. */
#include <stdlib.h>
#include <string.h>
#include "fmi3FunctionTypes.h"

typedef struct { double time, A[9], x[3]; } Instance;

static void defaults(Instance *m) {
    static const double A[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, x[3] = {1, 2, 3};
    m->time = 0.0;
    memcpy(m->A, A, sizeof A);
    memcpy(m->x, x, sizeof x);
}

fmi3GetVersionTYPE fmi3GetVersion;
const char *fmi3GetVersion(void) { return "3.0"; }
fmi3InstantiateCoSimulationTYPE fmi3InstantiateCoSimulation;
fmi3Instance fmi3InstantiateCoSimulation(fmi3String name, fmi3String token, fmi3String resources, fmi3Boolean visible,
                                         fmi3Boolean logging, fmi3Boolean event_mode, fmi3Boolean early_return,
                                         const fmi3ValueReference required[], size_t n_required,
                                         fmi3InstanceEnvironment env, fmi3LogMessageCallback log,
                                         fmi3IntermediateUpdateCallback update) {
    Instance *m = calloc(1, sizeof(Instance));
    if (m) defaults(m);
    return m;
}
fmi3InstantiateModelExchangeTYPE fmi3InstantiateModelExchange;
fmi3Instance fmi3InstantiateModelExchange(fmi3String name, fmi3String token, fmi3String resources, fmi3Boolean visible,
                                          fmi3Boolean logging, fmi3InstanceEnvironment env, fmi3LogMessageCallback log) {
    return NULL;
}
fmi3InstantiateScheduledExecutionTYPE fmi3InstantiateScheduledExecution;
fmi3Instance fmi3InstantiateScheduledExecution(fmi3String name, fmi3String token, fmi3String resources,
                                               fmi3Boolean visible, fmi3Boolean logging, fmi3InstanceEnvironment env,
                                               fmi3LogMessageCallback log, fmi3ClockUpdateCallback clock,
                                               fmi3LockPreemptionCallback lock, fmi3UnlockPreemptionCallback unlock) {
    return NULL;
}
fmi3FreeInstanceTYPE fmi3FreeInstance;
void fmi3FreeInstance(fmi3Instance c) { free(c); }

fmi3Status fmi3EnterInitializationMode(fmi3Instance c, fmi3Boolean tol_defined, fmi3Float64 tol, fmi3Float64 start,
                                       fmi3Boolean stop_defined, fmi3Float64 stop) {
    ((Instance *)c)->time = start;
    return fmi3OK;
}
fmi3Status fmi3ExitInitializationMode(fmi3Instance c) { return fmi3OK; }
fmi3Status fmi3Terminate(fmi3Instance c) { return fmi3OK; }
fmi3Status fmi3Reset(fmi3Instance c) { defaults(c); return fmi3OK; }
fmi3Status fmi3SetDebugLogging(fmi3Instance c, fmi3Boolean on, size_t n, const fmi3String cats[]) { return fmi3OK; }

fmi3Status fmi3GetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3Float64 v[], size_t nv) {
    Instance *m = c;
    size_t k = 0;
    for (size_t i = 0; i < nvr; i++) {
        switch (vr[i]) {
        case 0: if (k + 1 > nv) return fmi3Error; v[k++] = m->time; break;
        case 1: if (k + 9 > nv) return fmi3Error; memcpy(v + k, m->A, sizeof m->A); k += 9; break;
        case 2: if (k + 3 > nv) return fmi3Error; memcpy(v + k, m->x, sizeof m->x); k += 3; break;
        case 3:
            if (k + 3 > nv) return fmi3Error;
            for (int r = 0; r < 3; r++) v[k++] = m->A[3 * r] * m->x[0] + m->A[3 * r + 1] * m->x[1] + m->A[3 * r + 2] * m->x[2];
            break;
        default: return fmi3Error;
        }
    }
    return k == nv ? fmi3OK : fmi3Error;
}
fmi3Status fmi3SetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const fmi3Float64 v[], size_t nv) {
    Instance *m = c;
    size_t k = 0;
    for (size_t i = 0; i < nvr; i++) {
        switch (vr[i]) {
        case 1: if (k + 9 > nv) return fmi3Error; memcpy(m->A, v + k, sizeof m->A); k += 9; break;
        case 2: if (k + 3 > nv) return fmi3Error; memcpy(m->x, v + k, sizeof m->x); k += 3; break;
        default: return fmi3Error;
        }
    }
    return k == nv ? fmi3OK : fmi3Error;
}

fmi3Status fmi3DoStep(fmi3Instance c, fmi3Float64 t, fmi3Float64 h, fmi3Boolean no_prior, fmi3Boolean *event_needed,
                      fmi3Boolean *terminate, fmi3Boolean *early_return, fmi3Float64 *last_time) {
    Instance *m = c;
    m->time = t + h;
    *event_needed = fmi3False;
    *terminate = fmi3False;
    *early_return = fmi3False;
    *last_time = m->time;
    return fmi3OK;
}
fmi3Status fmi3EnterStepMode(fmi3Instance c) { return fmi3OK; }

/* the rest of the FMI 3.0 API: this model has none of it */
#define NOT_PROVIDED(f) fmi3Status f(void) { return fmi3Error; }
NOT_PROVIDED(fmi3EnterEventMode) NOT_PROVIDED(fmi3GetFloat32) NOT_PROVIDED(fmi3GetInt8) NOT_PROVIDED(fmi3GetUInt8)
NOT_PROVIDED(fmi3GetInt16) NOT_PROVIDED(fmi3GetUInt16) NOT_PROVIDED(fmi3GetInt32) NOT_PROVIDED(fmi3GetUInt32)
NOT_PROVIDED(fmi3GetInt64) NOT_PROVIDED(fmi3GetUInt64) NOT_PROVIDED(fmi3GetBoolean) NOT_PROVIDED(fmi3GetString)
NOT_PROVIDED(fmi3GetBinary) NOT_PROVIDED(fmi3GetClock) NOT_PROVIDED(fmi3SetFloat32) NOT_PROVIDED(fmi3SetInt8)
NOT_PROVIDED(fmi3SetUInt8) NOT_PROVIDED(fmi3SetInt16) NOT_PROVIDED(fmi3SetUInt16) NOT_PROVIDED(fmi3SetInt32)
NOT_PROVIDED(fmi3SetUInt32) NOT_PROVIDED(fmi3SetInt64) NOT_PROVIDED(fmi3SetUInt64) NOT_PROVIDED(fmi3SetBoolean)
NOT_PROVIDED(fmi3SetString) NOT_PROVIDED(fmi3SetBinary) NOT_PROVIDED(fmi3SetClock)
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
NOT_PROVIDED(fmi3GetOutputDerivatives) NOT_PROVIDED(fmi3ActivateModelPartition)
