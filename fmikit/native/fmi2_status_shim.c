/*
 * FMI 2.0 status shim around pythonfmu's export library.
 *
 * Why: pythonfmu 0.7.0 turns any Python exception into fmi2Fatal and releases
 * the instance's Python objects, so a later fmi2Terminate/fmi2FreeInstance can
 * crash the host. Our models therefore never raise: they report a failed call
 * by logging a message with status fmi2Error (or fmi2Warning) and returning
 * normally. This shim forwards every FMI call to pythonfmu's library (shipped
 * beside it as pythonfmu-export.so) and returns the worst status the model
 * logged during the call. After a genuine fmi2Fatal it refuses further calls
 * and does not hand the dead instance back to pythonfmu.
 *
 * Fast path (Linux). pythonfmu's bridge costs ~2 us per FMI call (it builds its
 * arguments with Py_BuildValue, looks the method up by name, and rebuilds four
 * attribute names to drain the log queue on every call). The model object hands
 * itself to the shim while it is constructed (armcore_shim_register, called via
 * ctypes from armcore/fmi.py); fmi2GetReal, fmi2SetReal and fmi2DoStep then call
 * its get_real / set_real / do_step directly through the Python C API (resolved at
 * run time with dlsym: the shim needs no Python headers and links no libpython)
 * and drain its log queue only when it is not empty. Reading up-to-date values and setting finite
 * inputs are done in C on the model's value list (direct_get / direct_set), without running Python
 * code; every other case runs the model's methods. Every other call, and every
 * call of an instance that did not register, goes through pythonfmu unchanged.
 * An exception escaping the model on the fast path is logged and returned as
 * fmi2Error: the instance stays alive (pythonfmu never saw it).
 */
#define _GNU_SOURCE
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifdef _WIN32
#include <windows.h>
#else
#include <dlfcn.h>
#endif

#include "fmi2Functions.h"

#ifdef _WIN32
#define INNER_NAME "pythonfmu-export.dll"
#else
#define INNER_NAME "pythonfmu-export.so"
#endif

typedef struct {
    void *handle;
    fmi2GetTypesPlatformTYPE *GetTypesPlatform;
    fmi2GetVersionTYPE *GetVersion;
    fmi2SetDebugLoggingTYPE *SetDebugLogging;
    fmi2InstantiateTYPE *Instantiate;
    fmi2FreeInstanceTYPE *FreeInstance;
    fmi2SetupExperimentTYPE *SetupExperiment;
    fmi2EnterInitializationModeTYPE *EnterInitializationMode;
    fmi2ExitInitializationModeTYPE *ExitInitializationMode;
    fmi2TerminateTYPE *Terminate;
    fmi2ResetTYPE *Reset;
    fmi2GetRealTYPE *GetReal;
    fmi2GetIntegerTYPE *GetInteger;
    fmi2GetBooleanTYPE *GetBoolean;
    fmi2GetStringTYPE *GetString;
    fmi2SetRealTYPE *SetReal;
    fmi2SetIntegerTYPE *SetInteger;
    fmi2SetBooleanTYPE *SetBoolean;
    fmi2SetStringTYPE *SetString;
    fmi2GetFMUstateTYPE *GetFMUstate;
    fmi2SetFMUstateTYPE *SetFMUstate;
    fmi2FreeFMUstateTYPE *FreeFMUstate;
    fmi2SerializedFMUstateSizeTYPE *SerializedFMUstateSize;
    fmi2SerializeFMUstateTYPE *SerializeFMUstate;
    fmi2DeSerializeFMUstateTYPE *DeSerializeFMUstate;
    fmi2GetDirectionalDerivativeTYPE *GetDirectionalDerivative;
    fmi2SetRealInputDerivativesTYPE *SetRealInputDerivatives;
    fmi2GetRealOutputDerivativesTYPE *GetRealOutputDerivatives;
    fmi2DoStepTYPE *DoStep;
    fmi2CancelStepTYPE *CancelStep;
    fmi2GetStatusTYPE *GetStatus;
    fmi2GetRealStatusTYPE *GetRealStatus;
    fmi2GetIntegerStatusTYPE *GetIntegerStatus;
    fmi2GetBooleanStatusTYPE *GetBooleanStatus;
    fmi2GetStringStatusTYPE *GetStringStatus;
} Inner;

