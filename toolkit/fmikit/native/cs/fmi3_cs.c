/*
 * Model-agnostic FMI 3.0 Co-Simulation layer (plain C, no dependencies besides libc/libm).
 *
 * The FMI 3.0 face of the logic both layers share (fmikit_layer.c: value table, bounds, refresh, step,
 * failure latch, FMU state as a byte copy of the instance's block) over the same model API
 * (fmikit_model.h) and the same generated variable table as fmi2_cs.c, so one model's C sources build
 * an FMI 2.0 and an FMI 3.0 FMU that compute the same bits. This file has the FMI 3.0 names, the
 * host's logger, instantiation, the independent variable and the FMI 3.0 functions.
 *
 * Variables: the table's types under their FMI 3.0 names (every FMI 3.0 type but Clock: the accessors of
 * the integer cells are one list, CELL_TYPES); the independent variable `time` has the value
 * reference n_variables (after the table, as fmikit.modeldescription3 writes it). No event mode, no
 * early return, no intermediate update, no clocks, no arrays: the functions of those features exist (an
 * importer may bind them) and answer fmi3Error with the reason.
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi3Functions.h"
#include "fmikit_layer.h"

static const fk_api API3 = {
    {'F', 'M', 'I', 'K', 'I', 'T', '3', '1'}, "FMI 3.0", "fmi3Reset", "fmi3FreeInstance",
    {"Instantiated", "Initialization Mode", "Step Mode", "Terminated", "Event Mode", "Continuous-Time Mode"},
    "instantiationToken", "a native fmikit FMI 3.0 FMU", FK_TYPE_NAMES3,
};

typedef struct {
    fk_instance core;        /* first: an fmi3Instance is also an fk_instance */
    fmi3LogMessageCallback logger;
    fmi3InstanceEnvironment env;
} instance;

static void emit3(fk_instance *c, int status, const char *category, const char *message) {
    instance *i = (instance *)c;
    i->logger(i->env, (fmi3Status)status, category, message);
}

#define TIME_VR ((fmi3ValueReference)N_VARS)
#define GET_MODES ANY_MODE
#define SET_MODES (MODE_INSTANTIATED | MODE_INITIALIZATION | MODE_STEP | MODE_EVENT | MODE_CONTINUOUS_TIME)

#define ENTER(call, modes)                                                                          \
    fk_instance *c = (fk_instance *)inst;                                                           \
    if (!c) return fmi3Error;                                                                       \
    if (fk_wrong_mode(c, call, modes)) return fmi3Error;

/* ------------------------------------------------------------------------------------------------ */
/* common functions                                                                                  */

const char *fmi3GetVersion(void) { return fmi3Version; }

fmi3Status fmi3SetDebugLogging(fmi3Instance inst, fmi3Boolean loggingOn, size_t nCategories,
                               const fmi3String categories[]) {
    ENTER("fmi3SetDebugLogging", ANY_MODE);
    return (fmi3Status)fk_set_debug_logging(c, "fmi3SetDebugLogging", loggingOn, nCategories, categories);
}

/* a message for an instantiation that returns NULL (there is no instance yet) */
static void instantiate_error(fmi3LogMessageCallback logger, fmi3InstanceEnvironment env, const char *name,
                              const char *call, const char *format, ...) {
    instance tmp;
    char msg[1536];
    va_list ap;
    if (!logger) return;
    memset(&tmp, 0, sizeof tmp);
    tmp.core.api = &API3;
    tmp.core.emit = emit3;
    tmp.logger = logger;
    tmp.env = env;
    tmp.core.name = (char *)(name && name[0] ? name : "?");
    va_start(ap, format);
    vsnprintf(msg, sizeof msg, format, ap);
    va_end(ap);
    fk_error(&tmp.core, call, "%s", msg);
}

/* the instance of a checked instantiation (name and token), Co-Simulation or Model Exchange */
static fmi3Instance new_instance(const char *call, fmi3String instanceName, fmi3Boolean loggingOn,
                                 fmi3InstanceEnvironment instanceEnvironment, fmi3LogMessageCallback logMessage,
                                 int model_exchange) {
    instance *c = (instance *)calloc(1, sizeof *c);
    if (c) {
        c->logger = logMessage;
        c->env = instanceEnvironment;
    }
    if (!c || !fk_init(&c->core, &API3, instanceName, loggingOn, emit3)) {
        instantiate_error(logMessage, instanceEnvironment, instanceName, call, "out of memory");
        free(c);
        return NULL;
    }
    c->core.model_exchange = model_exchange;
    fk_log(&c->core, fmi3OK, "logAll", "%s: %s: native %s instantiated", instanceName, call, MODEL->model_identifier);
    return c;
}

