/*
 * FMI 2.0 co-simulation host in portable C (Linux: dlopen; Windows: LoadLibrary), for comparing the
 * linux64 and win64 binaries of the same FMUs bit for bit and for timing a closed loop without Python.
 *
 *   fmi2_loop_host [-trace] [-norecord] [-repeat R] NAME=DIR ... [SRC.VAR=DST.VAR ...] [STOP STEP]
 *
 * NAME=DIR: an instance NAME of the extracted FMU in DIR (binaries/linux64/<id>.so or
 * binaries/win64/<id>.dll). SRC.VAR=DST.VAR: a connection (output to input). With one instance and no
 * STOP/STEP: its DefaultExperiment. Per macro step from t_n = start + n*h: fmi2DoStep of every instance
 * (in the order given), then for every connection in the order given fmi2GetReal of the source and
 * fmi2SetReal of the target (list the connections of the feedthrough-free outputs first, as the master's
 * dependency ordering does). Recorded: every Real output of every instance after each transfer.
 *
 * Prints: one line "outputs <n> steps <N> fnv1a <hash>" (FNV-1a 64 over the IEEE bits of every recorded
 * value at every point, n = 0..N), the last values as 16-hex-digit bit patterns, and the loop's time
 * "ns_per_fmu_step <x>" (loop time / (N * instances), best of R repeats; every repeat re-instantiates and
 * must give the same hash). -trace prints every point's values (bit patterns); -norecord records the
 * last point only (the loop's own cost: the hash then covers that point). Exit 0 on success.
 * Values are printed as bit patterns, not with printf's %a/%g, so two C runtimes print the same text.
 */
#if !defined(_WIN32)
#define _POSIX_C_SOURCE 200809L
#endif
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifdef _WIN32
#include <windows.h>
static void *load_library(const char *path) { return (void *)LoadLibraryA(path); }
static void *symbol(void *lib, const char *name) { return (void *)GetProcAddress((HMODULE)lib, name); }
static double now_s(void) {
    LARGE_INTEGER f, c;
    QueryPerformanceFrequency(&f);
    QueryPerformanceCounter(&c);
    return (double)c.QuadPart / (double)f.QuadPart;
}
#define PLATFORM "win64"
#define SUFFIX ".dll"
#else
#include <dlfcn.h>
#include <time.h>
static void *load_library(const char *path) { return dlopen(path, RTLD_NOW | RTLD_LOCAL); }
static void *symbol(void *lib, const char *name) { return dlsym(lib, name); }
static double now_s(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}
#define PLATFORM "linux64"
#define SUFFIX ".so"
#endif

#include "fmi2Functions.h"

#define MAX_INST 8
#define MAX_VARS 512
#define MAX_CONN 64

static int errors_logged = 0;

static void logger(fmi2ComponentEnvironment env, fmi2String instance, fmi2Status status, fmi2String category,
                   fmi2String message, ...) {
    char buf[4096];
    va_list ap;
    (void)env;
    va_start(ap, message);
    vsnprintf(buf, sizeof buf, message ? message : "", ap);
    va_end(ap);
    if (status >= fmi2Error) errors_logged++;
    fprintf(stderr, "[%s][%d][%s] %s\n", instance ? instance : "?", (int)status, category ? category : "", buf);
}

static char *read_file(const char *path) {
    FILE *f = fopen(path, "rb");
    long n;
    char *s;
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    n = ftell(f);
    fseek(f, 0, SEEK_SET);
    s = (char *)malloc((size_t)n + 1);
    if (fread(s, 1, (size_t)n, f) != (size_t)n) {
        fclose(f);
        free(s);
        return NULL;
    }
    s[n] = 0;
    fclose(f);
    return s;
}

/* value of attribute `name` in the tag starting at `tag` (up to its '>'); 0 if absent */
static int attr(const char *tag, const char *name, char *out, size_t size) {
    const char *end = strchr(tag, '>'), *p, *q;
    char key[128];
    size_t n;
    snprintf(key, sizeof key, " %s=\"", name);
    p = strstr(tag, key);
    if (!p || (end && p > end)) return 0;
    p += strlen(key);
    q = strchr(p, '"');
    n = (size_t)(q - p) < size - 1 ? (size_t)(q - p) : size - 1;
    memcpy(out, p, n);
    out[n] = 0;
    return 1;
}

