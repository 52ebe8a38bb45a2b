/*
 * Runs one Model Exchange FMU binary (Linux: dlopen; Windows: LoadLibrary) through a fixed-step explicit
 * Euler integration with the ME event protocol, and prints every state, derivative, event indicator and
 * event bit, for comparing a win64 binary under Wine with the linux64 binary of the same FMU
 * (tests/test_model_exchange.py). Compiled as is for FMI 2.0, with -DFMI3 for FMI 3.0.
 *
 *   me_host BINARY TOKEN RESOURCES NX NZ H STEPS [VR=HEX ...]
 *
 * RESOURCES: the resource location (FMI 2.0: a file URI; FMI 3.0: a folder path). VR=HEX: a Real
 * (Float64) variable set before initialization (parameters) or, for inputs, held throughout; values as
 * 16-hex-digit IEEE bit patterns, so both C runtimes read and print the same bits. After initialization
 * and the initial event iteration, STEPS steps of H: each integrates to the next of t + H and the FMU's
 * next time event, then a sign change of an event indicator (fmpy's rule) or the time event enters Event
 * Mode and iterates until no discrete state update is needed. Output, one line each:
 *   x T X... DX... Z...     after each step (and after initialization): the time, states, derivatives,
 *                           indicators
 *   event T N CHANGED NEXT  an event at T: N updates, whether the states changed, the next event time
 *                           ("none" when there is none)
 *   status CALL S           a call that did not return OK
 *   msg S TEXT              a message the FMU logged
 */
#if !defined(_WIN32)
#define _POSIX_C_SOURCE 200809L
#endif
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifdef _WIN32
#include <windows.h>
static void *load_library(const char *path) { return (void *)LoadLibraryA(path); }
static void *symbol(void *lib, const char *name) { return (void *)GetProcAddress((HMODULE)lib, name); }
#else
#include <dlfcn.h>
static void *load_library(const char *path) { return dlopen(path, RTLD_NOW | RTLD_LOCAL); }
static void *symbol(void *lib, const char *name) { return dlsym(lib, name); }
#endif

#define MAX_VALUES 256

static void print_message(int status, const char *text) {
    const char *p;
    printf("msg %d ", status);
    for (p = text ? text : ""; *p; p++) {
        if (*p == '\n') fputs("\\n", stdout);
        else putchar(*p);
    }
    putchar('\n');
}

static double from_bits(const char *hex) {
    uint64_t u = strtoull(hex, NULL, 16);
    double x;
    memcpy(&x, &u, sizeof x);
    return x;
}

static void print_bits(double x) {
    uint64_t u;
    memcpy(&u, &x, sizeof u);
    printf(" %016llx", (unsigned long long)u);
}

static void check(const char *call, int status) {
    if (status != 0) printf("status %s %d\n", call, status);
}

#ifdef FMI3
#include "fmi3Functions.h"
typedef fmi3Instance Inst;
static void logger(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category, fmi3String message) {
    (void)env, (void)category;
    print_message((int)status, message);
}
#else
#include "fmi2Functions.h"
typedef fmi2Component Inst;
static void logger(fmi2ComponentEnvironment env, fmi2String instance, fmi2Status status, fmi2String category,
                   fmi2String message, ...) {
    char buf[8192];
    va_list ap;
    (void)env, (void)instance, (void)category;
    va_start(ap, message);
    vsnprintf(buf, sizeof buf, message ? message : "", ap);
    va_end(ap);
    print_message((int)status, buf);
}
#endif

#define LOAD(var, type, name) \
    type *var = (type *)symbol(lib, name); \
    if (!var) { fprintf(stderr, "%s not exported\n", name); return 2; }