/* the name and the token of an instantiation: 1 when valid, else 0 with the reason logged */
static int instantiation_ok(const char *call, fmi3String instanceName, fmi3String instantiationToken,
                            fmi3InstanceEnvironment instanceEnvironment, fmi3LogMessageCallback logMessage) {
    if (!instanceName || !instanceName[0]) {
        instantiate_error(logMessage, instanceEnvironment, instanceName, call,
                          "the instance name must be a non-empty string");
        return 0;
    }
    if (!instantiationToken || strcmp(instantiationToken, MODEL->guid) != 0) {
        instantiate_error(logMessage, instanceEnvironment, instanceName, call,
                          "instantiationToken %s does not match this binary's %s (modelDescription.xml of "
                          "another build?)", instantiationToken ? instantiationToken : "(null)", MODEL->guid);
        return 0;
    }
    return 1;
}

fmi3Instance fmi3InstantiateCoSimulation(fmi3String instanceName, fmi3String instantiationToken,
                                         fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                         fmi3Boolean eventModeUsed, fmi3Boolean earlyReturnAllowed,
                                         const fmi3ValueReference requiredIntermediateVariables[],
                                         size_t nRequiredIntermediateVariables,
                                         fmi3InstanceEnvironment instanceEnvironment,
                                         fmi3LogMessageCallback logMessage,
                                         fmi3IntermediateUpdateCallback intermediateUpdate) {
    const char *call = "fmi3InstantiateCoSimulation";
    (void)resourcePath, (void)visible, (void)earlyReturnAllowed, (void)requiredIntermediateVariables,
        (void)intermediateUpdate;
    if (!logMessage) return NULL;
    if (!instantiation_ok(call, instanceName, instantiationToken, instanceEnvironment, logMessage)) return NULL;
#ifdef FMIKIT_NO_CO_SIMULATION
    instantiate_error(logMessage, instanceEnvironment, instanceName, call, "%s implements FMI 3.0 Model Exchange only",
                      MODEL->model_identifier);
    return NULL;
#endif
    if (eventModeUsed) {
        instantiate_error(logMessage, instanceEnvironment, instanceName, call,
                          "eventModeUsed requested, but %s has no event mode (hasEventMode is false)",
                          MODEL->model_identifier);
        return NULL;
    }
    if (nRequiredIntermediateVariables > 0) {
        instantiate_error(logMessage, instanceEnvironment, instanceName, call,
                          "%lu intermediate variables requested, but %s provides no intermediate update",
                          (unsigned long)nRequiredIntermediateVariables, MODEL->model_identifier);
        return NULL;
    }
    return new_instance(call, instanceName, loggingOn, instanceEnvironment, logMessage, 0);
}

#ifndef FMIKIT_MODEL_EXCHANGE   /* else fmi3_me.c */
fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName, fmi3String instantiationToken,
                                          fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                          fmi3InstanceEnvironment instanceEnvironment,
                                          fmi3LogMessageCallback logMessage) {
    (void)instantiationToken, (void)resourcePath, (void)visible, (void)loggingOn;
    instantiate_error(logMessage, instanceEnvironment, instanceName, "fmi3InstantiateModelExchange",
                      "%s implements FMI 3.0 Co-Simulation only", MODEL->model_identifier);
    return NULL;
}
#endif

fmi3Instance fmi3InstantiateScheduledExecution(fmi3String instanceName, fmi3String instantiationToken,
                                               fmi3String resourcePath, fmi3Boolean visible,
                                               fmi3Boolean loggingOn, fmi3InstanceEnvironment instanceEnvironment,
                                               fmi3LogMessageCallback logMessage,
                                               fmi3ClockUpdateCallback clockUpdate,
                                               fmi3LockPreemptionCallback lockPreemption,
                                               fmi3UnlockPreemptionCallback unlockPreemption) {
    (void)instantiationToken, (void)resourcePath, (void)visible, (void)loggingOn, (void)clockUpdate,
        (void)lockPreemption, (void)unlockPreemption;
    instantiate_error(logMessage, instanceEnvironment, instanceName, "fmi3InstantiateScheduledExecution",
                      "%s implements FMI 3.0 Co-Simulation only", MODEL->model_identifier);
    return NULL;
}

void fmi3FreeInstance(fmi3Instance inst) {
    instance *c = (instance *)inst;
    if (!c) return;
    fk_free(&c->core);
    free(c);
}

fmi3Status fmi3EnterInitializationMode(fmi3Instance inst, fmi3Boolean toleranceDefined, fmi3Float64 tolerance,
                                       fmi3Float64 startTime, fmi3Boolean stopTimeDefined, fmi3Float64 stopTime) {
    char r[32], r2[32];
    ENTER("fmi3EnterInitializationMode", MODE_INSTANTIATED);
    (void)toleranceDefined, (void)tolerance;
    if (fk_refused(c, "fmi3EnterInitializationMode")) return fmi3Error;
    if (!isfinite(startTime))
        return fk_error(c, "fmi3EnterInitializationMode", "start time %s s must be finite", fmikit_repr(startTime, r));
    if (stopTimeDefined && !(stopTime >= startTime))
        return fk_error(c, "fmi3EnterInitializationMode", "stop time %s s is before the start time %s s",
                        fmikit_repr(stopTime, r2), fmikit_repr(startTime, r));
    c->s->time = startTime;
    c->s->dirty = 1;
    c->s->mode = MODE_INITIALIZATION;
    return fmi3OK;
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance inst) {
    ENTER("fmi3ExitInitializationMode", MODE_INITIALIZATION);
    if (fk_refused(c, "fmi3ExitInitializationMode")) return fmi3Error;
    if (fk_refresh(c, "fmi3ExitInitializationMode", NULL) != FK_OK ||
        fk_initial_event(c, "fmi3ExitInitializationMode") != FK_OK)
        return fmi3Error;
    c->s->initialized = 1;
    c->s->mode = c->model_exchange ? MODE_EVENT : MODE_STEP;   /* Model Exchange: Event Mode first */
    return fmi3OK;
}

