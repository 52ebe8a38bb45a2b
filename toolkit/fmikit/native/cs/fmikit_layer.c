/*
 * The logic of the native FMI layers, written once for FMI 2.0 (fmi2_cs.c) and FMI 3.0 (fmi3_cs.c):
 * see fmikit_layer.h. The behaviour and messages follow the Python FMUs' generic slave
 * (fmikit/slave.py), so that the Python and the native FMU of one model are interchangeable.
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmikit_layer.h"

/* The block: header, values (double[n]), texts (char[n_texts][FMIKIT_TEXT_SIZE], right after the values:
   fmikit_text finds them from the values pointer the model gets), model data. */
static size_t n_texts(void) {
    size_t i, n = 0;
    for (i = 0; i < N_VARS; i++) n += VAR(i)->type == FMIKIT_STRING;
    return n;
}
static size_t values_offset(void) { return (sizeof(fk_snapshot) + 15) & ~(size_t)15; }
static size_t data_offset(void) {
    return (values_offset() + N_VARS * sizeof(double) + n_texts() * FMIKIT_TEXT_SIZE + 15) & ~(size_t)15;
}

static char *text_of(const double *values, unsigned vr) {
    return (char *)(values + N_VARS) + (size_t)VAR(vr)->text_index * FMIKIT_TEXT_SIZE;
}

const char *fmikit_text(const double *values, unsigned vr) { return text_of(values, vr); }

void fmikit_copy_text(double *values, unsigned to, unsigned from) {
    if (to != from) memcpy(text_of(values, to), text_of(values, from), FMIKIT_TEXT_SIZE);
}
static size_t snapshot_size(void) { return data_offset() + MODEL->data_size; }

static void bind(fk_instance *c) {
    c->values = (double *)((char *)c->s + values_offset());
    c->data = (char *)c->s + data_offset();
}

/* ------------------------------------------------------------------------------------------------ */
/* messages                                                                                          */

static void vlog(fk_instance *c, int status, const char *category, const char *format, va_list ap) {
    char msg[2048];
    if (status == FK_OK && !c->logging_on) return;
    vsnprintf(msg, sizeof msg, format, ap);
    c->emit(c, status, category, msg);
}

void fk_log(fk_instance *c, int status, const char *category, const char *format, ...) {
    va_list ap;
    va_start(ap, format);
    vlog(c, status, category, format, ap);
    va_end(ap);
}

int fk_error(fk_instance *c, const char *call, const char *format, ...) {
    char msg[1536];
    va_list ap;
    va_start(ap, format);
    vsnprintf(msg, sizeof msg, format, ap);
    va_end(ap);
    fk_log(c, FK_ERROR, "logStatusError", "%s: %s: %s", c->name, call, msg);
    return FK_ERROR;
}

int fk_fail(fk_instance *c, const char *call, const char *format, ...) {
    char msg[1536];
    va_list ap;
    va_start(ap, format);
    vsnprintf(msg, sizeof msg, format, ap);
    va_end(ap);
    if (!c->s->failed) {
        c->s->failed = 1;
        snprintf(c->s->failure, sizeof c->s->failure, "%s: %s: %s", c->name, call, msg);
    }
    return fk_error(c, call, "%s", msg);
}

int fk_refused(fk_instance *c, const char *call) {
    if (!c->s->failed) return 0;
    fk_error(c, call, "refused: the instance stopped after an error (%s); call %s or %s", c->s->failure,
             c->api->reset_call, c->api->free_call);
    return 1;
}

static const char *mode_name(const fk_instance *c, int mode) {
    switch (mode) {
    case MODE_INSTANTIATED: return c->api->mode_names[0];
    case MODE_INITIALIZATION: return c->api->mode_names[1];
    case MODE_STEP: return c->api->mode_names[2];
    case MODE_TERMINATED: return c->api->mode_names[3];
    case MODE_EVENT: return c->api->mode_names[4];                  /* Model Exchange only */
    case MODE_CONTINUOUS_TIME: return c->api->mode_names[5];
    default: return "unknown";
    }
}

