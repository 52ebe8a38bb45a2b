"""The one FMU binding of fmikit (the master, :mod:`fmikit.check` and :mod:`fmikit.conformance` use it):
extraction (once per FMU file and process), fmpy slaves, raw ctypes function pointers, typed value
access, the FMU logger callbacks and the status codes, for FMI 2.0 and FMI 3.0 Co-Simulation and Model
Exchange FMUs.

One interface for both versions: :func:`instance` returns an :class:`Instance` (FMI 2.0) or an
:class:`Instance3` (FMI 3.0) chosen from the FMU's ``fmiVersion``; both offer the same methods, and
their :attr:`~Instance.api` (:data:`FMI2` or :data:`FMI3`) names the function and the ctypes element of
each value access, so that a caller builds its call lists once and calls raw pointers in its loop. With
``interface=MODEL_EXCHANGE`` it returns a :class:`ModelExchange2` or :class:`ModelExchange3`: the same
interface without the step, and the Model Exchange calls (the caller integrates).
The caller's vocabulary (a variable's "kind") is FMI 2.0's type names where FMI 2.0 has the type
("Real", "Integer", "Enumeration", "Boolean", "String") and FMI 3.0's for the others ("Float32", "Int8"
... "UInt64", "Binary"): :attr:`fmikit.types.FmiType.name`. :func:`row_of` maps a variable to its row of
the one type table (:mod:`fmikit.types`), from which the calls, C types and conversions derive; every
FMI 3.0 type but Clock is read and set, a Binary as bytes (its calls take the values' sizes too:
:func:`value_buffer`). FMI 3.0 status codes are FMI 2.0's (OK 0 ... Fatal 4).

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
from functools import partial
from ctypes import byref, c_bool, c_double, c_int, c_size_t, c_uint, c_uint8, c_void_p
from pathlib import Path

from . import types

log = logging.getLogger("fmikit.master")
fmu_log = logging.getLogger("fmikit.master.fmu")

#: the untyped prototypes of Instance.raw, made once (ctypes makes a new class for each PYFUNCTYPE call)
_C_INT_FUNCTION, _PY_INT_FUNCTION = ctypes.CFUNCTYPE(c_int), ctypes.PYFUNCTYPE(c_int)

#: fmi2Status values (FMI 2.0, fmi2FunctionTypes.h)
OK, WARNING, DISCARD, ERROR, FATAL, PENDING = range(6)
STATUS_NAMES = ("fmi2OK", "fmi2Warning", "fmi2Discard", "fmi2Error", "fmi2Fatal", "fmi2Pending")


def status_name(status: int, version: int = 2) -> str:
    """fmi2OK ... fmi2Pending (``version`` 3: fmi3OK ... fmi3Fatal; FMI 3.0 has no Pending)."""
    if not 0 <= status < len(STATUS_NAMES) - (version == 3):
        return f"illegal status {status}"
    return STATUS_NAMES[status].replace("fmi2", f"fmi{version}")


class InstantiationError(RuntimeError):
    """fmi2Instantiate (fmi3InstantiateCoSimulation) returned NULL."""


# ----------------------------------------------------------------------------------------------------------
# the two APIs
# ----------------------------------------------------------------------------------------------------------

class Api:
    """The value-access functions of one FMI version: for each kind (FMI 2.0 type name) the fmi*Get/Set
    function and the ctypes element of its value array; ``n_values``: the calls take the number of
    values after the array (FMI 3.0: ``(instance, vrs, nvr, values, nValues)``)."""

    def __init__(self, version, get, set_, ctypes_, n_values, prefix):
        self.version, self.get, self.set, self.ctype = version, get, set_, ctypes_
        self.n_values, self.prefix = n_values, prefix

    def function(self, op: str, kind: str) -> str:
        """The name of the ``op`` ("get" or "set") function of ``kind``."""
        return (self.get if op == "get" else self.set)[kind]

    def name(self, concept: str) -> str:
        """The version's own name of a function or capability flag (:data:`NAMES`: "do_step" is fmi2DoStep
        or fmi3DoStep, "can_get_set_state" canGetAndSetFMUstate or canGetAndSetFMUState)."""
        return NAMES[self.version][concept]

    def status(self, status: int) -> str:
        """The version's name of a status (fmi2Error, fmi3Error)."""
        return status_name(status, self.version)

    def __repr__(self):
        return f"<FMI {self.version} API>"


def _api(version, rows) -> Api:
    """The Api of FMI ``version`` over the type-table ``rows`` it reads and sets, by their kinds
    (:attr:`fmikit.types.FmiType.name`)."""
    calls = {t.name: types.call(t, version) for t in rows}
    return Api(version, {k: f"fmi{version}Get{c}" for k, c in calls.items()},
               {k: f"fmi{version}Set{c}" for k, c in calls.items()},
               {t.name: types.ctypes_type(t, version) for t in rows}, version == 3, f"fmi{version}")


#: the types FMI 2.0 has (an Enumeration is read and set as an Integer)
_ROWS2 = tuple(t for t in types.TYPES if t.fmi2)
#: the FMI 3.0 types the binding reads and sets: every one of the table (Clock is none of them)
_ROWS3 = types.TYPES

