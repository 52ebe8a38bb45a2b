"""The Model Exchange checks of the conformance suite, on any FMI 2.0 or FMI 3.0 FMU with a Model Exchange
interface (with a Co-Simulation one or without), through :mod:`fmikit.binding`'s ME instances. ``fmikit.conformance.run``
runs them after the Co-Simulation checks when the FMU has Model Exchange (:data:`CHECKS`; each check takes
the :class:`~.library.Library` and the options and returns a one-line summary of what it reached):

``me-state-machine``
    the ME state machine (FMI 2.0 section 3.2.3, FMI 3.0 section 3.2): every call made where it is allowed
    returns OK (the standard); the calls a state does not allow (SetTime or SetContinuousStates before
    initialization, SetContinuousStates and CompletedIntegratorStep in Event Mode, the discrete update and
    EnterContinuousTimeMode in Continuous-Time Mode, a step on an ME instance, SetTime after Terminate)
    return an error status (house rule ``wrong-calls-refused``).
``me-time-and-states``
    the order of SetTime and SetContinuousStates does not matter: at random times and states near the
    initial ones (spread by the nominals), the derivatives, event indicators and Real outputs after SetTime
    then SetContinuousStates are, bit for bit, those after SetContinuousStates then SetTime (from another
    point), and reading them twice gives the same bits.
``me-event-iteration``
    the event iteration of the initial event and of every event along an explicit-Euler run of the default
    experiment (a sign change of an event indicator, a time event reached exactly): the discrete update asks
    for no further update within :data:`MAX_EVENT_ITERATIONS` calls; a call that reports
    valuesOfContinuousStatesChanged false leaves the states as they were, one that reports them changed has
    changed them; the nominals are those reported; a next event time is after the event.
``me-fmu-state``
    where the ME interface declares canGetAndSetFMUState: a state saved in Continuous-Time Mode, restored
    after the instance moved on (other time and states, an event): the states, derivatives and indicators
    are the saved ones, bit for bit, and the instance is in Continuous-Time Mode again; serialized and
    deserialized into a fresh instance, likewise.
"""
from __future__ import annotations

import random
from ctypes import c_double, c_size_t

from .. import binding
from .rules import NotChecked

CHECKS = ("me-state-machine", "me-time-and-states", "me-event-iteration", "me-fmu-state")
#: the interface whose binary the checks' Library loads (an FMU with Model Exchange only is checked too)
INTERFACE = binding.MODEL_EXCHANGE
#: the clause a failure (and a crash or a hang) of each check fails (rules.CLAUSES)
CHECK_CLAUSES = {"me-state-machine": "me-state-machine", "me-time-and-states": "me-evaluation",
                 "me-event-iteration": "me-events", "me-fmu-state": "fmu-state"}
#: the event iteration may take this many updates at one event
MAX_EVENT_ITERATIONS = 1000
#: random (time, states) cases of me-time-and-states
CASES = 40
#: explicit-Euler steps of me-event-iteration over the default experiment
EULER_STEPS = 3000


class _Fmu:
    """The FMU of a :class:`~.library.Library` through its Model Exchange interface: instances of it."""

    def __init__(self, lib):
        self.path, self.md = lib.path, lib.md
        if self.md.modelExchange is None:
            raise NotChecked("the FMU has no Model Exchange interface")
        self.fmi3 = lib.version == 3
        self.nx = len(self.md.derivatives)
        self.nz = int(self.md.numberOfEventIndicators or 0) if not self.fmi3 else len(self.md.eventIndicators)
        self.outputs = [v for v in self.md.modelVariables if v.causality == "output" and v.type in ("Real", "Float64")]
        self.sink = lib.sink
        self.cb = binding.callbacks(self.sink)
        flags = self.md.modelExchange
        self.fmu_state = bool(getattr(flags, "canGetAndSetFMUstate", False) or getattr(flags, "canGetAndSetFMUState", False))
        self.serialize = bool(getattr(flags, "canSerializeFMUstate", False) or getattr(flags, "canSerializeFMUState", False))
        self.instances = []

    def new(self, name="me"):
        inst = binding.instance(name, self.path, self.md, self.cb, False, interface=binding.MODEL_EXCHANGE)
        self.instances.append(inst)
        return Me(inst, self)

    def close(self):
        for inst in self.instances:
            inst.free()