int fk_wrong_mode(fk_instance *c, const char *call, int modes) {
    if (c->s->mode & modes) return 0;
    if (fk_refused(c, call)) return 1;   /* a failure left the mode where it happened: say why instead */
    fk_error(c, call, "not allowed in state %s (%s %s state machine)", mode_name(c, c->s->mode),
             c->api->version, c->model_exchange ? "model exchange" : "co-simulation");
    return 1;
}

static const char *const LOG_CATEGORIES[] = {"logStatusWarning", "logStatusDiscard", "logStatusError",
                                             "logStatusFatal", "logAll"};

int fk_set_debug_logging(fk_instance *c, const char *call, int logging_on, size_t n, const char *const categories[]) {
    size_t i, j;
    c->logging_on = logging_on ? 1 : 0;
    for (i = 0; i < n; i++) {
        int known = 0;
        for (j = 0; j < sizeof LOG_CATEGORIES / sizeof LOG_CATEGORIES[0]; j++)
            if (categories && categories[i] && strcmp(categories[i], LOG_CATEGORIES[j]) == 0) known = 1;
        if (!known)
            return fk_error(c, call, "unknown log category %s", categories && categories[i] ? categories[i] : "(null)");
    }
    return FK_OK;
}

/* ------------------------------------------------------------------------------------------------ */
/* instance                                                                                          */

/* the first variable the continuous part computes when read (N_VARS: none) */
static unsigned first_computed(void) {
    size_t k;
    unsigned first = (unsigned)N_VARS;
    for (k = 0; k < MODEL->n_continuous_states; k++)
        if (MODEL->derivative_computed[k] && MODEL->derivative_vrs[k] < first) first = MODEL->derivative_vrs[k];
    for (k = 0; k < MODEL->n_event_indicators; k++)
        if (MODEL->indicator_vrs[k] < first) first = MODEL->indicator_vrs[k];
    return first;
}

int fk_init(fk_instance *c, const fk_api *api, const char *name, int logging_on,
            void (*emit)(fk_instance *, int, const char *, const char *)) {
    c->api = api;
    c->emit = emit;
    c->logging_on = logging_on ? 1 : 0;
    c->size = snapshot_size();
    c->s = (fk_snapshot *)calloc(1, c->size);
    c->name = (char *)malloc(strlen(name) + 1);
    c->work = fk_work_size() ? (double *)calloc(fk_work_size(), sizeof(double)) : NULL;
    if (!c->s || !c->name || (fk_work_size() && !c->work)) {
        free(c->s);
        free(c->name);
        free(c->work);
        c->s = NULL, c->name = NULL, c->work = NULL;
        return 0;
    }
    c->first_computed = first_computed();
    strcpy(c->name, name);
    bind(c);
    fk_start_values(c);
    return 1;
}

void fk_free(fk_instance *c) {
    free(c->s);
    free(c->name);
    free(c->work);
}

void fk_start_values(fk_instance *c) {
    size_t i;
    memset(c->s, 0, c->size);
    memcpy(c->s->magic, c->api->magic, sizeof c->s->magic);
    snprintf(c->s->model_identifier, sizeof c->s->model_identifier, "%s", MODEL->model_identifier);
    snprintf(c->s->token, sizeof c->s->token, "%s", MODEL->guid);
    c->s->total_size = c->size;
    c->s->mode = MODE_INSTANTIATED;
    c->s->params_changed = 1;
    c->s->dirty = 1;
    c->s->time = 0.0;
    for (i = 0; i < N_VARS; i++) {
        c->values[i] = VAR(i)->start;
        if (VAR(i)->type == FMIKIT_STRING)
            snprintf(text_of(c->values, (unsigned)i), FMIKIT_TEXT_SIZE, "%s", VAR(i)->start_text);
    }
}

/* ------------------------------------------------------------------------------------------------ */
/* bounds                                                                                            */

