/*
 * Model-agnostic FMI 3.0 Co-Simulation layer (plain C, no dependencies besides libc/libm).
 *
 * The FMI 3.0 twin of fmi2_cs.c over the same model API (fmikit_model.h: configure / evaluate /
 * advance, model data as plain bytes) and the same generated variable table, so one model's C sources
 * build an FMI 2.0 and an FMI 3.0 FMU that compute the same bits. It provides the value table, the
 * FMI 3.0 Co-Simulation state machine (every call outside it is fmi3Error with a logged message), the
 * parameter check at fmi3ExitInitializationMode, finiteness checks of inputs and outputs, the failure
 * latch (after a model failure every call but fmi3Reset/fmi3FreeInstance is refused), complete FMU
 * state (get/set/serialize/deserialize) and fmi3Reset.
 *
 * Variables: Float64 (the table's Reals) and Boolean; the independent variable `time` has the value
 * reference n_variables (after the table, as fmikit.modeldescription3 writes it). No event mode, no
 * early return, no intermediate update, no clocks, no arrays: the functions of those features exist (an
 * importer may bind them) and answer fmi3Error with the reason.
 *
 * The instance keeps everything it remembers in one contiguous block (`snapshot`: header, value
 * table, model data), so an FMU state is a byte copy of that block and a serialized state is the same
 * bytes.
 */
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi3Functions.h"
#include "fmikit_model.h"

#ifndef FMIKIT_MODEL_SYMBOL
#error "define FMIKIT_MODEL_SYMBOL (the model's fmikit_model object) when compiling the layer"
#endif
extern const fmikit_model FMIKIT_MODEL_SYMBOL;
#define MODEL (&FMIKIT_MODEL_SYMBOL)

/* ------------------------------------------------------------------------------------------------ */
/* instance                                                                                          */

enum mode { MODE_INSTANTIATED = 1, MODE_INITIALIZATION = 2, MODE_STEP = 4, MODE_TERMINATED = 8 };
#define ANY_MODE (MODE_INSTANTIATED | MODE_INITIALIZATION | MODE_STEP | MODE_TERMINATED)
#define GET_MODES ANY_MODE
#define SET_MODES (MODE_INSTANTIATED | MODE_INITIALIZATION | MODE_STEP)

/* distinct from the FMI 2.0 layer's: a state of one version is never taken for the other's */
static const char SNAPSHOT_MAGIC[8] = {'F', 'M', 'I', 'K', 'I', 'T', '3', '1'};

/* Everything an instance remembers; followed in memory by double values[n] and the model data. */
typedef struct {
    char magic[8];
    char model_identifier[64];
    char token[64];
    uint64_t total_size;
    int32_t mode;
    int32_t configured;      /* the model's configure ran for the current parameters */
    int32_t params_changed;  /* a parameter was set since configure */
    int32_t dirty;           /* outputs are stale */
    int32_t initialized;     /* fmi3ExitInitializationMode succeeded */
    int32_t failed;          /* a model failure latched: calls refused until fmi3Reset */
    double time;
    char failure[1024];      /* the message of that failure */
} snapshot;

typedef struct {
    fmi3LogMessageCallback logger;
    fmi3InstanceEnvironment env;
    char *name;
    int logging_on;
    size_t size;             /* bytes of the snapshot block */
    snapshot *s;
    double *values;
    void *data;
    fmikit_error err;
    char why[256];           /* reason a state is refused */
} instance;

#define N_VARS (MODEL->n_variables)
#define VAR(vr) (&MODEL->variables[vr])
#define TIME_VR ((fmi3ValueReference)N_VARS)

static size_t values_offset(void) { return (sizeof(snapshot) + 15) & ~(size_t)15; }
static size_t data_offset(void) { return (values_offset() + N_VARS * sizeof(double) + 15) & ~(size_t)15; }
static size_t snapshot_size(void) { return data_offset() + MODEL->data_size; }

static void bind(instance *c) {
    c->values = (double *)((char *)c->s + values_offset());
    c->data = (char *)c->s + data_offset();
}

static void log_message(instance *c, fmi3Status status, const char *category, const char *format, ...) {
    char msg[2048];
    va_list ap;
    if (status == fmi3OK && !c->logging_on) return;
    va_start(ap, format);
    vsnprintf(msg, sizeof msg, format, ap);
    va_end(ap);
    c->logger(c->env, status, category, msg);
}

