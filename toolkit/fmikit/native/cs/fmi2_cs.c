/*
 * Model-agnostic FMI 2.0 Co-Simulation layer (plain C, no dependencies besides libc/libm).
 *
 * It knows no model: the model is the `fmikit_model` object named by FMIKIT_MODEL_SYMBOL (see
 * fmikit_model.h for the contract), with its generated variable table. This file is the FMI 2.0 face
 * of the logic both layers share (fmikit_layer.c: value table, bounds, refresh, step, failure latch,
 * FMU state as a byte copy of the instance's block): the FMI 2.0 names, the host's logger,
 * instantiation and the FMI 2.0 functions.
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "fmikit_layer.h"

static const fk_api API2 = {
    {'F', 'M', 'I', 'K', 'I', 'T', 'S', '1'}, "FMI 2.0", "fmi2Reset", "fmi2FreeInstance",
    {"instantiated", "initialization mode", "step complete", "terminated", "event mode", "continuous-time mode"},
    "GUID", "a native fmikit FMU", FK_TYPE_NAMES2,
};

typedef struct {
    fk_instance core;        /* first: a component is also an fk_instance */
    fmi2CallbackLogger logger;
    fmi2ComponentEnvironment env;
} instance;

static void emit2(fk_instance *c, int status, const char *category, const char *message) {
    instance *i = (instance *)c;
    i->logger(i->env, c->name, (fmi2Status)status, category, "%s", message);
}

#define ENTER(call, modes)                                                                          \
    fk_instance *c = (fk_instance *)component;                                                      \
    if (!c) return fmi2Error;                                                                       \
    if (!(c->s->mode & (modes)) && fk_wrong_mode(c, call, modes)) return fmi2Error;

/* ------------------------------------------------------------------------------------------------ */
/* FMI 2.0 common functions                                                                          */

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component component, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[]) {
    ENTER("fmi2SetDebugLogging", ANY_MODE);
    return (fmi2Status)fk_set_debug_logging(c, "fmi2SetDebugLogging", loggingOn, nCategories, categories);
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn) {
    instance tmp, *c;
    const char *call = "fmi2Instantiate";
    (void)fmuResourceLocation;
    (void)visible;
    if (!functions || !functions->logger) return NULL;
    memset(&tmp, 0, sizeof tmp);   /* an instance for the messages of a refused instantiation */
    tmp.core.api = &API2;
    tmp.core.emit = emit2;
    tmp.logger = functions->logger;
    tmp.env = functions->componentEnvironment;
    tmp.core.name = (char *)(instanceName ? instanceName : "?");
    if (!instanceName || !instanceName[0]) {
        fk_error(&tmp.core, call, "the instance name must be a non-empty string");
        return NULL;
    }
#if defined(FMIKIT_MODEL_EXCHANGE) && defined(FMIKIT_NO_CO_SIMULATION)
    if (fmuType != fmi2ModelExchange) {
        fk_error(&tmp.core, call, "%s implements FMI 2.0 Model Exchange only (fmuType %d requested)",
                 MODEL->model_identifier, (int)fmuType);
        return NULL;
    }
#elif defined(FMIKIT_MODEL_EXCHANGE)
    if (fmuType != fmi2CoSimulation && !(fmuType == fmi2ModelExchange && MODEL->n_continuous_states > 0)) {
        fk_error(&tmp.core, call, "%s implements FMI 2.0 Co-Simulation and Model Exchange only (fmuType %d "
                 "requested)", MODEL->model_identifier, (int)fmuType);
        return NULL;
    }
#else
    if (fmuType != fmi2CoSimulation) {
        fk_error(&tmp.core, call, "%s implements FMI 2.0 Co-Simulation only (fmuType %d requested)",
                 MODEL->model_identifier, (int)fmuType);
        return NULL;
    }
#endif
    if (!fmuGUID || strcmp(fmuGUID, MODEL->guid) != 0) {
        fk_error(&tmp.core, call, "GUID %s does not match this binary's %s (modelDescription.xml of another "
                 "build?)", fmuGUID ? fmuGUID : "(null)", MODEL->guid);
        return NULL;
    }
    c = (instance *)calloc(1, sizeof *c);
    if (!c || !fk_init(&c->core, &API2, instanceName, loggingOn, emit2)) {
        fk_error(&tmp.core, call, "out of memory");
        free(c);
        return NULL;
    }
    c->logger = tmp.logger;
    c->env = tmp.env;
    c->core.model_exchange = fmuType == fmi2ModelExchange;
    fk_log(&c->core, fmi2OK, "logAll", "%s: %s: native %s instantiated", instanceName, call, MODEL->model_identifier);
    return c;
}