static Inner inner;
static char load_error[8192];

/* ---- the subset of the Python C API used by the fast path (stable ABI functions) ---- */
typedef struct _object PyObj;
typedef long long py_ssize;
static struct {
    int tried, ok;
    int (*GILState_Ensure)(void);
    void (*GILState_Release)(int);
    PyObj *(*List_New)(py_ssize);
    int (*List_SetItem)(PyObj *, py_ssize, PyObj *);
    PyObj *(*List_GetItem)(PyObj *, py_ssize);
    py_ssize (*List_Size)(PyObj *);
    int (*List_SetSlice)(PyObj *, py_ssize, py_ssize, PyObj *);
    PyObj *(*Long_FromSize_t)(size_t);
    long (*Long_AsLong)(PyObj *);
    PyObj *(*Float_FromDouble)(double);
    double (*Float_AsDouble)(PyObj *);
    PyObj *(*Unicode_InternFromString)(const char *);
    const char *(*Unicode_AsUTF8)(PyObj *);
    PyObj *(*Object_CallMethodObjArgs)(PyObj *, PyObj *, ...);
    PyObj *(*Object_GetAttrString)(PyObj *, const char *);
    PyObj *(*Object_Str)(PyObj *);
    int (*Object_IsTrue)(PyObj *);
    void (*IncRef)(PyObj *);
    void (*DecRef)(PyObj *);
    int (*Object_SetAttr)(PyObj *, PyObj *, PyObj *);
    PyObj *(*Object_GetAttr)(PyObj *, PyObj *);
    PyObj *True_, *False_, *None_;
    PyObj *(*Err_Occurred)(void);
    void (*Err_Fetch)(PyObj **, PyObj **, PyObj **);
    void (*Err_Clear)(void);
} py;

typedef struct {
    fmi2Component c;                    /* pythonfmu's instance */
    fmi2CallbackFunctions to_inner;     /* our logger, handed to pythonfmu */
    fmi2CallbackFunctions outer;        /* the importer's callbacks */
    fmi2Status worst;                   /* worst status logged during the current call */
    fmi2Boolean logging_on;             /* the importer's debug-logging flag */
    int dead;                           /* a genuine fmi2Fatal happened */
    char *name;
    PyObj *model;                       /* fast path: the registered model object (owned ref) */
    PyObj *log_queue;                   /* its log_queue list (owned ref) */
    PyObj *m_get, *m_set, *m_step;      /* interned method names */
    PyObj *a_values, *a_is_input, *a_dirty, *a_failure;   /* interned attribute names */
    int feedthrough;                    /* the model's FEEDTHROUGH: setting an input makes outputs stale */
    double last_successful_time;        /* fmi2LastSuccessfulTime of fast-path steps */
    fmi2Type type;                      /* fmi2Instantiate arguments, kept for fmi2Reset */
    char *guid, *resources;
    fmi2Boolean visible;
} Shim;

#ifdef _MSC_VER
static __declspec(thread) Shim *constructing = NULL;
#else
static __thread Shim *constructing = NULL;   /* the instance whose model is being constructed */
#endif

#ifdef _WIN32
static void *sym(const char *name) { return (void *)GetProcAddress((HMODULE)inner.handle, name); }
#else
static void *sym(const char *name) { return dlsym(inner.handle, name); }
#endif

