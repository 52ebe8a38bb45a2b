/* FMI 3.0 Co-Simulation with a parameter, an input, an output and a local of every FMI 3.0 type but Clock
   (modelDescription.xml): type k (0 Float64, 1 Float32, 2 Int8 ... 9 UInt64, 10 Boolean, 11 String,
   12 Binary, 13 Enumeration) has its parameter, input, output and local at value references 4k+1 ... 4k+4.
   Numbers: y = u + p + steps (integers wrap at their width: the sum is taken modulo 2^64 and narrowed,
   floats add steps/2 in their own precision), Boolean u xor p, String "p:u", Binary p followed by u,
   Enumeration u; the locals count the steps. A value is refused (fmi3Error) only where the variable
   cannot take it: an output or local, a parameter after initialization, a text of 64 bytes or more,
   more than 64 bytes of Binary. The FMU state is a copy of the model, a serialized one its bytes. */
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "fmi3FunctionTypes.h"

enum { P, U, Y, L };          /* the four variables of a type: parameter, input, output, local */
enum { F64, F32, I8, U8, I16, U16, I32, U32, I64, U64, B, S, BIN, E, N_TYPES };
#define TEXT 160              /* a String value's bytes; p and u take fewer than INPUT of them */
#define INPUT 64
#define BYTES 128             /* a Binary value's bytes; p and u take at most INPUT of them */

typedef struct {
    double time;
    uint64_t steps;
    bool initialized;
    double f64[4];
    float f32[4];
    int8_t i8[4];
    uint8_t u8[4];
    int16_t i16[4];
    uint16_t u16[4];
    int32_t i32[4];
    uint32_t u32[4];
    int64_t i64[4];
    uint64_t u64[4];
    bool b[4];
    char s[4][TEXT];
    uint8_t bin[4][BYTES];
    size_t bin_size[4];
    int64_t e[4];
} Model;

static void reset(Model *m) {
    static const uint8_t p_bin[] = {0x00, 0xff, 0x10}, u_bin[] = {0xab, 0xcd};
    memset(m, 0, sizeof *m);
    m->f64[P] = 1.5;                      m->f64[U] = 0.25;
    m->f32[P] = 0.1f;                     m->f32[U] = 0.2f;
    m->i8[P] = 120;                       m->i8[U] = 7;
    m->u8[P] = 250;                       m->u8[U] = 5;
    m->i16[P] = -32000;                   m->i16[U] = -768;
    m->u16[P] = 1000;                     m->u16[U] = 0;
    m->i32[P] = 2147483647;               m->i32[U] = 0;
    m->u32[P] = 4000000000u;              m->u32[U] = 294967295u;
    m->i64[P] = 9007199254740993LL;       m->i64[U] = 0;
    m->u64[P] = 18446744073709551615ULL;  m->u64[U] = 0;
    m->b[P] = true;                       m->b[U] = false;
    strcpy(m->s[P], "p");                 strcpy(m->s[U], "u");
    memcpy(m->bin[P], p_bin, sizeof p_bin); m->bin_size[P] = sizeof p_bin;
    memcpy(m->bin[U], u_bin, sizeof u_bin); m->bin_size[U] = sizeof u_bin;
    m->e[P] = 2;                          m->e[U] = 3;
}

#define WRAPPED(T, a) m->a[Y] = (T)((uint64_t)m->a[U] + (uint64_t)m->a[P] + m->steps); m->a[L] = (T)m->steps;

/* the outputs and locals from the parameters, the inputs and the steps taken */
static void compute(Model *m) {
    m->f64[Y] = m->f64[U] + m->f64[P] + (double)m->steps * 0.5;
    m->f64[L] = (double)m->steps * 0.25;
    m->f32[Y] = m->f32[U] + m->f32[P] + (float)m->steps * 0.5f;
    m->f32[L] = (float)m->steps * 0.25f;
    WRAPPED(int8_t, i8) WRAPPED(uint8_t, u8) WRAPPED(int16_t, i16) WRAPPED(uint16_t, u16)
    WRAPPED(int32_t, i32) WRAPPED(uint32_t, u32) WRAPPED(int64_t, i64) WRAPPED(uint64_t, u64)
    m->b[Y] = m->b[U] != m->b[P];
    m->b[L] = m->steps % 2 == 1;
    snprintf(m->s[Y], TEXT, "%s:%s", m->s[P], m->s[U]);
    snprintf(m->s[L], TEXT, "step %llu", (unsigned long long)m->steps);
    memcpy(m->bin[Y], m->bin[P], m->bin_size[P]);
    memcpy(m->bin[Y] + m->bin_size[P], m->bin[U], m->bin_size[U]);
    m->bin_size[Y] = m->bin_size[P] + m->bin_size[U];
    for (int k = 0; k < 8; k++) m->bin[L][k] = (uint8_t)(m->steps >> (8 * k));
    m->bin_size[L] = 8;
    m->e[Y] = m->e[U];
    m->e[L] = 1 + (int64_t)(m->steps % 3);
}

