"""The master's step loop in C over the FMI function pointers (``native_loop.c``).

It runs the same bound call lists as :meth:`fmikit.master.execution.Simulation._steps` (same orderings,
buffers, call sequence, time arithmetic) and fills the recorder's rows at its decimation; observers other
than the recorder are called from Python at the end of each native chunk, which ends where one of them is
due. A status != fmi2OK stops the C loop where it happened: the Simulation logs a warning and resumes
there, or raises its SimulationError naming instance, call, time and step.

The library is compiled once per process with ``python -m ziglang cc`` (the FMU binaries' compiler and
flags) into a temporary folder removed at exit. Calls through ``ctypes.CDLL`` release the GIL for the
whole chunk; ``ctypes.PyDLL`` keeps it (a pythonfmu FMU takes the GIL itself, so either works with it).
"""
from __future__ import annotations

import atexit
import ctypes
import functools
import hashlib
import platform as _platform
import shutil
import sys
import tempfile
from ctypes import POINTER, Structure, c_bool, c_double, c_int, c_longlong, c_size_t, c_uint, c_void_p, c_ssize_t
from pathlib import Path

import numpy as np

SOURCE = Path(__file__).resolve().parent / "native_loop.c"

OP_FMI2, OP_GATHER, OP_FMI3 = 0, 1, 2

#: steps per call of the C loop at most: Python sees signals (Ctrl-C) between calls
MAX_CHUNK = 1 << 16


class NativeLoopUnavailable(RuntimeError):
    """The C loop cannot be built or used here (no compiler for this platform, unsupported layout)."""


class _Op(Structure):
    _fields_ = [("kind", c_int), ("fn", c_void_p), ("component", c_void_p), ("vrs", POINTER(c_uint)),
                ("n", c_size_t), ("buf", POINTER(c_double)), ("src", POINTER(c_double)),
                ("index", POINTER(c_ssize_t)), ("n_values", c_size_t)]


class _Step3Out(Structure):
    """fmi3DoStep's out arguments of one FMI 3.0 instance (nl_step3_out)."""
    _fields_ = [("event_handling_needed", c_bool), ("terminate_simulation", c_bool), ("early_return", c_bool),
                ("last_successful_time", c_double)]


class _Loop(Structure):
    _fields_ = [("n_dosteps", c_size_t), ("dostep_fns", POINTER(c_void_p)),
                ("dostep_components", POINTER(c_void_p)), ("dostep3_out", POINTER(POINTER(_Step3Out))),
                ("n_ops", c_size_t), ("ops", POINTER(_Op)),
                ("n_extra", c_size_t), ("extra", POINTER(_Op)), ("t0", c_double), ("h", c_double),
                ("no_prior_state", c_int), ("record_every", c_longlong), ("rows", POINTER(c_double)),
                ("n_cols", c_size_t), ("values", POINTER(c_double)), ("columns", POINTER(c_ssize_t))]


class _Progress(Structure):
    _fields_ = [("n", c_longlong), ("pos", c_longlong), ("rows", c_longlong), ("status", c_int),
                ("failed_pos", c_longlong)]


def _platform_key():
    machine = _platform.machine().lower()
    if machine not in ("x86_64", "amd64"):
        return None
    return {"linux": "linux64", "win32": "win64"}.get(sys.platform)


@functools.lru_cache(maxsize=None)
def _library_path(source_digest: str) -> str:
    from fmikit.native.cs.build import NativeBuildError, PLATFORMS, compile_shared_library
    key = _platform_key()
    if key is None:
        raise NativeLoopUnavailable(f"no build of the native loop for {sys.platform}/{_platform.machine()}")
    folder = Path(tempfile.mkdtemp(prefix="fmikit_native_loop_"))
    atexit.register(shutil.rmtree, folder, True)
    out = folder / f"fmikit_native_loop{PLATFORMS[key][1]}"
    try:
        compile_shared_library(key, [SOURCE], [], out)
    except (NativeBuildError, OSError) as e:
        raise NativeLoopUnavailable(f"the native loop did not compile: {e}") from e
    return str(out)