/* "<instance>: <call>: <message>" with fmi3Error; returns fmi3Error */
static fmi3Status error(instance *c, const char *call, const char *format, ...) {
    char msg[1536];
    va_list ap;
    va_start(ap, format);
    vsnprintf(msg, sizeof msg, format, ap);
    va_end(ap);
    log_message(c, fmi3Error, "logStatusError", "%s: %s: %s", c->name, call, msg);
    return fmi3Error;
}

/* an error that stops the instance (model failure): latched until fmi3Reset */
static fmi3Status fail(instance *c, const char *call, const char *format, ...) {
    char msg[1536];
    va_list ap;
    va_start(ap, format);
    vsnprintf(msg, sizeof msg, format, ap);
    va_end(ap);
    if (!c->s->failed) {
        c->s->failed = 1;
        snprintf(c->s->failure, sizeof c->s->failure, "%s: %s: %s", c->name, call, msg);
    }
    return error(c, call, "%s", msg);
}

static int refused(instance *c, const char *call) {
    if (!c->s->failed) return 0;
    error(c, call, "refused: the instance stopped after an error (%s); call fmi3Reset or fmi3FreeInstance",
          c->s->failure);
    return 1;
}

static const char *mode_name(int mode) {
    switch (mode) {
    case MODE_INSTANTIATED: return "Instantiated";
    case MODE_INITIALIZATION: return "Initialization Mode";
    case MODE_STEP: return "Step Mode";
    case MODE_TERMINATED: return "Terminated";
    default: return "unknown";
    }
}

/* FMI 3.0 state machine: the call is allowed in `modes` */
static int wrong_mode(instance *c, const char *call, int modes) {
    if (c->s->mode & modes) return 0;
    if (refused(c, call)) return 1;   /* a failure left the mode where it happened: say why instead */
    error(c, call, "not allowed in state %s (FMI 3.0 co-simulation state machine)", mode_name(c->s->mode));
    return 1;
}

#define ENTER(call, modes)                                                                          \
    instance *c = (instance *)inst;                                                                 \
    if (!c) return fmi3Error;                                                                       \
    if (wrong_mode(c, call, modes)) return fmi3Error;

static void set_start_values(instance *c) {
    size_t i;
    memset(c->s, 0, c->size);
    memcpy(c->s->magic, SNAPSHOT_MAGIC, sizeof SNAPSHOT_MAGIC);
    snprintf(c->s->model_identifier, sizeof c->s->model_identifier, "%s", MODEL->model_identifier);
    snprintf(c->s->token, sizeof c->s->token, "%s", MODEL->guid);
    c->s->total_size = c->size;
    c->s->mode = MODE_INSTANTIATED;
    c->s->params_changed = 1;
    c->s->dirty = 1;
    c->s->time = 0.0;
    for (i = 0; i < N_VARS; i++) c->values[i] = VAR(i)->start;
}

/* x inside the variable's declared range (finite, and each end open or closed as the spec declares). */
static int in_range(const fmikit_variable *v, double x) {
    if (!isfinite(x)) return 0;
    if (v->has_min && (v->min_open ? !(x > v->min) : !(x >= v->min))) return 0;
    if (v->has_max && (v->max_open ? !(x < v->max) : !(x <= v->max))) return 0;
    return 1;
}

/* The first parameter (in value-reference order) outside its range, in the one message format:
   "<name> = <repr(value)>[ <unit>] is outside the allowed range <range>". */
static int check_parameters(instance *c, char *msg, size_t size) {
    size_t i;
    for (i = 0; i < N_VARS; i++) {
        const fmikit_variable *v = VAR(i);
        double x = c->values[i];
        int ok;
        char r[32];
        if (v->causality != FMIKIT_PARAMETER || v->type != FMIKIT_REAL) continue;
        ok = in_range(v, x);
        if (!ok) {
            snprintf(msg, size, "%s = %s%s is outside the allowed range %s", v->name, fmikit_repr(x, r),
                     v->unit_suffix, v->range_text);
            return 1;
        }
    }
    return 0;
}

