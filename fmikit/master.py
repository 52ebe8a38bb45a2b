"""Generic fixed-step FMI 2.0 co-simulation master on fmpy.

Knows nothing about the models it runs: a :class:`System` is a set of FMU instances, connections
output -> input by variable name, and parameter/start values. A :class:`Simulation` runs it with a fixed
macro step ``h`` from ``start_time`` to ``stop_time``; time is kept as a step count (``t = t0 + n*h``).

Orderings (see docs/ARCHITECTURE.md, "Timing contract"):

* ``"dependencies"`` (default): after all FMUs stepped from t_{n-1} to t_n, outputs are read and inputs set
  in topological order of the output->input feedthrough declared in each FMU's ModelStructure
  (``<Outputs><Unknown dependencies=...>``; an absent ``dependencies`` attribute means "depends on all
  inputs", as FMI 2.0 says). Every input is therefore set from outputs consistent with the inputs at t_n.
* ``"jacobi"``: after all FMUs stepped, every source output is read (on the inputs of the previous
  communication point), then every input is set.

In both orderings, the initial values at t0 are propagated in dependency order (inside initialization mode and
again after fmi2ExitInitializationMode). A feedthrough loop (algebraic loop) is a configuration error.

Per-step sequence at communication point n -> n+1:
    fmi2DoStep(t_n, h) for every instance (in system order);
    transfer (per dependency level: one fmi2GetReal per source FMU into a shared buffer, then one fmi2SetReal
    per target FMU, straight from that buffer when its inputs are contiguous in it, else after a copy);
    record the row for t_{n+1} if (n+1) % record_every == 0 (connected values as transferred, other
    recorded variables read after the transfer).

The stepping loop is generated once per Simulation as straight-line Python over the raw ctypes function
pointers (``Simulation._loop_source``); the status is checked as a plain int.

Status handling: fmi2Warning is logged (logger ``fmikit.master``); fmi2Discard/Error/Fatal raise
:class:`SimulationError` naming the instance, the FMI call and the time, with the rows recorded so far in
``.result``. All instances are terminated (unless in error/fatal state or never initialized), freed, and the
extraction folders removed, also on KeyboardInterrupt.

Measured with pythonfmu 0.7.0: after fmi2Fatal (a Python exception in the model) fmi2FreeInstance returns
normally but corrupts the interpreter: a later garbage collection segfaults (2 of 6 test sessions). So after
fmi2Fatal the instance is neither terminated nor freed, and its shared library is not unloaded (a deliberate
leak, ``FREE_AFTER_FATAL = False``); its extraction folder is still removed. After fmi2Error the instance is
freed but not terminated (FMI 2.0: only fmi2Reset/fmi2FreeInstance are allowed then); after fmi2Discard it is
terminated and freed.

Only Real connections and recordings are supported; Integer/Boolean/String variables can be given as
parameter/start values.
"""
from __future__ import annotations

import ctypes
import itertools
import logging
import math
import shutil
import tempfile
import weakref
from ctypes import byref, c_char_p, c_double, c_int, c_size_t, c_uint, c_void_p
from pathlib import Path
from typing import Callable, Iterable, Mapping, Sequence

import numpy as np

__all__ = [
    "ConfigurationError",
    "SimulationError",
    "System",
    "Simulation",
    "Result",
    "Snapshot",
    "simulate",
]

log = logging.getLogger("fmikit.master")
fmu_log = logging.getLogger("fmikit.master.fmu")

#: Call fmi2FreeInstance on an instance that returned fmi2Fatal? pythonfmu 0.7.0 returns from it but leaves
#: the interpreter corrupted (segfault at a later garbage collection, measured), so: no.
FREE_AFTER_FATAL = False

# FMU log messages. fmpy's C logger proxy (which formats the variadic message) keeps ONE Python logger per
# process: the last one registered. So every Simulation registers the same module-level callback, which
# lives as long as the process, and messages are routed by componentEnvironment to their Simulation (a
# weak registry: a closed or collected Simulation never receives, and never dangles).
_LOG_TARGETS: "weakref.WeakValueDictionary[int, Simulation]" = weakref.WeakValueDictionary()
_LOG_IDS = itertools.count(1)
_LOG_CALLBACK = None


def _log_callback():
    global _LOG_CALLBACK
    if _LOG_CALLBACK is None:
        from fmpy.fmi2 import fmi2CallbackLoggerTYPE
        _LOG_CALLBACK = fmi2CallbackLoggerTYPE(_dispatch_fmu_log)
    return _LOG_CALLBACK


def _dispatch_fmu_log(env, instance_name, status, category, message):
    try:
        sim = _LOG_TARGETS.get(env or 0)
        name, text = _decode(instance_name), _decode(message)
        fmu_log.log(_FMI_LEVEL[status] if 0 <= status < len(_FMI_LEVEL) else logging.ERROR,
                    "[%s] %s%s", name, f"{_decode(category)}: " if category else "", text)
        if sim is not None and status >= 2:          # discard, error, fatal: kept for the error message
            sim._last_message[name] = text
    except Exception:  # noqa: BLE001 - never propagate into C
        pass


_STATUS = ["fmi2OK", "fmi2Warning", "fmi2Discard", "fmi2Error", "fmi2Fatal", "fmi2Pending"]
_FMI_LEVEL = [logging.DEBUG, logging.WARNING, logging.WARNING, logging.ERROR, logging.CRITICAL, logging.INFO]


def _status_name(status: int) -> str:
    return _STATUS[status] if 0 <= status < len(_STATUS) else f"illegal status {status}"


class ConfigurationError(ValueError):
    """The system or the experiment is inconsistent (detected before running)."""


class SimulationError(RuntimeError):
    """An FMU returned fmi2Discard/fmi2Error/fmi2Fatal (or failed to instantiate).

    Attributes: ``instance``, ``function``, ``time``, ``status`` (int or None), ``result`` (the rows
    recorded before the failure, a :class:`Result`).
    """

    def __init__(self, message, result=None, instance=None, function=None, time=None, status=None):
        super().__init__(message)
        self.result = result
        self.instance = instance
        self.function = function
        self.time = time
        self.status = status


