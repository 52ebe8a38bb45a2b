/*
 * Finding and starting a Python runtime where the FMU runs (pyfmu_discovery.h). The order: the host's
 * interpreter, FMIKIT_PYTHON, resources/fmikit/python.txt, python3/python on PATH, then (Windows) the py
 * launcher and the registry or (macOS) the framework locations. An interpreter is asked for its libpython
 * and home (a short run of it); a libpython's home is the folder above it holding its standard library.
 * A libpython loaded here is loaded globally, started isolated (environment ignored, no site, that home)
 * and its GIL released; the interpreter is never finalized. Nothing of the build machine is consulted.
 */
#define _GNU_SOURCE
#include "pyfmu_discovery.h"

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "pyfmu_cpython.h"
#include "pyfmu_files.h"
#include "pyfmu_slave.h"

#ifdef _WIN32
#include <windows.h>
#else
#include <dlfcn.h>
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>
#ifdef __APPLE__
#include <crt_externs.h>
#define ENVIRON (*_NSGetEnviron())   /* a dylib has no direct access to environ */
#else
extern char **environ;
#define ENVIRON environ
#endif
#endif

#ifdef _WIN32
#define LIB_EXT ".dll"
#elif defined(__APPLE__)
#define LIB_EXT ".dylib"
#else
#define LIB_EXT ".so"
#endif

/* An interpreter asked for its libpython must answer within this time: a cold start on a loaded machine
 * takes a few seconds, a hung or interactive program never answers. */
#define PROBE_TIMEOUT_MS 20000

static int looks_like_library(const char *path) {
    const char *b = pf_basename(path);
#ifdef _WIN32
    size_t n = strlen(b);
    return n > 4 && _stricmp(b + n - 4, ".dll") == 0;
#else
    /* macOS frameworks: Python.framework/Versions/3.X/Python, the Command Line Tools' Python3 */
    return strncmp(b, "libpython", 9) == 0 || strstr(b, LIB_EXT) != NULL || strcmp(b, "Python") == 0 ||
           strcmp(b, "Python3") == 0;
#endif
}

/* path -> its parent folder, in place; 0 when it has none (a root or a bare name). */
static int parent_dir(char *path) {
    char *a = strrchr(path, '/');
#ifdef _WIN32
    char *b = strrchr(path, '\\');
    if (b > a) a = b;
    if (a == path + 2 && path[1] == ':') {   /* C:\x -> C:\ */
        if (!path[3]) return 0;
        path[3] = 0;
        return 1;
    }
#endif
    if (!a) return 0;
    if (a == path) {   /* /usr -> / */
        if (!path[1]) return 0;
        path[1] = 0;
        return 1;
    }
    *a = 0;
    return 1;
}

/* Does `home` hold the standard library of Python major.minor where CPython looks for it? POSIX:
 * <home>/lib/python3.X or, where the platform library folder is lib64 (Fedora, SUSE), <home>/lib64/python3.X;
 * Windows: <home>\Lib or the embeddable distribution's <home>\python3X.zip. */
static int stdlib_at(const char *home, int major, int minor) {
    char probe[PATH_MAX_LEN], rel[64];
#ifdef _WIN32
    pf_join(probe, sizeof probe, home, "Lib\\encodings\\__init__.py");
    if (pf_is_file(probe)) return 1;
    snprintf(rel, sizeof rel, "python%d%d.zip", major, minor);
    pf_join(probe, sizeof probe, home, rel);
    return pf_is_file(probe);
#else
    static const char *libdirs[] = {"lib", "lib64", NULL};
    for (int i = 0; libdirs[i]; i++) {
        snprintf(rel, sizeof rel, "%s/python%d.%d/encodings/__init__.py", libdirs[i], major, minor);
        pf_join(probe, sizeof probe, home, rel);
        if (pf_is_file(probe)) return 1;
    }
    return 0;
#endif
}

/* Where stdlib_at looks, for messages. */
static const char *stdlib_form(char *buf, size_t size, int major, int minor) {
#ifdef _WIN32
    snprintf(buf, size, "Lib\\encodings or python%d%d.zip", major, minor);
#else
    snprintf(buf, size, "lib/python%d.%d/encodings or lib64/python%d.%d/encodings", major, minor, major, minor);
#endif
    return buf;
}

/* The file the loader mapped for library handle h, symlinks resolved (POSIX). */
static int library_file(void *h, char *out, size_t size) {
#ifdef _WIN32
    wchar_t w[PATH_MAX_LEN];
    DWORD n = GetModuleFileNameW((HMODULE)h, w, PATH_MAX_LEN);
    if (n == 0 || n >= PATH_MAX_LEN) return 0;
    return WideCharToMultiByte(CP_UTF8, 0, w, -1, out, (int)size, NULL, NULL) > 0;
#else
    void *sym = dlsym(h, "Py_GetVersion");
    Dl_info info;
    if (!sym || !dladdr(sym, &info) || !info.dli_fname) return 0;
    char real[PATH_MAX];
    snprintf(out, size, "%s", realpath(info.dli_fname, real) ? real : info.dli_fname);
    return 1;
#endif
}

