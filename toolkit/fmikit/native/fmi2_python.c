/*
 * FMI 2.0 Co-Simulation binary that runs a pythonfmu `Fmi2Slave` object.
 *
 * It owns the whole FMI API and calls the Python C API only through function pointers looked up at run
 * time (dlsym / GetProcAddress): no Python headers, no libpython link, so one source cross-compiles for
 * every platform and the binary loads in any host.
 *
 * Python runtime, first that works: (a) the host's running interpreter (Py_IsInitialized found in the
 * process and true); (b) the environment variable FMIKIT_PYTHON (a python executable or a libpython);
 * (c) resources/fmikit/python.txt (same, user-editable); (d) python3, then python, on PATH; (e) Windows:
 * the py launcher, then the PEP 514 registry; macOS: the framework locations. The FMU records nothing of
 * the machine that built it. An interpreter is asked for its libpython and home (a short run of it); a
 * libpython's home is the folder above it holding its standard library. For (b)-(e) libpython is loaded
 * globally, started isolated (environment ignored, no site, that home so the standard library is found
 * whatever is first on PATH), and its GIL released. The interpreter is never finalized. When none works,
 * fmi2Instantiate logs every candidate and why.
 *
 * Status channel: the model logs with self.log(msg, Fmi2Status.x) (a LogMsg appended to its log_queue);
 * a call returns the worst status logged during it. A Python exception escaping a method is fmi2Error
 * with its text (the instance stays alive). A logged fmi2Fatal stops the instance.
 *
 * Fast path: a slave whose class has a truthy `_fmi_value_table` has its Reals read and written here in C
 * on `_fmi_values` when that is the method's result (up-to-date outputs, finite inputs); every other case
 * runs the model's methods.
 *
 * Unloading: nothing of this binary is referenced from Python (no C callbacks, no thread-local storage,
 * no atexit handler), so a host may dlclose/FreeLibrary it and load it again; a libpython this binary
 * loaded stays loaded (the interpreter lives on, found again through (a)).
 */
#define _GNU_SOURCE
#include <ctype.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifdef _WIN32
#include <windows.h>
#define PATH_SEP '\\'
#else
#include <dlfcn.h>
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>
#define PATH_SEP '/'
#ifdef __APPLE__
#include <crt_externs.h>
#define ENVIRON (*_NSGetEnviron())   /* a dylib has no direct access to environ */
#else
extern char **environ;
#define ENVIRON environ
#endif
#endif

#include "fmi2Functions.h"

#define RUNTIME_MODULE "_fmikit_runtime_1"
#define PATH_MAX_LEN 4096
#define WHY_LEN 8192

/* ---------------------------------------------------------------------------------------------- */
/* Python C API (stable functions, resolved at run time)                                             */
/* ---------------------------------------------------------------------------------------------- */
typedef struct _object PyObj;
typedef intptr_t py_ssize;

typedef struct {
    int ok;                       /* all symbols resolved and the interpreter running */
    void *lib;                    /* library the symbols come from (NULL: the process, RTLD_DEFAULT) */
    int (*IsInitialized)(void);
    int (*IsFinalizing)(void);    /* Py_IsFinalizing (3.13) or _Py_IsFinalizing; may be NULL */
    int (*GILState_Ensure)(void);
    void (*GILState_Release)(int);
    PyObj *(*List_New)(py_ssize);
    int (*List_SetItem)(PyObj *, py_ssize, PyObj *);
    PyObj *(*List_GetItem)(PyObj *, py_ssize);
    py_ssize (*List_Size)(PyObj *);
    int (*List_SetSlice)(PyObj *, py_ssize, py_ssize, PyObj *);
    PyObj *(*Long_FromSize_t)(size_t);
    PyObj *(*Long_FromLong)(long);
    long (*Long_AsLong)(PyObj *);
    PyObj *(*Float_FromDouble)(double);
    double (*Float_AsDouble)(PyObj *);
    PyObj *(*Bool_FromLong)(long);
    PyObj *(*Tuple_GetItem)(PyObj *, py_ssize);
    PyObj *(*Unicode_FromString)(const char *);
    PyObj *(*Unicode_InternFromString)(const char *);
    const char *(*Unicode_AsUTF8)(PyObj *);
    PyObj *(*Bytes_FromStringAndSize)(const char *, py_ssize);
    int (*Bytes_AsStringAndSize)(PyObj *, char **, py_ssize *);
    PyObj *(*Object_CallMethodObjArgs)(PyObj *, PyObj *, ...);
    PyObj *(*Object_CallFunctionObjArgs)(PyObj *, ...);
    PyObj *(*Object_GetAttrString)(PyObj *, const char *);
    PyObj *(*Object_GetAttr)(PyObj *, PyObj *);
    int (*Object_SetAttr)(PyObj *, PyObj *, PyObj *);
    PyObj *(*Object_Str)(PyObj *);
    int (*Object_IsTrue)(PyObj *);
    void (*IncRef)(PyObj *);
    void (*DecRef)(PyObj *);
    PyObj *(*Err_Occurred)(void);
    void (*Err_Fetch)(PyObj **, PyObj **, PyObj **);
    void (*Err_Clear)(void);
    PyObj *(*Import_AddModule)(const char *);
    PyObj *(*Module_GetDict)(PyObj *);
    PyObj *(*Dict_GetItemString)(PyObj *, const char *);
    PyObj *(*Run_StringFlags)(const char *, int, PyObj *, PyObj *, void *);
    PyObj *True_, *False_, *None_;
    PyObj *create, *describe;   /* helper functions of RUNTIME_MODULE (owned) */
} PyApi;

static PyApi py;
static char py_origin[PATH_MAX_LEN + 64];   /* which runtime is in use, for messages */

#ifdef _WIN32
static SRWLOCK runtime_lock = SRWLOCK_INIT;
static void lock_runtime(void) { AcquireSRWLockExclusive(&runtime_lock); }
static void unlock_runtime(void) { ReleaseSRWLockExclusive(&runtime_lock); }
#else
static pthread_mutex_t runtime_lock = PTHREAD_MUTEX_INITIALIZER;
static void lock_runtime(void) { pthread_mutex_lock(&runtime_lock); }
static void unlock_runtime(void) { pthread_mutex_unlock(&runtime_lock); }
#endif

/* Python code run once per interpreter: loads the model under a module name unique to the FMU. */
static const char RUNTIME_CODE[] =
    "import hashlib, importlib.util, os, sys, traceback\n"
    "def _ensure_pythonfmu(resources):\n"
    "    try:\n"
    "        import pythonfmu\n"
    "        return\n"
    "    except ImportError:\n"
    "        pass\n"
    "    init = os.path.join(resources, 'pythonfmu', '__init__.py')\n"
    "    if not os.path.isfile(init):\n"
    "        raise ImportError('pythonfmu is not importable here and the FMU bundles no copy (' + init + ')')\n"
    "    spec = importlib.util.spec_from_file_location('pythonfmu', init,\n"
    "                                                  submodule_search_locations=[os.path.dirname(init)])\n"
    "    mod = importlib.util.module_from_spec(spec)\n"
    "    sys.modules['pythonfmu'] = mod\n"
    "    try:\n"
    "        spec.loader.exec_module(mod)\n"
    "    except BaseException:\n"
    "        sys.modules.pop('pythonfmu', None)\n"
    "        raise\n"
    "def create(resources, module, model_identifier, guid, instance_name, visible):\n"
    "    resources = os.fsdecode(resources)\n"
    "    name = '_fmikit_%s_%s' % (model_identifier, hashlib.sha256(guid.encode('utf-8')).hexdigest()[:16])\n"
    "    mod = sys.modules.get(name)\n"
    "    if mod is None:\n"
    "        path = os.path.join(resources, module + '.py')\n"
    "        _ensure_pythonfmu(resources)\n"
    "        spec = importlib.util.spec_from_file_location(name, path)\n"
    "        mod = importlib.util.module_from_spec(spec)\n"
    "        sys.modules[name] = mod\n"
    "        try:\n"
    "            spec.loader.exec_module(mod)\n"
    "        except BaseException:\n"
    "            sys.modules.pop(name, None)\n"
    "            raise\n"
    "    cls = getattr(mod, model_identifier, None)\n"
    "    if not isinstance(cls, type):\n"
    "        raise LookupError('%s defines no class %s (the model identifier)' % (mod.__file__, model_identifier))\n"
    "    return cls, cls(instance_name=instance_name, resources=resources, visible=bool(visible))\n"
    "def describe(exc):\n"
    "    return ''.join(traceback.format_exception_only(type(exc), exc)).strip()\n";

static int py_alive(void) {
    if (!py.ok) return 0;
    if (!py.IsInitialized()) return 0;
    if (py.IsFinalizing && py.IsFinalizing()) return 0;
    return 1;
}

/* ---------------------------------------------------------------------------------------------- */
/* small portable helpers                                                                          */
/* ---------------------------------------------------------------------------------------------- */
static void appendf(char *buf, size_t size, const char *fmt, ...) {
    size_t n = strlen(buf);
    if (n + 1 >= size) return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf + n, size - n, fmt, ap);
    va_end(ap);
}

#ifdef _WIN32
static wchar_t *widen(const char *utf8) {
    int n = MultiByteToWideChar(CP_UTF8, 0, utf8, -1, NULL, 0);
    if (n <= 0) return NULL;
    wchar_t *w = (wchar_t *)malloc((size_t)n * sizeof(wchar_t));
    if (w) MultiByteToWideChar(CP_UTF8, 0, utf8, -1, w, n);
    return w;
}
static FILE *open_file(const char *path) {
    wchar_t *w = widen(path);
    FILE *f = w ? _wfopen(w, L"rb") : NULL;
    free(w);
    return f;
}
static int is_dir(const char *path) {
    wchar_t *w = widen(path);
    DWORD a = w ? GetFileAttributesW(w) : INVALID_FILE_ATTRIBUTES;
    free(w);
    return a != INVALID_FILE_ATTRIBUTES && (a & FILE_ATTRIBUTE_DIRECTORY);
}
static int is_file(const char *path) {
    wchar_t *w = widen(path);
    DWORD a = w ? GetFileAttributesW(w) : INVALID_FILE_ATTRIBUTES;
    free(w);
    return a != INVALID_FILE_ATTRIBUTES && !(a & FILE_ATTRIBUTE_DIRECTORY);
}
#else
static FILE *open_file(const char *path) { return fopen(path, "rb"); }
static int is_dir(const char *path) { struct stat st; return stat(path, &st) == 0 && S_ISDIR(st.st_mode); }
static int is_file(const char *path) { struct stat st; return stat(path, &st) == 0 && S_ISREG(st.st_mode); }
#endif