/* (re)configure after a parameter change, evaluate, check the outputs (as fmi2_cs.c does). */
static fmi3Status refresh(instance *c, const char *call) {
    size_t i;
    if (c->s->params_changed || !c->s->configured) {
        char msg[1024];
        if (check_parameters(c, msg, sizeof msg)) return fail(c, call, "%s", msg);
        memset(c->data, 0, MODEL->data_size);
        c->err.message[0] = 0;
        if (MODEL->configure(c->data, c->values, &c->err)) return fail(c, call, "%s", c->err.message);
        c->s->configured = 1;
        c->s->params_changed = 0;
        c->s->dirty = 1;
    }
    c->err.message[0] = 0;
    if (MODEL->evaluate(c->data, c->values, c->s->time, &c->err)) return fail(c, call, "%s", c->err.message);
    c->s->dirty = 0;
    for (i = 0; i < N_VARS; i++) {
        double x = c->values[i];
        if (VAR(i)->causality == FMIKIT_OUTPUT && !isfinite(x)) {
            char r[32];
            return fail(c, call, "output %s = %s is not finite", VAR(i)->name, fmikit_repr(x, r));
        }
    }
    return fmi3OK;
}

/* ------------------------------------------------------------------------------------------------ */
/* common functions                                                                                  */

const char *fmi3GetVersion(void) { return fmi3Version; }

static const char *const LOG_CATEGORIES[] = {"logStatusWarning", "logStatusDiscard", "logStatusError",
                                             "logStatusFatal", "logAll"};

fmi3Status fmi3SetDebugLogging(fmi3Instance inst, fmi3Boolean loggingOn, size_t nCategories,
                               const fmi3String categories[]) {
    size_t i, j;
    ENTER("fmi3SetDebugLogging", ANY_MODE);
    c->logging_on = loggingOn ? 1 : 0;
    for (i = 0; i < nCategories; i++) {
        int known = 0;
        for (j = 0; j < sizeof LOG_CATEGORIES / sizeof LOG_CATEGORIES[0]; j++)
            if (categories && categories[i] && strcmp(categories[i], LOG_CATEGORIES[j]) == 0) known = 1;
        if (!known)
            return error(c, "fmi3SetDebugLogging", "unknown log category %s",
                         categories && categories[i] ? categories[i] : "(null)");
    }
    return fmi3OK;
}

/* a message for an instantiation that returns NULL (there is no instance yet) */
static void instantiate_error(fmi3LogMessageCallback logger, fmi3InstanceEnvironment env, const char *name,
                              const char *call, const char *format, ...) {
    instance tmp;
    char msg[1536];
    va_list ap;
    if (!logger) return;
    memset(&tmp, 0, sizeof tmp);
    tmp.logger = logger;
    tmp.env = env;
    tmp.name = (char *)(name && name[0] ? name : "?");
    va_start(ap, format);
    vsnprintf(msg, sizeof msg, format, ap);
    va_end(ap);
    error(&tmp, call, "%s", msg);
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
    instance *c;
    (void)resourcePath, (void)visible, (void)earlyReturnAllowed, (void)requiredIntermediateVariables,
        (void)intermediateUpdate;
    if (!logMessage) return NULL;
    if (!instanceName || !instanceName[0]) {
        instantiate_error(logMessage, instanceEnvironment, instanceName, call,
                          "the instance name must be a non-empty string");
        return NULL;
    }
    if (!instantiationToken || strcmp(instantiationToken, MODEL->guid) != 0) {
        instantiate_error(logMessage, instanceEnvironment, instanceName, call,
                          "instantiationToken %s does not match this binary's %s (modelDescription.xml of "
                          "another build?)", instantiationToken ? instantiationToken : "(null)", MODEL->guid);
        return NULL;
    }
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
    c = (instance *)calloc(1, sizeof *c);
    if (c) {
        c->size = snapshot_size();
        c->s = (snapshot *)calloc(1, c->size);
        c->name = (char *)malloc(strlen(instanceName) + 1);
    }
    if (!c || !c->s || !c->name) {
        instantiate_error(logMessage, instanceEnvironment, instanceName, call, "out of memory");
        if (c) {
            free(c->s);
            free(c->name);
            free(c);
        }
        return NULL;
    }
    strcpy(c->name, instanceName);
    c->logger = logMessage;
    c->env = instanceEnvironment;
    c->logging_on = loggingOn ? 1 : 0;
    bind(c);
    set_start_values(c);
    log_message(c, fmi3OK, "logAll", "%s: %s: native %s instantiated", c->name, call, MODEL->model_identifier);
    return c;
}

fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName, fmi3String instantiationToken,
                                          fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                          fmi3InstanceEnvironment instanceEnvironment,
                                          fmi3LogMessageCallback logMessage) {
    (void)instantiationToken, (void)resourcePath, (void)visible, (void)loggingOn;
    instantiate_error(logMessage, instanceEnvironment, instanceName, "fmi3InstantiateModelExchange",
                      "%s implements FMI 3.0 Co-Simulation only", MODEL->model_identifier);
    return NULL;
}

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
    free(c->s);
    free(c->name);
    free(c);
}

