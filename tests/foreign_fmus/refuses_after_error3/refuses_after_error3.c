/* FMI 3.0 Co-Simulation: an integrator y' = k u that checks its values and, after the first fmi3Error,
   refuses every call but fmi3Reset, fmi3SetFMUState, fmi3FreeFMUState and fmi3FreeInstance (FMI 3.0 section
   2.2.3). Each refusal is logged with its reason. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "fmi3FunctionTypes.h"

typedef struct { double time, y, k, u; int initialized; } Model;
typedef struct { Model m; int failed; fmi3InstanceEnvironment env; fmi3LogMessageCallback log; } Instance;

static void reset(Model *m) { m->time = 0.0; m->y = 0.0; m->k = 1.0; m->u = 0.5; m->initialized = 0; }

static fmi3Status fail(Instance *inst, const char *fmt, ...) {
    char text[256];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(text, sizeof text, fmt, ap);
    va_end(ap);
    inst->failed = 1;
    if (inst->log) inst->log(inst->env, fmi3Error, "logStatusError", text);
    return fmi3Error;
}

#define REFUSE_AFTER_ERROR(c, call) \
    if (((Instance *)(c))->failed) return fail((Instance *)(c), call ": the instance failed earlier; only " \
        "fmi3Reset, fmi3SetFMUState or fmi3FreeInstance may follow")

fmi3GetVersionTYPE fmi3GetVersion;
const char *fmi3GetVersion(void) { return "3.0"; }
fmi3InstantiateCoSimulationTYPE fmi3InstantiateCoSimulation;
fmi3Instance fmi3InstantiateCoSimulation(fmi3String name, fmi3String token, fmi3String resources, fmi3Boolean visible,
                                         fmi3Boolean logging, fmi3Boolean event_mode, fmi3Boolean early_return,
                                         const fmi3ValueReference required[], size_t n_required,
                                         fmi3InstanceEnvironment env, fmi3LogMessageCallback log,
                                         fmi3IntermediateUpdateCallback update) {
    Instance *inst = calloc(1, sizeof(Instance));
    if (!inst) return NULL;
    reset(&inst->m);
    inst->env = env;
    inst->log = log;
    return inst;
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

fmi3Status fmi3SetDebugLogging(fmi3Instance c, fmi3Boolean on, size_t n, const fmi3String cats[]) {
    REFUSE_AFTER_ERROR(c, "fmi3SetDebugLogging");
    return fmi3OK;
}
fmi3Status fmi3EnterInitializationMode(fmi3Instance c, fmi3Boolean tol_defined, fmi3Float64 tol, fmi3Float64 start,
                                       fmi3Boolean stop_defined, fmi3Float64 stop) {
    REFUSE_AFTER_ERROR(c, "fmi3EnterInitializationMode");
    ((Instance *)c)->m.time = start;
    return fmi3OK;
}
fmi3Status fmi3ExitInitializationMode(fmi3Instance c) {
    REFUSE_AFTER_ERROR(c, "fmi3ExitInitializationMode");
    ((Instance *)c)->m.initialized = 1;
    return fmi3OK;
}
fmi3Status fmi3EnterStepMode(fmi3Instance c) { return fail(c, "fmi3EnterStepMode: the FMU has no Event Mode"); }
fmi3Status fmi3Terminate(fmi3Instance c) { REFUSE_AFTER_ERROR(c, "fmi3Terminate"); return fmi3OK; }
fmi3Status fmi3Reset(fmi3Instance c) {
    Instance *inst = c;
    reset(&inst->m);
    inst->failed = 0;
    return fmi3OK;
}

fmi3Status fmi3GetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3Float64 v[], size_t nv) {
    Instance *inst = c;
    REFUSE_AFTER_ERROR(c, "fmi3GetFloat64");
    if (nv != nvr) return fail(inst, "fmi3GetFloat64: %zu values for %zu scalar variables", nv, nvr);
    for (size_t i = 0; i < nvr; i++) {
        if (vr[i] == 0) v[i] = inst->m.time;
        else if (vr[i] == 1) v[i] = inst->m.k;
        else if (vr[i] == 2) v[i] = inst->m.u;
        else if (vr[i] == 3) v[i] = inst->m.y;
        else return fail(inst, "fmi3GetFloat64: no variable has value reference %u", vr[i]);
    }
    return fmi3OK;
}
fmi3Status fmi3SetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const fmi3Float64 v[], size_t nv) {
    Instance *inst = c;
    REFUSE_AFTER_ERROR(c, "fmi3SetFloat64");
    if (nv != nvr) return fail(inst, "fmi3SetFloat64: %zu values for %zu scalar variables", nv, nvr);
    for (size_t i = 0; i < nvr; i++) {
        if (vr[i] == 1) {
            if (inst->m.initialized) return fail(inst, "fmi3SetFloat64: k is a fixed parameter, set before initialization");
            if (!(v[i] >= 0.0 && v[i] <= 10.0)) return fail(inst, "fmi3SetFloat64: k = %g is outside [0, 10]", v[i]);
            inst->m.k = v[i];
        } else if (vr[i] == 2) {
            if (!(v[i] >= -100.0 && v[i] <= 100.0)) return fail(inst, "fmi3SetFloat64: u = %g is outside [-100, 100]", v[i]);
            inst->m.u = v[i];
        } else {
            return fail(inst, "fmi3SetFloat64: value reference %u is no parameter or input", vr[i]);
        }
    }
    return fmi3OK;
}

fmi3Status fmi3DoStep(fmi3Instance c, fmi3Float64 t, fmi3Float64 h, fmi3Boolean no_prior, fmi3Boolean *event_needed,
                      fmi3Boolean *terminate, fmi3Boolean *early_return, fmi3Float64 *last_time) {
    Instance *inst = c;
    REFUSE_AFTER_ERROR(c, "fmi3DoStep");
    if (!inst->m.initialized) return fail(inst, "fmi3DoStep: the instance is not initialized");
    if (!(h > 0.0 && h < INFINITY)) return fail(inst, "fmi3DoStep: communicationStepSize = %g must be > 0 and finite", h);
    inst->m.y += h * inst->m.k * inst->m.u;
    inst->m.time = t + h;
    *event_needed = fmi3False;
    *terminate = fmi3False;
    *early_return = fmi3False;
    *last_time = inst->m.time;
    return fmi3OK;
}

/* an FMU state: a copy of the model (the error flag is not part of it: restoring clears the error) */
fmi3Status fmi3GetFMUState(fmi3Instance c, fmi3FMUState *s) {
    REFUSE_AFTER_ERROR(c, "fmi3GetFMUState");
    if (!*s) *s = malloc(sizeof(Model));
    if (!*s) return fail(c, "fmi3GetFMUState: out of memory");
    memcpy(*s, &((Instance *)c)->m, sizeof(Model));
    return fmi3OK;
}
fmi3Status fmi3SetFMUState(fmi3Instance c, fmi3FMUState s) {
    Instance *inst = c;
    if (!s) return fail(inst, "fmi3SetFMUState: no state given");
    memcpy(&inst->m, s, sizeof(Model));
    inst->failed = 0;
    return fmi3OK;
}
fmi3Status fmi3FreeFMUState(fmi3Instance c, fmi3FMUState *s) { free(*s); *s = NULL; return fmi3OK; }
fmi3Status fmi3SerializedFMUStateSize(fmi3Instance c, fmi3FMUState s, size_t *n) {
    REFUSE_AFTER_ERROR(c, "fmi3SerializedFMUStateSize");
    *n = sizeof(Model) + 4;
    return fmi3OK;
}
static const char MAGIC[4] = {'R', 'A', 'E', '3'};
fmi3Status fmi3SerializeFMUState(fmi3Instance c, fmi3FMUState s, fmi3Byte b[], size_t n) {
    REFUSE_AFTER_ERROR(c, "fmi3SerializeFMUState");
    if (n < sizeof(Model) + 4) return fail(c, "fmi3SerializeFMUState: %zu bytes are too few", n);
    memcpy(b, MAGIC, 4);
    memcpy(b + 4, s, sizeof(Model));
    return fmi3OK;
}
fmi3Status fmi3DeserializeFMUState(fmi3Instance c, const fmi3Byte b[], size_t n, fmi3FMUState *s) {
    REFUSE_AFTER_ERROR(c, "fmi3DeserializeFMUState");
    if (n != sizeof(Model) + 4 || memcmp(b, MAGIC, 4) != 0)
        return fail(c, "fmi3DeserializeFMUState: %zu bytes are no state of this model", n);
    Model *m = malloc(sizeof(Model));
    if (!m) return fail(c, "fmi3DeserializeFMUState: out of memory");
    memcpy(m, b + 4, sizeof(Model));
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