/* Whole file as a NUL-terminated string (NULL if unreadable or larger than max_size). */
static char *read_text(const char *path, size_t max_size) {
    FILE *f = open_file(path);
    if (!f) return NULL;
    size_t cap = 4096, n = 0;
    char *s = (char *)malloc(cap + 1);
    while (s) {
        size_t got = fread(s + n, 1, cap - n, f);
        n += got;
        if (n < cap) break;
        if (cap >= max_size) { free(s); s = NULL; break; }
        cap *= 2;
        char *t = (char *)realloc(s, cap + 1);
        if (!t) { free(s); s = NULL; break; }
        s = t;
    }
    fclose(f);
    if (s) s[n] = 0;
    return s;
}

static void join(char *out, size_t size, const char *dir, const char *name) {
    size_t n = strlen(dir);
    if (n > 0 && (dir[n - 1] == '/' || dir[n - 1] == '\\')) snprintf(out, size, "%s%s", dir, name);
    else snprintf(out, size, "%s%c%s", dir, PATH_SEP, name);
}

static void dirname_of(char *path) {
    char *a = strrchr(path, '/');
#ifdef _WIN32
    char *b = strrchr(path, '\\');
    if (b > a) a = b;
#endif
    if (a) *a = 0;
}

static const char *basename_of(const char *path) {
    const char *a = strrchr(path, '/');
#ifdef _WIN32
    const char *b = strrchr(path, '\\');
    if (b > a) a = b;
#endif
    return a ? a + 1 : path;
}

static void trim(char *s) {
    size_t n = strlen(s);
    while (n > 0 && isspace((unsigned char)s[n - 1])) s[--n] = 0;
    size_t i = 0;
    while (s[i] && isspace((unsigned char)s[i])) i++;
    if (i) memmove(s, s + i, n - i + 1);
}

/* First line of `text` that is neither empty nor a comment (#), trimmed, into out. */
static int first_entry(const char *text, char *out, size_t size) {
    const char *p = text;
    while (p && *p) {
        const char *e = strchr(p, '\n');
        size_t n = e ? (size_t)(e - p) : strlen(p);
        if (n >= size) n = size - 1;
        memcpy(out, p, n);
        out[n] = 0;
        trim(out);
        if (out[0] && out[0] != '#') return 1;
        p = e ? e + 1 : NULL;
    }
    return 0;
}

/* Value of `key=value` in a key=value file text, trimmed. */
static int key_value(const char *text, const char *key, char *out, size_t size) {
    size_t k = strlen(key);
    const char *p = text;
    while (p && *p) {
        while (*p == ' ' || *p == '\t') p++;
        if (strncmp(p, key, k) == 0) {
            const char *q = p + k;
            while (*q == ' ' || *q == '\t') q++;
            if (*q == '=') {
                q++;
                const char *e = strchr(q, '\n');
                size_t n = e ? (size_t)(e - q) : strlen(q);
                if (n >= size) n = size - 1;
                memcpy(out, q, n);
                out[n] = 0;
                trim(out);
                return 1;
            }
        }
        p = strchr(p, '\n');
        if (p) p++;
    }
    return 0;
}

/* File name of this binary (dladdr / GetModuleFileName). */
static int own_path(char *out, size_t size) {
#ifdef _WIN32
    HMODULE self = NULL;
    wchar_t w[PATH_MAX_LEN];
    if (!GetModuleHandleExW(GET_MODULE_HANDLE_EX_FLAG_FROM_ADDRESS | GET_MODULE_HANDLE_EX_FLAG_UNCHANGED_REFCOUNT,
                            (LPCWSTR)(void *)&own_path, &self))
        return 0;
    DWORD n = GetModuleFileNameW(self, w, PATH_MAX_LEN);
    if (n == 0 || n >= PATH_MAX_LEN) return 0;
    return WideCharToMultiByte(CP_UTF8, 0, w, -1, out, (int)size, NULL, NULL) > 0;
#else
    Dl_info info;
    if (!dladdr((void *)&own_path, &info) || !info.dli_fname) return 0;
    snprintf(out, size, "%s", info.dli_fname);
    return 1;
#endif
}

/* Model identifier = this binary's file name without its extension. */
static int model_identifier(char *out, size_t size) {
    char path[PATH_MAX_LEN];
    if (!own_path(path, sizeof path)) return 0;
    snprintf(out, size, "%s", basename_of(path));
    char *dot = strrchr(out, '.');
    if (dot && dot != out) *dot = 0;
    return out[0] != 0;
}

/* ---------------------------------------------------------------------------------------------- */
/* fmuResourceLocation -> a filesystem path                                                        */
/* ---------------------------------------------------------------------------------------------- */
static int hexval(char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
}

/* Accepts file:///abs, file:/abs, file://localhost/abs (RFC 8089), percent-encoded bytes (UTF-8), and the
 * Windows forms file:///C:/x, file:/C:/x (drive letter; ':' or '|'). Returns 0 with a reason otherwise. */
static int resource_path(const char *uri, char *out, size_t size, char *why, size_t why_size) {
    if (!uri) { snprintf(why, why_size, "fmuResourceLocation is NULL"); return 0; }
    if (!uri[0]) { snprintf(why, why_size, "fmuResourceLocation is empty"); return 0; }
    if (strncmp(uri, "file:", 5) != 0 && strncmp(uri, "FILE:", 5) != 0 &&
        !(tolower((unsigned char)uri[0]) == 'f' && tolower((unsigned char)uri[1]) == 'i' &&
          tolower((unsigned char)uri[2]) == 'l' && tolower((unsigned char)uri[3]) == 'e' && uri[4] == ':')) {
        snprintf(why, why_size, "fmuResourceLocation \"%.200s\" is not a file URI (expected file:///path)", uri);
        return 0;
    }
    const char *p = uri + 5;
    if (p[0] == '/' && p[1] == '/') {
        const char *host = p + 2;
        const char *slash = strchr(host, '/');
        size_t hlen = slash ? (size_t)(slash - host) : strlen(host);
        if (!(hlen == 0 || (hlen == 9 && (strncmp(host, "localhost", 9) == 0 || strncmp(host, "LOCALHOST", 9) == 0)))) {
            snprintf(why, why_size, "fmuResourceLocation \"%.200s\": host \"%.*s\" is not supported "
                     "(only a local path: file:///path or file://localhost/path)", uri, (int)(hlen > 100 ? 100 : hlen), host);
            return 0;
        }
        if (!slash) { snprintf(why, why_size, "fmuResourceLocation \"%.200s\" has no path", uri); return 0; }
        p = slash;
    }
    if (p[0] != '/') {
        snprintf(why, why_size, "fmuResourceLocation \"%.200s\" is not an absolute file URI "
                 "(expected file:///path, file:/path or file://localhost/path)", uri);
        return 0;
    }
    size_t n = 0;
    for (const char *q = p; *q; q++) {
        char c = *q;
        if (c == '?' || c == '#') break;   /* query or fragment: not part of the path */
        if (c == '%') {
            int hi = hexval(q[1]), lo = hi < 0 ? -1 : hexval(q[2]);
            if (hi < 0 || lo < 0) {
                snprintf(why, why_size, "fmuResourceLocation \"%.200s\": bad percent-encoding at \"%.3s\"", uri, q);
                return 0;
            }
            c = (char)(hi * 16 + lo);
            if (c == 0) { snprintf(why, why_size, "fmuResourceLocation \"%.200s\" encodes a NUL byte", uri); return 0; }
            q += 2;
        }
        if (n + 1 >= size) { snprintf(why, why_size, "fmuResourceLocation is too long"); return 0; }
        out[n++] = c;
    }
    out[n] = 0;
#ifdef _WIN32
    /* /C:/x or /C|/x -> C:\x */
    if (isalpha((unsigned char)out[1]) && (out[2] == ':' || out[2] == '|') && (out[3] == '/' || out[3] == 0)) {
        memmove(out, out + 1, n);
        n--;
        out[1] = ':';
        if (!out[2]) { out[2] = '\\'; out[3] = 0; n = 3; }
    }
    for (size_t i = 0; i < n; i++) if (out[i] == '/') out[i] = '\\';
    while (n > 3 && out[n - 1] == '\\') out[--n] = 0;
#else
    while (n > 1 && out[n - 1] == '/') out[--n] = 0;
#endif
    return 1;
}

/* ---------------------------------------------------------------------------------------------- */
/* finding and starting a Python runtime                                                           */
/* ---------------------------------------------------------------------------------------------- */
static void *lib_sym(void *lib, const char *name) {
#ifdef _WIN32
    return (void *)GetProcAddress((HMODULE)lib, name);
#else
    return dlsym(lib ? lib : RTLD_DEFAULT, name);
#endif
}

