/* Any FMI 2.0 description's binary: a table of (value reference, type) -> value, filled by the set calls;
   a get of a value never set gives 0, false or "". Every call returns fmi2OK, but fmi2DoStep as
   resources/step.txt asks when the FMU has one ("FROM STATUS TERMINATE": every step from t >= FROM returns
   STATUS, logged; a warning's step is done, the others' are not; after a discard fmi2Terminated is
   TERMINATE). The FMU state is a copy of the table. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "fmi2Functions.h"

#define SLOTS 512
#define TEXT 64

enum kind { REAL, INTEGER, BOOLEAN, STRING };
typedef struct { unsigned vr; int kind, used; double r; int i; char s[TEXT]; } Slot;
typedef struct { Slot slot[SLOTS]; double time; } Table;
/* an instance: its table first (the FMU state), then what resources/step.txt asks of fmi2DoStep */
typedef struct { Table table; int has_rule, status, terminate, refused; double from;
                 const fmi2CallbackFunctions *cb; char name[TEXT]; } Instance;

static void read_rule(Instance *in, const char *location) {
    char path[4096];
    if (!location || strncmp(location, "file://", 7)) return;
    snprintf(path, sizeof path, "%s/step.txt", location + 7);
    FILE *f = fopen(path, "r");
    if (!f) return;
    in->has_rule = fscanf(f, "%lf %d %d", &in->from, &in->status, &in->terminate) == 3;
    fclose(f);
}

static Slot *slot(Table *t, unsigned vr, int kind, int create) {
    Slot *free_slot = NULL;
    for (int k = 0; k < SLOTS; k++) {
        Slot *s = &t->slot[k];
        if (s->used && s->vr == vr && s->kind == kind) return s;
        if (!s->used && !free_slot) free_slot = s;
    }
    if (!create || !free_slot) return NULL;
    memset(free_slot, 0, sizeof *free_slot);
    free_slot->used = 1; free_slot->vr = vr; free_slot->kind = kind;
    return free_slot;
}

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }
fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cats[]) { return fmi2OK; }
fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String location,
                              const fmi2CallbackFunctions *cb, fmi2Boolean visible, fmi2Boolean logging) {
    Instance *in = calloc(1, sizeof(Instance));
    if (!in) return NULL;
    in->cb = cb;
    strncpy(in->name, name ? name : "", TEXT - 1);
    read_rule(in, location);
    return in;
}
void fmi2FreeInstance(fmi2Component c) { free(c); }
fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tol_defined, fmi2Real tol, fmi2Real start,
                               fmi2Boolean stop_defined, fmi2Real stop) { ((Table *)c)->time = start; return fmi2OK; }
fmi2Status fmi2EnterInitializationMode(fmi2Component c) { return fmi2OK; }
fmi2Status fmi2ExitInitializationMode(fmi2Component c) { return fmi2OK; }
fmi2Status fmi2Terminate(fmi2Component c) { return fmi2OK; }
fmi2Status fmi2Reset(fmi2Component c) { memset(c, 0, sizeof(Table)); ((Instance *)c)->refused = 0; return fmi2OK; }

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[]) {
    for (size_t i = 0; i < n; i++) { Slot *s = slot(c, vr[i], REAL, 0); v[i] = s ? s->r : 0.0; }
    return fmi2OK;
}
fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real v[]) {
    for (size_t i = 0; i < n; i++) { Slot *s = slot(c, vr[i], REAL, 1); if (s) s->r = v[i]; }
    return fmi2OK;
}
fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]) {
    for (size_t i = 0; i < n; i++) { Slot *s = slot(c, vr[i], INTEGER, 0); v[i] = s ? s->i : 0; }
    return fmi2OK;
}
fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[]) {
    for (size_t i = 0; i < n; i++) { Slot *s = slot(c, vr[i], INTEGER, 1); if (s) s->i = v[i]; }
    return fmi2OK;
}
fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]) {
    for (size_t i = 0; i < n; i++) { Slot *s = slot(c, vr[i], BOOLEAN, 0); v[i] = s ? s->i : 0; }
    return fmi2OK;
}
fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean v[]) {
    for (size_t i = 0; i < n; i++) { Slot *s = slot(c, vr[i], BOOLEAN, 1); if (s) s->i = v[i] != 0; }
    return fmi2OK;
}
fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[]) {
    for (size_t i = 0; i < n; i++) { Slot *s = slot(c, vr[i], STRING, 1); v[i] = s ? s->s : ""; }
    return fmi2OK;
}
fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String v[]) {
    for (size_t i = 0; i < n; i++) {
        Slot *s = slot(c, vr[i], STRING, 1);
        if (s && v[i]) { strncpy(s->s, v[i], TEXT - 1); s->s[TEXT - 1] = '\0'; }
    }
    return fmi2OK;
}
fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean no_prior) {
    Instance *in = c;
    int ruled = in->has_rule && t >= in->from && in->status != fmi2OK;
    in->refused = ruled && in->status != fmi2Warning;
    if (ruled && in->cb && in->cb->logger)
        in->cb->logger(in->cb->componentEnvironment, in->name, (fmi2Status)in->status, "logStatus",
                       "fmi2DoStep(%g, %g): status %d for every step from t = %g (resources/step.txt)", t, h,
                       in->status, in->from);
    if (in->refused) return (fmi2Status)in->status;
    in->table.time = t + h;
    return ruled ? fmi2Warning : fmi2OK;
}
fmi2Status fmi2CancelStep(fmi2Component c) { return fmi2OK; }
fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *v) { return fmi2Discard; }
fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *v) { *v = ((Table *)c)->time; return fmi2OK; }
fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *v) { return fmi2Discard; }
fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *v) {
    Instance *in = c;
    *v = s == fmi2Terminated && in->refused && in->status == fmi2Discard && in->terminate ? fmi2True : fmi2False;
    return fmi2OK;
}
fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *v) { return fmi2Discard; }
fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *s) {
    if (!*s) *s = malloc(sizeof(Table));
    if (!*s) return fmi2Error;
    memcpy(*s, c, sizeof(Table));
    return fmi2OK;
}
fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate s) { if (s) memcpy(c, s, sizeof(Table)); return fmi2OK; }
fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *s) { free(*s); *s = NULL; return fmi2OK; }
fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate s, size_t *n) { *n = sizeof(Table); return fmi2OK; }
fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate s, fmi2Byte b[], size_t n) {
    memcpy(b, s, n < sizeof(Table) ? n : sizeof(Table));
    return fmi2OK;
}
fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte b[], size_t n, fmi2FMUstate *s) {
    Table *t = calloc(1, sizeof(Table));
    if (!t) return fmi2Error;
    memcpy(t, b, n < sizeof(Table) ? n : sizeof(Table));
    for (int k = 0; k < SLOTS; k++) t->slot[k].s[TEXT - 1] = '\0';   /* whatever the bytes, strings end */
    *s = t;
    return fmi2OK;
}
fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu,
                                        const fmi2ValueReference z[], size_t nz, const fmi2Real du[], fmi2Real dz[]) { return fmi2Error; }
fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                       const fmi2Integer order[], const fmi2Real v[]) { return fmi2Error; }
fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                        const fmi2Integer order[], fmi2Real v[]) { return fmi2Error; }
