"""Helpers of the native-FMU tests: the C twins of armcore compiled into a test library, and the
native FMUs built once per session."""
from __future__ import annotations

import ctypes
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
NATIVE_CORE = ROOT / "armcore" / "native"
CORE_SOURCES = ["arm.c", "disturbance.c", "plant.c", "reference.c", "controller_base.c", "proposed.c",
                "anftsmc16.c", "fntsmc17.c", "sfsmc21.c"]
LAW_INDEX = {"proposed": 0, "anftsmc16": 1, "fntsmc17": 2, "sfsmc21": 3}


def build_core_library(out_dir) -> ctypes.CDLL:
    """tests/native/core_api.c over the C twins, compiled like the FMU binaries (linux64)."""
    from fmikit.native.cs import build as nb
    out = Path(out_dir) / "armcore_native_test.so"
    sources = [NATIVE_CORE / s for s in CORE_SOURCES] + [nb.HERE / "fmikit_util.c", ROOT / "tests" / "native" / "core_api.c"]
    nb.compile_shared_library("linux64", sources, [NATIVE_CORE, nb.HERE], out)
    lib = ctypes.CDLL(str(out))
    D, P, I, C = ctypes.c_double, ctypes.POINTER(ctypes.c_double), ctypes.c_int, ctypes.c_char_p
    lib.t_plant_step.argtypes = [P, P, D, D, D, D, ctypes.POINTER(ctypes.c_longlong), C, I]
    lib.t_plant_derivatives.argtypes = [P, P, D, D, D, P, C, I]
    lib.t_reference.argtypes = [P, D, P, C, I]
    lib.t_controller.argtypes = [I, P, P, P, P, D, P, C, I]
    lib.t_repr.argtypes = [D, C]
    lib.t_repr.restype = ctypes.c_char_p
    return lib


def doubles(values):
    values = [float(v) for v in values]
    return (ctypes.c_double * max(1, len(values)))(*values)


_KEEP = []


def route_fmu_messages_to_the_driver():
    """fmpy's C logger proxy sends every FMU message to the Python logger registered last (the master's,
    once a master ran in this process): register the reliability driver's logger again, on a new struct
    (registering the same struct twice does not work)."""
    from ctypes import byref

    import reliability_driver as rd
    from fmpy import calloc, free
    from fmpy.logging import addLoggerProxy
    cb = rd.fmi2CallbackFunctions()
    cb.logger = rd.fmi2CallbackLoggerTYPE(rd._log)
    cb.allocateMemory = rd.fmi2CallbackAllocateMemoryTYPE(calloc)
    cb.freeMemory = rd.fmi2CallbackFreeMemoryTYPE(free)
    _KEEP.append(cb)
    addLoggerProxy(byref(cb))


@pytest.fixture(scope="module")
def driver_messages_for_this_module():
    """Route FMU messages to the reliability driver for a module, and afterwards leave the driver as if
    unused (no cached callbacks or libraries), so that a later module's first library registers its
    logger last again, as it does when it runs alone."""
    import reliability_driver as rd
    route_fmu_messages_to_the_driver()
    yield
    rd._CALLBACKS = None
    rd._LIBS.clear()
