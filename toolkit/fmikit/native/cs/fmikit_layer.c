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

/* The block: header, values (double[n]), the values a double does not hold (texts, 64-bit integer cells,
   bytes: each at its variable's offset after the doubles, where fmikit_text and fmikit_cell find them
   from the values pointer the model gets), model data. */
#define FK_STORAGE(name, value, fmi2, fmi3, storage) storage,
static const unsigned char STORAGE[FMIKIT_N_TYPES] = {FMIKIT_TYPES(FK_STORAGE)};
#undef FK_STORAGE
#define FK_NAME2(name, value, fmi2, fmi3, storage) fmi2,
#define FK_NAME3(name, value, fmi2, fmi3, storage) fmi3,
const char *const FK_TYPE_NAMES2[FMIKIT_N_TYPES] = {FMIKIT_TYPES(FK_NAME2)};
const char *const FK_TYPE_NAMES3[FMIKIT_N_TYPES] = {FMIKIT_TYPES(FK_NAME3)};
#undef FK_NAME2
#undef FK_NAME3

int fk_storage(unsigned vr) { return STORAGE[VAR(vr)->type]; }

/* bytes beside the double table of a value stored there (0: in the double table) */
static size_t stored_size(int type) {
    switch (STORAGE[type]) {
    case FMIKIT_IN_TEXT: return FMIKIT_TEXT_SIZE;
    case FMIKIT_IN_CELL: return sizeof(fmikit_integer);
    case FMIKIT_IN_BYTES: return sizeof(fmikit_bytes);
    default: return 0;
    }
}
/* the end of the values beside the table (model_header.py lays them out: texts, cells, bytes) */
static size_t beside_size(void) {
    size_t i, end = 0;
    for (i = 0; i < N_VARS; i++)
        if (stored_size(VAR(i)->type) && (size_t)VAR(i)->offset + stored_size(VAR(i)->type) > end)
            end = (size_t)VAR(i)->offset + stored_size(VAR(i)->type);
    return end;
}
static size_t values_offset(void) { return (sizeof(fk_snapshot) + 15) & ~(size_t)15; }
static size_t data_offset(void) {
    return (values_offset() + N_VARS * sizeof(double) + beside_size() + 15) & ~(size_t)15;
}

static char *beside(const double *values, unsigned vr) { return (char *)(values + N_VARS) + VAR(vr)->offset; }
static char *text_of(const double *values, unsigned vr) { return beside(values, vr); }
static fmikit_bytes *bytes_of(const double *values, unsigned vr) { return (fmikit_bytes *)(void *)beside(values, vr); }

const char *fmikit_text(const double *values, unsigned vr) { return text_of(values, vr); }
fmikit_integer *fmikit_cell(const double *values, unsigned vr) { return (fmikit_integer *)(void *)beside(values, vr); }

void fmikit_copy_text(double *values, unsigned to, unsigned from) {
    if (to != from) memcpy(text_of(values, to), text_of(values, from), FMIKIT_TEXT_SIZE);
}
void fmikit_copy_bytes(double *values, unsigned to, unsigned from) {
    if (to != from) memcpy(bytes_of(values, to), bytes_of(values, from), sizeof(fmikit_bytes));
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
    c->work = FK_WORK_SIZE ? (double *)calloc(FK_WORK_SIZE, sizeof(double)) : NULL;
    c->computed = (unsigned *)malloc((N_VARS ? N_VARS : 1) * sizeof *c->computed);
    if (!c->s || !c->name || (FK_WORK_SIZE && !c->work) || !c->computed) {
        free(c->s);
        free(c->name);
        free(c->work);
        free(c->computed);
        c->s = NULL, c->name = NULL, c->work = NULL, c->computed = NULL;
        return 0;
    }
    c->first_computed = first_computed();
    c->n_computed = 0;
    for (size_t i = 0; i < N_VARS; i++)
        if (VAR(i)->causality != FMIKIT_PARAMETER && VAR(i)->causality != FMIKIT_INPUT)
            c->computed[c->n_computed++] = (unsigned)i;
    strcpy(c->name, name);
    bind(c);
    fk_start_values(c);
    return 1;
}