/* The home of the libpython loaded as `h` (version major.minor), asked of the library itself: the nearest
 * folder at or above the file the loader mapped (then above the path as named) that holds that version's
 * standard library, as CPython's own path calculation searches upwards for it. This covers every layout:
 * <prefix>/lib/, Debian's and Ubuntu's <prefix>/lib/<triplet>/, lib64/, macOS frameworks
 * (<prefix>/Python), Windows (the DLL in the home). */
static int home_of_library(void *h, const char *named, int major, int minor, char *home, size_t home_size,
                           char *why, size_t why_size) {
    char starts[2][PATH_MAX_LEN];
    int n = library_file(h, starts[0], PATH_MAX_LEN) ? 1 : 0;
    snprintf(starts[n], PATH_MAX_LEN, "%s", named);
    if (n == 0 || strcmp(starts[0], starts[1]) != 0) n++;
    for (int i = 0; i < n; i++) {
        char dir[PATH_MAX_LEN];
        snprintf(dir, sizeof dir, "%s", starts[i]);
        while (parent_dir(dir)) {
            if (stdlib_at(dir, major, minor)) { snprintf(home, home_size, "%s", dir); return 1; }
        }
    }
    char form[96];
    snprintf(why, why_size, "no standard library of Python %d.%d in the folder of %s or above it (looked for %s)",
             major, minor, starts[0], stdlib_form(form, sizeof form, major, minor));
    return 0;
}

#ifndef _WIN32
static void *open_library(const char *path, char *why, size_t why_size) {
    void *h = dlopen(path, RTLD_NOW | RTLD_GLOBAL);
    if (!h) snprintf(why, why_size, "cannot load it: %s", dlerror());
    return h;
}
static void close_library(void *h) { dlclose(h); }
#else
static void *open_library(const char *path, char *why, size_t why_size) {
    wchar_t *w = pf_widen(path);
    HMODULE h = w ? LoadLibraryExW(w, NULL, LOAD_WITH_ALTERED_SEARCH_PATH) : NULL;
    free(w);
    if (!h) snprintf(why, why_size, "cannot load it (Windows error %lu)", (unsigned long)GetLastError());
    return (void *)h;
}
static void close_library(void *h) { FreeLibrary((HMODULE)h); }
#endif

/* Python >= 3.14: started through the PyInitConfig API, which reports errors instead of aborting.
 * -1: the library has no such API; 0 with the reason (the library stays loaded: it may hold state). */
static int start_configured(void *h, const char *home, const char *exe, char *why, size_t why_size) {
    void *(*ic_create)(void) = (void *(*)(void))pf_lib_sym(h, "PyInitConfig_Create");
    int (*ic_set_int)(void *, const char *, int64_t) = (int (*)(void *, const char *, int64_t))pf_lib_sym(h, "PyInitConfig_SetInt");
    int (*ic_set_str)(void *, const char *, const char *) = (int (*)(void *, const char *, const char *))pf_lib_sym(h, "PyInitConfig_SetStr");
    int (*ic_init)(void *) = (int (*)(void *))pf_lib_sym(h, "Py_InitializeFromInitConfig");
    int (*ic_get_error)(void *, const char **) = (int (*)(void *, const char **))pf_lib_sym(h, "PyInitConfig_GetError");
    void (*ic_free)(void *) = (void (*)(void *))pf_lib_sym(h, "PyInitConfig_Free");
    if (!(ic_create && ic_set_int && ic_set_str && ic_init && ic_free)) return -1;
    void *cfg = ic_create();
    int bad = !cfg;
    if (!bad) {
        bad = ic_set_int(cfg, "isolated", 1) || ic_set_int(cfg, "use_environment", 0) ||
              ic_set_int(cfg, "utf8_mode", 1) ||
              ic_set_int(cfg, "site_import", 0) || ic_set_int(cfg, "write_bytecode", 0) ||
              ic_set_int(cfg, "install_signal_handlers", 0) || ic_set_str(cfg, "home", home) ||
              (exe && exe[0] && ic_set_str(cfg, "executable", exe)) || ic_init(cfg);
        if (bad) {
            const char *err = NULL;
            if (ic_get_error) ic_get_error(cfg, &err);
            snprintf(why, why_size, "the interpreter did not start: %s", err ? err : "unknown error");
        }
        ic_free(cfg);
    } else {
        snprintf(why, why_size, "PyInitConfig_Create failed");
    }
    return !bad;
}

/* Python 3.8-3.13: started with the legacy configuration, global flags read by Py_InitializeEx. 0 with the
 * reason (the library closed). */