fmi3Status fmi3EnterInitializationMode(fmi3Instance inst, fmi3Boolean toleranceDefined, fmi3Float64 tolerance,
                                       fmi3Float64 startTime, fmi3Boolean stopTimeDefined, fmi3Float64 stopTime) {
    char r[32], r2[32];
    ENTER("fmi3EnterInitializationMode", MODE_INSTANTIATED);
    (void)toleranceDefined, (void)tolerance;
    if (refused(c, "fmi3EnterInitializationMode")) return fmi3Error;
    if (!isfinite(startTime))
        return error(c, "fmi3EnterInitializationMode", "start time %s s must be finite", fmikit_repr(startTime, r));
    if (stopTimeDefined && !(stopTime >= startTime))
        return error(c, "fmi3EnterInitializationMode", "stop time %s s is before the start time %s s",
                     fmikit_repr(stopTime, r2), fmikit_repr(startTime, r));
    c->s->time = startTime;
    c->s->dirty = 1;
    c->s->mode = MODE_INITIALIZATION;
    return fmi3OK;
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance inst) {
    fmi3Status st;
    ENTER("fmi3ExitInitializationMode", MODE_INITIALIZATION);
    if (refused(c, "fmi3ExitInitializationMode")) return fmi3Error;
    st = refresh(c, "fmi3ExitInitializationMode");
    if (st != fmi3OK) return st;
    c->s->initialized = 1;
    c->s->mode = MODE_STEP;
    return fmi3OK;
}

fmi3Status fmi3Terminate(fmi3Instance inst) {
    ENTER("fmi3Terminate", MODE_STEP);
    if (refused(c, "fmi3Terminate")) return fmi3Error;
    c->s->mode = MODE_TERMINATED;
    return fmi3OK;
}

fmi3Status fmi3Reset(fmi3Instance inst) {
    instance *c = (instance *)inst;
    if (!c) return fmi3Error;
    set_start_values(c);
    log_message(c, fmi3OK, "logAll", "%s: fmi3Reset: back to the start values", c->name);
    return fmi3OK;
}

/* ------------------------------------------------------------------------------------------------ */
/* values                                                                                            */

static const char *type_name(fmi3ValueReference vr) {
    if (vr == TIME_VR) return "Float64";
    return VAR(vr)->type == FMIKIT_REAL ? "Float64" : "Boolean";
}

/* an unknown value reference, or nValues that does not match (every variable is a scalar) */
static fmi3Status check_arrays(instance *c, const char *call, const fmi3ValueReference vr[], size_t nvr,
                               const void *values, size_t nValues) {
    if (nvr > 0 && (!vr || !values)) return error(c, call, "NULL array");
    if (nValues != nvr)
        return error(c, call, "%lu values for %lu value references: every variable of this FMU is a scalar",
                     (unsigned long)nValues, (unsigned long)nvr);
    return fmi3OK;
}

#define CHECK_VR(call, vr)                                                                          \
    if ((vr) > TIME_VR) {                                                                           \
        status = error(c, call, "unknown value reference %u (this FMU has value references 0..%u)", \
                       (unsigned)(vr), (unsigned)TIME_VR);                                           \
        continue;                                                                                   \
    }

/* In Instantiated only start values exist: a calculated variable has none yet. */
static int no_value_yet(instance *c, const char *call, fmi3ValueReference vr) {
    int causality;
    if (c->s->mode != MODE_INSTANTIATED) return 0;
    causality = vr == TIME_VR ? -1 : VAR(vr)->causality;
    if (causality == FMIKIT_PARAMETER || causality == FMIKIT_INPUT) return 0;
    error(c, call, "%s has no value before fmi3EnterInitializationMode (it is calculated)",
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
        refused(c, "fmi3GetFloat64");
        for (i = 0; i < nvr; i++)
            values[i] = vr[i] < N_VARS ? c->values[vr[i]] : vr[i] == TIME_VR ? c->s->time : NAN;
        return fmi3Error;
    }
    if (c->s->mode != MODE_INSTANTIATED && c->s->dirty && refresh(c, "fmi3GetFloat64") != fmi3OK) {
        for (i = 0; i < nvr; i++) values[i] = NAN;
        return fmi3Error;
    }
    for (i = 0; i < nvr; i++) {
        CHECK_VR("fmi3GetFloat64", vr[i]);
        if (vr[i] == TIME_VR) {
            values[i] = c->s->time;
            continue;
        }
        if (VAR(vr[i])->type != FMIKIT_REAL) {
            status = error(c, "fmi3GetFloat64", "variable %s is a %s, not a Float64", VAR(vr[i])->name,
                           type_name(vr[i]));
            continue;
        }
        if (no_value_yet(c, "fmi3GetFloat64", vr[i])) {
            status = fmi3Error;
            continue;
        }
        values[i] = c->values[vr[i]];
    }
    return status;
}