@functools.lru_cache(maxsize=None)
def library(keep_gil: bool):
    """The loaded library (PyDLL if keep_gil, else CDLL); compiled at the first call in a process."""
    path = _library_path(hashlib.sha256(SOURCE.read_bytes()).hexdigest())
    lib = (ctypes.PyDLL if keep_gil else ctypes.CDLL)(path)
    fn = lib.fmikit_native_loop_run
    fn.argtypes = [POINTER(_Loop), POINTER(_Progress), c_longlong]
    fn.restype = c_int
    return fn


def _address(f) -> int:
    return ctypes.cast(f, c_void_p).value


def _fmi_op(f, component, vrs, buf, n_values) -> _Op:
    """An fmi*Get/Set op; ``n_values`` None for FMI 2.0, the number of values (c_size_t) for FMI 3.0."""
    return _Op(OP_FMI2 if n_values is None else OP_FMI3, _address(f), component.value,
               ctypes.cast(vrs, POINTER(c_uint)), len(vrs), ctypes.cast(buf, POINTER(c_double)), None, None,
               0 if n_values is None else n_values.value)


class NativeLoop:
    """The C loop over one Simulation's bound call lists (built by ``Simulation._bind``).

    ops: the step's call list (f, c, vrs, k, buf, inst, fname, n_values) with the gathers ``(_gather, moves,
    takes, S_np, None, "", "gather", None)``; dosteps: (f, c, inst, binding instance); extra_ops: the
    recorder's extra reads (empty when it reads none); recorder: the TimeSeriesObserver after start().
    """

    def __init__(self, dosteps, ops, extra_ops, layout, recorder, t0, h, no_prior_state, keep_gil,
                 gather_fn):
        self._run = library(keep_gil)
        self._keep = []                           # arrays the C structures point into
        S_addr = ctypes.addressof(layout.S)
        dsize = ctypes.sizeof(c_double)
        self.positions = []                       # position in the step sequence -> (inst, fname)

        def gather_ops(moves, takes):
            out = []
            for dst, src, size in moves:          # memmove runs as index gathers of the same values
                first, count, off = (src - S_addr) // dsize, size // dsize, dst
                idx = np.arange(first, first + count, dtype=np.intp)
                self._keep.append(idx)
                out.append(_Op(OP_GATHER, None, None, None, count, ctypes.cast(off, POINTER(c_double)),
                               ctypes.cast(S_addr, POINTER(c_double)), idx.ctypes.data_as(POINTER(c_ssize_t))))
            for idx, view in takes:
                idx = np.ascontiguousarray(idx, dtype=np.intp)
                self._keep.append(idx)
                out.append(_Op(OP_GATHER, None, None, None, len(idx),
                               ctypes.cast(view.ctypes.data, POINTER(c_double)),
                               ctypes.cast(S_addr, POINTER(c_double)), idx.ctypes.data_as(POINTER(c_ssize_t))))
            return out

        fns = (c_void_p * max(len(dosteps), 1))(*[_address(f) for f, _, _, _ in dosteps])
        comps = (c_void_p * max(len(dosteps), 1))(*[c.value for _, c, _, _ in dosteps])
        # FMI 3.0 instances: their out arguments (read back into the instance's flags when it stops)
        self.step3_out = [_Step3Out() if i.terminate_requested is not None else None for _, _, _, i in dosteps]
        outs = (POINTER(_Step3Out) * max(len(dosteps), 1))(*[ctypes.pointer(o) if o is not None else None
                                                             for o in self.step3_out])
        self.positions += [(name, i.DO_STEP) for _, _, name, i in dosteps]

        def flatten(call_list):
            flat = []
            for op in call_list:
                if op[0] is gather_fn:
                    g = gather_ops(op[1], op[2])
                    flat += g
                    self.positions += [("", "gather")] * len(g)
                elif op[6] == "convert":
                    raise NativeLoopUnavailable("the C loop does not convert values between C types (a "
                                                "Boolean or Enumeration between FMI 2.0 and FMI 3.0, a "
                                                "Float32 into a Float64, an integer into a wider one)")
                elif op[6].endswith("Binary"):
                    raise NativeLoopUnavailable("the C loop does not transfer FMI 3.0 Binary values")
                else:
                    f, c, vrs, _k, buf, inst, fname, n_values = op
                    flat.append(_fmi_op(f, c, vrs, buf, n_values))
                    self.positions.append((inst, fname))
            return flat

        step_ops = flatten(ops)
        extra = flatten(extra_ops)
        arr_ops = (_Op * max(len(step_ops), 1))(*step_ops)
        arr_extra = (_Op * max(len(extra), 1))(*extra)
        cols = np.ascontiguousarray(recorder._idx, dtype=np.intp)
        rows = recorder._data
        if not (rows.flags.c_contiguous and rows.dtype == np.float64):
            raise NativeLoopUnavailable("the recorder's array is not a C-contiguous float64 array")
        self._keep += [fns, comps, outs, arr_ops, arr_extra, cols, rows, layout]
        self._loop = _Loop(len(dosteps), fns, comps, outs, len(step_ops), arr_ops, len(extra), arr_extra, t0, h,
                           no_prior_state, recorder.every, rows.ctypes.data_as(POINTER(c_double)),
                           len(recorder.names), ctypes.cast(S_addr, POINTER(c_double)),
                           cols.ctypes.data_as(POINTER(c_ssize_t)))
        self.n_dosteps = len(dosteps)
        self.progress = _Progress(0, 0, 0, 0, 0)

    def run(self, n: int, pos: int, rows: int, end: int):
        """Steps from point n (position pos) to ``end``; returns (status, n, pos, rows)."""
        p = self.progress
        p.n, p.pos, p.rows = n, pos, rows
        st = self._run(ctypes.byref(self._loop), ctypes.byref(p), end)
        return st, p.n, p.pos, p.rows


