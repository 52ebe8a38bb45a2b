"""The one FMU binding of fmikit (the master, :mod:`fmikit.check` and :mod:`fmikit.conformance` use it):
extraction (once per FMU file and process), fmpy slaves, raw ctypes function pointers, typed value
access (every FMI 2.0 type), the FMU logger callback and the fmi2Status codes.

Extraction cache: an FMU file is unzipped once per process, keyed by its resolved path, size and
modification time (a rebuilt FMU is extracted again); every instance of it, in any Simulation, loads the
binary from that folder. Folders are removed at exit of the process that extracted them, or earlier by
:func:`release_extractions` once no live instance uses them; a forked child starts with an empty cache.

Logging: fmpy's C logger proxy (which formats the variadic message) keeps one Python callback per
process, the last one registered. Every Simulation therefore registers the same module-level callback
(it lives as long as the process) and messages are routed by ``componentEnvironment`` to their
Simulation's message sink, held weakly: a closed or collected Simulation never receives and never dangles.
A sink made with ``keep_all=True`` also keeps every message, in order (the conformance suite reads them).
"""
from __future__ import annotations

import atexit
import ctypes
import itertools
import logging
import os
import shutil
import tempfile
import threading
import weakref
from ctypes import byref, c_char_p, c_double, c_int, c_uint, c_void_p
from pathlib import Path

log = logging.getLogger("fmikit.master")
fmu_log = logging.getLogger("fmikit.master.fmu")

#: fmi2Status values (FMI 2.0, fmi2FunctionTypes.h)
OK, WARNING, DISCARD, ERROR, FATAL, PENDING = range(6)
STATUS_NAMES = ("fmi2OK", "fmi2Warning", "fmi2Discard", "fmi2Error", "fmi2Fatal", "fmi2Pending")


def status_name(status: int) -> str:
    return STATUS_NAMES[status] if 0 <= status < len(STATUS_NAMES) else f"illegal status {status}"


class InstantiationError(RuntimeError):
    """fmi2Instantiate returned NULL."""


# ----------------------------------------------------------------------------------------------------------
# typed value access
# ----------------------------------------------------------------------------------------------------------

#: the fmi2Get/Set<Type> call of each variable type (an Enumeration is read and set as an Integer)
CALL_TYPE = {"Real": "Real", "Integer": "Integer", "Enumeration": "Integer", "Boolean": "Boolean",
             "String": "String"}
#: the ctypes element of each call's value array, and the conversion of a Python value to it
CTYPES = {"Real": (c_double, float), "Integer": (c_int, int), "Boolean": (c_int, int),
          "String": (c_char_p, lambda x: x.encode("utf-8"))}


def set_values(functions, component, vrs, values, call="Real") -> int:
    """fmi2Set<call> of ``values`` (Python values) on ``vrs``; the status."""
    n = len(vrs)
    ctype, conv = CTYPES[call]
    return functions[f"fmi2Set{call}"](component, (c_uint * n)(*vrs), n, (ctype * n)(*map(conv, values)))


def get_values(functions, component, vrs, call="Real"):
    """(status, [values]) of fmi2Get<call> on ``vrs``, as Python values (float, int, bool, str)."""
    n = len(vrs)
    vals = (CTYPES[call][0] * n)()
    st = functions[f"fmi2Get{call}"](component, (c_uint * n)(*vrs), n, vals)
    if call == "Boolean":
        return st, [bool(x) for x in vals]
    if call == "String":
        return st, [None if x is None else x.decode("utf-8", "replace") for x in vals]
    return st, list(vals)


def set_typed(functions, component, variables, values) -> int:
    """Set ``values`` of the fmpy ``variables`` (one call per FMI type); the worst status."""
    by_call: dict[str, tuple[list, list]] = {}
    for v, x in zip(variables, values):
        vrs, xs = by_call.setdefault(CALL_TYPE[v.type], ([], []))
        vrs.append(v.valueReference)
        xs.append(x)
    return max([set_values(functions, component, vrs, xs, call) for call, (vrs, xs) in by_call.items()],
               default=OK)


def get_typed(functions, component, variables):
    """(worst status, [values]) of the fmpy ``variables``, each of its type (one call per FMI type)."""
    by_call: dict[str, list] = {}
    for k, v in enumerate(variables):
        by_call.setdefault(CALL_TYPE[v.type], []).append(k)
    out: list = [None] * len(variables)
    worst = OK
    for call, ks in by_call.items():
        st, vals = get_values(functions, component, [variables[k].valueReference for k in ks], call)
        worst = max(worst, st)
        for k, x in zip(ks, vals):
            out[k] = x
    return worst, out

# ----------------------------------------------------------------------------------------------------------
# extraction cache
# ----------------------------------------------------------------------------------------------------------

_extracted: dict[tuple, str] = {}        # (path, size, mtime_ns) -> folder
_users: dict[str, int] = {}              # folder -> live instances loaded from it
_lock = threading.Lock()