fmi3Status fmi3SetFloat64(fmi3Instance inst, const fmi3ValueReference vr[], size_t nvr,
                          const fmi3Float64 values[], size_t nValues) {
    size_t i;
    fmi3Status status = fmi3OK;
    char r1[32], r2[32];
    ENTER("fmi3SetFloat64", SET_MODES);
    if (refused(c, "fmi3SetFloat64")) return fmi3Error;
    if (check_arrays(c, "fmi3SetFloat64", vr, nvr, values, nValues) != fmi3OK) return fmi3Error;
    for (i = 0; i < nvr; i++) {
        const fmikit_variable *v;
        double x = values[i];
        CHECK_VR("fmi3SetFloat64", vr[i]);
        if (vr[i] == TIME_VR) {
            status = error(c, "fmi3SetFloat64", "time is the independent variable: only fmi3DoStep advances it");
            continue;
        }
        v = VAR(vr[i]);
        if (v->causality == FMIKIT_INPUT && v->type == FMIKIT_REAL) {
            if (in_range(v, x)) {
                c->values[vr[i]] = x;
            } else {   /* the one message of the toolkit (fmikit.spec.out_of_range) */
                status = error(c, "fmi3SetFloat64", "input %s = %s%s is outside the allowed range %s; the previous value "
                               "%s is kept", v->name, fmikit_repr(x, r1), v->unit_suffix, v->range_text,
                               fmikit_repr(c->values[vr[i]], r2));
            }
        } else if (v->causality == FMIKIT_PARAMETER && v->type == FMIKIT_REAL) {
            if (c->s->initialized) {
                status = error(c, "fmi3SetFloat64", "parameter %s is fixed: it cannot change after "
                               "initialization (value %s rejected)", v->name, fmikit_repr(x, r1));
            } else {
                c->values[vr[i]] = x;   /* checked at the next configure */
                c->s->params_changed = 1;
                c->s->dirty = 1;
            }
        } else if (v->type != FMIKIT_REAL) {
            status = error(c, "fmi3SetFloat64", "variable %s is a %s, not a Float64", v->name, type_name(vr[i]));
        } else {
            status = error(c, "fmi3SetFloat64", "variable %s (causality %s) cannot be set", v->name,
                           v->causality == FMIKIT_OUTPUT ? "output" : "local");
        }
    }
    if (MODEL->feedthrough) c->s->dirty = 1;
    return status;
}

fmi3Status fmi3GetBoolean(fmi3Instance inst, const fmi3ValueReference vr[], size_t nvr, fmi3Boolean values[],
                          size_t nValues) {
    size_t i;
    fmi3Status status = fmi3OK;
    ENTER("fmi3GetBoolean", GET_MODES);
    if (check_arrays(c, "fmi3GetBoolean", vr, nvr, values, nValues) != fmi3OK) return fmi3Error;
    for (i = 0; i < nvr; i++) {
        CHECK_VR("fmi3GetBoolean", vr[i]);
        if (vr[i] == TIME_VR || VAR(vr[i])->type != FMIKIT_BOOLEAN) {
            status = error(c, "fmi3GetBoolean", "variable %s is a %s, not a Boolean",
                           vr[i] == TIME_VR ? "time" : VAR(vr[i])->name, type_name(vr[i]));
            continue;
        }
        if (no_value_yet(c, "fmi3GetBoolean", vr[i])) {
            status = fmi3Error;
            continue;
        }
        values[i] = c->values[vr[i]] != 0.0;
    }
    if (status == fmi3OK && refused(c, "fmi3GetBoolean")) return fmi3Error;
    return status;
}

