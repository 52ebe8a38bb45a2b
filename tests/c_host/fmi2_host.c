/*
 * Minimal FMI 2.0 co-simulation importer (a non-Python host), POSIX.
 *
 *   fmi2_host <FMU dir> [stopTime [stepSize [resourceURI [callbacks]]]]
 *       DefaultExperiment of one FMU (inputs at their start values); every Real output finite after each
 *       step. resourceURI (default, or "-": file://<abs dir>/resources) is passed to fmi2Instantiate as
 *       given, "(null)" as NULL. callbacks: "no-callbacks" passes NULL, "no-logger" a NULL logger.
 *   fmi2_host --cycles N <FMU dir> stopTime stepSize
 *       N times: dlopen, instantiate, run, free, dlclose.
 *   fmi2_host --loop stopTime stepSize <FMU dir> [<FMU dir> ...] [--twice]
 *       all FMUs in one process, stepped together; every input is fed, before each step, from the first
 *       other FMU's output of the same name (none: its start value). --twice adds a second instance of
 *       the first FMU, run the same way, whose outputs must equal the first's. After the instances are
 *       made, "loaded <path>" on stderr for each libpython mapped into the process (/proc/self/maps).
 *   fmi2_host --after-finalize <libpython> <FMU dir>
 *       a host that runs Python itself: starts libpython, runs the FMU (which uses that interpreter),
 *       finalizes the interpreter, then calls fmi2DoStep, fmi2GetReal (both must return fmi2Error) and
 *       fmi2FreeInstance.
 *
 * Reads modelIdentifier, guid, DefaultExperiment and the Real inputs/outputs from modelDescription.xml
 * (crude string parsing). Exit code 0 on success, 1 otherwise; a final line "<id>: ..." per FMU.
 *
 * Build: cc -I<fmpy>/c-code -o fmi2_host fmi2_host.c -ldl -lm
 */
#include <dlfcn.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

#define MAX_VARS 256
#define MAX_FMUS 16

static int errors_logged = 0;