static int load_inner(void) {
    if (inner.handle) return 1;
    char path[4096];
#ifdef _WIN32
    HMODULE self = NULL;
    if (!GetModuleHandleExA(GET_MODULE_HANDLE_EX_FLAG_FROM_ADDRESS | GET_MODULE_HANDLE_EX_FLAG_UNCHANGED_REFCOUNT,
                            (LPCSTR)&load_inner, &self) || !GetModuleFileNameA(self, path, sizeof path)) {
        snprintf(load_error, sizeof load_error, "cannot locate the FMU binary");
        return 0;
    }
    char *slash = strrchr(path, '\\');
#else
    Dl_info info;
    if (!dladdr((void *)&load_inner, &info) || !info.dli_fname) {
        snprintf(load_error, sizeof load_error, "cannot locate the FMU binary (dladdr failed)");
        return 0;
    }
    snprintf(path, sizeof path, "%s", info.dli_fname);
    char *slash = strrchr(path, '/');
#endif
    size_t dir_len = slash ? (size_t)(slash - path + 1) : 0;
    if (dir_len + strlen(INNER_NAME) + 1 > sizeof path) {
        snprintf(load_error, sizeof load_error, "FMU path too long");
        return 0;
    }
    strcpy(path + dir_len, INNER_NAME);
#ifdef _WIN32
    inner.handle = (void *)LoadLibraryA(path);
    if (!inner.handle) {
        snprintf(load_error, sizeof load_error, "cannot load %s (error %lu)", path, (unsigned long)GetLastError());
        return 0;
    }
#else
    inner.handle = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!inner.handle) {
        snprintf(load_error, sizeof load_error,
                 "cannot load %s: %s (a host that is not a Python process must load libpython "
                 "globally first, e.g. LD_PRELOAD=libpython3.X.so; see the README)", path, dlerror());
        return 0;
    }
#endif
#define LOAD(f) inner.f = (fmi2##f##TYPE *)sym("fmi2" #f); if (!inner.f) { \
        snprintf(load_error, sizeof load_error, "%s lacks fmi2" #f, path); return 0; }
    LOAD(GetTypesPlatform) LOAD(GetVersion) LOAD(SetDebugLogging) LOAD(Instantiate) LOAD(FreeInstance)
    LOAD(SetupExperiment) LOAD(EnterInitializationMode) LOAD(ExitInitializationMode) LOAD(Terminate)
    LOAD(Reset) LOAD(GetReal) LOAD(GetInteger) LOAD(GetBoolean) LOAD(GetString) LOAD(SetReal)
    LOAD(SetInteger) LOAD(SetBoolean) LOAD(SetString) LOAD(GetFMUstate) LOAD(SetFMUstate)
    LOAD(FreeFMUstate) LOAD(SerializedFMUstateSize) LOAD(SerializeFMUstate) LOAD(DeSerializeFMUstate)
    LOAD(GetDirectionalDerivative) LOAD(SetRealInputDerivatives) LOAD(GetRealOutputDerivatives)
    LOAD(DoStep) LOAD(CancelStep) LOAD(GetStatus) LOAD(GetRealStatus) LOAD(GetIntegerStatus)
    LOAD(GetBooleanStatus) LOAD(GetStringStatus)
#undef LOAD
    return 1;
}

/* pythonfmu passes the model's text as the format string with no arguments:
 * forward it as a literal so that a '%' in a message cannot break the host. */
static void shim_logger(fmi2ComponentEnvironment env, fmi2String instanceName, fmi2Status status,
                        fmi2String category, fmi2String message, ...) {
    Shim *s = (Shim *)env;
    if (!s) return;
    if (status > s->worst) s->worst = status;
    if (!s->outer.logger) return;
    if (status == fmi2OK && !s->logging_on) return;
    s->outer.logger(s->outer.componentEnvironment, instanceName, status,
                    category ? category : "logAll", "%s", message ? message : "");
}

static fmi2Status finish(Shim *s, fmi2Status st) {
    if (st == fmi2Fatal) { s->dead = 1; return fmi2Fatal; }
    if (s->worst == fmi2Fatal) s->worst = fmi2Error;   /* the model is alive: an error, not fatal */
    return st > s->worst ? st : s->worst;
}

static fmi2Status refuse(Shim *s, const char *fn) {
    if (s->outer.logger)
        s->outer.logger(s->outer.componentEnvironment, s->name, fmi2Error, "logStatusError",
                        "%s refused: the instance failed fatally before", fn);
    return fmi2Error;
}

#define ENTER(fn) Shim *s = (Shim *)c; \
    if (!s) { return fmi2Error; } \
    if (s->dead) { return refuse(s, fn); } \
    s->worst = fmi2OK;


