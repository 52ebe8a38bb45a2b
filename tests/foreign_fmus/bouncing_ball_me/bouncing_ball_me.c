/* A bouncing ball, FMI 2.0 Model Exchange only: h' = v, v' = -g, event indicator h. At the state event
   (h <= 0 and falling) the event update sets h := 0 and v := -e v; below v_min the ball rests (h = v = 0, no
   more dynamics). The maxBounces-th bounce (if maxBounces > 0) asks to end the simulation. Written the way many
   tools' FMUs are: no state or argument checks. */
#include <stdlib.h>
#include "fmi2Functions.h"

#define FMI2_MODEL_EXCHANGE
#define FMI2_HAS_INTEGER
#include "fmi2_refused.h"

typedef struct {
    double time, h, v, g, e, v_min;
    int max_bounces, bounces, resting;
} Ball;

static void defaults(Ball *b) {
    b->time = 0.0; b->h = 1.0; b->v = 0.0; b->g = 9.81; b->e = 0.7; b->v_min = 0.1;
    b->max_bounces = 0; b->bounces = 0; b->resting = 0;
}
static double der_h(const Ball *b) { return b->resting ? 0.0 : b->v; }
static double der_v(const Ball *b) { return b->resting ? 0.0 : -b->g; }

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }
fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cats[]) { return fmi2OK; }

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String location,
                              const fmi2CallbackFunctions *cb, fmi2Boolean visible, fmi2Boolean logging) {
    Ball *b = calloc(1, sizeof(Ball));
    if (b) defaults(b);
    return b;
}
void fmi2FreeInstance(fmi2Component c) { free(c); }
fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tol_defined, fmi2Real tol, fmi2Real start,
                               fmi2Boolean stop_defined, fmi2Real stop) {
    ((Ball *)c)->time = start;
    return fmi2OK;
}
fmi2Status fmi2EnterInitializationMode(fmi2Component c) { return fmi2OK; }
fmi2Status fmi2ExitInitializationMode(fmi2Component c) { return fmi2OK; }
fmi2Status fmi2Terminate(fmi2Component c) { return fmi2OK; }
fmi2Status fmi2Reset(fmi2Component c) { defaults(c); return fmi2OK; }

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[]) {
    Ball *b = c;
    for (size_t i = 0; i < n; i++) {
        switch (vr[i]) {
        case 0: v[i] = b->h; break;
        case 1: v[i] = der_h(b); break;
        case 2: v[i] = b->v; break;
        case 3: v[i] = der_v(b); break;
        case 4: v[i] = b->g; break;
        case 5: v[i] = b->e; break;
        case 6: v[i] = b->v_min; break;
        default: return fmi2Error;
        }
    }
    return fmi2OK;
}
fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real v[]) {
    Ball *b = c;
    for (size_t i = 0; i < n; i++) {
        switch (vr[i]) {
        case 0: b->h = v[i]; break;
        case 2: b->v = v[i]; break;
        case 4: b->g = v[i]; break;
        case 5: b->e = v[i]; break;
        case 6: b->v_min = v[i]; break;
        default: return fmi2Error;
        }
    }
    return fmi2OK;
}
fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]) {
    Ball *b = c;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] == 7) v[i] = b->max_bounces;
        else if (vr[i] == 8) v[i] = b->bounces;
        else return fmi2Error;
    }
    return fmi2OK;
}
fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[]) {
    Ball *b = c;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] == 7) b->max_bounces = v[i];
        else return fmi2Error;
    }
    return fmi2OK;
}

fmi2Status fmi2EnterEventMode(fmi2Component c) { return fmi2OK; }
fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo *info) {
    Ball *b = c;
    info->newDiscreteStatesNeeded = fmi2False;
    info->terminateSimulation = fmi2False;
    info->nominalsOfContinuousStatesChanged = fmi2False;
    info->valuesOfContinuousStatesChanged = fmi2False;
    info->nextEventTimeDefined = fmi2False;
    info->nextEventTime = 0.0;
    if (!b->resting && b->h <= 0.0 && b->v < 0.0) {
        b->bounces++;
        b->h = 0.0;
        b->v = -b->e * b->v;
        if (b->v < b->v_min) { b->v = 0.0; b->resting = 1; }
        info->valuesOfContinuousStatesChanged = fmi2True;
        if (b->max_bounces > 0 && b->bounces >= b->max_bounces) info->terminateSimulation = fmi2True;
    }
    return fmi2OK;
}
fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c) { return fmi2OK; }
fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean no_prior, fmi2Boolean *event, fmi2Boolean *stop) {
    *event = fmi2False;
    *stop = fmi2False;
    return fmi2OK;
}
fmi2Status fmi2SetTime(fmi2Component c, fmi2Real t) { ((Ball *)c)->time = t; return fmi2OK; }
fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t n) {
    Ball *b = c;
    b->h = x[0]; b->v = x[1];
    return fmi2OK;
}
fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t n) {
    Ball *b = c;
    x[0] = b->h; x[1] = b->v;
    return fmi2OK;
}
fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real dx[], size_t n) {
    Ball *b = c;
    dx[0] = der_h(b); dx[1] = der_v(b);
    return fmi2OK;
}
fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real z[], size_t n) {
    Ball *b = c;
    z[0] = b->resting ? 1.0 : b->h;
    return fmi2OK;
}
fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x[], size_t n) {
    x[0] = x[1] = 1.0;
    return fmi2OK;
}