/* Resolve the API from `lib`; 0 with the first missing name in why. */
static int bind_api(void *lib, char *why, size_t why_size) {
    PyApi a;
    memset(&a, 0, sizeof a);
    a.lib = lib;
#define B(field, name) \
    *(void **)&a.field = lib_sym(lib, name); \
    if (!a.field) { snprintf(why, why_size, "the Python runtime lacks %s", name); return 0; }
    B(IsInitialized, "Py_IsInitialized") B(GILState_Ensure, "PyGILState_Ensure")
    B(GILState_Release, "PyGILState_Release") B(List_New, "PyList_New") B(List_SetItem, "PyList_SetItem")
    B(List_GetItem, "PyList_GetItem") B(List_Size, "PyList_Size") B(List_SetSlice, "PyList_SetSlice")
    B(Long_FromSize_t, "PyLong_FromSize_t") B(Long_FromLong, "PyLong_FromLong") B(Long_AsLong, "PyLong_AsLong")
    B(Float_FromDouble, "PyFloat_FromDouble") B(Float_AsDouble, "PyFloat_AsDouble") B(Bool_FromLong, "PyBool_FromLong")
    B(Tuple_GetItem, "PyTuple_GetItem")
    B(Unicode_FromString, "PyUnicode_FromString") B(Unicode_InternFromString, "PyUnicode_InternFromString")
    B(Unicode_AsUTF8, "PyUnicode_AsUTF8") B(Bytes_FromStringAndSize, "PyBytes_FromStringAndSize")
    B(Bytes_AsStringAndSize, "PyBytes_AsStringAndSize") B(Object_CallMethodObjArgs, "PyObject_CallMethodObjArgs")
    B(Object_CallFunctionObjArgs, "PyObject_CallFunctionObjArgs") B(Object_GetAttrString, "PyObject_GetAttrString")
    B(Object_GetAttr, "PyObject_GetAttr") B(Object_SetAttr, "PyObject_SetAttr") B(Object_Str, "PyObject_Str")
    B(Object_IsTrue, "PyObject_IsTrue") B(IncRef, "Py_IncRef") B(DecRef, "Py_DecRef")
    B(Err_Occurred, "PyErr_Occurred") B(Err_Fetch, "PyErr_Fetch") B(Err_Clear, "PyErr_Clear")
    B(Import_AddModule, "PyImport_AddModule") B(Module_GetDict, "PyModule_GetDict")
    B(Dict_GetItemString, "PyDict_GetItemString") B(Run_StringFlags, "PyRun_StringFlags")
    B(True_, "_Py_TrueStruct") B(False_, "_Py_FalseStruct") B(None_, "_Py_NoneStruct")
#undef B
    *(void **)&a.IsFinalizing = lib_sym(lib, "Py_IsFinalizing");
    if (!a.IsFinalizing) *(void **)&a.IsFinalizing = lib_sym(lib, "_Py_IsFinalizing");
    py = a;
    return 1;
}

/* With the interpreter running (GIL held by nobody): the helper functions of RUNTIME_MODULE. */
static int bind_helpers(char *why, size_t why_size) {
    int g = py.GILState_Ensure();
    int ok = 0;
    PyObj *mod = py.Import_AddModule(RUNTIME_MODULE);   /* borrowed */
    PyObj *d = mod ? py.Module_GetDict(mod) : NULL;    /* borrowed */
    if (d && !py.Dict_GetItemString(d, "create")) {
        PyObj *r = py.Run_StringFlags(RUNTIME_CODE, 257 /* Py_file_input */, d, d, NULL);
        if (r) py.DecRef(r);
    }
    PyObj *load = d ? py.Dict_GetItemString(d, "create") : NULL;
    PyObj *desc = d ? py.Dict_GetItemString(d, "describe") : NULL;
    if (load && desc) {
        py.IncRef(load); py.IncRef(desc);
        py.create = load; py.describe = desc;
        ok = 1;
    } else {
        snprintf(why, why_size, "the runtime helper could not be set up in the Python interpreter");
    }
    if (py.Err_Occurred()) py.Err_Clear();
    py.GILState_Release(g);
    return ok;
}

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
    const char *b = basename_of(path);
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
    join(probe, sizeof probe, home, "Lib\\encodings\\__init__.py");
    if (is_file(probe)) return 1;
    snprintf(rel, sizeof rel, "python%d%d.zip", major, minor);
    join(probe, sizeof probe, home, rel);
    return is_file(probe);
#else
    static const char *libdirs[] = {"lib", "lib64", NULL};
    for (int i = 0; libdirs[i]; i++) {
        snprintf(rel, sizeof rel, "%s/python%d.%d/encodings/__init__.py", libdirs[i], major, minor);
        join(probe, sizeof probe, home, rel);
        if (is_file(probe)) return 1;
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
    wchar_t *w = widen(path);
    HMODULE h = w ? LoadLibraryExW(w, NULL, LOAD_WITH_ALTERED_SEARCH_PATH) : NULL;
    free(w);
    if (!h) snprintf(why, why_size, "cannot load it (Windows error %lu)", (unsigned long)GetLastError());
    return (void *)h;
}
static void close_library(void *h) { FreeLibrary((HMODULE)h); }
#endif

/* Load libpython `lib`, start it isolated with home `home_hint` (NULL or "": the library's own, see
 * home_of_library), release the GIL. The home used goes to `home`. */
static int start_runtime(const char *lib, const char *home_hint, const char *exe, char *home, size_t home_size,
                         char *why, size_t why_size) {
    void *h = open_library(lib, why, why_size);
    if (!h) return 0;
    const char *(*get_version)(void) = (const char *(*)(void))lib_sym(h, "Py_GetVersion");
    int (*is_init)(void) = (int (*)(void))lib_sym(h, "Py_IsInitialized");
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
        if (!bind_api(h, why, why_size)) { close_library(h); return 0; }
        py.ok = 1;
        return bind_helpers(why, why_size);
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
    wchar_t *(*decode)(const char *, size_t *) = (wchar_t *(*)(const char *, size_t *))lib_sym(h, "Py_DecodeLocale");
    void (*init_ex)(int) = (void (*)(int))lib_sym(h, "Py_InitializeEx");
    void *(*save_thread)(void) = (void *(*)(void))lib_sym(h, "PyEval_SaveThread");
    if (!init_ex || !save_thread) {
        snprintf(why, why_size, "%s lacks Py_InitializeEx/PyEval_SaveThread", lib);
        close_library(h);
        return 0;
    }
    /* Python >= 3.14: the PyInitConfig API reports errors instead of aborting */
    void *(*ic_create)(void) = (void *(*)(void))lib_sym(h, "PyInitConfig_Create");
    int (*ic_set_int)(void *, const char *, int64_t) = (int (*)(void *, const char *, int64_t))lib_sym(h, "PyInitConfig_SetInt");
    int (*ic_set_str)(void *, const char *, const char *) = (int (*)(void *, const char *, const char *))lib_sym(h, "PyInitConfig_SetStr");
    int (*ic_init)(void *) = (int (*)(void *))lib_sym(h, "Py_InitializeFromInitConfig");
    int (*ic_get_error)(void *, const char **) = (int (*)(void *, const char **))lib_sym(h, "PyInitConfig_GetError");
    void (*ic_free)(void *) = (void (*)(void *))lib_sym(h, "PyInitConfig_Free");
    if (ic_create && ic_set_int && ic_set_str && ic_init && ic_free) {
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
        if (bad) return 0;   /* a library that failed to start is not unloaded: it may hold state */
    } else {
        if (!decode) { snprintf(why, why_size, "%s lacks Py_DecodeLocale", lib); close_library(h); return 0; }
        /* the legacy configuration (3.8-3.13): global flags read by Py_InitializeEx */
        static const char *flags[] = {"Py_IsolatedFlag", "Py_IgnoreEnvironmentFlag", "Py_NoSiteFlag",
                                      "Py_NoUserSiteDirectory", "Py_DontWriteBytecodeFlag", "Py_UTF8Mode", NULL};
        for (int i = 0; flags[i]; i++) {
            int *flag = (int *)lib_sym(h, flags[i]);
            if (flag) *flag = 1;
        }
        void (*set_home)(const wchar_t *) = (void (*)(const wchar_t *))lib_sym(h, "Py_SetPythonHome");
        void (*set_name)(const wchar_t *) = (void (*)(const wchar_t *))lib_sym(h, "Py_SetProgramName");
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
    }
    if (!is_init()) { snprintf(why, why_size, "the interpreter did not start"); return 0; }
    save_thread();   /* release the GIL: every call takes it with PyGILState_Ensure */
    if (!bind_api(h, why, why_size)) return 0;
    py.ok = 1;
    return bind_helpers(why, why_size);
}

/* One libpython, as found by `label` (what was named there: `named`), with an optional home. */
static int try_library(const char *label, const char *named, const char *lib, const char *home_hint,
                       const char *exe, char *tried, size_t tried_size) {
    char home[PATH_MAX_LEN] = "", why[2 * PATH_MAX_LEN + 512] = "";
    if (!is_file(lib)) {
        if (strcmp(named, lib) == 0) appendf(tried, tried_size, "\n  %s: %s: no such file", label, lib);
        else appendf(tried, tried_size, "\n  %s: %s: its libpython %s is missing", label, named, lib);
        return 0;
    }
    if (!start_runtime(lib, home_hint, exe, home, sizeof home, why, sizeof why)) {
        if (strcmp(named, lib) == 0) appendf(tried, tried_size, "\n  %s: %s: %s", label, lib, why);
        else appendf(tried, tried_size, "\n  %s: %s (libpython %s): %s", label, named, lib, why);
        py.ok = 0;
        return 0;
    }
    snprintf(py_origin, sizeof py_origin, "%s: %s", label, lib);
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
    wchar_t *cl = widen(cmdline);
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
    if (!is_file(exe)) { snprintf(why, why_size, "no such file"); return 0; }
    if (access(exe, X_OK) != 0) { snprintf(why, why_size, "not executable"); return 0; }
    char *argv[] = {(char *)exe, "-E", "-s", "-S", "-c", (char *)PROBE_CODE, NULL};
    ran = run_probe(argv, answer, sizeof answer, why, why_size);
#endif
    if (!ran) return 0;
    int major = 0, minor = 0;
    if (!key_value(answer, "version", version, sizeof version) || sscanf(version, "%d.%d", &major, &minor) != 2) {
        snprintf(why, why_size, "gave no Python version (not a Python interpreter?)");
        return 0;
    }
    if (major != 3 || minor < 8) {
        snprintf(why, why_size, "Python %d.%d is too old (3.8 or newer is needed)", major, minor);
        return 0;
    }
    lib[0] = home[0] = real_exe[0] = 0;
    key_value(answer, "home", home, home_size);
    key_value(answer, "executable", real_exe, exe_size);
    if (!key_value(answer, "libpython", lib, lib_size) || !lib[0]) {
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
        appendf(tried, tried_size, "\n  %s: %s: %s", label, path, why);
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
        appendf(tried, tried_size, "\n  python3/python on PATH: PATH unreadable");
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
                join(exe, sizeof exe, dir, names[i]);
                if (is_file(exe)) {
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
    if (!found) appendf(tried, tried_size, "\n  python3, python on PATH (%s): none found", shown);
    free(seen);
    free(path);
    return ok;
}

#ifdef _WIN32
/* The py launcher (installed with python.org's Python, in the Windows folder or the user's programs). */
static int py_launcher(char *tried, size_t tried_size) {
    char lib[PATH_MAX_LEN], home[PATH_MAX_LEN], exe[PATH_MAX_LEN], why[PATH_MAX_LEN + 512] = "";
    if (!ask_interpreter("py", "py -3", lib, sizeof lib, home, sizeof home, exe, sizeof exe, why, sizeof why)) {
        appendf(tried, tried_size, "\n  the py launcher (py -3): %s", why);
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
        appendf(tried, tried_size, "\n  the registry (PEP 514): advapi32 unavailable");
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
                appendf(tried, tried_size, "\n  %s: no InstallPath", label);
                continue;
            }
            char prefix[PATH_MAX_LEN], dll[PATH_MAX_LEN], name[32];
            WideCharToMultiByte(CP_UTF8, 0, dir, -1, prefix, sizeof prefix, NULL, NULL);
            snprintf(name, sizeof name, "python3%d.dll", minors[k]);
            join(dll, sizeof dll, prefix, name);
            ok = try_library(label, dll, dll, prefix, NULL, tried, tried_size);
        }
        reg_close(core);
    }
    if (!found) appendf(tried, tried_size, "\n  the registry (PEP 514): no 64-bit Python 3.8+ registered");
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
            if (!is_file(lib)) continue;
            found++;
            if (try_library("a macOS framework", lib, lib, NULL, NULL, tried, tried_size)) return 1;
        }
    }
    if (!found) appendf(tried, tried_size, "\n  the macOS framework locations (/Library/Frameworks, Homebrew, "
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
            if (bind_api((void *)m, why, sizeof why)) {
                py.ok = 1;
                snprintf(py_origin, sizeof py_origin, "the host's Python (%s)", names[i]);
                if (bind_helpers(why, sizeof why)) return 1;
            }
            appendf(tried, tried_size, "\n  the host's Python (%s): %s", names[i], why);
            py.ok = 0;
            return 0;
        }
    }
    appendf(tried, tried_size, "\n  the host's Python: none running in this process");
    return 0;
