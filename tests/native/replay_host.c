/*
 * Replays FMI 2.0 co-simulation call sequences on one FMU binary (Linux: dlopen; Windows: LoadLibrary)
 * and prints every status, output bit and logged message, for comparing a win64 binary under Wine with
 * the Python FMU of the same spec (tests/test_native_wine.py; the sequences are those of
 * tests/differential.py's run()).
 *
 *   replay_host BINARY GUID RESOURCE_URI < SCRIPT
 *
 * SCRIPT, one call per line (values as 16-hex-digit IEEE bit patterns, so both C runtimes read and print
 * the same bits):
 *   case NAME                   fmi2Instantiate(NAME, co-simulation, logging on): "instantiated"; t = 0
 *   init N VR HEX ... (N pairs) fmi2SetupExperiment(t0 = 0), fmi2SetReal of the N parameters if N > 0,
 *                               fmi2Enter/ExitInitializationMode: prints "init S" (the worst status)
 *   set N VR HEX ...            fmi2SetReal: "set S"
 *   get N VR ...                fmi2GetReal: "get S HEX ..." (the values only when S is fmi2OK)
 *   step HEX                    fmi2DoStep(t, h, true), then t = t + h if fmi2OK: "step S"
 *   save                        fmi2GetFMUstate: "save S"; when fmi2OK it replaces the saved state (and t)
 *   restore                     with a saved state: fmi2SetFMUstate, t = the saved t: "restore S"
 *   end                         fmi2FreeFMUstate, fmi2FreeInstance: "end"
 * A message logged by the FMU: "msg S TEXT" (newlines in TEXT as \n). Exit 0 unless the script or the
 * binary is unusable.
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

#include "fmi2Functions.h"

#define MAX_VALUES 256

static void logger(fmi2ComponentEnvironment env, fmi2String instance, fmi2Status status, fmi2String category,
                   fmi2String message, ...) {
    char buf[8192];
    const char *p;
    va_list ap;
    (void)env, (void)instance, (void)category;
    va_start(ap, message);
    vsnprintf(buf, sizeof buf, message ? message : "", ap);
    va_end(ap);
    printf("msg %d ", (int)status);
    for (p = buf; *p; p++) {
        if (*p == '\n') fputs("\\n", stdout);
        else if (*p == '\\') fputs("\\\\", stdout);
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

static fmi2Status worst(fmi2Status a, fmi2Status b) { return a > b ? a : b; }

/* the next whitespace-separated word of the line (NULL at its end) */
static char *word(char **at) {
    char *w;
    while (**at == ' ') (*at)++;
    if (!**at) return NULL;
    w = *at;
    while (**at && **at != ' ') (*at)++;
    if (**at) *(*at)++ = 0;
    return w;
}

static int read_values(char **at, int with_values, fmi2ValueReference *vr, fmi2Real *x) {
    char *w = word(at);
    int n = w ? atoi(w) : -1, i;
    if (n < 0 || n > MAX_VALUES) return -1;
    for (i = 0; i < n; i++) {
        char *v = word(at), *b = with_values ? word(at) : "0";
        if (!v || !b) return -1;
        vr[i] = (fmi2ValueReference)strtoul(v, NULL, 10);
        x[i] = from_bits(b);
    }
    return n;
}

#define LOAD(name) \
    fmi2##name##TYPE *name = (fmi2##name##TYPE *)symbol(lib, "fmi2" #name); \
    if (!name) { fprintf(stderr, "fmi2" #name " not exported\n"); return 2; }

int main(int argc, char **argv) {
    static char line[1 << 16];
    fmi2ValueReference vr[MAX_VALUES];
    fmi2Real x[MAX_VALUES];
    fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
    fmi2Component c = NULL;
    fmi2FMUstate saved = NULL;
    double t = 0.0, saved_t = 0.0;
    void *lib;
    if (argc != 4) {
        fprintf(stderr, "usage: replay_host BINARY GUID RESOURCE_URI < SCRIPT\n");
        return 2;
    }
    lib = load_library(argv[1]);
    if (!lib) {
        fprintf(stderr, "cannot load %s\n", argv[1]);
        return 2;
    }
    {
        LOAD(Instantiate) LOAD(FreeInstance) LOAD(SetupExperiment) LOAD(EnterInitializationMode)
        LOAD(ExitInitializationMode) LOAD(SetReal) LOAD(GetReal) LOAD(DoStep) LOAD(GetFMUstate)
        LOAD(SetFMUstate) LOAD(FreeFMUstate)
        while (fgets(line, sizeof line, stdin)) {
            char *at = line, *op;
            int n;
            line[strcspn(line, "\r\n")] = 0;
            op = word(&at);
            if (!op) continue;
            if (!strcmp(op, "case")) {
                char *name = word(&at);
                c = Instantiate(name ? name : "inst", fmi2CoSimulation, argv[2], argv[3], &cb, fmi2False, fmi2True);
                if (!c) { fprintf(stderr, "fmi2Instantiate returned NULL\n"); return 2; }
                printf("instantiated\n");
                t = 0.0;
            } else if (!c) {
                fprintf(stderr, "'%s' before 'case'\n", op);
                return 2;
            } else if (!strcmp(op, "init")) {
                fmi2Status s = SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0);
                if ((n = read_values(&at, 1, vr, x)) < 0) return 2;
                if (n > 0) s = worst(s, SetReal(c, vr, (size_t)n, x));
                s = worst(s, EnterInitializationMode(c));
                s = worst(s, ExitInitializationMode(c));
                printf("init %d\n", (int)s);
            } else if (!strcmp(op, "set")) {
                if ((n = read_values(&at, 1, vr, x)) < 0) return 2;
                printf("set %d\n", (int)SetReal(c, vr, (size_t)n, x));
            } else if (!strcmp(op, "get")) {
                fmi2Status s;
                int i;
                if ((n = read_values(&at, 0, vr, x)) < 0) return 2;
                s = GetReal(c, vr, (size_t)n, x);
                printf("get %d", (int)s);
                if (s == fmi2OK)
                    for (i = 0; i < n; i++) print_bits(x[i]);
                putchar('\n');
            } else if (!strcmp(op, "step")) {
                char *h = word(&at);
                double step;
                if (!h) return 2;
                fmi2Status st;
                step = from_bits(h);
                st = DoStep(c, t, step, fmi2True);
                printf("step %d\n", (int)st);
                if (st == fmi2OK) t = t + step;
            } else if (!strcmp(op, "save")) {
                fmi2FMUstate s = NULL;
                fmi2Status st = GetFMUstate(c, &s);
                printf("save %d\n", (int)st);
                if (st == fmi2OK) {
                    if (saved) FreeFMUstate(c, &saved);
                    saved = s;
                    saved_t = t;
                }
            } else if (!strcmp(op, "restore")) {
                if (saved) {
                    printf("restore %d\n", (int)SetFMUstate(c, saved));
                    t = saved_t;
                }
            } else if (!strcmp(op, "end")) {
                if (saved) FreeFMUstate(c, &saved);
                saved = NULL;
                FreeInstance(c);
                c = NULL;
                printf("end\n");
            } else {
                fprintf(stderr, "unknown call '%s'\n", op);
                return 2;
            }
        }
    }
    fflush(stdout);
    return 0;
}