#ifdef FMI3
#define LOAD_ALL \
    LOAD(InstantiateModelExchange, fmi3InstantiateModelExchangeTYPE, "fmi3InstantiateModelExchange") \
    LOAD(EnterInitializationMode, fmi3EnterInitializationModeTYPE, "fmi3EnterInitializationMode") \
    LOAD(ExitInitializationMode, fmi3ExitInitializationModeTYPE, "fmi3ExitInitializationMode") \
    LOAD(SetReal, fmi3SetFloat64TYPE, "fmi3SetFloat64") \
    LOAD(EnterEventMode, fmi3EnterEventModeTYPE, "fmi3EnterEventMode") \
    LOAD(NewDiscreteStates, fmi3UpdateDiscreteStatesTYPE, "fmi3UpdateDiscreteStates") \
    LOAD(EnterContinuousTimeMode, fmi3EnterContinuousTimeModeTYPE, "fmi3EnterContinuousTimeMode") \
    LOAD(SetTime, fmi3SetTimeTYPE, "fmi3SetTime") \
    LOAD(SetContinuousStates, fmi3SetContinuousStatesTYPE, "fmi3SetContinuousStates") \
    LOAD(GetContinuousStates, fmi3GetContinuousStatesTYPE, "fmi3GetContinuousStates") \
    LOAD(GetDerivatives, fmi3GetContinuousStateDerivativesTYPE, "fmi3GetContinuousStateDerivatives") \
    LOAD(GetEventIndicators, fmi3GetEventIndicatorsTYPE, "fmi3GetEventIndicators") \
    LOAD(Terminate, fmi3TerminateTYPE, "fmi3Terminate") \
    LOAD(FreeInstance, fmi3FreeInstanceTYPE, "fmi3FreeInstance")
#else
#define LOAD_ALL \
    LOAD(Instantiate, fmi2InstantiateTYPE, "fmi2Instantiate") \
    LOAD(SetupExperiment, fmi2SetupExperimentTYPE, "fmi2SetupExperiment") \
    LOAD(EnterInitializationMode, fmi2EnterInitializationModeTYPE, "fmi2EnterInitializationMode") \
    LOAD(ExitInitializationMode, fmi2ExitInitializationModeTYPE, "fmi2ExitInitializationMode") \
    LOAD(SetReal, fmi2SetRealTYPE, "fmi2SetReal") \
    LOAD(EnterEventMode, fmi2EnterEventModeTYPE, "fmi2EnterEventMode") \
    LOAD(NewDiscreteStates, fmi2NewDiscreteStatesTYPE, "fmi2NewDiscreteStates") \
    LOAD(EnterContinuousTimeMode, fmi2EnterContinuousTimeModeTYPE, "fmi2EnterContinuousTimeMode") \
    LOAD(SetTime, fmi2SetTimeTYPE, "fmi2SetTime") \
    LOAD(SetContinuousStates, fmi2SetContinuousStatesTYPE, "fmi2SetContinuousStates") \
    LOAD(GetContinuousStates, fmi2GetContinuousStatesTYPE, "fmi2GetContinuousStates") \
    LOAD(GetDerivatives, fmi2GetDerivativesTYPE, "fmi2GetDerivatives") \
    LOAD(GetEventIndicators, fmi2GetEventIndicatorsTYPE, "fmi2GetEventIndicators") \
    LOAD(Terminate, fmi2TerminateTYPE, "fmi2Terminate") \
    LOAD(FreeInstance, fmi2FreeInstanceTYPE, "fmi2FreeInstance")
#endif

static int crossed(const double *z0, const double *z1, int nz) {
    int k;
    for (k = 0; k < nz; k++)
        if ((z0[k] < 0.0 && z1[k] >= 0.0) || (z0[k] > 0.0 && z1[k] <= 0.0)) return 1;
    return 0;
}