void fmi2FreeInstance(fmi2Component component) {
    instance *c = (instance *)component;
    if (!c) return;
    fk_free(&c->core);
    free(c);
}

fmi2Status fmi2SetupExperiment(fmi2Component component, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
    char r[32];
    ENTER("fmi2SetupExperiment", MODE_INSTANTIATED);
    (void)toleranceDefined, (void)tolerance, (void)stopTimeDefined, (void)stopTime;
    if (fk_refused(c, "fmi2SetupExperiment")) return fmi2Error;
    if (!isfinite(startTime))
        return fk_error(c, "fmi2SetupExperiment", "start time %s s must be finite", fmikit_repr(startTime, r));
    c->s->time = startTime;
    c->s->dirty = 1;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component component) {
    ENTER("fmi2EnterInitializationMode", MODE_INSTANTIATED);
    if (fk_refused(c, "fmi2EnterInitializationMode")) return fmi2Error;
    c->s->mode = MODE_INITIALIZATION;
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component component) {
    ENTER("fmi2ExitInitializationMode", MODE_INITIALIZATION);
    if (fk_refused(c, "fmi2ExitInitializationMode")) return fmi2Error;
    if (fk_refresh(c, "fmi2ExitInitializationMode", NULL) != FK_OK ||
        fk_initial_event(c, "fmi2ExitInitializationMode") != FK_OK)
        return fmi2Error;
    c->s->initialized = 1;
    c->s->mode = c->model_exchange ? MODE_EVENT : MODE_STEP;   /* Model Exchange: Event Mode first */
    return fmi2OK;
}

fmi2Status fmi2Terminate(fmi2Component component) {
    ENTER("fmi2Terminate", MODE_STEP | MODE_EVENT | MODE_CONTINUOUS_TIME);
    if (fk_refused(c, "fmi2Terminate")) return fmi2Error;
    c->s->mode = MODE_TERMINATED;
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component component) {
    fk_instance *c = (fk_instance *)component;
    if (!c) return fmi2Error;
    fk_start_values(c);
    fk_log(c, fmi2OK, "logAll", "%s: fmi2Reset: back to the start values", c->name);
    return fmi2OK;
}

/* ------------------------------------------------------------------------------------------------ */
/* values                                                                                            */

#define GET_MODES (MODE_INITIALIZATION | MODE_STEP | MODE_TERMINATED | MODE_EVENT | MODE_CONTINUOUS_TIME)
#define SET_MODES (MODE_INSTANTIATED | MODE_INITIALIZATION | MODE_STEP | MODE_EVENT | MODE_CONTINUOUS_TIME)

fmi2Status fmi2GetReal(fmi2Component component, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
    size_t i;
    fmi2Status status = fmi2OK;
    ENTER("fmi2GetReal", GET_MODES);
    if (nvr > 0 && (!vr || !value)) return fk_error(c, "fmi2GetReal", "NULL array");
    if (c->s->failed) {
        /* the values as they were at the failure, for diagnostics only: the status is fmi2Error */
        fk_refused(c, "fmi2GetReal");
        for (i = 0; i < nvr; i++) value[i] = vr[i] < N_VARS ? c->values[vr[i]] : NAN;
        return fmi2Error;
    }
    if (c->s->dirty && fk_refresh(c, "fmi2GetReal", NULL) != FK_OK) {
        for (i = 0; i < nvr; i++) value[i] = NAN;
        return fmi2Error;
    }
    if (fk_me_fill_computed(c, "fmi2GetReal", vr, nvr) != FK_OK) {   /* der(<state>), event indicators */
        for (i = 0; i < nvr; i++) value[i] = NAN;
        return fmi2Error;
    }
    for (i = 0; i < nvr; i++) {
        if (vr[i] < N_VARS && VAR(vr[i])->type == FMIKIT_REAL) {       /* checked inline: the step loop's call */
            value[i] = c->values[vr[i]];
            continue;
        }
        if (fk_typed_vr(c, "fmi2GetReal", vr[i], 1 << FMIKIT_REAL, "Real") != FK_OK) {
            status = fmi2Error;
            continue;
        }
        value[i] = c->values[vr[i]];
    }
    return status;
}

