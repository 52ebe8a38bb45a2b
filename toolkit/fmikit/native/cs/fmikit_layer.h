/*
 * What the FMI 2.0 and FMI 3.0 layers (fmi2_cs.c, fmi3_cs.c) share, written once (fmikit_layer.c):
 * the instance and its snapshot block (header, value table, texts, model data: an FMU state is a byte
 * copy of that block), logging and the failure latch, the state-machine check, start values, the
 * bounds of every parameter and input with the toolkit's one message format (fmikit.spec.out_of_range),
 * the typed value table (every type of FMIKIT_TYPES: the doubles, texts, 64-bit integer cells and bytes of
 * fmikit_model.h), refresh (configure, evaluate, output checks), the step, and the FMU-state functions.
 *
 * An API layer differs only in its names: its calls' prefix, the state names, the type names of its
 * get/set functions and the host's logger (`emit`). Statuses are the values both standards share:
 * FK_OK = fmi2OK = fmi3OK, FK_ERROR = fmi2Error = fmi3Error.
 */
#ifndef FMIKIT_LAYER_H
#define FMIKIT_LAYER_H

#include <math.h>
#include <stddef.h>
#include <stdint.h>

#include "fmikit_model.h"

#ifndef FMIKIT_MODEL_SYMBOL
#error "define FMIKIT_MODEL_SYMBOL (the model's fmikit_model object) when compiling the layer"
#endif
extern const fmikit_model FMIKIT_MODEL_SYMBOL;
#define MODEL (&FMIKIT_MODEL_SYMBOL)
#define N_VARS (MODEL->n_variables)
#define VAR(vr) (&MODEL->variables[vr])

enum { FK_OK = 0, FK_ERROR = 3 };

/* the FMI state machine's states (one bit each) */
enum fk_mode { MODE_INSTANTIATED = 1, MODE_INITIALIZATION = 2, MODE_STEP = 4, MODE_TERMINATED = 8,
               MODE_EVENT = 16, MODE_CONTINUOUS_TIME = 32 };   /* the last two: Model Exchange */
#define ANY_MODE (MODE_INSTANTIATED | MODE_INITIALIZATION | MODE_STEP | MODE_TERMINATED | MODE_EVENT | \
                  MODE_CONTINUOUS_TIME)

/* the names of one FMI version */
typedef struct {
    char magic[8];                /* first bytes of this version's FMU state: one version's state is never
                                     taken for the other's */
    const char *version;          /* "FMI 2.0" */
    const char *reset_call;       /* "fmi2Reset" */
    const char *free_call;        /* "fmi2FreeInstance" */
    const char *mode_names[6];    /* Instantiated, Initialization, Step, Terminated, Event, Continuous-Time */
    const char *token_name;       /* "GUID" */
    const char *state_kind;       /* "a native fmikit FMU" */
    const char *const *type_names;   /* per enum fmikit_type: the type of the get/set functions
                                        (FK_TYPE_NAMES2 or FK_TYPE_NAMES3) */
} fk_api;

/* the FMI 2.0 and FMI 3.0 names of each enum fmikit_type (FMIKIT_TYPES); FK_TYPE_NAMES2 is also the
   importers' name of a type (fmikit.types.FmiType.name: FMI 2.0's where FMI 2.0 has it) */
extern const char *const FK_TYPE_NAMES2[FMIKIT_N_TYPES];
extern const char *const FK_TYPE_NAMES3[FMIKIT_N_TYPES];
/* where variable vr's value lives (enum fmikit_storage) */
int fk_storage(unsigned vr);

/* Everything an instance remembers; followed in the same block by double values[n], the values a double
   does not hold (texts, integer cells, bytes) and the model data. */
