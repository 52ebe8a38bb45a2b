/* The FMI 3.0 twin of van_der_pol (Model Exchange only): x0' = x1, x1' = mu (1 - x0^2) x1 - x0; a time event
   at kickTime (if > 0) adds kick to x1; every stepEventEvery-th completed integrator step (if > 0) asks for
   an event, counted in stepEvents. The discrete input pulse is refused outside Event Mode and initialization;
   the event update adds kick (pulse - its previous value) to x1. No other state or argument checks. */
#include <stdlib.h>
#include "fmi3Functions.h"

#define FMI3_MODEL_EXCHANGE
#define FMI3_HAS_INT32
#include "fmi3_refused.h"

typedef struct {
    double time, x0, x1, mu, kick_time, kick;
    int step_event_every, step_events, steps, kicked, step_event_pending, pulse, pulse_seen, continuous_mode;
} Oscillator;

static void defaults(Oscillator *o) {
    o->time = 0.0; o->x0 = 2.0; o->x1 = 0.0; o->mu = 1.0; o->kick_time = 0.0; o->kick = 0.0;
    o->step_event_every = o->step_events = o->steps = o->kicked = o->step_event_pending = 0;
    o->pulse = o->pulse_seen = o->continuous_mode = 0;
}
static double der_x0(const Oscillator *o) { return o->x1; }
static double der_x1(const Oscillator *o) { return o->mu * (1.0 - o->x0 * o->x0) * o->x1 - o->x0; }

const char *fmi3GetVersion(void) { return fmi3Version; }
fmi3Status fmi3SetDebugLogging(fmi3Instance c, fmi3Boolean on, size_t n, const fmi3String cats[]) { return fmi3OK; }

fmi3Instance fmi3InstantiateModelExchange(fmi3String name, fmi3String token, fmi3String resources, fmi3Boolean visible,
                                          fmi3Boolean logging, fmi3InstanceEnvironment env, fmi3LogMessageCallback log) {
    Oscillator *o = calloc(1, sizeof(Oscillator));
    if (o) defaults(o);
    return o;
}
void fmi3FreeInstance(fmi3Instance c) { free(c); }
fmi3Status fmi3EnterInitializationMode(fmi3Instance c, fmi3Boolean tol_defined, fmi3Float64 tol, fmi3Float64 start,
                                       fmi3Boolean stop_defined, fmi3Float64 stop) {
    ((Oscillator *)c)->time = start;
    return fmi3OK;
}
fmi3Status fmi3ExitInitializationMode(fmi3Instance c) { return fmi3OK; }
fmi3Status fmi3Terminate(fmi3Instance c) { return fmi3OK; }
fmi3Status fmi3Reset(fmi3Instance c) { defaults(c); return fmi3OK; }

fmi3Status fmi3GetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3Float64 v[], size_t m) {
    Oscillator *o = c;
    for (size_t i = 0; i < n; i++) {
        switch (vr[i]) {
        case 0: v[i] = o->time; break;
        case 1: v[i] = o->x0; break;
        case 2: v[i] = der_x0(o); break;
        case 3: v[i] = o->x1; break;
        case 4: v[i] = der_x1(o); break;
        case 5: v[i] = o->mu; break;
        case 6: v[i] = o->kick_time; break;
        case 7: v[i] = o->kick; break;
        default: return fmi3Error;
        }
    }
    return fmi3OK;
}
fmi3Status fmi3SetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t n, const fmi3Float64 v[], size_t m) {
    Oscillator *o = c;
    for (size_t i = 0; i < n; i++) {
        switch (vr[i]) {
        case 1: o->x0 = v[i]; break;
        case 3: o->x1 = v[i]; break;
        case 5: o->mu = v[i]; break;
        case 6: o->kick_time = v[i]; break;
        case 7: o->kick = v[i]; break;
        default: return fmi3Error;
        }
    }
    return fmi3OK;
}
fmi3Status fmi3GetInt32(fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3Int32 v[], size_t m) {
    Oscillator *o = c;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] == 8) v[i] = o->step_event_every;
        else if (vr[i] == 9) v[i] = o->step_events;
        else if (vr[i] == 10) v[i] = o->pulse;
        else return fmi3Error;
    }
    return fmi3OK;
}
fmi3Status fmi3SetInt32(fmi3Instance c, const fmi3ValueReference vr[], size_t n, const fmi3Int32 v[], size_t m) {
    Oscillator *o = c;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] == 8) o->step_event_every = v[i];
        else if (vr[i] == 10 && !o->continuous_mode) o->pulse = v[i];
        else return fmi3Error;
    }
    return fmi3OK;
}

fmi3Status fmi3EnterEventMode(fmi3Instance c) { ((Oscillator *)c)->continuous_mode = 0; return fmi3OK; }
fmi3Status fmi3UpdateDiscreteStates(fmi3Instance c, fmi3Boolean *update, fmi3Boolean *stop, fmi3Boolean *nominals,
                                    fmi3Boolean *values, fmi3Boolean *defined, fmi3Float64 *next) {
    Oscillator *o = c;
    *update = *stop = *nominals = *values = fmi3False;
    if (o->pulse != o->pulse_seen) {
        o->x1 += o->kick * (o->pulse - o->pulse_seen);
        o->pulse_seen = o->pulse;
        *values = fmi3True;
    }
    if (o->kick_time > 0.0 && !o->kicked && o->time >= o->kick_time) {
        o->x1 += o->kick;
        o->kicked = 1;
        *values = fmi3True;
    }
    if (o->step_event_pending) { o->step_events++; o->step_event_pending = 0; }
    *defined = o->kick_time > 0.0 && !o->kicked ? fmi3True : fmi3False;
    *next = o->kick_time;
    return fmi3OK;
}
fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance c) { ((Oscillator *)c)->continuous_mode = 1; return fmi3OK; }
fmi3Status fmi3CompletedIntegratorStep(fmi3Instance c, fmi3Boolean no_prior, fmi3Boolean *event, fmi3Boolean *stop) {
    Oscillator *o = c;
    o->steps++;
    o->step_event_pending = o->step_event_every > 0 && o->steps % o->step_event_every == 0;
    *event = o->step_event_pending ? fmi3True : fmi3False;
    *stop = fmi3False;
    return fmi3OK;
}
fmi3Status fmi3SetTime(fmi3Instance c, fmi3Float64 t) { ((Oscillator *)c)->time = t; return fmi3OK; }
fmi3Status fmi3SetContinuousStates(fmi3Instance c, const fmi3Float64 x[], size_t n) {
    Oscillator *o = c;
    o->x0 = x[0]; o->x1 = x[1];
    return fmi3OK;
}
fmi3Status fmi3GetContinuousStates(fmi3Instance c, fmi3Float64 x[], size_t n) {
    Oscillator *o = c;
    x[0] = o->x0; x[1] = o->x1;
    return fmi3OK;
}
fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance c, fmi3Float64 dx[], size_t n) {
    Oscillator *o = c;
    dx[0] = der_x0(o); dx[1] = der_x1(o);
    return fmi3OK;
}
fmi3Status fmi3GetEventIndicators(fmi3Instance c, fmi3Float64 z[], size_t n) { return n ? fmi3Error : fmi3OK; }
fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance c, fmi3Float64 x[], size_t n) {
    x[0] = x[1] = 1.0;
    return fmi3OK;
}
fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance c, size_t *n) { *n = 0; return fmi3OK; }
fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance c, size_t *n) { *n = 2; return fmi3OK; }