fmi3Status fmi3Terminate(fmi3Instance inst) {
    ENTER("fmi3Terminate", MODE_STEP | MODE_EVENT | MODE_CONTINUOUS_TIME);
    if (fk_refused(c, "fmi3Terminate")) return fmi3Error;
    c->s->mode = MODE_TERMINATED;
    return fmi3OK;
}

fmi3Status fmi3Reset(fmi3Instance inst) {
    fk_instance *c = (fk_instance *)inst;
    if (!c) return fmi3Error;
    fk_start_values(c);
    fk_log(c, fmi3OK, "logAll", "%s: fmi3Reset: back to the start values", c->name);
    return fmi3OK;
}

/* ------------------------------------------------------------------------------------------------ */
/* values                                                                                            */

/* NULL arrays, or nValues that does not match (every variable is a scalar) */
static fmi3Status check_arrays(fk_instance *c, const char *call, const fmi3ValueReference vr[], size_t nvr,
                               const void *values, size_t nValues) {
    if (nvr > 0 && (!vr || !values)) return fk_error(c, call, "NULL array");
    if (nValues != nvr)
        return fk_error(c, call, "%lu values for %lu value references: every variable of this FMU is a scalar",
                        (unsigned long)nValues, (unsigned long)nvr);
    return fmi3OK;
}

/* vr in the table (or time when `time_ok`) and of a type of `types`, else the error */
static int typed_vr(fk_instance *c, const char *call, fmi3ValueReference vr, int types, const char *call_type,
                    int time_ok) {
    if (vr == TIME_VR) {
        if (time_ok) return FK_OK;
        return fk_type_error(c, call, "time", (unsigned)vr, "Float64", call_type);
    }
    if (vr > TIME_VR) return fk_unknown_vr(c, call, vr, (unsigned)TIME_VR + 1);
    return fk_typed_vr(c, call, vr, types, call_type);
}

/* In Instantiated only start values exist: a calculated variable has none yet. */
static int no_value_yet(fk_instance *c, const char *call, fmi3ValueReference vr) {
    int causality;
    if (c->s->mode != MODE_INSTANTIATED) return 0;
    causality = vr == TIME_VR ? -1 : VAR(vr)->causality;
    if (causality == FMIKIT_PARAMETER || causality == FMIKIT_INPUT) return 0;
    fk_error(c, call, "%s has no value before fmi3EnterInitializationMode (it is calculated)",
             vr == TIME_VR ? "time" : VAR(vr)->name);
    return 1;
}

fmi3Status fmi3GetFloat64(fmi3Instance inst, const fmi3ValueReference vr[], size_t nvr, fmi3Float64 values[],
                          size_t nValues) {
    size_t i;
    fmi3Status status = fmi3OK;
    ENTER("fmi3GetFloat64", GET_MODES);
    if (check_arrays(c, "fmi3GetFloat64", vr, nvr, values, nValues) != fmi3OK) return fmi3Error;
    if (c->s->failed) {
        /* the values as they were at the failure, for diagnostics only: the status is fmi3Error */
        fk_refused(c, "fmi3GetFloat64");
        for (i = 0; i < nvr; i++)
            values[i] = vr[i] < N_VARS ? c->values[vr[i]] : vr[i] == TIME_VR ? c->s->time : NAN;
        return fmi3Error;
    }
    if (c->s->mode != MODE_INSTANTIATED && c->s->dirty && fk_refresh(c, "fmi3GetFloat64", NULL) != FK_OK) {
        for (i = 0; i < nvr; i++) values[i] = NAN;
        return fmi3Error;
    }
    if (c->s->mode != MODE_INSTANTIATED && fk_me_fill_computed(c, "fmi3GetFloat64", vr, nvr) != FK_OK) {
        for (i = 0; i < nvr; i++) values[i] = NAN;   /* der(<state>), event indicators */
        return fmi3Error;
    }
    for (i = 0; i < nvr; i++) {
        if (typed_vr(c, "fmi3GetFloat64", vr[i], 1 << FMIKIT_REAL, "Float64", 1) != FK_OK ||
            (vr[i] != TIME_VR && no_value_yet(c, "fmi3GetFloat64", vr[i]))) {   /* time always has one */
            status = fmi3Error;
            continue;
        }
        values[i] = vr[i] == TIME_VR ? c->s->time : c->values[vr[i]];
    }
    return status;
}

