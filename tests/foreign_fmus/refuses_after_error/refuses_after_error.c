/* An integrator y' = k u that checks its values and, after the first fmi2Error, refuses every call but
   fmi2Reset, fmi2SetFMUstate, fmi2FreeFMUstate and fmi2FreeInstance, as FMI 2.0 section 2.1.3 allows: "the
   simulation cannot be continued with this FMU instance". Each refusal is logged with its reason. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "fmi2Functions.h"

typedef struct { double time, y, k, u; int initialized; } Model;
typedef struct { Model m; int failed; char name[64]; const fmi2CallbackFunctions *cb; } Instance;

static void reset(Model *m) { m->time = 0.0; m->y = 0.0; m->k = 1.0; m->u = 0.5; m->initialized = 0; }

static fmi2Status fail(Instance *inst, const char *fmt, ...) {
    char text[256];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(text, sizeof text, fmt, ap);
    va_end(ap);
    inst->failed = 1;
    if (inst->cb && inst->cb->logger)
        inst->cb->logger(inst->cb->componentEnvironment, inst->name, fmi2Error, "logStatusError", "%s", text);
    return fmi2Error;
}

/* every call but the four the standard leaves open after an error starts with this */
#define REFUSE_AFTER_ERROR(c, call) \
    if (((Instance *)(c))->failed) return fail((Instance *)(c), call ": the instance failed earlier; only " \
        "fmi2Reset, fmi2SetFMUstate or fmi2FreeInstance may follow")

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }
fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cats[]) {
    REFUSE_AFTER_ERROR(c, "fmi2SetDebugLogging");
    return fmi2OK;
}

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String location,
                              const fmi2CallbackFunctions *cb, fmi2Boolean visible, fmi2Boolean logging) {
    Instance *inst = calloc(1, sizeof(Instance));
    if (!inst) return NULL;
    reset(&inst->m);
    inst->cb = cb;
    snprintf(inst->name, sizeof inst->name, "%s", name ? name : "");
    return inst;
}
void fmi2FreeInstance(fmi2Component c) { free(c); }
fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tol_defined, fmi2Real tol, fmi2Real start,
                               fmi2Boolean stop_defined, fmi2Real stop) {
    REFUSE_AFTER_ERROR(c, "fmi2SetupExperiment");
    ((Instance *)c)->m.time = start;
    return fmi2OK;
}
fmi2Status fmi2EnterInitializationMode(fmi2Component c) { REFUSE_AFTER_ERROR(c, "fmi2EnterInitializationMode"); return fmi2OK; }
fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    REFUSE_AFTER_ERROR(c, "fmi2ExitInitializationMode");
    ((Instance *)c)->m.initialized = 1;
    return fmi2OK;
}
fmi2Status fmi2Terminate(fmi2Component c) { REFUSE_AFTER_ERROR(c, "fmi2Terminate"); return fmi2OK; }
fmi2Status fmi2Reset(fmi2Component c) {
    Instance *inst = c;
    reset(&inst->m);
    inst->failed = 0;
    return fmi2OK;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[]) {
    Instance *inst = c;
    REFUSE_AFTER_ERROR(c, "fmi2GetReal");
    for (size_t i = 0; i < n; i++) {
        if (vr[i] == 0) v[i] = inst->m.k;
        else if (vr[i] == 1) v[i] = inst->m.u;
        else if (vr[i] == 2) v[i] = inst->m.y;
        else return fail(inst, "fmi2GetReal: no variable has value reference %u", vr[i]);
    }
    return fmi2OK;
}
fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real v[]) {
    Instance *inst = c;
    REFUSE_AFTER_ERROR(c, "fmi2SetReal");
    for (size_t i = 0; i < n; i++) {
        if (vr[i] == 0) {
            if (inst->m.initialized) return fail(inst, "fmi2SetReal: k is a fixed parameter, set before initialization");
            if (!(v[i] >= 0.0 && v[i] <= 10.0)) return fail(inst, "fmi2SetReal: k = %g is outside [0, 10]", v[i]);
            inst->m.k = v[i];
        } else if (vr[i] == 1) {
            if (!(v[i] >= -100.0 && v[i] <= 100.0)) return fail(inst, "fmi2SetReal: u = %g is outside [-100, 100]", v[i]);
            inst->m.u = v[i];
        } else {
            return fail(inst, "fmi2SetReal: value reference %u is no parameter or input", vr[i]);
        }
    }
    return fmi2OK;
}
fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]) {
    REFUSE_AFTER_ERROR(c, "fmi2GetInteger");
    return n ? fail(c, "fmi2GetInteger: the model has no Integer variable") : fmi2OK;
}
fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[]) {
    REFUSE_AFTER_ERROR(c, "fmi2SetInteger");
    return n ? fail(c, "fmi2SetInteger: the model has no Integer variable") : fmi2OK;
}
fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]) {
    REFUSE_AFTER_ERROR(c, "fmi2GetBoolean");
    return n ? fail(c, "fmi2GetBoolean: the model has no Boolean variable") : fmi2OK;
}
fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean v[]) {
    REFUSE_AFTER_ERROR(c, "fmi2SetBoolean");
    return n ? fail(c, "fmi2SetBoolean: the model has no Boolean variable") : fmi2OK;
}
fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[]) {
    REFUSE_AFTER_ERROR(c, "fmi2GetString");
    return n ? fail(c, "fmi2GetString: the model has no String variable") : fmi2OK;
}
fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String v[]) {
    REFUSE_AFTER_ERROR(c, "fmi2SetString");
    return n ? fail(c, "fmi2SetString: the model has no String variable") : fmi2OK;
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean no_prior) {
    Instance *inst = c;
    REFUSE_AFTER_ERROR(c, "fmi2DoStep");
    if (!inst->m.initialized) return fail(inst, "fmi2DoStep: the instance is not initialized");
    if (!(h > 0.0 && h < INFINITY)) return fail(inst, "fmi2DoStep: communicationStepSize = %g must be > 0 and finite", h);
    inst->m.y += h * inst->m.k * inst->m.u;
    inst->m.time = t + h;
    return fmi2OK;
}
fmi2Status fmi2CancelStep(fmi2Component c) { return fail(c, "fmi2CancelStep: the model steps synchronously"); }
fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *v) { return fmi2Discard; }
fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *v) {
    REFUSE_AFTER_ERROR(c, "fmi2GetRealStatus");
    if (s != fmi2LastSuccessfulTime) return fmi2Discard;
    *v = ((Instance *)c)->m.time;
    return fmi2OK;
}
fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *v) { return fmi2Discard; }
fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *v) {
    REFUSE_AFTER_ERROR(c, "fmi2GetBooleanStatus");
    if (s != fmi2Terminated) return fmi2Discard;
    *v = fmi2False;
    return fmi2OK;
}
fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *v) { return fmi2Discard; }