typedef struct {
    char name[64], dir[1024], id[128], guid[128];
    char *xml;
    double start, stop, step;
    int has_default;
    size_t n_vars;
    char var_names[MAX_VARS][96];
    fmi2ValueReference var_vr[MAX_VARS];
    int var_output_real[MAX_VARS];
    fmi2ValueReference out_vr[MAX_VARS];
    size_t n_out;
    void *lib;
    fmi2InstantiateTYPE *instantiate;
    fmi2SetupExperimentTYPE *setup;
    fmi2EnterInitializationModeTYPE *enter;
    fmi2ExitInitializationModeTYPE *exit_init;
    fmi2DoStepTYPE *do_step;
    fmi2GetRealTYPE *get_real;
    fmi2SetRealTYPE *set_real;
    fmi2TerminateTYPE *terminate;
    fmi2FreeInstanceTYPE *free_instance;
    fmi2Component c;
} fmu;

typedef struct {
    int src, dst;
    fmi2ValueReference src_vr, dst_vr;
} connection;

static int read_fmu(fmu *f) {
    char path[1200], buf[256];
    const char *root, *cs, *de, *sv;
    snprintf(path, sizeof path, "%s/modelDescription.xml", f->dir);
    f->xml = read_file(path);
    if (!f->xml) return fprintf(stderr, "cannot read %s\n", path), 1;
    root = strstr(f->xml, "<fmiModelDescription");
    cs = strstr(f->xml, "<CoSimulation");
    if (!root || !cs || !attr(root, "guid", f->guid, sizeof f->guid) || !attr(cs, "modelIdentifier", f->id, sizeof f->id))
        return fprintf(stderr, "%s: no guid / CoSimulation modelIdentifier\n", path), 1;
    f->start = 0.0, f->stop = 1.0, f->step = 1e-3;
    de = strstr(f->xml, "<DefaultExperiment");
    if (de) {
        f->has_default = 1;
        if (attr(de, "startTime", buf, sizeof buf)) f->start = atof(buf);
        if (attr(de, "stopTime", buf, sizeof buf)) f->stop = atof(buf);
        if (attr(de, "stepSize", buf, sizeof buf)) f->step = atof(buf);
    }
    for (sv = strstr(f->xml, "<ScalarVariable"); sv && f->n_vars < MAX_VARS; sv = strstr(sv + 1, "<ScalarVariable")) {
        const char *typ = strchr(sv, '>');
        size_t k = f->n_vars++;
        if (!attr(sv, "name", f->var_names[k], sizeof f->var_names[k]) || !attr(sv, "valueReference", buf, sizeof buf))
            return fprintf(stderr, "%s: variable without name/valueReference\n", path), 1;
        f->var_vr[k] = (fmi2ValueReference)strtoul(buf, NULL, 10);
        while (typ && (*typ == '>' || *typ == ' ' || *typ == '\n' || *typ == '\t' || *typ == '\r')) typ++;
        f->var_output_real[k] = attr(sv, "causality", buf, sizeof buf) && strcmp(buf, "output") == 0 && typ &&
                                strncmp(typ, "<Real", 5) == 0;
        if (f->var_output_real[k]) f->out_vr[f->n_out++] = f->var_vr[k];
    }
    snprintf(path, sizeof path, "%s/binaries/" PLATFORM "/%s" SUFFIX, f->dir, f->id);
    f->lib = load_library(path);
    if (!f->lib) return fprintf(stderr, "cannot load %s\n", path), 1;
#define LOAD(field, name)                                                              \
    f->field = (name##TYPE *)symbol(f->lib, #name);                                    \
    if (!f->field) return fprintf(stderr, "%s: missing symbol %s\n", path, #name), 1;
    LOAD(instantiate, fmi2Instantiate) LOAD(setup, fmi2SetupExperiment) LOAD(enter, fmi2EnterInitializationMode)
    LOAD(exit_init, fmi2ExitInitializationMode) LOAD(do_step, fmi2DoStep) LOAD(get_real, fmi2GetReal)
    LOAD(set_real, fmi2SetReal) LOAD(terminate, fmi2Terminate) LOAD(free_instance, fmi2FreeInstance)
    return 0;
}

static int find_var(const fmu *f, const char *name, fmi2ValueReference *vr) {
    size_t k;
    for (k = 0; k < f->n_vars; k++)
        if (strcmp(f->var_names[k], name) == 0) return *vr = f->var_vr[k], 0;
    return fprintf(stderr, "instance %s: no variable %s\n", f->name, name), 1;
}

static int find_inst(fmu *fs, int n, const char *ref, const char **var) {
    const char *dot = strchr(ref, '.');
    int i;
    if (!dot) return -1;
    for (i = 0; i < n; i++)
        if (strlen(fs[i].name) == (size_t)(dot - ref) && strncmp(fs[i].name, ref, (size_t)(dot - ref)) == 0)
            return *var = dot + 1, i;
    return -1;
}

static uint64_t bits(double x) {
    uint64_t u;
    memcpy(&u, &x, sizeof u);
    return u;
}

static void hex64(uint64_t u, char out[17]) {
    static const char digits[] = "0123456789abcdef";
    int i;
    for (i = 15; i >= 0; i--, u >>= 4) out[i] = digits[u & 15];
    out[16] = 0;
}

static uint64_t fnv(uint64_t h, double x) {
    uint64_t u = bits(x);
    int i;
    for (i = 0; i < 8; i++, u >>= 8) h = (h ^ (u & 0xff)) * 1099511628211ull;
    return h;
}

#define CHECK(call, what)                                                                   \
    do {                                                                                    \
        fmi2Status st_ = (call);                                                            \
        if (st_ > fmi2Warning) {                                                            \
            fprintf(stderr, "%s returned status %d (step %ld)\n", what, (int)st_, n);      \
            return 1;                                                                       \
        }                                                                                   \
    } while (0)

static double record[MAX_INST * MAX_VARS];

/* one run; returns 0 and the hash / loop time */
static int run(fmu *fs, int n_inst, const connection *cs, int n_conn, double start, double stop, double step,
               int trace, int no_record, uint64_t *hash, double *loop_s, size_t *n_rec) {
    fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
    long n = 0, n_steps = lround((stop - start) / step);
    int i, k;
    char resources[1300], hx[17];
    double t_begin;
    uint64_t h = 1469598103934665603ull;
    size_t m;
    for (i = 0; i < n_inst; i++) {
        snprintf(resources, sizeof resources, "file:///%s/resources", fs[i].dir);
        fs[i].c = fs[i].instantiate(fs[i].name, fmi2CoSimulation, fs[i].guid, resources, &cb, fmi2False, fmi2False);
        if (!fs[i].c) return fprintf(stderr, "%s: fmi2Instantiate returned NULL\n", fs[i].name), 1;
        CHECK(fs[i].setup(fs[i].c, fmi2False, 0.0, start, fmi2True, stop), "fmi2SetupExperiment");
        CHECK(fs[i].enter(fs[i].c), "fmi2EnterInitializationMode");
    }
    for (k = 0; k < n_conn; k++) {      /* initial values, as the master propagates them */
        double v;
        CHECK(fs[cs[k].src].get_real(fs[cs[k].src].c, &cs[k].src_vr, 1, &v), "fmi2GetReal");
        CHECK(fs[cs[k].dst].set_real(fs[cs[k].dst].c, &cs[k].dst_vr, 1, &v), "fmi2SetReal");
    }
    for (i = 0; i < n_inst; i++) CHECK(fs[i].exit_init(fs[i].c), "fmi2ExitInitializationMode");
    t_begin = now_s();
    for (n = 0; n <= n_steps; n++) {
        if (n > 0) {
            double t = start + (double)(n - 1) * step;
            for (i = 0; i < n_inst; i++) CHECK(fs[i].do_step(fs[i].c, t, step, fmi2True), "fmi2DoStep");
        }
        for (k = 0; k < n_conn; k++) {
            double v;
            CHECK(fs[cs[k].src].get_real(fs[cs[k].src].c, &cs[k].src_vr, 1, &v), "fmi2GetReal");
            CHECK(fs[cs[k].dst].set_real(fs[cs[k].dst].c, &cs[k].dst_vr, 1, &v), "fmi2SetReal");
        }
        m = 0;
        if (no_record && n < n_steps) continue;
        for (i = 0; i < n_inst; i++) {
            CHECK(fs[i].get_real(fs[i].c, fs[i].out_vr, fs[i].n_out, record + m), "fmi2GetReal");
            m += fs[i].n_out;
        }
        for (k = 0; k < (int)m; k++) {
            if (!isfinite(record[k])) return fprintf(stderr, "recorded value %d not finite at step %ld\n", k, n), 1;
            h = fnv(h, record[k]);
        }
        if (trace) {
            printf("%ld", n);
            for (k = 0; k < (int)m; k++) hex64(bits(record[k]), hx), printf(" %s", hx);
            printf("\n");
        }
    }
    *loop_s = now_s() - t_begin;
    n = n_steps;
    for (i = 0; i < n_inst; i++) {
        CHECK(fs[i].terminate(fs[i].c), "fmi2Terminate");
        fs[i].free_instance(fs[i].c);
    }
    *hash = h;
    *n_rec = m;
    return errors_logged ? 1 : 0;
}

int main(int argc, char **argv) {
    static fmu fs[MAX_INST];
    connection cs[MAX_CONN];
    int n_inst = 0, n_conn = 0, trace = 0, no_record = 0, repeat = 1, a, r, n_num = 0;
    double nums[2] = {0, 0}, start, stop, step, best = 1e300;
    uint64_t hash = 0;
    size_t n_rec = 0, k;
    char hx[17];
    for (a = 1; a < argc; a++) {
        const char *eq = strchr(argv[a], '=');
        if (strcmp(argv[a], "-trace") == 0) {
            trace = 1;
        } else if (strcmp(argv[a], "-norecord") == 0) {
            no_record = 1;
        } else if (strcmp(argv[a], "-repeat") == 0 && a + 1 < argc) {
            repeat = atoi(argv[++a]);
        } else if (eq && !strchr(argv[a], '.') ) {
            fmu *f = &fs[n_inst];
            if (n_inst == MAX_INST) return fprintf(stderr, "too many instances\n"), 2;
            snprintf(f->name, sizeof f->name, "%.*s", (int)(eq - argv[a]), argv[a]);
            snprintf(f->dir, sizeof f->dir, "%s", eq + 1);
            if (read_fmu(f)) return 1;
            n_inst++;
        } else if (eq && strchr(argv[a], '.') < eq && !strchr(argv[a], '/') && !strchr(argv[a], '\\')) {
            char src[256];
            const char *sv, *dv;
            connection *c = &cs[n_conn];
            if (n_conn == MAX_CONN) return fprintf(stderr, "too many connections\n"), 2;
            snprintf(src, sizeof src, "%.*s", (int)(eq - argv[a]), argv[a]);
            c->src = find_inst(fs, n_inst, src, &sv);
            c->dst = find_inst(fs, n_inst, eq + 1, &dv);
            if (c->src < 0 || c->dst < 0) return fprintf(stderr, "connection %s: unknown instance\n", argv[a]), 2;
            if (find_var(&fs[c->src], sv, &c->src_vr) || find_var(&fs[c->dst], dv, &c->dst_vr)) return 2;
            n_conn++;
        } else if (eq) {           /* NAME=DIR with a dot in the folder name */
            fmu *f = &fs[n_inst];
            snprintf(f->name, sizeof f->name, "%.*s", (int)(eq - argv[a]), argv[a]);
            snprintf(f->dir, sizeof f->dir, "%s", eq + 1);
            if (read_fmu(f)) return 1;
            n_inst++;
        } else if (n_num < 2) {
            nums[n_num++] = atof(argv[a]);
        } else {
            return fprintf(stderr, "unexpected argument %s\n", argv[a]), 2;
        }
    }
    if (n_inst == 0) return fprintf(stderr, "usage: %s [-trace] [-repeat R] NAME=DIR ... [SRC.VAR=DST.VAR ...] [STOP STEP]\n", argv[0]), 2;
    start = fs[0].start, stop = fs[0].stop, step = fs[0].step;
    if (n_num == 2) stop = nums[0], step = nums[1];
    else if (n_inst > 1 || !fs[0].has_default) return fprintf(stderr, "STOP STEP needed\n"), 2;
    for (r = 0; r < repeat; r++) {
        uint64_t h;
        double s;
        if (run(fs, n_inst, cs, n_conn, start, stop, step, trace && r == 0, no_record, &h, &s, &n_rec)) return 1;
        if (r > 0 && h != hash) return fprintf(stderr, "repeat %d gave another hash\n", r), 1;
        hash = h;
        if (s < best) best = s;
    }
    hex64(hash, hx);
    printf("outputs %u steps %ld fnv1a %s\nlast", (unsigned)n_rec, lround((stop - start) / step), hx);
    for (k = 0; k < n_rec; k++) hex64(bits(record[k]), hx), printf(" %s", hx);
    printf("\nns_per_fmu_step %.1f\n", 1e9 * best / ((double)lround((stop - start) / step) * n_inst));
    return 0;
}