static void logger(fmi2ComponentEnvironment env, fmi2String instance, fmi2Status status,
                   fmi2String category, fmi2String message, ...) {
    (void)env;
    char buf[16384];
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
    if (!s || fread(s, 1, (size_t)n, f) != (size_t)n) { fclose(f); free(s); return NULL; }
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

typedef struct {
    char dir[4096], id[256], guid[256];
    double start, stop, step;
    size_t n_in, n_out;
    fmi2ValueReference in_vr[MAX_VARS], out_vr[MAX_VARS];
    char in_name[MAX_VARS][64], out_name[MAX_VARS][64];
    double in_start[MAX_VARS];
    void *lib;
    fmi2InstantiateTYPE *Instantiate;
    fmi2SetupExperimentTYPE *SetupExperiment;
    fmi2EnterInitializationModeTYPE *EnterInitializationMode;
    fmi2ExitInitializationModeTYPE *ExitInitializationMode;
    fmi2DoStepTYPE *DoStep;
    fmi2GetRealTYPE *GetReal;
    fmi2SetRealTYPE *SetReal;
    fmi2TerminateTYPE *Terminate;
    fmi2FreeInstanceTYPE *FreeInstance;
    fmi2GetVersionTYPE *GetVersion;
} Fmu;

static int describe(Fmu *m, const char *dir) {
    char path[4200], buf[256];
    snprintf(m->dir, sizeof m->dir, "%s", dir);
    snprintf(path, sizeof path, "%s/modelDescription.xml", dir);
    char *xml = read_file(path);
    if (!xml) { fprintf(stderr, "cannot read %s\n", path); return 0; }
    const char *root = strstr(xml, "<fmiModelDescription");
    const char *cs = strstr(xml, "<CoSimulation");
    if (!root || !cs || !attr(root, "guid", m->guid, sizeof m->guid) ||
        !attr(cs, "modelIdentifier", m->id, sizeof m->id)) {
        fprintf(stderr, "no guid / CoSimulation modelIdentifier in %s\n", path);
        free(xml);
        return 0;
    }
    m->start = 0.0; m->stop = 1.0; m->step = 1e-3;
    const char *de = strstr(xml, "<DefaultExperiment");
    if (de) {
        if (attr(de, "startTime", buf, sizeof buf)) m->start = atof(buf);
        if (attr(de, "stopTime", buf, sizeof buf)) m->stop = atof(buf);
        if (attr(de, "stepSize", buf, sizeof buf)) m->step = atof(buf);
    }
    m->n_in = m->n_out = 0;
    for (const char *sv = strstr(xml, "<ScalarVariable"); sv; sv = strstr(sv + 1, "<ScalarVariable")) {
        char causality[64], name[64], vr[64];
        if (!attr(sv, "causality", causality, sizeof causality) || !attr(sv, "name", name, sizeof name) ||
            !attr(sv, "valueReference", vr, sizeof vr))
            continue;
        const char *typ = strchr(sv, '>');
        while (typ && (*typ == '>' || *typ == ' ' || *typ == '\n' || *typ == '\t' || *typ == '\r')) typ++;
        if (!typ || strncmp(typ, "<Real", 5) != 0) continue;
        if (strcmp(causality, "output") == 0 && m->n_out < MAX_VARS) {
            m->out_vr[m->n_out] = (fmi2ValueReference)strtoul(vr, NULL, 10);
            snprintf(m->out_name[m->n_out++], 64, "%s", name);
        } else if (strcmp(causality, "input") == 0 && m->n_in < MAX_VARS) {
            m->in_vr[m->n_in] = (fmi2ValueReference)strtoul(vr, NULL, 10);
            m->in_start[m->n_in] = attr(typ, "start", buf, sizeof buf) ? atof(buf) : 0.0;
            snprintf(m->in_name[m->n_in++], 64, "%s", name);
        }
    }
    free(xml);
    return 1;
}

#define LOAD(field, name)                                                          \
    m->field = (name##TYPE *)dlsym(m->lib, #name);                                 \
    if (!m->field) { fprintf(stderr, "missing symbol %s\n", #name); return 0; }

static int load(Fmu *m) {
    char path[4600];
    snprintf(path, sizeof path, "%s/binaries/linux64/%s.so", m->dir, m->id);
    m->lib = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!m->lib) { fprintf(stderr, "dlopen %s: %s\n", path, dlerror()); return 0; }
    LOAD(Instantiate, fmi2Instantiate) LOAD(SetupExperiment, fmi2SetupExperiment)
    LOAD(EnterInitializationMode, fmi2EnterInitializationMode) LOAD(ExitInitializationMode, fmi2ExitInitializationMode)
    LOAD(DoStep, fmi2DoStep) LOAD(GetReal, fmi2GetReal) LOAD(SetReal, fmi2SetReal) LOAD(Terminate, fmi2Terminate)
    LOAD(FreeInstance, fmi2FreeInstance) LOAD(GetVersion, fmi2GetVersion)
    if (strcmp(m->GetVersion(), "2.0") != 0) { fprintf(stderr, "fmi2GetVersion = %s\n", m->GetVersion()); return 0; }
    return 1;
}

static fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};
static const fmi2CallbackFunctions *callbacks_passed = &callbacks;

static fmi2Component instantiate(Fmu *m, const char *name, const char *uri) {
    char resources[4300], absdir[4096];
    if (uri && strcmp(uri, "(null)") == 0) {
        uri = NULL;
    } else if (!uri || strcmp(uri, "-") == 0) {
        if (!realpath(m->dir, absdir)) { fprintf(stderr, "realpath %s failed\n", m->dir); return NULL; }
        snprintf(resources, sizeof resources, "file://%s/resources", absdir);   /* file:///abs/... */
        uri = resources;
    }
    fmi2Component c = m->Instantiate(name, fmi2CoSimulation, m->guid, uri, callbacks_passed, fmi2False, fmi2True);
    if (!c) fprintf(stderr, "fmi2Instantiate returned NULL\n");
    return c;
}

#define CHECK(call)                                                                \
    do {                                                                           \
        fmi2Status st_ = (call);                                                   \
        if (st_ > fmi2Warning) {                                                   \
            fprintf(stderr, "%s returned status %d\n", #call, (int)st_);           \
            return 0;                                                              \
        }                                                                          \
    } while (0)

static int initialize(Fmu *m, fmi2Component c, double stop) {
    CHECK(m->SetupExperiment(c, fmi2False, 0.0, m->start, fmi2True, stop));
    CHECK(m->EnterInitializationMode(c));
    CHECK(m->ExitInitializationMode(c));
    return 1;
}

static int read_outputs(Fmu *m, fmi2Component c, double *y, double t) {
    CHECK(m->GetReal(c, m->out_vr, m->n_out, y));
    for (size_t k = 0; k < m->n_out; k++)
        if (!isfinite(y[k])) {
            fprintf(stderr, "%s: output %s not finite at t = %g\n", m->id, m->out_name[k], t);
            return 0;
        }
    return 1;
}

/* One FMU alone: returns 1 on success and prints a summary line. */
static int run_one(Fmu *m, double stop, double step, const char *uri) {
    fmi2Component c = instantiate(m, "host", uri);
    if (!c) return 0;
    int ok = initialize(m, c, stop);
    double y[MAX_VARS];
    long n_steps = lround((stop - m->start) / step);
    ok = ok && read_outputs(m, c, y, m->start);
    for (long n = 0; ok && n < n_steps; n++) {
        double t = m->start + n * step;
        fmi2Status st = m->DoStep(c, t, step, fmi2True);
        if (st > fmi2Warning) { fprintf(stderr, "fmi2DoStep returned %d at t = %g\n", (int)st, t); ok = 0; }
        ok = ok && read_outputs(m, c, y, t + step);
    }
    if (ok) {
        fmi2Status st = m->Terminate(c);
        if (st > fmi2Warning) { fprintf(stderr, "fmi2Terminate returned %d\n", (int)st); ok = 0; }
    }
    m->FreeInstance(c);
    if (ok) {
        printf("%s (FMI %s): %ld steps of %g s to t = %g s, %zu outputs finite", m->id, m->GetVersion(), n_steps,
               step, stop, m->n_out);
        for (size_t k = 0; k < m->n_out && k < 4; k++) printf(" %s=%.17g", m->out_name[k], y[k]);
        printf("\n");
    }
    return ok;
}

static int cycles(int n, const char *dir, double stop, double step) {
    Fmu *m = calloc(1, sizeof(Fmu));
    if (!m || !describe(m, dir)) return 1;
    for (int i = 0; i < n; i++) {
        if (!load(m)) { fprintf(stderr, "cycle %d: load failed\n", i); return 1; }
        if (!run_one(m, stop, step, NULL)) { fprintf(stderr, "cycle %d failed\n", i); return 1; }
        if (dlclose(m->lib) != 0) { fprintf(stderr, "cycle %d: dlclose: %s\n", i, dlerror()); return 1; }
        m->lib = NULL;
    }
    printf("%d cycles of dlopen/instantiate/run/free/dlclose of %s\n", n, m->id);
    free(m);
    return errors_logged ? 1 : 0;
}

/* "loaded <path>" on stderr for each distinct file of /proc/self/maps whose name starts with libpython. */
static void print_loaded_libpython(void) {
    FILE *maps = fopen("/proc/self/maps", "r");
    char line[4096], seen[8][1024];
    int n_seen = 0;
    if (!maps) return;
    while (fgets(line, sizeof line, maps)) {
        char *path = strchr(line, '/'), *base;
        int k, known = 0;
        if (!path) continue;
        path[strcspn(path, "\n")] = 0;
        base = strrchr(path, '/') + 1;
        if (strncmp(base, "libpython", 9) != 0) continue;
        for (k = 0; k < n_seen; k++) known |= strcmp(seen[k], path) == 0;
        if (known || n_seen == 8) continue;
        snprintf(seen[n_seen++], sizeof seen[0], "%s", path);
        fprintf(stderr, "loaded %s\n", path);
    }
    fclose(maps);
}

/* Several FMUs stepped together, inputs fed by name from the others' outputs. */
static int loop(int argc, char **argv) {
    double stop = atof(argv[2]), step = atof(argv[3]);
    int twice = 0, n = 0;
    static Fmu fmus[MAX_FMUS];
    fmi2Component comp[MAX_FMUS + 1];
    for (int i = 4; i < argc; i++) {
        if (strcmp(argv[i], "--twice") == 0) { twice = 1; continue; }
        if (n >= MAX_FMUS || !describe(&fmus[n], argv[i]) || !load(&fmus[n])) return 1;
        n++;
    }
    if (n == 0) return 2;
    static double y[MAX_FMUS + 1][MAX_VARS];
    /* source of each input: (fmu, output index) or -1 */
    static int src_fmu[MAX_FMUS][MAX_VARS], src_out[MAX_FMUS][MAX_VARS];
    for (int i = 0; i < n; i++)
        for (size_t k = 0; k < fmus[i].n_in; k++) {
            src_fmu[i][k] = -1;
            for (int j = 0; j < n && src_fmu[i][k] < 0; j++) {
                if (j == i) continue;
                for (size_t o = 0; o < fmus[j].n_out; o++)
                    if (strcmp(fmus[j].out_name[o], fmus[i].in_name[k]) == 0) { src_fmu[i][k] = j; src_out[i][k] = (int)o; break; }
            }
        }
    int total = n + twice;
    for (int i = 0; i < total; i++) {
        Fmu *m = &fmus[i < n ? i : 0];
        char name[64];
        snprintf(name, sizeof name, "%s_%d", m->id, i);
        comp[i] = instantiate(m, name, NULL);
        if (!comp[i] || !initialize(m, comp[i], stop) || !read_outputs(m, comp[i], y[i], m->start)) return 1;
    }
    print_loaded_libpython();
    long n_steps = lround(stop / step);
    double u[MAX_VARS];
    for (long s = 0; s < n_steps; s++) {
        double t = s * step;
        for (int i = 0; i < total; i++) {
            int fi = i < n ? i : 0;
            Fmu *m = &fmus[fi];
            if (m->n_in == 0) continue;
            for (size_t k = 0; k < m->n_in; k++)
                u[k] = src_fmu[fi][k] >= 0 ? y[src_fmu[fi][k]][src_out[fi][k]] : m->in_start[k];
            if (m->SetReal(comp[i], m->in_vr, m->n_in, u) > fmi2Warning) { fprintf(stderr, "%s: fmi2SetReal failed\n", m->id); return 1; }
        }
        for (int i = 0; i < total; i++) {
            Fmu *m = &fmus[i < n ? i : 0];
            if (m->DoStep(comp[i], t, step, fmi2True) > fmi2Warning) { fprintf(stderr, "%s: fmi2DoStep failed at t = %g\n", m->id, t); return 1; }
        }
        for (int i = 0; i < total; i++) {
            Fmu *m = &fmus[i < n ? i : 0];
            if (!read_outputs(m, comp[i], y[i], t + step)) return 1;
        }
        if (twice)
            for (size_t o = 0; o < fmus[0].n_out; o++)
                if (y[n][o] != y[0][o]) { fprintf(stderr, "second instance differs at t = %g\n", t + step); return 1; }
    }
    for (int i = 0; i < total; i++) {
        Fmu *m = &fmus[i < n ? i : 0];
        if (m->Terminate(comp[i]) > fmi2Warning) { fprintf(stderr, "%s: fmi2Terminate failed\n", m->id); return 1; }
        m->FreeInstance(comp[i]);
    }
    for (int i = 0; i < total; i++) {
        Fmu *m = &fmus[i < n ? i : 0];
        printf("%s (instance %d): %ld steps of %g s, %zu outputs finite", m->id, i, n_steps, step, m->n_out);
        for (size_t k = 0; k < m->n_out && k < 4; k++) printf(" %s=%.17g", m->out_name[k], y[i][k]);
        printf("\n");
    }
    for (int i = 0; i < n; i++) dlclose(fmus[i].lib);
    return errors_logged ? 1 : 0;
}

static int after_finalize(const char *libpython, const char *dir) {
    void *py = dlopen(libpython, RTLD_NOW | RTLD_GLOBAL);
    if (!py) { fprintf(stderr, "dlopen %s: %s\n", libpython, dlerror()); return 1; }
    void (*init)(int) = (void (*)(int))dlsym(py, "Py_InitializeEx");
    int (*finalize)(void) = (int (*)(void))dlsym(py, "Py_FinalizeEx");
    if (!init || !finalize) { fprintf(stderr, "%s is not a libpython\n", libpython); return 1; }
    init(0);
    static Fmu m;
    if (!describe(&m, dir) || !load(&m)) return 1;
    fmi2Component c = instantiate(&m, "host", NULL);
    if (!c || !initialize(&m, c, 1.0)) return 1;
    double y[MAX_VARS];
    CHECK(m.DoStep(c, 0.0, 1e-3, fmi2True));
    if (!read_outputs(&m, c, y, 1e-3)) return 1;
    if (finalize() != 0) { fprintf(stderr, "Py_FinalizeEx failed\n"); return 1; }
    fmi2Status st_step = m.DoStep(c, 1e-3, 1e-3, fmi2True);
    fmi2Status st_get = m.GetReal(c, m.out_vr, m.n_out, y);
    m.FreeInstance(c);
    printf("after finalization: fmi2DoStep %d, fmi2GetReal %d, fmi2FreeInstance returned\n", (int)st_step, (int)st_get);
    return st_step == fmi2Error && st_get == fmi2Error ? 0 : 1;
}

int main(int argc, char **argv) {
    if (argc >= 4 && strcmp(argv[1], "--after-finalize") == 0) return after_finalize(argv[2], argv[3]);
    if (argc >= 6 && strcmp(argv[1], "--cycles") == 0)
        return cycles(atoi(argv[2]), argv[3], atof(argv[4]), atof(argv[5]));
    if (argc >= 5 && strcmp(argv[1], "--loop") == 0) return loop(argc, argv);
    if (argc < 2 || argv[1][0] == '-') {
        fprintf(stderr, "usage: %s <FMU dir> [stopTime [stepSize [resourceURI]]]\n"
                        "       %s --cycles N <FMU dir> stopTime stepSize\n"
                        "       %s --loop stopTime stepSize <FMU dir>... [--twice]\n", argv[0], argv[0], argv[0]);
        return 2;
    }
    static Fmu m;
    if (!describe(&m, argv[1]) || !load(&m)) return 1;
    double stop = argc > 2 ? atof(argv[2]) : m.stop;
    double step = argc > 3 ? atof(argv[3]) : m.step;
    const char *uri = argc > 4 ? argv[4] : NULL;
    static fmi2CallbackFunctions no_logger = {NULL, calloc, free, NULL, NULL};
    if (argc > 5 && strcmp(argv[5], "no-callbacks") == 0) callbacks_passed = NULL;
    else if (argc > 5 && strcmp(argv[5], "no-logger") == 0) callbacks_passed = &no_logger;
    else if (argc > 5) { fprintf(stderr, "unknown callbacks option %s\n", argv[5]); return 2; }
    int ok = run_one(&m, stop, step, uri);
    return ok && !errors_logged ? 0 : 1;
}
