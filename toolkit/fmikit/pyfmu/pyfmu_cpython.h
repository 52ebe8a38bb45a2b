/*
 * The Python C API of the Python FMU binaries, as function pointers resolved at run time (dlsym /
 * GetProcAddress): no Python headers, no libpython link, so one source cross-compiles for every platform
 * and the binary loads in any host. `py` is filled by pf_bind_api from the library a runtime comes from
 * (pyfmu_discovery.c); every other unit calls Python through it, with the GIL held.
 */
#ifndef PYFMU_CPYTHON_H
#define PYFMU_CPYTHON_H

#include <stddef.h>
#include <stdint.h>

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
#if PF_FMI3_TYPES
    /* FMI 3.0's 64-bit integers, exact (a C long has 32 bits on Windows) */
    PyObj *(*Long_FromLongLong)(long long);
    PyObj *(*Long_FromUnsignedLongLong)(unsigned long long);
    long long (*Long_AsLongLong)(PyObj *);
    unsigned long long (*Long_AsUnsignedLongLong)(PyObj *);
    void (*Err_SetString)(PyObj *, const char *);
    PyObj **Exc_OverflowError;    /* the address of PyExc_OverflowError: a value beyond its C type */
#endif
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
    PyObj *create, *describe;   /* helper functions of the runtime module (pyfmu_slave.c; owned) */
} PyApi;

#define PY_ORIGIN_LEN (4096 + 64)
extern PyApi py;
extern char py_origin[PY_ORIGIN_LEN];   /* which runtime is in use, for messages */

/* A symbol of library `lib` (NULL: the process). */
void *pf_lib_sym(void *lib, const char *name);
/* Resolve the API from `lib` into `py`; 0 with the first missing name in why. */
int pf_bind_api(void *lib, char *why, size_t why_size);
/* The interpreter is bound, initialized and not finalizing (a Python host may be exiting); inline:
 * every FMI call asks. */
static inline int py_alive(void) {
    return py.ok && py.IsInitialized() && !(py.IsFinalizing && py.IsFinalizing());
}

/* The lock that serialises starting a runtime (one per process). */
void pf_lock_runtime(void);
void pf_unlock_runtime(void);

#endif