fmi3Status fmi3SetFloat64(fmi3Instance inst, const fmi3ValueReference vr[], size_t nvr,
                          const fmi3Float64 values[], size_t nValues) {
    size_t i;
    fmi3Status status = fmi3OK;
    ENTER("fmi3SetFloat64", SET_MODES);
    if (fk_refused(c, "fmi3SetFloat64")) return fmi3Error;
    if (check_arrays(c, "fmi3SetFloat64", vr, nvr, values, nValues) != fmi3OK) return fmi3Error;
    for (i = 0; i < nvr; i++) {
        if (vr[i] == TIME_VR) {
            status = fk_error(c, "fmi3SetFloat64", "time is the independent variable: only fmi3DoStep advances it");
            continue;
        }
        if (typed_vr(c, "fmi3SetFloat64", vr[i], 1 << FMIKIT_REAL, "Float64", 0) != FK_OK ||
            fk_set_value(c, "fmi3SetFloat64", vr[i], values[i]) != FK_OK)
            status = fmi3Error;
    }
    if (MODEL->feedthrough) c->s->dirty = 1;
    return status;
}

/* fmi3Get<T>: each value reference of a type of `types`, outputs refreshed first */
#define TYPED_GET(call, types, type_name, EXPR, DEFAULT)                                               \
    size_t i;                                                                                       \
    int readable;                                                                                   \
    fmi3Status status = fmi3OK;                                                                     \
    if (check_arrays(c, call, vr, nvr, values, nValues) != fmi3OK) return fmi3Error;                \
    for (i = 0; i < nvr; i++)                                                                       \
        if (typed_vr(c, call, vr[i], types, type_name, 0) != FK_OK || no_value_yet(c, call, vr[i]))  \
            status = fmi3Error;                                                                     \
    if (status != fmi3OK) return status;                                                            \
    status = (fmi3Status)fk_get_ready(c, call, &readable);                                          \
    for (i = 0; i < nvr; i++) values[i] = readable ? (EXPR) : (DEFAULT);                            \
    return status;

#define TYPED_SET(call, types, type_name, SET)                                                      \
    size_t i;                                                                                       \
    fmi3Status status = fmi3OK;                                                                     \
    if (fk_refused(c, call)) return fmi3Error;                                                      \
    if (check_arrays(c, call, vr, nvr, values, nValues) != fmi3OK) return fmi3Error;                \
    for (i = 0; i < nvr; i++)                                                                       \
        if (typed_vr(c, call, vr[i], types, type_name, 0) != FK_OK || (SET) != FK_OK) status = fmi3Error; \
    if (MODEL->feedthrough) c->s->dirty = 1;                                                        \
    return status;

fmi3Status fmi3GetBoolean(fmi3Instance inst, const fmi3ValueReference vr[], size_t nvr, fmi3Boolean values[],
                          size_t nValues) {
    ENTER("fmi3GetBoolean", GET_MODES);
    TYPED_GET("fmi3GetBoolean", 1 << FMIKIT_BOOLEAN, "Boolean", c->values[vr[i]] != 0.0, fmi3False)
}

fmi3Status fmi3SetBoolean(fmi3Instance inst, const fmi3ValueReference vr[], size_t nvr,
                          const fmi3Boolean values[], size_t nValues) {
    ENTER("fmi3SetBoolean", SET_MODES);
    TYPED_SET("fmi3SetBoolean", 1 << FMIKIT_BOOLEAN, "Boolean",
              fk_set_value(c, "fmi3SetBoolean", vr[i], values[i] ? 1.0 : 0.0))
}

fmi3Status fmi3GetInt32(fmi3Instance inst, const fmi3ValueReference vr[], size_t nvr, fmi3Int32 values[],
                        size_t nValues) {
    ENTER("fmi3GetInt32", GET_MODES);
    TYPED_GET("fmi3GetInt32", 1 << FMIKIT_INTEGER, "Int32", (fmi3Int32)c->values[vr[i]], 0)
}

fmi3Status fmi3SetInt32(fmi3Instance inst, const fmi3ValueReference vr[], size_t nvr, const fmi3Int32 values[],
                        size_t nValues) {
    ENTER("fmi3SetInt32", SET_MODES);
    TYPED_SET("fmi3SetInt32", 1 << FMIKIT_INTEGER, "Int32", fk_set_value(c, "fmi3SetInt32", vr[i], (double)values[i]))
}

fmi3Status fmi3GetFloat32(fmi3Instance inst, const fmi3ValueReference vr[], size_t nvr, fmi3Float32 values[],
                          size_t nValues) {
    ENTER("fmi3GetFloat32", GET_MODES);
    TYPED_GET("fmi3GetFloat32", 1 << FMIKIT_FLOAT32, "Float32", (fmi3Float32)c->values[vr[i]], 0.0f)
}

fmi3Status fmi3SetFloat32(fmi3Instance inst, const fmi3ValueReference vr[], size_t nvr, const fmi3Float32 values[],
                          size_t nValues) {
    ENTER("fmi3SetFloat32", SET_MODES);
    TYPED_SET("fmi3SetFloat32", 1 << FMIKIT_FLOAT32, "Float32",
              fk_set_value(c, "fmi3SetFloat32", vr[i], (double)values[i]))
}