#else
    int (*is_init)(void) = (int (*)(void))dlsym(RTLD_DEFAULT, "Py_IsInitialized");
    if (!is_init) { appendf(tried, tried_size, "\n  the host's Python: none loaded in this process"); return 0; }
    if (!is_init()) { appendf(tried, tried_size, "\n  the host's Python: loaded but not initialized"); return 0; }
    char why[512];
    if (bind_api(NULL, why, sizeof why)) {
        py.ok = 1;
        snprintf(py_origin, sizeof py_origin, "the host's Python");
        if (bind_helpers(why, sizeof why)) return 1;
    }
    appendf(tried, tried_size, "\n  the host's Python: %s", why);
    py.ok = 0;
    return 0;
#endif
}

/* Make a Python runtime available; 0 with every candidate tried (and why) in `tried`. The order: the
 * host's interpreter, FMIKIT_PYTHON, python.txt, python3/python on PATH, then (Windows) the py launcher and
 * the registry or (macOS) the framework locations. Nothing of the build machine is consulted. */
static int ensure_python(const char *resources, char *tried, size_t tried_size) {
    lock_runtime();
    if (py.ok) {
        int alive = py_alive();
        unlock_runtime();
        if (!alive) appendf(tried, tried_size, "\n  %s: the interpreter has been finalized", py_origin);
        return alive;
    }
    int ok = host_python(tried, tried_size);
    if (!ok) {
        const char *env = getenv("FMIKIT_PYTHON");
        if (env && env[0]) ok = try_path("FMIKIT_PYTHON", env, tried, tried_size);
        else appendf(tried, tried_size, "\n  FMIKIT_PYTHON: not set");
    }
    if (!ok) {
        char sub[PATH_MAX_LEN], file[PATH_MAX_LEN], entry[PATH_MAX_LEN];
        join(sub, sizeof sub, resources, "fmikit");
        join(file, sizeof file, sub, "python.txt");
        char *text = read_text(file, 1 << 16);
        if (!text) appendf(tried, tried_size, "\n  %s: not readable", file);
        else if (!first_entry(text, entry, sizeof entry)) appendf(tried, tried_size, "\n  %s: names no interpreter", file);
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
    unlock_runtime();
    return ok;
}

/* ---------------------------------------------------------------------------------------------- */
/* instances                                                                                       */
/* ---------------------------------------------------------------------------------------------- */
typedef enum {
    FS_INSTANTIATED, FS_INIT_MODE, FS_STEP_COMPLETE, FS_STEP_FAILED, FS_TERMINATED, FS_FATAL
} State;

static const char *state_name(State s) {
    switch (s) {
    case FS_INSTANTIATED: return "instantiated";
    case FS_INIT_MODE: return "initialization mode";
    case FS_STEP_COMPLETE: return "step complete";
    case FS_STEP_FAILED: return "step failed";
    case FS_TERMINATED: return "terminated";
    default: return "fatal error";
    }
}

#define M_INSTANTIATED (1 << FS_INSTANTIATED)
#define M_INIT (1 << FS_INIT_MODE)
#define M_STEP (1 << FS_STEP_COMPLETE)
#define M_FAILED (1 << FS_STEP_FAILED)
#define M_TERMINATED (1 << FS_TERMINATED)
#define M_ANY_ALIVE (M_INSTANTIATED | M_INIT | M_STEP | M_FAILED | M_TERMINATED)

#define STATE_MAGIC 0x464d4b53u   /* "FMKS" */

typedef struct {
    unsigned magic;
    PyObj *state;                 /* what the slave's _get_fmu_state returned */
    int has_machine;              /* the FMI state below is known (not so for foreign serialized bytes) */
    int machine;                  /* State at fmi2GetFMUstate */
    double last_successful_time;
} SavedState;

/* The serialized form is exactly the slave's _fmu_state_to_bytes (its own format, readable by other
 * tools); the FMI state is not in it: a deserialized state is restored as one of an initialized
 * instance (see fmi2SetFMUstate). */

typedef struct {
    fmi2CallbackFunctions cb;
    int has_cb;
    char *name, *guid, *resources, *module, *model_id;
    fmi2Type type;
    fmi2Boolean visible, logging_on;
    State state;
    fmi2Status worst;
    double last_successful_time;
    PyObj *cls, *slave, *log_queue, *strings;
    int fast;                              /* the slave has a value table (_fmi_value_table) */
    int can_refresh;                       /* ... and a _fmi_refresh() for stale outputs */
    int feedthrough;
    PyObj *m_get, *m_set, *m_step;         /* interned names */
    PyObj *a_values, *a_is_input, *a_stale, *a_failure, *m_refresh, *a_is_real;
} Instance;

static void vlog(const fmi2CallbackFunctions *cb, const char *name, fmi2Status status, const char *category,
                 const char *fmt, va_list ap) {
    if (!cb || !cb->logger) return;
    char buf[WHY_LEN + 1024];
    vsnprintf(buf, sizeof buf, fmt, ap);
    cb->logger(cb->componentEnvironment, name ? name : "", status, category, "%s", buf);
}

static void log_cb(const fmi2CallbackFunctions *cb, const char *name, fmi2Status status, const char *category,
                   const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    vlog(cb, name, status, category, fmt, ap);
    va_end(ap);
}

static const char *category_of(fmi2Status st) {
    switch (st) {
    case fmi2OK: return "logAll";
    case fmi2Warning: return "logStatusWarning";
    case fmi2Discard: return "logStatusDiscard";
    case fmi2Error: return "logStatusError";
    default: return "logStatusFatal";
    }
}

/* A message of this binary: raises the call's status; fmi2OK ones only with logging on. */
static void say(Instance *s, fmi2Status status, const char *fmt, ...) {
    if (status > s->worst) s->worst = status;
    if (status == fmi2OK && !s->logging_on) return;
    if (!s->has_cb) return;
    if (py.ok && !py_alive()) return;   /* the interpreter is gone: the logger may have been Python code */
    va_list ap;
    va_start(ap, fmt);
    vlog(&s->cb, s->name, status, category_of(status), fmt, ap);
    va_end(ap);
}

static void forward(Instance *s, fmi2Status status, const char *category, const char *message) {
    if (status > s->worst) s->worst = status;
    if (status == fmi2OK && !s->logging_on) return;
    if (!s->has_cb || !s->cb.logger) return;
    s->cb.logger(s->cb.componentEnvironment, s->name, status, category && category[0] ? category : category_of(status),
                 "%s", message ? message : "");
}

/* Drain the slave's log queue (GIL held). */
static void drain_log(Instance *s) {
    if (!s->log_queue) return;
    py_ssize n = py.List_Size(s->log_queue);
    if (n <= 0) { if (py.Err_Occurred()) py.Err_Clear(); return; }
    for (py_ssize i = 0; i < n; i++) {
        PyObj *m = py.List_GetItem(s->log_queue, i);   /* borrowed */
        PyObj *st = m ? py.Object_GetAttrString(m, "status") : NULL;
        PyObj *cat = m ? py.Object_GetAttrString(m, "category") : NULL;
        PyObj *msg = m ? py.Object_GetAttrString(m, "msg") : NULL;
        long status = st ? py.Long_AsLong(st) : (long)fmi2Error;
        const char *c = (cat && cat != py.None_) ? py.Unicode_AsUTF8(cat) : NULL;
        PyObj *msg_str = msg ? py.Object_Str(msg) : NULL;
        const char *t = msg_str ? py.Unicode_AsUTF8(msg_str) : NULL;
        if (py.Err_Occurred()) py.Err_Clear();
        if (status < fmi2OK || status > fmi2Fatal) status = fmi2Error;
        forward(s, (fmi2Status)status, c, t ? t : "(unreadable log message)");
        if (st) py.DecRef(st);
        if (cat) py.DecRef(cat);
        if (msg) py.DecRef(msg);
        if (msg_str) py.DecRef(msg_str);
    }
    if (py.List_SetSlice(s->log_queue, 0, n, NULL) != 0) py.Err_Clear();
}

/* An exception escaped the model (GIL held): fmi2Error with its text. */
static void report_exception(Instance *s, const char *fn) {
    PyObj *type = NULL, *value = NULL, *tb = NULL;
    py.Err_Fetch(&type, &value, &tb);
    PyObj *text = NULL;
    if (value && py.describe) text = py.Object_CallFunctionObjArgs(py.describe, value, NULL);
    if (!text && value) { py.Err_Clear(); text = py.Object_Str(value); }
    const char *t = text ? py.Unicode_AsUTF8(text) : NULL;
    if (!t) { py.Err_Clear(); t = type ? "an exception without a readable message" : "a failure without an exception"; }
    say(s, fmi2Error, "%s: the model raised %s", fn, t);
    if (text) py.DecRef(text);
    if (type) py.DecRef(type);
    if (value) py.DecRef(value);
    if (tb) py.DecRef(tb);
}

static void release_slave(Instance *s) {
    PyObj **refs[] = {&s->slave, &s->log_queue, &s->cls, &s->strings, &s->m_get, &s->m_set, &s->m_step,
                      &s->a_values, &s->a_is_input, &s->a_stale, &s->a_failure, &s->m_refresh,
                      &s->a_is_real};
    size_t n = sizeof refs / sizeof refs[0];
    int any = 0;
    for (size_t i = 0; i < n; i++) any |= *refs[i] != NULL;
    if (!any) return;
    if (py_alive()) {
        int g = py.GILState_Ensure();
        for (size_t i = 0; i < n; i++) if (*refs[i]) py.DecRef(*refs[i]);
        py.GILState_Release(g);
    }
    /* after finalization the objects are gone with the interpreter: only forget them */
    for (size_t i = 0; i < n; i++) *refs[i] = NULL;
}

/* Create the slave object (GIL held). Returns 1 when it exists and logged no error. */
static int create_slave(Instance *s) {
    PyObj *res = py.Bytes_FromStringAndSize(s->resources, (py_ssize)strlen(s->resources));   /* os.fsdecode'd */
    PyObj *mod = py.Unicode_FromString(s->module);
    PyObj *mid = py.Unicode_FromString(s->model_id);
    PyObj *guid = py.Unicode_FromString(s->guid);
    PyObj *name = py.Unicode_FromString(s->name);
    PyObj *vis = py.Bool_FromLong(s->visible ? 1 : 0);
    PyObj *pair = (res && mod && mid && guid && name && vis)
                      ? py.Object_CallFunctionObjArgs(py.create, res, mod, mid, guid, name, vis, NULL) : NULL;
    PyObj *cls = pair ? py.Tuple_GetItem(pair, 0) : NULL;   /* borrowed */
    PyObj *obj = pair ? py.Tuple_GetItem(pair, 1) : NULL;
    if (!cls || !obj) {
        report_exception(s, "fmi2Instantiate: creating the model");
    } else {
        py.IncRef(cls); py.IncRef(obj);
        s->cls = cls;
        s->slave = obj;
        s->log_queue = py.Object_GetAttrString(obj, "log_queue");
        if (!s->log_queue) py.Err_Clear();
        PyObj *table = py.Object_GetAttrString(cls, "_fmi_value_table");
        s->fast = table ? py.Object_IsTrue(table) == 1 : 0;
        if (table) py.DecRef(table);
        PyObj *refresh = py.Object_GetAttrString(cls, "_fmi_refresh");
        s->can_refresh = s->fast && refresh != NULL;
        if (refresh) py.DecRef(refresh);
        PyObj *ft = py.Object_GetAttrString(cls, "FEEDTHROUGH");
        s->feedthrough = ft ? py.Object_IsTrue(ft) != 0 : 1;
        if (ft) py.DecRef(ft);
        if (py.Err_Occurred()) py.Err_Clear();
        s->m_get = py.Unicode_InternFromString("get_real");
        s->m_set = py.Unicode_InternFromString("set_real");
        s->m_step = py.Unicode_InternFromString("do_step");
        s->a_values = py.Unicode_InternFromString("_fmi_values");
        s->a_is_input = py.Unicode_InternFromString("_fmi_is_input");
        s->a_stale = py.Unicode_InternFromString("_fmi_stale");
        s->a_failure = py.Unicode_InternFromString("_fmi_failure");
        s->m_refresh = py.Unicode_InternFromString("_fmi_refresh");
        s->a_is_real = py.Unicode_InternFromString("_fmi_is_real");
        drain_log(s);
    }
    PyObj *tmp[] = {pair, res, mod, mid, guid, name, vis};
    for (size_t i = 0; i < sizeof tmp / sizeof tmp[0]; i++) if (tmp[i]) py.DecRef(tmp[i]);
    if (py.Err_Occurred()) py.Err_Clear();
    return s->slave != NULL && s->worst < fmi2Error;
}

static char *copy_text(const char *x) {
    size_t n = strlen(x ? x : "");
    char *d = (char *)malloc(n + 1);
    if (d) memcpy(d, x ? x : "", n + 1);
    return d;
}


/* ---------------------------------------------------------------------------------------------- */
/* FMI 2.0 API                                                                                     */
/* ---------------------------------------------------------------------------------------------- */
static fmi2Status wrong_state(Instance *s, const char *fn) {
    if (s->state == FS_FATAL)
        say(s, fmi2Error, "%s refused: the instance failed fatally before (only fmi2FreeInstance is allowed)", fn);
    else
        say(s, fmi2Error, "%s is not allowed in state \"%s\" (FMI 2.0 co-simulation state machine)", fn,
            state_name(s->state));
    return fmi2Error;
}

/* The status of a call: the worst of what it returned and what was logged during it. */
static fmi2Status finish(Instance *s, fmi2Status st) {
    if (s->worst > st) st = s->worst;
    if (st >= fmi2Fatal) { st = fmi2Fatal; s->state = FS_FATAL; }
    return st;
}

#define ENTER(fn, allowed)                                                        \
    Instance *s = (Instance *)c;                                                  \
    if (!s) return fmi2Error;                                                     \
    s->worst = fmi2OK;                                                            \
    if (!((allowed) & (1 << s->state))) return wrong_state(s, fn);

/* Python may be gone when a Python host exits: never touch it then (nor its logger). */
#define NEED_PYTHON(s)                                                            \
    if (!py_alive() || !(s)->slave) return fmi2Error;

/* Calls slave.<method>(args...) (a NULL-terminated list), reports an exception, drains the log. */
static PyObj *call_slave(Instance *s, const char *fn, const char *method, PyObj *a1, PyObj *a2, PyObj *a3) {
    PyObj *name = py.Unicode_InternFromString(method);
    PyObj *r = name ? py.Object_CallMethodObjArgs(s->slave, name, a1, a2, a3, NULL) : NULL;
    if (name) py.DecRef(name);
    if (!r) report_exception(s, fn);
    return r;
}

static fmi2Status simple_call(Instance *s, const char *fn, const char *method, PyObj *a1, PyObj *a2, PyObj *a3) {
    PyObj *r = call_slave(s, fn, method, a1, a2, a3);
    if (r) py.DecRef(r);
    drain_log(s);
    return finish(s, fmi2OK);
}

FMI2_Export const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
FMI2_Export const char *fmi2GetVersion(void) { return fmi2Version; }

static int check_guid(const char *resources, const char *guid, char *why, size_t why_size) {
    char md[PATH_MAX_LEN], dir[PATH_MAX_LEN];
    snprintf(dir, sizeof dir, "%s", resources);
    dirname_of(dir);
    join(md, sizeof md, dir, "modelDescription.xml");
    char *xml = read_text(md, 64u << 20);
    if (!xml) return 1;   /* some importers extract only binaries/ and resources/ (fmpy.simulate_fmu) */
    const char *p = strstr(xml, " guid=\"");
    if (!p) p = strstr(xml, "\tguid=\"");
    if (!p) p = strstr(xml, "\nguid=\"");
    int ok = 0;
    if (p) {
        p += 7;
        const char *e = strchr(p, '"');
        ok = e && (size_t)(e - p) == strlen(guid) && strncmp(p, guid, (size_t)(e - p)) == 0;
        if (!ok) snprintf(why, why_size, "fmuGUID \"%.100s\" does not match the guid \"%.*s\" of %s", guid,
                          e ? (int)((e - p) > 100 ? 100 : (e - p)) : 0, p, md);
    } else {
        snprintf(why, why_size, "%s has no guid attribute", md);
    }
    free(xml);
    return ok;
}

FMI2_Export fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                                          fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                                          fmi2Boolean visible, fmi2Boolean loggingOn) {
    const char *name = instanceName ? instanceName : "";
    static const char *ERR = "logStatusError";
    if (fmuType != fmi2CoSimulation) {
        log_cb(functions, name, fmi2Error, ERR, "fmi2Instantiate: this FMU supports co-simulation only "
               "(fmuType = %d, expected fmi2CoSimulation = %d)", (int)fmuType, (int)fmi2CoSimulation);
        return NULL;
    }
    if (!fmuGUID) { log_cb(functions, name, fmi2Error, ERR, "fmi2Instantiate: fmuGUID is NULL"); return NULL; }
    char *why = (char *)calloc(1, WHY_LEN);
    char *resources = (char *)calloc(1, PATH_MAX_LEN);
    char mid[512], module[512], file[PATH_MAX_LEN];
    Instance *s = NULL;
    if (!why || !resources) goto fail_quiet;
    if (!resource_path(fmuResourceLocation, resources, PATH_MAX_LEN, why, WHY_LEN)) goto fail;
    if (!is_dir(resources)) {
        snprintf(why, WHY_LEN, "the resource folder %s (fmuResourceLocation \"%.300s\") does not exist",
                 resources, fmuResourceLocation);
        goto fail;
    }
    if (!model_identifier(mid, sizeof mid)) { snprintf(why, WHY_LEN, "cannot find this binary's file name"); goto fail; }
    join(file, sizeof file, resources, "slavemodule.txt");
    char *text = read_text(file, 1 << 16);
    int named = text && first_entry(text, module, sizeof module);
    free(text);
    if (!named) {
        snprintf(why, WHY_LEN, "the resource folder %s holds no model: %s is missing or empty", resources, file);
        goto fail;
    }
    char script[600];
    snprintf(script, sizeof script, "%s.py", module);
    join(file, sizeof file, resources, script);
    if (!is_file(file)) {
        snprintf(why, WHY_LEN, "the resource folder %s holds no model: %s is missing", resources, file);
        goto fail;
    }
    if (!check_guid(resources, fmuGUID, why, WHY_LEN)) goto fail;
    if (!ensure_python(resources, why, WHY_LEN)) {
        char *msg = (char *)malloc(WHY_LEN + 256);
        if (msg) {
            snprintf(msg, WHY_LEN + 256, "fmi2Instantiate: no usable Python runtime; tried, in order:%s\n"
                     "Set FMIKIT_PYTHON to a Python executable or libpython, or name one in %s%cfmikit%cpython.txt",
                     why, resources, PATH_SEP, PATH_SEP);
            log_cb(functions, name, fmi2Error, ERR, "%s", msg);
            free(msg);
        }
        goto fail_quiet;
    }
    s = (Instance *)calloc(1, sizeof(Instance));
    if (!s) goto fail_quiet;
    if (functions) { s->cb = *functions; s->has_cb = 1; }
    s->name = copy_text(name); s->guid = copy_text(fmuGUID); s->resources = copy_text(resources);
    s->module = copy_text(module); s->model_id = copy_text(mid);
    s->type = fmuType; s->visible = visible; s->logging_on = loggingOn;
    if (!s->name || !s->guid || !s->resources || !s->module || !s->model_id) goto fail_quiet;
    int g = py.GILState_Ensure();
    int ok = create_slave(s);
    py.GILState_Release(g);
    if (!ok) {
        release_slave(s);
        log_cb(functions, name, fmi2Error, ERR, "fmi2Instantiate: the model %s could not be created (%s)", mid, py_origin);
        goto fail_quiet;
    }
    s->state = FS_INSTANTIATED;
    free(why); free(resources);
    return (fmi2Component)s;
fail:
    log_cb(functions, name, fmi2Error, ERR, "fmi2Instantiate: %s", why);
fail_quiet:
    if (s) {
        free(s->name); free(s->guid); free(s->resources); free(s->module); free(s->model_id);
        free(s);
    }
    free(why); free(resources);
    return NULL;
}