/* x inside the variable's declared range (finite, and each end open or closed as the spec declares). */
static int in_range(const fmikit_variable *v, double x) {
    if (!isfinite(x)) return 0;
    if (v->has_min && (v->min_open ? !(x > v->min) : !(x >= v->min))) return 0;
    if (v->has_max && (v->max_open ? !(x < v->max) : !(x <= v->max))) return 0;
    return 1;
}

/* x as Python's repr() shows a value of v's type: 1.5, 3, True */
static const char *value_repr(const fmikit_variable *v, double x, char *buf) {
    if (v->type == FMIKIT_REAL) return fmikit_repr(x, buf);
    if (v->type == FMIKIT_BOOLEAN) return strcpy(buf, x != 0.0 ? "True" : "False");
    snprintf(buf, 32, "%.0f", x);
    return buf;
}

/* Python's repr() of a text: '...' (or "..." when it holds ' and no "), with \\, \n, \r, \t and \xNN
   for the other control characters; bytes >= 0x80 (UTF-8) as they are. */
static const char *text_repr(const char *text, char *buf, size_t size) {
    char quote = strchr(text, '\'') && !strchr(text, '"') ? '"' : '\'';
    size_t n = 0;
    const unsigned char *p;
    buf[n++] = quote;
    for (p = (const unsigned char *)text; *p && n + 6 < size; p++) {
        if (*p == '\\' || *p == (unsigned char)quote) buf[n++] = '\\', buf[n++] = (char)*p;
        else if (*p == '\n') buf[n++] = '\\', buf[n++] = 'n';
        else if (*p == '\r') buf[n++] = '\\', buf[n++] = 'r';
        else if (*p == '\t') buf[n++] = '\\', buf[n++] = 't';
        else if (*p < 32 || *p == 127) n += (size_t)snprintf(buf + n, size - n, "\\x%02x", *p);
        else buf[n++] = (char)*p;
    }
    buf[n++] = quote;
    buf[n] = 0;
    return buf;
}

/* 0 when x is a value variable v allows (finite and within its bounds; an Integer also 32-bit, an
   Enumeration one of its items); else 1 and the reason in the one message format (fmikit.spec.
   _Variable.check): "<name> = <value>[ <unit>] is outside the allowed range <range>" or
   "<name> = <value> is not an item of <Type> (<item>=<value>, ...)". */
static int value_error(const fmikit_variable *v, double x, char *msg, size_t size) {
    char r[32];
    int k;
    if (v->type == FMIKIT_BOOLEAN || v->type == FMIKIT_STRING) return 0;
    if (v->type != FMIKIT_REAL && isfinite(x) && x >= -2147483648.0 && x < 2147483648.0) {
        if (v->type == FMIKIT_ENUMERATION) {
            for (k = 0; k < v->n_items && v->items[k] != x; k++) {}
            if (k == v->n_items) {
                snprintf(msg, size, "%s = %s is not an item of %s", v->name, value_repr(v, x, r), v->items_text);
                return 1;
            }
        }
        if (in_range(v, x)) return 0;
    } else if (v->type == FMIKIT_REAL && in_range(v, x)) {
        return 0;
    }
    snprintf(msg, size, "%s = %s%s is outside the allowed range %s", v->name, value_repr(v, x, r), v->unit_suffix,
             v->range_text);
    return 1;
}

/* The first parameter (in value-reference order) outside its range (value_error's message). */
static int check_parameters(fk_instance *c, char *msg, size_t size) {
    size_t i;
    for (i = 0; i < N_VARS; i++)
        if (VAR(i)->causality == FMIKIT_PARAMETER && value_error(VAR(i), c->values[i], msg, size)) return 1;
    return 0;
}

static const char *causality_name(int causality) {
    switch (causality) {
    case FMIKIT_PARAMETER: return "parameter";
    case FMIKIT_INPUT: return "input";
    case FMIKIT_OUTPUT: return "output";
    case FMIKIT_CALCULATED: return "calculatedParameter";
    default: return "local";
    }
}