/* The integer types of the 64-bit cells, one row each: X(FMI 3.0 type, its C type, the variables its
   calls read and set (bits of enum fmikit_type), the member of fmikit_integer holding its values).
   FMI 3.0 reads and writes an Enumeration as an Int64 (held in the double table: 32-bit items). */
#define CELL_TYPES(X)                                                                               \
    X(Int8, fmi3Int8, 1 << FMIKIT_INT8, i)                                                          \
    X(UInt8, fmi3UInt8, 1 << FMIKIT_UINT8, i)                                                       \
    X(Int16, fmi3Int16, 1 << FMIKIT_INT16, i)                                                       \
    X(UInt16, fmi3UInt16, 1 << FMIKIT_UINT16, i)                                                    \
    X(UInt32, fmi3UInt32, 1 << FMIKIT_UINT32, i)                                                    \
    X(Int64, fmi3Int64, (1 << FMIKIT_INT64) | (1 << FMIKIT_ENUMERATION), i)                         \
    X(UInt64, fmi3UInt64, 1 << FMIKIT_UINT64, u)

/* the integer of variable vr: its cell, or an Enumeration's double */
static fmikit_integer integer_of(fk_instance *c, fmi3ValueReference vr) {
    fmikit_integer x;
    if (VAR(vr)->type != FMIKIT_ENUMERATION) return fk_cell(c, vr);
    x.i = (long long)c->values[vr];
    return x;
}

static int set_integer(fk_instance *c, const char *call, fmi3ValueReference vr, fmikit_integer x) {
    /* beyond 2**53 a double is not exact: such a value is outside every Enumeration (32-bit items) anyway */
    if (VAR(vr)->type == FMIKIT_ENUMERATION) return fk_set_value(c, call, vr, (double)x.i);
    return fk_set_integer(c, call, vr, x);
}