static int start_legacy(void *h, const char *lib, const char *home, const char *exe, void (*init_ex)(int),
                        char *why, size_t why_size) {
    wchar_t *(*decode)(const char *, size_t *) = (wchar_t *(*)(const char *, size_t *))pf_lib_sym(h, "Py_DecodeLocale");
    if (!decode) { snprintf(why, why_size, "%s lacks Py_DecodeLocale", lib); close_library(h); return 0; }
    static const char *flags[] = {"Py_IsolatedFlag", "Py_IgnoreEnvironmentFlag", "Py_NoSiteFlag",
                                  "Py_NoUserSiteDirectory", "Py_DontWriteBytecodeFlag", "Py_UTF8Mode", NULL};
    for (int i = 0; flags[i]; i++) {
        int *flag = (int *)pf_lib_sym(h, flags[i]);
        if (flag) *flag = 1;
    }
    void (*set_home)(const wchar_t *) = (void (*)(const wchar_t *))pf_lib_sym(h, "Py_SetPythonHome");
    void (*set_name)(const wchar_t *) = (void (*)(const wchar_t *))pf_lib_sym(h, "Py_SetProgramName");
    if (!set_home) { snprintf(why, why_size, "%s lacks Py_SetPythonHome", lib); close_library(h); return 0; }
    /* the decoded strings are allocated by Python and kept for its lifetime (never freed) */
    wchar_t *whome = decode(home, NULL);
    if (!whome) { snprintf(why, why_size, "cannot decode the home path %s", home); close_library(h); return 0; }
    set_home(whome);
    if (set_name && exe && exe[0]) {
        wchar_t *wexe = decode(exe, NULL);
        if (wexe) set_name(wexe);
    }
    init_ex(0);   /* 0: leave the host's signal handlers alone */
    return 1;
}

/* Load libpython `lib`, start it isolated with home `home_hint` (NULL or "": the library's own, see
 * home_of_library), release the GIL. The home used goes to `home`. */
static int start_runtime(const char *lib, const char *home_hint, const char *exe, char *home, size_t home_size,
                         char *why, size_t why_size) {
    void *h = open_library(lib, why, why_size);
    if (!h) return 0;
    const char *(*get_version)(void) = (const char *(*)(void))pf_lib_sym(h, "Py_GetVersion");
    int (*is_init)(void) = (int (*)(void))pf_lib_sym(h, "Py_IsInitialized");
    int major = 0, minor = 0;
    if (!get_version || !is_init || sscanf(get_version(), "%d.%d", &major, &minor) != 2) {
        snprintf(why, why_size, "%s is not a Python runtime library", lib);
        close_library(h);
        return 0;
    }
    if (major != 3 || minor < 8) {
        snprintf(why, why_size, "Python %d.%d is too old (3.8 or newer is needed)", major, minor);
        close_library(h);
        return 0;
    }
    if (is_init()) {   /* already running in this process (e.g. started by another FMU binary) */
        if (!pf_bind_api(h, why, why_size)) { close_library(h); return 0; }
        py.ok = 1;
        return pf_bind_helpers(why, why_size);
    }
    /* starting an interpreter without its standard library aborts the process: check first */
    if (home_hint && home_hint[0]) {
        if (!stdlib_at(home_hint, major, minor)) {
            char form[96];
            snprintf(why, why_size, "no standard library of Python %d.%d under %s (looked for %s)",
                     major, minor, home_hint, stdlib_form(form, sizeof form, major, minor));
            close_library(h);
            return 0;
        }
        snprintf(home, home_size, "%s", home_hint);
    } else if (!home_of_library(h, lib, major, minor, home, home_size, why, why_size)) {
        close_library(h);
        return 0;
    }
    void (*init_ex)(int) = (void (*)(int))pf_lib_sym(h, "Py_InitializeEx");
    void *(*save_thread)(void) = (void *(*)(void))pf_lib_sym(h, "PyEval_SaveThread");
    if (!init_ex || !save_thread) {
        snprintf(why, why_size, "%s lacks Py_InitializeEx/PyEval_SaveThread", lib);
        close_library(h);
        return 0;
    }
    int started = start_configured(h, home, exe, why, why_size);
    if (started < 0) started = start_legacy(h, lib, home, exe, init_ex, why, why_size);
    if (!started) return 0;
    if (!is_init()) { snprintf(why, why_size, "the interpreter did not start"); return 0; }
    save_thread();   /* release the GIL: every call takes it with PyGILState_Ensure */
    if (!pf_bind_api(h, why, why_size)) return 0;
    py.ok = 1;
    return pf_bind_helpers(why, why_size);
}

/* One libpython, as found by `label` (what was named there: `named`), with an optional home. */
static int try_library(const char *label, const char *named, const char *lib, const char *home_hint,
                       const char *exe, char *tried, size_t tried_size) {
    char home[PATH_MAX_LEN] = "", why[2 * PATH_MAX_LEN + 512] = "";
    if (!pf_is_file(lib)) {
        if (strcmp(named, lib) == 0) pf_appendf(tried, tried_size, "\n  %s: %s: no such file", label, lib);
        else pf_appendf(tried, tried_size, "\n  %s: %s: its libpython %s is missing", label, named, lib);
        return 0;
    }
    if (!start_runtime(lib, home_hint, exe, home, sizeof home, why, sizeof why)) {
        if (strcmp(named, lib) == 0) pf_appendf(tried, tried_size, "\n  %s: %s: %s", label, lib, why);
        else pf_appendf(tried, tried_size, "\n  %s: %s (libpython %s): %s", label, named, lib, why);
        py.ok = 0;
        return 0;
    }
    snprintf(py_origin, PY_ORIGIN_LEN, "%s: %s", label, lib);
    return 1;
}

