/*
 * The Python C API as function pointers (pyfmu_cpython.h): binding them from a library, and the lock
 * that serialises starting a runtime.
 */
#include "pyfmu_cpython.h"

#include <stdio.h>
#include <string.h>

#ifdef _WIN32
#include <windows.h>
#else
#include <dlfcn.h>
#include <pthread.h>
#endif

PyApi py;
char py_origin[PY_ORIGIN_LEN];

#ifdef _WIN32
static SRWLOCK runtime_lock = SRWLOCK_INIT;
void pf_lock_runtime(void) { AcquireSRWLockExclusive(&runtime_lock); }
void pf_unlock_runtime(void) { ReleaseSRWLockExclusive(&runtime_lock); }
#else
static pthread_mutex_t runtime_lock = PTHREAD_MUTEX_INITIALIZER;
void pf_lock_runtime(void) { pthread_mutex_lock(&runtime_lock); }
void pf_unlock_runtime(void) { pthread_mutex_unlock(&runtime_lock); }
#endif

void *pf_lib_sym(void *lib, const char *name) {
#ifdef _WIN32
    return (void *)GetProcAddress((HMODULE)lib, name);
#else
    return dlsym(lib ? lib : RTLD_DEFAULT, name);
#endif
}

int pf_bind_api(void *lib, char *why, size_t why_size) {
    PyApi a;
    memset(&a, 0, sizeof a);
    a.lib = lib;
#define B(field, name) \
    *(void **)&a.field = pf_lib_sym(lib, name); \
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
#if PF_FMI3_TYPES
    B(Long_FromLongLong, "PyLong_FromLongLong") B(Long_FromUnsignedLongLong, "PyLong_FromUnsignedLongLong")
    B(Long_AsLongLong, "PyLong_AsLongLong") B(Long_AsUnsignedLongLong, "PyLong_AsUnsignedLongLong")
    B(Err_SetString, "PyErr_SetString") B(Exc_OverflowError, "PyExc_OverflowError")
#endif
#undef B
    *(void **)&a.IsFinalizing = pf_lib_sym(lib, "Py_IsFinalizing");
    if (!a.IsFinalizing) *(void **)&a.IsFinalizing = pf_lib_sym(lib, "_Py_IsFinalizing");
    py = a;
    return 1;
}