typedef struct {
    char magic[8];
    char model_identifier[64];
    char token[64];            /* GUID (FMI 2.0) or instantiationToken (FMI 3.0) */
    uint64_t total_size;
    int32_t mode;
    int32_t configured;        /* the model's configure ran for the current parameters */
    int32_t params_changed;    /* a parameter was set since configure */
    int32_t dirty;             /* outputs are stale */
    int32_t initialized;       /* the initialization mode was left successfully */
    int32_t failed;            /* a model failure latched: calls refused until reset */
    double time;
    char failure[1024];        /* the message of that failure */
    /* the continuous part (fmikit_continuous.c) */
    int32_t has_next_event;    /* a time event is due at next_event */
    int32_t event_updates;     /* discrete updates at the current event (Model Exchange) */
    double next_event;
} fk_snapshot;

typedef struct fk_instance fk_instance;
struct fk_instance {
    const fk_api *api;
    /* the host's logger: one finished message */
    void (*emit)(fk_instance *c, int status, const char *category, const char *message);
    char *name;
    int logging_on;
    size_t size;               /* bytes of the snapshot block */
    fk_snapshot *s;
    double *values;
    void *data;
    fmikit_error err;
    char why[256];             /* reason a state is refused */
    int model_exchange;        /* instantiated for Model Exchange (fmi2_me.c, fmi3_me.c) */
    double *work;              /* the continuous part's work arrays (FK_WORK_SIZE doubles) */
    unsigned first_computed;   /* the first variable computed when read (der(<state>), indicators) */
    /* the variables the model computes (outputs, locals, calculated parameters) in value-reference
       order: what fk_refresh checks after evaluate (made once at fk_init, not per step) */
    unsigned *computed;
    size_t n_computed;
};

/* x inside the variable's declared range (finite, and each end open or closed as the spec declares) */
static inline int fk_in_range(const fmikit_variable *v, double x) {
    if (!isfinite(x)) return 0;
    if (v->has_min && (v->min_open ? !(x > v->min) : !(x >= v->min))) return 0;
    if (v->has_max && (v->max_open ? !(x < v->max) : !(x <= v->max))) return 0;
    return 1;
}

/* allocates the block and the name, sets the start values; 1 on success (else out of memory) */
int fk_init(fk_instance *c, const fk_api *api, const char *name, int logging_on,
            void (*emit)(fk_instance *, int, const char *, const char *));
void fk_free(fk_instance *c);
void fk_start_values(fk_instance *c);

void fk_log(fk_instance *c, int status, const char *category, const char *format, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 4, 5)))
#endif
    ;