/* ---- fast path ---------------------------------------------------------------------------- */
#ifndef _WIN32
static int load_python_api(void) {
    if (py.tried) return py.ok;
    py.tried = 1;
#define PYSYM(field, name) py.field = (__typeof__(py.field))dlsym(RTLD_DEFAULT, name); if (!py.field) return 0;
    PYSYM(GILState_Ensure, "PyGILState_Ensure") PYSYM(GILState_Release, "PyGILState_Release")
    PYSYM(List_New, "PyList_New") PYSYM(List_SetItem, "PyList_SetItem") PYSYM(List_GetItem, "PyList_GetItem")
    PYSYM(List_Size, "PyList_Size") PYSYM(List_SetSlice, "PyList_SetSlice")
    PYSYM(Long_FromSize_t, "PyLong_FromSize_t") PYSYM(Long_AsLong, "PyLong_AsLong")
    PYSYM(Float_FromDouble, "PyFloat_FromDouble") PYSYM(Float_AsDouble, "PyFloat_AsDouble")
    PYSYM(Unicode_InternFromString, "PyUnicode_InternFromString") PYSYM(Unicode_AsUTF8, "PyUnicode_AsUTF8")
    PYSYM(Object_CallMethodObjArgs, "PyObject_CallMethodObjArgs")
    PYSYM(Object_GetAttrString, "PyObject_GetAttrString") PYSYM(Object_Str, "PyObject_Str")
    PYSYM(Object_IsTrue, "PyObject_IsTrue") PYSYM(IncRef, "Py_IncRef") PYSYM(DecRef, "Py_DecRef")
    PYSYM(Err_Occurred, "PyErr_Occurred") PYSYM(Err_Fetch, "PyErr_Fetch") PYSYM(Err_Clear, "PyErr_Clear")
    PYSYM(Object_SetAttr, "PyObject_SetAttr") PYSYM(Object_GetAttr, "PyObject_GetAttr")
    PYSYM(True_, "_Py_TrueStruct") PYSYM(False_, "_Py_FalseStruct") PYSYM(None_, "_Py_NoneStruct")
#undef PYSYM
    py.ok = 1;
    return 1;
}
#else
static int load_python_api(void) { return 0; }   /* no fast path on Windows: pythonfmu's bridge */
#endif

static void drop_model(Shim *s) {
    if (!s->model) return;
    int g = py.GILState_Ensure();
    py.DecRef(s->model); py.DecRef(s->log_queue);
    py.DecRef(s->m_get); py.DecRef(s->m_set); py.DecRef(s->m_step);
    py.DecRef(s->a_values); py.DecRef(s->a_is_input); py.DecRef(s->a_dirty); py.DecRef(s->a_failure);
    s->model = s->log_queue = s->m_get = s->m_set = s->m_step = NULL;
    s->a_values = s->a_is_input = s->a_dirty = s->a_failure = NULL;
    py.GILState_Release(g);
}

/* Called by the model (with the GIL held, through ctypes.PyDLL) while pythonfmu constructs it.
 * Returns 1 when the fast path is on for this instance. */
#ifdef _WIN32
__declspec(dllexport)
#endif
int armcore_shim_register(PyObj *model) {
    Shim *s = constructing;
    if (!s || !model || !load_python_api()) return 0;
    PyObj *queue = py.Object_GetAttrString(model, "log_queue");
    if (!queue) { py.Err_Clear(); return 0; }
    if (s->model) {   /* a re-registration (not expected): release the old object (GIL is held) */
        py.DecRef(s->model); py.DecRef(s->log_queue);
        py.DecRef(s->m_get); py.DecRef(s->m_set); py.DecRef(s->m_step);
        py.DecRef(s->a_values); py.DecRef(s->a_is_input); py.DecRef(s->a_dirty); py.DecRef(s->a_failure);
    }
    py.IncRef(model);
    s->model = model;
    s->log_queue = queue;
    s->m_get = py.Unicode_InternFromString("get_real");
    s->m_set = py.Unicode_InternFromString("set_real");
    s->m_step = py.Unicode_InternFromString("do_step");
    s->a_values = py.Unicode_InternFromString("_values");
    s->a_is_input = py.Unicode_InternFromString("_is_input");
    s->a_dirty = py.Unicode_InternFromString("_dirty");
    s->a_failure = py.Unicode_InternFromString("_failure");
    PyObj *ft = py.Object_GetAttrString(model, "FEEDTHROUGH");
    s->feedthrough = ft ? py.Object_IsTrue(ft) != 0 : 1;
    if (ft) py.DecRef(ft); else py.Err_Clear();
    return 1;
}

