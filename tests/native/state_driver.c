/* Drives a native FMU's failure, reset and FMU-state paths from C (tests/test_native_fmus.py runs it under
   valgrind): bad GUID, a bad parameter, calls after the failure, fmi2Reset, steps, get/serialize/
   deserialize into a fresh instance, truncated and foreign bytes, a live state of another model.
   Usage: state_driver <plant .so> <plant guid> <controller .so> <controller guid> */
#include <dlfcn.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "fmi2Functions.h"
static void logger(fmi2ComponentEnvironment e, fmi2String i, fmi2Status s, fmi2String c, fmi2String m, ...) {
    va_list ap; char b[4096]; va_start(ap, m); vsnprintf(b, sizeof b, m, ap); va_end(ap); if (s >= fmi2Error) fprintf(stderr, "[%d] %s\n", s, b); }
int main(int argc, char **argv) {
    void *lib = dlopen(argv[1], RTLD_NOW); const char *guid = argv[2]; void *lib2 = dlopen(argv[3], RTLD_NOW); const char *guid2 = argv[4];
    fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
#define F(l, n) n##TYPE *n = (n##TYPE *)dlsym(l, #n)
    F(lib, fmi2Instantiate); F(lib, fmi2SetupExperiment); F(lib, fmi2EnterInitializationMode); F(lib, fmi2ExitInitializationMode);
    F(lib, fmi2DoStep); F(lib, fmi2GetReal); F(lib, fmi2SetReal); F(lib, fmi2GetFMUstate); F(lib, fmi2SetFMUstate); F(lib, fmi2FreeFMUstate);
    F(lib, fmi2SerializedFMUstateSize); F(lib, fmi2SerializeFMUstate); F(lib, fmi2DeSerializeFMUstate); F(lib, fmi2Reset); F(lib, fmi2FreeInstance); F(lib, fmi2Terminate);
    fmi2Component c = fmi2Instantiate("a", fmi2CoSimulation, guid, "", &cb, 0, 1);
    fmi2Component bad = fmi2Instantiate("b", fmi2CoSimulation, "{nope}", "", &cb, 0, 0);
    fmi2ValueReference vr[2] = {0, 1}; double v[2] = {1e300, -1}; double out[2];
    fmi2SetupExperiment(c, 0, 0, 0, 0, 0); fmi2SetReal(c, vr, 2, v); fmi2EnterInitializationMode(c);
    fmi2ExitInitializationMode(c); fmi2DoStep(c, 0, 1e-3, 1); fmi2GetReal(c, vr, 2, out); fmi2Reset(c);
    fmi2SetupExperiment(c, 0, 0, 0, 0, 0); fmi2EnterInitializationMode(c); fmi2ExitInitializationMode(c);
    for (int i = 0; i < 10; i++) fmi2DoStep(c, i * 1e-3, 1e-3, 1);
    fmi2FMUstate s = NULL; fmi2GetFMUstate(c, &s); fmi2GetFMUstate(c, &s); size_t n = 0; fmi2SerializedFMUstateSize(c, s, &n);
    char *buf = malloc(n); fmi2SerializeFMUstate(c, s, (fmi2Byte *)buf, n);
    fmi2Component d = fmi2Instantiate("d", fmi2CoSimulation, guid, "", &cb, 0, 0);
    fmi2FMUstate s2 = NULL; fmi2DeSerializeFMUstate(d, buf, n, &s2); fmi2SetFMUstate(d, s2); fmi2DoStep(d, 10e-3, 1e-3, 1);
    fmi2DeSerializeFMUstate(d, buf, n / 2, &s2); fmi2DeSerializeFMUstate(d, "garbage", 7, &s2);
    /* a state of another model */
    fmi2InstantiateTYPE *inst2 = (fmi2InstantiateTYPE *)dlsym(lib2, "fmi2Instantiate"); fmi2GetFMUstateTYPE *gs2 = (fmi2GetFMUstateTYPE *)dlsym(lib2, "fmi2GetFMUstate");
    fmi2Component o = inst2("o", fmi2CoSimulation, guid2, "", &cb, 0, 0); fmi2FMUstate so = NULL; gs2(o, &so);
    printf("foreign set -> %d\n", fmi2SetFMUstate(d, so));
    fmi2FreeFMUstate(d, &s2); fmi2FreeFMUstate(c, &s); free(buf);
    fmi2Terminate(c); fmi2FreeInstance(c); fmi2FreeInstance(d); (void)bad;
    ((fmi2FreeFMUstateTYPE *)dlsym(lib2, "fmi2FreeFMUstate"))(o, &so); ((fmi2FreeInstanceTYPE *)dlsym(lib2, "fmi2FreeInstance"))(o);
    printf("done\n"); return 0;
}
