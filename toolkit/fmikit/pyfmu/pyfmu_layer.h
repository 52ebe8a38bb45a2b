/*
 * The version-neutral layer of the Python FMU binaries: the instance, its state machine, its messages,
 * instantiation, the calls that drive the slave (pyfmu_slave.h) and the FMU state; the values by type
 * are pyfmu_values.h's. Written once for FMI 2.0 (fmi2_python.c) and FMI 3.0 (fmi3_python.c).
 *
 * An adapter is thin: it translates its version's arguments and statuses and gives, in its name table
 * (pf_api), the words of its version: the names of its calls, states and arguments, and the few message
 * forms in which the two binaries differ. Each message is made in those words where it is made. Statuses
 * are the numbers both standards share (PF_OK = fmi2OK = fmi3OK, ..., PF_FATAL).
 *
 * An entry point checks its state first (pf_enter, the adapter's allowed states), then calls one function
 * here. Status channel: a call returns the worst status the model logged during it; a Python exception
 * escaping the model is PF_ERROR with its text (the instance stays usable); a logged PF_FATAL stops the
 * instance (every call but freeing it is refused).
 *
 * Model Exchange (issue 28) goes over the same pieces: its states join pf_state, its slave methods
 * PF_SLAVE_NAMES, its entry points the adapters (each calling one function here, as the CS ones do).
 */
#ifndef PYFMU_LAYER_H
#define PYFMU_LAYER_H

#include <stddef.h>

#include "pyfmu_slave.h"

/* The states of the co-simulation state machine (one bit each in a set of allowed states). */
typedef enum {
    PF_INSTANTIATED, PF_INITIALIZATION, PF_STEP, PF_STEP_FAILED, PF_TERMINATED, PF_FAILED_FATALLY, PF_N_STATES
} pf_state;
#define PF_IN(state) (1u << (state))
#define PF_ALIVE (PF_IN(PF_INSTANTIATED) | PF_IN(PF_INITIALIZATION) | PF_IN(PF_STEP) | PF_IN(PF_STEP_FAILED) | \
                  PF_IN(PF_TERMINATED))
#define PF_ANY_STATE (PF_ALIVE | PF_IN(PF_FAILED_FATALLY))
/* values are read from initialization on (before, only start values exist); set until a step ends */
#define PF_GET_STATES (PF_IN(PF_INITIALIZATION) | PF_IN(PF_STEP) | PF_IN(PF_STEP_FAILED) | PF_IN(PF_TERMINATED))
#define PF_SET_STATES (PF_IN(PF_INSTANTIATED) | PF_IN(PF_INITIALIZATION) | PF_IN(PF_STEP))

/* The C type of the values of one get/set call; its conversions are pyfmu_values.c's. */
typedef enum {
    PF_F64, PF_F32, PF_I8, PF_U8, PF_I16, PF_U16, PF_I32, PF_U32, PF_I64, PF_U64,
    PF_BOOL_INT,    /* fmi2Boolean: an int */
    PF_BOOL_C,      /* fmi3Boolean: a C bool */
    PF_TEXT,        /* fmi2String, fmi3String */
#if PF_FMI3_TYPES
    PF_BYTES,       /* fmi3Binary: a size and a pointer per value (pf_binary_out, pf_binary_in) */
#endif
    PF_N_STORAGES
} pf_storage;

/* One fmi<v>Get<T>/fmi<v>Set<T> pair of an adapter: it reads the rows of pyfmu_types.h whose call in that
 * version is `type`. */
typedef struct {
    const char *get, *set;   /* "fmi3GetFloat64", "fmi3SetFloat64" */
    const char *type;        /* "Float64" */
    pf_storage storage;
} pf_call;
#define PF_MAX_CALLS 16   /* an adapter has at most this many (FMI 3.0: 13) */

typedef struct pf_instance pf_instance;

/* The name table of one FMI version, and the forms of its messages. */
typedef struct {
    int version;                          /* 2 or 3 */
    const char *version_name;             /* "FMI 2.0" */
    /* one finished message to the host's logger (s->logger, nothing when it is NULL) */
    void (*emit)(pf_instance *s, int status, const char *category, const char *message);
    /* the resources folder from the instantiation's argument (pyfmu_resources.h) */
    int (*resources)(const char *argument, char *out, size_t size, char *why, size_t why_size);
    const pf_call *calls;                 /* the get/set functions of the version */
    size_t n_calls;
    const char *state_names[PF_N_STATES];
    const char *wrong_state;              /* the message of a call in a wrong state: format of (call, state) */
    const char *instantiate_call, *free_call, *do_step_call, *state_size_call;
    const char *resources_argument;       /* "fmuResourceLocation" */
    /* the model description's token: the argument, the attribute, where it stands (NULL-terminated),
     * and what a mismatch adds */
    const char *token_argument, *token_attribute, *token_patterns[4], *token_mismatch;
    const char *state_argument;           /* "FMUstate" */
    const char *not_a_state_note;         /* after "not an FMU state of this FMU (NULL or already freed)" */
    const char *not_freed_note;           /* after fmi<v>FreeFMUstate's "not an FMU state of this FMU" */
    unsigned state_magic;                 /* the first word of this version's FMU states */
    int prefix;                           /* the binary's messages start with "<instance>: " */
    int typed;                            /* value references checked here: types, array sizes (FMI 3.0) */
    int time_variable;                    /* the value reference after the slave's variables is time */
    int step_failed_state;                /* a discarded step leaves the instance in PF_STEP_FAILED */
} pf_api;

