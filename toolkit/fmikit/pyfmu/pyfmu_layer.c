/*
 * The version-neutral layer of the Python FMU binaries (pyfmu_layer.h): messages, the state machine,
 * instantiation, the slave's calls and the FMU state. The values by type are pyfmu_values.c's.
 */
#include "pyfmu_layer.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "pyfmu_discovery.h"
#include "pyfmu_files.h"

/* ---- messages ------------------------------------------------------------------------------------ */
static const char *category_of(int status) {
    switch (status) {
    case PF_OK: return "logAll";
    case PF_WARNING: return "logStatusWarning";
    case PF_DISCARD: return "logStatusDiscard";
    case PF_ERROR: return "logStatusError";
    default: return "logStatusFatal";
    }
}

void pf_say(pf_instance *s, int status, const char *fmt, ...) {
    if (status > s->worst) s->worst = status;
    if (status == PF_OK && !s->logging_on) return;
    if (py.ok && !py_alive()) return;   /* the interpreter is gone: the logger may have been Python code */
    char text[WHY_LEN + 1024], line[WHY_LEN + 1600];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(text, sizeof text, fmt, ap);
    va_end(ap);
    if (!s->api->prefix) {
        s->api->emit(s, status, category_of(status), text);
        return;
    }
    snprintf(line, sizeof line, "%s: %s", s->name, text);
    s->api->emit(s, status, category_of(status), line);
}

/* A message of the model (its own text, which names the instance). */
static void forward(void *ctx, int status, const char *category, const char *message) {
    pf_instance *s = (pf_instance *)ctx;
    if (status > s->worst) s->worst = status;
    if (status == PF_OK && !s->logging_on) return;
    if (!category || !category[0]) category = category_of(status);
    s->api->emit(s, status, category, message);   /* in this version's words: the slave was told it */
}

void pf_drain(pf_instance *s) { pf_slave_drain(&s->slave, forward, s); }

void pf_report_exception(pf_instance *s, const char *call) {
    char text[WHY_LEN + 1024];
    pf_describe_exception(text, sizeof text);
    pf_say(s, PF_ERROR, "%s: the model raised %s", call, text);
}

static void instantiate_error(pf_instance *s, const char *fmt, va_list ap) {
    char text[WHY_LEN + 512], line[WHY_LEN + 1024];
    vsnprintf(text, sizeof text, fmt, ap);
    if (s->api->prefix)
        snprintf(line, sizeof line, "%s: %s: %s", s->name[0] ? s->name : "?", s->api->instantiate_call, text);
    else
        snprintf(line, sizeof line, "%s: %s", s->api->instantiate_call, text);
    s->api->emit(s, PF_ERROR, "logStatusError", line);
}

void *pf_refuse(pf_instance *s, const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    instantiate_error(s, fmt, ap);
    va_end(ap);
    pf_free(s);
    return NULL;
}

