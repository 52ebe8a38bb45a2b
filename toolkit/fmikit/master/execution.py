"""The execution: lifecycle of the instances, status handling, the step loop, snapshots.

Per-step sequence at communication point n -> n+1 (:meth:`Simulation._steps`, the only step loop):
    fmi2DoStep(t_n, h) (fmi3DoStep for an FMI 3.0 instance) for every instance (in system order);
    the transfer stages of the algorithm (:mod:`fmikit.master.algorithm`);
    the observers due at n+1 (:mod:`fmikit.master.observers`).

The loop is plain Python over raw ctypes function pointers with ctypes arguments built once
(:meth:`fmikit.binding.Instance.raw`); a status is checked as a plain int and handled only when
it is not fmi2OK. FMI 2.0 and FMI 3.0 instances mix freely: each is driven through its API
(:mod:`fmikit.binding`), with the same buffers, orderings and observers. A Model Exchange instance's step
is the master's integration of it (:mod:`fmikit.master.model_exchange`), a Python call in the same list.

An FMU that asks to end the simulation (FMI 2.0: fmi2DoStep returns fmi2Discard and
fmi2GetBooleanStatus(fmi2Terminated) is true; FMI 3.0: fmi3DoStep's ``terminateSimulation``; Model
Exchange: ``terminateSimulation`` of the event iteration or of CompletedIntegratorStep) ends it: the other
instances finish that step, the next point's transfer is made (no input of an instance that asked is
set), its row is recorded at the time the FMU reached (FMI 2.0: fmi2LastSuccessfulTime; Model Exchange:
the event's time) and the run returns its rows with a note (:attr:`Simulation.end_note`,
:attr:`Result.note`, logged as a warning).

Status handling: fmi2Warning is logged (logger ``fmikit.master``); fmi2Discard (not asking to end),
fmi2Error and fmi2Fatal raise :class:`SimulationError` naming the instance, the FMI call and the time,
with the rows recorded so far in ``.result``. On any exception (KeyboardInterrupt included) every instance
is terminated where FMI 2.0 allows it (not after fmi2Error/fmi2Fatal, not before initialization) and
freed, except that an instance that returned fmi2Fatal is never freed (:data:`fmikit.binding.FREE_AFTER_FATAL`).
"""
from __future__ import annotations

import ctypes
import math
from ctypes import c_double, c_int, c_size_t
from functools import partial
from typing import Callable, Iterable, Mapping

import numpy as np

from . import model_exchange as ME
from . import native_loop
from . import parameters as P
from .algorithm import ALGORITHMS, Convert, DiscreteLayout, Layout
from .. import binding
from ..archive import ArchiveError
from ..binding import Instance, InstantiationError, MessageSink, callbacks, log
from .errors import DISCARD, ERROR, FATAL, WARNING, ConfigurationError, SimulationError, status_name
from .system import _one_line, check_binary
from .observers import Observation, Observer, Result, StepHook, TimeSeriesObserver, positive_every
from .system import System, split_ref


def _gather(moves, takes, S_np, _unused) -> int:
    """Copy source values into the input buffer (memmove runs or one np.take); a step-loop call."""
    for dst, src, size in moves:
        ctypes.memmove(dst, src, size)
    for idx, out in takes:
        np.take(S_np, idx, out=out, mode="clip")
    return 0


def _convert(dst, src, _unused1, _unused2) -> int:
    """Copy the values of ``src`` into ``dst`` (buffers of different C types); a step-loop call."""
    for k in range(len(src)):
        dst[k] = src[k]
    return 0


#: the status the loops report when an FMI 3.0 instance asked to end the simulation (no FMI status); a
#: Model Exchange step reports it too
TERMINATE_REQUESTED = ME.TERMINATE_REQUESTED
#: what each fmi*DoStep gets as its step: ``"constant"`` h, or ``"differences"`` t_(n+1) - t_n
STEP_SIZES = ("constant", "differences")


def _next_step_size(hc, tc, t0: float, h: float) -> int:
    """Set ``hc`` to t_(n+1) - t_n for the point t_n in ``tc`` (the first call of a step, step_sizes
    "differences"): t_n + h_n is then t_(n+1) exactly, as in fmpy.simulate_fmu; a step-loop call."""
    n = round((tc.value - t0) / h)
    hc.value = (t0 + (n + 1) * h) - tc.value
    return 0