/* the variable (P, U, Y or L) of type `type` at value reference vr; -1 when vr is not of that type */
static int role(fmi3ValueReference vr, int type) {
    if (vr < 1 || vr > 4 * N_TYPES || (int)((vr - 1) / 4) != type) return -1;
    return (int)((vr - 1) % 4);
}
static bool settable(const Model *m, int r) { return r == U || (r == P && !m->initialized); }

#define ACCESSORS(T, field, type)                                                                          \
    fmi3Status fmi3Get##T(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3##T v[], size_t nv) { \
        Model *m = c;                                                                                      \
        if (nv != nvr) return fmi3Error;                                                                   \
        compute(m);                                                                                        \
        for (size_t i = 0; i < nvr; i++) {                                                                 \
            int r = role(vr[i], type);                                                                     \
            if (r < 0) return fmi3Error;                                                                   \
            v[i] = m->field[r];                                                                            \
        }                                                                                                  \
        return fmi3OK;                                                                                     \
    }                                                                                                      \
    fmi3Status fmi3Set##T(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const fmi3##T v[],     \
                          size_t nv) {                                                                     \
        Model *m = c;                                                                                      \
        if (nv != nvr) return fmi3Error;                                                                   \
        for (size_t i = 0; i < nvr; i++) {                                                                 \
            int r = role(vr[i], type);                                                                     \
            if (r < 0 || !settable(m, r)) return fmi3Error;                                                \
            m->field[r] = v[i];                                                                            \
        }                                                                                                  \
        return fmi3OK;                                                                                     \
    }

ACCESSORS(Float32, f32, F32) ACCESSORS(Int8, i8, I8) ACCESSORS(UInt8, u8, U8) ACCESSORS(Int16, i16, I16)
ACCESSORS(UInt16, u16, U16) ACCESSORS(Int32, i32, I32) ACCESSORS(UInt32, u32, U32) ACCESSORS(UInt64, u64, U64)
ACCESSORS(Boolean, b, B)

/* Float64: also the independent variable time (value reference 0, read only) */
fmi3Status fmi3GetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3Float64 v[], size_t nv) {
    Model *m = c;
    if (nv != nvr) return fmi3Error;
    compute(m);
    for (size_t i = 0; i < nvr; i++) {
        int r = role(vr[i], F64);
        if (vr[i] != 0 && r < 0) return fmi3Error;
        v[i] = vr[i] == 0 ? m->time : m->f64[r];
    }
    return fmi3OK;
}
fmi3Status fmi3SetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const fmi3Float64 v[],
                          size_t nv) {
    Model *m = c;
    if (nv != nvr) return fmi3Error;
    for (size_t i = 0; i < nvr; i++) {
        int r = role(vr[i], F64);
        if (r < 0 || !settable(m, r)) return fmi3Error;
        m->f64[r] = v[i];
    }
    return fmi3OK;
}

/* Int64: the Int64 variables and the Enumeration ones (FMI 3.0 reads and sets an Enumeration as an Int64) */
static int64_t *int64_of(Model *m, fmi3ValueReference vr) {
    int r = role(vr, I64), q = role(vr, E);
    return r >= 0 ? &m->i64[r] : q >= 0 ? &m->e[q] : NULL;
}
fmi3Status fmi3GetInt64(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3Int64 v[], size_t nv) {
    Model *m = c;
    if (nv != nvr) return fmi3Error;
    compute(m);
    for (size_t i = 0; i < nvr; i++) {
        int64_t *x = int64_of(m, vr[i]);
        if (!x) return fmi3Error;
        v[i] = *x;
    }
    return fmi3OK;
}
fmi3Status fmi3SetInt64(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const fmi3Int64 v[], size_t nv) {
    Model *m = c;
    if (nv != nvr) return fmi3Error;
    for (size_t i = 0; i < nvr; i++) {
        int64_t *x = int64_of(m, vr[i]);
        int r = (int)((vr[i] - 1) % 4);
        if (!x || !settable(m, r)) return fmi3Error;
        *x = v[i];
    }
    return fmi3OK;
}

fmi3Status fmi3GetString(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3String v[], size_t nv) {
    Model *m = c;
    if (nv != nvr) return fmi3Error;
    compute(m);
    for (size_t i = 0; i < nvr; i++) {
        int r = role(vr[i], S);
        if (r < 0) return fmi3Error;
        v[i] = m->s[r];
    }
    return fmi3OK;
}
fmi3Status fmi3SetString(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const fmi3String v[], size_t nv) {
    Model *m = c;
    if (nv != nvr) return fmi3Error;
    for (size_t i = 0; i < nvr; i++) {
        int r = role(vr[i], S);
        if (r < 0 || !settable(m, r) || !v[i] || strlen(v[i]) >= INPUT) return fmi3Error;
        strcpy(m->s[r], v[i]);
    }
    return fmi3OK;
}