/* ---- asking an interpreter for its libpython --------------------------------------------------- */

/* Run with -E -s -S (no environment, no site): prints version=3.X first (Python 2 parses it too, so an old
 * interpreter is named as such), then its home (sys.base_prefix, a venv's base), executable and shared
 * libpython ('' when it has none): LIBDIR/INSTSONAME or LDLIBRARY, a framework's Python, Windows'
 * python3X.dll. Paths as bytes (os.fsencode: the file system's bytes, UTF-8 on Windows). No double quote
 * (a Windows command line argument), one line. */
static const char PROBE_CODE[] =
    "import os,sys;v=sys.version_info[:2];sys.stdout.write('version=%d.%d\\n'%v);sys.stdout.flush();"
    "sys.exit(0) if v<(3,8) else 0;import sysconfig;g=sysconfig.get_config_var;h=sys.base_prefix;"
    "L=[os.path.join(h,'python%d%d.dll'%v)] if os.name=='nt' else "
    "[os.path.join(g('LIBDIR') or '',x) for x in (g('INSTSONAME'),g('LDLIBRARY')) if x and not x.endswith('.a')];"
    "L+=[os.path.join(g('PYTHONFRAMEWORKPREFIX') or '',g('PYTHONFRAMEWORKDIR') or '','Versions','%d.%d'%v,"
    "g('PYTHONFRAMEWORK'))] if g('PYTHONFRAMEWORK') else [];L=[x for x in L if os.path.isfile(x)]+[''];"
    "o=sys.stdout.buffer;[o.write(k+b'='+os.fsencode(x)+b'\\n') for k,x in "
    "((b'home',h),(b'executable',sys.executable),(b'libpython',L[0]))];o.flush()";

#ifndef _WIN32
/* argv[0] (a path) run with stdin and stderr on /dev/null; its stdout (at most size - 1 bytes) into out.
 * 0 with a reason when it cannot start, gives no answer within PROBE_TIMEOUT_MS, or fails. */
static int run_probe(char *const argv[], char *out, size_t size, char *why, size_t why_size) {
    int fd[2];
    out[0] = 0;
    if (pipe(fd) != 0) { snprintf(why, why_size, "cannot run it: pipe: %s", strerror(errno)); return 0; }
    fcntl(fd[0], F_SETFD, FD_CLOEXEC);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_adddup2(&fa, fd[1], 1);
    posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", O_WRONLY, 0);
    if (fd[1] > 2) posix_spawn_file_actions_addclose(&fa, fd[1]);
    pid_t pid;
    int rc = posix_spawn(&pid, argv[0], &fa, NULL, argv, ENVIRON);
    posix_spawn_file_actions_destroy(&fa);
    close(fd[1]);
    if (rc != 0) { close(fd[0]); snprintf(why, why_size, "cannot run it: %s", strerror(rc)); return 0; }
    size_t n = 0;
    int timed_out = 0;
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    for (;;) {
        clock_gettime(CLOCK_MONOTONIC, &t1);
        long left = PROBE_TIMEOUT_MS - (long)((t1.tv_sec - t0.tv_sec) * 1000 + (t1.tv_nsec - t0.tv_nsec) / 1000000);
        if (left <= 0) { timed_out = 1; break; }
        struct pollfd p = {fd[0], POLLIN, 0};
        int r = poll(&p, 1, (int)left);
        if (r < 0 && errno == EINTR) continue;
        if (r < 0) break;
        if (r == 0) { timed_out = 1; break; }
        char buf[1024];
        ssize_t got = read(fd[0], buf, sizeof buf);
        if (got < 0 && errno == EINTR) continue;
        if (got <= 0) break;
        size_t take = (size_t)got < size - 1 - n ? (size_t)got : size - 1 - n;
        memcpy(out + n, buf, take);
        n += take;
    }
    out[n] = 0;
    close(fd[0]);
    if (timed_out) kill(pid, SIGKILL);
    int status = 0;
    pid_t w;
    do w = waitpid(pid, &status, 0); while (w < 0 && errno == EINTR);
    if (timed_out) { snprintf(why, why_size, "gave no answer within %d s", PROBE_TIMEOUT_MS / 1000); return 0; }
    /* w != pid: the host reaps its children itself (SIGCHLD ignored); the answer decides */
    if (w == pid && !(WIFEXITED(status) && WEXITSTATUS(status) == 0)) {
        if (WIFEXITED(status)) snprintf(why, why_size, "exited with status %d", WEXITSTATUS(status));
        else snprintf(why, why_size, "was killed by signal %d", WTERMSIG(status));
        return 0;
    }
    return 1;
}
#else
/* The command line run with stdin and stderr on NUL, no window; its stdout into out (as run_probe). */
static int run_probe_cmd(const char *cmdline, char *out, size_t size, char *why, size_t why_size) {
    out[0] = 0;
    SECURITY_ATTRIBUTES sa = {sizeof sa, NULL, TRUE};
    HANDLE rd, wr;
    /* the pipe holds the whole answer: the interpreter never waits on a full pipe */
    if (!CreatePipe(&rd, &wr, &sa, 1 << 16)) {
        snprintf(why, why_size, "cannot run it: CreatePipe (Windows error %lu)", (unsigned long)GetLastError());
        return 0;
    }
    SetHandleInformation(rd, HANDLE_FLAG_INHERIT, 0);
    HANDLE nul = CreateFileW(L"NUL", GENERIC_READ | GENERIC_WRITE, FILE_SHARE_READ | FILE_SHARE_WRITE, &sa,
                             OPEN_EXISTING, 0, NULL);
    STARTUPINFOW si;
    memset(&si, 0, sizeof si);
    si.cb = sizeof si;
    si.dwFlags = STARTF_USESTDHANDLES;
    si.hStdInput = nul;
    si.hStdOutput = wr;
    si.hStdError = nul;
    PROCESS_INFORMATION pi;
    wchar_t *cl = pf_widen(cmdline);
    BOOL started = cl && CreateProcessW(NULL, cl, NULL, NULL, TRUE, CREATE_NO_WINDOW, NULL, NULL, &si, &pi);
    DWORD err = GetLastError();
    free(cl);
    CloseHandle(wr);
    if (nul != INVALID_HANDLE_VALUE) CloseHandle(nul);
    if (!started) {
        CloseHandle(rd);
        snprintf(why, why_size, "cannot run it (Windows error %lu)", (unsigned long)err);
        return 0;
    }
    int timed_out = WaitForSingleObject(pi.hProcess, PROBE_TIMEOUT_MS) != WAIT_OBJECT_0;
    if (timed_out) {
        TerminateProcess(pi.hProcess, 1);
        WaitForSingleObject(pi.hProcess, 5000);
    }
    size_t n = 0;
    DWORD got = 0, avail = 0;
    while (n < size - 1 && PeekNamedPipe(rd, NULL, 0, NULL, &avail, NULL) && avail > 0 &&
           ReadFile(rd, out + n, (DWORD)(size - 1 - n), &got, NULL) && got > 0)
        n += got;
    out[n] = 0;
    DWORD code = 1;
    GetExitCodeProcess(pi.hProcess, &code);
    CloseHandle(pi.hProcess);
    CloseHandle(pi.hThread);
    CloseHandle(rd);
    if (timed_out) { snprintf(why, why_size, "gave no answer within %d s", PROBE_TIMEOUT_MS / 1000); return 0; }
    if (code != 0) { snprintf(why, why_size, "exited with status %lu", (unsigned long)code); return 0; }
    return 1;
}
#endif