FMI2_Export void fmi2FreeInstance(fmi2Component c) {
    Instance *s = (Instance *)c;
    if (!s) return;
    release_slave(s);
    free(s->name); free(s->guid); free(s->resources); free(s->module); free(s->model_id);
    free(s);
}

FMI2_Export fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                                           const fmi2String categories[]) {
    ENTER("fmi2SetDebugLogging", M_ANY_ALIVE)
    (void)nCategories; (void)categories;   /* categories are not filtered: fmi2OK messages follow loggingOn */
    s->logging_on = loggingOn;
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                                           fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
    ENTER("fmi2SetupExperiment", M_INSTANTIATED)
    NEED_PYTHON(s)
    int g = py.GILState_Ensure();
    PyObj *t0 = py.Float_FromDouble(startTime);
    PyObj *t1 = stopTimeDefined ? py.Float_FromDouble(stopTime) : (py.IncRef(py.None_), py.None_);
    PyObj *tol = toleranceDefined ? py.Float_FromDouble(tolerance) : (py.IncRef(py.None_), py.None_);
    fmi2Status st = fmi2Error;
    if (t0 && t1 && tol) st = simple_call(s, "fmi2SetupExperiment", "setup_experiment", t0, t1, tol);
    else report_exception(s, "fmi2SetupExperiment");
    if (t0) py.DecRef(t0);
    if (t1) py.DecRef(t1);
    if (tol) py.DecRef(tol);
    py.GILState_Release(g);
    return finish(s, st);
}