def extraction(path: Path) -> str:
    """The folder ``path`` is extracted to (extracting it on first use in this process)."""
    from fmpy import extract

    path = Path(path).resolve()
    st = path.stat()
    key = (str(path), st.st_size, st.st_mtime_ns)
    with _lock:
        folder = _extracted.get(key)
        if folder is None:
            folder = tempfile.mkdtemp(prefix=f"fmikit_{path.stem}_")
            try:
                extract(str(path), folder)
            except BaseException:
                shutil.rmtree(folder, ignore_errors=True)
                raise
            _extracted[key] = folder
            _users[folder] = 0
        return folder


def _use(folder: str, delta: int):
    with _lock:
        _users[folder] = _users.get(folder, 0) + delta


def users(folder: str) -> int:
    """How many live instances use the extraction ``folder``."""
    with _lock:
        return _users.get(folder, 0)


#: (folder, model identifier, GUID) -> fmpy slaves whose library is loaded and that hold no instance. fmpy
#: binds the ~40 FMI functions of a slave by introspection (~20 ms a slave on a 2-core machine, more than
#: a short run takes): a freed instance's slave is kept and instantiated again by the next instance.
_idle_slaves: dict[tuple, list] = {}


def _take_slave(folder: str, md, name: str):
    key = (folder, md.coSimulation.modelIdentifier, md.guid)
    with _lock:
        idle = _idle_slaves.get(key)
        if idle:
            slave = idle.pop()
            slave.instanceName = name
            return slave
    return library(md, folder, name)


def _keep_slave(folder: str, md, slave):
    with _lock:
        _idle_slaves.setdefault((folder, md.coSimulation.modelIdentifier, md.guid), []).append(slave)


def release_extractions() -> list[str]:
    """Remove the extraction folders no live instance uses (a later use extracts again), unloading the
    libraries loaded from them; returns them."""
    removed = []
    with _lock:
        for key, folder in list(_extracted.items()):
            if _users.get(folder, 0) <= 0:
                del _extracted[key]
                _users.pop(folder, None)
                for skey in [k for k in _idle_slaves if k[0] == folder]:
                    for slave in _idle_slaves.pop(skey):
                        try:
                            slave.freeLibrary()
                        except Exception:  # noqa: BLE001
                            log.exception("unloading the library of %s failed", folder)
                shutil.rmtree(folder, ignore_errors=True)
                removed.append(folder)
    return removed


@atexit.register
def _remove_all_extractions():
    for folder in list(_extracted.values()):
        shutil.rmtree(folder, ignore_errors=True)


def _forget_after_fork():
    """A forked child starts with an empty cache: the parent's folders stay the parent's to remove."""
    global _lock
    _lock = threading.Lock()
    _extracted.clear()
    _users.clear()
    _idle_slaves.clear()


os.register_at_fork(after_in_child=_forget_after_fork)


# ----------------------------------------------------------------------------------------------------------
# FMU log messages
# ----------------------------------------------------------------------------------------------------------

class MessageSink:
    """Keeps the last fmi2Discard/Error/Fatal message each instance logged (quoted in SimulationError);
    with ``keep_all``, also every message as (instance name, status, text) in ``messages``."""

    def __init__(self, keep_all: bool = False, forward: bool = True):
        self.last: dict[str, str] = {}
        self.messages: list[tuple[str, int, str]] | None = [] if keep_all else None
        #: also log each message to the logger "fmikit.master.fmu"
        self.forward = forward


_SINKS: "weakref.WeakValueDictionary[int, MessageSink]" = weakref.WeakValueDictionary()
_SINK_IDS = itertools.count(1)
_LOG_CALLBACK = None
_FMI_LEVEL = (logging.DEBUG, logging.WARNING, logging.WARNING, logging.ERROR, logging.CRITICAL, logging.INFO)


def _decode(b) -> str:
    return b.decode("utf-8", "replace") if b else ""


def _dispatch_fmu_log(env, instance_name, status, category, message):
    try:
        sink = _SINKS.get(env or 0)
        name, text = _decode(instance_name), _decode(message)
        if sink is None or sink.forward:
            fmu_log.log(_FMI_LEVEL[status] if 0 <= status < len(_FMI_LEVEL) else logging.ERROR,
                        "[%s] %s%s", name, f"{_decode(category)}: " if category else "", text)
        if sink is not None and status >= 2:          # discard, error, fatal: kept for the error message
            sink.last[name] = text
        if sink is not None and sink.messages is not None:
            sink.messages.append((name, status, text))
    except Exception:  # noqa: BLE001 - an exception must never propagate into C
        pass