/* an FMU state: a copy of the model (the error flag is not part of it: restoring clears the error) */
fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *s) {
    REFUSE_AFTER_ERROR(c, "fmi2GetFMUstate");
    if (!*s) *s = malloc(sizeof(Model));
    if (!*s) return fail(c, "fmi2GetFMUstate: out of memory");
    memcpy(*s, &((Instance *)c)->m, sizeof(Model));
    return fmi2OK;
}
fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate s) {
    Instance *inst = c;
    if (!s) return fail(inst, "fmi2SetFMUstate: no state given");
    memcpy(&inst->m, s, sizeof(Model));
    inst->failed = 0;
    return fmi2OK;
}
fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *s) { free(*s); *s = NULL; return fmi2OK; }
fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate s, size_t *n) {
    REFUSE_AFTER_ERROR(c, "fmi2SerializedFMUstateSize");
    *n = sizeof(Model) + 4;
    return fmi2OK;
}
static const char MAGIC[4] = {'R', 'A', 'E', '1'};
fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate s, fmi2Byte b[], size_t n) {
    REFUSE_AFTER_ERROR(c, "fmi2SerializeFMUstate");
    if (n < sizeof(Model) + 4) return fail(c, "fmi2SerializeFMUstate: %zu bytes are too few", n);
    memcpy(b, MAGIC, 4);
    memcpy(b + 4, s, sizeof(Model));
    return fmi2OK;
}
fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte b[], size_t n, fmi2FMUstate *s) {
    REFUSE_AFTER_ERROR(c, "fmi2DeSerializeFMUstate");
    if (n != sizeof(Model) + 4 || memcmp(b, MAGIC, 4) != 0)
        return fail(c, "fmi2DeSerializeFMUstate: %zu bytes are no state of this model", n);
    Model *m = malloc(sizeof(Model));
    if (!m) return fail(c, "fmi2DeSerializeFMUstate: out of memory");
    memcpy(m, b + 4, sizeof(Model));
    *s = m;
    return fmi2OK;
}
fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu,
                                        const fmi2ValueReference z[], size_t nz, const fmi2Real du[], fmi2Real dz[]) {
    return fail(c, "fmi2GetDirectionalDerivative is not provided");
}
fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                       const fmi2Integer order[], const fmi2Real v[]) {
    return fail(c, "fmi2SetRealInputDerivatives is not provided");
}
fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                        const fmi2Integer order[], fmi2Real v[]) {
    return fail(c, "fmi2GetRealOutputDerivatives is not provided");
}