#define CELL_ACCESSORS(T, CT, TYPES, M)                                                             \
    fmi3Status fmi3Get##T(fmi3Instance inst, const fmi3ValueReference vr[], size_t nvr, CT values[],   \
                          size_t nValues) {                                                         \
        ENTER("fmi3Get" #T, GET_MODES);                                                             \
        TYPED_GET("fmi3Get" #T, TYPES, #T, (CT)integer_of(c, vr[i]).M, 0)                           \
    }                                                                                               \
    fmi3Status fmi3Set##T(fmi3Instance inst, const fmi3ValueReference vr[], size_t nvr, const CT values[], \
                          size_t nValues) {                                                         \
        fmikit_integer x;                                                                           \
        ENTER("fmi3Set" #T, SET_MODES);                                                             \
        TYPED_SET("fmi3Set" #T, TYPES, #T, (x.M = values[i], set_integer(c, "fmi3Set" #T, vr[i], x))) \
    }
CELL_TYPES(CELL_ACCESSORS)

fmi3Status fmi3GetString(fmi3Instance inst, const fmi3ValueReference vr[], size_t nvr, fmi3String values[],
                         size_t nValues) {
    ENTER("fmi3GetString", GET_MODES);
    TYPED_GET("fmi3GetString", 1 << FMIKIT_STRING, "String", fk_text(c, vr[i]), "")
}

fmi3Status fmi3SetString(fmi3Instance inst, const fmi3ValueReference vr[], size_t nvr, const fmi3String values[],
                         size_t nValues) {
    ENTER("fmi3SetString", SET_MODES);
    TYPED_SET("fmi3SetString", 1 << FMIKIT_STRING, "String", fk_set_text(c, "fmi3SetString", vr[i], values[i]))
}

/* a type this FMU has no variable of: nothing to get or set, and a named reason for each reference */
static fmi3Status no_such_type(fk_instance *c, const char *call, const char *type, const fmi3ValueReference vr[],
                               size_t nvr) {
    size_t i;
    if (nvr > 0 && !vr) return fk_error(c, call, "NULL array");
    for (i = 0; i < nvr; i++) typed_vr(c, call, vr[i], 0, type, 0);
    return nvr ? fmi3Error : fmi3OK;
}

/* A Binary's bytes are the instance's until its next call that may change them (FMI 3.0 2.2.6.2). */
fmi3Status fmi3GetBinary(fmi3Instance inst, const fmi3ValueReference vr[], size_t nvr, size_t valueSizes[],
                         fmi3Binary values[], size_t nValues) {
    size_t i;
    int readable;
    fmi3Status status = fmi3OK;
    ENTER("fmi3GetBinary", GET_MODES);
    if (check_arrays(c, "fmi3GetBinary", vr, nvr, values, nValues) != fmi3OK) return fmi3Error;
    if (nvr > 0 && !valueSizes) return fk_error(c, "fmi3GetBinary", "NULL array");
    for (i = 0; i < nvr; i++)
        if (typed_vr(c, "fmi3GetBinary", vr[i], 1 << FMIKIT_BINARY, "Binary", 0) != FK_OK ||
            no_value_yet(c, "fmi3GetBinary", vr[i]))
            status = fmi3Error;
    if (status != fmi3OK) return status;
    status = (fmi3Status)fk_get_ready(c, "fmi3GetBinary", &readable);
    for (i = 0; i < nvr; i++) {
        valueSizes[i] = readable ? (size_t)fk_bytes(c, vr[i])->size : 0;
        values[i] = readable ? fk_bytes(c, vr[i])->bytes : NULL;
    }
    return status;
}

fmi3Status fmi3SetBinary(fmi3Instance inst, const fmi3ValueReference vr[], size_t nvr, const size_t valueSizes[],
                         const fmi3Binary values[], size_t nValues) {
    ENTER("fmi3SetBinary", SET_MODES);
    if (nvr > 0 && !valueSizes) return fk_error(c, "fmi3SetBinary", "NULL array");
    TYPED_SET("fmi3SetBinary", 1 << FMIKIT_BINARY, "Binary",
              fk_set_bytes(c, "fmi3SetBinary", vr[i], values[i], valueSizes[i]))
}

fmi3Status fmi3GetClock(fmi3Instance inst, const fmi3ValueReference vr[], size_t nvr, fmi3Clock values[]) {
    ENTER("fmi3GetClock", ANY_MODE);
    (void)values;
    return no_such_type(c, "fmi3GetClock", "Clock", vr, nvr);
}

fmi3Status fmi3SetClock(fmi3Instance inst, const fmi3ValueReference vr[], size_t nvr, const fmi3Clock values[]) {
    ENTER("fmi3SetClock", ANY_MODE);
    (void)values;
    return no_such_type(c, "fmi3SetClock", "Clock", vr, nvr);
}

/* ------------------------------------------------------------------------------------------------ */
/* FMU state                                                                                         */

fmi3Status fmi3GetFMUState(fmi3Instance inst, fmi3FMUState *FMUState) {
    ENTER("fmi3GetFMUState", ANY_MODE);
    return (fmi3Status)fk_get_state(c, "fmi3GetFMUState", FMUState);
}

fmi3Status fmi3SetFMUState(fmi3Instance inst, fmi3FMUState FMUState) {
    ENTER("fmi3SetFMUState", ANY_MODE);
    return (fmi3Status)fk_set_state(c, "fmi3SetFMUState", FMUState);
}

fmi3Status fmi3FreeFMUState(fmi3Instance inst, fmi3FMUState *FMUState) {
    ENTER("fmi3FreeFMUState", ANY_MODE);
    return (fmi3Status)fk_free_state(c, "fmi3FreeFMUState", FMUState);
}

fmi3Status fmi3SerializedFMUStateSize(fmi3Instance inst, fmi3FMUState FMUState, size_t *size) {
    ENTER("fmi3SerializedFMUStateSize", ANY_MODE);
    return (fmi3Status)fk_state_size(c, "fmi3SerializedFMUStateSize", FMUState, size);
}

fmi3Status fmi3SerializeFMUState(fmi3Instance inst, fmi3FMUState FMUState, fmi3Byte serializedState[],
                                 size_t size) {
    ENTER("fmi3SerializeFMUState", ANY_MODE);
    return (fmi3Status)fk_serialize_state(c, "fmi3SerializeFMUState", FMUState, serializedState, size);
}

fmi3Status fmi3DeserializeFMUState(fmi3Instance inst, const fmi3Byte serializedState[], size_t size,
                                   fmi3FMUState *FMUState) {
    ENTER("fmi3DeserializeFMUState", ANY_MODE);
    return (fmi3Status)fk_deserialize_state(c, "fmi3DeserializeFMUState", serializedState, size, FMUState);
}

/* ------------------------------------------------------------------------------------------------ */
/* Co-Simulation                                                                                     */

fmi3Status fmi3DoStep(fmi3Instance inst, fmi3Float64 currentCommunicationPoint,
                      fmi3Float64 communicationStepSize, fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                      fmi3Boolean *eventHandlingNeeded, fmi3Boolean *terminateSimulation,
                      fmi3Boolean *earlyReturn, fmi3Float64 *lastSuccessfulTime) {
    fmi3Status status;
    ENTER("fmi3DoStep", MODE_STEP);
    (void)noSetFMUStatePriorToCurrentPoint;
    if (eventHandlingNeeded) *eventHandlingNeeded = fmi3False;
    if (terminateSimulation) *terminateSimulation = fmi3False;
    if (earlyReturn) *earlyReturn = fmi3False;
    status = (fmi3Status)fk_do_step(c, "fmi3DoStep", currentCommunicationPoint, communicationStepSize);
    if (lastSuccessfulTime) *lastSuccessfulTime = c->s->time;
    return status;
}

/* ------------------------------------------------------------------------------------------------ */
/* features this FMU does not have: fmi3Error with the reason (the capability flag that says so)      */

#define NOT_PROVIDED(call, reason)                                                                  \
    {                                                                                               \
        ENTER(call, ANY_MODE);                                                                      \
        return fk_error(c, call, "%s", reason);                                                        \
    }

static const char NO_EVENT_MODE[] = "not available: this FMU has no event mode (hasEventMode is false)";
static const char NO_CLOCKS[] = "not available: this FMU has no clocks";
#ifndef FMIKIT_MODEL_EXCHANGE
static const char NO_ME[] = "not available: this FMU implements Co-Simulation only";
#endif

#ifndef FMIKIT_MODEL_EXCHANGE   /* else fmi3_me.c */
fmi3Status fmi3EnterEventMode(fmi3Instance inst) NOT_PROVIDED("fmi3EnterEventMode", NO_EVENT_MODE)
#endif
fmi3Status fmi3EnterStepMode(fmi3Instance inst) NOT_PROVIDED("fmi3EnterStepMode", NO_EVENT_MODE)
fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance inst) NOT_PROVIDED("fmi3EvaluateDiscreteStates", NO_EVENT_MODE)

#ifndef FMIKIT_MODEL_EXCHANGE
fmi3Status fmi3UpdateDiscreteStates(fmi3Instance inst, fmi3Boolean *discreteStatesNeedUpdate,
                                    fmi3Boolean *terminateSimulation, fmi3Boolean *nominalsOfContinuousStatesChanged,
                                    fmi3Boolean *valuesOfContinuousStatesChanged, fmi3Boolean *nextEventTimeDefined,
                                    fmi3Float64 *nextEventTime) {
    (void)discreteStatesNeedUpdate, (void)terminateSimulation, (void)nominalsOfContinuousStatesChanged,
        (void)valuesOfContinuousStatesChanged, (void)nextEventTimeDefined, (void)nextEventTime;
    NOT_PROVIDED("fmi3UpdateDiscreteStates", NO_EVENT_MODE)
}
#endif

fmi3Status fmi3EnterConfigurationMode(fmi3Instance inst)
    NOT_PROVIDED("fmi3EnterConfigurationMode", "not available: this FMU has no structural parameters")
fmi3Status fmi3ExitConfigurationMode(fmi3Instance inst)
    NOT_PROVIDED("fmi3ExitConfigurationMode", "not available: this FMU has no structural parameters")

fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance inst, fmi3ValueReference valueReference,
                                               size_t *nDependencies) {
    (void)valueReference, (void)nDependencies;
    NOT_PROVIDED("fmi3GetNumberOfVariableDependencies",
                 "not provided (providesPerElementDependencies is false: see ModelStructure)")
}

fmi3Status fmi3GetVariableDependencies(fmi3Instance inst, fmi3ValueReference dependent, size_t elementIndicesOfDependent[],
                                       fmi3ValueReference independents[], size_t elementIndicesOfIndependents[],
                                       fmi3DependencyKind dependencyKinds[], size_t nDependencies) {
    (void)dependent, (void)elementIndicesOfDependent, (void)independents, (void)elementIndicesOfIndependents,
        (void)dependencyKinds, (void)nDependencies;
    NOT_PROVIDED("fmi3GetVariableDependencies",
                 "not provided (providesPerElementDependencies is false: see ModelStructure)")
}

fmi3Status fmi3GetDirectionalDerivative(fmi3Instance inst, const fmi3ValueReference unknowns[], size_t nUnknowns,
                                        const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[],
                                        size_t nSeed, fmi3Float64 sensitivity[], size_t nSensitivity) {
    (void)unknowns, (void)nUnknowns, (void)knowns, (void)nKnowns, (void)seed, (void)nSeed, (void)sensitivity,
        (void)nSensitivity;
    NOT_PROVIDED("fmi3GetDirectionalDerivative", "not provided (providesDirectionalDerivative is false)")
}

fmi3Status fmi3GetAdjointDerivative(fmi3Instance inst, const fmi3ValueReference unknowns[], size_t nUnknowns,
                                    const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[],
                                    size_t nSeed, fmi3Float64 sensitivity[], size_t nSensitivity) {
    (void)unknowns, (void)nUnknowns, (void)knowns, (void)nKnowns, (void)seed, (void)nSeed, (void)sensitivity,
        (void)nSensitivity;
    NOT_PROVIDED("fmi3GetAdjointDerivative", "not provided (providesAdjointDerivatives is false)")
}

fmi3Status fmi3GetOutputDerivatives(fmi3Instance inst, const fmi3ValueReference vr[], size_t nvr,
                                    const fmi3Int32 orders[], fmi3Float64 values[], size_t nValues) {
    (void)vr, (void)nvr, (void)orders, (void)values, (void)nValues;
    NOT_PROVIDED("fmi3GetOutputDerivatives", "not provided (maxOutputDerivativeOrder is 0)")
}

fmi3Status fmi3GetIntervalDecimal(fmi3Instance inst, const fmi3ValueReference vr[], size_t nvr,
                                  fmi3Float64 intervals[], fmi3IntervalQualifier qualifiers[]) {
    (void)vr, (void)nvr, (void)intervals, (void)qualifiers;
    NOT_PROVIDED("fmi3GetIntervalDecimal", NO_CLOCKS)
}
fmi3Status fmi3GetIntervalFraction(fmi3Instance inst, const fmi3ValueReference vr[], size_t nvr,
                                   fmi3UInt64 counters[], fmi3UInt64 resolutions[], fmi3IntervalQualifier qualifiers[]) {
    (void)vr, (void)nvr, (void)counters, (void)resolutions, (void)qualifiers;
    NOT_PROVIDED("fmi3GetIntervalFraction", NO_CLOCKS)
}
fmi3Status fmi3GetShiftDecimal(fmi3Instance inst, const fmi3ValueReference vr[], size_t nvr, fmi3Float64 shifts[]) {
    (void)vr, (void)nvr, (void)shifts;
    NOT_PROVIDED("fmi3GetShiftDecimal", NO_CLOCKS)
}
fmi3Status fmi3GetShiftFraction(fmi3Instance inst, const fmi3ValueReference vr[], size_t nvr, fmi3UInt64 counters[],
                                fmi3UInt64 resolutions[]) {
    (void)vr, (void)nvr, (void)counters, (void)resolutions;
    NOT_PROVIDED("fmi3GetShiftFraction", NO_CLOCKS)
}
fmi3Status fmi3SetIntervalDecimal(fmi3Instance inst, const fmi3ValueReference vr[], size_t nvr,
                                  const fmi3Float64 intervals[]) {
    (void)vr, (void)nvr, (void)intervals;
    NOT_PROVIDED("fmi3SetIntervalDecimal", NO_CLOCKS)
}
fmi3Status fmi3SetIntervalFraction(fmi3Instance inst, const fmi3ValueReference vr[], size_t nvr,
                                   const fmi3UInt64 counters[], const fmi3UInt64 resolutions[]) {
    (void)vr, (void)nvr, (void)counters, (void)resolutions;
    NOT_PROVIDED("fmi3SetIntervalFraction", NO_CLOCKS)
}
fmi3Status fmi3SetShiftDecimal(fmi3Instance inst, const fmi3ValueReference vr[], size_t nvr, const fmi3Float64 shifts[]) {
    (void)vr, (void)nvr, (void)shifts;
    NOT_PROVIDED("fmi3SetShiftDecimal", NO_CLOCKS)
}
fmi3Status fmi3SetShiftFraction(fmi3Instance inst, const fmi3ValueReference vr[], size_t nvr,
                                const fmi3UInt64 counters[], const fmi3UInt64 resolutions[]) {
    (void)vr, (void)nvr, (void)counters, (void)resolutions;
    NOT_PROVIDED("fmi3SetShiftFraction", NO_CLOCKS)
}

fmi3Status fmi3ActivateModelPartition(fmi3Instance inst, fmi3ValueReference clockReference,
                                      fmi3Float64 activationTime) {
    (void)clockReference, (void)activationTime;
    NOT_PROVIDED("fmi3ActivateModelPartition", "not available: this FMU implements Co-Simulation only")
}

#ifdef FMIKIT_MODEL_EXCHANGE
#include "fmi3_me.c"
#else
/* Model Exchange functions: an instance of this FMU is always a Co-Simulation one */
fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance inst) NOT_PROVIDED("fmi3EnterContinuousTimeMode", NO_ME)