FMI2 = _api(2, _ROWS2)
#: FMI 3.0: an Enumeration is read and set as an Int64, a Boolean is a C bool
FMI3 = _api(3, _ROWS3)

#: the functions and capability flags of the lifecycle in each version's own words (fmi3 has no
#: SetupExperiment: fmi3EnterInitializationMode takes the experiment)
NAMES = {
    2: {"instantiate": "fmi2Instantiate", "setup": "fmi2SetupExperiment", "enter": "fmi2EnterInitializationMode",
        "exit": "fmi2ExitInitializationMode", "do_step": "fmi2DoStep", "terminate": "fmi2Terminate",
        "reset": "fmi2Reset", "free": "fmi2FreeInstance", "get_state": "fmi2GetFMUstate",
        "set_state": "fmi2SetFMUstate", "free_state": "fmi2FreeFMUstate", "state_size": "fmi2SerializedFMUstateSize",
        "serialize": "fmi2SerializeFMUstate", "deserialize": "fmi2DeSerializeFMUstate",
        "can_get_set_state": "canGetAndSetFMUstate", "can_serialize": "canSerializeFMUstate"},
    3: {"instantiate": "fmi3InstantiateCoSimulation", "setup": None, "enter": "fmi3EnterInitializationMode",
        "exit": "fmi3ExitInitializationMode", "do_step": "fmi3DoStep", "terminate": "fmi3Terminate",
        "reset": "fmi3Reset", "free": "fmi3FreeInstance", "get_state": "fmi3GetFMUState",
        "set_state": "fmi3SetFMUState", "free_state": "fmi3FreeFMUState", "state_size": "fmi3SerializedFMUStateSize",
        "serialize": "fmi3SerializeFMUState", "deserialize": "fmi3DeserializeFMUState",
        "can_get_set_state": "canGetAndSetFMUState", "can_serialize": "canSerializeFMUState"},
}

#: the kind of each FMI 3.0 type the binding reads and sets: its FMI 2.0 name where FMI 2.0 has the type
#: (a Float64 is a "Real"), else its FMI 3.0 name ("Float32", "UInt64", "Binary"); Clock has none
FMI3_KINDS = {t.fmi3: t.name for t in _ROWS3}


#: the two interfaces an FMU may implement (fmpy's ``md.coSimulation`` and ``md.modelExchange``)
CO_SIMULATION, MODEL_EXCHANGE = "CoSimulation", "ModelExchange"


def interface_of(md, interface: str = CO_SIMULATION):
    """fmpy's description of ``interface`` in ``md`` (None when the FMU does not implement it)."""
    return md.coSimulation if interface == CO_SIMULATION else md.modelExchange


def api_of(md) -> Api:
    """The API of a model description read by fmpy (its ``fmiVersion``)."""
    version = str(md.fmiVersion)
    if version.startswith("2."):
        return FMI2
    if version.startswith("3."):
        return FMI3
    raise ValueError(f"FMI version {version} is neither 2.0 nor 3.0")


def row_of(api, v):
    """The :mod:`fmikit.types` row of the fmpy variable ``v`` of an FMU driven through ``api``: by its FMI
    type as read, or by its kind once spoken (:func:`speak_fmi2_types`); None for a type the binding does
    not read or set."""
    row = types.of_variable(api.version, v.type) or types.BY_NAME.get(v.type)
    return row if row is not None and row.name in api.get else None


def variable_kind(md, v) -> str | None:
    """The kind of variable ``v`` of ``md`` (:attr:`fmikit.types.FmiType.name`: its FMI 2.0 type name, or
    its FMI 3.0 one where FMI 2.0 has none); None for a type the binding does not read or set (Clock)."""
    row = row_of(api_of(md), v)
    return None if row is None else row.name


def speak_fmi2_types(md):
    """The callers' vocabulary on a description read by fmpy (the caller's own copy; an FMI 2.0 one is
    left as it is): each FMI 3.0 variable's ``type`` becomes its kind (:data:`FMI3_KINDS`: Float64 is
    "Real", Int32 "Integer", Float32 stays "Float32"; one FMI 3.0 type per kind, so nothing is lost); a
    type with no kind (Clock) keeps its name. Returns ``md``."""
    api = api_of(md)
    if api is FMI3:
        for v in md.modelVariables:
            row = row_of(api, v)
            if row is not None:
                v.type = row.name
    return md


def dimensions_of(v) -> tuple[int, ...]:
    """The dimensions of variable ``v`` (``()`` for a scalar): each a fixed ``start``, or the start value of
    the structural parameter it refers to (FMI 3.0 ``<Dimension valueReference=...>``, resolved by fmpy)."""
    dims = []
    for d in getattr(v, "dimensions", None) or ():
        if d.start is not None:
            dims.append(int(d.start))
            continue
        size = getattr(getattr(d, "variable", None), "start", None)
        try:
            dims.append(int(size))
        except (TypeError, ValueError):
            raise ValueError(f"variable '{v.name}': its dimension refers to value reference {d.valueReference}, "
                             f"which has no integer start value ({size!r})") from None
    return tuple(dims)


def size_of(v) -> int:
    """The number of values of variable ``v``: 1 for a scalar, the product of its dimensions."""
    n = 1
    for d in dimensions_of(v):
        n *= d
    return n