/* pf_refuse's message, the instance kept (the caller frees it) */
static void refused(pf_instance *s, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;
static void refused(pf_instance *s, const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    instantiate_error(s, fmt, ap);
    va_end(ap);
}

/* ---- calls and states -------------------------------------------------------------------------- */
/* 1 when the slave stopped after an error and said so for `call` (its words, the native layer's: a
 * failure leaves the state where it happened, so the reason is the failure, not the state) */
static int slave_refused(pf_instance *s, const char *call) {
    if (!pf_python(s)) return 0;
    int g = py.GILState_Ensure();
    PyObj *name = py.Unicode_FromString(call);
    PyObj *r = name ? pf_slave_call(&s->slave, PF_REFUSED, name, NULL, NULL) : NULL;
    int refused = r ? py.Object_IsTrue(r) == 1 : 0;
    if (r) py.DecRef(r);
    else py.Err_Clear();
    if (name) py.DecRef(name);
    pf_drain(s);
    py.GILState_Release(g);
    return refused;
}

void pf_wrong_state(pf_instance *s, const char *call) {
    if (s->state == PF_FAILED_FATALLY)
        pf_say(s, PF_ERROR, "%s: refused: the instance failed fatally before (only %s is allowed)", call,
               s->api->free_call);
    else if (!slave_refused(s, call))
        pf_say(s, PF_ERROR, s->api->wrong_state, call, s->api->state_names[s->state]);
}

/* slave.<method>(a1, a2, a3): its exception reported, its log drained; the call's status (GIL held) */
static int simple_call(pf_instance *s, const char *call, pf_slave_name method, PyObj *a1, PyObj *a2, PyObj *a3) {
    PyObj *r = pf_slave_call(&s->slave, method, a1, a2, a3);
    if (r) py.DecRef(r);
    else pf_report_exception(s, call);
    pf_drain(s);
    return pf_finish(s, PF_OK);
}

/* ---- the instance --------------------------------------------------------------------------------- */
static char *copy_text(const char *x) {
    size_t n = strlen(x ? x : "");
    char *d = (char *)malloc(n + 1);
    if (d) memcpy(d, x ? x : "", n + 1);
    return d;
}

pf_instance *pf_new(const pf_api *api, const char *name, int visible, int logging_on, pf_logger logger,
                    void *environment) {
    pf_instance *s = (pf_instance *)calloc(1, sizeof *s);
    if (!s) return NULL;
    s->api = api;
    s->logger = logger;
    s->environment = environment;
    s->visible = visible;
    s->logging_on = logging_on;
    s->slave.n_vars = -1;
    s->call = api->instantiate_call;
    s->name = copy_text(name);
    if (s->name) return s;
    free(s);
    return NULL;
}

void pf_free(pf_instance *s) {
    if (!s) return;
    pf_slave_release(&s->slave);
    free(s->name); free(s->token); free(s->resources); free(s->module); free(s->model_id);
    free(s->scalars);
    free(s);
}

static void report_creation(void *ctx) {
    pf_instance *s = (pf_instance *)ctx;
    char call[160];
    snprintf(call, sizeof call, "%s: creating the model", s->api->instantiate_call);
    pf_report_exception(s, call);
}

/* The slave names the calls in its messages in this version's words (fmikit's slave: _fmi_speak(version);
 * a slave without it keeps its own) (GIL held). */
static void tell_version(pf_instance *s) {
    PyObj *v = py.Long_FromLong(s->api->version);
    PyObj *r = v ? pf_slave_call(&s->slave, PF_SPEAK, v, NULL, NULL) : NULL;
    if (r) py.DecRef(r);
    if (v) py.DecRef(v);
    if (py.Err_Occurred()) py.Err_Clear();
}

/* Create the slave object (GIL held). 1 when it exists and logged no error. */
static int create_slave(pf_instance *s) {
    int made = pf_slave_create(&s->slave, s->resources, s->module, s->model_id, s->token, s->name, s->visible,
                               s->api->typed, report_creation, s);
    if (made) tell_version(s);
    if (made) pf_drain(s);
    return made && s->worst < PF_ERROR;
}

/* modelDescription.xml beside the resources folder names this token (when it is there). */
static int check_token(const pf_api *api, const char *resources, const char *token, char *why, size_t why_size) {
    char md[PATH_MAX_LEN], dir[PATH_MAX_LEN];
    snprintf(dir, sizeof dir, "%s", resources);
    pf_dirname(dir);
    pf_join(md, sizeof md, dir, "modelDescription.xml");
    char *xml = pf_read_text(md, 64u << 20);
    if (!xml) return 1;   /* some importers extract only binaries/ and resources/ (fmpy.simulate_fmu) */
    const char *p = NULL;
    for (int i = 0; !p && api->token_patterns[i]; i++) {
        p = strstr(xml, api->token_patterns[i]);
        if (p) p += strlen(api->token_patterns[i]);
    }
    int ok = 0;
    if (p) {
        const char *e = strchr(p, '"');
        ok = e && (size_t)(e - p) == strlen(token) && strncmp(p, token, (size_t)(e - p)) == 0;
        if (!ok) snprintf(why, why_size, "%s \"%.100s\" does not match the %s \"%.*s\" of %s%s", api->token_argument,
                          token, api->token_attribute, e ? (int)((e - p) > 100 ? 100 : (e - p)) : 0, p, md,
                          api->token_mismatch);
    } else {
        snprintf(why, why_size, "%s has no %s attribute", md, api->token_attribute);
    }
    free(xml);
    return ok;
}

/* The model of the resources folder: the module slavemodule.txt names, its script there. */
static int find_model(const char *resources, char *module, size_t module_size, char *why) {
    char file[PATH_MAX_LEN];
    pf_join(file, sizeof file, resources, "slavemodule.txt");
    char *text = pf_read_text(file, 1 << 16);
    int named = text && pf_first_entry(text, module, module_size);
    free(text);
    if (!named) {
        snprintf(why, WHY_LEN, "the resource folder %s holds no model: %s is missing or empty", resources, file);
        return 0;
    }
    char script[600];
    snprintf(script, sizeof script, "%s.py", module);
    pf_join(file, sizeof file, resources, script);
    if (!pf_is_file(file)) {
        snprintf(why, WHY_LEN, "the resource folder %s holds no model: %s is missing", resources, file);
        return 0;
    }
    return 1;
}

/* The resources folder, the model identifier and the model; 0 with the reason in why. */
static int locate(pf_instance *s, const char *token, const char *argument, char *resources, char *mid,
                  size_t mid_size, char *module, size_t module_size, char *why) {
    if (!s->api->resources(argument, resources, PATH_MAX_LEN, why, WHY_LEN)) return 0;
    if (!pf_is_dir(resources)) {
        snprintf(why, WHY_LEN, "the resource folder %s (%s \"%.300s\") does not exist", resources,
                 s->api->resources_argument, argument);
        return 0;
    }
    if (!pf_model_identifier(mid, mid_size)) { snprintf(why, WHY_LEN, "cannot find this binary's file name"); return 0; }
    if (!find_model(resources, module, module_size, why)) return 0;
    return check_token(s->api, resources, token, why, WHY_LEN);
}

static int start(pf_instance *s, const char *token, const char *argument, char *why, char *resources) {
    char mid[512], module[512];
    if (!locate(s, token, argument, resources, mid, sizeof mid, module, sizeof module, why)) {
        refused(s, "%s", why);
        return 0;
    }
    if (!pf_ensure_python(resources, why, WHY_LEN)) {
        char *msg = (char *)malloc(WHY_LEN + 256);
        if (msg) {
            snprintf(msg, WHY_LEN + 256, "no usable Python runtime; tried, in order:%s\n"
                     "Set FMIKIT_PYTHON to a Python executable or libpython, or name one in %s%cfmikit%cpython.txt",
                     why, resources, PATH_SEP, PATH_SEP);
            refused(s, "%s", msg);
            free(msg);
        }
        return 0;
    }
    s->token = copy_text(token); s->resources = copy_text(resources);
    s->module = copy_text(module); s->model_id = copy_text(mid);
    if (!s->token || !s->resources || !s->module || !s->model_id) return 0;
    int g = py.GILState_Ensure();
    int ok = create_slave(s);
    py.GILState_Release(g);
    if (!ok) {
        pf_slave_release(&s->slave);
        refused(s, "the model %s could not be created (%s)", mid, py_origin);
        return 0;
    }
    s->state = PF_INSTANTIATED;
    return 1;
}

void *pf_instantiate(pf_instance *s, const char *token, const char *resource_argument) {
    char *why = (char *)calloc(1, WHY_LEN);
    char *resources = (char *)calloc(1, PATH_MAX_LEN);
    int ok = why && resources && start(s, token, resource_argument, why, resources);
    free(why);
    free(resources);
    if (ok) return s;
    pf_free(s);
    return NULL;
}

/* ---- the slave's calls ------------------------------------------------------------------------------ */
int pf_setup_experiment(pf_instance *s, const char *call, int tolerance_defined, double tolerance, double start,
                        int stop_defined, double stop) {
    if (!pf_python(s)) return PF_ERROR;
    int g = py.GILState_Ensure();
    PyObj *t0 = py.Float_FromDouble(start);
    PyObj *t1 = stop_defined ? py.Float_FromDouble(stop) : (py.IncRef(py.None_), py.None_);
    PyObj *tol = tolerance_defined ? py.Float_FromDouble(tolerance) : (py.IncRef(py.None_), py.None_);
    int st = PF_ERROR;
    if (t0 && t1 && tol) st = simple_call(s, call, PF_SETUP_EXPERIMENT, t0, t1, tol);
    else pf_report_exception(s, call);
    if (t0) py.DecRef(t0);
    if (t1) py.DecRef(t1);
    if (tol) py.DecRef(tol);
    py.GILState_Release(g);
    return pf_finish(s, st);
}

/* slave.<method>() from a call that moves to state `to` when it succeeds (PF_WARNING at worst) */
static int transition(pf_instance *s, const char *call, pf_slave_name method, pf_state to) {
    if (!pf_python(s)) return PF_ERROR;
    int g = py.GILState_Ensure();
    int st = simple_call(s, call, method, NULL, NULL, NULL);
    py.GILState_Release(g);
    if (st <= PF_WARNING) s->state = to;
    return st;
}

int pf_enter_initialization(pf_instance *s, const char *call) {
    return transition(s, call, PF_ENTER_INITIALIZATION, PF_INITIALIZATION);
}

int pf_exit_initialization(pf_instance *s, const char *call) {
    return transition(s, call, PF_EXIT_INITIALIZATION, PF_STEP);
}

int pf_terminate(pf_instance *s, const char *call) {
    if (!pf_python(s)) return PF_ERROR;
    int g = py.GILState_Ensure();
    int st = simple_call(s, call, PF_TERMINATE, NULL, NULL, NULL);
    py.GILState_Release(g);
    if (st != PF_FATAL) s->state = PF_TERMINATED;
    return st;
}

/* A fresh slave object with the original arguments; also revives an instance whose calls failed with an
 * error (not one that failed fatally: pf_enter refuses it). */
int pf_reset(pf_instance *s, const char *call) {
    if (!pf_python(s)) return PF_ERROR;
    pf_slave_release(&s->slave);
    int g = py.GILState_Ensure();
    int ok = create_slave(s);
    py.GILState_Release(g);
    s->last_successful_time = 0.0;
    if (!s->slave.obj) {
        pf_say(s, PF_FATAL, "%s: the model could not be re-created", call);
        return pf_finish(s, PF_FATAL);
    }
    s->state = PF_INSTANTIATED;
    return pf_finish(s, ok ? PF_OK : PF_ERROR);
}

int pf_do_step(pf_instance *s, const char *call, double t, double h, double *slave_time) {
    if (!pf_python(s)) return PF_ERROR;
    int g = py.GILState_Ensure();
    PyObj *pt = py.Float_FromDouble(t), *ph = py.Float_FromDouble(h);
    int st = PF_OK;
    PyObj *r = (pt && ph) ? pf_slave_call(&s->slave, PF_DO_STEP, pt, ph, NULL) : NULL;
    if (!r) {
        pf_report_exception(s, call);
    } else {
        int ok = py.Object_IsTrue(r);
        py.DecRef(r);
        if (ok == 0) {
            st = PF_DISCARD;   /* as pythonfmu: a falsy do_step result */
            pf_say(s, PF_DISCARD, "%s: the model did not complete the step from t = %.17g s (do_step returned a "
                   "false value)", call, t);
        } else if (ok < 0) {
            pf_report_exception(s, call);
        }
    }
    if (pt) py.DecRef(pt);
    if (ph) py.DecRef(ph);
    pf_drain(s);
    if (slave_time && !pf_slave_time(&s->slave, slave_time)) *slave_time = t;
    py.GILState_Release(g);
    st = pf_finish(s, st);
    if (st <= PF_WARNING) s->last_successful_time = t + h;
    else if (st == PF_DISCARD && s->api->step_failed_state) s->state = PF_STEP_FAILED;
    return st;
}

/* ---- FMU state ------------------------------------------------------------------------------------ */
typedef struct {
    unsigned magic;               /* the api's state_magic: one version's states are not the other's */
    PyObj *state;                 /* what the slave's _get_fmu_state returned */
    int has_machine;              /* the FMI state below is known (not so for deserialized bytes) */
    int machine;                  /* the pf_state it was taken in */
    double last_successful_time;
} saved_state;

/* The serialized form is exactly the slave's _fmu_state_to_bytes (its own format, readable by other
 * tools); the FMI state is not in it: a deserialized state is restored as one of an initialized
 * instance (pf_set_state). */

static saved_state *as_saved(pf_instance *s, const char *call, void *state) {
    saved_state *x = (saved_state *)state;
    if (!x || x->magic != s->api->state_magic || !x->state) {
        pf_say(s, PF_ERROR, "%s: not an FMU state of this FMU (NULL or already freed)%s", call,
               s->api->not_a_state_note);
        return NULL;
    }
    return x;
}

/* A new state object (and its FMI state) into *state, reusing an existing one of this version. */
static int store_state(pf_instance *s, void **state, PyObj *obj, int has_machine) {
    saved_state *x = (saved_state *)*state;
    if (x && x->magic == s->api->state_magic && x->state) {
        py.DecRef(x->state);
    } else {
        x = (saved_state *)calloc(1, sizeof(saved_state));
        if (!x) return 0;
        x->magic = s->api->state_magic;
        *state = x;
    }
    x->state = obj;
    x->has_machine = has_machine;
    x->machine = has_machine ? (int)s->state : 0;
    x->last_successful_time = has_machine ? s->last_successful_time : 0.0;
    return 1;
}

/* r (a new state object or NULL) stored into *state when the call succeeded (GIL held) */
static int keep_state(pf_instance *s, const char *call, void **state, PyObj *r, int has_machine) {
    int st = pf_finish(s, PF_OK);
    if (r && st < PF_ERROR) {
        if (!store_state(s, state, r, has_machine)) {
            py.DecRef(r);
            pf_say(s, PF_ERROR, "%s: out of memory", call);
            st = pf_finish(s, PF_ERROR);
        }
    } else if (r) {
        py.DecRef(r);
    }
    return st;
}

int pf_get_state(pf_instance *s, const char *call, void **state) {
    if (!state) { pf_say(s, PF_ERROR, "%s: %s is NULL", call, s->api->state_argument); return PF_ERROR; }
    if (!pf_python(s)) return PF_ERROR;
    int g = py.GILState_Ensure();
    PyObj *r = pf_slave_call(&s->slave, PF_GET_STATE, NULL, NULL, NULL);
    if (!r) pf_report_exception(s, call);
    pf_drain(s);
    int st = keep_state(s, call, state, r, 1);
    py.GILState_Release(g);
    return st;
}

int pf_set_state(pf_instance *s, const char *call, void *state) {
    if (!pf_python(s)) return PF_ERROR;
    saved_state *x = as_saved(s, call, state);
    if (!x) return PF_ERROR;
    int g = py.GILState_Ensure();
    int st = simple_call(s, call, PF_SET_STATE, x->state, NULL, NULL);
    py.GILState_Release(g);
    if (st <= PF_WARNING) {
        if (x->has_machine) {
            s->state = (pf_state)x->machine;
            s->last_successful_time = x->last_successful_time;
        } else if (s->state == PF_INSTANTIATED || s->state == PF_INITIALIZATION || s->state == PF_STEP_FAILED) {
            s->state = PF_STEP;   /* serialized states are taken after initialization */
        }
    }
    return st;
}

int pf_free_state(pf_instance *s, const char *call, void **state) {
    if (!state || !*state) return PF_OK;
    saved_state *x = (saved_state *)*state;
    if (x->magic != s->api->state_magic) {
        pf_say(s, PF_ERROR, "%s: not an FMU state of this FMU%s", call, s->api->not_freed_note);
        return PF_ERROR;
    }
    if (x->state && py_alive()) {
        int g = py.GILState_Ensure();
        py.DecRef(x->state);
        py.GILState_Release(g);
    }
    x->magic = 0;
    x->state = NULL;
    free(x);
    *state = NULL;
    return PF_OK;
}

/* The bytes of a saved state (the slave class's _fmu_state_to_bytes) handed to use(); the call's status. */
static int with_bytes(pf_instance *s, const char *call, void *state,
                      void (*use)(pf_instance *, const char *, const char *, size_t, void *), void *ctx) {
    if (!pf_python(s)) return PF_ERROR;
    saved_state *x = as_saved(s, call, state);
    if (!x) return PF_ERROR;
    int g = py.GILState_Ensure();
    PyObj *b = pf_slave_call_class(&s->slave, PF_STATE_TO_BYTES, x->state);
    if (!b) pf_report_exception(s, call);
    char *data = NULL;
    py_ssize n = 0;
    if (b) {
        if (py.Bytes_AsStringAndSize(b, &data, &n) == 0) use(s, call, data, (size_t)n, ctx);
        else pf_report_exception(s, call);
        py.DecRef(b);
    }
    pf_drain(s);
    py.GILState_Release(g);
    return pf_finish(s, PF_OK);
}

static void tell_size(pf_instance *s, const char *call, const char *data, size_t n, void *size) {
    (void)s, (void)call, (void)data;
    *(size_t *)size = n;
}

int pf_state_size(pf_instance *s, const char *call, void *state, size_t *size) {
    if (!size) { pf_say(s, PF_ERROR, "%s: size is NULL", call); return PF_ERROR; }
    return with_bytes(s, call, state, tell_size, size);
}

typedef struct { char *bytes; size_t size; } buffer;

static void copy_bytes(pf_instance *s, const char *call, const char *data, size_t n, void *ctx) {
    buffer *b = (buffer *)ctx;
    if (n != b->size)
        pf_say(s, PF_ERROR, "%s: the buffer has %lu bytes, the state %lu (ask %s first)", call,
               (unsigned long)b->size, (unsigned long)n, s->api->state_size_call);
    else
        memcpy(b->bytes, data, n);
}

int pf_serialize_state(pf_instance *s, const char *call, void *state, char *bytes, size_t size) {
    if (!bytes && size) { pf_say(s, PF_ERROR, "%s: serializedState is NULL", call); return PF_ERROR; }
    buffer b = {bytes, size};
    return with_bytes(s, call, state, copy_bytes, &b);
}

int pf_deserialize_state(pf_instance *s, const char *call, const char *bytes, size_t size, void **state) {
    if (!state || (!bytes && size)) {
        pf_say(s, PF_ERROR, "%s: NULL argument", call);
        return PF_ERROR;
    }
    if (!pf_python(s)) return PF_ERROR;
    int g = py.GILState_Ensure();
    PyObj *b = py.Bytes_FromStringAndSize(bytes ? bytes : "", (py_ssize)size);
    PyObj *r = b ? pf_slave_call_class(&s->slave, PF_STATE_FROM_BYTES, b) : NULL;
    if (!r) pf_report_exception(s, call);
    if (b) py.DecRef(b);
    pf_drain(s);
    int st = keep_state(s, call, state, r, 0);
    py.GILState_Release(g);
    return st;
}
