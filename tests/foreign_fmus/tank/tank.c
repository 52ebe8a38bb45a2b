/* A tank: level' = (q_in - k_out level) / area, q_out = k_out level, explicit Euler substeps of at most
   10 ms. Every value is checked against the range its description declares, every call against FMI 2.0's
   co-simulation state machine; a refused call logs why and changes nothing. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "fmi2Functions.h"

enum state { INSTANTIATED, INITIALIZATION_MODE, STEP_MODE, TERMINATED };
static const char *STATE_NAMES[] = {"instantiated", "initialization mode", "step mode", "terminated"};

typedef struct { double time, q_in, area, k_out, level; enum state state; char name[64];
                 const fmi2CallbackFunctions *cb; } Tank;

static const struct { const char *name; double lo, hi; int fixed; } VARS[] = {
    {"q_in", 0.0, 0.1, 0}, {"area", 0.01, 100.0, 1}, {"k_out", 0.0, 10.0, 1}, {"level", 0, 0, 0}, {"q_out", 0, 0, 0}};

static void defaults(Tank *t) { t->time = 0.0; t->q_in = 0.05; t->area = 0.5; t->k_out = 0.02; t->level = 0.2; t->state = INSTANTIATED; }

static fmi2Status refuse(Tank *t, const char *fmt, ...) {
    char text[256];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(text, sizeof text, fmt, ap);
    va_end(ap);
    if (t->cb && t->cb->logger) t->cb->logger(t->cb->componentEnvironment, t->name, fmi2Error, "logStatusError", "%s", text);
    return fmi2Error;
}
static int in_state(Tank *t, const char *call, int allowed) {
    if (allowed & (1 << t->state)) return 1;
    refuse(t, "%s is not allowed in %s", call, STATE_NAMES[t->state]);
    return 0;
}
#define ALLOW(s) (1 << (s))

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }
fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cats[]) { return fmi2OK; }

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String location,
                              const fmi2CallbackFunctions *cb, fmi2Boolean visible, fmi2Boolean logging) {
    if (type != fmi2CoSimulation || !guid || strcmp(guid, "{c2d8e6b1-4f7a-4e09-9c3d-tank00000005}") != 0) return NULL;
    Tank *t = calloc(1, sizeof(Tank));
    if (!t) return NULL;
    defaults(t);
    t->cb = cb;
    snprintf(t->name, sizeof t->name, "%s", name ? name : "");
    return t;
}
void fmi2FreeInstance(fmi2Component c) { free(c); }
fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tol_defined, fmi2Real tol, fmi2Real start,
                               fmi2Boolean stop_defined, fmi2Real stop) {
    Tank *t = c;
    if (!in_state(t, "fmi2SetupExperiment", ALLOW(INSTANTIATED))) return fmi2Error;
    if (!isfinite(start)) return refuse(t, "fmi2SetupExperiment: startTime = %g is not finite", start);
    t->time = start;
    return fmi2OK;
}
fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    Tank *t = c;
    if (!in_state(t, "fmi2EnterInitializationMode", ALLOW(INSTANTIATED))) return fmi2Error;
    t->state = INITIALIZATION_MODE;
    return fmi2OK;
}
fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    Tank *t = c;
    if (!in_state(t, "fmi2ExitInitializationMode", ALLOW(INITIALIZATION_MODE))) return fmi2Error;
    t->state = STEP_MODE;
    return fmi2OK;
}
fmi2Status fmi2Terminate(fmi2Component c) {
    Tank *t = c;
    if (!in_state(t, "fmi2Terminate", ALLOW(STEP_MODE))) return fmi2Error;
    t->state = TERMINATED;
    return fmi2OK;
}
fmi2Status fmi2Reset(fmi2Component c) { defaults(c); return fmi2OK; }

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[]) {
    Tank *t = c;
    if (!in_state(t, "fmi2GetReal", ALLOW(INITIALIZATION_MODE) | ALLOW(STEP_MODE) | ALLOW(TERMINATED))) return fmi2Error;
    for (size_t i = 0; i < n; i++)
        if (vr[i] > 4) return refuse(t, "fmi2GetReal: no variable has value reference %u", vr[i]);
    for (size_t i = 0; i < n; i++) {
        switch (vr[i]) {
        case 0: v[i] = t->q_in; break;
        case 1: v[i] = t->area; break;
        case 2: v[i] = t->k_out; break;
        case 3: v[i] = t->level; break;
        default: v[i] = t->k_out * t->level;
        }
    }
    return fmi2OK;
}
fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real v[]) {
    Tank *t = c;
    /* every value is checked before any is taken: a refused call changes nothing */
    for (size_t i = 0; i < n; i++) {
        if (vr[i] > 4) return refuse(t, "fmi2SetReal: no variable has value reference %u", vr[i]);
        if (vr[i] >= 3) return refuse(t, "fmi2SetReal: %s is an output", VARS[vr[i]].name);
        if (VARS[vr[i]].fixed && t->state > INITIALIZATION_MODE)
            return refuse(t, "fmi2SetReal: %s is a fixed parameter: it is set before initialization ends", VARS[vr[i]].name);
        if (!(v[i] >= VARS[vr[i]].lo && v[i] <= VARS[vr[i]].hi))
            return refuse(t, "fmi2SetReal: %s = %g is outside its range [%g, %g]", VARS[vr[i]].name, v[i],
                          VARS[vr[i]].lo, VARS[vr[i]].hi);
    }
    if (n && t->state == TERMINATED) return refuse(t, "fmi2SetReal is not allowed in terminated");
    for (size_t i = 0; i < n; i++) {
        if (vr[i] == 0) t->q_in = v[i];
        else if (vr[i] == 1) t->area = v[i];
        else t->k_out = v[i];
    }
    return fmi2OK;
}
fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]) {
    return n ? refuse(c, "fmi2GetInteger: the tank has no Integer variable (value reference %u)", vr[0]) : fmi2OK;
}
fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[]) {
    return n ? refuse(c, "fmi2SetInteger: the tank has no Integer variable (value reference %u)", vr[0]) : fmi2OK;
}
fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]) {
    return n ? refuse(c, "fmi2GetBoolean: the tank has no Boolean variable (value reference %u)", vr[0]) : fmi2OK;
}
fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean v[]) {
    return n ? refuse(c, "fmi2SetBoolean: the tank has no Boolean variable (value reference %u)", vr[0]) : fmi2OK;
}
fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[]) {
    return n ? refuse(c, "fmi2GetString: the tank has no String variable (value reference %u)", vr[0]) : fmi2OK;
}
fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String v[]) {
    return n ? refuse(c, "fmi2SetString: the tank has no String variable (value reference %u)", vr[0]) : fmi2OK;
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real time, fmi2Real h, fmi2Boolean no_prior) {
    Tank *t = c;
    if (!in_state(t, "fmi2DoStep", ALLOW(STEP_MODE))) return fmi2Error;
    if (!(h > 0.0 && h <= 1e6)) return refuse(t, "fmi2DoStep: communicationStepSize = %g must be in (0, 1e6] s", h);
    if (!isfinite(time)) return refuse(t, "fmi2DoStep: currentCommunicationPoint = %g is not finite", time);
    int n = (int)ceil(h / 0.01);
    for (int i = 0; i < n; i++) t->level += (h / n) * (t->q_in - t->k_out * t->level) / t->area;
    t->time = time + h;
    return fmi2OK;
}
fmi2Status fmi2CancelStep(fmi2Component c) { return refuse(c, "fmi2CancelStep: the tank steps synchronously"); }
fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *v) { return fmi2Discard; }
fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *v) {
    if (s != fmi2LastSuccessfulTime) return fmi2Discard;
    *v = ((Tank *)c)->time;
    return fmi2OK;
}
fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *v) { return fmi2Discard; }
fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *v) {
    if (s != fmi2Terminated) return fmi2Discard;
    *v = fmi2False;
    return fmi2OK;
}
fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *v) { return fmi2Discard; }

/* not supported (canGetAndSetFMUstate is false) */
fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *s) { return refuse(c, "fmi2GetFMUstate is not supported"); }
fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate s) { return refuse(c, "fmi2SetFMUstate is not supported"); }
fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *s) { return refuse(c, "fmi2FreeFMUstate is not supported"); }
fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate s, size_t *n) { return refuse(c, "fmi2SerializedFMUstateSize is not supported"); }
fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate s, fmi2Byte b[], size_t n) { return refuse(c, "fmi2SerializeFMUstate is not supported"); }
fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte b[], size_t n, fmi2FMUstate *s) { return refuse(c, "fmi2DeSerializeFMUstate is not supported"); }
fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu,
                                        const fmi2ValueReference z[], size_t nz, const fmi2Real du[], fmi2Real dz[]) {
    return refuse(c, "fmi2GetDirectionalDerivative is not provided");
}
fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                       const fmi2Integer order[], const fmi2Real v[]) {
    return refuse(c, "fmi2SetRealInputDerivatives is not provided");
}
fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                        const fmi2Integer order[], fmi2Real v[]) {
    return refuse(c, "fmi2GetRealOutputDerivatives is not provided");
}
