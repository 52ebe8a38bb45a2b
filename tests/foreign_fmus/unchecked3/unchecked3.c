/* FMI 3.0 Co-Simulation: a first-order lag y' = (k u - y) / T, explicit Euler substeps of at most 1 ms, no
   checks of values, states or steps; the FMU state is a copy of the model, a serialized one its bytes. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "fmi3FunctionTypes.h"

typedef struct { double time, k, T, u, y; } Model;

static void reset(Model *m) { m->time = 0.0; m->k = 2.0; m->T = 0.5; m->u = 1.0; m->y = 0.0; }
static double *value(Model *m, fmi3ValueReference vr) {
    switch (vr) { case 0: return &m->time; case 1: return &m->k; case 2: return &m->T; case 3: return &m->u;
                  case 4: return &m->y; }
    return NULL;
}

fmi3GetVersionTYPE fmi3GetVersion;
const char *fmi3GetVersion(void) { return "3.0"; }
fmi3InstantiateCoSimulationTYPE fmi3InstantiateCoSimulation;
fmi3Instance fmi3InstantiateCoSimulation(fmi3String name, fmi3String token, fmi3String resources, fmi3Boolean visible,
                                         fmi3Boolean logging, fmi3Boolean event_mode, fmi3Boolean early_return,
                                         const fmi3ValueReference required[], size_t n_required,
                                         fmi3InstanceEnvironment env, fmi3LogMessageCallback log,
                                         fmi3IntermediateUpdateCallback update) {
    Model *m = calloc(1, sizeof(Model));
    if (m) reset(m);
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

fmi3Status fmi3SetDebugLogging(fmi3Instance c, fmi3Boolean on, size_t n, const fmi3String cats[]) { return fmi3OK; }
fmi3Status fmi3EnterInitializationMode(fmi3Instance c, fmi3Boolean tol_defined, fmi3Float64 tol, fmi3Float64 start,
                                       fmi3Boolean stop_defined, fmi3Float64 stop) {
    ((Model *)c)->time = start;
    return fmi3OK;
}
fmi3Status fmi3ExitInitializationMode(fmi3Instance c) { return fmi3OK; }
fmi3Status fmi3EnterStepMode(fmi3Instance c) { return fmi3OK; }
fmi3Status fmi3Terminate(fmi3Instance c) { return fmi3OK; }
fmi3Status fmi3Reset(fmi3Instance c) { reset(c); return fmi3OK; }

fmi3Status fmi3GetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3Float64 v[], size_t nv) {
    for (size_t i = 0; i < nvr && i < nv; i++) {
        double *p = value(c, vr[i]);
        if (!p) return fmi3Error;
        v[i] = *p;
    }
    return fmi3OK;
}
fmi3Status fmi3SetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const fmi3Float64 v[], size_t nv) {
    for (size_t i = 0; i < nvr && i < nv; i++) {
        double *p = value(c, vr[i]);
        if (!p) return fmi3Error;
        *p = v[i];
    }
    return fmi3OK;
}

fmi3Status fmi3DoStep(fmi3Instance c, fmi3Float64 t, fmi3Float64 h, fmi3Boolean no_prior, fmi3Boolean *event_needed,
                      fmi3Boolean *terminate, fmi3Boolean *early_return, fmi3Float64 *last_time) {
    Model *m = c;
    /* substeps of at most 1 ms; any other step (zero, negative, NaN, huge) is taken as one Euler step */
    int n = (h > 0.0 && h <= 1000.0) ? (int)ceil(h / 1e-3) : 1;
    for (int i = 0; i < n; i++) m->y += (h / n) * (m->k * m->u - m->y) / m->T;
    m->time = t + h;
    *event_needed = fmi3False;
    *terminate = fmi3False;
    *early_return = fmi3False;
    *last_time = m->time;
    return fmi3OK;
}

fmi3Status fmi3GetFMUState(fmi3Instance c, fmi3FMUState *s) {
    if (!*s) *s = malloc(sizeof(Model));
    if (!*s) return fmi3Error;
    memcpy(*s, c, sizeof(Model));
    return fmi3OK;
}
fmi3Status fmi3SetFMUState(fmi3Instance c, fmi3FMUState s) { memcpy(c, s, sizeof(Model)); return fmi3OK; }
fmi3Status fmi3FreeFMUState(fmi3Instance c, fmi3FMUState *s) { free(*s); *s = NULL; return fmi3OK; }
fmi3Status fmi3SerializedFMUStateSize(fmi3Instance c, fmi3FMUState s, size_t *n) { *n = sizeof(Model); return fmi3OK; }
fmi3Status fmi3SerializeFMUState(fmi3Instance c, fmi3FMUState s, fmi3Byte b[], size_t n) {
    memcpy(b, s, sizeof(Model));
    return fmi3OK;
}
fmi3Status fmi3DeserializeFMUState(fmi3Instance c, const fmi3Byte b[], size_t n, fmi3FMUState *s) {
    Model *m = calloc(1, sizeof(Model));
    if (!m) return fmi3Error;
    memcpy(m, b, n < sizeof(Model) ? n : sizeof(Model));   /* whatever bytes it is given */
    *s = m;
    return fmi3OK;
}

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
