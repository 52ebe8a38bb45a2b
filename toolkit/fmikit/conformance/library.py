"""The FMU under test, read from its description, and its instances, driven through :mod:`fmikit.binding`.

:class:`Library` reads everything the checks need from the FMU itself: the ports the suite drives
(:mod:`.values`: every type the binding reads and sets; the others are listed in ``undriven`` with the reason),
the outputs and their declared dependencies (ModelStructure; ``dependencies`` absent: every input), the
parameters and their bounds. It knows no model. Its :meth:`~Library.beyond` blocks mark the calls the suite
makes outside the FMI contract (after a refused call, in a wrong state, with a step the standard does not
allow): whatever goes wrong inside one is advice on the house rule the block names, never a failure.

:class:`Probe` is one instance: each call returns the int status, records itself as the call in progress (the
worker's watchdog names it when it does not return), and a fatal status ends the check (no function of any
instance may follow it).
"""
from __future__ import annotations

import ctypes
import random
from contextlib import contextmanager

from .. import binding
from . import values as V
from .archive import Malformed, open_fmu
from .rules import Advice, Failure, FatalStatus, Findings, NotChecked, expect
from .rules import clause as clause_text

OK, WARNING, DISCARD, ERROR, FATAL = binding.OK, binding.WARNING, binding.DISCARD, binding.ERROR, binding.FATAL
#: the communication step of the checks (s)
H = 1e-3


class Library:
    """One FMU, opened (:func:`.archive.open_fmu`), extracted once and the binary of ``interface``
    (binding.CO_SIMULATION; binding.MODEL_EXCHANGE for the Model Exchange checks) loaded."""

    def __init__(self, fmu_path, emit=None, interface=binding.CO_SIMULATION):
        opened = open_fmu(fmu_path)
        if opened.runnable_as(interface):
            raise NotChecked(opened.runnable_as(interface))
        self.path, self.md, self.version = opened.path, opened.md, opened.version
        self.api = binding.api_of(self.md)
        #: the Co-Simulation interface (None on an FMU with Model Exchange only, checked as such)
        self.cs = self.md.coSimulation
        self.model = binding.interface_of(self.md, interface).modelIdentifier
        #: {name: fmpy's variable} of every variable, {name: value reference}
        self.var = {v.name: v for v in self.md.modelVariables}
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        #: {name: Port} of the variables the suite drives; {name: why} of the others
        self.ports, self.undriven = V.ports_of(self.md, self.version)
        self.input_ports = [p for p in self.ports.values() if p.causality == "input"]
        self.output_ports = [self.ports[u.variable.name] for u in self.md.outputs if u.variable.name in self.ports]
        self.parameter_ports = [p for p in self.ports.values()
                                if p.causality == "parameter" and p.variability in ("fixed", "tunable")]
        #: the names of the inputs and outputs (ModelStructure's) the suite drives; the parameters' variables
        self.inputs = [p.name for p in self.input_ports]
        self.outputs = [p.name for p in self.output_ports]
        self.parameters = [p.v for p in self.parameter_ports]
        self.depends = {u.variable.name: set(self.inputs) if u.dependencies is None
                        else {d.name for d in u.dependencies} for u in self.md.outputs}
        #: the parameters with values outside their declarations (floats: NaN at least)
        self.checked_parameters = [p for p in self.parameter_ports if V.invalid_values(p)]
        self.folder = binding.extraction(self.path)
        try:
            self._loader = binding.library(self.md, self.folder, "conformance", interface=interface)
        except Exception as e:  # noqa: BLE001 - dlopen's error, or fmpy's on a missing function
            said = str(e).replace(self.folder + "/", "").replace(self.folder, "")
            raise Malformed(f"the binary of {self.model} could not be loaded: {said}", "distribution",
                            self.version) from None
        self.sink = binding.MessageSink(keep_all=True, forward=False)
        self.emit = emit or (lambda record: None)
        self.findings = Findings()
        #: True while a check judges the FMU (the worker sets it): a call's status is then checked against the
        #: standard (defined, an error logged) and a fatal status ends the check; otherwise the probes are a
        #: plain driver that returns every status
        self.judging = False
        self.fatal = False
        #: (function, arguments) of the FMU call in progress
        self.call = None
        self._probes: list[str] = []
        self._count = 0

    # -- the version's words ---------------------------------------------------------------------------

    def name(self, concept):
        """The version's name of a function or capability flag (binding.Api.name)."""
        return self.api.name(concept)

    def status(self, st):
        return self.api.status(st)

    def clause(self, key):
        return clause_text(key, self.version)

    def setter(self, port):
        return self.api.function("set", binding.variable_kind(self.md, port.v))

    def getter(self, port):
        return self.api.function("get", binding.variable_kind(self.md, port.v))

    @property
    def messages(self):
        return self.sink.messages

    # -- findings ---------------------------------------------------------------------------------------

    def advise(self, rule, message):
        self.findings.advise(rule, message)

    @contextmanager
    def beyond(self, rule):
        """Calls outside the FMI contract, probing house rule ``rule``: a failure inside (of the standard or
        of the house rule) is advice on ``rule``; a crash or a hang inside is too (the worker marks the block)."""
        self._probes.append(rule)
        self.emit({"probe": rule})
        try:
            yield
        except (Failure, Advice) as e:
            self.advise(rule, str(e))
        except FatalStatus as e:
            if not e.args[1:]:
                self.advise(rule, str(e))
                e.args = (str(e), "recorded")
            raise
        finally:
            self._probes.pop()
            self.emit({"probe": self._probes[-1] if self._probes else None})

    @contextmanager
    def reaction(self, rule):
        """A call within the contract whose answer a house rule judges: a fatal status is advice on ``rule``
        (the standard allows it) and ends the check; failures of the standard stay failures."""
        try:
            yield
        except FatalStatus as e:
            if not e.args[1:]:
                self.advise(rule, str(e))
                e.args = (str(e), "recorded")
            raise

    # -- instances ----------------------------------------------------------------------------------------

    def instantiate(self, name="inst", logging_on=True) -> "Probe":
        """A new instance (unique name: its messages are told apart); a NULL instance is a failure."""
        return Probe(self, name, logging_on)

    def generic_inputs(self, rng):
        """{input name: a valid value} for every input."""
        return {p.name: V.valid_value(p, rng) for p in self.input_ports}

    def nondefault_parameters(self):
        """{name: a valid value other than its start} of every parameter that has one."""
        out = {}
        for p in self.parameter_ports:
            x = V.nondefault_value(p)
            if x is not None:
                out[p.name] = x
        return out

    def driven_note(self):
        """"; not driven: ..." for the variables fmikit does not read or set (empty when there are none)."""
        if not self.undriven:
            return ""
        reasons = {}
        for name, why in self.undriven.items():
            reasons.setdefault(why, []).append(name)
        return "; not driven: " + "; ".join(f"{', '.join(ns)} ({why})" for why, ns in reasons.items())