int main(int argc, char **argv) {
    static double x[MAX_VALUES], dx[MAX_VALUES], z[MAX_VALUES], z0[MAX_VALUES], values[MAX_VALUES];
    static unsigned vrs[MAX_VALUES];
    int nx, nz, steps, nset = 0, i, k, defined = 0;
    double h, t = 0.0, next = 0.0;
    void *lib;
    Inst c;
    if (argc < 8) {
        fprintf(stderr, "usage: me_host BINARY TOKEN RESOURCES NX NZ H STEPS [VR=HEX ...]\n");
        return 2;
    }
    nx = atoi(argv[4]), nz = atoi(argv[5]), h = from_bits(argv[6]), steps = atoi(argv[7]);
    if (nx < 0 || nx > MAX_VALUES || nz < 0 || nz > MAX_VALUES || argc - 8 > MAX_VALUES) return 2;
    for (i = 8; i < argc; i++, nset++) {
        char *eq = strchr(argv[i], '=');
        if (!eq) return 2;
        vrs[nset] = (unsigned)strtoul(argv[i], NULL, 10);
        values[nset] = from_bits(eq + 1);
    }
    lib = load_library(argv[1]);
    if (!lib) {
        fprintf(stderr, "cannot load %s\n", argv[1]);
        return 2;
    }
    {
#ifndef FMI3
        fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
#endif
        LOAD_ALL
#ifdef FMI3
        c = InstantiateModelExchange("host", argv[2], argv[3], fmi3False, fmi3False, NULL, logger);
        if (!c) { fprintf(stderr, "fmi3InstantiateModelExchange returned NULL\n"); return 2; }
        check("set", SetReal(c, vrs, (size_t)nset, values, (size_t)nset));
        check("enter", EnterInitializationMode(c, fmi3False, 0.0, 0.0, fmi3False, 0.0));
#else
        c = Instantiate("host", fmi2ModelExchange, argv[2], argv[3], &cb, fmi2False, fmi2False);
        if (!c) { fprintf(stderr, "fmi2Instantiate returned NULL\n"); return 2; }
        check("set", SetReal(c, vrs, (size_t)nset, values));
        check("setup", SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0));
        check("enter", EnterInitializationMode(c));
#endif
        check("exit", ExitInitializationMode(c));
        for (k = -1; k < steps; k++) {
            int n = 0, needed = 1, changed = 0;
            if (k >= 0) {          /* a step: to the next of t + h and the time event */
                double t_next = t + h;
                int timed = defined && next <= t_next, state_event;
                if (timed) t_next = next;
                check("x", GetContinuousStates(c, x, (size_t)nx));
                check("dx", GetDerivatives(c, dx, (size_t)nx));
                for (i = 0; i < nx; i++) x[i] += (t_next - t) * dx[i];
                t = t_next;
                check("time", SetTime(c, t));
                check("setx", SetContinuousStates(c, x, (size_t)nx));
                memcpy(z0, z, sizeof z);
                check("z", GetEventIndicators(c, z, (size_t)nz));
                state_event = crossed(z0, z, nz);
                if (!state_event && !timed) needed = 0;
                else check("event", EnterEventMode(c));
            }
            while (needed && n < 1000) {    /* the event iteration */
#ifdef FMI3
                fmi3Boolean upd, term, nom, val, def;
                check("update", NewDiscreteStates(c, &upd, &term, &nom, &val, &def, &next));
                needed = upd, changed |= val, defined = def;
#else
                fmi2EventInfo info;
                check("update", NewDiscreteStates(c, &info));
                needed = info.newDiscreteStatesNeeded, changed |= info.valuesOfContinuousStatesChanged;
                defined = info.nextEventTimeDefined, next = info.nextEventTime;
#endif
                n++;
            }
            if (n > 0) {
                check("ct", EnterContinuousTimeMode(c));
                printf("event");
                print_bits(t);
                printf(" %d %d", n, changed);
                if (defined) print_bits(next);
                else printf(" none");
                putchar('\n');
            }
            check("x", GetContinuousStates(c, x, (size_t)nx));
            check("dx", GetDerivatives(c, dx, (size_t)nx));
            check("z", GetEventIndicators(c, z, (size_t)nz));
            printf("x");
            print_bits(t);
            for (i = 0; i < nx; i++) print_bits(x[i]);
            for (i = 0; i < nx; i++) print_bits(dx[i]);
            for (i = 0; i < nz; i++) print_bits(z[i]);
            putchar('\n');
        }
        check("terminate", Terminate(c));
        FreeInstance(c);
    }
    fflush(stdout);
    return 0;
}
