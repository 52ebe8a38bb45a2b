"""The continuous part of a spec, declared once: its states, their derivatives, its events.

A spec whose model has continuous-time states declares them (:class:`ContinuousState`) and gives

* ``derivatives(model, time, states, inputs)`` (default ``model.derivatives(time, states, inputs)``): the
  time derivatives of ``states`` (a list in state order) at ``time`` with ``inputs`` held, one per state. It
  reads the states from its argument, never from the model: an integrator evaluates it at states it
  tries (RK4's stages, CVode's iterates) as well as at the model's own;
* optionally event indicators (:class:`EventIndicator` declarations and ``event_indicators(model, time,
  states, inputs)``, default ``model.event_indicators(time, states, inputs)``): functions whose sign
  changes where an event happens (a state event), found by the importer's solver in Model Exchange;
* optionally ``on_event(model, time, states, inputs)``: the discrete update at an event (a state event,
  a time event, an input event, and once after initialization). It may change the model's discrete
  variables (its attributes) and returns the states after the event, all of them, changed or not (a
  reinit, e.g. a bounce reverses a velocity). The event iteration repeats it until it returns the states
  it was given (FMI's ``newDiscreteStatesNeeded``): an update must reach a fixed point, e.g. act only
  while its condition holds (``if h <= 0.0 and v < 0.0: v = -e * v``);
* optionally ``next_event_time(model, time)``: the time of the next time event after ``time``
  (``math.inf``: none), asked after each discrete update.

The states are the model's float attributes named by the declarations (``attribute=``, default the
state's name): the model factory sets their initial values (from parameters), the toolkit reads and
writes them (Model Exchange's ``SetContinuousStates``, the end of an integration step). Each state is
also a variable of the spec, an ``Output`` or a ``Local`` whose value ``evaluate`` returns (the
attribute's value): its initial value is therefore calculated (``initial="calculated"``).

Co-Simulation of the same spec: ``advance`` is the core's own step (it integrates its states itself,
as the arm's plant and the README's room do), or ``RK4(max_step)``: the toolkit integrates
``derivatives`` with the classical Runge-Kutta method in equal substeps no longer than ``max_step``, and
handles the events itself (a state event located by bisection within the substep, a time event hit
exactly, then the event iteration), in the Python slave and in the native layer alike, bit for bit.

This module imports nothing but the standard library: it is bundled into every Python FMU.
"""

import math
import re

_IDENTIFIER = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")

#: at most this many discrete updates at one event (the event iteration): one more is an error, never a
#: hang (the Python slave, the native layer and the toolkit's Co-Simulation integrator)
MAX_EVENT_ITERATIONS = 1000
#: at most this many halvings locate a state event within an integration step (the toolkit's
#: Co-Simulation integrator): the bracket stops shrinking well before, at the resolution of a double
MAX_BISECTIONS = 200
#: at most this many RK4 substeps in one Co-Simulation step (more is an error, never a hang)
MAX_SUBSTEPS = 100_000_000


class ContinuousError(ValueError):
    """The continuous part of a spec is inconsistent (a build-time error, like fmikit.spec.SpecError)."""


def time_derivative_unit(unit):
    """The unit of the time derivative of a quantity in ``unit``: ``K`` -> ``K/s``, ``rad/s`` -> ``rad/s2``,
    ``1`` -> ``1/s``; None when the rule does not apply (a denominator other than a power of s: declare
    ``derivative_unit``)."""
    num, slash, den = (unit or "1").partition("/")
    if not slash:
        return f"{num}/s"
    m = re.match(r"^s(\d*)$", den)
    if not m:
        return None
    return f"{num}/s{int(m.group(1) or 1) + 1}"


class ContinuousState:
    """A continuous-time state: the value of the spec's scalar float ``Output`` or ``Local`` ``name``,
    held by the model object as its attribute ``attribute`` (default ``name``).

    nominal: its order of magnitude (> 0; FMI ``nominal``: the importer's solver scales its error
        tolerance by it).
    derivative: None, the time derivative is an extra local variable ``der(<name>)`` in
        ``derivative_unit`` (default: ``unit/s`` by :func:`time_derivative_unit`); or the name of a float
        Output or Local of the spec whose value is that derivative (a position's velocity).
    depends: the states and inputs the derivative depends on at the same instant (None: every state
        and input), written in ModelStructure's ``<Derivatives>``.
    """

    __slots__ = ("name", "nominal", "derivative", "derivative_unit", "attribute", "depends")

    def __init__(self, name, nominal=1.0, derivative=None, derivative_unit=None, attribute=None, depends=None):
        self.name = name
        try:
            self.nominal = float(nominal)
        except (TypeError, ValueError):
            raise ContinuousError(f"continuous state {name}: nominal {nominal!r} is not a number") from None
        if not (self.nominal > 0.0 and math.isfinite(self.nominal)):
            raise ContinuousError(f"continuous state {name}: nominal {nominal!r} must be finite and > 0")
        self.derivative = derivative
        self.derivative_unit = derivative_unit
        self.attribute = name if attribute is None else attribute
        if not isinstance(self.attribute, str) or not _IDENTIFIER.match(self.attribute):
            raise ContinuousError(f"continuous state {name}: attribute {self.attribute!r} is not an identifier "
                                  "(give attribute= for a structured name)")
        self.depends = None if depends is None else tuple(depends)

    def __repr__(self):
        return f"ContinuousState({self.name!r}, nominal={self.nominal!r})"