def _array(values):
    return (c_double * max(1, len(values)))(*values)


class Me:
    """One ME instance with the calls the checks make, each returning its status first."""

    def __init__(self, inst, fmu):
        self.inst, self.fmu = inst, fmu
        self.names = inst.ME
        self.t = float(fmu.md.defaultExperiment.startTime or 0.0) if fmu.md.defaultExperiment else 0.0

    def call(self, role, *args):
        return self.inst.function(self.names[role])(self.inst.component, *args)

    def initialize(self):
        st, _ = self.inst.enter_initialization(self.t, None)
        st2 = self.inst.exit_initialization()
        return max(st, st2)

    def set_time(self, t):
        return self.call("set_time", c_double(t))

    def set_states(self, x):
        return self.call("set_states", _array(x), c_size_t(len(x)))

    def _vector(self, role, n):
        out = _array([0.0] * n)
        st = self.call(role, out, c_size_t(n))
        return st, list(out)[:n]

    def states(self):
        return self._vector("get_states", self.fmu.nx)

    def derivatives(self):
        return self._vector("get_derivatives", self.fmu.nx)

    def indicators(self):
        if not self.fmu.nz:
            return binding.OK, []
        return self._vector("get_event_indicators", self.fmu.nz)

    def nominals(self):
        return self._vector("get_nominals", self.fmu.nx)

    def outputs(self):
        return self.inst.get(self.fmu.outputs)

    def update(self):
        return self.inst.update_discrete_states()

    def event_mode(self):
        return self.inst.enter_event_mode()

    def continuous_time_mode(self):
        return self.inst.enter_continuous_time_mode()

    def completed(self):
        return self.inst.completed_integrator_step()[0]

    def iterate(self, failures, where):
        """The event iteration; the next event time (None: none) and the number of updates."""
        for n in range(1, MAX_EVENT_ITERATIONS + 1):
            st0, x0 = self.states()
            _st, nom0 = self.nominals()
            st, needed, terminate, nominals_changed, values_changed, defined, next_time = self.update()
            if st > binding.WARNING:
                failures.append(f"{where}: the discrete update returned status {st}")
                return None, n
            st1, x1 = self.states()
            if not values_changed and _bits(x1) != _bits(x0):
                failures.append(f"{where}: valuesOfContinuousStatesChanged is false but the states moved "
                                f"from {x0} to {x1}")
            if values_changed and _bits(x1) == _bits(x0):
                failures.append(f"{where}: valuesOfContinuousStatesChanged is true but the states are {x1} still")
            if not nominals_changed and _bits(self.nominals()[1]) != _bits(nom0):
                failures.append(f"{where}: nominalsOfContinuousStatesChanged is false but the nominals moved")
            if defined and not next_time > self.t:
                failures.append(f"{where}: the next event time {next_time!r} is not after t = {self.t!r}")
            if terminate or not needed:
                return (next_time if defined else None), n
        failures.append(f"{where}: still asking for a discrete update after {MAX_EVENT_ITERATIONS} updates")
        return None, MAX_EVENT_ITERATIONS


def _bits(values):
    return [float(v).hex() for v in values]


def _crossed(z0, z1):
    return any((a < 0.0 and b >= 0.0) or (a > 0.0 and b <= 0.0) for a, b in zip(z0, z1))


# --- the checks ------------------------------------------------------------------------------------------

#: the start of a finding of a forbidden call that was not refused (a house rule, not the standard)
_FORBIDDEN = "a call the state machine forbids returned no error: "


