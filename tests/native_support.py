"""Helpers of the native-FMU tests: the C twins of armcore compiled into a test library, and the
native FMUs built once per session."""
from __future__ import annotations

import ctypes
from pathlib import Path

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