/* A value the model computed (output, local, calculated parameter) that its variable's type does not
   hold: 1 and the reason, internal (Python's TypeError of a value of another type) or not (a Real
   that is not finite: ArithmeticError). */
static int result_error(const fmikit_variable *v, double x, char *msg, size_t size, int *internal) {
    char r[32];
    const char *what = causality_name(v->causality);
    *internal = 0;
    switch (v->type) {
    case FMIKIT_REAL:
        if (isfinite(x)) return 0;
        snprintf(msg, size, "%s %s = %s is not finite", what, v->name, fmikit_repr(x, r));
        return 1;
    case FMIKIT_BOOLEAN:
        if (x == 0.0 || x == 1.0) return 0;
        break;
    case FMIKIT_INTEGER:
    case FMIKIT_ENUMERATION: {
        char ignored[8];
        if (x == floor(x) && !value_error(v, x, ignored, 0) && x >= -2147483648.0 && x < 2147483648.0) return 0;
        break;
    }
    default:
        return 0;
    }
    *internal = 1;
    snprintf(msg, size, "internal error TypeError('%s %s = %s is not a valid %s')", what, v->name,
             isfinite(x) && x == floor(x) ? (snprintf(r, sizeof r, "%.0f", x), r) : fmikit_repr(x, r),
             v->type == FMIKIT_BOOLEAN ? "Boolean" : v->type == FMIKIT_INTEGER ? "Integer" : "Enumeration");
    return 1;
}

/* ------------------------------------------------------------------------------------------------ */
/* the model                                                                                         */

/* The failure of a refresh: in a step (step_from: the step's start time) a model error gets Python's
   " (step from t = ... s)", an internal error " at t = ... s" (formatted here only: not on the hot path). */
static int refresh_failed(fk_instance *c, const char *call, const double *step_from, const char *msg, int internal) {
    char rt[32];
    if (!step_from) return fk_fail(c, call, "%s", msg);
    return fk_fail(c, call, internal ? "%s at t = %s s" : "%s (step from t = %s s)", msg, fmikit_repr(*step_from, rt));
}

int fk_refresh(fk_instance *c, const char *call, const double *step_from) {
    size_t i;
    if (c->s->params_changed || !c->s->configured) {
        char msg[1024];
        if (check_parameters(c, msg, sizeof msg))
            return refresh_failed(c, call, step_from, msg, 0);
        memset(c->data, 0, MODEL->data_size);
        c->err.message[0] = 0;
        c->err.internal = 0;
        if (MODEL->configure(c->data, c->values, &c->err))
            return refresh_failed(c, call, step_from, c->err.message, c->err.internal);
        c->s->configured = 1;
        c->s->params_changed = 0;
        c->s->dirty = 1;
    }
    c->err.message[0] = 0;
    c->err.internal = 0;
    if (MODEL->evaluate(c->data, c->values, c->s->time, &c->err))
        return refresh_failed(c, call, step_from, c->err.message, c->err.internal);
    c->s->dirty = 0;
    for (i = 0; i < N_VARS; i++) {
        const fmikit_variable *v = VAR(i);
        char msg[320];
        int internal;
        if (v->causality != FMIKIT_PARAMETER && v->causality != FMIKIT_INPUT &&
            result_error(v, c->values[i], msg, sizeof msg, &internal))
            return refresh_failed(c, call, step_from, msg, internal);
    }
    return FK_OK;
}