# ----------------------------------------------------------------------------------------------------------
# System description and checks
# ----------------------------------------------------------------------------------------------------------

def _split_ref(ref, what: str) -> tuple[str, str]:
    """'inst.var' (split at the first dot; variable names may contain dots) or ('inst', 'var')."""
    if isinstance(ref, (tuple, list)) and len(ref) == 2 and all(isinstance(x, str) for x in ref):
        return ref[0], ref[1]
    if isinstance(ref, str) and "." in ref:
        inst, var = ref.split(".", 1)
        if inst and var:
            return inst, var
    raise ConfigurationError(f"{what}: {ref!r} is not of the form 'instance.variable' or ('instance', 'variable')")


def _unit(var) -> str | None:
    if var.unit:
        return var.unit
    if var.declaredType is not None and getattr(var.declaredType, "unit", None):
        return var.declaredType.unit
    return None


class System:
    """FMU instances, connections and parameter/start values, checked on construction.

    fmus:        {instance name: path to .fmu}
    connections: [("src.out", "dst.in"), ...] or [(("src", "out"), ("dst", "in")), ...]
    parameters:  {"inst.var": value} or {"inst": {"var": value}}; variables of causality parameter or input
                 (set before fmi2EnterInitializationMode)
    allow_unconnected: False (every input must be connected), True (any input may be left unconnected), or
                 an iterable of "inst.var" names that may stay unconnected.
    """

    def __init__(self, fmus: Mapping[str, str | Path], connections: Iterable = (),
                 parameters: Mapping | None = None, allow_unconnected: bool | Iterable[str] = False):
        from fmpy import read_model_description

        if not fmus:
            raise ConfigurationError("the system has no FMU instances")
        self.fmus: dict[str, Path] = {}
        self.model_descriptions = {}
        self._vars: dict[str, dict] = {}
        for inst, path in fmus.items():
            if not isinstance(inst, str) or not inst or "." in inst:
                raise ConfigurationError(f"instance name {inst!r} must be a non-empty string without '.'")
            path = Path(path)
            if not path.is_file():
                raise ConfigurationError(f"instance '{inst}': FMU file {str(path)!r} does not exist")
            try:
                md = read_model_description(str(path), validate=False)
            except Exception as e:  # noqa: BLE001 - report any reading problem as configuration error
                raise ConfigurationError(f"instance '{inst}': cannot read model description of {path}: {e}") from e
            if not str(md.fmiVersion).startswith("2."):
                raise ConfigurationError(f"instance '{inst}': FMI version {md.fmiVersion} is not 2.0")
            if md.coSimulation is None:
                raise ConfigurationError(f"instance '{inst}': {path.name} does not support co-simulation")
            self.fmus[inst] = path
            self.model_descriptions[inst] = md
            self._vars[inst] = {v.name: v for v in md.modelVariables}

        # connections
        self.connections: list[tuple[tuple[str, str], tuple[str, str]]] = []
        fed_by: dict[tuple[str, str], tuple[str, str]] = {}
        for conn in connections:
            if not (isinstance(conn, (tuple, list)) and len(conn) == 2):
                raise ConfigurationError(f"connection {conn!r} is not a pair (source, target)")
            src = _split_ref(conn[0], f"connection {conn!r} source")
            dst = _split_ref(conn[1], f"connection {conn!r} target")
            label = f"connection {src[0]}.{src[1]} -> {dst[0]}.{dst[1]}"
            sv = self._lookup(src, label + ": source")
            dv = self._lookup(dst, label + ": target")
            if sv.causality != "output":
                raise ConfigurationError(f"{label}: source {src[0]}.{src[1]} has causality "
                                         f"'{sv.causality}', must be an output")
            if dv.causality != "input":
                raise ConfigurationError(f"{label}: target {dst[0]}.{dst[1]} has causality "
                                         f"'{dv.causality}', must be an input")
            if sv.type != dv.type:
                raise ConfigurationError(f"{label}: type mismatch ({sv.type} -> {dv.type})")
            if sv.type != "Real":
                raise ConfigurationError(f"{label}: only Real connections are supported (got {sv.type})")
            su, du = _unit(sv), _unit(dv)
            if su is not None and du is not None and su != du:
                raise ConfigurationError(f"{label}: unit mismatch ('{su}' -> '{du}')")
            if dst in fed_by:
                other = fed_by[dst]
                raise ConfigurationError(f"{label}: input {dst[0]}.{dst[1]} is fed twice "
                                         f"(also by {other[0]}.{other[1]})")
            fed_by[dst] = src
            self.connections.append((src, dst))
        self.fed_by = fed_by

        # unconnected inputs
        if allow_unconnected is True:
            allowed = None
        elif allow_unconnected is False or allow_unconnected is None:
            allowed = set()
        else:
            allowed = {_split_ref(r, "allow_unconnected") for r in allow_unconnected}
            for ref in allowed:
                self._lookup(ref, "allow_unconnected")
        if allowed is not None:
            missing = [f"{inst}.{v.name}" for inst, vs in self._vars.items() for v in vs.values()
                       if v.causality == "input" and (inst, v.name) not in fed_by and (inst, v.name) not in allowed]
            if missing:
                raise ConfigurationError("unconnected inputs: " + ", ".join(missing)
                                         + " (connect them or pass allow_unconnected=True / a list of names)")

        # parameters / start values
        self.parameters: dict[tuple[str, str], object] = {}
        for key, value in self._flatten_parameters(parameters or {}):
            ref = _split_ref(key, "parameter")
            label = f"parameter {ref[0]}.{ref[1]}"
            v = self._lookup(ref, label)
            if v.causality not in ("parameter", "input"):
                raise ConfigurationError(f"{label}: causality '{v.causality}' cannot be set "
                                         f"(only parameters and inputs)")
            if v.variability == "constant" or v.initial == "calculated":
                raise ConfigurationError(f"{label}: variability '{v.variability}', initial '{v.initial}' "
                                         f"cannot be set")
            self.parameters[ref] = self._coerce(v, value, label)

        # feedthrough graph and dependency levels of the connected source outputs
        self.dependencies = self._dependencies()
        self.levels = self._levels()

    # -- helpers ---------------------------------------------------------------------------------------------

    def _lookup(self, ref: tuple[str, str], label: str):
        inst, name = ref
        if inst not in self._vars:
            raise ConfigurationError(f"{label}: unknown instance '{inst}' (known: {', '.join(self._vars)})")
        v = self._vars[inst].get(name)
        if v is None:
            raise ConfigurationError(f"{label}: instance '{inst}' has no variable '{name}'")
        return v

    def variable(self, ref):
        """The fmpy ScalarVariable of 'inst.var'."""
        return self._lookup(_split_ref(ref, "variable"), "variable")

    @staticmethod
    def _flatten_parameters(parameters: Mapping):
        for key, value in parameters.items():
            if isinstance(value, Mapping):
                for name, v in value.items():
                    yield (key, name), v
            else:
                yield key, value

    @staticmethod
    def _coerce(v, value, label):
        try:
            if v.type == "Real":
                if isinstance(value, (bool, str)):
                    raise TypeError
                return float(value)
            if v.type in ("Integer", "Enumeration"):
                if isinstance(value, bool) or int(value) != value:
                    raise TypeError
                return int(value)
            if v.type == "Boolean":
                if value not in (0, 1, True, False):
                    raise TypeError
                return bool(value)
            if v.type == "String":
                if not isinstance(value, str):
                    raise TypeError
                return value
        except (TypeError, ValueError):
            pass
        raise ConfigurationError(f"{label}: value {value!r} is not a valid {v.type}")

    def _dependencies(self) -> dict[tuple[str, str], list[str]]:
        """{(inst, output): [input names it depends on directly]} with the FMI 2.0 default (all inputs)."""
        deps = {}
        for inst, md in self.model_descriptions.items():
            inputs = [v.name for v in md.modelVariables if v.causality == "input"]
            for unknown in md.outputs:
                if unknown.dependencies is None:
                    deps[(inst, unknown.variable.name)] = list(inputs)
                else:
                    deps[(inst, unknown.variable.name)] = [d.name for d in unknown.dependencies
                                                           if d.causality == "input"]
            # outputs missing from ModelStructure: FMI 2.0 requires them listed; assume the default
            for v in md.modelVariables:
                if v.causality == "output" and (inst, v.name) not in deps:
                    deps[(inst, v.name)] = list(inputs)
        return deps

    def _levels(self) -> dict[tuple[str, str], int]:
        """Topological level of every connected source output (0: no feedthrough from a connected input)."""
        sources = sorted({src for src, _ in self.connections}, key=lambda p: (list(self.fmus).index(p[0]), p[1]))
        preds = {}
        for s in sources:
            preds[s] = [self.fed_by[(s[0], i)] for i in self.dependencies.get(s, []) if (s[0], i) in self.fed_by]
        level: dict = {}
        visiting: list = []

        def visit(node):
            if node in level:
                return level[node]
            if node in visiting:
                cycle = visiting[visiting.index(node):] + [node]
                raise ConfigurationError("algebraic loop through direct feedthrough: "
                                         + " -> ".join(f"{a}.{b}" for a, b in cycle))
            visiting.append(node)
            lv = 1 + max((visit(p) for p in preds[node]), default=-1)
            visiting.pop()
            level[node] = lv
            return lv

        for s in sources:
            visit(s)
        return level

    @property
    def can_get_and_set_state(self) -> bool:
        return all(md.coSimulation.canGetAndSetFMUstate for md in self.model_descriptions.values())