def _fmt(x):
    return repr(x) if not isinstance(x, list) or len(x) <= 4 else f"[{x[0]!r}, ... {len(x)} values]"


class Probe:
    """One instance of the FMU under test."""

    def __init__(self, lib, name, logging_on=True):
        lib._count += 1
        self.lib, self.name = lib, f"{name}_{lib._count}"
        self.cb = binding.callbacks(lib.sink)
        self.freed = False
        self.t0 = 0.0
        self._call(lib.name("instantiate"), self.name)
        try:
            self.inst = binding.instance(self.name, lib.path, lib.md, self.cb, logging_on)
        except binding.InstantiationError:
            self.freed = True
            said = lib.sink.last.get(self.name)
            raise Failure(f"{lib.name('instantiate')} returned NULL" + (f": {said}" if said else ""),
                          "instantiate") from None
        finally:
            lib.call = None
        self.c = self.inst.component

    # -- bookkeeping ------------------------------------------------------------------------------------

    def _call(self, name, *args):
        if self.lib.fatal and self.lib.judging:
            raise FatalStatus(f"{name} not called: the FMU returned {self.lib.status(FATAL)} before", "recorded")
        self.lib.call = (name, args)

    def _done(self, st, name):
        self.lib.call = None
        if not self.lib.judging:
            if st == FATAL:
                self.lib.fatal = True
                self.inst.state = "fatal"
            return st
        if not isinstance(st, int) or not 0 <= st <= FATAL:
            raise Failure(f"{name} returned {st!r}, which is no status of FMI {self.lib.version}.0", "status")
        if st == FATAL:
            self.lib.fatal = True
            self.inst.state = "fatal"
            said = self.lib.sink.last.get(self.name)
            raise FatalStatus(f"{name} returned {self.lib.status(FATAL)}" + (f": {said}" if said else ""))
        if st >= ERROR:
            expect(self.messages(self._mark, ERROR), f"{name} returned {self.lib.status(st)} without a logged "
                                                     "message", "status")
        return st

    def _raw(self, name, fn, *args):
        self._mark = len(self.lib.messages)
        self._call(name, *args)
        return self._done(fn(), name)

    def mark(self):
        return len(self.lib.messages)

    def messages(self, since=0, status=None):
        """The messages this instance logged since ``since`` (only those of ``status`` and worse, if given)."""
        return [m for name, st, m in self.lib.messages[since:]
                if name == self.name and (status is None or st >= status)]

    # -- lifecycle ----------------------------------------------------------------------------------------

    def setup(self, t0=0.0):
        self.t0 = t0
        if self.lib.version == 3:
            return OK
        return self._raw(self.lib.name("setup"), lambda: self.inst.setup_experiment(t0, None)[0], t0)

    def enter(self):
        return self._raw(self.lib.name("enter"), lambda: self.inst.enter_initialization(self.t0, None)[0])

    def exit(self):
        return self._raw(self.lib.name("exit"), self.inst.exit_initialization)

    def initialize(self, parameters=None, t0=0.0):
        """setup, parameters, enter, exit, stopping at the first status worse than a warning; that status."""
        for step in (lambda: self.setup(t0), lambda: self.set(**parameters) if parameters else OK,
                     self.enter, self.exit):
            st = step()
            if st > WARNING:
                return st
        return OK

    def step(self, t, h):
        # noSetFMUStatePriorToCurrentPoint false: the checks restore states taken before the current point
        return self._raw(self.lib.name("do_step"), lambda: self.inst.do_step(t, h, False), t, h)

    def stepper(self, h):
        """A do-step at the fixed step ``h`` for long runs: ``step(t) -> status``, its raw call bound once (as
        the master's loop binds it), the status checked as every call's."""
        t_c, h_c = ctypes.c_double(0.0), ctypes.c_double(h)
        call, _ = self.inst.do_step_call(t_c, h_c, 0, True)     # the GIL released: the watchdog runs
        name, lib = self.lib.name("do_step"), self.lib

        def step(t):
            t_c.value = t
            self._mark = len(lib.messages)
            lib.call = (name, (t, h))
            return self._done(call(), name)
        return step

    def terminate(self):
        return self._raw(self.lib.name("terminate"), lambda: self.inst.call("terminate"))

    def reset(self):
        return self._raw(self.lib.name("reset"), lambda: self.inst.call("reset"))

    def free(self):
        """Free the instance (not after a fatal status: no function may follow it)."""
        if self.freed or (self.lib.fatal and self.lib.judging):
            return
        self.freed = True
        self._call(self.lib.name("free"))
        try:
            self.inst.free()
        finally:
            self.lib.call = None

    # -- values ------------------------------------------------------------------------------------------

    def set(self, **values):
        """Set variables by name (one call per type); the worst status."""
        ports = [self.lib.ports[k] for k in values]
        name = "/".join(dict.fromkeys(self.lib.setter(p) for p in ports)) or "set"
        return self._raw(name, lambda: self.inst.set([p.v for p in ports], list(values.values())),
                         *(f"{k}={_fmt(x)}" for k, x in values.items()))

    def get(self, *names):
        """(worst status, [values]) of variables by name."""
        ports = [self.lib.ports[k] for k in names]
        name = "/".join(dict.fromkeys(self.lib.getter(p) for p in ports)) or "get"
        out = []

        def call():
            st, vals = self.inst.get([p.v for p in ports])
            out.append(vals)
            return st
        st = self._raw(name, call, *names)
        return st, out[0]

    def set_vr(self, vrs, values, kind="Real"):
        name = self.lib.api.function("set", kind)
        return self._raw(name, lambda: self.inst.set_kind(kind, vrs, values)[0], *vrs)

    def get_vr(self, vrs, kind="Real"):
        name = self.lib.api.function("get", kind)
        out = []

        def call():
            st, vals = self.inst.get_kind(kind, vrs)
            out.append(vals)
            return st
        return self._raw(name, call, *vrs), out[0]

    def outputs(self):
        return self.get(*self.lib.outputs) if self.lib.outputs else (OK, [])

    # -- FMU state ------------------------------------------------------------------------------------------

    def get_state(self):
        out = []

        def call():
            st, s = self.inst.get_state()
            out.append(s)
            return st
        return self._raw(self.lib.name("get_state"), call), out[0]

    def set_state(self, s):
        return self._raw(self.lib.name("set_state"), lambda: self.inst.set_state(s))

    def free_state(self, s):
        return self._raw(self.lib.name("free_state"), lambda: self.inst.free_state(s))

    def serialize(self, s):
        out = []

        def call():
            st, data = self.inst.serialize_state(s)
            out.append(data)
            return st
        return self._raw(self.lib.name("serialize"), call), out[0]

    def deserialize(self, data):
        out = []

        def call():
            st, s = self.inst.deserialize_state(data)
            out.append(s)
            return st
        return self._raw(self.lib.name("deserialize"), call, f"{len(data)} bytes"), out[0]

    # -- driving --------------------------------------------------------------------------------------------

    def drive(self, seed, n, t0):
        """n steps with generic valid inputs; the outputs read before each step (before its inputs are set:
        FMI 3.0 allows no read between a set and the next step) and at the end."""
        rng = random.Random(seed)
        rows, t = [], t0
        for k in range(n):
            st, vals = self.outputs()
            expect(st <= WARNING, f"{self.name}: reading the outputs returned {self.lib.status(st)} at t = {t}: "
                                  f"{self.messages()[-1:]}", "values")
            rows.append(vals)
            if self.lib.input_ports:
                inputs = self.lib.generic_inputs(rng)
                st = self.set(**inputs)
                expect(st <= WARNING, f"{self.name}: setting inputs the description allows returned "
                                      f"{self.lib.status(st)}: {self.messages()[-1:]}", "values")
            st = self.step(t, H)
            expect(st <= WARNING, f"{self.name}: {self.lib.name('do_step')}({t}, {H}) returned {self.lib.status(st)}: "
                                  f"{self.messages()[-1:]}", "do-step")
            t = t0 + (k + 1) * H
        st, vals = self.outputs()
        expect(st <= WARNING, f"{self.name}: reading the outputs returned {self.lib.status(st)}", "values")
        rows.append(vals)
        return rows


def refused(st):
    """A status that refuses the call (discard, error, fatal)."""
    return st >= DISCARD

