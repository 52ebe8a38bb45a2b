/*
 * Windows probe of an FMU's win64 binary (run under Wine here):
 *
 *   fmi2_probe_win.exe <binary.dll> <guid> <resourceURI>
 *
 * Loads the DLL, prints fmi2GetVersion and fmi2GetTypesPlatform, calls fmi2Instantiate with a logger
 * that prints every message, and prints whether it returned NULL. Exit code 0 when every symbol was
 * found, 1 otherwise.
 *
 * Build: python -m ziglang cc -target x86_64-windows-gnu -I<fmpy>/c-code -o fmi2_probe_win.exe fmi2_probe_win.c
 */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <windows.h>

#include "fmi2Functions.h"

static void logger(fmi2ComponentEnvironment env, fmi2String instance, fmi2Status status,
                   fmi2String category, fmi2String message, ...) {
    (void)env;
    char buf[16384];
    va_list ap;
    va_start(ap, message);
    vsnprintf(buf, sizeof buf, message ? message : "", ap);
    va_end(ap);
    printf("LOG [%s][%d][%s] %s\n", instance ? instance : "?", (int)status, category ? category : "", buf);
}

int main(int argc, char **argv) {
    if (argc < 4) { fprintf(stderr, "usage: %s <binary.dll> <guid> <resourceURI>\n", argv[0]); return 2; }
    HMODULE lib = LoadLibraryA(argv[1]);
    if (!lib) { printf("LoadLibrary failed: error %lu\n", (unsigned long)GetLastError()); return 1; }
    fmi2GetVersionTYPE *version = (fmi2GetVersionTYPE *)(void *)GetProcAddress(lib, "fmi2GetVersion");
    fmi2GetTypesPlatformTYPE *platform = (fmi2GetTypesPlatformTYPE *)(void *)GetProcAddress(lib, "fmi2GetTypesPlatform");
    fmi2InstantiateTYPE *instantiate = (fmi2InstantiateTYPE *)(void *)GetProcAddress(lib, "fmi2Instantiate");
    fmi2FreeInstanceTYPE *free_instance = (fmi2FreeInstanceTYPE *)(void *)GetProcAddress(lib, "fmi2FreeInstance");
    if (!version || !platform || !instantiate || !free_instance) { printf("missing symbols\n"); return 1; }
    printf("fmi2GetVersion=%s\n", version());
    printf("fmi2GetTypesPlatform=%s\n", platform());
    fflush(stdout);
    fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
    fmi2Component c = instantiate("probe", fmi2CoSimulation, argv[2], argv[3], &cb, fmi2False, fmi2True);
    printf("fmi2Instantiate=%s\n", c ? "instance" : "NULL");
    if (c) free_instance(c);
    FreeLibrary(lib);
    return 0;
}
