/* The FMI 3.0 twin of bouncing_ball_me (Model Exchange only): h' = v, v' = -g, event indicator h; the event
   update of a bounce sets h := 0 and v := -e v (below v_min the ball rests); the maxBounces-th bounce (if
   maxBounces > 0) sets terminateSimulation. No state or argument checks. */
#include <stdlib.h>
#include "fmi3Functions.h"

#define FMI3_MODEL_EXCHANGE
#define FMI3_HAS_INT32
#include "fmi3_refused.h"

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

const char *fmi3GetVersion(void) { return fmi3Version; }
fmi3Status fmi3SetDebugLogging(fmi3Instance c, fmi3Boolean on, size_t n, const fmi3String cats[]) { return fmi3OK; }

fmi3Instance fmi3InstantiateModelExchange(fmi3String name, fmi3String token, fmi3String resources, fmi3Boolean visible,
                                          fmi3Boolean logging, fmi3InstanceEnvironment env, fmi3LogMessageCallback log) {
    Ball *b = calloc(1, sizeof(Ball));
    if (b) defaults(b);
    return b;
}
void fmi3FreeInstance(fmi3Instance c) { free(c); }
fmi3Status fmi3EnterInitializationMode(fmi3Instance c, fmi3Boolean tol_defined, fmi3Float64 tol, fmi3Float64 start,
                                       fmi3Boolean stop_defined, fmi3Float64 stop) {
    ((Ball *)c)->time = start;
    return fmi3OK;
}
fmi3Status fmi3ExitInitializationMode(fmi3Instance c) { return fmi3OK; }
fmi3Status fmi3Terminate(fmi3Instance c) { return fmi3OK; }
fmi3Status fmi3Reset(fmi3Instance c) { defaults(c); return fmi3OK; }

fmi3Status fmi3GetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3Float64 v[], size_t m) {
    Ball *b = c;
    for (size_t i = 0; i < n; i++) {
        switch (vr[i]) {
        case 0: v[i] = b->time; break;
        case 1: v[i] = b->h; break;
        case 2: v[i] = der_h(b); break;
        case 3: v[i] = b->v; break;
        case 4: v[i] = der_v(b); break;
        case 5: v[i] = b->g; break;
        case 6: v[i] = b->e; break;
        case 7: v[i] = b->v_min; break;
        default: return fmi3Error;
        }
    }
    return fmi3OK;
}
fmi3Status fmi3SetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t n, const fmi3Float64 v[], size_t m) {
    Ball *b = c;
    for (size_t i = 0; i < n; i++) {
        switch (vr[i]) {
        case 1: b->h = v[i]; break;
        case 3: b->v = v[i]; break;
        case 5: b->g = v[i]; break;
        case 6: b->e = v[i]; break;
        case 7: b->v_min = v[i]; break;
        default: return fmi3Error;
        }
    }
    return fmi3OK;
}
fmi3Status fmi3GetInt32(fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3Int32 v[], size_t m) {
    Ball *b = c;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] == 8) v[i] = b->max_bounces;
        else if (vr[i] == 9) v[i] = b->bounces;
        else return fmi3Error;
    }
    return fmi3OK;
}
fmi3Status fmi3SetInt32(fmi3Instance c, const fmi3ValueReference vr[], size_t n, const fmi3Int32 v[], size_t m) {
    Ball *b = c;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] == 8) b->max_bounces = v[i];
        else return fmi3Error;
    }
    return fmi3OK;
}

fmi3Status fmi3EnterEventMode(fmi3Instance c) { return fmi3OK; }
fmi3Status fmi3UpdateDiscreteStates(fmi3Instance c, fmi3Boolean *update, fmi3Boolean *stop, fmi3Boolean *nominals,
                                    fmi3Boolean *values, fmi3Boolean *defined, fmi3Float64 *next) {
    Ball *b = c;
    *update = *stop = *nominals = *values = *defined = fmi3False;
    *next = 0.0;
    if (!b->resting && b->h <= 0.0 && b->v < 0.0) {
        b->bounces++;
        b->h = 0.0;
        b->v = -b->e * b->v;
        if (b->v < b->v_min) { b->v = 0.0; b->resting = 1; }
        *values = fmi3True;
        if (b->max_bounces > 0 && b->bounces >= b->max_bounces) *stop = fmi3True;
    }
    return fmi3OK;
}
fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance c) { return fmi3OK; }
fmi3Status fmi3CompletedIntegratorStep(fmi3Instance c, fmi3Boolean no_prior, fmi3Boolean *event, fmi3Boolean *stop) {
    *event = *stop = fmi3False;
    return fmi3OK;
}
fmi3Status fmi3SetTime(fmi3Instance c, fmi3Float64 t) { ((Ball *)c)->time = t; return fmi3OK; }
fmi3Status fmi3SetContinuousStates(fmi3Instance c, const fmi3Float64 x[], size_t n) {
    Ball *b = c;
    b->h = x[0]; b->v = x[1];
    return fmi3OK;
}
fmi3Status fmi3GetContinuousStates(fmi3Instance c, fmi3Float64 x[], size_t n) {
    Ball *b = c;
    x[0] = b->h; x[1] = b->v;
    return fmi3OK;
}
fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance c, fmi3Float64 dx[], size_t n) {
    Ball *b = c;
    dx[0] = der_h(b); dx[1] = der_v(b);
    return fmi3OK;
}
fmi3Status fmi3GetEventIndicators(fmi3Instance c, fmi3Float64 z[], size_t n) {
    Ball *b = c;
    z[0] = b->resting ? 1.0 : b->h;
    return fmi3OK;
}
fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance c, fmi3Float64 x[], size_t n) {
    x[0] = x[1] = 1.0;
    return fmi3OK;
}
fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance c, size_t *n) { *n = 1; return fmi3OK; }
fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance c, size_t *n) { *n = 2; return fmi3OK; }