class EventIndicator:
    """An event indicator: a float local variable ``name`` of the FMU (in ``unit``) whose value is the
    indicator's, the k-th value of ``event_indicators`` (k: its place among the declarations). An event
    happens where it changes sign."""

    __slots__ = ("name", "unit", "description")

    def __init__(self, name, unit="1", description=""):
        self.name, self.unit, self.description = name, unit, description

    def __repr__(self):
        return f"EventIndicator({self.name!r}, {self.unit!r})"


class RK4:
    """``advance=RK4(max_step)``: Co-Simulation integrates the spec's ``derivatives`` with the classical
    Runge-Kutta method, a communication step h in n = ceil(h / max_step) equal substeps (at least one),
    the inputs held, the events of the continuous part handled within them (see the module docstring).

    max_step: the longest substep in s (> 0), or the name of a float parameter holding it.
    """

    __slots__ = ("max_step",)

    def __init__(self, max_step):
        if isinstance(max_step, str):
            self.max_step = max_step
        else:
            try:
                self.max_step = float(max_step)
            except (TypeError, ValueError):
                raise ContinuousError(f"RK4: max_step {max_step!r} is neither a number nor a parameter name") from None
            if not (self.max_step > 0.0 and math.isfinite(self.max_step)):
                raise ContinuousError(f"RK4: max_step {max_step!r} must be finite and > 0")

    def __repr__(self):
        return f"RK4(max_step={self.max_step!r})"


def substeps(h, max_step):
    """The number of equal RK4 substeps of a step h (the arm plant's rule: ceil(h / max_step), at least one,
    a quotient within 1e-9 of an integer not rounded up)."""
    return max(1, int(math.ceil(h / max_step - 1e-9)))


def _call_derivatives(model, time, states, inputs):
    return model.derivatives(time, states, inputs)


def _call_event_indicators(model, time, states, inputs):
    return model.event_indicators(time, states, inputs)


def check(spec, local):
    """The continuous part of ``spec`` checked against its variables (ContinuousError with the reason);
    returns the extra local variables it adds, made by ``local(name, unit, description, state=None)``
    (:class:`fmikit.spec.ModelExchangeLocal`, which imports this module): ``der(<state>)`` of each state
    without a named derivative, then the event indicators."""
    who = spec.model_identifier
    states, indicators = spec.states, spec.indicators
    for group, cls in ((states, ContinuousState), (indicators, EventIndicator)):
        for x in group:
            if not isinstance(x, cls):
                raise ContinuousError(f"{who}: {x!r} is not a {cls.__name__}")
    if not states:
        if indicators or spec.on_event is not None or spec.next_event_time is not None or isinstance(spec.advance, RK4):
            raise ContinuousError(f"{who}: event indicators, on_event, next_event_time and advance=RK4(...) need "
                                  "continuous states (states=[ContinuousState(...)])")
        return ()
    for what in ("derivatives", "event_indicators", "on_event", "next_event_time"):
        f = getattr(spec, what)
        if f is not None and not callable(f):
            raise ContinuousError(f"{who}: {what} must be callable")
    scalars = {v.name: v for v in spec.outputs + spec.locals if not v.dimensions}
    taken = {v.name for v in spec.variables}
    seen, extra, attributes = set(), [], set()
    for s in states:
        v = scalars.get(s.name)
        if v is None or v.kind != "real":
            raise ContinuousError(f"{who}: continuous state {s.name!r} is not a scalar float output or local")
        if s.name in seen or s.attribute in attributes:
            raise ContinuousError(f"{who}: continuous state {s.name!r} is declared twice")
        seen.add(s.name)
        attributes.add(s.attribute)
        if s.derivative is None:
            unit = s.derivative_unit or time_derivative_unit(v.unit)
            if unit is None:
                raise ContinuousError(f"{who}: continuous state {s.name}: no rule gives the unit of its derivative "
                                      f"from {v.unit!r}: declare derivative_unit")
            extra.append(local(f"der({s.name})", unit, f"time derivative of {s.name}", state=s.name))
        else:
            d = scalars.get(s.derivative)
            if d is None or d.kind != "real":
                raise ContinuousError(f"{who}: continuous state {s.name}: derivative {s.derivative!r} is not a scalar "
                                      "float output or local")
            expected = s.derivative_unit or time_derivative_unit(v.unit)
            if expected is not None and d.unit != expected:
                raise ContinuousError(f"{who}: continuous state {s.name}: derivative {d.name} is in {d.unit}, "
                                      f"not {expected}")
    names = {s.name for s in states} | {i.name for i in spec.inputs}
    for s in states:
        for d in s.depends or ():
            if d not in names:
                raise ContinuousError(f"{who}: the derivative of {s.name} depends on {d!r}, which is neither a "
                                      "continuous state nor an input")
    for ind in indicators:
        if ind.name in taken or any(x.name == ind.name for x in extra):
            raise ContinuousError(f"{who}: event indicator {ind.name!r}: the name is taken")
        extra.append(local(ind.name, ind.unit, ind.description))
    if isinstance(spec.advance, RK4) and isinstance(spec.advance.max_step, str):
        p = next((p for p in spec.parameters if p.name == spec.advance.max_step), None)
        if p is None or p.kind != "real":
            raise ContinuousError(f"{who}: RK4 max_step {spec.advance.max_step!r} is not a float parameter")
    return tuple(extra)