/* Ask an interpreter (`exe`, a path; on Windows `launcher` may be a command such as "py -3") for its
 * libpython, home and executable. 0 with a reason. */
static int ask_interpreter(const char *exe, const char *launcher, char *lib, size_t lib_size, char *home,
                           size_t home_size, char *real_exe, size_t exe_size, char *why, size_t why_size) {
    char answer[3 * PATH_MAX_LEN + 64], version[32] = "";
    int ran;
#ifdef _WIN32
    char *cmd = (char *)malloc(sizeof PROBE_CODE + PATH_MAX_LEN + 64);
    if (!cmd) { snprintf(why, why_size, "out of memory"); return 0; }
    if (launcher) snprintf(cmd, sizeof PROBE_CODE + PATH_MAX_LEN + 64, "%s -E -s -S -c \"%s\"", launcher, PROBE_CODE);
    else snprintf(cmd, sizeof PROBE_CODE + PATH_MAX_LEN + 64, "\"%s\" -E -s -S -c \"%s\"", exe, PROBE_CODE);
    ran = run_probe_cmd(cmd, answer, sizeof answer, why, why_size);
    free(cmd);
#else
    (void)launcher;
    if (!pf_is_file(exe)) { snprintf(why, why_size, "no such file"); return 0; }
    if (access(exe, X_OK) != 0) { snprintf(why, why_size, "not executable"); return 0; }
    char *argv[] = {(char *)exe, "-E", "-s", "-S", "-c", (char *)PROBE_CODE, NULL};
    ran = run_probe(argv, answer, sizeof answer, why, why_size);
#endif
    if (!ran) return 0;
    int major = 0, minor = 0;
    if (!pf_key_value(answer, "version", version, sizeof version) || sscanf(version, "%d.%d", &major, &minor) != 2) {
        snprintf(why, why_size, "gave no Python version (not a Python interpreter?)");
        return 0;
    }
    if (major != 3 || minor < 8) {
        snprintf(why, why_size, "Python %d.%d is too old (3.8 or newer is needed)", major, minor);
        return 0;
    }
    lib[0] = home[0] = real_exe[0] = 0;
    pf_key_value(answer, "home", home, home_size);
    pf_key_value(answer, "executable", real_exe, exe_size);
    if (!pf_key_value(answer, "libpython", lib, lib_size) || !lib[0]) {
        snprintf(why, why_size, "Python %d.%d without a shared libpython (one built without --enable-shared, or "
                 "its libpython package is not installed, cannot be embedded)", major, minor);
        return 0;
    }
    return 1;
}