fmi3Status fmi3CompletedIntegratorStep(fmi3Instance inst, fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi3Boolean *enterEventMode, fmi3Boolean *terminateSimulation) {
    (void)noSetFMUStatePriorToCurrentPoint, (void)enterEventMode, (void)terminateSimulation;
    NOT_PROVIDED("fmi3CompletedIntegratorStep", NO_ME)
}
fmi3Status fmi3SetTime(fmi3Instance inst, fmi3Float64 time) {
    (void)time;
    NOT_PROVIDED("fmi3SetTime", NO_ME)
}
fmi3Status fmi3SetContinuousStates(fmi3Instance inst, const fmi3Float64 x[], size_t n) {
    (void)x, (void)n;
    NOT_PROVIDED("fmi3SetContinuousStates", NO_ME)
}
fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance inst, fmi3Float64 dx[], size_t n) {
    (void)dx, (void)n;
    NOT_PROVIDED("fmi3GetContinuousStateDerivatives", NO_ME)
}
fmi3Status fmi3GetEventIndicators(fmi3Instance inst, fmi3Float64 z[], size_t n) {
    (void)z, (void)n;
    NOT_PROVIDED("fmi3GetEventIndicators", NO_ME)
}
fmi3Status fmi3GetContinuousStates(fmi3Instance inst, fmi3Float64 x[], size_t n) {
    (void)x, (void)n;
    NOT_PROVIDED("fmi3GetContinuousStates", NO_ME)
}
fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance inst, fmi3Float64 nominals[], size_t n) {
    (void)nominals, (void)n;
    NOT_PROVIDED("fmi3GetNominalsOfContinuousStates", NO_ME)
}
fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance inst, size_t *n) {
    (void)n;
    NOT_PROVIDED("fmi3GetNumberOfEventIndicators", NO_ME)
}
fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance inst, size_t *n) {
    (void)n;
    NOT_PROVIDED("fmi3GetNumberOfContinuousStates", NO_ME)
}
#endif