static void forward(Shim *s, fmi2Status status, const char *category, const char *message) {
    if (status > s->worst) s->worst = status;
    if (!s->outer.logger) return;
    if (status == fmi2OK && !s->logging_on) return;
    s->outer.logger(s->outer.componentEnvironment, s->name, status, category ? category : "logAll",
                    "%s", message ? message : "");
}

/* Drain the model's log queue (GIL held): the messages reach the importer, their statuses the call. */
static void drain_log(Shim *s) {
    py_ssize n = py.List_Size(s->log_queue);
    for (py_ssize i = 0; i < n; i++) {
        PyObj *m = py.List_GetItem(s->log_queue, i);   /* borrowed */
        PyObj *st = py.Object_GetAttrString(m, "status");
        PyObj *cat = py.Object_GetAttrString(m, "category");
        PyObj *msg = py.Object_GetAttrString(m, "msg");
        long status = st ? py.Long_AsLong(st) : fmi2Error;
        const char *c = cat ? py.Unicode_AsUTF8(cat) : NULL;
        const char *t = msg ? py.Unicode_AsUTF8(msg) : NULL;
        if (py.Err_Occurred()) py.Err_Clear();
        forward(s, (fmi2Status)(status < 0 || status > fmi2Fatal ? fmi2Error : status), c, t ? t : "(unreadable message)");
        if (st) py.DecRef(st);
        if (cat) py.DecRef(cat);
        if (msg) py.DecRef(msg);
    }
    if (n > 0) py.List_SetSlice(s->log_queue, 0, n, NULL);
}

/* An exception escaped the model on the fast path (GIL held): report it as fmi2Error. */
static void report_exception(Shim *s, const char *fn) {
    PyObj *type = NULL, *value = NULL, *tb = NULL;
    py.Err_Fetch(&type, &value, &tb);
    const char *text = "unknown error";
    PyObj *str = value ? py.Object_Str(value) : NULL;
    if (str) text = py.Unicode_AsUTF8(str);
    if (!text) { py.Err_Clear(); text = "unknown error"; }
    char buf[2048];
    snprintf(buf, sizeof buf, "%s: internal error in the model: %s", fn, text);
    forward(s, fmi2Error, "logStatusError", buf);
    if (str) py.DecRef(str);
    if (type) py.DecRef(type);
    if (value) py.DecRef(value);
    if (tb) py.DecRef(tb);
}

static PyObj *vr_list(const fmi2ValueReference vr[], size_t nvr) {
    PyObj *l = py.List_New((py_ssize)nvr);
    if (!l) return NULL;
    for (size_t i = 0; i < nvr; i++) py.List_SetItem(l, (py_ssize)i, py.Long_FromSize_t(vr[i]));
    return l;
}

/* The common cases without entering Python code, with the GIL held: reading values that are up to
 * date, and setting finite inputs. These mirror ArmFmuSlave.get_real / set_real (armcore/fmi.py) for
 * exactly those cases; anything else (stale outputs, a failed instance, a bad value reference, a
 * parameter, a non-finite value) is left to the Python methods, which check and report it. */
static int direct_get(Shim *s, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
    int done = 0;
    PyObj *vals = py.Object_GetAttr(s->model, s->a_values);
    PyObj *dirty = py.Object_GetAttr(s->model, s->a_dirty);
    PyObj *fail = py.Object_GetAttr(s->model, s->a_failure);
    if (vals && dirty == py.False_ && fail == py.None_) {
        py_ssize len = py.List_Size(vals);
        done = len >= 0;
        for (size_t i = 0; done && i < nvr; i++) done = vr[i] < (size_t)len;
        for (size_t i = 0; done && i < nvr; i++) value[i] = py.Float_AsDouble(py.List_GetItem(vals, (py_ssize)vr[i]));
    }
    if (py.Err_Occurred()) { py.Err_Clear(); done = 0; }
    if (vals) py.DecRef(vals);
    if (dirty) py.DecRef(dirty);
    if (fail) py.DecRef(fail);
    return done;
}