/* A path named by FMIKIT_PYTHON or python.txt: a libpython, or an interpreter asked for its libpython. */
static int try_path(const char *label, const char *path, char *tried, size_t tried_size) {
    if (looks_like_library(path)) return try_library(label, path, path, NULL, NULL, tried, tried_size);
    char lib[PATH_MAX_LEN], home[PATH_MAX_LEN], exe[PATH_MAX_LEN], why[PATH_MAX_LEN + 512] = "";
    if (!ask_interpreter(path, NULL, lib, sizeof lib, home, sizeof home, exe, sizeof exe, why, sizeof why)) {
        pf_appendf(tried, tried_size, "\n  %s: %s: %s", label, path, why);
        return 0;
    }
    return try_library(label, path, lib, home, exe[0] ? exe : path, tried, tried_size);
}

/* python3, then python, in every folder of PATH (unset: the system's default search path). */
static int search_path(char *tried, size_t tried_size) {
#ifdef _WIN32
    static const char *names[] = {"python3.exe", "python.exe", NULL};
    const char list_sep = ';';
    wchar_t *wbuf = (wchar_t *)malloc(32768 * sizeof(wchar_t));   /* the limit of a variable's size */
    DWORD wn = wbuf ? GetEnvironmentVariableW(L"PATH", wbuf, 32768) : 0;
    char *path = NULL;
    if (wn > 0 && wn < 32768) {
        int bytes = WideCharToMultiByte(CP_UTF8, 0, wbuf, -1, NULL, 0, NULL, NULL);
        path = bytes > 0 ? (char *)malloc((size_t)bytes) : NULL;
        if (path) WideCharToMultiByte(CP_UTF8, 0, wbuf, -1, path, bytes, NULL, NULL);
    }
    free(wbuf);
    char shown[400];
    snprintf(shown, sizeof shown, "PATH=%.300s", path ? path : "(unset)");
#else
    static const char *names[] = {"python3", "python", NULL};
    const char list_sep = ':';
    const char *env = getenv("PATH");
    char *path = NULL;
    char shown[400];
    if (env) {
        path = strdup(env);
        snprintf(shown, sizeof shown, "PATH=%.300s", env);
    } else {
        size_t n = confstr(_CS_PATH, NULL, 0);
        path = n ? (char *)malloc(n) : NULL;
        if (path) confstr(_CS_PATH, path, n);
        snprintf(shown, sizeof shown, "PATH unset: the default %.100s", path ? path : "");
    }
#endif
    enum { MAX_SEEN = 16 };
    char (*seen)[PATH_MAX_LEN] = path ? (char (*)[PATH_MAX_LEN])malloc(MAX_SEEN * PATH_MAX_LEN) : NULL;
    if (!seen) {
        free(path);
        pf_appendf(tried, tried_size, "\n  python3/python on PATH: PATH unreadable");
        return 0;
    }
    int n_seen = 0, found = 0, ok = 0;
    for (int i = 0; names[i] && !ok; i++) {
        const char *p = path;
        while (p && !ok) {
            const char *e = strchr(p, list_sep);
            size_t len = e ? (size_t)(e - p) : strlen(p);
            char dir[PATH_MAX_LEN], exe[PATH_MAX_LEN];
            if (len > 0 && len < sizeof dir) {
                memcpy(dir, p, len);
                dir[len] = 0;
                pf_join(exe, sizeof exe, dir, names[i]);
                if (pf_is_file(exe)) {
                    char id[PATH_MAX_LEN];
#ifdef _WIN32
                    snprintf(id, sizeof id, "%s", exe);
#else
                    char real[PATH_MAX];
                    snprintf(id, sizeof id, "%s", realpath(exe, real) ? real : exe);
#endif
                    int dup = 0;
                    for (int k = 0; k < n_seen; k++) dup |= strcmp(seen[k], id) == 0;
                    if (!dup) {
                        if (n_seen < MAX_SEEN) snprintf(seen[n_seen++], PATH_MAX_LEN, "%s", id);
                        found++;
                        char label[64];
                        snprintf(label, sizeof label, "%.*s on PATH", (int)(strlen(names[i]) -
                                 (strstr(names[i], ".exe") ? 4 : 0)), names[i]);
                        ok = try_path(label, exe, tried, tried_size);
                    }
                }
            }
            p = e ? e + 1 : NULL;
        }
    }
    if (!found) pf_appendf(tried, tried_size, "\n  python3, python on PATH (%s): none found", shown);
    free(seen);
    free(path);
    return ok;
}