void fk_free(fk_instance *c) {
    free(c->s);
    free(c->name);
    free(c->work);
    free(c->computed);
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
        const fmikit_variable *v = VAR(i);
        c->values[i] = v->start;
        if (STORAGE[v->type] == FMIKIT_IN_TEXT) {
            snprintf(text_of(c->values, (unsigned)i), FMIKIT_TEXT_SIZE, "%s", v->start_text);
        } else if (STORAGE[v->type] == FMIKIT_IN_CELL) {
            *fmikit_cell(c->values, (unsigned)i) = v->int_start;
        } else if (STORAGE[v->type] == FMIKIT_IN_BYTES) {
            bytes_of(c->values, (unsigned)i)->size = v->start_size;
            memcpy(bytes_of(c->values, (unsigned)i)->bytes, v->start_text, v->start_size);
        }
    }
}

/* ------------------------------------------------------------------------------------------------ */
/* bounds                                                                                            */

/* the largest finite float32 (FLT_MAX), as fmikit.types.FLT_MAX */
#define FK_FLT_MAX 3.4028234663852886e+38

/* x as Python's repr() shows a value of v's type: 1.5, 3, True */
static const char *value_repr(const fmikit_variable *v, double x, char *buf) {
    if (v->type == FMIKIT_REAL || v->type == FMIKIT_FLOAT32) return fmikit_repr(x, buf);
    if (v->type == FMIKIT_BOOLEAN) return strcpy(buf, x != 0.0 ? "True" : "False");
    snprintf(buf, 32, "%.0f", x);
    return buf;
}

/* the integer of a cell as Python's repr() shows it: a UInt64 set by the host unsigned, every other
   value (a UInt64 the model computed too: the compiled int) signed */
static const char *integer_repr(const fmikit_variable *v, fmikit_integer x, int computed, char *buf) {
    if (v->type == FMIKIT_UINT64 && !computed) snprintf(buf, 32, "%llu", x.u);
    else snprintf(buf, 32, "%lld", x.i);
    return buf;
}

/* Python's repr() of a text: '...' (or "..." when it holds ' and no "), with \\, \n, \r, \t and \xNN
   for the other control characters; bytes >= 0x80 (UTF-8) as they are. A Binary (`binary`: the n bytes
   of p) is bytes' repr: b'...', every byte >= 0x80 as \xNN too. */
static const char *repr_of(const unsigned char *p, size_t len, int binary, char *buf, size_t size) {
    char quote = memchr(p, '\'', len) && !memchr(p, '"', len) ? '"' : '\'';
    size_t n = 0, k;
    if (binary) buf[n++] = 'b';
    buf[n++] = quote;
    for (k = 0; k < len && n + 6 < size; k++, p++) {
        if (*p == '\\' || *p == (unsigned char)quote) buf[n++] = '\\', buf[n++] = (char)*p;
        else if (*p == '\n') buf[n++] = '\\', buf[n++] = 'n';
        else if (*p == '\r') buf[n++] = '\\', buf[n++] = 'r';
        else if (*p == '\t') buf[n++] = '\\', buf[n++] = 't';
        else if (*p < 32 || *p == 127 || (binary && *p >= 128)) n += (size_t)snprintf(buf + n, size - n, "\\x%02x", *p);
        else buf[n++] = (char)*p;
    }
    buf[n++] = quote;
    buf[n] = 0;
    return buf;
}
static const char *text_repr(const char *text, char *buf, size_t size) {
    return repr_of((const unsigned char *)text, strlen(text), 0, buf, size);
}
/* bytes' repr needs up to 4 characters a byte */
#define FK_BYTES_REPR (4 * FMIKIT_BINARY_SIZE + 4)
static const char *bytes_repr(const fmikit_bytes *b, char *buf) {
    return repr_of(b->bytes, (size_t)b->size, 1, buf, FK_BYTES_REPR);
}