# ----------------------------------------------------------------------------------------------------------
# typed value access
# ----------------------------------------------------------------------------------------------------------

#: the fmi2Get/Set<Type> call of each variable type (an Enumeration is read and set as an Integer)
CALL_TYPE = {t.name: t.call2 for t in _ROWS2}


def _encode(x):
    return x.encode("utf-8")


#: the conversion of a Python value to its C value, by the Python type of the row
_TO_C = {float: float, int: int, bool: int, str: _encode, bytes: bytes}
#: the conversion of a Python value to each kind's C value (a Binary's bytes are copied into a buffer)
CONVERT = {t.name: _TO_C[t.python] for t in _ROWS3}


def is_binary(kind: str) -> bool:
    """True for the Binary kind: its calls take an array of sizes before the values (FMI 3.0)."""
    return types.BY_NAME[kind].python is bytes


def value_buffer(api, kind: str, n: int):
    """A ctypes array for ``n`` values of ``kind`` in ``api``'s get/set calls. A Binary one carries the
    array of its values' sizes as ``.sizes``: fmi3Get/SetBinary take ``(instance, vrs, nvr, sizes, values,
    nValues)``, and the binding passes both where the other types pass the values alone."""
    buf = (api.ctype[kind] * n)()
    if is_binary(kind):
        buf.sizes = (c_size_t * n)()
    return buf


def c_values(api, kind: str, values):
    """A :func:`value_buffer` holding the Python ``values`` (a Binary one keeps its bytes alive with it)."""
    buf = value_buffer(api, kind, len(values))
    if is_binary(kind):
        data = [(c_uint8 * len(b)).from_buffer_copy(b) for b in map(bytes, values)]
        buf._bytes = data
        for k, b in enumerate(data):
            buf[k] = ctypes.cast(b, buf._type_)
            buf.sizes[k] = len(b)
    else:
        buf[:] = list(map(CONVERT[kind], values))
    return buf


def _text_at(buf, k):
    raw = buf[k]
    return None if raw is None else raw.decode("utf-8", "replace")


def _binary_at(buf, k):
    size = buf.sizes[k]
    if size == 0:
        return b""
    return None if not buf[k] else ctypes.string_at(buf[k], size)


def _bool_at(buf, k):
    return bool(buf[k])


def reader(kind: str):
    """``f(buf, k)``: the Python value at ``k`` of a :func:`value_buffer` of ``kind`` after a get: a bool, a
    str (None for NULL), bytes (None for NULL with a size), else the float or int (exact: an int64 or
    uint64 is a Python int)."""
    return {bool: _bool_at, str: _text_at, bytes: _binary_at}.get(types.BY_NAME[kind].python, _item)


def _item(buf, k):
    return buf[k]


def _call(api, f, component, vrs, n, buf, n_values):
    """One raw value-access call of ``api`` (a Binary buffer's sizes before its values)."""
    if not api.n_values:
        return f(component, vrs, n, buf)
    if hasattr(buf, "sizes"):
        return _binary_call(f, component, vrs, n, buf, n_values)
    return f(component, vrs, n, buf, n_values)


def _binary_call(f, component, vrs, n, buf, n_values):
    """fmi3Get/SetBinary ``f`` with the sizes of the :func:`value_buffer` ``buf`` before its values."""
    return f(component, vrs, n, buf.sizes, buf, n_values)


def set_values(functions, component, vrs, values, call="Real", api=FMI2, n_values=None) -> int:
    """fmi*Set of the ``call`` kind of ``values`` (Python values; a Binary's are bytes) on ``vrs``; the
    status. ``n_values``: the number of values when the variables are arrays (FMI 3.0; default one per vr)."""
    n, m = len(vrs), len(values)
    buf = c_values(api, call, values)
    return _call(api, functions[api.function("set", call)], component, (c_uint * n)(*vrs), n, buf,
                 m if n_values is None else n_values)


def get_values(functions, component, vrs, call="Real", api=FMI2, n_values=None):
    """(status, [values]) of fmi*Get of the ``call`` kind on ``vrs``, as Python values (:func:`reader`:
    float, int, bool, str, bytes); ``n_values``: the number of values when the variables are arrays (FMI 3.0)."""
    n = len(vrs)
    m = n if n_values is None else n_values
    buf = value_buffer(api, call, m)
    st = _call(api, functions[api.function("get", call)], component, (c_uint * n)(*vrs), n, buf, m)
    at = reader(call)
    return st, [at(buf, k) for k in range(m)]


def _kind(api, v):
    # the call kind of a variable: an FMI 3.0 variable of the master's model descriptions already speaks
    # the FMI 2.0 type names; FMI 2.0 reads an Enumeration with fmi2GetInteger
    row = row_of(api, v)
    if row is None:
        why = types.UNSUPPORTED_FMI3.get(v.type)
        raise ValueError(f"variable '{v.name}': type {v.type} is not read or set by fmikit"
                         + (f" ({why})" if why else ""))
    return CALL_TYPE[row.name] if api is FMI2 else row.name