#ifdef _WIN32
/* The py launcher (installed with python.org's Python, in the Windows folder or the user's programs). */
static int py_launcher(char *tried, size_t tried_size) {
    char lib[PATH_MAX_LEN], home[PATH_MAX_LEN], exe[PATH_MAX_LEN], why[PATH_MAX_LEN + 512] = "";
    if (!ask_interpreter("py", "py -3", lib, sizeof lib, home, sizeof home, exe, sizeof exe, why, sizeof why)) {
        pf_appendf(tried, tried_size, "\n  the py launcher (py -3): %s", why);
        return 0;
    }
    return try_library("the py launcher (py -3)", exe[0] ? exe : "py -3", lib, home, exe, tried, tried_size);
}

typedef LONG (WINAPI *reg_open_t)(HKEY, LPCWSTR, DWORD, REGSAM, PHKEY);
typedef LONG (WINAPI *reg_enum_t)(HKEY, DWORD, LPWSTR, LPDWORD, LPDWORD, LPWSTR, LPDWORD, PFILETIME);
typedef LONG (WINAPI *reg_get_t)(HKEY, LPCWSTR, LPCWSTR, DWORD, LPDWORD, PVOID, LPDWORD);
typedef LONG (WINAPI *reg_close_t)(HKEY);

/* PEP 514: HKEY_CURRENT_USER, then HKEY_LOCAL_MACHINE, Software\Python\PythonCore\<3.X>\InstallPath, newest
 * first; 64-bit installs only (this binary is 64-bit). advapi32 is loaded here, not linked. */
static int registry(char *tried, size_t tried_size) {
    HMODULE adv = LoadLibraryW(L"advapi32.dll");
    reg_open_t reg_open = adv ? (reg_open_t)(void *)GetProcAddress(adv, "RegOpenKeyExW") : NULL;
    reg_enum_t reg_enum = adv ? (reg_enum_t)(void *)GetProcAddress(adv, "RegEnumKeyExW") : NULL;
    reg_get_t reg_get = adv ? (reg_get_t)(void *)GetProcAddress(adv, "RegGetValueW") : NULL;
    reg_close_t reg_close = adv ? (reg_close_t)(void *)GetProcAddress(adv, "RegCloseKey") : NULL;
    if (!reg_open || !reg_enum || !reg_get || !reg_close) {
        pf_appendf(tried, tried_size, "\n  the registry (PEP 514): advapi32 unavailable");
        return 0;
    }
    static const char *hive_names[] = {"HKEY_CURRENT_USER", "HKEY_LOCAL_MACHINE"};
    HKEY hives[] = {HKEY_CURRENT_USER, HKEY_LOCAL_MACHINE};
    int found = 0, ok = 0;
    for (int hv = 0; hv < 2 && !ok; hv++) {
        HKEY core;
        if (reg_open(hives[hv], L"Software\\Python\\PythonCore", 0, KEY_READ | KEY_WOW64_64KEY, &core) != ERROR_SUCCESS)
            continue;
        int minors[64], n = 0;
        wchar_t tag[64];
        for (DWORD i = 0; n < 64; i++) {
            DWORD len = 64;
            if (reg_enum(core, i, tag, &len, NULL, NULL, NULL, NULL) != ERROR_SUCCESS) break;
            int major = 0, minor = 0, used = 0;
            /* "3.11"; "3.11-32" and "3.11-arm64" are other architectures */
            if (swscanf(tag, L"%d.%d%n", &major, &minor, &used) == 2 && tag[used] == 0 && major == 3 && minor >= 8)
                minors[n++] = minor;
        }
        for (int a = 0; a < n; a++)   /* newest first */
            for (int b = a + 1; b < n; b++)
                if (minors[b] > minors[a]) { int t = minors[a]; minors[a] = minors[b]; minors[b] = t; }
        for (int k = 0; k < n && !ok; k++) {
            wchar_t sub[64], dir[PATH_MAX_LEN];
            swprintf(sub, 64, L"3.%d\\InstallPath", minors[k]);
            DWORD bytes = sizeof dir;
            char label[160];
            snprintf(label, sizeof label, "the registry (PEP 514): %s\\Software\\Python\\PythonCore\\3.%d",
                     hive_names[hv], minors[k]);
            found++;
            if (reg_get(core, sub, NULL, RRF_RT_REG_SZ, NULL, dir, &bytes) != ERROR_SUCCESS) {
                pf_appendf(tried, tried_size, "\n  %s: no InstallPath", label);
                continue;
            }
            char prefix[PATH_MAX_LEN], dll[PATH_MAX_LEN], name[32];
            WideCharToMultiByte(CP_UTF8, 0, dir, -1, prefix, sizeof prefix, NULL, NULL);
            snprintf(name, sizeof name, "python3%d.dll", minors[k]);
            pf_join(dll, sizeof dll, prefix, name);
            ok = try_library(label, dll, dll, prefix, NULL, tried, tried_size);
        }
        reg_close(core);
    }
    if (!found) pf_appendf(tried, tried_size, "\n  the registry (PEP 514): no 64-bit Python 3.8+ registered");
    return ok;
}
#endif

#ifdef __APPLE__
/* Where macOS installers put framework builds: python.org, Homebrew (Apple silicon, Intel), Apple's
 * Command Line Tools and Xcode (Python3.framework). Newest version first. */