int fk_do_step(fk_instance *c, const char *call, double t, double h) {
    char rt[32], rh[32];
    if (fk_refused(c, call)) return FK_ERROR;
    /* a refused argument, not a failure: the instance goes on (the Python slave's words and rule) */
    if (!(h > 0.0 && isfinite(h) && isfinite(t)))
        return fk_error(c, call, "communication step %s s at t = %s s: the step must be finite and > 0 "
                        "and the time finite", fmikit_repr(h, rh), fmikit_repr(t, rt));
    if (c->s->dirty && fk_refresh(c, call, &t) != FK_OK) return FK_ERROR;
    c->err.message[0] = 0;
    c->err.internal = 0;
    if (MODEL->rk4) {       /* the toolkit's integrator (fmikit_continuous.c) */
        if (fk_integrate(c, call, t, h) != FK_OK) return FK_ERROR;
    } else if (MODEL->advance(c->data, c->values, t, h, &c->err))
        return fk_fail(c, call, c->err.internal ? "%s at t = %s s" : "%s (step from t = %s s)", c->err.message,
                       fmikit_repr(t, rt));
    c->s->time = t + h;
    if (MODEL->eager_outputs) return fk_refresh(c, call, &t);
    c->s->dirty = 1;
    return FK_OK;
}

/* ------------------------------------------------------------------------------------------------ */
/* values                                                                                            */

int fk_unknown_vr(fk_instance *c, const char *call, unsigned vr, unsigned n) {
    return fk_error(c, call, "value reference %u does not exist (0..%u)", vr, n - 1);
}

/* "an Integer", "a Real": the Python slave's words (fmikit.slave.article) */
static const char *article(const char *word) {
    return strchr("AEIOU", word[0]) ? "an" : "a";
}

int fk_type_error(fk_instance *c, const char *call, const char *name, unsigned vr, const char *type,
                  const char *call_type) {
    return fk_error(c, call, "variable %s (value reference %u) is %s %s, not %s %s", name, vr, article(type), type,
                    article(call_type), call_type);
}

int fk_typed_vr(fk_instance *c, const char *call, unsigned vr, int types, const char *call_type) {
    if (vr >= N_VARS) return fk_unknown_vr(c, call, vr, (unsigned)N_VARS);
    if (!(types & (1 << VAR(vr)->type)))
        return fk_type_error(c, call, VAR(vr)->name, vr, c->api->type_names[VAR(vr)->type], call_type);
    return FK_OK;
}

/* A tunable parameter between steps: the checked value written, then told to the model (the previous
   value kept when the model refuses it), as the Python slave's _tune. */
static int tune(fk_instance *c, const char *call, unsigned vr, double x, const char *text) {
    const fmikit_variable *v = VAR(vr);
    char r1[32], r2[32], previous_text[FMIKIT_TEXT_SIZE], t1[4 * FMIKIT_TEXT_SIZE + 3], t2[4 * FMIKIT_TEXT_SIZE + 3];
    double previous = c->values[vr];
    if (!MODEL->tune)
        return fk_error(c, call, "tunable parameter %s: the model has no set_parameter(name, value)", v->name);
    if (text) {
        memcpy(previous_text, text_of(c->values, vr), FMIKIT_TEXT_SIZE);
        snprintf(text_of(c->values, vr), FMIKIT_TEXT_SIZE, "%s", text);
    } else {
        c->values[vr] = x;
    }
    c->err.message[0] = 0;
    c->err.internal = 0;
    if (MODEL->tune(c->data, c->values, vr, &c->err)) {
        if (text) {
            memcpy(text_of(c->values, vr), previous_text, FMIKIT_TEXT_SIZE);
            return fk_error(c, call, "parameter %s = %s rejected by the model (%s); the previous value %s is kept",
                            v->name, text_repr(text, t1, sizeof t1), c->err.message,
                            text_repr(previous_text, t2, sizeof t2));
        }
        c->values[vr] = previous;
        return fk_error(c, call, "parameter %s = %s rejected by the model (%s); the previous value %s is kept",
                        v->name, value_repr(v, x, r1), c->err.message, value_repr(v, previous, r2));
    }
    c->s->dirty = 1;
    return FK_OK;
}

/* In Continuous-Time Mode only a continuous input (a Real one) may change: a discrete input or a tunable
   parameter changes at an event (FMI 2.0 section 3.2.3, FMI 3.0 section 3.2.1); 1 with the error logged */