/* 0 when x is a value variable v allows (finite and within its bounds; an Integer also 32-bit, a Float32
   within +-FLT_MAX, an Enumeration one of its items); else 1 and the reason in the one message format
   (fmikit.spec._Variable.check): "<name> = <value>[ <unit>] is outside the allowed range <range>" or
   "<name> = <value> is not an item of <Type> (<item>=<value>, ...)". */
static int value_error(const fmikit_variable *v, double x, char *msg, size_t size) {
    char r[32];
    int k;
    if (v->type == FMIKIT_BOOLEAN || STORAGE[v->type] != FMIKIT_IN_DOUBLE) return 0;
    if (v->type == FMIKIT_INTEGER || v->type == FMIKIT_ENUMERATION) {
        if (isfinite(x) && x >= -2147483648.0 && x < 2147483648.0) {
            if (v->type == FMIKIT_ENUMERATION) {
                for (k = 0; k < v->n_items && v->items[k] != x; k++) {}
                if (k == v->n_items) {
                    snprintf(msg, size, "%s = %s is not an item of %s", v->name, value_repr(v, x, r), v->items_text);
                    return 1;
                }
            }
            if (fk_in_range(v, x)) return 0;
        }
    } else if (fk_in_range(v, x) && (v->type == FMIKIT_REAL || (x >= -FK_FLT_MAX && x <= FK_FLT_MAX))) {
        return 0;
    }
    snprintf(msg, size, "%s = %s%s is outside the allowed range %s", v->name, value_repr(v, x, r), v->unit_suffix,
             v->range_text);
    return 1;
}

/* The same for an integer of a cell: 0 when x lies within the variable's range (int_min .. int_max, each
   end open or closed as the spec declares); `computed`: a value the model computed (a UInt64's is the
   compiled, signed int). */
static int integer_error(const fmikit_variable *v, fmikit_integer x, int computed, char *msg, size_t size) {
    char r[32];
    int ok;
    if (v->type == FMIKIT_UINT64 && !computed)
        ok = (v->min_open ? x.u > v->int_min.u : x.u >= v->int_min.u) &&
             (v->max_open ? x.u < v->int_max.u : x.u <= v->int_max.u);
    else if (v->type == FMIKIT_UINT64)   /* a computed UInt64: >= 0, then compared unsigned */
        ok = x.i >= 0 && (v->min_open ? x.u > v->int_min.u : x.u >= v->int_min.u) &&
             (v->max_open ? x.u < v->int_max.u : x.u <= v->int_max.u);
    else
        ok = (v->min_open ? x.i > v->int_min.i : x.i >= v->int_min.i) &&
             (v->max_open ? x.i < v->int_max.i : x.i <= v->int_max.i);
    if (ok) return 0;
    snprintf(msg, size, "%s = %s is outside the allowed range %s", v->name, integer_repr(v, x, computed, r),
             v->range_text);
    return 1;
}