static int direct_set(Shim *s, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) {
    int done = 0;
    PyObj *vals = py.Object_GetAttr(s->model, s->a_values);
    PyObj *isin = py.Object_GetAttr(s->model, s->a_is_input);
    PyObj *fail = py.Object_GetAttr(s->model, s->a_failure);
    if (vals && isin && fail == py.None_) {
        py_ssize len = py.List_Size(vals);
        done = len >= 0 && py.List_Size(isin) == len;
        for (size_t i = 0; done && i < nvr; i++)
            done = vr[i] < (size_t)len && py.List_GetItem(isin, (py_ssize)vr[i]) == py.True_ && isfinite(value[i]);
        for (size_t i = 0; done && i < nvr; i++) {
            PyObj *x = py.Float_FromDouble(value[i]);
            if (!x || py.List_SetItem(vals, (py_ssize)vr[i], x) != 0) done = 0;   /* steals x */
        }
        if (done && s->feedthrough && py.Object_SetAttr(s->model, s->a_dirty, py.True_) != 0) done = 0;
    }
    if (py.Err_Occurred()) { py.Err_Clear(); done = 0; }
    if (vals) py.DecRef(vals);
    if (isin) py.DecRef(isin);
    if (fail) py.DecRef(fail);
    return done;
}

static fmi2Status fast_get_real(Shim *s, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
    int g = py.GILState_Ensure();
    if (direct_get(s, vr, nvr, value)) { py.GILState_Release(g); return fmi2OK; }
    PyObj *vrs = vr_list(vr, nvr);
    PyObj *r = vrs ? py.Object_CallMethodObjArgs(s->model, s->m_get, vrs, NULL) : NULL;
    if (vrs) py.DecRef(vrs);
    if (!r || py.List_Size(r) != (py_ssize)nvr) {
        if (py.Err_Occurred()) report_exception(s, "fmi2GetReal");
        else forward(s, fmi2Error, "logStatusError", "fmi2GetReal: the model returned a wrong number of values");
    } else {
        for (size_t i = 0; i < nvr; i++) value[i] = py.Float_AsDouble(py.List_GetItem(r, (py_ssize)i));
        if (py.Err_Occurred()) report_exception(s, "fmi2GetReal");
    }
    if (r) py.DecRef(r);
    drain_log(s);
    py.GILState_Release(g);
    return s->worst;
}

static fmi2Status fast_set_real(Shim *s, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) {
    int g = py.GILState_Ensure();
    if (direct_set(s, vr, nvr, value)) { py.GILState_Release(g); return fmi2OK; }
    PyObj *vrs = vr_list(vr, nvr);
    PyObj *vals = py.List_New((py_ssize)nvr);
    if (vals) for (size_t i = 0; i < nvr; i++) py.List_SetItem(vals, (py_ssize)i, py.Float_FromDouble(value[i]));
    PyObj *r = (vrs && vals) ? py.Object_CallMethodObjArgs(s->model, s->m_set, vrs, vals, NULL) : NULL;
    if (!r) report_exception(s, "fmi2SetReal");
    else py.DecRef(r);
    if (vrs) py.DecRef(vrs);
    if (vals) py.DecRef(vals);
    drain_log(s);
    py.GILState_Release(g);
    return s->worst;
}