/* "<instance>: <call>: <message>" with FK_ERROR; returns FK_ERROR */
int fk_error(fk_instance *c, const char *call, const char *format, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;
/* an error that stops the instance (model failure): latched until reset */
int fk_fail(fk_instance *c, const char *call, const char *format, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;
/* 1 (and an error logged) when the instance stopped after a failure */
int fk_refused(fk_instance *c, const char *call);
/* 1 (and an error logged) when the call is not allowed in the current state */
int fk_wrong_mode(fk_instance *c, const char *call, int modes);

int fk_set_debug_logging(fk_instance *c, const char *call, int logging_on, size_t n, const char *const categories[]);

/* (re)configure after a parameter change, evaluate, check the outputs; step_from: the step's start time
   when called from a step (the messages then say so, as the Python slave's do), else NULL */
int fk_refresh(fk_instance *c, const char *call, const double *step_from);
/* the step from t to t + h (finite, h > 0): the model's advance, or RK4 (fmikit_continuous.c) */
int fk_do_step(fk_instance *c, const char *call, double t, double h);

/* the value table: vr < N_VARS and of a type of `types` (bits 1 << enum fmikit_type), else an error
   naming the variable and its type (`call_type`: the call's type name) */
int fk_typed_vr(fk_instance *c, const char *call, unsigned vr, int types, const char *call_type);
/* "variable <name> (value reference <vr>) is a <type>, not a <call_type>" */
int fk_type_error(fk_instance *c, const char *call, const char *name, unsigned vr, const char *type,
                  const char *call_type);
/* an error for a value reference that is not in the table */
int fk_unknown_vr(fk_instance *c, const char *call, unsigned vr, unsigned n);
/* fmi*Set* of variable vr of a type of the double table (Real, Float32, Integer, Enumeration, Boolean as
   0.0/1.0): an input or a tunable parameter after initialization checked at once (the previous value
   kept), a parameter before it at the next configure */
int fk_set_value(fk_instance *c, const char *call, unsigned vr, double x);
/* the same for an Int8 ... UInt64 (a cell: x.u for a UInt64, x.i for the others) */
int fk_set_integer(fk_instance *c, const char *call, unsigned vr, fmikit_integer x);
/* fmi*SetString of String variable vr (the same rules) */
int fk_set_text(fk_instance *c, const char *call, unsigned vr, const char *text);
/* fmi3SetBinary of Binary variable vr: `size` bytes (NULL with size 0: no bytes; the same rules) */
int fk_set_bytes(fk_instance *c, const char *call, unsigned vr, const unsigned char *bytes, size_t size);
/* before a get of Integer/Boolean/String values: FK_OK when they can be read (stale outputs refreshed
   first); FK_ERROR when the instance stopped (*readable = 1: the values at the failure, for
   diagnostics) or the refresh failed (*readable = 0) */
int fk_get_ready(fk_instance *c, const char *call, int *readable);
/* the text of String variable vr, the cell of Int8 ... UInt64 variable vr, the bytes of Binary variable vr */
const char *fk_text(fk_instance *c, unsigned vr);
fmikit_integer fk_cell(fk_instance *c, unsigned vr);
const fmikit_bytes *fk_bytes(fk_instance *c, unsigned vr);

/* FMU state: a byte copy of the snapshot block */
const char *fk_foreign_state(fk_instance *c, const fk_snapshot *s, size_t size);
int fk_get_state(fk_instance *c, const char *call, void **state);
int fk_set_state(fk_instance *c, const char *call, const void *state);
int fk_free_state(fk_instance *c, const char *call, void **state);
int fk_state_size(fk_instance *c, const char *call, const void *state, size_t *size);
int fk_serialize_state(fk_instance *c, const char *call, const void *state, unsigned char *bytes, size_t size);
int fk_deserialize_state(fk_instance *c, const char *call, const unsigned char *bytes, size_t size, void **state);

/* The continuous part (fmikit_continuous.c). Model Exchange: the version's file checks the state
   machine first; each fk_me_* function but fk_me_fill_computed refuses a Co-Simulation instance with a
   logged reason. */
#define FK_WORK_STATES 10      /* work arrays of n_continuous_states doubles */
#define FK_WORK_INDICATORS 3   /* work arrays of n_event_indicators doubles */
/* the doubles of an instance's work arrays (fk_init allocates them) */
#define FK_WORK_SIZE (FK_WORK_STATES * (size_t)MODEL->n_continuous_states + FK_WORK_INDICATORS * (size_t)MODEL->n_event_indicators)
int fk_me_instance(fk_instance *c, const char *call);
int fk_me_set_time(fk_instance *c, const char *call, double time);
int fk_me_set_states(fk_instance *c, const char *call, const double x[], size_t nx);
int fk_me_get_states(fk_instance *c, const char *call, double x[], size_t nx);
int fk_me_get_derivatives(fk_instance *c, const char *call, double dx[], size_t nx);
int fk_me_get_nominals(fk_instance *c, const char *call, double x_nominal[], size_t nx);
int fk_me_get_event_indicators(fk_instance *c, const char *call, double z[], size_t ni);
/* Event Mode or Continuous-Time Mode entered (`mode`): a new event iteration starts */
int fk_me_enter_mode(fk_instance *c, const char *call, int mode);
/* one discrete update of the event iteration (on_event), then the next time event */
int fk_me_update(fk_instance *c, const char *call, int *needed, int *values_changed, int *next_defined,
                 double *next);
/* called by the Real/Float64 getter after its refresh: the derivative and indicator variables among vr[]
   computed (either interface) */
int fk_me_fill_computed(fk_instance *c, const char *call, const unsigned vr[], size_t nvr);
/* Co-Simulation of a model with rk4: the initial event iteration (at the end of initialization) */
int fk_initial_event(fk_instance *c, const char *call);

#endif