static int discrete_in_continuous_time(fk_instance *c, const char *call, const fmikit_variable *v) {
    if (c->s->mode != MODE_CONTINUOUS_TIME || (v->causality == FMIKIT_INPUT && v->type == FMIKIT_REAL)) return 0;
    if (v->causality != FMIKIT_INPUT && v->causality != FMIKIT_PARAMETER) return 0;   /* refused below, as ever */
    fk_error(c, call, "%s %s is discrete: it can change in %s only, not in %s", causality_name(v->causality), v->name,
             c->api->mode_names[4], c->api->mode_names[5]);
    return 1;
}

int fk_set_value(fk_instance *c, const char *call, unsigned vr, double x) {
    const fmikit_variable *v = VAR(vr);
    char r1[32], msg[512];
    if (discrete_in_continuous_time(c, call, v)) return FK_ERROR;
    if (v->causality == FMIKIT_INPUT || (v->causality == FMIKIT_PARAMETER && c->s->initialized && v->tunable)) {
        if (value_error(v, x, msg, sizeof msg))   /* the one message of the toolkit (fmikit.spec.out_of_range) */
            return fk_error(c, call, "%s %s; the previous value %s is kept", causality_name(v->causality), msg,
                            value_repr(v, c->values[vr], r1));
        if (v->causality == FMIKIT_PARAMETER) return tune(c, call, vr, x, NULL);
        c->values[vr] = x;
        return FK_OK;
    }
    if (v->causality == FMIKIT_PARAMETER) {
        if (c->s->initialized)
            return fk_error(c, call, "parameter %s is fixed: it cannot change after initialization (value %s "
                            "rejected)", v->name, value_repr(v, x, r1));
        c->values[vr] = x;   /* checked at the next configure */
        c->s->params_changed = 1;
        c->s->dirty = 1;
        return FK_OK;
    }
    return fk_error(c, call, "variable %s (causality %s) cannot be set", v->name, causality_name(v->causality));
}

int fk_set_text(fk_instance *c, const char *call, unsigned vr, const char *text) {
    const fmikit_variable *v = VAR(vr);
    char t1[4 * FMIKIT_TEXT_SIZE + 3];
    size_t n;
    int tunable = v->causality == FMIKIT_PARAMETER && c->s->initialized && v->tunable;
    if (!text) return fk_error(c, call, "%s %s: NULL is not a value", causality_name(v->causality), v->name);
    if (discrete_in_continuous_time(c, call, v)) return FK_ERROR;
    if (v->causality != FMIKIT_INPUT && v->causality != FMIKIT_PARAMETER)
        return fk_error(c, call, "variable %s (causality %s) cannot be set", v->name, causality_name(v->causality));
    if (v->causality == FMIKIT_PARAMETER && c->s->initialized && !tunable)
        return fk_error(c, call, "parameter %s is fixed: it cannot change after initialization (value %s rejected)",
                        v->name, text_repr(text, t1, sizeof t1));
    n = strlen(text);
    if (n >= FMIKIT_TEXT_SIZE)   /* the one limit the Python FMU does not have: the block is fixed */
        return fk_error(c, call, "%s %s: a text of %lu bytes is longer than a String value of this FMU can be "
                        "(%d bytes); the previous value %s is kept", causality_name(v->causality), v->name,
                        (unsigned long)n, FMIKIT_TEXT_SIZE - 1, text_repr(text_of(c->values, vr), t1, sizeof t1));
    if (tunable) return tune(c, call, vr, 0.0, text);
    memcpy(text_of(c->values, vr), text, n + 1);
    if (v->causality == FMIKIT_PARAMETER) {
        c->s->params_changed = 1;
        c->s->dirty = 1;
    }
    return FK_OK;
}

int fk_get_ready(fk_instance *c, const char *call, int *readable) {
    *readable = 1;
    if (fk_refused(c, call)) return FK_ERROR;
    if (c->s->mode != MODE_INSTANTIATED && c->s->dirty && fk_refresh(c, call, NULL) != FK_OK) {
        *readable = 0;
        return FK_ERROR;
    }
    return FK_OK;
}

const char *fk_text(fk_instance *c, unsigned vr) { return text_of(c->values, vr); }

