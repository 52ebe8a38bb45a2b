/*
 * The slave: the pythonfmu `Fmi2Slave` object an instance runs (fmikit/slave.py), reached through the
 * Python C API (pyfmu_cpython.h). Creating it under a module name unique to the FMU (the runtime
 * helper's `create`), calling its methods by id (their names interned once per slave: no lookup by name
 * per step), draining its log queue, describing an exception it raised, reading its types (the class's
 * _META and _ELEMENTS), its time and the names of its variables. Nothing here knows an FMI version or
 * logs: results go back to the caller (pyfmu_layer.c), which reports.
 *
 * Every function but pf_bind_helpers and pf_slave_release is called with the GIL held.
 */
#ifndef PYFMU_SLAVE_H
#define PYFMU_SLAVE_H

#include <stddef.h>

#include "pyfmu_cpython.h"
#include "pyfmu_table.h"
#include "pyfmu_types.h"

/* the statuses: pythonfmu's Fmi2Status numbers, which fmi2Status and fmi3Status share */
enum { PF_OK = 0, PF_WARNING = 1, PF_DISCARD = 2, PF_ERROR = 3, PF_FATAL = 4 };

/* the slave's methods and attributes the layer uses, by id */
#define PF_SLAVE_NAMES(X)                                                                               \
    X(PF_SETUP_EXPERIMENT, "setup_experiment") X(PF_ENTER_INITIALIZATION, "enter_initialization_mode")   \
    X(PF_EXIT_INITIALIZATION, "exit_initialization_mode") X(PF_DO_STEP, "do_step")                      \
    X(PF_TERMINATE, "terminate") X(PF_GET_STATE, "_get_fmu_state") X(PF_SET_STATE, "_set_fmu_state")    \
    X(PF_STATE_TO_BYTES, "_fmu_state_to_bytes") X(PF_STATE_FROM_BYTES, "_fmu_state_from_bytes")         \
    X(PF_TIME, "_time") X(PF_REFUSED, "_refused") X(PF_SPEAK, "_fmi_speak")

#define PF_SLAVE_NAME_ID(id, name) id,
typedef enum { PF_SLAVE_NAMES(PF_SLAVE_NAME_ID) PF_N_SLAVE_NAMES } pf_slave_name;
#undef PF_SLAVE_NAME_ID

typedef struct {
    PyObj *cls, *obj, *log_queue;
    PyObj *strings;                        /* the texts of the last string get (they stay valid until the next) */
    PyObj *names[PF_N_SLAVE_NAMES];        /* interned */
    PyObj *getters[PF_N_TYPES], *setters[PF_N_TYPES];
    pf_table table;                        /* the fast path on the slave's value table */
    /* read at creation with read_types (NULL without a class _META): per value reference its type (a
     * pf_type_id) and its number of values (1 a scalar; n the first scalar of an array of n, the FMI 3.0
     * variable; 0 its later scalars, no FMI 3.0 variable); n_vars value references (-1: unknown) */
    unsigned char *types;
    unsigned *counts;
    long n_vars;
    int has_arrays;
} pf_slave;

/* With the interpreter running (GIL held by nobody): the runtime helper's `create` and `describe` in
 * py (pyfmu_cpython.h), set up once per interpreter. 0 with the reason. */
int pf_bind_helpers(char *why, size_t why_size);

/* The slave of the model `module`.py in `resources`, class `model_id`, with the instance's arguments
 * (token: the GUID or instantiationToken, which names its module); read_types: its types too. 0: not
 * created, after report(ctx) was called with the exception still set. */
int pf_slave_create(pf_slave *sl, const char *resources, const char *module, const char *model_id,
                    const char *token, const char *instance_name, int visible, int read_types,
                    void (*report)(void *ctx), void *ctx);
/* Every reference dropped (GIL taken here; after finalization only forgotten). */
void pf_slave_release(pf_slave *sl);
/* The per-variable tables of read_types freed. */
void pf_slave_free_types(pf_slave *sl);

/* slave.<name>(a1, a2, a3) (NULL-terminated); NULL: an exception (or a name that could not be interned).
 * Inline, as the three below: a step calls them. */
static inline PyObj *pf_slave_call(pf_slave *sl, pf_slave_name name, PyObj *a1, PyObj *a2, PyObj *a3) {
    PyObj *m = sl->names[name];
    return m ? py.Object_CallMethodObjArgs(sl->obj, m, a1, a2, a3, NULL) : NULL;
}
/* the class's <name>(arg) (the FMU-state (de)serializers are class methods) */
static inline PyObj *pf_slave_call_class(pf_slave *sl, pf_slave_name name, PyObj *arg) {
    PyObj *m = sl->names[name];
    return m ? py.Object_CallMethodObjArgs(sl->cls, m, arg, NULL) : NULL;
}
/* slave.<getter of type id>(vrs) / slave.<setter>(vrs, values) */
static inline PyObj *pf_slave_get(pf_slave *sl, int type_id, PyObj *vrs) {
    PyObj *m = sl->getters[type_id];
    return m ? py.Object_CallMethodObjArgs(sl->obj, m, vrs, NULL) : NULL;
}
static inline PyObj *pf_slave_set(pf_slave *sl, int type_id, PyObj *vrs, PyObj *values) {
    PyObj *m = sl->setters[type_id];
    return m ? py.Object_CallMethodObjArgs(sl->obj, m, vrs, values, NULL) : NULL;
}

/* Each message of the slave's log queue handed to sink(ctx, status, category or NULL, text), then the
 * queue emptied. */
typedef void (*pf_log_sink)(void *ctx, int status, const char *category, const char *text);
void pf_slave_drain(pf_slave *sl, pf_log_sink sink, void *ctx);

/* The exception in flight described ("Type: message") into out, and cleared. */
void pf_describe_exception(char *out, size_t size);
/* A list of the value references (new reference; NULL: an exception). */
PyObj *pf_vr_list(const unsigned vr[], size_t nvr);
/* The slave's current time (its _time); 0 when it cannot be read. */
int pf_slave_time(pf_slave *sl, double *t);
/* "<name> (value reference <vr>)", or "with value reference <vr>" when the class has no _META. */
void pf_slave_variable_name(pf_slave *sl, unsigned vr, char *out, size_t size);

#endif