fmi3Status fmi3SetBoolean(fmi3Instance inst, const fmi3ValueReference vr[], size_t nvr,
                          const fmi3Boolean values[], size_t nValues) {
    size_t i;
    fmi3Status status = fmi3OK;
    ENTER("fmi3SetBoolean", SET_MODES);
    if (refused(c, "fmi3SetBoolean")) return fmi3Error;
    if (check_arrays(c, "fmi3SetBoolean", vr, nvr, values, nValues) != fmi3OK) return fmi3Error;
    for (i = 0; i < nvr; i++) {
        const fmikit_variable *v;
        CHECK_VR("fmi3SetBoolean", vr[i]);
        if (vr[i] == TIME_VR) {
            status = error(c, "fmi3SetBoolean", "variable time is a Float64, not a Boolean");
            continue;
        }
        v = VAR(vr[i]);
        if (v->type != FMIKIT_BOOLEAN || v->causality != FMIKIT_PARAMETER) {
            status = error(c, "fmi3SetBoolean", "variable %s is not a Boolean parameter", v->name);
        } else if (c->s->initialized) {
            status = error(c, "fmi3SetBoolean", "parameter %s is fixed: it cannot change after initialization",
                           v->name);
        } else {
            c->values[vr[i]] = values[i] ? 1.0 : 0.0;
            c->s->params_changed = 1;
            c->s->dirty = 1;
        }
    }
    return status;
}

/* a type this FMU has no variable of: nothing to get or set, and a named reason for each reference */
static fmi3Status no_such_type(instance *c, const char *call, const char *type, const fmi3ValueReference vr[],
                               size_t nvr) {
    size_t i;
    fmi3Status status = fmi3OK;
    if (nvr > 0 && !vr) return error(c, call, "NULL array");
    for (i = 0; i < nvr; i++) {
        CHECK_VR(call, vr[i]);
        status = error(c, call, "variable %s is a %s, not a%s %s (this FMU has no %s variables)",
                       vr[i] == TIME_VR ? "time" : VAR(vr[i])->name, type_name(vr[i]),
                       (type[0] == 'I' || type[0] == 'U') ? "n" : "", type, type);
    }
    return status;
}