class _EndRequested(Exception):
    """Internal: instance ``inst`` asked to end the simulation in the step from the current point (``how``:
    in words); ``stepped_all``: every other instance has done that step already."""

    def __init__(self, inst: str, how: str, stepped_all: bool = False):
        super().__init__(inst)
        self.inst, self.how, self.stepped_all = inst, how, stepped_all


class Snapshot:
    """Saved state of a whole system (FMU states of every instance + the master's counters)."""

    def __init__(self, n, states, buffers):
        self.n = n
        self.states = states      # {inst: fmi2FMUstate or fmi3FMUState}
        self.buffers = buffers    # copies of the master's value buffers
        self.freed = False


class Simulation:
    """Fixed-step run of a :class:`System`.

    step, stop_time, start_time: macro step and interval; (stop - start) / step must be an integer N
        (within 1e-9 relative). Communication points are t_n = start_time + n*step, n = 0..N.
    ordering: "dependencies" (default) or "jacobi" (:mod:`fmikit.master.algorithm`).
    record: names "inst.var" of Real variables to record (None: every Real output of every instance).
    record_every: k; rows at n = 0, k, 2k, ... <= N. ``record``/``record_every`` make the recorder behind
        :attr:`result` (a :class:`TimeSeriesObserver`).
    observers: further :class:`Observer` objects (e.g. a decimating recorder next to a full-rate one),
        called after the recorder at their communication points.
    step_hook: optional callable(n, t) called at every communication point, after the observers.
    parameters: {inst: {name: value}} overriding or adding to the system's values for this run (checked
        like the system's: type, causality, variability, min/max).
    release_gil: release Python's GIL during each FMI call of the step loop (default False: keep it,
        which is cheaper; set True for native FMUs whose long computations should let other Python
        threads run).
    native_loop: step with the C loop of :mod:`fmikit.master.native_loop` (same calls, results and
        errors; observers other than the recorder are called from Python between chunks): None (default)
        uses it when no FMU needs an execution tool (needsExecutionTool="false") and it can be built,
        True requires it, False uses the Python loop.
    debug_logging: loggingOn passed to fmi2Instantiate (default True: pythonfmu forwards no log message at
        all, not even warnings, when it is off). FMU messages go to logger "fmikit.master.fmu" with the
        instance name; fmi2OK messages at DEBUG level.
    step_sizes: the communicationStepSize of each fmi2DoStep / fmi3DoStep: "constant" (default: h; the
        communication points are t_n = t0 + n h either way) or "differences" (t_(n+1) - t_n, which
        fmpy.simulate_fmu passes, so that an FMU adding the steps it is given lands on t_(n+1) exactly).
        "differences" runs the Python loop (the C loop passes h).
    solver: the solver of the Model Exchange instances (:mod:`fmikit.master.model_exchange`): "cvode"
        (default: fmpy's CVode, fmpy's tolerances), "euler" (fmpy's explicit Euler, one step per
        communication step), or a ``CVode(relative_tolerance=..., max_step=...)`` / ``Euler(substeps=...)``.

    Use as a context manager or call close(); run() closes by default.
    """

    def __init__(self, system: System, step: float, stop_time: float, start_time: float = 0.0,
                 ordering: str = "dependencies", record: Iterable[str] | None = None, record_every: int = 1,
                 step_hook: Callable[[int, float], None] | None = None, debug_logging: bool = True,
                 release_gil: bool = False, parameters: Mapping | None = None,
                 observers: Iterable[Observer] = (), native_loop: bool | None = None,
                 step_sizes: str = "constant", solver="cvode"):
        if not isinstance(system, System):
            raise ConfigurationError(f"system must be a fmikit.master.System, got {system!r}")
        self.system = system
        self.native_loop = native_loop
        try:
            step, stop_time, start_time = float(step), float(stop_time), float(start_time)
        except (TypeError, ValueError) as e:
            raise ConfigurationError(f"step, stop_time and start_time must be numbers: {e}") from None
        if step_sizes not in STEP_SIZES:
            raise ConfigurationError(f"step_sizes must be one of {', '.join(map(repr, STEP_SIZES))}, "
                                     f"got {step_sizes!r}")
        self.step_sizes = step_sizes
        try:
            self.solver = ME.solver_of(solver)
        except ValueError as e:
            raise ConfigurationError(str(e)) from None
        if not (math.isfinite(step) and step > 0):
            raise ConfigurationError(f"step must be a positive finite number, got {step!r}")
        if not (math.isfinite(start_time) and math.isfinite(stop_time)):
            raise ConfigurationError(f"start_time and stop_time must be finite numbers, got start_time="
                                     f"{start_time!r}, stop_time={stop_time!r}")
        if not stop_time > start_time:
            raise ConfigurationError(f"stop_time ({stop_time!r}) must be greater than start_time ({start_time!r})")
        ratio = (stop_time - start_time) / step
        n_steps = round(ratio)
        if n_steps < 1 or abs(ratio - n_steps) > 1e-9 * n_steps:
            raise ConfigurationError(f"(stop_time - start_time) / step = {ratio!r} is not an integer: "
                                     f"step {step!r} does not divide [{start_time!r}, {stop_time!r}]")
        if ordering not in ALGORITHMS:
            raise ConfigurationError(f"ordering must be one of {', '.join(map(repr, ALGORITHMS))}, got {ordering!r}")
        self.h = step
        self.t0 = start_time
        self.stop_time = stop_time
        self.N = n_steps
        self.ordering = ordering
        self.algorithm = ALGORITHMS[ordering]
        self.record_every = positive_every(record_every, "record_every")
        self.debug_logging = debug_logging
        self.release_gil = release_gil
        self.parameters = P.merge(system.parameters, system.check_parameters(parameters))

        self.recorder = TimeSeriesObserver(system, record, record_every, "record_every")
        self.record_names = self.recorder.names
        self.observers: list[Observer] = [self.recorder, *observers]
        if step_hook is not None:
            self.observers.append(StepHook(step_hook))
        for obs in self.observers[1:]:
            if not isinstance(obs, Observer):
                raise ConfigurationError(f"observer {obs!r} is not a fmikit.master.Observer")
            positive_every(obs.every, f"observer {type(obs).__name__}.every")
        reads = {id(o): [split_ref(r, f"observer {type(o).__name__}") for r in o.variables] for o in self.observers}
        is_real = {}
        for refs in reads.values():
            for ref in refs:
                is_real[ref] = system._lookup(ref, f"observed variable {ref[0]}.{ref[1]}").type == "Real"
        observed = [ref for refs in reads.values() for ref in refs]
        self.layout = Layout(system, [ref for ref in observed if is_real[ref]])
        # variables that are not Real: their own buffers, read with the extra reads (algorithm.DiscreteLayout)
        self.discrete = DiscreteLayout(system, [ref for ref in observed if not is_real[ref]])
        self._extra_readers = {key for key, refs in reads.items()
                               if any(r in self.layout.extra_refs or not is_real[r] for r in refs)}
        observation = Observation(self.layout.S_np, ctypes.addressof(self.layout.S), self.layout.index,
                                  self.N, self.t0, self.h, self.discrete.values)
        for obs in self.observers:
            try:
                obs.start(observation)
            except (MemoryError, ValueError) as e:
                if not isinstance(obs, TimeSeriesObserver):
                    raise
                # numpy cannot allocate the rows ("Maximum allowed size exceeded", MemoryError)
                raise ConfigurationError(f"the recorder cannot hold {self.N // obs.every + 1:.3g} rows of "
                                         f"{len(obs.names)} columns ({self.N:.3g} steps of {self.h!r} s, recorded "
                                         f"every {obs.every}; {' '.join(str(e).split()) or type(e).__name__}): "
                                         "a larger step or record_every is needed") from None

        self.n = 0                      # step counter: current time is t0 + n*h
        self._instances: dict[str, Instance] = {}
        self._snapshots: list[Snapshot] = []
        self._initialized = False
        self._closed = False
        self._messages = MessageSink()
        self._callbacks = None
        self._due = 0
        #: the events the Model Exchange instances handled, in order (model_exchange.Event)
        self.events: list[ME.Event] = []
        #: why the run ended before stop_time, when an FMU asked to end it (None otherwise)
        self.end_note: str | None = None

    # -- binding: the call lists of the step loop, built once after instantiation ------------------------------

    def _bind(self):
        """Flatten each transfer plan into one tuple of calls ``f(c, v, k, b) -> status`` with their
        arguments built once: an FMI call through a raw pointer, or a gather of values into ``I``."""
        inst = self._instances
        gil = self.release_gil

        def fmi(call):
            if isinstance(call, Convert):
                return (_convert, call.dst, call.src, None, None, "", "convert", None)
            return (inst[call.inst].raw(call.function, gil), inst[call.inst].component, call.vrs,
                    c_size_t(len(call.vrs)), call.buf, call.inst, call.function,
                    None if call.n_values is None else c_size_t(call.n_values))

        def flat(stages):
            ops = []
            for st in stages:
                ops += [fmi(c) for c in st.reads]
                if st.moves or st.takes:
                    ops.append((_gather, tuple(st.moves), tuple(st.takes), self.layout.S_np, None, "", "gather",
                                None))
                ops += [fmi(c) for c in st.writes]
            return tuple(ops)

        discrete = tuple(fmi(c) for c in self.discrete.transfers)
        step_ops = discrete + flat(self.algorithm.step_stages(self.layout))
        post = self._after_transfer_ops(step_ops)
        self._initial_ops = discrete + flat(self.layout.dependency_stages()) + post
        self._step_ops = step_ops + post
        self._extra_ops = tuple(fmi(c) for c in self.layout.extra_reads) \
            + tuple(fmi(c) for c in self.discrete.reads)
        self._tc, self._hc = c_double(self.t0), c_double(self.h)
        # noSetFMUStatePriorToCurrentPoint: true unless every FMU can restore states (snapshots)
        self._flag = c_int(0 if self.system.can_get_and_set_state else 1)
        # the step loop calls each op with its arguments bound once (the time by reference, in _tc): a
        # partial is called in C, cheaper than unpacking a tuple per call; a failing call is named through
        # the id of its partial
        steps = {name: i.do_step_call(self._tc, self._hc, self._flag.value, gil) for name, i in inst.items()}
        self._dosteps = tuple((f, i.component, name, i) for (name, i), (_, f) in zip(inst.items(), steps.values()))
        #: {inst: its step call}; the calls made before them at each step (step_sizes "differences")
        self._step_calls = {name: call for name, (call, _) in steps.items()}
        self._pre_step = () if self.step_sizes == "constant" else \
            (partial(_next_step_size, self._hc, self._tc, self.t0, self.h),)
        self._loop_dosteps = self._pre_step + tuple(call for call, _ in steps.values())
        # FMI 3.0 instances: their terminateSimulation flags, read after each step's fmi3DoStep calls
        self._terminate_flags = tuple((i.terminate_requested, name) for name, i in inst.items()
                                      if i.terminate_requested is not None)
        self._loop_calls = tuple(partial(*op[:5]) if op[7] is None else partial(*op[:5], op[7])
                                 for op in self._step_ops)
        self._call_names = {id(p): (op[5], op[6]) for p, op in zip(self._loop_calls, self._step_ops)}
        self._call_names.update({id(self._step_calls[name]): (name, i.DO_STEP) for _, _, name, i in self._dosteps})
        self._native_loop = None
        python_only = self._python_only()
        if self.native_loop and python_only:
            raise ConfigurationError(f"native_loop=True: {python_only}")
        if not python_only and (self.native_loop or (self.native_loop is None and native_loop.all_native(self.system))):
            try:
                self._native_loop = native_loop.attach(self, _gather)
            except native_loop.NativeLoopUnavailable:
                if self.native_loop:
                    raise
                log.info("native loop unavailable, using the Python loop", exc_info=True)

    def _after_transfer_ops(self, ops) -> tuple:
        """The calls after a transfer for each Model Exchange instance in Event Mode at the points (a
        connected discrete input): its event iteration (model_exchange.Stepper.after_transfer), then its
        reads of ``ops`` again, for the row."""
        post = []
        for name, i in self._instances.items():
            if getattr(i, "event_mode_at_points", False):
                post.append((i.after_transfer, None, None, None, None, name, "the Model Exchange event iteration",
                             None))
                post += [op for op in ops if op[5] == name and op[6].startswith(("fmi2Get", "fmi3Get"))]
        return tuple(post)

    def _python_only(self) -> str:
        """Why this run needs the Python step loop ("" when the C loop can run it)."""
        if self.system.me_instances:
            return ("the C loop steps Co-Simulation instances only; Model Exchange: "
                    + ", ".join(self.system.me_instances))
        if self.step_sizes != "constant":
            return f"the C loop passes the constant step h (step_sizes={self.step_sizes!r})"
        return ""

    # -- the step loop ---------------------------------------------------------------------------------------

    def _transfer(self, ops, t: float, n: int):
        """Run a transfer outside the step loop (initialization, observed extras)."""
        for f, c, v, k, b, inst, fname, m in ops:
            st = f(c, v, k, b) if m is None else f(c, v, k, b, m)
            if st:
                self._fail(st, inst, fname, t, n)

    def _steps(self, end: int):
        """Macro steps from the current point to ``end``: the only step loop (or its C twin)."""
        if self._native_loop is not None:
            return native_loop.steps(self, end)
        n, t0, h, due = self.n, self.t0, self.h, self._due
        tc = self._tc
        dosteps, calls, observe = self._loop_dosteps, self._loop_calls, self._observe
        terminate_flags = self._terminate_flags
        try:
            while n < end:
                tc.value = t0 + n * h
                for call in dosteps:
                    st = call()
                    if st:
                        self._fail_call(st, call, t0 + n * h, n)
                for flag, inst in terminate_flags:
                    if flag.value:
                        raise _EndRequested(inst, "fmi3DoStep set terminateSimulation", stepped_all=True)
                n += 1
                for call in calls:
                    st = call()
                    if st:
                        self._fail_call(st, call, t0 + n * h, n)
                if n == due:
                    due = observe(n, t0 + n * h)
        finally:
            self.n = n

    def _fail_call(self, status: int, call, t: float, n: int):
        inst, fname = self._call_names[id(call)]
        self._fail(status, inst, fname, t, n)

    def _observe(self, n: int, t: float) -> int:
        """Call the observers due at ``n``; returns the next point at which one is due (N + 1: none)."""
        extra, nxt = self._extra_ops, self.N + 1
        for o in self.observers:
            every = o.every
            if n % every == 0:
                if extra and id(o) in self._extra_readers:     # read once, before the first that needs them
                    self._transfer(extra, t, n)
                    extra = ()
                o.observe(n, t)
            m = (n // every + 1) * every
            if m < nxt:
                nxt = m
        self._due = nxt
        return nxt

    # -- status handling -------------------------------------------------------------------------------------

    def _fail(self, status: int, inst: str, function: str, t: float, n: int | None = None):
        """Called only when status != fmi2OK: log a warning; an FMU's request to end the simulation is
        passed on as _EndRequested; else raise SimulationError."""
        if n is not None:
            self.n = n
        obj = self._instances.get(inst)
        if status == WARNING:
            api = self.system.apis.get(inst, binding.FMI2)
            log.warning("FMU instance '%s': %s returned %s at t=%.12g", inst, function, api.status(WARNING), t)
            if function == getattr(obj, "DO_STEP", None) and self._terminate_set(inst, obj):
                obj.state = "discarded"
                raise _EndRequested(inst, f"{function} set terminateSimulation")
            return
        ends, how = self._asks_to_end(obj, status, function)
        if ends:
            obj.state = "discarded"                 # fmi2Terminate / fmi3Terminate are allowed after it
            raise _EndRequested(inst, how)
        failed = getattr(obj, "failed", None)       # a Model Exchange step: the call that failed in it
        detail = ""
        if failed:
            function, t, detail = failed
        elif how:                                   # fmi2Discard from fmi2DoStep, not asking to end
            detail = f"and did not ask to end the simulation ({how})"
        if obj is not None:
            obj.state = {FATAL: "fatal", ERROR: "error", DISCARD: "discarded"}.get(status, "error")
        said = self._messages.last.get(inst)
        version = self.system.apis[inst].version if inst in self.system.apis else 2
        where = f"at t={t:.12g} (step {self.n} of {self.N})"
        if failed and detail:                       # the solver, or an event iteration that did not settle
            text = f"FMU instance '{inst}': {function} failed {where}: {detail}"
        else:
            text = f"FMU instance '{inst}': {function} returned {status_name(status, version)} {where}" \
                + (f" {detail}" if detail else "")
        raise SimulationError(text + (f": {said}" if said else ""),
                              result=self.result, instance=inst, function=function, time=t, status=status)

    def _terminate_set(self, inst: str, obj) -> bool:
        """Whether the last fmi3DoStep of FMI 3.0 instance ``inst`` set terminateSimulation, which is defined
        with fmi3Warning as with fmi3OK (the flag of a call from Python; the C loop stops at the warning
        before it reads its own out argument: that one)."""
        flag = getattr(obj, "terminate_requested", None)
        if flag is None:
            return False
        loop = self._native_loop
        return bool(flag.value) or loop is not None and any(
            out is not None and out.terminate_simulation
            for (name, _f), out in zip(loop.positions[:loop.n_dosteps], loop.step3_out) if name == inst)

    @staticmethod
    def _asks_to_end(obj, status: int, function: str) -> tuple[bool, str]:
        """(whether ``status`` from ``function`` of instance ``obj`` asks to end the simulation, in words)."""
        if obj is None:
            return False, ""
        if status == TERMINATE_REQUESTED:
            reason = getattr(obj, "end_reason", None)
            return True, f"{reason} set terminateSimulation" if reason else f"{function} set terminateSimulation"
        if status == DISCARD and function == obj.DO_STEP and obj.interface == binding.CO_SIMULATION:
            ends, said = obj.asks_to_end()
            return ends, f"{function} returned {status_name(DISCARD, obj.api.version)}, {said}" if ends else said
        return False, ""

    def _end(self, req: _EndRequested):
        """End the run at the request of ``req.inst`` in the step from the current point (module doc)."""
        n, t = self.n, self.t0 + self.n * self.h
        ended = {req.inst: req.how}
        if self._end_time(req.inst, n) <= t:        # it reached no further: the run ends at t_n as it is
            self._due = self.N + 1
            self._note_end(ended, t)
            return
        order = list(self._instances)
        if not req.stepped_all:                     # the instances after it finish the step
            self._tc.value = t
            for call in self._pre_step:
                call()
            for name in order[order.index(req.inst) + 1:]:
                st = self._step_calls[name]()
                if st:
                    try:
                        self._fail(st, name, self._instances[name].DO_STEP, t, n)
                    except _EndRequested as other:
                        ended[other.inst] = other.how
        for name, i in self._instances.items():     # FMI 3.0 instances that asked in the same step
            flag = i.terminate_requested
            if flag is not None and flag.value and name not in ended:
                i.state = "discarded"
                ended[name] = "fmi3DoStep set terminateSimulation"
        self.n = n + 1
        t_end = min(self._end_time(name, n) for name in ended)
        sets = tuple(op for op in self._step_ops
                     if not (op[5] in ended and op[6].startswith(("fmi2Set", "fmi3Set"))))
        self._transfer(sets, self.t0 + self.n * self.h, self.n)
        self._observe_end(self.n, t_end)
        self._note_end(ended, t_end)

    def _end_time(self, inst: str, n: int) -> float:
        """The time ``inst`` reached when it asked to end in the step from point ``n``."""
        i, t_next = self._instances[inst], self.t0 + (n + 1) * self.h
        reached = getattr(i, "end_time", None)      # Model Exchange: the time of the event
        if reached is None and i.api is binding.FMI2:
            reached = i.last_successful_time()      # FMI 2.0: fmi2LastSuccessfulTime (FMI 3.0: no early return)
        t_n = self.t0 + n * self.h
        if reached is not None and math.isfinite(reached) and t_n <= reached <= t_next + 1e-9 * self.h:
            return reached
        return t_next

    def _observe_end(self, n: int, t: float):
        """The observations of the last point ``n``: a row of the recorder at time ``t`` whatever its
        decimation, the other observers if they are due."""
        if self._extra_ops:
            self._transfer(self._extra_ops, t, n)
        self.recorder.observe_at(n, t)
        for o in self.observers[1:]:
            if n % o.every == 0:
                o.observe(n, t)
        self._due = self.N + 1

    def _note_end(self, ended: Mapping[str, str], t: float):
        asked = "; ".join(f"FMU instance '{name}' ({how})" for name, how in ended.items())
        self.end_note = (f"the simulation ended at t={t:.12g}, step {self.n} of {self.N}, at the request of {asked}; "
                         f"{self.recorder.rows} rows recorded")
        self.recorder.note = self.end_note
        log.warning("%s", self.end_note)

    # -- lifecycle -------------------------------------------------------------------------------------------

    @property
    def time(self) -> float:
        return self.t0 + self.n * self.h

    @property
    def result(self) -> Result:
        """Rows recorded so far by the recorder (views into its preallocated arrays)."""
        return self.recorder.result

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False

    def initialize(self):
        """Instantiate, set parameters, initialize and propagate initial values (once)."""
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
                except Exception:  # noqa: BLE001 - some exception types refuse attributes
                    pass
            self.close()
            raise

    def _instantiate(self, name: str):
        """The instance ``name`` (a Model Exchange one wrapped in its model_exchange.Stepper)."""
        sysm, t0 = self.system, self.t0
        path, md, interface = sysm.fmus[name], sysm.model_descriptions[name], sysm.interfaces[name]
        check_binary(name, path, md, interface)     # a System reads the descriptions only
        try:
            inst = binding.instance(name, path, md, self._callbacks, self.debug_logging, interface)
        except InstantiationError as e:
            fname = {(binding.FMI2, binding.CO_SIMULATION): Instance.INSTANTIATE,
                     (binding.FMI3, binding.CO_SIMULATION): binding.Instance3.INSTANTIATE,
                     (binding.FMI2, binding.MODEL_EXCHANGE): binding.ModelExchange2.INSTANTIATE,
                     (binding.FMI3, binding.MODEL_EXCHANGE): binding.ModelExchange3.INSTANTIATE}[(sysm.apis[name],
                                                                                                 interface)]
            raise SimulationError(f"FMU instance '{name}': {fname} failed at t={t0!r}: {e}",
                                  result=self.result, instance=name, function=fname, time=t0) from e
        except ArchiveError as e:          # the file changed since the System read it
            raise ConfigurationError(f"instance '{name}': {path.name}: {e.line}") from None
        except Exception as e:  # noqa: BLE001 - a binary that does not load (missing symbol, wrong format, ...)
            raise ConfigurationError(f"instance '{name}': the binary of {path.name} cannot be loaded: "
                                     f"{_one_line(e)}") from e
        if interface != binding.MODEL_EXCHANGE:
            return inst
        inputs = [sysm._vars[name][i] for (i_inst, i), _ in sysm.fed_by.items() if i_inst == name]
        discrete = [v.name for v in inputs if v.type != "Real" or v.variability != "continuous"]
        return ME.Stepper(inst, self.solver, md, t0, self.h, self.stop_time, reset_at_points=bool(inputs),
                          event_mode_at_points=bool(discrete), events=self.events)

    def _initialize(self):
        t0, sysm = self.t0, self.system
        self._callbacks = callbacks(self._messages)
        for name in sysm.fmus:
            self._instances[name] = self._instantiate(name)
        self._bind()
        for name, i in self._instances.items():
            st, fname = i.setup_experiment(t0, self.stop_time)     # FMI 2.0 only
            if st:
                self._fail(st, name, fname, t0)
        self._set_parameters()
        for name, i in self._instances.items():
            st, fname = i.enter_initialization(t0, self.stop_time)
            if st:
                self._fail(st, name, fname, t0)
        self._transfer(self._initial_ops, t0, 0)
        ended = {}
        for name, i in self._instances.items():
            st = i.exit_initialization()
            if st == TERMINATE_REQUESTED:           # a Model Exchange instance's initial event iteration
                ended[name] = f"{i.end_reason} set terminateSimulation"
                i.state = "discarded"
            elif st:
                self._fail(st, name, i.EXIT, t0)
        self._transfer(self._initial_ops, t0, 0)
        self.n = 0
        self._observe(0, t0)
        if ended:
            self._due = self.N + 1
            self._note_end(ended, t0)

    def _set_parameters(self):
        for inst, values in self.parameters.items():
            by_kind: dict[str, list] = {}
            for name, value in values.items():
                v = self.system._vars[inst][name]
                by_kind.setdefault(v.type, []).append((v.valueReference, value))
            i = self._instances[inst]
            for kind, items in by_kind.items():
                st, fname = i.set_kind(kind, [vr for vr, _ in items], [x for _, x in items])
                if st:
                    self._fail(st, inst, fname, self.t0)

    def advance(self, steps: int | None = None) -> Result:
        """Do `steps` macro steps (default: to stop_time); returns the rows recorded so far.

        On any exception (SimulationError, KeyboardInterrupt, ...) the simulation is closed and the exception
        carries the partial rows in ``.result``.
        """
        self.initialize()
        if self._closed:
            raise RuntimeError("simulation is closed")
        if self.end_note is not None:
            return self.result
        end = self.N if steps is None else min(self.N, self.n + int(steps))
        self._closing_on_error(self._run_steps, end)
        return self.result

    def _run_steps(self, end: int):
        try:
            self._steps(end)
        except _EndRequested as req:
            self._end(req)

    def advance_to(self, time: float) -> Result:
        """Advance to the communication point nearest to `time`."""
        return self.advance(round((time - self.t0) / self.h) - self.n)

    def run(self, close: bool = True) -> Result:
        """Initialize (if needed), run to stop_time and return the result; closes unless close=False."""
        try:
            return self.advance()
        finally:
            if close:
                self.close()

    # -- snapshots -------------------------------------------------------------------------------------------

    def _require_state(self):
        if self.system.me_instances:
            raise ConfigurationError("snapshot/restore: the solver state of the Model Exchange instances is not "
                                     "saved (" + ", ".join(self.system.me_instances) + ")")
        sysm = self.system
        missing = [inst for inst, md in sysm.model_descriptions.items()
                   if not binding.interface_of(md, sysm.interfaces[inst]).canGetAndSetFMUstate]
        if missing:
            raise ConfigurationError("snapshot/restore needs canGetAndSetFMUstate on every FMU; not declared by: "
                                     + ", ".join(missing))
        self.initialize()
        if self._closed:
            raise RuntimeError("simulation is closed")
        if self.end_note is not None:
            raise RuntimeError(f"snapshot/restore: {self.end_note}")

    def snapshot(self) -> Snapshot:
        """Save the state of every instance and the master's counters at the current communication point."""
        self._require_state()
        states = {}
        snap = Snapshot(self.n, states, (bytes(self.layout.S), bytes(self.layout.I)))
        try:
            for name, i in self._instances.items():
                st, s = i.get_state()
                states[name] = s
                if st:
                    self._fail(st, name, i.GET_STATE, self.time)
        except BaseException:
            self.close()
            raise
        self._snapshots.append(snap)
        return snap

    def restore(self, snap: Snapshot):
        """Restore a snapshot taken from this simulation; what observers saw after it is discarded."""
        self._require_state()
        if snap.freed or snap not in self._snapshots:
            raise ValueError("snapshot was freed or does not belong to this simulation")
        try:
            for name, i in self._instances.items():
                st = i.set_state(snap.states[name])
                if st:
                    self._fail(st, name, i.SET_STATE, self.t0 + snap.n * self.h)
        except BaseException:
            self.close()
            raise
        self.n = snap.n
        ctypes.memmove(self.layout.S, snap.buffers[0], len(snap.buffers[0]))
        ctypes.memmove(self.layout.I, snap.buffers[1], len(snap.buffers[1]))
        for obs in self.observers:
            obs.rewind(snap.n)
        self._due = min([(snap.n // o.every + 1) * o.every for o in self.observers] + [self.N + 1])

    def free_snapshot(self, snap: Snapshot):
        if snap.freed:
            return
        snap.freed = True
        if snap in self._snapshots:
            self._snapshots.remove(snap)
        for name, s in snap.states.items():
            i = self._instances.get(name)
            if i is None or i.state in ("fatal", "freed"):
                continue
            try:
                i.free_state(s)
            except Exception:  # noqa: BLE001 - cleanup goes on
                log.exception("FMU instance '%s': %s failed", name, i.FREE_STATE)

    # -- cleanup ---------------------------------------------------------------------------------------------

    def close(self):
        """Terminate (where allowed) and free every instance. Idempotent."""
        if self._closed:
            return
        self._closed = True
        for snap in list(self._snapshots):
            self.free_snapshot(snap)
        for i in self._instances.values():
            i.terminate(self.time)
        for i in self._instances.values():
            i.free()
        self._initial_ops = self._step_ops = self._extra_ops = self._dosteps = ()
        self._native_loop = None

    @property
    def closed(self) -> bool:
        return self._closed

    @property
    def extract_dirs(self) -> list[str]:
        """Folders the FMUs were loaded from (shared per process, :mod:`fmikit.binding`)."""
        return [i.folder for i in self._instances.values()]

    @property
    def instance_states(self) -> dict[str, str]:
        return {name: i.state for name, i in self._instances.items()}


def simulate(fmus, connections=(), step: float | None = None, stop_time: float | None = None,
             start_time: float = 0.0, parameters=None, ordering: str = "dependencies", record=None,
             record_every: int = 1, allow_unconnected=False, csv=None, model_exchange=(), solver="cvode",
             step_sizes: str = "constant") -> Result:
    """Build the system, run it and return the result (optionally also written to `csv`).

    record: None records every output of every instance that the master reads (Real first, then Integer,
    Enumeration, Boolean, String), of any FMU. An FMU that asks to end the simulation ends it (the rows up
    to there, :attr:`Result.note`). On SimulationError the partial result is in the exception's
    ``.result`` (and written to `csv` if given).
    """
    if step is None or stop_time is None:
        raise ConfigurationError("simulate: step and stop_time are required")
    system = System(fmus, connections, parameters, allow_unconnected=allow_unconnected, model_exchange=model_exchange)
    sim = Simulation(system, step, stop_time, start_time=start_time, ordering=ordering,
                     record=system.outputs() if record is None else record, record_every=record_every,
                     solver=solver, step_sizes=step_sizes)
    try:
        result = sim.run()
    except BaseException:
        if csv is not None:
            sim.result.to_csv(csv)
        raise
    if csv is not None:
        result.to_csv(csv)
    return result