def _expect(failures, counts, status, ok, what):
    counts["calls"] = counts.get("calls", 0) + 1
    if ok and status > binding.WARNING:
        failures.append(f"{what}: status {status} where the state machine allows the call")
    if not ok and status <= binding.WARNING:
        failures.append(f"{_FORBIDDEN}{what}: status {status} (an error is due)")
    if not ok:
        counts["refused"] = counts.get("refused", 0) + 1


def check_state_machine(fmu):
    failures, counts = [], {}
    me = fmu.new("sm")
    x0 = [0.0] * fmu.nx
    v = "FMI 3.0" if fmu.fmi3 else "FMI 2.0"
    _expect(failures, counts, me.set_time(me.t), False, f"{v} SetTime in Instantiated")
    _expect(failures, counts, me.set_states(x0), False, "SetContinuousStates in Instantiated")
    _expect(failures, counts, me.derivatives()[0], False, "the derivatives in Instantiated")
    _expect(failures, counts, me.update()[0], False, "the discrete update in Instantiated")
    _expect(failures, counts, me.completed(), False, "CompletedIntegratorStep in Instantiated")
    st, _ = me.inst.enter_initialization(me.t, None)
    _expect(failures, counts, st, True, "EnterInitializationMode")
    _expect(failures, counts, me.states()[0], True, "GetContinuousStates in Initialization Mode")
    _expect(failures, counts, me.set_states(x0), False, "SetContinuousStates in Initialization Mode")
    _expect(failures, counts, me.update()[0], False, "the discrete update in Initialization Mode")
    _expect(failures, counts, me.continuous_time_mode(), False, "EnterContinuousTimeMode in Initialization Mode")
    _expect(failures, counts, me.inst.exit_initialization(), True, "ExitInitializationMode")
    st, x = me.states()
    _expect(failures, counts, me.set_states(x), False, "SetContinuousStates in Event Mode")
    _expect(failures, counts, me.completed(), False, "CompletedIntegratorStep in Event Mode")
    _expect(failures, counts, me.set_time(me.t), True, "SetTime in Event Mode")
    _expect(failures, counts, me.derivatives()[0], True, "the derivatives in Event Mode")
    _expect(failures, counts, me.update()[0], True, "the discrete update in Event Mode")
    _expect(failures, counts, me.continuous_time_mode(), True, "EnterContinuousTimeMode in Event Mode")
    _expect(failures, counts, me.update()[0], False, "the discrete update in Continuous-Time Mode")
    _expect(failures, counts, me.continuous_time_mode(), False, "EnterContinuousTimeMode in Continuous-Time Mode")
    for call, ok, what in ((lambda: me.set_time(me.t + 1e-3), True, "SetTime in Continuous-Time Mode"),
                           (lambda: me.set_states(x), True, "SetContinuousStates in Continuous-Time Mode"),
                           (lambda: me.derivatives()[0], True, "the derivatives in Continuous-Time Mode"),
                           (lambda: me.indicators()[0], True, "the event indicators in Continuous-Time Mode"),
                           (me.completed, True, "CompletedIntegratorStep in Continuous-Time Mode"),
                           (me.event_mode, True, "EnterEventMode in Continuous-Time Mode"),
                           (me.event_mode, True, "EnterEventMode in Event Mode"),
                           (lambda: me.update()[0], True, "the discrete update after EnterEventMode"),
                           (me.continuous_time_mode, True, "EnterContinuousTimeMode after the update")):
        _expect(failures, counts, call(), ok, what)
    _expect(failures, counts, _do_step(me), False, "a step on a Model Exchange instance")
    me.inst.terminate(me.t)
    _expect(failures, counts, me.set_time(me.t), False, "SetTime in Terminated")
    _expect(failures, counts, me.set_states(x), False, "SetContinuousStates in Terminated")
    _expect(failures, counts, me.states()[0], True, "GetContinuousStates in Terminated")
    return failures, counts