/* the host's logger, as the adapter's emit casts it back (fmi2CallbackLogger, fmi3LogMessageCallback) */
typedef void (*pf_logger)(void);

struct pf_instance {
    const pf_api *api;
    pf_logger logger;                     /* NULL: the host gave none */
    void *environment;                    /* its first argument */
    char *name, *token, *resources, *module, *model_id;
    int visible, logging_on;
    pf_state state;
    int worst;                            /* the worst status of the call in progress */
    const char *call;                     /* the call in progress */
    double last_successful_time;          /* the end of the last step that succeeded */
    pf_slave slave;
    unsigned call_rows[PF_MAX_CALLS];     /* the rows each of the api's calls reads (PF_ROW bits) */
    int calls_bound;                      /* ... computed (at the first get or set) */
    unsigned *scalars;                    /* an array call's value references as the slave's (grow-only) */
    size_t n_scalars;
};

/* ---- the instance ---------------------------------------------------------------------------------- */
/* A new instance of `api` with the host's logger; NULL: out of memory. */
pf_instance *pf_new(const pf_api *api, const char *name, int visible, int logging_on, pf_logger logger,
                    void *environment);
/* Find the resources, the model and a Python runtime, create the slave: the instance, else NULL (the
 * reason logged, the instance freed). */
void *pf_instantiate(pf_instance *s, const char *token, const char *resource_argument);
/* An instantiation refused before that: "<instantiate call>: <reason>" logged (after "<instance>: " where
 * messages say it), the instance freed; NULL. */
void *pf_refuse(pf_instance *s, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;
void pf_free(pf_instance *s);   /* the slave released, the instance freed; NULL: nothing */

/* A message of this binary: raises the call's status; PF_OK ones only with logging on. */
void pf_say(pf_instance *s, int status, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;
/* The message of a call in a state it is not allowed in (pf_enter). */
void pf_wrong_state(pf_instance *s, const char *call);

/* The start of a call: its status reset, 1 when `allowed` has the current state (else the message and 0).
 * The three below are inline: every FMI call goes through them. */
static inline int pf_enter(pf_instance *s, const char *call, unsigned allowed) {
    s->worst = PF_OK;
    s->call = call;
    if (allowed & PF_IN(s->state)) return 1;
    pf_wrong_state(s, call);
    return 0;
}
/* Python alive and the slave there (a Python host may be exiting: never touch Python then). */
static inline int pf_python(const pf_instance *s) { return py_alive() && s->slave.obj; }
/* The status of a call: the worst of st and what was logged during it; PF_FATAL stops the instance. */
static inline int pf_finish(pf_instance *s, int st) {
    if (s->worst > st) st = s->worst;
    if (st >= PF_FATAL) { st = PF_FATAL; s->state = PF_FAILED_FATALLY; }
    return st;
}
/* An exception escaped the model (GIL held): PF_ERROR with its text, after "<call>: ". */
void pf_report_exception(pf_instance *s, const char *call);
/* The slave's log queue to the host (GIL held). */
void pf_drain(pf_instance *s);

/* ---- the slave's calls (after pf_enter) ------------------------------------------------------------- */
int pf_setup_experiment(pf_instance *s, const char *call, int tolerance_defined, double tolerance, double start,
                        int stop_defined, double stop);
int pf_enter_initialization(pf_instance *s, const char *call);
int pf_exit_initialization(pf_instance *s, const char *call);
int pf_terminate(pf_instance *s, const char *call);
int pf_reset(pf_instance *s, const char *call);   /* a fresh slave, the original arguments */
/* the step from t to t + h; slave_time (may be NULL): the slave's time after it (else t) */
int pf_do_step(pf_instance *s, const char *call, double t, double h, double *slave_time);

/* ---- FMU state: the slave's _get_fmu_state and the FMI state it was taken in ----------------------- */
int pf_get_state(pf_instance *s, const char *call, void **state);
int pf_set_state(pf_instance *s, const char *call, void *state);
int pf_free_state(pf_instance *s, const char *call, void **state);
int pf_state_size(pf_instance *s, const char *call, void *state, size_t *size);
int pf_serialize_state(pf_instance *s, const char *call, void *state, char *bytes, size_t size);
int pf_deserialize_state(pf_instance *s, const char *call, const char *bytes, size_t size, void **state);

#endif