fmi2Status fmi2SetReal(fmi2Component component, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) {
    size_t i;
    fmi2Status status = fmi2OK;
    ENTER("fmi2SetReal", SET_MODES);
    if (c->s->failed && fk_refused(c, "fmi2SetReal")) return fmi2Error;
    if (nvr > 0 && (!vr || !value)) return fk_error(c, "fmi2SetReal", "NULL array");
    for (i = 0; i < nvr; i++) {
        /* a Real input within its range, checked inline (the step loop's call); anything else as before */
        if (vr[i] < N_VARS && VAR(vr[i])->type == FMIKIT_REAL && VAR(vr[i])->causality == FMIKIT_INPUT &&
            fk_in_range(VAR(vr[i]), value[i])) {
            c->values[vr[i]] = value[i];
            continue;
        }
        if (fk_typed_vr(c, "fmi2SetReal", vr[i], 1 << FMIKIT_REAL, "Real") != FK_OK ||
            fk_set_value(c, "fmi2SetReal", vr[i], value[i]) != FK_OK)
            status = fmi2Error;
    }
    if (MODEL->feedthrough) c->s->dirty = 1;
    return status;
}

/* fmi2GetInteger/Boolean/String: each value reference of a type of `types`, outputs refreshed first */
#define TYPED_GET(call, types, type_name, EXPR, DEFAULT)                                               \
    size_t i;                                                                                       \
    int readable;                                                                                   \
    fmi2Status status = fmi2OK;                                                                     \
    if (nvr > 0 && (!vr || !value)) return fk_error(c, call, "NULL array");                         \
    for (i = 0; i < nvr; i++)                                                                       \
        if (fk_typed_vr(c, call, vr[i], types, type_name) != FK_OK) status = fmi2Error;             \
    if (status != fmi2OK) return status;                                                            \
    status = (fmi2Status)fk_get_ready(c, call, &readable);                                          \
    for (i = 0; i < nvr; i++) value[i] = readable ? (EXPR) : (DEFAULT);                             \
    return status;

#define TYPED_SET(call, types, type_name, SET)                                                      \
    size_t i;                                                                                       \
    fmi2Status status = fmi2OK;                                                                     \
    if (fk_refused(c, call)) return fmi2Error;                                                      \
    if (nvr > 0 && (!vr || !value)) return fk_error(c, call, "NULL array");                         \
    for (i = 0; i < nvr; i++)                                                                       \
        if (fk_typed_vr(c, call, vr[i], types, type_name) != FK_OK || (SET) != FK_OK) status = fmi2Error; \
    if (MODEL->feedthrough) c->s->dirty = 1;                                                        \
    return status;

#define INTEGER_TYPES ((1 << FMIKIT_INTEGER) | (1 << FMIKIT_ENUMERATION))

fmi2Status fmi2GetBoolean(fmi2Component component, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[]) {
    ENTER("fmi2GetBoolean", GET_MODES);
    TYPED_GET("fmi2GetBoolean", 1 << FMIKIT_BOOLEAN, "Boolean", c->values[vr[i]] != 0.0 ? fmi2True : fmi2False,
              fmi2False)
}

fmi2Status fmi2SetBoolean(fmi2Component component, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[]) {
    ENTER("fmi2SetBoolean", SET_MODES);
    TYPED_SET("fmi2SetBoolean", 1 << FMIKIT_BOOLEAN, "Boolean",
              fk_set_value(c, "fmi2SetBoolean", vr[i], value[i] ? 1.0 : 0.0))
}

fmi2Status fmi2GetInteger(fmi2Component component, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[]) {
    ENTER("fmi2GetInteger", GET_MODES);
    TYPED_GET("fmi2GetInteger", INTEGER_TYPES, "Integer", (fmi2Integer)c->values[vr[i]], 0)
}

fmi2Status fmi2SetInteger(fmi2Component component, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[]) {
    ENTER("fmi2SetInteger", SET_MODES);
    TYPED_SET("fmi2SetInteger", INTEGER_TYPES, "Integer", fk_set_value(c, "fmi2SetInteger", vr[i], (double)value[i]))
}

fmi2Status fmi2GetString(fmi2Component component, const fmi2ValueReference vr[], size_t nvr, fmi2String value[]) {
    ENTER("fmi2GetString", GET_MODES);
    TYPED_GET("fmi2GetString", 1 << FMIKIT_STRING, "String", fk_text(c, vr[i]), "")
}

fmi2Status fmi2SetString(fmi2Component component, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[]) {
    ENTER("fmi2SetString", SET_MODES);
    TYPED_SET("fmi2SetString", 1 << FMIKIT_STRING, "String", fk_set_text(c, "fmi2SetString", vr[i], value[i]))
}

/* ------------------------------------------------------------------------------------------------ */
/* FMU state                                                                                         */

fmi2Status fmi2GetFMUstate(fmi2Component component, fmi2FMUstate *FMUstate) {
    ENTER("fmi2GetFMUstate", ANY_MODE);
    return (fmi2Status)fk_get_state(c, "fmi2GetFMUstate", FMUstate);
}