def callbacks(sink: MessageSink):
    """fmi2CallbackFunctions routing the FMUs' log messages to ``sink`` (keep the returned object alive)."""
    global _LOG_CALLBACK
    from fmpy import calloc, free
    from fmpy.fmi2 import (fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE, fmi2CallbackFunctions,
                           fmi2CallbackLoggerTYPE)

    if _LOG_CALLBACK is None:
        _LOG_CALLBACK = fmi2CallbackLoggerTYPE(_dispatch_fmu_log)
    sink_id = next(_SINK_IDS)
    _SINKS[sink_id] = sink
    cb = fmi2CallbackFunctions()
    cb.componentEnvironment = sink_id
    cb.logger = _LOG_CALLBACK
    cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    try:
        from fmpy.logging import addLoggerProxy   # formats the variadic message in C
        addLoggerProxy(byref(cb))
    except Exception:  # noqa: BLE001 - without the proxy messages arrive unformatted
        pass
    return cb


# ----------------------------------------------------------------------------------------------------------
# instances
# ----------------------------------------------------------------------------------------------------------

def library(md, folder: str, instance_name: str = "fmikit"):
    """fmpy's FMU2Slave of the extracted FMU in ``folder``: its binary loaded, not instantiated; its
    ``_functions`` are the FMI functions (free it with ``freeLibrary()``)."""
    from fmpy.fmi2 import FMU2Slave
    return FMU2Slave(guid=md.guid, unzipDirectory=folder, modelIdentifier=md.coSimulation.modelIdentifier,
                     instanceName=instance_name)


#: Call fmi2FreeInstance on an instance that returned fmi2Fatal? No: with pythonfmu 0.7.0 the interpreter
#: is left corrupted by it (docs/DECISIONS.md, "The master"), so such an instance is leaked on purpose.
FREE_AFTER_FATAL = False


class Instance:
    """One FMU instance: its fmpy slave, component, lifecycle state and raw function pointers.

    state: "instantiated", "initializing", "initialized", "error", "fatal", "discarded", "terminated",
    "freed"; None when fmi2Instantiate failed.
    """

    def __init__(self, name: str, path: Path, md, cb, logging_on: bool):
        self.name = name
        self.state = None
        self.folder = extraction(path)
        _use(self.folder, +1)
        self._released = False
        self._md = md
        self.slave = _take_slave(self.folder, md, name)
        try:
            self.slave.instantiate(callbacks=cb, loggingOn=logging_on)
        except Exception as e:  # noqa: BLE001 - fmpy raises a bare Exception when NULL is returned
            self._free_library()
            raise InstantiationError(str(e)) from e
        self.component = c_void_p(self.slave.component)
        self.state = "instantiated"

    def function(self, name: str):
        """fmpy's typed function pointer (converts arguments on every call: for set-up calls)."""
        return self.slave._functions[name]

    def set(self, variables, values) -> int:
        """Set the values of fmpy ``variables`` of any type; the worst status."""
        return set_typed(self.slave._functions, self.slave.component, variables, values)

    def get(self, variables):
        """(worst status, [values]) of fmpy ``variables`` of any type."""
        return get_typed(self.slave._functions, self.slave.component, variables)

    def raw(self, name: str, release_gil: bool):
        """Untyped pointer to ``name`` for calls with ctypes arguments built once; PYFUNCTYPE keeps the GIL
        during the call (cheaper; pythonfmu takes it re-entrantly), CFUNCTYPE releases it."""
        proto = ctypes.CFUNCTYPE(c_int) if release_gil else ctypes.PYFUNCTYPE(c_int)
        return proto(ctypes.cast(self.slave._functions[name], c_void_p).value)

    def terminate(self, time: float):
        """fmi2Terminate where FMI 2.0 allows it (initialized or after fmi2Discard)."""
        if self.state not in ("initialized", "discarded"):
            return
        try:
            st = self.function("fmi2Terminate")(self.slave.component)
            self.state = "terminated"
            if st:
                log.warning("FMU instance '%s': fmi2Terminate returned %s at t=%.12g", self.name, status_name(st), time)
        except Exception:  # noqa: BLE001 - cleanup goes on for the other instances
            log.exception("FMU instance '%s': fmi2Terminate failed", self.name)

    def free(self):
        """fmi2FreeInstance, except after fmi2Fatal (see FREE_AFTER_FATAL); the library stays loaded for the
        next instance of the FMU (release_extractions unloads it)."""
        if self.state in ("freed",) or self._released:
            return
        if self.state == "fatal" and not FREE_AFTER_FATAL:
            log.warning("FMU instance '%s' returned %s: not freed, its library stays loaded (freeing it "
                        "crashes pythonfmu 0.7.0 later)", self.name, status_name(FATAL))
            self._released = True
            return
        try:
            if self.state is not None:
                self.function("fmi2FreeInstance")(self.slave.component)
                self.state = "freed"
                self._released = True           # the library stays loaded for the next instance
                _keep_slave(self.folder, self._md, self.slave)
                _use(self.folder, -1)
                return
        except Exception:  # noqa: BLE001
            log.exception("FMU instance '%s': fmi2FreeInstance failed", self.name)
        self._free_library()

    def _free_library(self):
        if self._released:
            return
        self._released = True
        try:
            self.slave.freeLibrary()
        except Exception:  # noqa: BLE001
            log.exception("FMU instance '%s': unloading its library failed", self.name)
        _use(self.folder, -1)
