/* Any FMI 3.0 description's binary: a table of (value reference, type) -> values, filled by the set calls
   (a get of values never set gives zeros, false, "" or no bytes), an array's size from
   resources/sizes.txt. Every call returns fmi3OK, but fmi3DoStep as resources/step.txt asks when the FMU has
   one ("FROM STATUS TERMINATE": every step from t >= FROM returns STATUS, logged, and sets
   terminateSimulation to TERMINATE; the step of an OK or a warning is done, the others' are not). The FMU
   state is a copy of the table. */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "fmi3FunctionTypes.h"

#define SLOTS 256
#define ELEMENTS 64
#define TEXT 64
#define SIZES 256

enum kind { F64, F32, I8, U8, I16, U16, I32, U32, I64, U64, BOOL, STR, BIN, CLOCK };
typedef struct { unsigned vr; int kind, used; double f[ELEMENTS]; int64_t i[ELEMENTS]; uint64_t u[ELEMENTS];
                 char s[TEXT]; size_t nbytes; } Slot;
typedef struct { Slot slot[SLOTS]; double time; unsigned size_vr[SIZES]; size_t size_n[SIZES]; int n_sizes; } Table;
/* an instance: its table first (the FMU state), then what resources/step.txt asks of fmi3DoStep */
typedef struct { Table table; int has_rule, status, terminate; double from; fmi3InstanceEnvironment env;
                 fmi3LogMessageCallback log; } Instance;

static Slot *slot(Table *t, unsigned vr, int kind) {
    Slot *free_slot = NULL;
    for (int k = 0; k < SLOTS; k++) {
        Slot *s = &t->slot[k];
        if (s->used && s->vr == vr && s->kind == kind) return s;
        if (!s->used && !free_slot) free_slot = s;
    }
    if (!free_slot) return NULL;
    memset(free_slot, 0, sizeof *free_slot);
    free_slot->used = 1; free_slot->vr = vr; free_slot->kind = kind;
    return free_slot;
}

static size_t size_of(Table *t, unsigned vr) {
    for (int k = 0; k < t->n_sizes; k++) if (t->size_vr[k] == vr) return t->size_n[k];
    return 1;
}

/* the values of vrs[0..nvr) laid out in order, each vr's count from sizes.txt: the k-th value's slot and
   element, or NULL when the values do not fit */
static Slot *element(Table *t, const fmi3ValueReference vr[], size_t nvr, size_t nv, size_t k, int kind, size_t *e) {
    size_t at = 0;
    for (size_t j = 0; j < nvr; j++) {
        size_t n = size_of(t, vr[j]);
        if (k < at + n) { *e = k - at; return *e < ELEMENTS ? slot(t, vr[j], kind) : NULL; }
        at += n;
    }
    return NULL;
}

#define NUMERIC(T, NAME, KIND, FIELD)                                                                      \
    fmi3Status fmi3Get##NAME(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, T v[], size_t nv) { \
        for (size_t k = 0; k < nv; k++) { size_t e; Slot *s = element(c, vr, nvr, nv, k, KIND, &e);        \
                                          v[k] = s ? (T)s->FIELD[e] : (T)0; }                               \
        return fmi3OK;                                                                                      \
    }                                                                                                       \
    fmi3Status fmi3Set##NAME(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const T v[], size_t nv) { \
        for (size_t k = 0; k < nv; k++) { size_t e; Slot *s = element(c, vr, nvr, nv, k, KIND, &e);        \
                                          if (s) s->FIELD[e] = v[k]; }                                      \
        return fmi3OK;                                                                                      \
    }
NUMERIC(fmi3Float64, Float64, F64, f)
NUMERIC(fmi3Float32, Float32, F32, f)
NUMERIC(fmi3Int8, Int8, I8, i)
NUMERIC(fmi3UInt8, UInt8, U8, u)
NUMERIC(fmi3Int16, Int16, I16, i)
NUMERIC(fmi3UInt16, UInt16, U16, u)
NUMERIC(fmi3Int32, Int32, I32, i)
NUMERIC(fmi3UInt32, UInt32, U32, u)
NUMERIC(fmi3Int64, Int64, I64, i)
NUMERIC(fmi3UInt64, UInt64, U64, u)
NUMERIC(fmi3Boolean, Boolean, BOOL, i)
NUMERIC(fmi3Clock, Clock, CLOCK, i)

fmi3Status fmi3GetString(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3String v[], size_t nv) {
    for (size_t k = 0; k < nv; k++) { size_t e; Slot *s = element(c, vr, nvr, nv, k, STR, &e); v[k] = s && !e ? s->s : ""; }
    return fmi3OK;
}
fmi3Status fmi3SetString(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const fmi3String v[], size_t nv) {
    for (size_t k = 0; k < nv; k++) {
        size_t e;
        Slot *s = element(c, vr, nvr, nv, k, STR, &e);
        if (s && !e && v[k]) { strncpy(s->s, v[k], TEXT - 1); s->s[TEXT - 1] = '\0'; }
    }
    return fmi3OK;
}
fmi3Status fmi3GetBinary(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, size_t sizes[], fmi3Binary v[],
                         size_t nv) {
    for (size_t k = 0; k < nv; k++) {
        size_t e;
        Slot *s = element(c, vr, nvr, nv, k, BIN, &e);
        v[k] = s && !e ? (fmi3Binary)s->s : (fmi3Binary)"";
        sizes[k] = s && !e ? s->nbytes : 0;
    }
    return fmi3OK;
}
fmi3Status fmi3SetBinary(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const size_t sizes[],
                         const fmi3Binary v[], size_t nv) {
    for (size_t k = 0; k < nv; k++) {
        size_t e;
        Slot *s = element(c, vr, nvr, nv, k, BIN, &e);
        if (s && !e) { s->nbytes = sizes[k] < TEXT ? sizes[k] : TEXT; memcpy(s->s, v[k], s->nbytes); }
    }
    return fmi3OK;
}

