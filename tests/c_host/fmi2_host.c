/*
 * Minimal FMI 2.0 co-simulation importer (a non-Python host).
 *
 *   fmi2_host <extracted FMU dir> [stopTime [stepSize]]
 *
 * Reads modelIdentifier, guid, DefaultExperiment and the output value references from
 * modelDescription.xml (crude string parsing), dlopens binaries/linux64/<id>.so, instantiates with a
 * logger callback (loggingOn), setupExperiment, enter/exit initialization, steps the DefaultExperiment
 * (inputs left at their start values), reads every Real output after each step and checks it is finite,
 * terminates and frees. Exit code 0 on success, 1 otherwise.
 *
 * Build: cc -I<fmpy>/c-code -o fmi2_host fmi2_host.c -ldl
 */
#include <dlfcn.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

#define MAX_OUT 256

static int errors_logged = 0;

static void logger(fmi2ComponentEnvironment env, fmi2String instance, fmi2Status status,
                   fmi2String category, fmi2String message, ...) {
    (void)env;
    char buf[4096];
    va_list ap;
    va_start(ap, message);
    vsnprintf(buf, sizeof buf, message ? message : "", ap);
    va_end(ap);
    if (status >= fmi2Error) errors_logged++;
    fprintf(stderr, "[%s][%d][%s] %s\n", instance ? instance : "?", (int)status, category ? category : "", buf);
}

static char *read_file(const char *path) {
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *s = malloc((size_t)n + 1);
    if (fread(s, 1, (size_t)n, f) != (size_t)n) { fclose(f); free(s); return NULL; }
    s[n] = 0;
    fclose(f);
    return s;
}

/* value of attribute `name` inside the tag starting at `tag` (up to the next '>'); 0 if absent */
static int attr(const char *tag, const char *name, char *out, size_t size) {
    const char *end = strchr(tag, '>');
    char key[128];
    snprintf(key, sizeof key, " %s=\"", name);
    const char *p = strstr(tag, key);
    if (!p || (end && p > end)) return 0;
    p += strlen(key);
    const char *q = strchr(p, '"');
    size_t n = (size_t)(q - p) < size - 1 ? (size_t)(q - p) : size - 1;
    memcpy(out, p, n);
    out[n] = 0;
    return 1;
}

#define LOAD(name)                                                                 \
    name##TYPE *name = (name##TYPE *)dlsym(lib, #name);                            \
    if (!name) { fprintf(stderr, "missing symbol %s\n", #name); return 1; }

#define CHECK(call)                                                                \
    do {                                                                           \
        fmi2Status st_ = (call);                                                   \
        if (st_ > fmi2Warning) {                                                   \
            fprintf(stderr, "%s returned status %d\n", #call, (int)st_);           \
            return 1;                                                              \
        }                                                                          \
    } while (0)

int main(int argc, char **argv) {
    if (argc < 2) {
        fprintf(stderr, "usage: %s <extracted FMU dir> [stopTime [stepSize]]\n", argv[0]);
        return 2;
    }
    const char *dir = argv[1];
    char path[4096], id[256], guid[256], buf[256];
    snprintf(path, sizeof path, "%s/modelDescription.xml", dir);
    char *xml = read_file(path);
    if (!xml) { fprintf(stderr, "cannot read %s\n", path); return 1; }

    const char *root = strstr(xml, "<fmiModelDescription");
    const char *cs = strstr(xml, "<CoSimulation");
    if (!root || !cs || !attr(root, "guid", guid, sizeof guid) || !attr(cs, "modelIdentifier", id, sizeof id)) {
        fprintf(stderr, "no guid / CoSimulation modelIdentifier in modelDescription.xml\n");
        return 1;
    }
    double start = 0.0, stop = 1.0, step = 1e-3;
    const char *de = strstr(xml, "<DefaultExperiment");
    if (de) {
        if (attr(de, "startTime", buf, sizeof buf)) start = atof(buf);
        if (attr(de, "stopTime", buf, sizeof buf)) stop = atof(buf);
        if (attr(de, "stepSize", buf, sizeof buf)) step = atof(buf);
    }
    if (argc > 2) stop = atof(argv[2]);
    if (argc > 3) step = atof(argv[3]);

    fmi2ValueReference out_vr[MAX_OUT];
    size_t n_out = 0;
    for (const char *sv = strstr(xml, "<ScalarVariable"); sv; sv = strstr(sv + 1, "<ScalarVariable")) {
        if (attr(sv, "causality", buf, sizeof buf) && strcmp(buf, "output") == 0) {
            const char *typ = strchr(sv, '>');
            while (typ && (*typ == '>' || *typ == ' ' || *typ == '\n' || *typ == '\t' || *typ == '\r')) typ++;
            if (typ && strncmp(typ, "<Real", 5) == 0 && attr(sv, "valueReference", buf, sizeof buf) && n_out < MAX_OUT)
                out_vr[n_out++] = (fmi2ValueReference)strtoul(buf, NULL, 10);
        }
    }

    snprintf(path, sizeof path, "%s/binaries/linux64/%s.so", dir, id);
    void *lib = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!lib) { fprintf(stderr, "dlopen %s: %s\n", path, dlerror()); return 1; }
    LOAD(fmi2Instantiate) LOAD(fmi2SetupExperiment) LOAD(fmi2EnterInitializationMode)
    LOAD(fmi2ExitInitializationMode) LOAD(fmi2DoStep) LOAD(fmi2GetReal) LOAD(fmi2Terminate)
    LOAD(fmi2FreeInstance) LOAD(fmi2GetVersion)

    char resources[4200];
    char absdir[4096];
    if (!realpath(dir, absdir)) { fprintf(stderr, "realpath %s failed\n", dir); return 1; }
    snprintf(resources, sizeof resources, "file://%s/resources", absdir);   /* file:///abs/... */

    fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
    fmi2Component c = fmi2Instantiate("host", fmi2CoSimulation, guid, resources, &cb, fmi2False, fmi2True);
    if (!c) { fprintf(stderr, "fmi2Instantiate returned NULL\n"); return 1; }
    CHECK(fmi2SetupExperiment(c, fmi2False, 0.0, start, fmi2True, stop));
    CHECK(fmi2EnterInitializationMode(c));
    CHECK(fmi2ExitInitializationMode(c));

    double y[MAX_OUT];
    long n_steps = lround((stop - start) / step);
    CHECK(fmi2GetReal(c, out_vr, n_out, y));
    for (long n = 0; n < n_steps; n++) {
        double t = start + n * step;
        CHECK(fmi2DoStep(c, t, step, fmi2True));
        CHECK(fmi2GetReal(c, out_vr, n_out, y));
        for (size_t k = 0; k < n_out; k++)
            if (!isfinite(y[k])) {
                fprintf(stderr, "output vr %u not finite at t = %g\n", out_vr[k], t + step);
                return 1;
            }
    }
    CHECK(fmi2Terminate(c));
    fmi2FreeInstance(c);
    printf("%s (FMI %s): %ld steps of %g s to t = %g s, %zu Real outputs finite; last:", id, fmi2GetVersion(),
           n_steps, step, start + n_steps * step, n_out);
    for (size_t k = 0; k < n_out && k < 4; k++) printf(" %.17g", y[k]);
    printf("\n");
    free(xml);
    if (errors_logged) { fprintf(stderr, "%d error message(s) logged\n", errors_logged); return 1; }
    return 0;
}