def all_native(system) -> bool:
    """True when no FMU of the system needs an execution tool (needsExecutionTool="false": no Python in
    the FMU), the case where the C loop is used without being asked."""
    return all(getattr(md.coSimulation, "needsExecutionTool", True) in (False, "false")
               for md in system.model_descriptions.values())


def attach(sim, gather_fn):
    """The NativeLoop of a bound Simulation."""
    if sim.recorder.has_discrete:
        raise NativeLoopUnavailable("the C loop records Real variables only; this recorder records others too")
    extra = sim._extra_ops if id(sim.recorder) in sim._extra_readers else ()
    return NativeLoop(sim._dosteps, sim._step_ops, extra, sim.layout, sim.recorder, sim.t0, sim.h,
                      sim._flag.value, keep_gil=not sim.release_gil, gather_fn=gather_fn)


def _next_due(observers, n: int) -> int:
    """The first point >= n at which one of ``observers`` is due."""
    return min(((n + o.every - 1) // o.every) * o.every for o in observers)


def steps(sim, end: int):
    """Simulation._steps through the C loop: chunks that end where an observer other than the recorder
    is due (it is called from Python there, the recorder too), or at ``end``."""
    loop, others, rec = sim._native_loop, sim.observers[1:], sim.recorder
    n, pos = sim.n, 0
    try:
        while n < end:
            chunk_end = min(end, n + MAX_CHUNK, _next_due(others, n + 1) if others else end)
            while True:
                st, n, pos, rows = loop.run(n, pos, rec.rows, chunk_end)
                rec.rows = rows
                if not st:
                    break
                inst, fname = loop.positions[pos]
                point = n if pos < loop.n_dosteps else n + 1
                sim._fail(st, inst, fname, sim.t0 + point * sim.h, point)   # raises unless a warning
                pos += 1
            if n == _next_due(sim.observers, n):
                sim._observe(n, sim.t0 + n * sim.h)
            else:
                sim._due = _next_due(sim.observers, n)
    finally:
        sim.n = n if pos < loop.n_dosteps else n + 1