fmi2Status fmi2SetFMUstate(fmi2Component component, fmi2FMUstate FMUstate) {
    ENTER("fmi2SetFMUstate", ANY_MODE);
    return (fmi2Status)fk_set_state(c, "fmi2SetFMUstate", FMUstate);
}

fmi2Status fmi2FreeFMUstate(fmi2Component component, fmi2FMUstate *FMUstate) {
    ENTER("fmi2FreeFMUstate", ANY_MODE);
    return (fmi2Status)fk_free_state(c, "fmi2FreeFMUstate", FMUstate);
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component component, fmi2FMUstate FMUstate, size_t *size) {
    ENTER("fmi2SerializedFMUstateSize", ANY_MODE);
    return (fmi2Status)fk_state_size(c, "fmi2SerializedFMUstateSize", FMUstate, size);
}

fmi2Status fmi2SerializeFMUstate(fmi2Component component, fmi2FMUstate FMUstate, fmi2Byte serializedState[],
                                 size_t size) {
    ENTER("fmi2SerializeFMUstate", ANY_MODE);
    return (fmi2Status)fk_serialize_state(c, "fmi2SerializeFMUstate", FMUstate, (unsigned char *)serializedState, size);
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component component, const fmi2Byte serializedState[], size_t size,
                                   fmi2FMUstate *FMUstate) {
    ENTER("fmi2DeSerializeFMUstate", ANY_MODE);
    return (fmi2Status)fk_deserialize_state(c, "fmi2DeSerializeFMUstate", (const unsigned char *)serializedState,
                                            size, FMUstate);
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component component, const fmi2ValueReference vUnknown_ref[],
                                        size_t nUnknown, const fmi2ValueReference vKnown_ref[], size_t nKnown,
                                        const fmi2Real dvKnown[], fmi2Real dvUnknown[]) {
    ENTER("fmi2GetDirectionalDerivative", ANY_MODE);
    (void)vUnknown_ref, (void)nUnknown, (void)vKnown_ref, (void)nKnown, (void)dvKnown, (void)dvUnknown;
    return fk_error(c, "fmi2GetDirectionalDerivative", "not provided (providesDirectionalDerivative is false)");
}

/* ------------------------------------------------------------------------------------------------ */
/* Co-Simulation                                                                                     */

fmi2Status fmi2SetRealInputDerivatives(fmi2Component component, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[]) {
    ENTER("fmi2SetRealInputDerivatives", ANY_MODE);
    (void)vr, (void)nvr, (void)order, (void)value;
    return fk_error(c, "fmi2SetRealInputDerivatives", "not supported (canInterpolateInputs is false)");
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component component, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[]) {
    ENTER("fmi2GetRealOutputDerivatives", ANY_MODE);
    (void)vr, (void)nvr, (void)order, (void)value;
    return fk_error(c, "fmi2GetRealOutputDerivatives", "not supported (maxOutputDerivativeOrder is 0)");
}

fmi2Status fmi2DoStep(fmi2Component component, fmi2Real currentCommunicationPoint,
                      fmi2Real communicationStepSize, fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    ENTER("fmi2DoStep", MODE_STEP);
    (void)noSetFMUStatePriorToCurrentPoint;
    if (c->model_exchange)
        return fk_error(c, "fmi2DoStep", "not allowed: the instance was instantiated for Model Exchange");
    return (fmi2Status)fk_do_step(c, "fmi2DoStep", currentCommunicationPoint, communicationStepSize);
}

fmi2Status fmi2CancelStep(fmi2Component component) {
    ENTER("fmi2CancelStep", ANY_MODE);
    return fk_error(c, "fmi2CancelStep", "fmi2DoStep never returns fmi2Pending: nothing to cancel");
}

static fmi2Status no_status(fmi2Component component, const char *call) {
    fk_instance *c = (fk_instance *)component;
    if (!c) return fmi2Error;
    fk_log(c, fmi2Discard, "logStatusDiscard", "%s: %s: no asynchronous step: no status to report", c->name, call);
    return fmi2Discard;
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value) {
    (void)s, (void)value;
    return no_status(c, "fmi2GetStatus");
}
fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value) {
    fk_instance *inst = (fk_instance *)c;
    if (inst && s == fmi2LastSuccessfulTime && value) {
        *value = inst->s->time;
        return fmi2OK;
    }
    return no_status(c, "fmi2GetRealStatus");
}
fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value) {
    (void)s, (void)value;
    return no_status(c, "fmi2GetIntegerStatus");
}
fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value) {
    (void)s, (void)value;
    return no_status(c, "fmi2GetBooleanStatus");
}
fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value) {
    (void)s, (void)value;
    return no_status(c, "fmi2GetStringStatus");
}

#ifdef FMIKIT_MODEL_EXCHANGE
#include "fmi2_me.c"
#endif