def set_typed(functions, component, variables, values, api=FMI2) -> int:
    """Set ``values`` of the fmpy ``variables`` (one call per FMI type); the worst status. An array
    variable (FMI 3.0) takes a sequence of its values, in row-major order."""
    by_call: dict[str, tuple[list, list]] = {}
    for v, x in zip(variables, values):
        vrs, xs = by_call.setdefault(_kind(api, v), ([], []))
        vrs.append(v.valueReference)
        if size_of(v) == 1 and not isinstance(x, (list, tuple)):
            xs.append(x)
        else:
            xs.extend(x)
    return max([set_values(functions, component, vrs, xs, call, api) for call, (vrs, xs) in by_call.items()],
               default=OK)


def get_typed(functions, component, variables, api=FMI2):
    """(worst status, [values]) of the fmpy ``variables``, each of its type (one call per FMI type); an
    array variable (FMI 3.0) gives the list of its values."""
    by_call: dict[str, list] = {}
    for k, v in enumerate(variables):
        by_call.setdefault(_kind(api, v), []).append(k)
    out: list = [None] * len(variables)
    worst = OK
    for call, ks in by_call.items():
        sizes = [size_of(variables[k]) for k in ks]
        st, vals = get_values(functions, component, [variables[k].valueReference for k in ks], call, api,
                              n_values=sum(sizes))
        worst = max(worst, st)
        pos = 0
        for k, size in zip(ks, sizes):
            is_array = bool(getattr(variables[k], "dimensions", None))
            out[k] = vals[pos:pos + size] if is_array else vals[pos]
            pos += size
    return worst, out

# ----------------------------------------------------------------------------------------------------------
# extraction cache
# ----------------------------------------------------------------------------------------------------------

_extracted: dict[tuple, str] = {}        # (device, inode, size, mtime_ns) of the FMU file -> folder
_users: dict[str, int] = {}              # folder -> live instances loaded from it
_lock = threading.Lock()


def extraction(path: Path) -> str:
    """The folder ``path`` is extracted to (extracting it on first use in this process; an archive with a
    member that would be written outside that folder is refused first: :func:`fmikit.archive.extract`)."""
    from .archive import extract

    path = Path(path)
    # the file itself, whatever path names it (one stat, no resolve: a campaign's runs each ask again)
    st = path.stat()
    key = (st.st_dev, st.st_ino, st.st_size, st.st_mtime_ns)
    with _lock:
        folder = _extracted.get(key)
        if folder is None:
            folder = tempfile.mkdtemp(prefix=f"fmikit_{path.stem}_")
            try:
                extract(path, folder)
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


def _slave_key(folder: str, md, interface: str):
    return folder, interface, interface_of(md, interface).modelIdentifier, md.guid


def _take_slave(folder: str, md, name: str, interface: str = CO_SIMULATION):
    """An idle slave of the FMU's ``interface`` (its library loaded), or a new one."""
    key = _slave_key(folder, md, interface)
    with _lock:
        idle = _idle_slaves.get(key)
        if idle:
            slave = idle.pop()
            slave.instanceName = name
            return slave
    return library(md, folder, name, interface)


def _keep_slave(folder: str, md, slave, interface: str = CO_SIMULATION):
    with _lock:
        _idle_slaves.setdefault(_slave_key(folder, md, interface), []).append(slave)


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


#: FMI 3.0 log messages carry no instance name: each instance's ``instanceEnvironment`` is a key here
#: to (sink id, instance name), removed when the instance is freed
_ENVS3: dict[int, tuple[int, bytes]] = {}
_ENV3_IDS = itertools.count(1)
_LOG3_CALLBACK = None


def _dispatch_fmu3_log(env, status, category, message):
    try:
        sink_id, name = _ENVS3.get(env or 0, (0, b""))
        _dispatch_fmu_log(sink_id, name, status, category, message)
    except Exception:  # noqa: BLE001 - an exception must never propagate into C
        pass


def _log3_callback():
    global _LOG3_CALLBACK
    if _LOG3_CALLBACK is None:
        from fmpy.fmi3 import fmi3LogMessageCallback
        _LOG3_CALLBACK = fmi3LogMessageCallback(_dispatch_fmu3_log)
    return _LOG3_CALLBACK


def instantiate3(functions, name: str, token: str, resources: str | None, cb, logging_on: bool,
                 visible: bool = False, event_mode_used: bool = False, interface: str = CO_SIMULATION):
    """Raw fmi3InstantiateCoSimulation (no early return, no intermediate update; fmi3InstantiateModelExchange
    for ``interface`` MODEL_EXCHANGE) whose log messages go to the sink of ``cb`` (:func:`callbacks`) under
    ``name``; returns (instance or None, environment key: pass it to :func:`forget3` once the instance is
    freed). ``resources``: the resource path (a folder path with its trailing separator, as FMI 3.0 wants
    it), or None for a NULL path."""
    env = next(_ENV3_IDS)
    _ENVS3[env] = (cb.componentEnvironment or 0, name.encode("utf-8"))
    common = (name.encode("utf-8"), token.encode("utf-8"), None if resources is None else resources.encode("utf-8"),
              c_bool(visible), c_bool(logging_on))
    if interface == MODEL_EXCHANGE:
        c = functions["fmi3InstantiateModelExchange"](*common, c_void_p(env), _log3_callback())
    else:
        c = functions["fmi3InstantiateCoSimulation"](
            *common, c_bool(event_mode_used), c_bool(False), (c_uint * 0)(), 0, c_void_p(env), _log3_callback(),
            _NO_INTERMEDIATE_UPDATE())
    if not c:
        _ENVS3.pop(env, None)
    return c, env