/* ------------------------------------------------------------------------------------------------ */
/* FMU state: a byte copy of the instance's snapshot block                                            */

const char *fk_foreign_state(fk_instance *c, const fk_snapshot *s, size_t size) {
    if (size < sizeof(fk_snapshot) || memcmp(s->magic, c->api->magic, sizeof s->magic) != 0) {
        snprintf(c->why, sizeof c->why, "it is not an FMU state of %s", c->api->state_kind);
        return c->why;
    }
    if (strncmp(s->token, MODEL->guid, sizeof s->token) != 0 || s->total_size != c->size) {
        snprintf(c->why, sizeof c->why, "the state belongs to '%.63s' (%s %.63s), not to %s", s->model_identifier,
                 c->api->token_name, s->token, MODEL->model_identifier);
        return c->why;
    }
    return NULL;
}

int fk_get_state(fk_instance *c, const char *call, void **state) {
    fk_snapshot *copy;
    if (!state) return fk_error(c, call, "NULL state pointer");
    copy = *state && !fk_foreign_state(c, (fk_snapshot *)*state, c->size) ? (fk_snapshot *)*state
                                                                          : (fk_snapshot *)malloc(c->size);
    if (!copy) return fk_error(c, call, "out of memory");
    memcpy(copy, c->s, c->size);
    *state = copy;
    return FK_OK;
}

int fk_set_state(fk_instance *c, const char *call, const void *state) {
    const char *why;
    if (!state) return fk_error(c, call, "NULL state; the instance is unchanged");
    why = fk_foreign_state(c, (const fk_snapshot *)state, c->size);
    if (why) return fk_error(c, call, "%s; the instance is unchanged", why);
    memcpy(c->s, state, c->size);
    return FK_OK;
}

int fk_free_state(fk_instance *c, const char *call, void **state) {
    if (state && *state) {
        const char *why = fk_foreign_state(c, (const fk_snapshot *)*state, c->size);
        if (why) return fk_error(c, call, "%s; not freed", why);
        free(*state);
        *state = NULL;
    }
    return FK_OK;
}

int fk_state_size(fk_instance *c, const char *call, const void *state, size_t *size) {
    const char *why;
    if (!state || !size) return fk_error(c, call, "NULL argument");
    why = fk_foreign_state(c, (const fk_snapshot *)state, c->size);
    if (why) return fk_error(c, call, "%s", why);
    *size = c->size;
    return FK_OK;
}

int fk_serialize_state(fk_instance *c, const char *call, const void *state, unsigned char *bytes, size_t size) {
    const char *why;
    if (!state || !bytes) return fk_error(c, call, "NULL argument");
    why = fk_foreign_state(c, (const fk_snapshot *)state, c->size);
    if (why) return fk_error(c, call, "%s", why);
    if (size < c->size)
        return fk_error(c, call, "buffer of %lu bytes, %lu needed", (unsigned long)size, (unsigned long)c->size);
    memcpy(bytes, state, c->size);
    return FK_OK;
}

int fk_deserialize_state(fk_instance *c, const char *call, const unsigned char *bytes, size_t size, void **state) {
    fk_snapshot *copy;
    const char *why;
    if (!bytes || !state) return fk_error(c, call, "NULL argument");
    if (size != c->size) {
        if (size >= sizeof(fk_snapshot) && (why = fk_foreign_state(c, (const fk_snapshot *)bytes, size)) != NULL)
            return fk_error(c, call, "%s", why);
        return fk_error(c, call, "the serialized state has %lu bytes, a state of %s has %lu", (unsigned long)size,
                        MODEL->model_identifier, (unsigned long)c->size);
    }
    why = fk_foreign_state(c, (const fk_snapshot *)bytes, size);
    if (why) return fk_error(c, call, "%s", why);
    copy = (fk_snapshot *)malloc(c->size);
    if (!copy) return fk_error(c, call, "out of memory");
    memcpy(copy, bytes, c->size);
    *state = copy;
    return FK_OK;
}