FMI2_Export fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    ENTER("fmi2EnterInitializationMode", M_INSTANTIATED)
    NEED_PYTHON(s)
    int g = py.GILState_Ensure();
    fmi2Status st = simple_call(s, "fmi2EnterInitializationMode", "enter_initialization_mode", NULL, NULL, NULL);
    py.GILState_Release(g);
    if (st <= fmi2Warning) s->state = FS_INIT_MODE;
    return st;
}

FMI2_Export fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    ENTER("fmi2ExitInitializationMode", M_INIT)
    NEED_PYTHON(s)
    int g = py.GILState_Ensure();
    fmi2Status st = simple_call(s, "fmi2ExitInitializationMode", "exit_initialization_mode", NULL, NULL, NULL);
    py.GILState_Release(g);
    if (st <= fmi2Warning) s->state = FS_STEP_COMPLETE;
    return st;
}

FMI2_Export fmi2Status fmi2Terminate(fmi2Component c) {
    ENTER("fmi2Terminate", M_STEP | M_FAILED)
    NEED_PYTHON(s)
    int g = py.GILState_Ensure();
    fmi2Status st = simple_call(s, "fmi2Terminate", "terminate", NULL, NULL, NULL);
    py.GILState_Release(g);
    if (st != fmi2Fatal) s->state = FS_TERMINATED;
    return st;
}

/* A fresh slave object with the original fmi2Instantiate arguments; also revives an instance whose
 * calls failed with fmi2Error (not one that failed fatally). */
FMI2_Export fmi2Status fmi2Reset(fmi2Component c) {
    ENTER("fmi2Reset", M_ANY_ALIVE)
    NEED_PYTHON(s)
    release_slave(s);
    int g = py.GILState_Ensure();
    int ok = create_slave(s);
    py.GILState_Release(g);
    s->last_successful_time = 0.0;
    if (!s->slave) {
        say(s, fmi2Fatal, "fmi2Reset: the model could not be re-created");
        return finish(s, fmi2Fatal);
    }
    s->state = FS_INSTANTIATED;
    return finish(s, ok ? fmi2OK : fmi2Error);
}

/* ---- Reals, with the fast path ---------------------------------------------------------------- */
static PyObj *vr_list(const fmi2ValueReference vr[], size_t nvr) {
    PyObj *l = py.List_New((py_ssize)nvr);
    if (!l) return NULL;
    for (size_t i = 0; i < nvr; i++) {
        PyObj *x = py.Long_FromSize_t(vr[i]);
        if (!x) { py.DecRef(l); return NULL; }
        py.List_SetItem(l, (py_ssize)i, x);
    }
    return l;
}

/* Values read in C (GIL held): exactly what get_real returns. Stale outputs are first brought up to date
   by the slave's _fmi_refresh() (*refreshed = 1: the caller drains the log; it returned False: an error is
   logged, the values are NaN, as get_real gives them). 0: get_real must answer (no table, a stopped
   instance, a value reference out of range or of a variable that is not a Real: _fmi_is_real). */
static int direct_get(Instance *s, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[], int *refreshed) {
    int done = 0;
    PyObj *vals = py.Object_GetAttr(s->slave, s->a_values);
    PyObj *stale = py.Object_GetAttr(s->slave, s->a_stale);
    PyObj *fail = py.Object_GetAttr(s->slave, s->a_failure);
    PyObj *isreal = py.Object_GetAttr(s->slave, s->a_is_real);
    py_ssize len = vals ? py.List_Size(vals) : -1;
    int in_range = len >= 0 && isreal && py.List_Size(isreal) == len;
    for (size_t i = 0; in_range && i < nvr; i++)
        in_range = vr[i] < (size_t)len && py.List_GetItem(isreal, (py_ssize)vr[i]) == py.True_;
    if (in_range && fail == py.None_ && stale && stale != py.False_ && s->can_refresh && !py.Err_Occurred()) {
        PyObj *r = py.Object_CallMethodObjArgs(s->slave, s->m_refresh, NULL);
        *refreshed = 1;
        if (!r) {
            report_exception(s, "fmi2GetReal");
            r = py.False_;
            py.IncRef(r);
        }
        if (r == py.True_) {
            /* _refresh replaces no table: the list read above holds the new outputs */
            if (stale) py.DecRef(stale);
            stale = py.False_;
            py.IncRef(stale);
        } else {
            for (size_t i = 0; i < nvr; i++) value[i] = NAN;
            done = 1;
        }
        py.DecRef(r);
    }
    if (!done && in_range && stale == py.False_ && fail == py.None_) {
        done = 1;
        for (size_t i = 0; i < nvr; i++) value[i] = py.Float_AsDouble(py.List_GetItem(vals, (py_ssize)vr[i]));
    }
    if (py.Err_Occurred()) { py.Err_Clear(); done = 0; }
    if (vals) py.DecRef(vals);
    if (stale) py.DecRef(stale);
    if (fail) py.DecRef(fail);
    if (isreal) py.DecRef(isreal);
    return done;
}

/* Finite inputs written in C (GIL held): exactly what set_real does in that case. */
static int direct_set(Instance *s, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) {
    int done = 0;
    PyObj *vals = py.Object_GetAttr(s->slave, s->a_values);
    PyObj *isin = py.Object_GetAttr(s->slave, s->a_is_input);
    PyObj *fail = py.Object_GetAttr(s->slave, s->a_failure);
    if (vals && isin && fail == py.None_) {
        py_ssize len = py.List_Size(vals);
        done = len >= 0 && py.List_Size(isin) == len;
        for (size_t i = 0; done && i < nvr; i++)
            done = vr[i] < (size_t)len && py.List_GetItem(isin, (py_ssize)vr[i]) == py.True_ && isfinite(value[i]);
        for (size_t i = 0; done && i < nvr; i++) {
            PyObj *x = py.Float_FromDouble(value[i]);
            if (!x || py.List_SetItem(vals, (py_ssize)vr[i], x) != 0) done = 0;   /* steals x */
        }
        if (done && s->feedthrough && py.Object_SetAttr(s->slave, s->a_stale, py.True_) != 0) done = 0;
    }
    if (py.Err_Occurred()) { py.Err_Clear(); done = 0; }
    if (vals) py.DecRef(vals);
    if (isin) py.DecRef(isin);
    if (fail) py.DecRef(fail);
    return done;
}

#define GET_STATES (M_INIT | M_STEP | M_FAILED | M_TERMINATED)
#define SET_STATES (M_INSTANTIATED | M_INIT | M_STEP)

#define CHECK_VR(fn)                                                              \
    if (nvr == 0) return fmi2OK;                                                  \
    if (!vr || !value) { say(s, fmi2Error, "%s: NULL value reference or value array", fn); return fmi2Error; }

/* Calls slave.<getter>(vrs) and hands each element to `take` (GIL held). */
typedef int (*take_fn)(Instance *, PyObj *item, size_t i, void *out);