def forget3(env: int):
    """Drop the log routing of a freed FMI 3.0 instance."""
    _ENVS3.pop(env, None)


def _NO_INTERMEDIATE_UPDATE():
    from fmpy.fmi3 import fmi3IntermediateUpdateCallback
    return fmi3IntermediateUpdateCallback()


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

def library(md, folder: str, instance_name: str = "fmikit", interface: str = CO_SIMULATION):
    """fmpy's FMU2Slave (FMU3Slave for FMI 3.0; FMU2Model, FMU3Model for ``interface`` MODEL_EXCHANGE) of the
    extracted FMU in ``folder``: its binary loaded, not instantiated; its ``_functions`` are the FMI
    functions (free it with ``freeLibrary()``)."""
    me = interface == MODEL_EXCHANGE
    if api_of(md) is FMI3:
        from fmpy.fmi3 import FMU3Model, FMU3Slave
        Slave = FMU3Model if me else FMU3Slave
    else:
        from fmpy.fmi2 import FMU2Model, FMU2Slave
        Slave = FMU2Model if me else FMU2Slave
    return Slave(guid=md.guid, unzipDirectory=folder, modelIdentifier=interface_of(md, interface).modelIdentifier,
                 instanceName=instance_name)


#: Call fmi2FreeInstance on an instance that returned fmi2Fatal? No: with pythonfmu 0.7.0 the interpreter
#: is left corrupted by it (docs/DECISIONS.md, "The master"), so such an instance is leaked on purpose.
FREE_AFTER_FATAL = False


def instance(name: str, path: Path, md, cb, logging_on: bool, interface: str = CO_SIMULATION):
    """The :class:`Instance` (FMI 2.0) or :class:`Instance3` (FMI 3.0) of the FMU at ``path``; for
    ``interface`` MODEL_EXCHANGE its :class:`ModelExchange2` or :class:`ModelExchange3`."""
    fmi3 = api_of(md) is FMI3
    if interface == MODEL_EXCHANGE:
        return (ModelExchange3 if fmi3 else ModelExchange2)(name, path, md, cb, logging_on)
    return (Instance3 if fmi3 else Instance)(name, path, md, cb, logging_on)


