/* A Van der Pol oscillator, FMI 2.0 Model Exchange only: x0' = x1, x1' = mu (1 - x0^2) x1 - x0. A time event
   at kickTime (if > 0: nextEventTime) adds kick to x1; every stepEventEvery-th completed integrator step (if
   > 0) asks for an event, counted in stepEvents. The discrete input pulse is refused outside Event Mode and
   initialization (FMI 2.0 section 3.2.3: a discrete input changes only at events); the event update adds
   kick (pulse - its previous value) to x1. No other state or argument checks. */
#include <stdlib.h>
#include "fmi2Functions.h"

#define FMI2_MODEL_EXCHANGE
#define FMI2_HAS_INTEGER
#include "fmi2_refused.h"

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

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }
fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cats[]) { return fmi2OK; }

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String location,
                              const fmi2CallbackFunctions *cb, fmi2Boolean visible, fmi2Boolean logging) {
    Oscillator *o = calloc(1, sizeof(Oscillator));
    if (o) defaults(o);
    return o;
}
void fmi2FreeInstance(fmi2Component c) { free(c); }
fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tol_defined, fmi2Real tol, fmi2Real start,
                               fmi2Boolean stop_defined, fmi2Real stop) {
    ((Oscillator *)c)->time = start;
    return fmi2OK;
}
fmi2Status fmi2EnterInitializationMode(fmi2Component c) { return fmi2OK; }
fmi2Status fmi2ExitInitializationMode(fmi2Component c) { return fmi2OK; }
fmi2Status fmi2Terminate(fmi2Component c) { return fmi2OK; }
fmi2Status fmi2Reset(fmi2Component c) { defaults(c); return fmi2OK; }

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[]) {
    Oscillator *o = c;
    for (size_t i = 0; i < n; i++) {
        switch (vr[i]) {
        case 0: v[i] = o->x0; break;
        case 1: v[i] = der_x0(o); break;
        case 2: v[i] = o->x1; break;
        case 3: v[i] = der_x1(o); break;
        case 4: v[i] = o->mu; break;
        case 5: v[i] = o->kick_time; break;
        case 6: v[i] = o->kick; break;
        default: return fmi2Error;
        }
    }
    return fmi2OK;
}
fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real v[]) {
    Oscillator *o = c;
    for (size_t i = 0; i < n; i++) {
        switch (vr[i]) {
        case 0: o->x0 = v[i]; break;
        case 2: o->x1 = v[i]; break;
        case 4: o->mu = v[i]; break;
        case 5: o->kick_time = v[i]; break;
        case 6: o->kick = v[i]; break;
        default: return fmi2Error;
        }
    }
    return fmi2OK;
}
fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]) {
    Oscillator *o = c;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] == 7) v[i] = o->step_event_every;
        else if (vr[i] == 8) v[i] = o->step_events;
        else if (vr[i] == 9) v[i] = o->pulse;
        else return fmi2Error;
    }
    return fmi2OK;
}
fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[]) {
    Oscillator *o = c;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] == 7) o->step_event_every = v[i];
        else if (vr[i] == 9 && !o->continuous_mode) o->pulse = v[i];
        else return fmi2Error;
    }
    return fmi2OK;
}

fmi2Status fmi2EnterEventMode(fmi2Component c) { ((Oscillator *)c)->continuous_mode = 0; return fmi2OK; }
fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo *info) {
    Oscillator *o = c;
    info->newDiscreteStatesNeeded = fmi2False;
    info->terminateSimulation = fmi2False;
    info->nominalsOfContinuousStatesChanged = fmi2False;
    info->valuesOfContinuousStatesChanged = fmi2False;
    if (o->pulse != o->pulse_seen) {
        o->x1 += o->kick * (o->pulse - o->pulse_seen);
        o->pulse_seen = o->pulse;
        info->valuesOfContinuousStatesChanged = fmi2True;
    }
    if (o->kick_time > 0.0 && !o->kicked && o->time >= o->kick_time) {
        o->x1 += o->kick;
        o->kicked = 1;
        info->valuesOfContinuousStatesChanged = fmi2True;
    }
    if (o->step_event_pending) { o->step_events++; o->step_event_pending = 0; }
    info->nextEventTimeDefined = o->kick_time > 0.0 && !o->kicked;
    info->nextEventTime = o->kick_time;
    return fmi2OK;
}
fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c) { ((Oscillator *)c)->continuous_mode = 1; return fmi2OK; }
fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean no_prior, fmi2Boolean *event, fmi2Boolean *stop) {
    Oscillator *o = c;
    o->steps++;
    o->step_event_pending = o->step_event_every > 0 && o->steps % o->step_event_every == 0;
    *event = o->step_event_pending ? fmi2True : fmi2False;
    *stop = fmi2False;
    return fmi2OK;
}
fmi2Status fmi2SetTime(fmi2Component c, fmi2Real t) { ((Oscillator *)c)->time = t; return fmi2OK; }
fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t n) {
    Oscillator *o = c;
    o->x0 = x[0]; o->x1 = x[1];
    return fmi2OK;
}
fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t n) {
    Oscillator *o = c;
    x[0] = o->x0; x[1] = o->x1;
    return fmi2OK;
}
fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real dx[], size_t n) {
    Oscillator *o = c;
    dx[0] = der_x0(o); dx[1] = der_x1(o);
    return fmi2OK;
}
fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real z[], size_t n) { return n ? fmi2Error : fmi2OK; }
fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x[], size_t n) {
    x[0] = x[1] = 1.0;
    return fmi2OK;
}