static fmi2Status get_values(Instance *s, const char *fn, const char *getter, const fmi2ValueReference vr[],
                             size_t nvr, void *out, take_fn take) {
    PyObj *vrs = vr_list(vr, nvr);
    PyObj *r = vrs ? call_slave(s, fn, getter, vrs, NULL, NULL) : NULL;
    if (vrs) py.DecRef(vrs);
    else report_exception(s, fn);
    if (r) {
        py_ssize n = py.List_Size(r);
        if (n != (py_ssize)nvr) {
            if (py.Err_Occurred()) py.Err_Clear();
            say(s, fmi2Error, "%s: the model returned %ld values for %lu value references (a list is expected)", fn,
                (long)n, (unsigned long)nvr);
        } else {
            for (size_t i = 0; i < nvr; i++) {
                if (!take(s, py.List_GetItem(r, (py_ssize)i), i, out)) {
                    report_exception(s, fn);
                    break;
                }
            }
        }
        py.DecRef(r);
    }
    drain_log(s);
    return finish(s, fmi2OK);
}

static int take_real(Instance *s, PyObj *item, size_t i, void *out) {
    (void)s;
    double x = py.Float_AsDouble(item);
    if (x == -1.0 && py.Err_Occurred()) return 0;
    ((fmi2Real *)out)[i] = x;
    return 1;
}
static int take_integer(Instance *s, PyObj *item, size_t i, void *out) {
    (void)s;
    long x = py.Long_AsLong(item);
    if (x == -1 && py.Err_Occurred()) return 0;
    ((fmi2Integer *)out)[i] = (fmi2Integer)x;
    return 1;
}
static int take_boolean(Instance *s, PyObj *item, size_t i, void *out) {
    (void)s;
    int x = py.Object_IsTrue(item);
    if (x < 0) return 0;
    ((fmi2Boolean *)out)[i] = x ? fmi2True : fmi2False;
    return 1;
}
static int take_string(Instance *s, PyObj *item, size_t i, void *out) {
    PyObj *str = py.Object_Str(item);
    const char *t = str ? py.Unicode_AsUTF8(str) : NULL;
    if (!t) { if (str) py.DecRef(str); return 0; }
    /* the text stays valid until the next fmi2GetString or fmi2FreeInstance: kept in s->strings */
    if (py.List_SetItem(s->strings, (py_ssize)i, str) != 0) return 0;   /* steals str */
    ((fmi2String *)out)[i] = t;
    return 1;
}

FMI2_Export fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
    ENTER("fmi2GetReal", GET_STATES)
    CHECK_VR("fmi2GetReal")
    NEED_PYTHON(s)
    int g = py.GILState_Ensure();
    int refreshed = 0;
    if (s->fast && direct_get(s, vr, nvr, value, &refreshed)) {
        fmi2Status st = fmi2OK;
        if (refreshed) { drain_log(s); st = finish(s, fmi2OK); }
        py.GILState_Release(g);
        return st;
    }
    fmi2Status st = get_values(s, "fmi2GetReal", "get_real", vr, nvr, value, take_real);
    py.GILState_Release(g);
    return st;
}

FMI2_Export fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[]) {
    ENTER("fmi2GetInteger", GET_STATES)
    CHECK_VR("fmi2GetInteger")
    NEED_PYTHON(s)
    int g = py.GILState_Ensure();
    fmi2Status st = get_values(s, "fmi2GetInteger", "get_integer", vr, nvr, value, take_integer);
    py.GILState_Release(g);
    return st;
}

FMI2_Export fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[]) {
    ENTER("fmi2GetBoolean", GET_STATES)
    CHECK_VR("fmi2GetBoolean")
    NEED_PYTHON(s)
    int g = py.GILState_Ensure();
    fmi2Status st = get_values(s, "fmi2GetBoolean", "get_boolean", vr, nvr, value, take_boolean);
    py.GILState_Release(g);
    return st;
}

FMI2_Export fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2String value[]) {
    ENTER("fmi2GetString", GET_STATES)
    CHECK_VR("fmi2GetString")
    NEED_PYTHON(s)
    int g = py.GILState_Ensure();
    if (s->strings) py.DecRef(s->strings);
    s->strings = py.List_New((py_ssize)nvr);
    fmi2Status st;
    if (!s->strings) { report_exception(s, "fmi2GetString"); st = finish(s, fmi2Error); }
    else {
        for (size_t i = 0; i < nvr; i++) { py.IncRef(py.None_); py.List_SetItem(s->strings, (py_ssize)i, py.None_); }
        st = get_values(s, "fmi2GetString", "get_string", vr, nvr, (void *)value, take_string);
    }
    py.GILState_Release(g);
    return st;
}

/* Calls slave.<setter>(vrs, values) with values built by `make` (GIL held). */
typedef PyObj *(*make_fn)(const void *values, size_t i);

static fmi2Status set_values(Instance *s, const char *fn, const char *setter, const fmi2ValueReference vr[],
                             size_t nvr, const void *values, make_fn make) {
    PyObj *vrs = vr_list(vr, nvr);
    PyObj *vals = py.List_New((py_ssize)nvr);
    int built = vrs && vals;
    for (size_t i = 0; built && i < nvr; i++) {
        PyObj *x = make(values, i);
        if (!x) built = 0;
        else py.List_SetItem(vals, (py_ssize)i, x);
    }
    if (built) {
        PyObj *r = call_slave(s, fn, setter, vrs, vals, NULL);
        if (r) py.DecRef(r);
    } else {
        report_exception(s, fn);
    }
    if (vrs) py.DecRef(vrs);
    if (vals) py.DecRef(vals);
    drain_log(s);
    return finish(s, fmi2OK);
}

static PyObj *make_real(const void *v, size_t i) { return py.Float_FromDouble(((const fmi2Real *)v)[i]); }
static PyObj *make_integer(const void *v, size_t i) { return py.Long_FromLong((long)((const fmi2Integer *)v)[i]); }
static PyObj *make_boolean(const void *v, size_t i) { return py.Bool_FromLong(((const fmi2Boolean *)v)[i] ? 1 : 0); }
static PyObj *make_string(const void *v, size_t i) {
    const char *t = ((const fmi2String *)v)[i];
    if (!t) { py.IncRef(py.None_); return py.None_; }
    return py.Unicode_FromString(t);
}

FMI2_Export fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) {
    ENTER("fmi2SetReal", SET_STATES)
    CHECK_VR("fmi2SetReal")
    NEED_PYTHON(s)
    int g = py.GILState_Ensure();
    if (s->fast && direct_set(s, vr, nvr, value)) { py.GILState_Release(g); return fmi2OK; }
    fmi2Status st = set_values(s, "fmi2SetReal", "set_real", vr, nvr, value, make_real);
    py.GILState_Release(g);
    return st;
}

FMI2_Export fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[]) {
    ENTER("fmi2SetInteger", SET_STATES)
    CHECK_VR("fmi2SetInteger")
    NEED_PYTHON(s)
    int g = py.GILState_Ensure();
    fmi2Status st = set_values(s, "fmi2SetInteger", "set_integer", vr, nvr, value, make_integer);
    py.GILState_Release(g);
    return st;
}

FMI2_Export fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[]) {
    ENTER("fmi2SetBoolean", SET_STATES)
    CHECK_VR("fmi2SetBoolean")
    NEED_PYTHON(s)
    int g = py.GILState_Ensure();
    fmi2Status st = set_values(s, "fmi2SetBoolean", "set_boolean", vr, nvr, value, make_boolean);
    py.GILState_Release(g);
    return st;
}

FMI2_Export fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[]) {
    ENTER("fmi2SetString", SET_STATES)
    CHECK_VR("fmi2SetString")
    NEED_PYTHON(s)
    int g = py.GILState_Ensure();
    fmi2Status st = set_values(s, "fmi2SetString", "set_string", vr, nvr, (const void *)value, make_string);
    py.GILState_Release(g);
    return st;
}

FMI2_Export fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint,
                                  fmi2Real communicationStepSize, fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    ENTER("fmi2DoStep", M_STEP)
    (void)noSetFMUStatePriorToCurrentPoint;
    NEED_PYTHON(s)
    int g = py.GILState_Ensure();
    PyObj *pt = py.Float_FromDouble(currentCommunicationPoint), *ph = py.Float_FromDouble(communicationStepSize);
    fmi2Status st = fmi2OK;
    PyObj *r = (pt && ph) ? py.Object_CallMethodObjArgs(s->slave, s->m_step, pt, ph, NULL) : NULL;
    if (!r) {
        report_exception(s, "fmi2DoStep");
    } else {
        int ok = py.Object_IsTrue(r);
        py.DecRef(r);
        if (ok == 0) {
            st = fmi2Discard;   /* as pythonfmu: a falsy do_step result */
            say(s, fmi2Discard, "fmi2DoStep: the model did not complete the step from t = %.17g s (do_step "
                "returned a false value)", currentCommunicationPoint);
        } else if (ok < 0) {
            report_exception(s, "fmi2DoStep");
        }
    }
    if (pt) py.DecRef(pt);
    if (ph) py.DecRef(ph);
    drain_log(s);
    py.GILState_Release(g);
    st = finish(s, st);
    if (st <= fmi2Warning) s->last_successful_time = currentCommunicationPoint + communicationStepSize;
    else if (st == fmi2Discard) s->state = FS_STEP_FAILED;
    return st;
}

FMI2_Export fmi2Status fmi2CancelStep(fmi2Component c) {
    ENTER("fmi2CancelStep", 0)
    return fmi2Error;
}

/* ---- FMU state ---------------------------------------------------------------------------------- */
static SavedState *as_saved(Instance *s, const char *fn, fmi2FMUstate st) {
    SavedState *x = (SavedState *)st;
    if (!x || x->magic != STATE_MAGIC || !x->state) {
        say(s, fmi2Error, "%s: not an FMU state of this FMU (NULL or already freed)", fn);
        return NULL;
    }
    return x;
}

static SavedState *wrap_state(PyObj *obj) {
    SavedState *x = (SavedState *)calloc(1, sizeof(SavedState));
    if (!x) return NULL;
    x->magic = STATE_MAGIC;
    x->state = obj;
    return x;
}