#define NO_TYPE_GET(T, CT)                                                                          \
    fmi3Status fmi3Get##T(fmi3Instance inst, const fmi3ValueReference vr[], size_t nvr, CT values[],   \
                          size_t nValues) {                                                         \
        ENTER("fmi3Get" #T, GET_MODES);                                                             \
        (void)values, (void)nValues;                                                                \
        return no_such_type(c, "fmi3Get" #T, #T, vr, nvr);                                          \
    }
#define NO_TYPE_SET(T, CT)                                                                          \
    fmi3Status fmi3Set##T(fmi3Instance inst, const fmi3ValueReference vr[], size_t nvr, const CT values[], \
                          size_t nValues) {                                                         \
        ENTER("fmi3Set" #T, SET_MODES);                                                             \
        (void)values, (void)nValues;                                                                \
        return no_such_type(c, "fmi3Set" #T, #T, vr, nvr);                                          \
    }
#define NO_TYPE(T, CT) NO_TYPE_GET(T, CT) NO_TYPE_SET(T, CT)

NO_TYPE(Float32, fmi3Float32)
NO_TYPE(Int8, fmi3Int8)
NO_TYPE(UInt8, fmi3UInt8)
NO_TYPE(Int16, fmi3Int16)
NO_TYPE(UInt16, fmi3UInt16)
NO_TYPE(Int32, fmi3Int32)
NO_TYPE(UInt32, fmi3UInt32)
NO_TYPE(Int64, fmi3Int64)
NO_TYPE(UInt64, fmi3UInt64)
NO_TYPE(String, fmi3String)

fmi3Status fmi3GetBinary(fmi3Instance inst, const fmi3ValueReference vr[], size_t nvr, size_t valueSizes[],
                         fmi3Binary values[], size_t nValues) {
    ENTER("fmi3GetBinary", GET_MODES);
    (void)valueSizes, (void)values, (void)nValues;
    return no_such_type(c, "fmi3GetBinary", "Binary", vr, nvr);
}

fmi3Status fmi3SetBinary(fmi3Instance inst, const fmi3ValueReference vr[], size_t nvr, const size_t valueSizes[],
                         const fmi3Binary values[], size_t nValues) {
    ENTER("fmi3SetBinary", SET_MODES);
    (void)valueSizes, (void)values, (void)nValues;
    return no_such_type(c, "fmi3SetBinary", "Binary", vr, nvr);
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
/* FMU state: a byte copy of the instance's snapshot block                                            */

/* a state of this model (same token and size)? else the reason */
static const char *foreign_state(instance *c, const snapshot *s, size_t size) {
    char *why = c->why;
    if (size < sizeof(snapshot) || memcmp(s->magic, SNAPSHOT_MAGIC, sizeof SNAPSHOT_MAGIC) != 0)
        return "it is not an FMU state of a native fmikit FMI 3.0 FMU";
    if (strncmp(s->token, MODEL->guid, sizeof s->token) != 0 || s->total_size != c->size) {
        snprintf(why, sizeof c->why, "the state belongs to '%.63s' (instantiationToken %.63s), not to %s",
                 s->model_identifier, s->token, MODEL->model_identifier);
        return why;
    }
    return NULL;
}

fmi3Status fmi3GetFMUState(fmi3Instance inst, fmi3FMUState *FMUState) {
    snapshot *copy;
    ENTER("fmi3GetFMUState", ANY_MODE);
    if (!FMUState) return error(c, "fmi3GetFMUState", "NULL state pointer");
    copy = (snapshot *)(*FMUState && !foreign_state(c, (snapshot *)*FMUState, c->size) ? *FMUState
                                                                                        : malloc(c->size));
    if (!copy) return error(c, "fmi3GetFMUState", "out of memory");
    memcpy(copy, c->s, c->size);
    *FMUState = copy;
    return fmi3OK;
}

fmi3Status fmi3SetFMUState(fmi3Instance inst, fmi3FMUState FMUState) {
    const char *why;
    ENTER("fmi3SetFMUState", ANY_MODE);
    if (!FMUState) return error(c, "fmi3SetFMUState", "NULL state; the instance is unchanged");
    why = foreign_state(c, (const snapshot *)FMUState, c->size);
    if (why) return error(c, "fmi3SetFMUState", "%s; the instance is unchanged", why);
    memcpy(c->s, FMUState, c->size);
    return fmi3OK;
}

fmi3Status fmi3FreeFMUState(fmi3Instance inst, fmi3FMUState *FMUState) {
    ENTER("fmi3FreeFMUState", ANY_MODE);
    if (FMUState && *FMUState) {
        const char *why = foreign_state(c, (const snapshot *)*FMUState, c->size);
        if (why) return error(c, "fmi3FreeFMUState", "%s; not freed", why);
        free(*FMUState);
        *FMUState = NULL;
    }
    return fmi3OK;
}

fmi3Status fmi3SerializedFMUStateSize(fmi3Instance inst, fmi3FMUState FMUState, size_t *size) {
    const char *why;
    ENTER("fmi3SerializedFMUStateSize", ANY_MODE);
    if (!FMUState || !size) return error(c, "fmi3SerializedFMUStateSize", "NULL argument");
    why = foreign_state(c, (const snapshot *)FMUState, c->size);
    if (why) return error(c, "fmi3SerializedFMUStateSize", "%s", why);
    *size = c->size;
    return fmi3OK;
}

fmi3Status fmi3SerializeFMUState(fmi3Instance inst, fmi3FMUState FMUState, fmi3Byte serializedState[],
                                 size_t size) {
    const char *why;
    ENTER("fmi3SerializeFMUState", ANY_MODE);
    if (!FMUState || !serializedState) return error(c, "fmi3SerializeFMUState", "NULL argument");
    why = foreign_state(c, (const snapshot *)FMUState, c->size);
    if (why) return error(c, "fmi3SerializeFMUState", "%s", why);
    if (size < c->size)
        return error(c, "fmi3SerializeFMUState", "buffer of %lu bytes, %lu needed", (unsigned long)size,
                     (unsigned long)c->size);
    memcpy(serializedState, FMUState, c->size);
    return fmi3OK;
}

fmi3Status fmi3DeserializeFMUState(fmi3Instance inst, const fmi3Byte serializedState[], size_t size,
                                   fmi3FMUState *FMUState) {
    snapshot *copy;
    const char *why;
    ENTER("fmi3DeserializeFMUState", ANY_MODE);
    if (!serializedState || !FMUState) return error(c, "fmi3DeserializeFMUState", "NULL argument");
    if (size != c->size) {
        if (size >= sizeof(snapshot) && (why = foreign_state(c, (const snapshot *)serializedState, size)) != NULL)
            return error(c, "fmi3DeserializeFMUState", "%s", why);
        return error(c, "fmi3DeserializeFMUState", "the serialized state has %lu bytes, a state of %s has %lu",
                     (unsigned long)size, MODEL->model_identifier, (unsigned long)c->size);
    }
    why = foreign_state(c, (const snapshot *)serializedState, size);
    if (why) return error(c, "fmi3DeserializeFMUState", "%s", why);
    copy = (snapshot *)malloc(c->size);
    if (!copy) return error(c, "fmi3DeserializeFMUState", "out of memory");
    memcpy(copy, serializedState, c->size);
    *FMUState = copy;
    return fmi3OK;
}

/* ------------------------------------------------------------------------------------------------ */
/* Co-Simulation                                                                                     */

fmi3Status fmi3DoStep(fmi3Instance inst, fmi3Float64 currentCommunicationPoint,
                      fmi3Float64 communicationStepSize, fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                      fmi3Boolean *eventHandlingNeeded, fmi3Boolean *terminateSimulation,
                      fmi3Boolean *earlyReturn, fmi3Float64 *lastSuccessfulTime) {
    double t = currentCommunicationPoint, h = communicationStepSize;
    char rt[32], rh[32];
    ENTER("fmi3DoStep", MODE_STEP);
    (void)noSetFMUStatePriorToCurrentPoint;
    if (eventHandlingNeeded) *eventHandlingNeeded = fmi3False;
    if (terminateSimulation) *terminateSimulation = fmi3False;
    if (earlyReturn) *earlyReturn = fmi3False;
    if (lastSuccessfulTime) *lastSuccessfulTime = c->s->time;
    if (refused(c, "fmi3DoStep")) return fmi3Error;
    if (!(h > 0.0 && isfinite(h) && isfinite(t)))
        return fail(c, "fmi3DoStep", "communication step %s s at t = %s s: the step must be finite and > 0 "
                    "(step from t = %s s)", fmikit_repr(h, rh), fmikit_repr(t, rt), rt);
    if (c->s->dirty && refresh(c, "fmi3DoStep") != fmi3OK) return fmi3Error;
    c->err.message[0] = 0;
    if (MODEL->advance(c->data, c->values, t, h, &c->err))
        return fail(c, "fmi3DoStep", "%s (step from t = %s s)", c->err.message, fmikit_repr(t, rt));
    c->s->time = t + h;
    if (lastSuccessfulTime) *lastSuccessfulTime = c->s->time;
    if (MODEL->eager_outputs) {
        if (refresh(c, "fmi3DoStep") != fmi3OK) return fmi3Error;
    } else {
        c->s->dirty = 1;
    }
    return fmi3OK;
}

/* ------------------------------------------------------------------------------------------------ */
/* features this FMU does not have: fmi3Error with the reason (the capability flag that says so)      */

#define NOT_PROVIDED(call, reason)                                                                  \
    {                                                                                               \
        ENTER(call, ANY_MODE);                                                                      \
        return error(c, call, "%s", reason);                                                        \
    }

static const char NO_EVENT_MODE[] = "not available: this FMU has no event mode (hasEventMode is false)";
static const char NO_CLOCKS[] = "not available: this FMU has no clocks";
static const char NO_ME[] = "not available: this FMU implements Co-Simulation only";

fmi3Status fmi3EnterEventMode(fmi3Instance inst) NOT_PROVIDED("fmi3EnterEventMode", NO_EVENT_MODE)
fmi3Status fmi3EnterStepMode(fmi3Instance inst) NOT_PROVIDED("fmi3EnterStepMode", NO_EVENT_MODE)
fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance inst) NOT_PROVIDED("fmi3EvaluateDiscreteStates", NO_EVENT_MODE)

fmi3Status fmi3UpdateDiscreteStates(fmi3Instance inst, fmi3Boolean *discreteStatesNeedUpdate,
                                    fmi3Boolean *terminateSimulation, fmi3Boolean *nominalsOfContinuousStatesChanged,
                                    fmi3Boolean *valuesOfContinuousStatesChanged, fmi3Boolean *nextEventTimeDefined,
                                    fmi3Float64 *nextEventTime) {
    (void)discreteStatesNeedUpdate, (void)terminateSimulation, (void)nominalsOfContinuousStatesChanged,
        (void)valuesOfContinuousStatesChanged, (void)nextEventTimeDefined, (void)nextEventTime;
    NOT_PROVIDED("fmi3UpdateDiscreteStates", NO_EVENT_MODE)
}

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