class Instance:
    """One FMI 2.0 FMU instance: its fmpy slave, component, lifecycle state and raw function pointers.

    state: "instantiated", "initializing", "initialized", "error", "fatal", "discarded", "terminated",
    "freed"; None when fmi2Instantiate failed.
    """

    api = FMI2
    interface = CO_SIMULATION
    #: the function names of the lifecycle, as the caller reports them
    INSTANTIATE, ENTER, EXIT, DO_STEP, GET_STATE, SET_STATE, FREE_STATE, TERMINATE, FREE = (
        NAMES[2][k] for k in ("instantiate", "enter", "exit", "do_step", "get_state", "set_state", "free_state",
                              "terminate", "free"))

    def __init__(self, name: str, path: Path, md, cb, logging_on: bool):
        self.name = name
        self.state = None
        self.folder = extraction(path)
        _use(self.folder, +1)
        self._released = False
        self._md = md
        self.slave = _take_slave(self.folder, md, name, self.interface)
        try:
            self._instantiate(cb, logging_on)
        except Exception as e:  # noqa: BLE001 - fmpy raises a bare Exception when NULL is returned
            self._free_library()
            raise InstantiationError(str(e)) from e
        self.component = c_void_p(self.slave.component)
        self.state = "instantiated"

    def _instantiate(self, cb, logging_on):
        self.slave.instantiate(callbacks=cb, loggingOn=logging_on)

    def function(self, name: str):
        """fmpy's typed function pointer (converts arguments on every call: for set-up calls)."""
        return self.slave._functions[name]

    def set(self, variables, values) -> int:
        """Set the values of fmpy ``variables`` of any type; the worst status."""
        return set_typed(self.slave._functions, self.slave.component, variables, values, self.api)

    def get(self, variables):
        """(worst status, [values]) of fmpy ``variables`` of any type."""
        return get_typed(self.slave._functions, self.slave.component, variables, self.api)

    def call(self, concept: str, *args) -> int:
        """The status of the lifecycle function ``concept`` (:data:`NAMES`: "terminate", "reset", ...) called
        on this instance with ``args`` (fmpy's typed pointer: for set-up and check calls)."""
        return self.function(self.api.name(concept))(self.component, *args)

    def get_kind(self, kind: str, vrs, n_values=None):
        """(status, values) of one kind on ``vrs`` (one value per vr unless ``n_values``)."""
        return get_values(self.slave._functions, self.slave.component, vrs, kind, self.api, n_values)

    def set_kind(self, kind: str, vrs, values) -> tuple[int, str]:
        """Set ``values`` of one kind on ``vrs`` (one value per vr); (status, function name)."""
        return (set_values(self.slave._functions, self.slave.component, vrs, values, kind, self.api),
                self.api.function("set", kind))

    # -- lifecycle (set-up calls: fmpy's typed pointers) -------------------------------------------------------

    def setup_experiment(self, start_time: float, stop_time: float | None) -> tuple[int, str]:
        """fmi2SetupExperiment (no tolerance, the stop time unless None), before the parameters are set;
        (status, its name). FMI 3.0 has none: fmi3EnterInitializationMode takes the experiment."""
        return (self.function("fmi2SetupExperiment")(self.component, 0, 0.0, start_time, int(stop_time is not None),
                                                     0.0 if stop_time is None else stop_time),
                "fmi2SetupExperiment")

    def enter_initialization(self, start_time: float, stop_time: float | None) -> tuple[int, str]:
        """fmi2EnterInitializationMode (fmi3EnterInitializationMode with the experiment); (status, name)."""
        self.state = "initializing"
        return self.function(self.ENTER)(self.component), self.ENTER

    def exit_initialization(self) -> int:
        self.state = "initialized"
        return self.function(self.EXIT)(self.component)

    def get_state(self):
        """(status, a new FMU state of the instance)."""
        s = self._new_state()
        return self.function(self.GET_STATE)(self.component, byref(s)), s

    def set_state(self, s) -> int:
        return self.function(self.SET_STATE)(self.component, s)

    def free_state(self, s) -> int:
        return self.function(self.FREE_STATE)(self.component, byref(s))

    def do_step(self, time: float, step: float, no_prior_state: bool = True) -> int:
        """One fmi2DoStep (fmi3DoStep) with typed arguments (for set-up and check calls, not a loop)."""
        return self.function(self.DO_STEP)(self.component, time, step, int(no_prior_state))

    def serialize_state(self, s) -> tuple[int, bytes]:
        """(status, the bytes of FMU state ``s``)."""
        from ctypes import c_size_t, cast, create_string_buffer
        size = c_size_t()
        p = self.api.prefix
        cap = "State" if p == "fmi3" else "state"
        st = self.function(f"{p}SerializedFMU{cap}Size")(self.component, s, byref(size))
        if st:
            return st, b""
        buf = create_string_buffer(size.value)
        f = self.function(f"{p}SerializeFMU{cap}")
        return f(self.component, s, cast(buf, f.argtypes[2]), size), bytes(buf.raw)

    def deserialize_state(self, data: bytes):
        """(status, a new FMU state from ``data``)."""
        from ctypes import cast, create_string_buffer
        buf = create_string_buffer(bytes(data), len(data))
        s = self._new_state()
        f = self.function("fmi3DeserializeFMUState" if self.api is FMI3 else "fmi2DeSerializeFMUstate")
        return f(self.component, cast(buf, f.argtypes[1]), len(data), byref(s)), s

    @staticmethod
    def _new_state():
        from fmpy.fmi2 import fmi2FMUstate
        return fmi2FMUstate()

    def do_step_call(self, time: c_double, step: c_double, no_prior_state: int, release_gil: bool):
        """(the do-step callable of the step loop, its raw pointer): a call with no argument, its
        arguments bound once (the time by reference, in ``time``)."""
        f = self.raw(self.DO_STEP, release_gil)
        return partial(f, self.component, time, step, c_int(no_prior_state)), f

    #: FMI 3.0 reports the FMU's request to end the simulation in fmi3DoStep's out arguments
    terminate_requested = None

    def asks_to_end(self) -> tuple[bool, str]:
        """After fmi2DoStep returned fmi2Discard: (whether the FMU asks to end the simulation, FMI 2.0 section
        4.2.3: fmi2GetBooleanStatus(fmi2Terminated) returns fmi2OK and true; what it returned, in words)."""
        from fmpy.fmi2 import fmi2Terminated
        flag = c_int(0)
        st = self.function("fmi2GetBooleanStatus")(self.component, fmi2Terminated, byref(flag))
        if st != OK:
            return False, f"fmi2GetBooleanStatus(fmi2Terminated) returned {status_name(st)}"
        return bool(flag.value), f"fmi2GetBooleanStatus(fmi2Terminated) is {'true' if flag.value else 'false'}"

    def last_successful_time(self) -> float | None:
        """fmi2GetRealStatus(fmi2LastSuccessfulTime) (after fmi2Discard: the time the FMU reached), or None
        when the FMU does not answer it with fmi2OK."""
        from fmpy.fmi2 import fmi2LastSuccessfulTime
        t = c_double(0.0)
        st = self.function("fmi2GetRealStatus")(self.component, fmi2LastSuccessfulTime, byref(t))
        return t.value if st == OK else None

    def raw(self, name: str, release_gil: bool):
        """Untyped pointer to ``name`` for calls with ctypes arguments built once; PYFUNCTYPE keeps the GIL
        during the call (cheaper; pythonfmu takes it re-entrantly), CFUNCTYPE releases it."""
        proto = _C_INT_FUNCTION if release_gil else _PY_INT_FUNCTION
        f = proto(ctypes.cast(self.slave._functions[name], c_void_p).value)
        if name in (FMI3.get["Binary"], FMI3.set["Binary"]):
            return partial(_binary_call, f)      # called (instance, vrs, nvr, values, nValues) like the others
        return f

    def terminate(self, time: float):
        """fmi2Terminate where FMI 2.0 allows it (initialized or after fmi2Discard); likewise fmi3Terminate
        (Step Mode, or after fmi3Discard)."""
        if self.state not in ("initialized", "discarded"):
            return
        try:
            st = self.function(self.TERMINATE)(self.slave.component)
            self.state = "terminated"
            if st:
                log.warning("FMU instance '%s': %s returned %s at t=%.12g", self.name, self.TERMINATE,
                            self.api.status(st), time)
        except Exception:  # noqa: BLE001 - cleanup goes on for the other instances
            log.exception("FMU instance '%s': %s failed", self.name, self.TERMINATE)

    def free(self):
        """fmi2FreeInstance, except after fmi2Fatal (see FREE_AFTER_FATAL); the library stays loaded for the
        next instance of the FMU (release_extractions unloads it)."""
        if self.state in ("freed",) or self._released:
            return
        if self.state == "fatal" and not FREE_AFTER_FATAL:
            log.warning("FMU instance '%s' returned %s: not freed, its library stays loaded (freeing it "
                        "crashes pythonfmu 0.7.0 later)", self.name, self.api.status(FATAL))
            self._released = True
            return
        try:
            if self.state is not None:
                self.function(self.FREE)(self.slave.component)
                self._forget()
                self.state = "freed"
                self._released = True           # the library stays loaded for the next instance
                _keep_slave(self.folder, self._md, self.slave, self.interface)
                _use(self.folder, -1)
                return
        except Exception:  # noqa: BLE001
            log.exception("FMU instance '%s': %s failed", self.name, self.FREE)
        self._free_library()

    def _forget(self):
        pass

    def _free_library(self):
        if self._released:
            return
        self._released = True
        try:
            self.slave.freeLibrary()
        except Exception:  # noqa: BLE001
            log.exception("FMU instance '%s': unloading its library failed", self.name)
        _use(self.folder, -1)