static void read_rule(Instance *in, const char *resources) {
    char path[4096];
    if (!resources) return;
    snprintf(path, sizeof path, "%sstep.txt", resources);
    FILE *f = fopen(path, "r");
    if (!f) return;
    in->has_rule = fscanf(f, "%lf %d %d", &in->from, &in->status, &in->terminate) == 3;
    fclose(f);
}

static void read_sizes(Table *t, const char *resources) {
    char path[4096];
    if (!resources) return;
    snprintf(path, sizeof path, "%ssizes.txt", resources);
    FILE *f = fopen(path, "r");
    if (!f) return;
    unsigned vr;
    unsigned long n;
    while (t->n_sizes < SIZES && fscanf(f, "%u %lu", &vr, &n) == 2) {
        t->size_vr[t->n_sizes] = vr;
        t->size_n[t->n_sizes++] = n;
    }
    fclose(f);
}

fmi3GetVersionTYPE fmi3GetVersion;
const char *fmi3GetVersion(void) { return "3.0"; }
fmi3InstantiateCoSimulationTYPE fmi3InstantiateCoSimulation;
fmi3Instance fmi3InstantiateCoSimulation(fmi3String name, fmi3String token, fmi3String resources, fmi3Boolean visible,
                                         fmi3Boolean logging, fmi3Boolean event_mode, fmi3Boolean early_return,
                                         const fmi3ValueReference required[], size_t n_required,
                                         fmi3InstanceEnvironment env, fmi3LogMessageCallback log,
                                         fmi3IntermediateUpdateCallback update) {
    Instance *in = calloc(1, sizeof(Instance));
    if (!in) return NULL;
    read_sizes(&in->table, resources);
    read_rule(in, resources);
    in->env = env;
    in->log = log;
    return in;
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
    ((Table *)c)->time = start;
    return fmi3OK;
}
fmi3Status fmi3ExitInitializationMode(fmi3Instance c) { return fmi3OK; }
fmi3Status fmi3EnterStepMode(fmi3Instance c) { return fmi3OK; }
fmi3Status fmi3Terminate(fmi3Instance c) { return fmi3OK; }
fmi3Status fmi3Reset(fmi3Instance c) {
    Table *t = c;
    memset(t->slot, 0, sizeof t->slot);
    t->time = 0.0;
    return fmi3OK;
}
fmi3Status fmi3DoStep(fmi3Instance c, fmi3Float64 t, fmi3Float64 h, fmi3Boolean no_prior, fmi3Boolean *event_needed,
                      fmi3Boolean *terminate, fmi3Boolean *early_return, fmi3Float64 *last_time) {
    Instance *in = c;
    int ruled = in->has_rule && t >= in->from;
    int done = !ruled || in->status <= fmi3Warning;
    if (ruled && in->log) {
        char message[160];
        snprintf(message, sizeof message, "fmi3DoStep(%g, %g): status %d%s for every step from t = %g "
                 "(resources/step.txt)", t, h, in->status, in->terminate ? " and terminateSimulation" : "", in->from);
        in->log(in->env, (fmi3Status)in->status, "logStatus", message);
    }
    if (done) in->table.time = t + h;
    *event_needed = fmi3False;
    *terminate = ruled && in->terminate ? fmi3True : fmi3False;
    *early_return = fmi3False;
    *last_time = in->table.time;
    return ruled ? (fmi3Status)in->status : fmi3OK;
}
fmi3Status fmi3GetFMUState(fmi3Instance c, fmi3FMUState *s) {
    if (!*s) *s = malloc(sizeof(Table));
    if (!*s) return fmi3Error;
    memcpy(*s, c, sizeof(Table));
    return fmi3OK;
}
fmi3Status fmi3SetFMUState(fmi3Instance c, fmi3FMUState s) { if (s) memcpy(c, s, sizeof(Table)); return fmi3OK; }
fmi3Status fmi3FreeFMUState(fmi3Instance c, fmi3FMUState *s) { free(*s); *s = NULL; return fmi3OK; }
fmi3Status fmi3SerializedFMUStateSize(fmi3Instance c, fmi3FMUState s, size_t *n) { *n = sizeof(Table); return fmi3OK; }
fmi3Status fmi3SerializeFMUState(fmi3Instance c, fmi3FMUState s, fmi3Byte b[], size_t n) {
    memcpy(b, s, n < sizeof(Table) ? n : sizeof(Table));
    return fmi3OK;
}
fmi3Status fmi3DeserializeFMUState(fmi3Instance c, const fmi3Byte b[], size_t n, fmi3FMUState *s) {
    Table *t = malloc(sizeof(Table));
    if (!t) return fmi3Error;
    memcpy(t, c, sizeof(Table));                         /* the sizes stay this instance's */
    memcpy(t->slot, b, n < sizeof t->slot ? n : sizeof t->slot);
    for (int k = 0; k < SLOTS; k++) { t->slot[k].s[TEXT - 1] = '\0'; if (t->slot[k].nbytes > TEXT) t->slot[k].nbytes = TEXT; }
    *s = t;
    return fmi3OK;
}

/* the rest of the FMI 3.0 API */
#define NOT_PROVIDED(f) fmi3Status f(void) { return fmi3Error; }
NOT_PROVIDED(fmi3EnterEventMode) NOT_PROVIDED(fmi3GetNumberOfVariableDependencies) NOT_PROVIDED(fmi3GetVariableDependencies)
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