def _do_step(me):
    """The step of the binary called on the ME instance (an error is due); OK's opposite when the binary has
    none (a Model Exchange only FMU may not export it)."""
    import ctypes
    name = "fmi3DoStep" if me.fmu.fmi3 else "fmi2DoStep"
    try:
        f = getattr(me.inst.slave.dll, name)
    except AttributeError:
        return binding.ERROR
    if me.fmu.fmi3:
        flags = [ctypes.c_bool() for _ in range(3)]
        last = c_double()
        return f(me.inst.component, c_double(me.t), c_double(1e-3), ctypes.c_bool(True),
                 *map(ctypes.byref, flags), ctypes.byref(last))
    return f(me.inst.component, c_double(me.t), c_double(1e-3), ctypes.c_int(1))


def _in_continuous_time(fmu, name):
    """An instance initialized, the initial event iterated, in Continuous-Time Mode; (instance, states,
    nominals) or None with the failure added."""
    me = fmu.new(name)
    failures = []
    if me.initialize() > binding.WARNING:
        return me, None, None, ["initialization failed"]
    me.iterate(failures, "the initial event")
    if me.continuous_time_mode() > binding.WARNING:
        failures.append("EnterContinuousTimeMode after the initial event failed")
    return me, me.states()[1], me.nominals()[1], failures


def check_time_and_states(fmu, cases=CASES, seed=28):
    me, x0, nominals, failures = _in_continuous_time(fmu, "order")
    counts = {"cases": 0, "refused": 0}
    if x0 is None:
        return failures, counts
    rng = random.Random(seed)
    span = 1.0
    if fmu.md.defaultExperiment and fmu.md.defaultExperiment.stopTime:
        span = float(fmu.md.defaultExperiment.stopTime) - me.t
    for _ in range(cases):
        t = me.t + rng.uniform(0.0, span)
        x = [a + n * rng.uniform(-0.5, 0.5) for a, n in zip(x0, nominals)]
        other_t, other_x = t + 0.5 * span, [a + n for a, n in zip(x, nominals)]
        if me.set_time(t) > binding.WARNING or me.set_states(x) > binding.WARNING:
            failures.append(f"SetTime({t!r}) / SetContinuousStates({x}) refused")
            continue
        first = [me.derivatives(), me.indicators(), me.outputs()]
        again = [me.derivatives(), me.indicators(), me.outputs()]
        if any(a[0] > binding.WARNING for a in first):
            counts["refused"] += 1      # a point the model refuses (an error status): no order to compare
            break                       # (a refusal may stop the instance)
        me.set_states(other_x)
        me.set_time(other_t)
        me.set_states(x)
        me.set_time(t)
        second = [me.derivatives(), me.indicators(), me.outputs()]
        for what, a, b, c in zip(("derivatives", "event indicators", "outputs"), first, again, second):
            if _bits(a[1]) != _bits(b[1]):
                failures.append(f"t = {t!r}, x = {x}: the {what} read twice differ: {a[1]} then {b[1]}")
            if _bits(a[1]) != _bits(c[1]):
                failures.append(f"t = {t!r}, x = {x}: the {what} depend on the order of SetTime and "
                                f"SetContinuousStates: {a[1]} and {c[1]}")
        counts["cases"] += 1
    return failures, counts