# ----------------------------------------------------------------------------------------------------------
# Results
# ----------------------------------------------------------------------------------------------------------

class Result:
    """Recorded rows: ``.time`` (n,), ``.names`` (column names), ``.data`` (n, m), ``.values`` {name: column}."""

    def __init__(self, time: np.ndarray, data: np.ndarray, names: Sequence[str]):
        self.time = time
        self.data = data
        self.names = list(names)
        self.values = {name: data[:, j] for j, name in enumerate(self.names)}

    def __len__(self):
        return len(self.time)

    def __getitem__(self, name: str) -> np.ndarray:
        if name == "time":
            return self.time
        return self.values[name]

    def __repr__(self):
        return f"Result({len(self)} rows, columns={self.names})"

    def to_structured(self) -> np.ndarray:
        """Structured array with fields 'time' and the recorded names (as fmpy.simulate_fmu returns)."""
        arr = np.empty(len(self), dtype=[("time", np.float64)] + [(n, np.float64) for n in self.names])
        arr["time"] = self.time
        for j, n in enumerate(self.names):
            arr[n] = self.data[:, j]
        return arr

    def to_csv(self, path) -> Path:
        """CSV with header "time","inst.var",... and full-precision values; readable by fmpy.util.read_csv."""
        path = Path(path)
        header = ",".join(f'"{n}"' for n in ["time"] + self.names)
        table = np.column_stack([self.time, self.data]) if len(self) else np.empty((0, 1 + len(self.names)))
        np.savetxt(path, table, fmt="%.17g", delimiter=",", header=header, comments="")
        return path


class Snapshot:
    """Saved state of a whole system (FMU states of every instance + the master's counters)."""

    def __init__(self, n, rows, states, buffers):
        self.n = n
        self.rows = rows
        self.states = states      # {inst: fmi2FMUstate}
        self.buffers = buffers    # copies of the master's value buffers
        self.freed = False


# ----------------------------------------------------------------------------------------------------------
# Simulation
# ----------------------------------------------------------------------------------------------------------

_LOGGER_TYPE = ctypes.CFUNCTYPE(None, c_void_p, c_char_p, c_int, c_char_p, c_char_p)