class Instance3(Instance):
    """One FMI 3.0 Co-Simulation instance, with the interface of :class:`Instance` (FMI 2.0).

    Instantiated with no event mode, no early return and no intermediate update; the log messages go
    to the sink of the callbacks given (routed by ``instanceEnvironment``). The independent variable and
    the FMU state functions are FMI 3.0's; fmi3DoStep's out argument ``terminateSimulation`` is in
    :attr:`terminate_requested` after each step.
    """

    api = FMI3
    INSTANTIATE, ENTER, EXIT, DO_STEP, GET_STATE, SET_STATE, FREE_STATE, TERMINATE, FREE = (
        NAMES[3][k] for k in ("instantiate", "enter", "exit", "do_step", "get_state", "set_state", "free_state",
                              "terminate", "free"))

    def _instantiate(self, cb, logging_on):
        slave = self.slave
        resources = os.path.join(slave.unzipDirectory, "resources") + os.path.sep
        slave.component, self._env = instantiate3(slave._functions, self.name, self._md.guid, resources, cb,
                                                  logging_on)
        if not slave.component:
            raise InstantiationError(f"{self.INSTANTIATE} returned NULL")
        # fmi3DoStep's out arguments, written by every step
        self._event_needed, self.terminate_requested = c_bool(False), c_bool(False)
        self._early_return, self._last_time = c_bool(False), c_double(0.0)

    def setup_experiment(self, start_time: float, stop_time: float | None) -> tuple[int, str]:
        return OK, ""

    def enter_initialization(self, start_time: float, stop_time: float | None) -> tuple[int, str]:
        """fmi3EnterInitializationMode (no tolerance, the stop time unless None); (status, its name)."""
        self.state = "initializing"
        return self.function(self.ENTER)(self.component, c_bool(False), 0.0, start_time,
                                         c_bool(stop_time is not None), 0.0 if stop_time is None else stop_time), \
            self.ENTER

    @staticmethod
    def _new_state():
        from fmpy.fmi3 import fmi3FMUState
        return fmi3FMUState()

    def asks_to_end(self) -> tuple[bool, str]:
        """FMI 3.0 asks to end in fmi3DoStep's ``terminateSimulation`` (:attr:`terminate_requested`); an
        fmi3Discard never does."""
        return False, "FMI 3.0 asks to end the simulation in terminateSimulation, not with fmi3Discard"

    def last_successful_time(self) -> float | None:
        """fmi3DoStep's ``lastSuccessfulTime`` of the last step."""
        return self._last_time.value

    def do_step(self, time: float, step: float, no_prior_state: bool = True) -> int:
        return self.function(self.DO_STEP)(self.component, time, step, c_bool(no_prior_state),
                                           byref(self._event_needed), byref(self.terminate_requested),
                                           byref(self._early_return), byref(self._last_time))

    def do_step_call(self, time: c_double, step: c_double, no_prior_state: int, release_gil: bool):
        f = self.raw(self.DO_STEP, release_gil)
        return partial(f, self.component, time, step, c_bool(bool(no_prior_state)), byref(self._event_needed),
                       byref(self.terminate_requested), byref(self._early_return), byref(self._last_time)), f

    def _forget(self):
        forget3(getattr(self, "_env", 0))