def check_event_iteration(fmu, steps=EULER_STEPS):
    me = fmu.new("events")
    failures, counts = [], {"events": 0, "state events": 0, "time events": 0, "updates": 0}
    if me.initialize() > binding.WARNING:
        return ["initialization failed"], counts
    next_time, n = me.iterate(failures, "the initial event")
    counts["updates"] += n
    me.continuous_time_mode()
    de = fmu.md.defaultExperiment
    stop = float(de.stopTime) if de and de.stopTime else me.t + 1.0
    h = (stop - me.t) / steps
    z = me.indicators()[1]
    t = me.t
    while t < stop and not failures:
        t_next = min(stop, t + h)
        timed = next_time is not None and next_time <= t_next
        if timed:
            t_next = next_time
        st, x = me.states()
        st2, dx = me.derivatives()
        if max(st, st2) > binding.WARNING:
            failures.append(f"t = {t!r}: the states or derivatives refused")
            break
        x = [a + (t_next - t) * b for a, b in zip(x, dx)]
        t = t_next
        me.t = t
        me.set_time(t)
        me.set_states(x)
        z1 = me.indicators()[1]
        state_event = _crossed(z, z1)
        if state_event or timed:
            counts["events"] += 1
            counts["state events"] += int(state_event)
            counts["time events"] += int(timed)
            me.event_mode()
            next_time, n = me.iterate(failures, f"the event at t = {t!r}")
            counts["updates"] += n
            me.continuous_time_mode()
            z1 = me.indicators()[1]
        z = z1
    return failures, counts


def check_fmu_state(fmu):
    counts = {"restored": 0, "deserialized": 0}
    if not fmu.fmu_state:
        return [], {"not declared": 1}
    me, x0, nominals, failures = _in_continuous_time(fmu, "state")
    if x0 is None:
        return failures, counts
    t1 = me.t + 0.25
    x1 = [a + 0.25 * n for a, n in zip(x0, nominals)]
    me.set_time(t1)
    me.set_states(x1)
    st, saved = me.inst.get_state()
    if st > binding.WARNING:
        return [f"GetFMUState in Continuous-Time Mode returned {st}"], counts
    expected = [me.states()[1], me.derivatives()[1], me.indicators()[1]]
    me.set_time(t1 + 0.5)
    me.set_states([a - n for a, n in zip(x1, nominals)])
    me.event_mode()
    me.update()
    if me.inst.set_state(saved) > binding.WARNING:
        return [f"SetFMUState after the instance moved on failed"], counts
    got = [me.states()[1], me.derivatives()[1], me.indicators()[1]]
    if [_bits(g) for g in got] != [_bits(e) for e in expected]:
        failures.append(f"restored: states, derivatives and indicators {got}, saved {expected}")
    if me.set_states(x1) > binding.WARNING:
        failures.append("restored: SetContinuousStates refused (the restored state is not Continuous-Time Mode)")
    counts["restored"] += 1
    if fmu.serialize:
        st, data = me.inst.serialize_state(saved)
        other, _x, _n, more = _in_continuous_time(fmu, "fresh")
        failures += more
        st2, state = other.inst.deserialize_state(data)
        if max(st, st2) > binding.WARNING or other.inst.set_state(state) > binding.WARNING:
            failures.append("serialized into a fresh instance: refused")
        else:
            got = [other.states()[1], other.derivatives()[1], other.indicators()[1]]
            if [_bits(g) for g in got] != [_bits(e) for e in expected]:
                failures.append(f"deserialized: states, derivatives and indicators {got}, saved {expected}")
            counts["deserialized"] += 1
    return failures, counts


def _judged(check, clause):
    """The check over the library's FMU: its failures into the findings (``clause``: rules.CLAUSES), a
    summary of its counts."""
    def run(lib, options):
        fmu = _Fmu(lib)
        try:
            failures, counts = check(fmu)
        finally:
            fmu.close()
        refusals = [f for f in failures if f.startswith(_FORBIDDEN)]
        for f in refusals:
            lib.advise("wrong-calls-refused", f)
        for f in failures:
            if f not in refusals:
                lib.findings.fail(clause, f)
        return ", ".join(f"{k} {v}" for k, v in counts.items())
    return run


FUNCTIONS = {name: _judged(f, CHECK_CLAUSES[name]) for name, f in (
    ("me-state-machine", check_state_machine), ("me-time-and-states", check_time_and_states),
    ("me-event-iteration", check_event_iteration), ("me-fmu-state", check_fmu_state))}