def _decode(b) -> str:
    return b.decode("utf-8", "replace") if b else ""


class Simulation:
    """Fixed-step run of a :class:`System`.

    step, stop_time, start_time: macro step and interval; (stop - start) / step must be an integer N
        (within 1e-9 relative). Communication points are t_n = start_time + n*step, n = 0..N.
    ordering: "dependencies" (default) or "jacobi".
    record: names "inst.var" of Real variables to record (None: every Real output of every instance).
    record_every: k; rows at n = 0, k, 2k, ... <= N.
    step_hook: optional callable(n, t) called after each communication point (after recording).
    release_gil: release Python's GIL during each FMI call of the stepping loop (default False: keep it,
        which is cheaper; set True for native FMUs whose long computations should let other Python
        threads run).
    debug_logging: loggingOn passed to fmi2Instantiate (default True: pythonfmu forwards no log message at
        all, not even warnings, when it is off). FMU messages go to logger "fmikit.master.fmu" with the
        instance name; fmi2OK messages at DEBUG level.
    unzip_dirs: optional {instance: folder} of FMUs already extracted by the caller (used as they are and
        not removed by close()); the other instances are extracted into temporary folders. A process that
        runs many simulations of the same FMUs extracts once: every extraction folder is a new copy of the
        FMU's shared library that stays mapped after fmi2FreeInstance.

    Use as a context manager or call close(); run() closes by default.
    """

    def __init__(self, system: System, step: float, stop_time: float, start_time: float = 0.0,
                 ordering: str = "dependencies", record: Iterable[str] | None = None, record_every: int = 1,
                 step_hook: Callable[[int, float], None] | None = None, debug_logging: bool = True,
                 release_gil: bool = False, unzip_dirs: Mapping[str, str | Path] | None = None):
        self.system = system
        unknown = sorted(set(unzip_dirs or ()) - set(system.fmus))
        if unknown:
            raise ConfigurationError(f"unzip_dirs: unknown instance(s) {', '.join(unknown)}")
        self._unzip_dirs = {inst: str(d) for inst, d in (unzip_dirs or {}).items()}
        step, stop_time, start_time = float(step), float(stop_time), float(start_time)
        if not (math.isfinite(step) and step > 0):
            raise ConfigurationError(f"step must be a positive finite number, got {step!r}")
        if not (math.isfinite(start_time) and math.isfinite(stop_time) and stop_time > start_time):
            raise ConfigurationError(f"stop_time ({stop_time!r}) must be greater than start_time ({start_time!r})")
        ratio = (stop_time - start_time) / step
        n_steps = round(ratio)
        if n_steps < 1 or abs(ratio - n_steps) > 1e-9 * n_steps:
            raise ConfigurationError(f"(stop_time - start_time) / step = {ratio!r} is not an integer: "
                                     f"step {step!r} does not divide [{start_time!r}, {stop_time!r}]")
        if ordering not in ("dependencies", "jacobi"):
            raise ConfigurationError(f"ordering must be 'dependencies' or 'jacobi', got {ordering!r}")
        if isinstance(record_every, bool) or not isinstance(record_every, int) or record_every < 1:
            raise ConfigurationError(f"record_every must be a positive integer, got {record_every!r}")
        self.h = step
        self.t0 = start_time
        self.stop_time = stop_time
        self.N = n_steps
        self.ordering = ordering
        self.record_every = record_every
        self.step_hook = step_hook
        self.debug_logging = debug_logging
        self.release_gil = release_gil

        if record is None:
            record = [f"{inst}.{v.name}" for inst, md in system.model_descriptions.items()
                      for v in md.modelVariables if v.causality == "output" and v.type == "Real"]
        self.record_names: list[str] = []
        self._record_refs: list[tuple[str, str]] = []
        for name in record:
            ref = _split_ref(name, "record")
            v = system._lookup(ref, f"record {name!r}")
            if v.type != "Real":
                raise ConfigurationError(f"record {name!r}: only Real variables can be recorded (got {v.type})")
            label = f"{ref[0]}.{ref[1]}"
            if label in self.record_names:
                raise ConfigurationError(f"record: {label} listed twice")
            if "," in label or '"' in label:
                raise ConfigurationError(f"record: {label!r} cannot be a CSV column name")
            self.record_names.append(label)
            self._record_refs.append(ref)

        n_rows = self.N // record_every + 1
        self._time = self.t0 + (np.arange(n_rows) * record_every).astype(np.float64) * step   # t0 + n*h
        self._data = np.zeros((n_rows, len(self.record_names)), dtype=np.float64)
        self._rows = 0
        self.n = 0                      # step counter: current time is t0 + n*h
        self._slaves: dict = {}
        self._comp: dict = {}
        self._state: dict[str, str] = {}   # instance -> instantiated|initializing|initialized|error|fatal|...
        self._dirs: list[str] = []
        self._snapshots: list[Snapshot] = []
        self._initialized = False
        self._closed = False
        self._callbacks = None
        self._last_message: dict[str, str] = {}   # instance -> last discard/error/fatal message it logged
        self._build_plan()

    # -- plan: buffers and call lists, built once ------------------------------------------------------------

    def _build_plan(self):
        sysm = self.system
        insts = list(sysm.fmus)
        vr = {inst: {name: v.valueReference for name, v in sysm._vars[inst].items()} for inst in insts}
        # Each source output is placed by its first consumer (target instance, target value reference), and
        # the instance groups of a level by their first output's consumer: when one FMU's inputs are fed by
        # several FMUs of a level (the controller by the plant and the reference), its inputs then lie
        # contiguous and in value-reference order in S, and fmi2SetReal reads them from S without a copy.
        consumers: dict[tuple[str, str], tuple[int, int]] = {}
        for src, dst in sysm.connections:
            key = (insts.index(dst[0]), vr[dst[0]][dst[1]])
            consumers[src] = min(consumers.get(src, key), key)
        sources = sorted({s for s, _ in sysm.connections}, key=lambda p: (consumers[p], insts.index(p[0]), p[1]))
        # source buffer S: [connected source outputs grouped by (level, instance) | extra recorded variables]
        s_index: dict[tuple[str, str], int] = {}
        get_groups: list[tuple[int, str, list[str]]] = []   # (level, inst, [outputs]) in S order
        max_level = max(sysm.levels.values(), default=-1)
        for lv in range(max_level + 1):
            level_insts = sorted({s[0] for s in sources if sysm.levels[s] == lv},
                                 key=lambda i: min(consumers[s] for s in sources if s[0] == i))
            for inst in level_insts:
                outs = [s[1] for s in sources if s[0] == inst and sysm.levels[s] == lv]
                if outs:
                    get_groups.append((lv, inst, outs))
                    for o in outs:
                        s_index[(inst, o)] = len(s_index)

        extra: dict[str, list[str]] = {}                  # other recorded variables, one GetReal per instance
        for ref in self._record_refs:
            if ref not in s_index and ref not in sysm.fed_by:
                extra.setdefault(ref[0], []).append(ref[1])
        for inst, names in extra.items():                 # contiguous per instance in S
            for name in names:
                s_index[("#rec", inst, name)] = len(s_index)
        rec_index = []
        for ref in self._record_refs:
            if ref in s_index:
                rec_index.append(s_index[ref])
            elif ref in sysm.fed_by:                      # connected input: the value transferred to it
                rec_index.append(s_index[sysm.fed_by[ref]])
            else:
                rec_index.append(s_index[("#rec",) + ref])
        n_s = len(s_index)
        self._S = (c_double * max(n_s, 1))()
        self._S_np = np.frombuffer(self._S, dtype=np.float64)
        self._rec_index = np.array(rec_index, dtype=np.intp)

        # input buffer I: connected inputs grouped by (stage, target instance)
        def stage_of(dst):
            return sysm.levels[sysm.fed_by[dst]]
        targets = [d for _, d in sysm.connections]
        set_groups: list[tuple[int, str, list[str]]] = []
        i_src: list[int] = []
        for lv in range(max_level + 1):
            for inst in insts:
                ins = sorted([d[1] for d in targets if d[0] == inst and stage_of(d) == lv],
                             key=lambda n: vr[inst][n])
                if ins:
                    set_groups.append((lv, inst, ins))
                    i_src.extend(s_index[sysm.fed_by[(inst, n)]] for n in ins)
        n_i = len(i_src)
        self._I = (c_double * max(n_i, 1))()
        self._I_np = np.frombuffer(self._I, dtype=np.float64)

        # group description with offsets (function pointers are bound after loading)
        self._get_groups = []
        off = 0
        for lv, inst, outs in get_groups:
            self._get_groups.append((lv, inst, [vr[inst][o] for o in outs], off))
            off += len(outs)
        self._extra_groups = []
        for inst, names in extra.items():
            self._extra_groups.append((inst, [vr[inst][n] for n in names], s_index[("#rec", inst, names[0])]))
        self._set_groups = []
        off = 0
        for lv, inst, ins in set_groups:
            self._set_groups.append((lv, inst, [vr[inst][n] for n in ins], off))
            off += len(ins)
        self._i_src = i_src
        self._max_level = max_level
        self._vr = vr

    def _bind(self):
        """Build the transfer stages with raw ctypes function pointers and preallocated arrays, and compile
        the stepping loop for them (unrolled, no per-step lookups or allocations)."""
        S = self._S
        dsize = ctypes.sizeof(c_double)

        def view(buf, off, n):
            return (c_double * n).from_buffer(buf, off * dsize)

        def vrs(lst):
            return (c_uint * len(lst))(*lst)

        def call(fname, inst, v, buf):
            return ("call", self._slaves[inst]._functions[fname], self._comp[inst], vrs(v), len(v), buf, inst, fname)

        def stage(get_g, set_g):
            ops = [call("fmi2GetReal", inst, v, view(S, off, len(v))) for _, inst, v, off in get_g]
            sets = []
            for _, inst, v, off in set_g:
                src = self._i_src[off:off + len(v)]
                if src == list(range(src[0], src[0] + len(src))):
                    # the inputs are contiguous in the source buffer: set them straight from it, no copy
                    sets.append(call("fmi2SetReal", inst, v, view(S, src[0], len(v))))
                    continue
                runs = []                                  # (dst offset in I, src offset in S, length)
                for j, sidx in enumerate(src):
                    if runs and runs[-1][1] + runs[-1][2] == sidx:
                        runs[-1][2] += 1
                    else:
                        runs.append([off + j, sidx, 1])
                if len(src) <= 8:                          # a few scalar copies are the cheapest
                    ops.append(("copy", [(off + j, sidx) for j, sidx in enumerate(src)]))
                elif len(runs) <= 4:
                    for d, sx, ln in runs:
                        ops.append(("memmove", ctypes.addressof(self._I) + d * dsize,
                                    ctypes.addressof(S) + sx * dsize, ln * dsize))
                else:
                    ops.append(("take", np.array(src, dtype=np.intp), self._I_np[off:off + len(v)]))
                sets.append(call("fmi2SetReal", inst, v, view(self._I, off, len(v))))
            return ops + sets

        self._dep_stages = [stage([g for g in self._get_groups if g[0] == lv],
                                  [g for g in self._set_groups if g[0] == lv])
                            for lv in range(self._max_level + 1)]
        if self.ordering == "jacobi":
            loop_stages = [stage(self._get_groups, self._set_groups)]
        else:
            loop_stages = self._dep_stages
        self._extra_gets = [call("fmi2GetReal", inst, v, view(S, off, len(v))) for inst, v, off in self._extra_groups]
        dosteps = [(self._slaves[inst]._functions["fmi2DoStep"], self._comp[inst], inst) for inst in self.system.fmus]
        self._loop_fn = self._compile_loop(dosteps, [op for st in loop_stages for op in st], self._extra_gets)

    def _compile_loop(self, dosteps, transfer_ops, record_ops):
        """Generate the stepping loop as straight-line Python over local names (bound once)."""
        env = {"take": np.take, "memmove": ctypes.memmove, "check": self._check, "S_np": self._S_np,
               "S": self._S, "I": self._I,
               "rec_index": self._rec_index, "data": self._data, "hook": self.step_hook,
               "t0": self.t0, "h": self.h, "k": self.record_every,
               "flag": 0 if self.system.can_get_and_set_state else 1}   # noSetFMUStatePriorToCurrentPoint
        lines = ["def loop(n, end, rows, cell):",
                 "    try:",
                 "        while n < end:",
                 "            t = t0 + n * h"]
        ind = " " * 12

        # The hot calls go through untyped function pointers with ctypes arguments built once: with
        # argtypes, ctypes converts every argument on every call (~0.8 us for fmi2GetReal's four). With
        # release_gil=False (default) the pointers are PYFUNCTYPE: the call keeps the GIL instead of
        # releasing and re-acquiring it (an FMU that needs it, e.g. pythonfmu's, takes it re-entrantly).
        proto = ctypes.CFUNCTYPE(c_int) if self.release_gil else ctypes.PYFUNCTYPE(c_int)

        def raw(f):
            return proto(ctypes.cast(f, c_void_p).value)

        def comp(c):
            return c_void_p(c.value if isinstance(c, c_void_p) else c)

        def emit_call(op, i, indent):
            _, f, c, vr, nvr, buf, inst, fname = op
            env.update({f"f{i}": raw(f), f"c{i}": comp(c), f"v{i}": vr, f"n{i}": c_size_t(nvr), f"b{i}": buf,
                        f"i{i}": inst})
            return [f"{indent}st = f{i}(c{i}, v{i}, n{i}, b{i})",
                    f"{indent}if st: check(st, i{i}, {fname!r}, t, n, rows)"]

        env.update({"tc": c_double(0.0), "hc": c_double(self.h), "flagc": c_int(env["flag"])})
        i = 0
        lines.append(f"{ind}tc.value = t")
        for f, c, inst in dosteps:
            env.update({f"f{i}": raw(f), f"c{i}": comp(c), f"i{i}": inst})
            lines += [f"{ind}st = f{i}(c{i}, tc, hc, flagc)",
                      f"{ind}if st: check(st, i{i}, 'fmi2DoStep', t, n, rows)"]
            i += 1
        lines += [f"{ind}n += 1", f"{ind}t = t0 + n * h"]
        for op in transfer_ops:
            if op[0] == "call":
                lines += emit_call(op, i, ind)
            elif op[0] == "memmove":
                lines.append(f"{ind}memmove({op[1]}, {op[2]}, {op[3]})")
            elif op[0] == "copy":
                lines += [f"{ind}I[{d}] = S[{sx}]" for d, sx in op[1]]
            else:
                env.update({f"x{i}": op[1], f"o{i}": op[2]})
                lines.append(f"{ind}take(S_np, x{i}, out=o{i}, mode='clip')")
            i += 1
        lines.append(f"{ind}if n % k == 0:")
        for op in record_ops:
            lines += emit_call(op, i, ind + "    ")
            i += 1
        m = len(self._rec_index)
        if m:
            runs = []                                      # (column, S offset, length)
            for j, sidx in enumerate(self._rec_index.tolist()):
                if runs and runs[-1][1] + runs[-1][2] == sidx:
                    runs[-1][2] += 1
                else:
                    runs.append([j, sidx, 1])
            if m <= 8:                                     # a few scalar copies into a ctypes view of data
                env["D"] = (c_double * self._data.size).from_address(self._data.ctypes.data)
                lines.append(f"{ind}    r = rows * {m}")
                lines += [f"{ind}    D[r + {j}] = S[{sidx}]" for j, sidx in enumerate(self._rec_index.tolist())]
            elif len(runs) <= 4:                           # copy row pieces with memmove, no temporaries
                dsize = ctypes.sizeof(c_double)
                dbase, sbase = self._data.ctypes.data, ctypes.addressof(self._S)
                for col, sidx, ln in runs:
                    lines.append(f"{ind}    memmove({dbase + col * dsize} + rows * {m * dsize}, "
                                 f"{sbase + sidx * dsize}, {ln * dsize})")
            else:
                lines.append(f"{ind}    take(S_np, rec_index, out=data[rows], mode='clip')")
        lines.append(f"{ind}    rows += 1")
        if self.step_hook is not None:
            lines.append(f"{ind}hook(n, t)")
        lines += ["    finally:",
                  "        cell[0] = n",
                  "        cell[1] = rows"]
        # every bound object becomes a keyword-only default, i.e. a local of the loop (LOAD_FAST)
        bound = ", ".join(f"{name}={name}" for name in env if name.isidentifier())
        lines[0] = f"def loop(n, end, rows, cell, *, {bound}):"
        src = "\n".join(lines) + "\n"
        self._loop_source = src
        exec(compile(src, f"<fmikit.master loop {id(self):x}>", "exec"), env)
        return env["loop"]

    # -- status handling ---------------------------------------------------------------------------------------

    def _check(self, status: int, inst: str, function: str, t: float, n: int | None = None,
               rows: int | None = None):
        """Called only when status != fmi2OK (n, rows: the loop's counters)."""
        if n is not None:
            self.n, self._rows = n, rows
        if status == 1:
            log.warning("FMU instance '%s': %s returned fmi2Warning at t=%.12g", inst, function, t)
            return
        if status == 4:
            self._state[inst] = "fatal"
        elif status == 3:
            self._state[inst] = "error"
        elif status == 2:
            self._state[inst] = "discarded"
        else:
            self._state[inst] = "error"
        said = self._last_message.get(inst)
        raise SimulationError(f"FMU instance '{inst}': {function} returned {_status_name(status)} at t={t:.12g} "
                              f"(step {self.n} of {self.N})" + (f": {said}" if said else ""),
                              result=self.result, instance=inst, function=function, time=t, status=status)

    # -- lifecycle -----------------------------------------------------------------------------------------

    @property
    def time(self) -> float:
        return self.t0 + self.n * self.h

    @property
    def result(self) -> Result:
        """Rows recorded so far (views into the preallocated arrays)."""
        return Result(self._time[:self._rows], self._data[:self._rows], self.record_names)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False

    def initialize(self):
        """Extract, instantiate, set parameters, initialize and propagate initial values (once)."""
        if self._initialized:
            return
        if self._closed:
            raise RuntimeError("simulation is closed")
        self._initialized = True
        self._closing_on_error(self._initialize)

    def _closing_on_error(self, fn, *args):
        """Run fn; on any exception (Ctrl-C included) attach the rows so far, close everything, re-raise."""
        try:
            return fn(*args)
        except BaseException as e:
            if not isinstance(e, SimulationError):
                try:
                    e.result = self.result
                except Exception:  # noqa: BLE001
                    pass
            self.close()
            raise

    def _initialize(self):
        from fmpy import extract
        from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, \
            fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE
        from fmpy import calloc, free

        cb = fmi2CallbackFunctions()
        self._log_id = next(_LOG_IDS)
        _LOG_TARGETS[self._log_id] = self
        cb.componentEnvironment = self._log_id
        cb.logger = _log_callback()
        cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        try:
            from fmpy.logging import addLoggerProxy   # formats the variadic message in C
            addLoggerProxy(byref(cb))
        except Exception:  # noqa: BLE001
            pass
        self._callbacks = cb
        t0 = self.t0
        sysm = self.system
        for inst, path in sysm.fmus.items():
            md = sysm.model_descriptions[inst]
            d = self._unzip_dirs.get(inst)
            if d is None:
                d = tempfile.mkdtemp(prefix=f"cosim_{inst}_")
                self._dirs.append(d)
                extract(str(path), d)
            slave = FMU2Slave(guid=md.guid, unzipDirectory=d, modelIdentifier=md.coSimulation.modelIdentifier,
                              instanceName=inst)
            self._slaves[inst] = slave
            try:
                slave.instantiate(callbacks=cb, loggingOn=self.debug_logging)
            except Exception as e:  # noqa: BLE001 - fmpy raises a bare Exception when NULL is returned
                raise SimulationError(f"FMU instance '{inst}': fmi2Instantiate failed at t={t0!r}: {e}",
                                      result=self.result, instance=inst, function="fmi2Instantiate",
                                      time=t0) from e
            self._comp[inst] = slave.component
            self._state[inst] = "instantiated"
        self._bind()

        for inst, slave in self._slaves.items():
            st = slave._functions["fmi2SetupExperiment"](self._comp[inst], 0, 0.0, t0, 1, self.stop_time)
            if st:
                self._check(st, inst, "fmi2SetupExperiment", t0)
        self._set_parameters()
        for inst, slave in self._slaves.items():
            st = slave._functions["fmi2EnterInitializationMode"](self._comp[inst])
            self._state[inst] = "initializing"
            if st:
                self._check(st, inst, "fmi2EnterInitializationMode", t0)
        self._transfer(self._dep_stages, t0)
        for inst, slave in self._slaves.items():
            st = slave._functions["fmi2ExitInitializationMode"](self._comp[inst])
            self._state[inst] = "initialized"
            if st:
                self._check(st, inst, "fmi2ExitInitializationMode", t0)
        self._transfer(self._dep_stages, t0)
        self.n = 0
        self._rows = 0
        self._record(t0)

    def _set_parameters(self):
        by_inst: dict[str, dict[str, list]] = {}
        for (inst, name), value in self.system.parameters.items():
            v = self.system._vars[inst][name]
            kind = "Integer" if v.type == "Enumeration" else v.type
            by_inst.setdefault(inst, {}).setdefault(kind, []).append((v.valueReference, value))
        for inst, kinds in by_inst.items():
            fns = self._slaves[inst]._functions
            for kind, items in kinds.items():
                n = len(items)
                vrs = (c_uint * n)(*[i[0] for i in items])
                if kind == "Real":
                    vals = (c_double * n)(*[i[1] for i in items])
                elif kind in ("Integer", "Boolean"):
                    vals = (c_int * n)(*[int(i[1]) for i in items])
                else:
                    vals = (c_char_p * n)(*[i[1].encode("utf-8") for i in items])
                fname = f"fmi2Set{kind}"
                st = fns[fname](self._comp[inst], vrs, n, vals)
                if st:
                    self._check(st, inst, fname, self.t0)

    def _transfer(self, stages, t):
        """Run transfer stages (initialization; the stepping loop runs a compiled copy of them)."""
        for ops in stages:
            for op in ops:
                if op[0] == "call":
                    _, f, c, vr, nvr, buf, inst, fname = op
                    st = f(c, vr, nvr, buf)
                    if st:
                        self._check(st, inst, fname, t)
                elif op[0] == "memmove":
                    ctypes.memmove(op[1], op[2], op[3])
                elif op[0] == "copy":
                    for d, sx in op[1]:
                        self._I[d] = self._S[sx]
                else:
                    np.take(self._S_np, op[1], out=op[2], mode="clip")

    def _record(self, t):
        self._transfer([self._extra_gets], t)
        if len(self._rec_index):
            np.take(self._S_np, self._rec_index, out=self._data[self._rows], mode="clip")
        self._rows += 1

    def advance(self, steps: int | None = None) -> Result:
        """Do `steps` macro steps (default: to stop_time); returns the rows recorded so far.

        On any exception (SimulationError, KeyboardInterrupt, ...) the simulation is closed and the exception
        carries the partial rows in ``.result``.
        """
        self.initialize()
        if self._closed:
            raise RuntimeError("simulation is closed")
        end = self.N if steps is None else min(self.N, self.n + int(steps))
        self._closing_on_error(self._loop, end)
        return self.result

    def advance_to(self, time: float) -> Result:
        """Advance to the communication point nearest to `time`."""
        return self.advance(round((time - self.t0) / self.h) - self.n)

    def _loop(self, end: int):
        cell = [self.n, self._rows]
        try:
            self._loop_fn(self.n, end, self._rows, cell)
        finally:
            self.n, self._rows = cell

    def run(self, close: bool = True) -> Result:
        """Initialize (if needed), run to stop_time and return the result; closes unless close=False."""
        try:
            return self.advance()
        finally:
            if close:
                self.close()

    # -- snapshots -----------------------------------------------------------------------------------------

    def _require_state(self):
        missing = [inst for inst, md in self.system.model_descriptions.items()
                   if not md.coSimulation.canGetAndSetFMUstate]
        if missing:
            raise ConfigurationError("snapshot/restore needs canGetAndSetFMUstate on every FMU; not declared by: "
                                     + ", ".join(missing))
        self.initialize()
        if self._closed:
            raise RuntimeError("simulation is closed")

    def snapshot(self) -> Snapshot:
        """Save the state of every instance and the master's counters at the current communication point."""
        from fmpy.fmi2 import fmi2FMUstate
        self._require_state()
        states = {}
        snap = Snapshot(self.n, self._rows, states, (bytes(self._S), bytes(self._I)))
        try:
            for inst, slave in self._slaves.items():
                s = fmi2FMUstate()
                st = slave._functions["fmi2GetFMUstate"](self._comp[inst], byref(s))
                states[inst] = s
                if st:
                    self._check(st, inst, "fmi2GetFMUstate", self.time)
        except BaseException:
            self.close()
            raise
        self._snapshots.append(snap)
        return snap

    def restore(self, snap: Snapshot):
        """Restore a snapshot taken from this simulation; recorded rows after it are discarded."""
        self._require_state()
        if snap.freed or snap not in self._snapshots:
            raise ValueError("snapshot was freed or does not belong to this simulation")
        try:
            for inst, slave in self._slaves.items():
                st = slave._functions["fmi2SetFMUstate"](self._comp[inst], snap.states[inst])
                if st:
                    self._check(st, inst, "fmi2SetFMUstate", self.t0 + snap.n * self.h)
        except BaseException:
            self.close()
            raise
        self.n = snap.n
        self._rows = snap.rows
        ctypes.memmove(self._S, snap.buffers[0], len(snap.buffers[0]))
        ctypes.memmove(self._I, snap.buffers[1], len(snap.buffers[1]))

    def free_snapshot(self, snap: Snapshot):
        if snap.freed:
            return
        snap.freed = True
        if snap in self._snapshots:
            self._snapshots.remove(snap)
        for inst, s in snap.states.items():
            if self._state.get(inst) in ("fatal",) or inst not in self._comp:
                continue
            try:
                self._slaves[inst]._functions["fmi2FreeFMUstate"](self._comp[inst], byref(s))
            except Exception:  # noqa: BLE001
                log.exception("FMU instance '%s': fmi2FreeFMUstate failed", inst)

    # -- cleanup -------------------------------------------------------------------------------------------

    def close(self):
        """Terminate (where allowed), free every instance and remove the extraction folders. Idempotent."""
        if self._closed:
            return
        self._closed = True
        for snap in list(self._snapshots):
            self.free_snapshot(snap)
        for inst, slave in self._slaves.items():
            if self._state.get(inst) in ("initialized", "discarded"):
                try:
                    st = slave._functions["fmi2Terminate"](self._comp[inst])
                    self._state[inst] = "terminated"
                    if st:
                        log.warning("FMU instance '%s': fmi2Terminate returned %s at t=%.12g",
                                    inst, _status_name(st), self.time)
                except Exception:  # noqa: BLE001
                    log.exception("FMU instance '%s': fmi2Terminate failed", inst)
        for inst, slave in self._slaves.items():
            state = self._state.get(inst)
            if state == "fatal" and not FREE_AFTER_FATAL:
                log.warning("FMU instance '%s' returned fmi2Fatal: not freed, its library stays loaded "
                            "(freeing it crashes pythonfmu 0.7.0 later)", inst)
                continue
            try:
                if state is not None:                     # None: fmi2Instantiate failed
                    slave._functions["fmi2FreeInstance"](self._comp[inst])
                    self._state[inst] = "freed"
                slave.freeLibrary()
            except Exception:  # noqa: BLE001
                log.exception("FMU instance '%s': freeing failed", inst)
        self._loop_fn = None
        self._dep_stages = self._extra_gets = []
        for d in self._dirs:
            shutil.rmtree(d, ignore_errors=True)

    @property
    def closed(self) -> bool:
        return self._closed

    @property
    def extract_dirs(self) -> list[str]:
        """Temporary folders the FMUs were extracted to (removed by close())."""
        return list(self._dirs)

    @property
    def instance_states(self) -> dict[str, str]:
        return dict(self._state)


def simulate(fmus: Mapping[str, str | Path], connections: Iterable, step: float, stop_time: float,
             start_time: float = 0.0, parameters: Mapping | None = None, ordering: str = "dependencies",
             record: Iterable[str] | None = None, record_every: int = 1,
             allow_unconnected: bool | Iterable[str] = False, csv: str | Path | None = None) -> Result:
    """Build the system, run it and return the result (optionally also written to `csv`).

    On SimulationError the partial result is in the exception's ``.result`` (and written to `csv` if given).
    """
    system = System(fmus, connections, parameters, allow_unconnected=allow_unconnected)
    sim = Simulation(system, step, stop_time, start_time=start_time, ordering=ordering, record=record,
                     record_every=record_every)
    try:
        result = sim.run()
    except BaseException:
        if csv is not None:
            sim.result.to_csv(csv)
        raise
    if csv is not None:
        result.to_csv(csv)
    return result
