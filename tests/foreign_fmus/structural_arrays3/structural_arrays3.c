/* FMI 3.0 Co-Simulation with arrays sized by the structural parameter n (start 3; fmi3SetUInt64 before
   initialization sizes them again): input u[n], output x[n] with x += h gain u per doStep, output M[n, 2] with
   M[i][0] = x[i], M[i][1] = gain u[i]. Values of an array are read and set whole, in row-major order. No state
   checks. */
#include <stdlib.h>
#include "fmi3Functions.h"

#define FMI3_CO_SIMULATION
#define FMI3_HAS_UINT64
#include "fmi3_refused.h"

typedef struct { double time, gain; size_t n; double *u, *x; } Arrays;

static int resize(Arrays *a, size_t n) {
    double *u = calloc(n ? n : 1, sizeof(double)), *x = calloc(n ? n : 1, sizeof(double));
    if (!u || !x) { free(u); free(x); return 0; }
    for (size_t i = 0; i < n; i++) u[i] = (double)(i + 1);
    free(a->u); free(a->x);
    a->u = u; a->x = x; a->n = n;
    return 1;
}

const char *fmi3GetVersion(void) { return fmi3Version; }
fmi3Status fmi3SetDebugLogging(fmi3Instance c, fmi3Boolean on, size_t n, const fmi3String cats[]) { return fmi3OK; }

fmi3Instance fmi3InstantiateCoSimulation(fmi3String name, fmi3String token, fmi3String resources, fmi3Boolean visible,
                                         fmi3Boolean logging, fmi3Boolean event_mode, fmi3Boolean early_return,
                                         const fmi3ValueReference required[], size_t n_required,
                                         fmi3InstanceEnvironment env, fmi3LogMessageCallback log,
                                         fmi3IntermediateUpdateCallback update) {
    Arrays *a = calloc(1, sizeof(Arrays));
    if (!a) return NULL;
    a->gain = 2.0;
    if (!resize(a, 3)) { free(a); return NULL; }
    return a;
}
void fmi3FreeInstance(fmi3Instance c) {
    Arrays *a = c;
    if (!a) return;
    free(a->u); free(a->x); free(a);
}
fmi3Status fmi3EnterInitializationMode(fmi3Instance c, fmi3Boolean tol_defined, fmi3Float64 tol, fmi3Float64 start,
                                       fmi3Boolean stop_defined, fmi3Float64 stop) {
    ((Arrays *)c)->time = start;
    return fmi3OK;
}
fmi3Status fmi3ExitInitializationMode(fmi3Instance c) { return fmi3OK; }
fmi3Status fmi3Terminate(fmi3Instance c) { return fmi3OK; }
fmi3Status fmi3Reset(fmi3Instance c) {
    Arrays *a = c;
    a->time = 0.0; a->gain = 2.0;
    return resize(a, 3) ? fmi3OK : fmi3Error;
}

/* the values of vr[0..n) in order, an array's all of them */
fmi3Status fmi3GetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3Float64 v[], size_t m) {
    Arrays *a = c;
    size_t k = 0;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] == 0) { v[k++] = a->time; }
        else if (vr[i] == 2) { v[k++] = a->gain; }
        else if (vr[i] == 3) { for (size_t j = 0; j < a->n; j++) v[k++] = a->u[j]; }
        else if (vr[i] == 4) { for (size_t j = 0; j < a->n; j++) v[k++] = a->x[j]; }
        else if (vr[i] == 5) {
            for (size_t j = 0; j < a->n; j++) { v[k++] = a->x[j]; v[k++] = a->gain * a->u[j]; }
        }
        else return fmi3Error;
    }
    return k == m ? fmi3OK : fmi3Error;
}
fmi3Status fmi3SetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t n, const fmi3Float64 v[], size_t m) {
    Arrays *a = c;
    size_t k = 0;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] == 2) { a->gain = v[k++]; }
        else if (vr[i] == 3) { for (size_t j = 0; j < a->n; j++) a->u[j] = v[k++]; }
        else if (vr[i] == 4) { for (size_t j = 0; j < a->n; j++) a->x[j] = v[k++]; }
        else return fmi3Error;
    }
    return k == m ? fmi3OK : fmi3Error;
}
fmi3Status fmi3GetUInt64(fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3UInt64 v[], size_t m) {
    for (size_t i = 0; i < n; i++) {
        if (vr[i] != 1) return fmi3Error;
        v[i] = ((Arrays *)c)->n;
    }
    return fmi3OK;
}
fmi3Status fmi3SetUInt64(fmi3Instance c, const fmi3ValueReference vr[], size_t n, const fmi3UInt64 v[], size_t m) {
    for (size_t i = 0; i < n; i++) {
        if (vr[i] != 1 || !resize(c, (size_t)v[i])) return fmi3Error;
    }
    return fmi3OK;
}

fmi3Status fmi3DoStep(fmi3Instance c, fmi3Float64 t, fmi3Float64 h, fmi3Boolean no_prior, fmi3Boolean *event,
                      fmi3Boolean *stop, fmi3Boolean *early, fmi3Float64 *last) {
    Arrays *a = c;
    for (size_t j = 0; j < a->n; j++) a->x[j] += h * a->gain * a->u[j];
    a->time = t + h;
    *event = *stop = *early = fmi3False;
    *last = a->time;
    return fmi3OK;
}