static int frameworks(char *tried, size_t tried_size) {
    static const char *forms[] = {
        "/Library/Frameworks/Python.framework/Versions/3.%d/Python",
        "/opt/homebrew/opt/python@3.%d/Frameworks/Python.framework/Versions/3.%d/Python",
        "/usr/local/opt/python@3.%d/Frameworks/Python.framework/Versions/3.%d/Python",
        "/Library/Developer/CommandLineTools/Library/Frameworks/Python3.framework/Versions/3.%d/Python3",
        "/Applications/Xcode.app/Contents/Developer/Library/Frameworks/Python3.framework/Versions/3.%d/Python3",
        NULL};
    int found = 0;
    for (int minor = 20; minor >= 8; minor--) {
        for (int i = 0; forms[i]; i++) {
            char lib[PATH_MAX_LEN];
            snprintf(lib, sizeof lib, forms[i], minor, minor);
            if (!pf_is_file(lib)) continue;
            found++;
            if (try_library("a macOS framework", lib, lib, NULL, NULL, tried, tried_size)) return 1;
        }
    }
    if (!found) pf_appendf(tried, tried_size, "\n  the macOS framework locations (/Library/Frameworks, Homebrew, "
                        "the Command Line Tools, Xcode): none found");
    return 0;
}
#endif

static int host_python(char *tried, size_t tried_size) {
#ifdef _WIN32
    static const char *names[] = {"python314.dll", "python313.dll", "python312.dll", "python311.dll",
                                  "python310.dll", "python39.dll", "python38.dll", "python315.dll",
                                  "python316.dll", NULL};
    for (int i = 0; names[i]; i++) {
        HMODULE m = GetModuleHandleA(names[i]);
        if (!m) continue;
        int (*is_init)(void) = (int (*)(void))GetProcAddress(m, "Py_IsInitialized");
        if (is_init && is_init()) {
            char why[512];
            if (pf_bind_api((void *)m, why, sizeof why)) {
                py.ok = 1;
                snprintf(py_origin, PY_ORIGIN_LEN, "the host's Python (%s)", names[i]);
                if (pf_bind_helpers(why, sizeof why)) return 1;
            }
            pf_appendf(tried, tried_size, "\n  the host's Python (%s): %s", names[i], why);
            py.ok = 0;
            return 0;
        }
    }
    pf_appendf(tried, tried_size, "\n  the host's Python: none running in this process");
    return 0;
#else
    int (*is_init)(void) = (int (*)(void))dlsym(RTLD_DEFAULT, "Py_IsInitialized");
    if (!is_init) { pf_appendf(tried, tried_size, "\n  the host's Python: none loaded in this process"); return 0; }
    if (!is_init()) { pf_appendf(tried, tried_size, "\n  the host's Python: loaded but not initialized"); return 0; }
    char why[512];
    if (pf_bind_api(NULL, why, sizeof why)) {
        py.ok = 1;
        snprintf(py_origin, PY_ORIGIN_LEN, "the host's Python");
        if (pf_bind_helpers(why, sizeof why)) return 1;
    }
    pf_appendf(tried, tried_size, "\n  the host's Python: %s", why);
    py.ok = 0;
    return 0;
#endif
}

/* Make a Python runtime available; 0 with every candidate tried (and why) in `tried`. The order: the
 * host's interpreter, FMIKIT_PYTHON, python.txt, python3/python on PATH, then (Windows) the py launcher and
 * the registry or (macOS) the framework locations. Nothing of the build machine is consulted. */
int pf_ensure_python(const char *resources, char *tried, size_t tried_size) {
    pf_lock_runtime();
    if (py.ok) {
        int alive = py_alive();
        pf_unlock_runtime();
        if (!alive) pf_appendf(tried, tried_size, "\n  %s: the interpreter has been finalized", py_origin);
        return alive;
    }
    int ok = host_python(tried, tried_size);
    if (!ok) {
        const char *env = getenv("FMIKIT_PYTHON");
        if (env && env[0]) ok = try_path("FMIKIT_PYTHON", env, tried, tried_size);
        else pf_appendf(tried, tried_size, "\n  FMIKIT_PYTHON: not set");
    }
    if (!ok) {
        char sub[PATH_MAX_LEN], file[PATH_MAX_LEN], entry[PATH_MAX_LEN];
        pf_join(sub, sizeof sub, resources, "fmikit");
        pf_join(file, sizeof file, sub, "python.txt");
        char *text = pf_read_text(file, 1 << 16);
        if (!text) pf_appendf(tried, tried_size, "\n  %s: not readable", file);
        else if (!pf_first_entry(text, entry, sizeof entry)) pf_appendf(tried, tried_size, "\n  %s: names no interpreter", file);
        else ok = try_path(file, entry, tried, tried_size);
        free(text);
    }
    if (!ok) ok = search_path(tried, tried_size);
#ifdef _WIN32
    if (!ok) ok = py_launcher(tried, tried_size);
    if (!ok) ok = registry(tried, tried_size);
#elif defined(__APPLE__)
    if (!ok) ok = frameworks(tried, tried_size);
#endif
    pf_unlock_runtime();
    return ok;
}
