/*
 * A minimal FMI 3.0 Co-Simulation host in C (tests/test_fmi3_native.py): loads one FMU binary, runs
 * its model from t = 0 with fixed steps (inputs at their start values) and prints, after each step, the
 * bits of the requested Float64 variables as 16 hex digits each, so two platforms' runs compare exactly.
 *
 *     fmi3_host BINARY INSTANTIATION_TOKEN STEPS STEP_SIZE VR [VR ...]
 *
 * Exit code 0 on success; 1 with the FMU's messages on stderr when a call fails.
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi3FunctionTypes.h"

#ifdef _WIN32
#include <windows.h>
typedef HMODULE library;
static library load(const char *path) { return LoadLibraryA(path); }
static void *symbol(library lib, const char *name) { return (void *)GetProcAddress(lib, name); }
static void unload(library lib) { FreeLibrary(lib); }
#else
#include <dlfcn.h>
typedef void *library;
static library load(const char *path) { return dlopen(path, RTLD_NOW | RTLD_LOCAL); }
static void *symbol(library lib, const char *name) { return dlsym(lib, name); }
static void unload(library lib) { dlclose(lib); }
#endif

static void log_message(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category, fmi3String message) {
    (void)env;
    fprintf(stderr, "[%d] %s: %s\n", (int)status, category ? category : "", message ? message : "");
}

#define BIND(T, name)                                                                               \
    T *name = (T *)symbol(lib, #name);                                                              \
    if (!name) {                                                                                    \
        fprintf(stderr, "missing symbol %s\n", #name);                                              \
        return 1;                                                                                   \
    }

int main(int argc, char **argv) {
    library lib;
    fmi3Instance inst;
    long steps, k;
    double h, t = 0.0;
    size_t n, i;
    fmi3ValueReference *vr;
    double *values;
    fmi3Boolean event, terminate, early;
    double last;
    if (argc < 6) {
        fprintf(stderr, "usage: %s BINARY TOKEN STEPS STEP_SIZE VR [VR ...]\n", argv[0]);
        return 2;
    }
    lib = load(argv[1]);
    if (!lib) {
        fprintf(stderr, "cannot load %s\n", argv[1]);
        return 1;
    }
    {
        BIND(fmi3InstantiateCoSimulationTYPE, fmi3InstantiateCoSimulation)
        BIND(fmi3EnterInitializationModeTYPE, fmi3EnterInitializationMode)
        BIND(fmi3ExitInitializationModeTYPE, fmi3ExitInitializationMode)
        BIND(fmi3DoStepTYPE, fmi3DoStep)
        BIND(fmi3GetFloat64TYPE, fmi3GetFloat64)
        BIND(fmi3TerminateTYPE, fmi3Terminate)
        BIND(fmi3FreeInstanceTYPE, fmi3FreeInstance)
        steps = strtol(argv[3], NULL, 10);
        h = strtod(argv[4], NULL);
        n = (size_t)(argc - 5);
        vr = (fmi3ValueReference *)malloc(n * sizeof *vr);
        values = (double *)malloc(n * sizeof *values);
        for (i = 0; i < n; i++) vr[i] = (fmi3ValueReference)strtoul(argv[5 + i], NULL, 10);
        inst = fmi3InstantiateCoSimulation("host", argv[2], NULL, fmi3False, fmi3False, fmi3False, fmi3False,
                                           NULL, 0, NULL, log_message, NULL);
        if (!inst) return 1;
        if (fmi3EnterInitializationMode(inst, fmi3False, 0.0, 0.0, fmi3False, 0.0) > fmi3Warning) return 1;
        if (fmi3ExitInitializationMode(inst) > fmi3Warning) return 1;
        for (k = 0; k < steps; k++) {
            if (fmi3DoStep(inst, t, h, fmi3True, &event, &terminate, &early, &last) > fmi3Warning) return 1;
            t = last;
            if (fmi3GetFloat64(inst, vr, n, values, n) > fmi3Warning) return 1;
            for (i = 0; i < n; i++) {
                uint64_t bits;
                memcpy(&bits, &values[i], sizeof bits);
                printf(i ? " %016llx" : "%016llx", (unsigned long long)bits);
            }
            printf("\n");
        }
        fmi3Terminate(inst);
        fmi3FreeInstance(inst);
        free(vr);
        free(values);
    }
    unload(lib);
    return 0;
}