/* The first parameter (in value-reference order) outside its range (value_error's message). */
static int check_parameters(fk_instance *c, char *msg, size_t size) {
    size_t i;
    for (i = 0; i < N_VARS; i++) {
        const fmikit_variable *v = VAR(i);
        if (v->causality != FMIKIT_PARAMETER) continue;
        if (STORAGE[v->type] == FMIKIT_IN_CELL ? integer_error(v, *fmikit_cell(c->values, (unsigned)i), 0, msg, size)
                                               : value_error(v, c->values[i], msg, size))
            return 1;
    }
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

/* A value the model computed (output, local, calculated parameter, variable vr) that its variable does
   not allow: 1 and the reason, as the Python slave's _typed_result gives it: internal (Python's TypeError
   of a value of another type: a Boolean other than 0/1, an Integer or Enumeration that is not an integral
   number) or not (ArithmeticError: a Real that is not finite; a number outside its type's range, an
   Enumeration that is not an item: "<causality> " and value_error's message). A Float32 is then rounded
   to float32, as the slave's check rounds it. */
static int result_error(fk_instance *c, unsigned vr, char *msg, size_t size, int *internal) {
    const fmikit_variable *v = VAR(vr);
    double x = c->values[vr];
    char r[32], reason[320];
    const char *what = causality_name(v->causality);
    *internal = 0;
    switch (v->type) {
    case FMIKIT_REAL:
        if (isfinite(x)) return 0;
        snprintf(msg, size, "%s %s = %s is not finite", what, v->name, fmikit_repr(x, r));
        return 1;
    case FMIKIT_FLOAT32:
        if (value_error(v, x, reason, sizeof reason)) break;
        c->values[vr] = (double)(float)x;
        return 0;
    case FMIKIT_BOOLEAN:
        if (x == 0.0 || x == 1.0) return 0;
        *internal = 1;
        break;
    case FMIKIT_INTEGER:
    case FMIKIT_ENUMERATION:
        if (!(isfinite(x) && x == floor(x))) {
            *internal = 1;
            break;
        }
        if (value_error(v, x, reason, sizeof reason)) break;
        return 0;
    default:
        if (STORAGE[v->type] != FMIKIT_IN_CELL || !integer_error(v, *fmikit_cell(c->values, vr), 1, reason, sizeof reason))
            return 0;
    }
    if (*internal) {
        snprintf(msg, size, "internal error TypeError('%s %s = %s is not a valid %s')", what, v->name,
                 isfinite(x) && x == floor(x) ? (snprintf(r, sizeof r, "%.0f", x), r) : fmikit_repr(x, r),
                 FK_TYPE_NAMES2[v->type]);
        return 1;
    }
    snprintf(msg, size, "%s %s", what, reason);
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
    for (i = 0; i < c->n_computed; i++) {
        unsigned vr = c->computed[i];
        char msg[400];
        int internal;
        if (VAR(vr)->type == FMIKIT_REAL && isfinite(c->values[vr])) continue;   /* the common case, without a call */
        if (result_error(c, vr, msg, sizeof msg, &internal))
            return refresh_failed(c, call, step_from, msg, internal);
    }
    return FK_OK;
}

/* ------------------------------------------------------------------------------------------------ */
/* values                                                                                            */

int fk_unknown_vr(fk_instance *c, const char *call, unsigned vr, unsigned n) {
    return fk_error(c, call, "value reference %u does not exist (0..%u)", vr, n - 1);
}

/* "an Integer", "a Real", "a UInt8": the one rule of fmikit.types.article (its letters, checked by
   tests/test_type_table.py) */
static const char *article(const char *word) {
    return strchr("AEIO", word[0]) ? "an" : "a";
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

/* A value given to an fmi*Set* call, in the storage of its variable's type (FMIKIT_TYPES). */
typedef struct {
    double number;                 /* a value of the double table */
    fmikit_integer integer;        /* a cell's */
    const unsigned char *bytes;    /* a text (NUL-terminated, `size` its length) or a Binary's bytes */
    size_t size;
} fk_value;

/* the reprs of the messages: a text's or bytes' needs up to 4 characters a byte */
#define FK_TEXT_REPR (4 * FMIKIT_TEXT_SIZE + 3)
#define FK_REPR_SIZE (FK_BYTES_REPR > FK_TEXT_REPR ? FK_BYTES_REPR : FK_TEXT_REPR)

/* where variable vr's value lives, and its bytes */
static void *storage_of(fk_instance *c, unsigned vr, size_t *n) {
    *n = stored_size(VAR(vr)->type);
    if (*n) return beside(c->values, vr);
    *n = sizeof(double);
    return &c->values[vr];
}

static void write_value(fk_instance *c, unsigned vr, const fk_value *x) {
    fmikit_bytes *b;
    switch (STORAGE[VAR(vr)->type]) {
    case FMIKIT_IN_TEXT:
        memcpy(text_of(c->values, vr), x->bytes, x->size + 1);
        break;
    case FMIKIT_IN_CELL:
        *fmikit_cell(c->values, vr) = x->integer;
        break;
    case FMIKIT_IN_BYTES:
        b = bytes_of(c->values, vr);
        b->size = x->size;
        if (x->size) memcpy(b->bytes, x->bytes, x->size);
        break;
    default:
        c->values[vr] = x->number;
    }
}

/* a given value as Python's repr() shows it */
static const char *given_repr(const fmikit_variable *v, const fk_value *x, char *buf) {
    switch (STORAGE[v->type]) {
    case FMIKIT_IN_TEXT: return repr_of(x->bytes, x->size, 0, buf, FK_TEXT_REPR);
    case FMIKIT_IN_CELL: return integer_repr(v, x->integer, 0, buf);
    case FMIKIT_IN_BYTES: return repr_of(x->bytes, x->size, 1, buf, FK_REPR_SIZE);
    default: return value_repr(v, x->number, buf);
    }
}

/* the value variable vr holds, as Python's repr() shows it */
static const char *stored_repr(fk_instance *c, unsigned vr, char *buf) {
    const fmikit_variable *v = VAR(vr);
    switch (STORAGE[v->type]) {
    case FMIKIT_IN_TEXT: return text_repr(text_of(c->values, vr), buf, FK_TEXT_REPR);
    case FMIKIT_IN_CELL: return integer_repr(v, *fmikit_cell(c->values, vr), 0, buf);
    case FMIKIT_IN_BYTES: return bytes_repr(bytes_of(c->values, vr), buf);
    default: return value_repr(v, c->values[vr], buf);
    }
}

/* 0 when variable v allows the given value, else 1 and the reason (value_error's, integer_error's) */
static int given_error(const fmikit_variable *v, const fk_value *x, char *msg, size_t size) {
    if (STORAGE[v->type] == FMIKIT_IN_CELL) return integer_error(v, x->integer, 0, msg, size);
    return value_error(v, x->number, msg, size);   /* 0 for a Boolean, a text, bytes */
}

/* A tunable parameter between steps: the checked value written, then told to the model (the previous
   value kept when the model refuses it), as the Python slave's _tune. */
static int tune(fk_instance *c, const char *call, unsigned vr, const fk_value *x) {
    const fmikit_variable *v = VAR(vr);
    unsigned char previous[sizeof(fmikit_bytes) > FMIKIT_TEXT_SIZE ? sizeof(fmikit_bytes) : FMIKIT_TEXT_SIZE];
    char r1[FK_REPR_SIZE], r2[FK_REPR_SIZE];
    size_t n;
    void *at = storage_of(c, vr, &n);
    if (!MODEL->tune)
        return fk_error(c, call, "tunable parameter %s: the model has no set_parameter(name, value)", v->name);
    memcpy(previous, at, n);
    write_value(c, vr, x);
    c->err.message[0] = 0;
    c->err.internal = 0;
    if (MODEL->tune(c->data, c->values, vr, &c->err)) {
        memcpy(at, previous, n);
        return fk_error(c, call, "parameter %s = %s rejected by the model (%s); the previous value %s is kept",
                        v->name, given_repr(v, x, r1), c->err.message, stored_repr(c, vr, r2));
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

/* fmi*Set* of variable vr (its type checked by the caller): an input or a tunable parameter after
   initialization checked at once (the previous value kept), a parameter before it at the next
   configure. `limit`: NULL, or why the value does not fit this FMU's storage (a text or bytes longer
   than the block holds: refused wherever it may be set). */
static int set_given(fk_instance *c, const char *call, unsigned vr, const fk_value *x, const char *limit) {
    const fmikit_variable *v = VAR(vr);
    char r1[FK_REPR_SIZE], msg[512];
    if (discrete_in_continuous_time(c, call, v)) return FK_ERROR;
    if (v->causality != FMIKIT_INPUT && v->causality != FMIKIT_PARAMETER)
        return fk_error(c, call, "variable %s (causality %s) cannot be set", v->name, causality_name(v->causality));
    if (v->causality == FMIKIT_PARAMETER && c->s->initialized && !v->tunable)
        return fk_error(c, call, "parameter %s is fixed: it cannot change after initialization (value %s rejected)",
                        v->name, given_repr(v, x, r1));
    if (limit)
        return fk_error(c, call, "%s %s: %s; the previous value %s is kept", causality_name(v->causality), v->name,
                        limit, stored_repr(c, vr, r1));
    if (v->causality == FMIKIT_INPUT || c->s->initialized) {
        if (given_error(v, x, msg, sizeof msg))   /* the one message of the toolkit (fmikit.spec.out_of_range) */
            return fk_error(c, call, "%s %s; the previous value %s is kept", causality_name(v->causality), msg,
                            stored_repr(c, vr, r1));
        if (v->causality == FMIKIT_PARAMETER) return tune(c, call, vr, x);
        write_value(c, vr, x);
        return FK_OK;
    }
    write_value(c, vr, x);   /* a parameter before initialization: checked at the next configure */
    c->s->params_changed = 1;
    c->s->dirty = 1;
    return FK_OK;
}

int fk_set_value(fk_instance *c, const char *call, unsigned vr, double x) {
    fk_value given;
    given.number = x;
    return set_given(c, call, vr, &given, NULL);
}

int fk_set_integer(fk_instance *c, const char *call, unsigned vr, fmikit_integer x) {
    fk_value given;
    given.integer = x;
    return set_given(c, call, vr, &given, NULL);
}

int fk_set_text(fk_instance *c, const char *call, unsigned vr, const char *text) {
    const fmikit_variable *v = VAR(vr);
    char limit[160];
    fk_value given;
    if (!text) return fk_error(c, call, "%s %s: NULL is not a value", causality_name(v->causality), v->name);
    given.bytes = (const unsigned char *)text;
    given.size = strlen(text);
    if (given.size >= FMIKIT_TEXT_SIZE)   /* the one limit the Python FMU does not have: the block is fixed */
        snprintf(limit, sizeof limit, "a text of %lu bytes is longer than a String value of this FMU can be (%d "
                 "bytes)", (unsigned long)given.size, FMIKIT_TEXT_SIZE - 1);
    return set_given(c, call, vr, &given, given.size >= FMIKIT_TEXT_SIZE ? limit : NULL);
}

int fk_set_bytes(fk_instance *c, const char *call, unsigned vr, const unsigned char *bytes, size_t size) {
    const fmikit_variable *v = VAR(vr);
    char limit[160];
    fk_value given;
    if (!bytes && size) return fk_error(c, call, "%s %s: NULL is not a value", causality_name(v->causality), v->name);
    given.bytes = bytes;
    given.size = size;
    if (size > FMIKIT_BINARY_SIZE)   /* as a String's: the block is fixed */
        snprintf(limit, sizeof limit, "a value of %lu bytes is longer than a Binary value of this FMU can be (%d "
                 "bytes)", (unsigned long)size, FMIKIT_BINARY_SIZE);
    return set_given(c, call, vr, &given, size > FMIKIT_BINARY_SIZE ? limit : NULL);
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
fmikit_integer fk_cell(fk_instance *c, unsigned vr) { return *fmikit_cell(c->values, vr); }
const fmikit_bytes *fk_bytes(fk_instance *c, unsigned vr) { return bytes_of(c->values, vr); }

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