static fmi2Status fast_do_step(Shim *s, fmi2Real t, fmi2Real h) {
    int g = py.GILState_Ensure();
    PyObj *pt = py.Float_FromDouble(t), *ph = py.Float_FromDouble(h);
    PyObj *r = py.Object_CallMethodObjArgs(s->model, s->m_step, pt, ph, NULL);
    fmi2Status st = fmi2OK;
    if (!r) {
        report_exception(s, "fmi2DoStep");
    } else {
        int ok = py.Object_IsTrue(r);
        py.DecRef(r);
        if (ok == 0) st = fmi2Discard;   /* as pythonfmu: a falsy do_step is fmi2Discard */
        else if (ok < 0) report_exception(s, "fmi2DoStep");
    }
    py.DecRef(pt); py.DecRef(ph);
    drain_log(s);
    py.GILState_Release(g);
    if (st == fmi2OK && s->worst < fmi2Discard) s->last_successful_time = t + h;
    return st > s->worst ? st : s->worst;
}

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn) {
    if (!load_inner()) {
        if (functions && functions->logger)
            functions->logger(functions->componentEnvironment, instanceName, fmi2Fatal, "logStatusFatal",
                              "%s", load_error);
        return NULL;
    }
    Shim *s = (Shim *)calloc(1, sizeof(Shim));
    if (!s) return NULL;
    if (functions) s->outer = *functions;
    s->name = strdup(instanceName ? instanceName : "");
    s->guid = strdup(fmuGUID ? fmuGUID : "");
    s->resources = strdup(fmuResourceLocation ? fmuResourceLocation : "");
    s->type = fmuType;
    s->visible = visible;
    s->logging_on = loggingOn;
    s->to_inner = s->outer;
    s->to_inner.logger = shim_logger;
    s->to_inner.componentEnvironment = s;
    s->worst = fmi2OK;
    /* pythonfmu is always asked to log, so that error messages (our status channel) reach the shim */
    constructing = s;
    s->c = inner.Instantiate(instanceName, fmuType, fmuGUID, fmuResourceLocation, &s->to_inner, visible, fmi2True);
    constructing = NULL;
    if (!s->c || s->worst >= fmi2Error) {
        drop_model(s);
        if (s->c) inner.FreeInstance(s->c);
        free(s->name); free(s->guid); free(s->resources);
        free(s);
        return NULL;
    }
    return (fmi2Component)s;
}

void fmi2FreeInstance(fmi2Component c) {
    Shim *s = (Shim *)c;
    if (!s) return;
    /* after a genuine fatal, pythonfmu has already released the Python objects:
     * freeing them again could crash the host, so the small C++ shell is leaked */
    drop_model(s);
    if (!s->dead && s->c) inner.FreeInstance(s->c);
    free(s->name); free(s->guid); free(s->resources);
    free(s);
}

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories, const fmi2String categories[]) {
    ENTER("fmi2SetDebugLogging")
    s->logging_on = loggingOn;
    (void)nCategories; (void)categories;   /* pythonfmu keeps logging everything: the shim filters */
    return fmi2OK;
}

#define FWD(name, call) { ENTER(name) return finish(s, call); }

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance, fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime)
FWD("fmi2SetupExperiment", inner.SetupExperiment(s->c, toleranceDefined, tolerance, startTime, stopTimeDefined, stopTime))
fmi2Status fmi2EnterInitializationMode(fmi2Component c) FWD("fmi2EnterInitializationMode", inner.EnterInitializationMode(s->c))
fmi2Status fmi2ExitInitializationMode(fmi2Component c) FWD("fmi2ExitInitializationMode", inner.ExitInitializationMode(s->c))
fmi2Status fmi2Terminate(fmi2Component c) FWD("fmi2Terminate", inner.Terminate(s->c))
/* fmi2Reset: a fresh pythonfmu instance with the original arguments. pythonfmu's own reset re-creates
 * only the Python object and was seen to crash a later fmi2ExitInitializationMode. A reset is
 * allowed after an error, so it also revives an instance that failed (not one that died fatally). */