class _ModelExchangeCalls:
    """The Model Exchange calls of an instance (shared by both versions; the names are the version's).

    ``ME`` names the function of each role: ``set_time``, ``get_states``, ``set_states``, ``get_derivatives``,
    ``get_event_indicators``, ``get_nominals`` (each ``(instance, double[] or double, size_t)`` -> status,
    for raw calls: :meth:`Instance.raw`), ``enter_event_mode``, ``update_discrete_states``,
    ``enter_continuous_time_mode``, ``completed_integrator_step``. The importer integrates the instance
    between communication points (:mod:`fmikit.master.model_exchange`); it has no doStep."""

    interface = MODEL_EXCHANGE
    DO_STEP = None
    ME: dict = {}

    def enter_event_mode(self) -> int:
        return self.function(self.ME["enter_event_mode"])(self.component)

    def enter_continuous_time_mode(self) -> int:
        return self.function(self.ME["enter_continuous_time_mode"])(self.component)

    def completed_integrator_step(self, no_prior_state: bool = True) -> tuple[int, bool, bool]:
        """(status, enterEventMode, terminateSimulation) of CompletedIntegratorStep."""
        event, stop = self._flag(), self._flag()
        st = self.function(self.ME["completed_integrator_step"])(self.component, self._flag(no_prior_state),
                                                                  byref(event), byref(stop))
        return st, bool(event.value), bool(stop.value)


class ModelExchange2(_ModelExchangeCalls, Instance):
    """One FMI 2.0 Model Exchange instance (fmi2Instantiate with fmi2ModelExchange), with the interface of
    :class:`Instance` except the step, and the Model Exchange calls of :class:`_ModelExchangeCalls`."""

    ME = {"set_time": "fmi2SetTime", "get_states": "fmi2GetContinuousStates",
          "set_states": "fmi2SetContinuousStates", "get_derivatives": "fmi2GetDerivatives",
          "get_event_indicators": "fmi2GetEventIndicators", "get_nominals": "fmi2GetNominalsOfContinuousStates",
          "enter_event_mode": "fmi2EnterEventMode", "update_discrete_states": "fmi2NewDiscreteStates",
          "enter_continuous_time_mode": "fmi2EnterContinuousTimeMode",
          "completed_integrator_step": "fmi2CompletedIntegratorStep"}
    _flag = c_int

    def update_discrete_states(self):
        """fmi2NewDiscreteStates: (status, newDiscreteStatesNeeded, terminateSimulation,
        nominalsOfContinuousStatesChanged, valuesOfContinuousStatesChanged, nextEventTimeDefined, nextEventTime)."""
        from fmpy.fmi2 import fmi2EventInfo
        info = fmi2EventInfo()
        st = self.function(self.ME["update_discrete_states"])(self.component, byref(info))
        return (st, bool(info.newDiscreteStatesNeeded), bool(info.terminateSimulation),
                bool(info.nominalsOfContinuousStatesChanged), bool(info.valuesOfContinuousStatesChanged),
                bool(info.nextEventTimeDefined), float(info.nextEventTime))


class ModelExchange3(_ModelExchangeCalls, Instance3):
    """One FMI 3.0 Model Exchange instance (fmi3InstantiateModelExchange), with the interface of
    :class:`Instance3` except the step, and the Model Exchange calls of :class:`_ModelExchangeCalls`."""

    INSTANTIATE = "fmi3InstantiateModelExchange"
    ME = {"set_time": "fmi3SetTime", "get_states": "fmi3GetContinuousStates",
          "set_states": "fmi3SetContinuousStates", "get_derivatives": "fmi3GetContinuousStateDerivatives",
          "get_event_indicators": "fmi3GetEventIndicators", "get_nominals": "fmi3GetNominalsOfContinuousStates",
          "enter_event_mode": "fmi3EnterEventMode", "update_discrete_states": "fmi3UpdateDiscreteStates",
          "enter_continuous_time_mode": "fmi3EnterContinuousTimeMode",
          "completed_integrator_step": "fmi3CompletedIntegratorStep"}
    _flag = c_bool

    def _instantiate(self, cb, logging_on):
        slave = self.slave
        resources = os.path.join(slave.unzipDirectory, "resources") + os.path.sep
        slave.component, self._env = instantiate3(slave._functions, self.name, self._md.guid, resources, cb,
                                                  logging_on, interface=MODEL_EXCHANGE)
        if not slave.component:
            raise InstantiationError(f"{self.INSTANTIATE} returned NULL")

    def update_discrete_states(self):
        """fmi3UpdateDiscreteStates: (status, discreteStatesNeedUpdate, terminateSimulation,
        nominalsOfContinuousStatesChanged, valuesOfContinuousStatesChanged, nextEventTimeDefined, nextEventTime)."""
        flags = [c_bool(False) for _ in range(5)]
        next_time = c_double(0.0)
        st = self.function(self.ME["update_discrete_states"])(self.component, *map(byref, flags), byref(next_time))
        return (st, *(bool(f.value) for f in flags), next_time.value)

    def last_successful_time(self) -> float | None:
        return None