/* Stores a new state object (and its FMI state) into *FMUstate, reusing an existing one (FMI 2.0). */
static int store_state(fmi2FMUstate *FMUstate, PyObj *obj, int has_machine, int machine, double t) {
    SavedState *x = (SavedState *)*FMUstate;
    if (x && x->magic == STATE_MAGIC && x->state) {
        py.DecRef(x->state);
        x->state = obj;
    } else {
        x = wrap_state(obj);
        if (!x) return 0;
        *FMUstate = (fmi2FMUstate)x;
    }
    x->has_machine = has_machine;
    x->machine = machine;
    x->last_successful_time = t;
    return 1;
}

FMI2_Export fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    ENTER("fmi2GetFMUstate", M_ANY_ALIVE)
    if (!FMUstate) { say(s, fmi2Error, "fmi2GetFMUstate: FMUstate is NULL"); return fmi2Error; }
    NEED_PYTHON(s)
    int g = py.GILState_Ensure();
    PyObj *r = call_slave(s, "fmi2GetFMUstate", "_get_fmu_state", NULL, NULL, NULL);
    drain_log(s);
    fmi2Status st = finish(s, fmi2OK);
    if (r && st < fmi2Error) {
        if (!store_state(FMUstate, r, 1, (int)s->state, s->last_successful_time)) {
            py.DecRef(r);
            say(s, fmi2Error, "fmi2GetFMUstate: out of memory");
            st = finish(s, fmi2Error);
        }
    } else if (r) {
        py.DecRef(r);
    }
    py.GILState_Release(g);
    return st;
}

FMI2_Export fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate) {
    ENTER("fmi2SetFMUstate", M_ANY_ALIVE)
    NEED_PYTHON(s)
    SavedState *x = as_saved(s, "fmi2SetFMUstate", FMUstate);
    if (!x) return fmi2Error;
    int g = py.GILState_Ensure();
    fmi2Status st = simple_call(s, "fmi2SetFMUstate", "_set_fmu_state", x->state, NULL, NULL);
    py.GILState_Release(g);
    if (st <= fmi2Warning) {
        if (x->has_machine) {
            s->state = (State)x->machine;
            s->last_successful_time = x->last_successful_time;
        } else if (s->state == FS_INSTANTIATED || s->state == FS_INIT_MODE || s->state == FS_STEP_FAILED) {
            s->state = FS_STEP_COMPLETE;   /* serialized states are taken after initialization */
        }
    }
    return st;
}

FMI2_Export fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    Instance *s = (Instance *)c;
    if (!s) return fmi2Error;
    s->worst = fmi2OK;
    if (!FMUstate || !*FMUstate) return fmi2OK;
    SavedState *x = (SavedState *)*FMUstate;
    if (x->magic != STATE_MAGIC) { say(s, fmi2Error, "fmi2FreeFMUstate: not an FMU state of this FMU"); return fmi2Error; }
    if (x->state && py_alive()) {
        int g = py.GILState_Ensure();
        py.DecRef(x->state);
        py.GILState_Release(g);
    }
    x->magic = 0;
    x->state = NULL;
    free(x);
    *FMUstate = NULL;
    return fmi2OK;
}

/* bytes of a state through the slave class's _fmu_state_to_bytes (GIL held); new reference */
static PyObj *state_bytes(Instance *s, const char *fn, SavedState *x) {
    PyObj *name = py.Unicode_InternFromString("_fmu_state_to_bytes");
    PyObj *b = name ? py.Object_CallMethodObjArgs(s->cls, name, x->state, NULL) : NULL;
    if (name) py.DecRef(name);
    if (!b) report_exception(s, fn);
    return b;
}

FMI2_Export fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate, size_t *size) {
    ENTER("fmi2SerializedFMUstateSize", M_ANY_ALIVE)
    if (!size) { say(s, fmi2Error, "fmi2SerializedFMUstateSize: size is NULL"); return fmi2Error; }
    NEED_PYTHON(s)
    SavedState *x = as_saved(s, "fmi2SerializedFMUstateSize", FMUstate);
    if (!x) return fmi2Error;
    int g = py.GILState_Ensure();
    PyObj *b = state_bytes(s, "fmi2SerializedFMUstateSize", x);
    char *data = NULL;
    py_ssize n = 0;
    if (b) {
        if (py.Bytes_AsStringAndSize(b, &data, &n) == 0) *size = (size_t)n;
        else report_exception(s, "fmi2SerializedFMUstateSize");
        py.DecRef(b);
    }
    drain_log(s);
    py.GILState_Release(g);
    return finish(s, fmi2OK);
}

FMI2_Export fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate, fmi2Byte serializedState[], size_t size) {
    ENTER("fmi2SerializeFMUstate", M_ANY_ALIVE)
    if (!serializedState && size) { say(s, fmi2Error, "fmi2SerializeFMUstate: serializedState is NULL"); return fmi2Error; }
    NEED_PYTHON(s)
    SavedState *x = as_saved(s, "fmi2SerializeFMUstate", FMUstate);
    if (!x) return fmi2Error;
    int g = py.GILState_Ensure();
    PyObj *b = state_bytes(s, "fmi2SerializeFMUstate", x);
    char *data = NULL;
    py_ssize n = 0;
    if (b) {
        if (py.Bytes_AsStringAndSize(b, &data, &n) != 0) report_exception(s, "fmi2SerializeFMUstate");
        else if ((size_t)n != size)
            say(s, fmi2Error, "fmi2SerializeFMUstate: the buffer has %lu bytes, the state %lu (ask "
                "fmi2SerializedFMUstateSize first)", (unsigned long)size, (unsigned long)n);
        else memcpy(serializedState, data, size);
        py.DecRef(b);
    }
    drain_log(s);
    py.GILState_Release(g);
    return finish(s, fmi2OK);
}

FMI2_Export fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[], size_t size,
                                               fmi2FMUstate *FMUstate) {
    ENTER("fmi2DeSerializeFMUstate", M_ANY_ALIVE)
    if (!FMUstate || (!serializedState && size)) {
        say(s, fmi2Error, "fmi2DeSerializeFMUstate: NULL argument");
        return fmi2Error;
    }
    NEED_PYTHON(s)
    int g = py.GILState_Ensure();
    PyObj *b = py.Bytes_FromStringAndSize(serializedState ? serializedState : "", (py_ssize)size);
    PyObj *name = py.Unicode_InternFromString("_fmu_state_from_bytes");
    PyObj *r = (b && name) ? py.Object_CallMethodObjArgs(s->cls, name, b, NULL) : NULL;
    if (!r) report_exception(s, "fmi2DeSerializeFMUstate");
    if (b) py.DecRef(b);
    if (name) py.DecRef(name);
    drain_log(s);
    fmi2Status st = finish(s, fmi2OK);
    if (r && st < fmi2Error) {
        if (!store_state(FMUstate, r, 0, 0, 0.0)) {
            py.DecRef(r);
            say(s, fmi2Error, "fmi2DeSerializeFMUstate: out of memory");
            st = finish(s, fmi2Error);
        }
    } else if (r) {
        py.DecRef(r);
    }
    py.GILState_Release(g);
    return st;
}

/* ---- not provided (the model description says so) ---------------------------------------------- */
FMI2_Export fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[], size_t nUnknown,
                                                    const fmi2ValueReference vKnown_ref[], size_t nKnown,
                                                    const fmi2Real dvKnown[], fmi2Real dvUnknown[]) {
    ENTER("fmi2GetDirectionalDerivative", M_ANY_ALIVE)
    (void)vUnknown_ref; (void)nUnknown; (void)vKnown_ref; (void)nKnown; (void)dvKnown; (void)dvUnknown;
    say(s, fmi2Error, "fmi2GetDirectionalDerivative: not provided by this FMU (providesDirectionalDerivative is false)");
    return fmi2Error;
}

FMI2_Export fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                                   const fmi2Integer order[], const fmi2Real value[]) {
    ENTER("fmi2SetRealInputDerivatives", M_ANY_ALIVE)
    (void)vr; (void)nvr; (void)order; (void)value;
    say(s, fmi2Error, "fmi2SetRealInputDerivatives: not provided by this FMU (canInterpolateInputs is false)");
    return fmi2Error;
}

FMI2_Export fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                                    const fmi2Integer order[], fmi2Real value[]) {
    ENTER("fmi2GetRealOutputDerivatives", M_ANY_ALIVE)
    (void)vr; (void)nvr; (void)order; (void)value;
    say(s, fmi2Error, "fmi2GetRealOutputDerivatives: not provided by this FMU (maxOutputDerivativeOrder is 0)");
    return fmi2Error;
}

/* ---- status ------------------------------------------------------------------------------------ */
#define STATUS_STATES (M_STEP | M_FAILED | M_TERMINATED)

FMI2_Export fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s_kind, fmi2Status *value) {
    ENTER("fmi2GetStatus", STATUS_STATES)
    (void)value;
    say(s, fmi2Error, "fmi2GetStatus(kind %d): this FMU never returns fmi2Pending (no asynchronous steps)", (int)s_kind);
    return fmi2Error;
}

FMI2_Export fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s_kind, fmi2Real *value) {
    ENTER("fmi2GetRealStatus", STATUS_STATES)
    if (s_kind != fmi2LastSuccessfulTime || !value) {
        say(s, fmi2Error, "fmi2GetRealStatus: only fmi2LastSuccessfulTime is provided (kind %d asked)", (int)s_kind);
        return fmi2Error;
    }
    *value = s->last_successful_time;
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s_kind, fmi2Integer *value) {
    ENTER("fmi2GetIntegerStatus", STATUS_STATES)
    (void)value;
    say(s, fmi2Error, "fmi2GetIntegerStatus: FMI 2.0 defines no Integer status (kind %d asked)", (int)s_kind);
    return fmi2Error;
}

FMI2_Export fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s_kind, fmi2Boolean *value) {
    ENTER("fmi2GetBooleanStatus", STATUS_STATES)
    if (s_kind != fmi2Terminated || !value) {
        say(s, fmi2Error, "fmi2GetBooleanStatus: only fmi2Terminated is provided (kind %d asked)", (int)s_kind);
        return fmi2Error;
    }
    *value = fmi2False;   /* the model never asks to end the simulation */
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s_kind, fmi2String *value) {
    ENTER("fmi2GetStringStatus", STATUS_STATES)
    (void)value;
    say(s, fmi2Error, "fmi2GetStringStatus: this FMU never returns fmi2Pending (kind %d asked)", (int)s_kind);
    return fmi2Error;
}