fmi3Status fmi3GetBinary(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, size_t sizes[], fmi3Binary v[],
                         size_t nv) {
    Model *m = c;
    if (nv != nvr) return fmi3Error;
    compute(m);
    for (size_t i = 0; i < nvr; i++) {
        int r = role(vr[i], BIN);
        if (r < 0) return fmi3Error;
        sizes[i] = m->bin_size[r];
        v[i] = m->bin[r];
    }
    return fmi3OK;
}
fmi3Status fmi3SetBinary(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const size_t sizes[],
                         const fmi3Binary v[], size_t nv) {
    Model *m = c;
    if (nv != nvr) return fmi3Error;
    for (size_t i = 0; i < nvr; i++) {
        int r = role(vr[i], BIN);
        if (r < 0 || !settable(m, r) || sizes[i] > INPUT || (sizes[i] && !v[i])) return fmi3Error;
        if (sizes[i]) memcpy(m->bin[r], v[i], sizes[i]);
        m->bin_size[r] = sizes[i];
    }
    return fmi3OK;
}

fmi3GetVersionTYPE fmi3GetVersion;
const char *fmi3GetVersion(void) { return "3.0"; }
fmi3InstantiateCoSimulationTYPE fmi3InstantiateCoSimulation;
fmi3Instance fmi3InstantiateCoSimulation(fmi3String name, fmi3String token, fmi3String resources, fmi3Boolean visible,
                                         fmi3Boolean logging, fmi3Boolean event_mode, fmi3Boolean early_return,
                                         const fmi3ValueReference required[], size_t n_required,
                                         fmi3InstanceEnvironment env, fmi3LogMessageCallback log,
                                         fmi3IntermediateUpdateCallback update) {
    Model *m = calloc(1, sizeof(Model));
    if (m) reset(m);
    return m;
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
    ((Model *)c)->time = start;
    return fmi3OK;
}
fmi3Status fmi3ExitInitializationMode(fmi3Instance c) { ((Model *)c)->initialized = true; return fmi3OK; }
fmi3Status fmi3EnterStepMode(fmi3Instance c) { return fmi3OK; }
fmi3Status fmi3Terminate(fmi3Instance c) { return fmi3OK; }
fmi3Status fmi3Reset(fmi3Instance c) { reset(c); return fmi3OK; }

fmi3Status fmi3DoStep(fmi3Instance c, fmi3Float64 t, fmi3Float64 h, fmi3Boolean no_prior, fmi3Boolean *event_needed,
                      fmi3Boolean *terminate, fmi3Boolean *early_return, fmi3Float64 *last_time) {
    Model *m = c;
    m->steps++;
    m->time = t + h;
    *event_needed = fmi3False;
    *terminate = fmi3False;
    *early_return = fmi3False;
    *last_time = m->time;
    return fmi3OK;
}

fmi3Status fmi3GetFMUState(fmi3Instance c, fmi3FMUState *s) {
    if (!*s) *s = malloc(sizeof(Model));
    if (!*s) return fmi3Error;
    memcpy(*s, c, sizeof(Model));
    return fmi3OK;
}
fmi3Status fmi3SetFMUState(fmi3Instance c, fmi3FMUState s) { memcpy(c, s, sizeof(Model)); return fmi3OK; }
fmi3Status fmi3FreeFMUState(fmi3Instance c, fmi3FMUState *s) { free(*s); *s = NULL; return fmi3OK; }
fmi3Status fmi3SerializedFMUStateSize(fmi3Instance c, fmi3FMUState s, size_t *n) { *n = sizeof(Model); return fmi3OK; }
fmi3Status fmi3SerializeFMUState(fmi3Instance c, fmi3FMUState s, fmi3Byte b[], size_t n) {
    if (n < sizeof(Model)) return fmi3Error;
    memcpy(b, s, sizeof(Model));
    return fmi3OK;
}
fmi3Status fmi3DeserializeFMUState(fmi3Instance c, const fmi3Byte b[], size_t n, fmi3FMUState *s) {
    Model *m;
    if (n != sizeof(Model) || !(m = malloc(sizeof(Model)))) return fmi3Error;
    memcpy(m, b, sizeof(Model));
    *s = m;
    return fmi3OK;
}

/* the rest of the FMI 3.0 API: this model has none of it */
#define NOT_PROVIDED(f) fmi3Status f(void) { return fmi3Error; }
NOT_PROVIDED(fmi3EnterEventMode) NOT_PROVIDED(fmi3GetClock) NOT_PROVIDED(fmi3SetClock)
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
