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
 * The shim adds one indirect call per FMI function; it computes nothing.
 */
#define _GNU_SOURCE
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

typedef struct {
    fmi2Component c;                    /* pythonfmu's instance */
    fmi2CallbackFunctions to_inner;     /* our logger, handed to pythonfmu */
    fmi2CallbackFunctions outer;        /* the importer's callbacks */
    fmi2Status worst;                   /* worst status logged during the current call */
    fmi2Boolean logging_on;             /* the importer's debug-logging flag */
    int dead;                           /* a genuine fmi2Fatal happened */
    char *name;
} Shim;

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
    s->logging_on = loggingOn;
    s->to_inner = s->outer;
    s->to_inner.logger = shim_logger;
    s->to_inner.componentEnvironment = s;
    s->worst = fmi2OK;
    /* pythonfmu is always asked to log, so that error messages (our status channel) reach the shim */
    s->c = inner.Instantiate(instanceName, fmuType, fmuGUID, fmuResourceLocation, &s->to_inner, visible, fmi2True);
    if (!s->c || s->worst >= fmi2Error) {
        if (s->c) inner.FreeInstance(s->c);
        free(s->name);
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
    if (!s->dead) inner.FreeInstance(s->c);
    free(s->name);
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
fmi2Status fmi2Reset(fmi2Component c) FWD("fmi2Reset", inner.Reset(s->c))
fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) FWD("fmi2GetReal", inner.GetReal(s->c, vr, nvr, value))
fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[]) FWD("fmi2GetInteger", inner.GetInteger(s->c, vr, nvr, value))
fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[]) FWD("fmi2GetBoolean", inner.GetBoolean(s->c, vr, nvr, value))
fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2String value[]) FWD("fmi2GetString", inner.GetString(s->c, vr, nvr, value))
fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) FWD("fmi2SetReal", inner.SetReal(s->c, vr, nvr, value))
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
fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize, fmi2Boolean noSetFMUStatePriorToCurrentPoint)
FWD("fmi2DoStep", inner.DoStep(s->c, currentCommunicationPoint, communicationStepSize, noSetFMUStatePriorToCurrentPoint))
fmi2Status fmi2CancelStep(fmi2Component c) FWD("fmi2CancelStep", inner.CancelStep(s->c))
fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind k, fmi2Status *value) FWD("fmi2GetStatus", inner.GetStatus(s->c, k, value))
fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind k, fmi2Real *value) FWD("fmi2GetRealStatus", inner.GetRealStatus(s->c, k, value))
fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind k, fmi2Integer *value) FWD("fmi2GetIntegerStatus", inner.GetIntegerStatus(s->c, k, value))
fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind k, fmi2Boolean *value) FWD("fmi2GetBooleanStatus", inner.GetBooleanStatus(s->c, k, value))
fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind k, fmi2String *value) FWD("fmi2GetStringStatus", inner.GetStringStatus(s->c, k, value))
