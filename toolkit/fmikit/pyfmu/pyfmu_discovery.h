/*
 * Finding and starting a CPython runtime where the FMU runs (no libpython is linked: the runtime is
 * found at instantiation, docs/RUNTIME.md "Using the FMUs in other tools").
 */
#ifndef PYFMU_DISCOVERY_H
#define PYFMU_DISCOVERY_H

#include <stddef.h>

/* Make a Python runtime available (the first that works: the host's interpreter, FMIKIT_PYTHON,
 * <resources>/fmikit/python.txt, python3/python on PATH, then on Windows the py launcher and the registry,
 * on macOS the framework locations); 0 with every candidate tried, and why, in `tried`. Thread-safe: the
 * first instance of a process starts the runtime, the others find it. */
int pf_ensure_python(const char *resources, char *tried, size_t tried_size);

#endif
