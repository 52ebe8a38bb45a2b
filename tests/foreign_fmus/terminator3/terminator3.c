/* The FMI 3.0 twin of terminator: x' = 1 (x += h per step); the fmi3DoStep that reaches stopRequestTime
   sets terminateSimulation = true and returns fmi3OK (FMI 3.0 section 4.2.1). No state or argument checks. */
#include <stdlib.h>
#include "fmi3Functions.h"

#define FMI3_CO_SIMULATION
#include "fmi3_refused.h"

typedef struct { double time, x, stop_request_time; int terminated; } Instance;

const char *fmi3GetVersion(void) { return fmi3Version; }
fmi3Status fmi3SetDebugLogging(fmi3Instance c, fmi3Boolean on, size_t n, const fmi3String cats[]) { return fmi3OK; }

fmi3Instance fmi3InstantiateCoSimulation(fmi3String name, fmi3String token, fmi3String resources, fmi3Boolean visible,
                                         fmi3Boolean logging, fmi3Boolean event_mode, fmi3Boolean early_return,
                                         const fmi3ValueReference required[], size_t n_required,
                                         fmi3InstanceEnvironment env, fmi3LogMessageCallback log,
                                         fmi3IntermediateUpdateCallback update) {
    Instance *inst = calloc(1, sizeof(Instance));
    if (inst) inst->stop_request_time = 8.8;
    return inst;
}
void fmi3FreeInstance(fmi3Instance c) { free(c); }
fmi3Status fmi3EnterInitializationMode(fmi3Instance c, fmi3Boolean tol_defined, fmi3Float64 tol, fmi3Float64 start,
                                       fmi3Boolean stop_defined, fmi3Float64 stop) {
    ((Instance *)c)->time = start;
    return fmi3OK;
}
fmi3Status fmi3ExitInitializationMode(fmi3Instance c) { return fmi3OK; }
fmi3Status fmi3Terminate(fmi3Instance c) { return fmi3OK; }
fmi3Status fmi3Reset(fmi3Instance c) {
    Instance *inst = c;
    inst->time = inst->x = 0.0; inst->terminated = 0; inst->stop_request_time = 8.8;
    return fmi3OK;
}

fmi3Status fmi3GetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3Float64 v[], size_t m) {
    Instance *inst = c;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] == 0) v[i] = inst->time;
        else if (vr[i] == 1) v[i] = inst->x;
        else if (vr[i] == 2) v[i] = inst->stop_request_time;
        else return fmi3Error;
    }
    return fmi3OK;
}
fmi3Status fmi3SetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t n, const fmi3Float64 v[], size_t m) {
    Instance *inst = c;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] == 1) inst->x = v[i];
        else if (vr[i] == 2) inst->stop_request_time = v[i];
        else return fmi3Error;
    }
    return fmi3OK;
}

fmi3Status fmi3DoStep(fmi3Instance c, fmi3Float64 t, fmi3Float64 h, fmi3Boolean no_prior, fmi3Boolean *event,
                      fmi3Boolean *stop, fmi3Boolean *early, fmi3Float64 *last) {
    Instance *inst = c;
    if (inst->terminated) return fmi3Error;
    inst->x += h;
    inst->time = t + h;
    inst->terminated = inst->time >= inst->stop_request_time;
    *event = fmi3False;
    *stop = inst->terminated ? fmi3True : fmi3False;
    *early = fmi3False;
    *last = inst->time;
    return fmi3OK;
}