fmi2Status fmi2Reset(fmi2Component c) {
    ENTER("fmi2Reset")
    drop_model(s);
    inner.FreeInstance(s->c);
    constructing = s;
    s->c = inner.Instantiate(s->name, s->type, s->guid, s->resources, &s->to_inner, s->visible, fmi2True);
    constructing = NULL;
    s->last_successful_time = 0.0;
    if (!s->c) {
        s->dead = 1;   /* nothing left to forward to */
        forward(s, fmi2Fatal, "logStatusFatal", "fmi2Reset: the instance could not be re-created");
        return fmi2Fatal;
    }
    return s->worst >= fmi2Error ? fmi2Error : s->worst;
}
fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
    ENTER("fmi2GetReal")
    if (s->model) return fast_get_real(s, vr, nvr, value);
    return finish(s, inner.GetReal(s->c, vr, nvr, value));
}
fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[]) FWD("fmi2GetInteger", inner.GetInteger(s->c, vr, nvr, value))
fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[]) FWD("fmi2GetBoolean", inner.GetBoolean(s->c, vr, nvr, value))
fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2String value[]) FWD("fmi2GetString", inner.GetString(s->c, vr, nvr, value))
fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) {
    ENTER("fmi2SetReal")
    if (s->model) return fast_set_real(s, vr, nvr, value);
    return finish(s, inner.SetReal(s->c, vr, nvr, value));
}
fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[]) FWD("fmi2SetInteger", inner.SetInteger(s->c, vr, nvr, value))
fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[]) FWD("fmi2SetBoolean", inner.SetBoolean(s->c, vr, nvr, value))
fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[]) FWD("fmi2SetString", inner.SetString(s->c, vr, nvr, value))
fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) FWD("fmi2GetFMUstate", inner.GetFMUstate(s->c, FMUstate))
fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate) FWD("fmi2SetFMUstate", inner.SetFMUstate(s->c, FMUstate))
fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) FWD("fmi2FreeFMUstate", inner.FreeFMUstate(s->c, FMUstate))
fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate, size_t *size) FWD("fmi2SerializedFMUstateSize", inner.SerializedFMUstateSize(s->c, FMUstate, size))
fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate, fmi2Byte serializedState[], size_t size) FWD("fmi2SerializeFMUstate", inner.SerializeFMUstate(s->c, FMUstate, serializedState, size))
fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[], size_t size, fmi2FMUstate *FMUstate) FWD("fmi2DeSerializeFMUstate", inner.DeSerializeFMUstate(s->c, serializedState, size, FMUstate))
fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[], size_t nUnknown, const fmi2ValueReference vKnown_ref[], size_t nKnown, const fmi2Real dvKnown[], fmi2Real dvUnknown[])
FWD("fmi2GetDirectionalDerivative", inner.GetDirectionalDerivative(s->c, vUnknown_ref, nUnknown, vKnown_ref, nKnown, dvKnown, dvUnknown))
fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer order[], const fmi2Real value[])
FWD("fmi2SetRealInputDerivatives", inner.SetRealInputDerivatives(s->c, vr, nvr, order, value))
fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer order[], fmi2Real value[])
FWD("fmi2GetRealOutputDerivatives", inner.GetRealOutputDerivatives(s->c, vr, nvr, order, value))
fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize, fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    ENTER("fmi2DoStep")
    if (s->model) return fast_do_step(s, currentCommunicationPoint, communicationStepSize);
    return finish(s, inner.DoStep(s->c, currentCommunicationPoint, communicationStepSize, noSetFMUStatePriorToCurrentPoint));
}
fmi2Status fmi2CancelStep(fmi2Component c) FWD("fmi2CancelStep", inner.CancelStep(s->c))
fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind k, fmi2Status *value) FWD("fmi2GetStatus", inner.GetStatus(s->c, k, value))
fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind k, fmi2Real *value) {
    ENTER("fmi2GetRealStatus")
    if (s->model && k == fmi2LastSuccessfulTime && value) { *value = s->last_successful_time; return fmi2OK; }
    return finish(s, inner.GetRealStatus(s->c, k, value));
}
fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind k, fmi2Integer *value) FWD("fmi2GetIntegerStatus", inner.GetIntegerStatus(s->c, k, value))
fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind k, fmi2Boolean *value) FWD("fmi2GetBooleanStatus", inner.GetBooleanStatus(s->c, k, value))
fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind k, fmi2String *value) FWD("fmi2GetStringStatus", inner.GetStringStatus(s->c, k, value))
