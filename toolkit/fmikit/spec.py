"""Declaring an FMU: one :class:`FmuSpec` per model, plain data, no FMI calls.

A model author writes a core in plain Python (any class) and one spec that says:

* the **variables**, each of a kind (a row of :mod:`fmikit.types`: ``"real"``, ``"integer"``, ``"bool"``,
  ``"string"``, ``"enumeration"`` with an :class:`Enumeration` type; FMI 3.0 only: ``"float32"``,
  ``"int8"`` ... ``"uint64"``, ``"binary"``): **parameters** (fixed, or ``tunable=True``),
  **calculated parameters**, **inputs**, **outputs** (an output's ``depends`` lists the inputs it reads
  at the same instant: ``()`` for a state-like output, ``None`` for "every input") and exposed
  **locals**. Parameters and inputs state their bounds once (``min``/``max``, ``min_open``/``max_open``):
  the toolkit checks every value against them (NaN and infinity included) before the model sees it, in
  the FMU (fmi2Error) and in the master (ConfigurationError), with one message format
  (:func:`out_of_range`, e.g. ``k = 5.0 N/m is outside the allowed range (0.0, 4.0]``);
* the **types**: a value lies in its type's own range too (an ``"int8"`` in [-128, 127], a ``"float32"``
  within +-FLT_MAX, rounded to float32; a float is finite); an ``"int64"``/``"uint64"`` value is a Python
  int, exact, a ``"binary"`` one bytes. FMI 2.0 has no FMI 3.0-only kind: an FMI 2.0 build of a spec
  with one is refused, naming each such variable (:meth:`FmuSpec.require_fmi_version`);
* the **model factory** ``model(parameters) -> object``, called with ``{name: value}`` of every parameter
  (already checked against its bounds) when the FMU leaves initialization mode (and again if a fixed
  parameter changes before that). It may raise any exception of ``model_errors`` (default
  ``ValueError``, ``ArithmeticError``) for what bounds cannot say (a relation between parameters), with
  a message naming the variables and values. A tunable parameter changed between steps is passed to
  ``model.set_parameter(name, value)``;
* how the model is **evaluated** and **advanced**: ``evaluate(model, time, inputs) -> outputs`` (a sequence
  in ``outputs`` order, then the ``locals``) and ``advance(model, time, step, inputs)`` (from ``time`` to ``time + step``, the
  inputs held). ``inputs`` is a list in ``inputs`` order. ``advance=None`` says there is nothing to
  advance (outputs that are functions of time and inputs only): the slave then advances the time alone;
* **arrays**: an input or output may have ``dimensions`` (e.g. ``Output("q", "rad", dimensions=(2,))``,
  a Float64[2] in FMI 3.0). Its values are its scalars in row-major order, named by
  :func:`scalar_names` (``q[1]``, ``q[2]``; ``m[1,2]`` for two dimensions): FMI 2.0 descriptions list
  those scalars, FMI 3.0 ones the array with its ``<Dimension>``, and the core sees the scalars, in
  ``inputs`` and in what ``evaluate`` returns, in their place among the other variables;
* optionally the model's **state** for FMU state save/restore: ``model.get_state()`` returning a
  JSON-serialisable value and ``model.set_state(value)``; a model without them (a function of time
  and inputs only) keeps nothing but the time, which the slave saves itself;
* optionally its **continuous part** (Model Exchange, and the toolkit's integrator in Co-Simulation):
  ``states`` (:class:`~fmikit.continuous.ContinuousState`), ``derivatives``, event ``indicators``
  (:class:`~fmikit.continuous.EventIndicator`) with ``event_indicators``, ``on_event`` and
  ``next_event_time``, and ``advance`` the core's own step or :class:`~fmikit.continuous.RK4`
  (:mod:`fmikit.continuous` says what each is).

The builder (:mod:`fmikit.builder`) turns a spec into an FMU; :mod:`fmikit.modeldescription` writes its
modelDescription.xml; :mod:`fmikit.slave` runs it under pythonfmu. This module imports nothing but the
standard library and :mod:`fmikit.types` (the one type table, which imports nothing else): both are
bundled into every FMU.
"""

import math
import re
from . import types as _types

from .continuous import (ContinuousError, ContinuousState, EventIndicator, RK4, _call_derivatives,  # noqa: F401
                         _call_event_indicators)
from .continuous import check as _check_continuous

_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*$")


class SpecError(ValueError):
    """The spec itself is inconsistent (a build-time error, never raised inside a running FMU)."""


def _check_name(name, what):
    if not isinstance(name, str) or not _NAME.match(name):
        raise SpecError(f"{what} name {name!r} is not a structured identifier (letters, digits, '_', '.')")
    return name


#: the variable types: a spec's ``kind`` -> FMI 2.0 element name (None: FMI 3.0 only; :mod:`fmikit.types`)
KINDS = {t.kind: t.fmi2 for t in _types.TYPES}
#: kinds whose values are ordered (they may have min/max)
ORDERED_KINDS = tuple(t.kind for t in _types.TYPES if t.ordered)


class BoundError(ValueError):
    """A value a variable does not allow (the message names the variable, the value and the allowed range)."""


def range_text(lower=None, upper=None, lower_open=False, upper_open=False, kind="real"):
    """The allowed range as every message of the toolkit writes it, e.g. ``(0.0, +inf)`` or ``[1, 5]``.

    The one range formatter of fmikit (the slave, the master, the native layer's tables and the FMUs'
    messages all use it): an absent bound is an open infinite end.
    """
    row = _types.by_kind(kind)
    if not row.ordered:
        return {bool: "true or false", str: "any text", bytes: "any bytes"}[row.python]
    num = repr if row.is_float else (lambda x: repr(int(x)))
    lo = "-inf" if lower is None else num(float(lower) if row.is_float else lower)
    hi = "+inf" if upper is None else num(float(upper) if row.is_float else upper)
    left = "(" if (lower is None or lower_open) else "["
    right = ")" if (upper is None or upper_open) else "]"
    return f"{left}{lo}, {hi}{right}"


def unit_suffix(unit):
    """`` <unit>`` for a message, nothing for a dimensionless value."""
    return "" if unit in ("1", "", None) else f" {unit}"


def out_of_range(name, value, unit, allowed):
    """The one message of a value outside its range: ``<name> = <repr(value)>[ <unit>] is outside the
    allowed range <allowed>`` (``allowed`` from :func:`range_text`)."""
    return f"{name} = {value!r}{unit_suffix(unit)} is outside the allowed range {allowed}"


def in_range(x, lower=None, upper=None, lower_open=False, upper_open=False):
    """True when the number ``x`` lies within the bounds (None: unbounded; an open end is strict)."""
    if lower is not None and not (x > lower if lower_open else x >= lower):
        return False
    return upper is None or (x < upper if upper_open else x <= upper)


def _optional_float(x, what):
    if x is None:
        return None
    x = float(x)
    if math.isnan(x):
        raise SpecError(f"{what} is NaN")
    return x


class Enumeration:
    """An Enumeration type (a TypeDefinition of the model description).

    items: names (values 1, 2, ...) or ``(name, value)`` / ``(name, value, description)`` tuples.
    """

    __slots__ = ("name", "items", "description")

    def __init__(self, name, items, description=""):
        self.name = _check_name(name, "enumeration type")
        out = []
        for k, item in enumerate(items, start=1):
            if isinstance(item, str):
                item = (item, k, "")
            item = tuple(item) + ("",) * (3 - len(tuple(item)))
            iname, value, idesc = item[0], item[1], item[2]
            if not isinstance(iname, str) or not re.match(r"^[A-Za-z_][A-Za-z0-9_]*$", iname):
                raise SpecError(f"enumeration {name}: item name {iname!r} is not an identifier")
            if isinstance(value, bool) or int(value) != value:
                raise SpecError(f"enumeration {name}: item {iname} has value {value!r}, not an integer")
            out.append((iname, int(value), idesc))
        if not out:
            raise SpecError(f"enumeration {name}: no items")
        if len({v for _, v, _ in out}) != len(out) or len({n for n, _, _ in out}) != len(out):
            raise SpecError(f"enumeration {name}: item names and values must be unique")
        self.items = tuple(out)
        self.description = description

    @property
    def values(self):
        return tuple(v for _, v, _ in self.items)

    def value_of(self, x):
        """The integer value of item name or value ``x`` (BoundError otherwise)."""
        for iname, v, _ in self.items:
            if x == iname or (not isinstance(x, (str, bool)) and x == v):
                return v
        raise BoundError(f"{x!r} is not an item of {self.name} "
                         f"({', '.join(f'{n}={v}' for n, v, _ in self.items)})")


class _Variable:
    """What every variable has: a name, a kind (type), a unit, a description, a start value and bounds.

    ``min``/``max`` are the bounds (None: unbounded), inclusive unless ``min_open``/``max_open`` make
    that end strict (e.g. a mass > 0: ``min=0.0, min_open=True``). The model description's
    ``min``/``max`` are the same numbers (FMI 2.0 bounds are inclusive); the strict ends are the spec's
    (and an fmikit annotation of the variable). A value lies in its type's range too (a float is finite;
    :attr:`fmikit.types.FmiType.bounds`): where no bound is stated, the allowed range a message gives is
    the type's own (``[-128, 127]`` for an ``"int8"``; a ``"real"``'s is ``(-inf, +inf)``, finite values).
    """

    __slots__ = ("name", "start", "unit", "description", "min", "max", "kind", "min_open", "max_open",
                 "enumeration", "dimensions")
    _what = "variable"

    def _init(self, name, start, unit, description, min, max, kind, min_open, max_open, enumeration,
              dimensions=()):
        self.name = _check_name(name, self._what)
        self.dimensions = _dimensions(dimensions, f"{self._what} {name}")
        if kind not in KINDS:
            raise SpecError(f"{self._what} {name}: kind {kind!r} must be one of {', '.join(map(repr, KINDS))}")
        self.kind, row = kind, _types.BY_KIND[kind]
        self.unit = unit if row.is_float else "1"
        self.description = description
        self.enumeration = enumeration
        if kind == "enumeration":
            if not isinstance(enumeration, Enumeration):
                raise SpecError(f"{self._what} {name}: an enumeration variable needs enumeration=Enumeration(...)")
            vals = enumeration.values
            min = builtins_min(vals) if min is None else min
            max = builtins_max(vals) if max is None else max
        elif enumeration is not None:
            raise SpecError(f"{self._what} {name}: enumeration= is only for kind='enumeration'")
        if row.ordered:
            # an integer bound as it is (through a float, an Int64's or a UInt64's beyond 2**53 would move)
            conv = _optional_float if row.is_float else _integer
            self.min = None if min is None else conv(min, f"{self._what} {name}: min")
            self.max = None if max is None else conv(max, f"{self._what} {name}: max")
            if self.min is not None and self.max is not None and self.min > self.max:
                raise SpecError(f"{self._what} {name}: min {self.min} > max {self.max}")
            _within_type(self, row)
        else:
            if min is not None or max is not None:
                raise SpecError(f"{self._what} {name}: a {row.fmi3} variable has no min/max")
            self.min = self.max = None
        self.min_open = bool(min_open) and self.min is not None
        self.max_open = bool(max_open) and self.max is not None
        if start is None:
            self.start = None
        else:
            try:
                self.start = self.check(start)
            except BoundError as e:
                raise SpecError(f"{self._what} {name}: start: {e}") from None

    def range_text(self):
        """The allowed range (:func:`range_text`): the bounds, and the type's own where none is stated."""
        lo, hi = self.type.bounds
        return range_text(lo if self.min is None else self.min, hi if self.max is None else self.max,
                          self.min_open, self.max_open, self.kind)

    def check(self, value, owner=""):
        """``value`` converted to the variable's type (:meth:`fmikit.types.FmiType.convert`: float, int, bool,
        str or bytes; a Float32 rounded to float32), or BoundError with the one message format (naming
        ``owner + name``, the value and the allowed range, which includes the type's own range)."""
        label, row = owner + self.name, self.type
        if self.kind == "enumeration" and isinstance(value, str):
            try:
                value = self.enumeration.value_of(value)
            except BoundError as e:
                raise BoundError(f"{label} = {e}") from None
        x = row.convert(value)
        if x is None:
            what = _NOT_A_VALUE[row.python]
            raise BoundError(f"{label} = {value!r} is {what}" + (f"; allowed range {self.range_text()}"
                                                                   if row.ordered else ""))
        if not row.ordered:
            return x
        ok = row.contains(x)        # a float is finite: NaN and infinity are outside every range
        if ok and self.kind == "enumeration" and x not in self.enumeration.values:
            raise BoundError(f"{label} = {x!r} is not an item of {self.enumeration.name} "
                             f"({', '.join(f'{n}={v}' for n, v, _ in self.enumeration.items)})")
        if not (ok and in_range(x, self.min, self.max, self.min_open, self.max_open)):
            raise BoundError(out_of_range(label, value if row.is_float else x, self.unit, self.range_text()))
        return row.rounded(x) if row.is_float else x

    @property
    def checked(self):
        """True when a value needs more than a type check: bounds, or a Real's finiteness only."""
        return self.min is not None or self.max is not None

    @property
    def fmi_type(self):
        """The FMI 2.0 element of the variable's type (None: a type FMI 2.0 does not have)."""
        return KINDS[self.kind]

    @property
    def type(self):
        """The variable's row of :mod:`fmikit.types`."""
        return _types.BY_KIND[self.kind]

    @property
    def size(self):
        """The number of values: 1 for a scalar, the product of the dimensions of an array."""
        n = 1
        for d in self.dimensions:
            n *= d
        return n

    def scalars(self):
        """The scalar variables of an array (named by :func:`scalar_names`, each with the array's
        declaration), or ``(self,)`` for a scalar."""
        if not self.dimensions:
            return (self,)
        out = []
        for name in scalar_names(self.name, self.dimensions):
            v = object.__new__(type(self))
            for cls in type(self).__mro__:
                for slot in getattr(cls, "__slots__", ()):
                    if hasattr(self, slot):
                        setattr(v, slot, getattr(self, slot))
            v.name, v.dimensions = name, ()
            out.append(v)
        return tuple(out)


builtins_min, builtins_max = min, max


def scalar_names(name, dimensions):
    """The names of the scalars of array ``name`` with ``dimensions``, in row-major order: ``q[1]``,
    ``q[2]``, ... (FMI 2.0's structured naming; ``m[1,1]``, ``m[1,2]``, ... for two dimensions). The one
    rule of the FMI 2.0 names of an array's values."""
    import itertools
    return [f"{name}[{','.join(str(i + 1) for i in index)}]"
            for index in itertools.product(*(range(d) for d in dimensions))]


def _dimensions(dimensions, what):
    dims = tuple(dimensions or ())
    for d in dims:
        if isinstance(d, bool) or not isinstance(d, int) or d < 1:
            raise SpecError(f"{what}: dimensions {dimensions!r} must be positive integers")
    return dims


def _integer(x, what):
    if _types.BY_KIND["int64"].convert(x) is None:     # an integral number (exact), not a bool, NaN or inf
        raise SpecError(f"{what}: integer bound {x!r} is not an integer")
    return int(x)


_DEFAULT_START = {k: _types.BY_KIND[k].start for k in KINDS}


class Parameter(_Variable):
    """A parameter: ``kind`` "real" (default), "integer", "bool", "string" or "enumeration"
    (with ``enumeration=``), bounds as :class:`_Variable` says.

    tunable: False (default: fixed, set before initialization only) or True: it may also change between
    communication steps; the slave checks the value, then tells the model with
    ``model.set_parameter(name, value)`` (a model of a tunable parameter must have that method).
    """

    __slots__ = ("tunable",)
    _what = "parameter"

    def __init__(self, name, start, unit="1", description="", min=None, max=None, kind="real",
                 min_open=False, max_open=False, tunable=False, enumeration=None):
        if start is None:
            raise SpecError(f"parameter {name}: a parameter needs a start value")
        self._init(name, start, unit, description, min, max, kind, min_open, max_open, enumeration)
        self.tunable = bool(tunable)

    @property
    def causality(self):
        return "parameter"

    @classmethod
    def of(cls, p, name=None):
        """A plain Parameter with the declaration of parameter ``p`` (under another ``name``: e.g. a
        core's parameter under a prefixed FMU variable name)."""
        return cls(name or p.name, p.start, p.unit, p.description, p.min, p.max, p.kind, p.min_open,
                   p.max_open, p.tunable, p.enumeration)


class CalculatedParameter(_Variable):
    """A parameter the model computes from the parameters (FMI causality ``calculatedParameter``,
    ``initial="calculated"``): its value is ``spec.calculate(model)[k]`` after the model is made, and again
    after a tunable parameter changed. ``tunable=True`` when it depends on a tunable parameter (its value
    then changes between steps; a fixed one must not)."""

    __slots__ = ("tunable",)
    _what = "calculated parameter"

    def __init__(self, name, unit="1", description="", kind="real", enumeration=None, tunable=False):
        self._init(name, None, unit, description, None, None, kind, False, False, enumeration)
        self.tunable = bool(tunable)

    @property
    def causality(self):
        return "calculatedParameter"


class Input(_Variable):
    """An input (any kind), held over each communication step; bounds as :class:`_Variable` says (a Real
    input must at least be finite). A value outside them is rejected by fmi2Set* (fmi2Error, the previous
    value kept)."""

    __slots__ = ()
    _what = "input"

    def __init__(self, name, unit="1", description="", start=None, min=None, max=None, kind="real",
                 min_open=False, max_open=False, enumeration=None, dimensions=()):
        if start is None:
            start = (enumeration.items[0][1] if isinstance(enumeration, Enumeration) else None) \
                if kind == "enumeration" else _DEFAULT_START.get(kind)
        self._init(name, start, unit, description, min, max, kind, min_open, max_open, enumeration, dimensions)

    @property
    def causality(self):
        return "input"


class Output(_Variable):
    """An output (any kind); ``depends``: names of the inputs it depends on at the same instant
    (``()``: none, e.g. a state; ``None``: every input)."""

    __slots__ = ("depends",)
    _what = "output"

    def __init__(self, name, unit="1", description="", depends=None, kind="real", enumeration=None,
                 dimensions=()):
        self._init(name, None, unit, description, None, None, kind, False, False, enumeration, dimensions)
        self.depends = None if depends is None else tuple(depends)

    @property
    def causality(self):
        return "output"


class Local(_Variable):
    """A local variable the author exposes (FMI causality ``local``): read-only, computed with the
    outputs (``evaluate`` returns the outputs, then the locals)."""

    __slots__ = ()
    _what = "local"

    def __init__(self, name, unit="1", description="", kind="real", enumeration=None):
        self._init(name, None, unit, description, None, None, kind, False, False, enumeration)

    @property
    def causality(self):
        return "local"


class ModelExchangeLocal(_Variable):
    """A float local the continuous part adds to the spec's variables (after them, in this order): the
    time derivative ``der(<state>)`` of a :class:`~fmikit.continuous.ContinuousState` that names none
    (``state``: that state's name), or an :class:`~fmikit.continuous.EventIndicator` (``state`` None).
    Its value is computed when it is read (:func:`fmikit.continuous.check` makes them)."""

    __slots__ = ("state",)
    _what = "local"

    def __init__(self, name, unit, description="", state=None):
        # der(<structured name>) is FMI's name of a derivative, not an identifier: it is not checked as one
        self.name = _check_name(name, "event indicator") if state is None else name
        self.state = state
        self.start, self.unit, self.description, self.kind = None, unit, description, "real"
        self.min = self.max = self.enumeration = None
        self.min_open = self.max_open = False
        self.dimensions = ()

    @property
    def causality(self):
        return "local"


def validated(parameters, values, owner=""):
    """``{name: checked value}`` of every parameter of ``parameters`` (a sequence of Parameter): the value
    in ``values`` or the start value, each checked (:meth:`Parameter.check`). An unknown name in
    ``values`` is a BoundError too (``owner`` prefixes the names in the messages)."""
    names = {p.name for p in parameters}
    for key in values:
        if key not in names:
            raise BoundError(f"unknown parameter {owner}{key!r}; known: {', '.join(sorted(names))}")
    return {p.name: p.check(values[p.name], owner) if p.name in values else p.start for p in parameters}


# For fmikit.native.compiler: ``validated`` checks its argument ``values`` against the declared bounds and
# returns them; the native layer makes the same check, with the same message, from the FMU's variable table
# (the spec's bounds), so compiled code takes ``values`` as they are.
validated.fmikit_checks_parameters = "values"


def variability(v):
    """The FMI variability of a spec variable (FMI 2.0 Table: Real outputs, inputs and locals are
    continuous, other types discrete; FMI 3.0 likewise for its floats; parameters fixed or tunable)."""
    if isinstance(v, (Parameter, CalculatedParameter)):
        return "tunable" if v.tunable else "fixed"
    return "continuous" if v.type.is_float else "discrete"


def initial(v):
    """The FMI 2.0 ``initial`` of a spec variable (None: the attribute is not written, as for inputs)."""
    if isinstance(v, Parameter):
        return "exact"
    if isinstance(v, Input):
        return None
    return "calculated"


def _call_outputs(model, time, inputs):
    return model.outputs(time, inputs)


def _call_step(model, time, step, inputs):
    model.step(time, step, inputs)


def _call_calculated(model):
    return model.calculated_parameters()


def _within_type(v, row):
    lo, hi = row.bounds
    for which, b in (("min", v.min), ("max", v.max)):
        if b is not None and not ((lo is None or b >= lo) and (hi is None or b <= hi)):
            raise SpecError(f"{v._what} {v.name}: {which} {b!r} is outside the {row.fmi3} range "
                            f"{range_text(lo, hi, kind=row.kind)}")


#: what a value that is not of a type's sort is said to be not
_NOT_A_VALUE = {float: "not a number", int: "not an integer", bool: "not allowed: must be true or false",
                str: "not allowed: must be a text (str)", bytes: "not allowed: must be bytes"}


class FmuSpec:
    """Everything the toolkit needs to make an FMU of a model (see the module docstring).

    model_identifier: FMU file name, class name and modelIdentifier.
    parameters, calculated_parameters, inputs, outputs, locals: the variables (value references in
        this order).
    calculate: ``calculate(model) -> values`` of the calculated parameters (in their order), called once
        the model is made (default ``model.calculated_parameters()``).
    default_experiment: (start_time, stop_time, step_size) or None.
    eager_outputs: refresh the outputs at the end of fmi2DoStep (True, for cheap state-like outputs) or
        when an output is next read (False, e.g. a control law evaluated once per step after its inputs
        are set).
    """

    def __init__(self, model_identifier, model, parameters=(), inputs=(), outputs=(), description="",
                 evaluate=_call_outputs, advance=_call_step, default_experiment=(0.0, 1.0, 1e-3),
                 eager_outputs=True, model_errors=(ValueError, ArithmeticError), author="", version="1.0.0",
                 license="", copyright="", locals=(), calculated_parameters=(), calculate=_call_calculated,
                 states=(), derivatives=_call_derivatives, indicators=(), event_indicators=_call_event_indicators,
                 on_event=None, next_event_time=None):
        self.model_identifier = _check_name(model_identifier, "model identifier")
        if "." in model_identifier:
            raise SpecError(f"model identifier {model_identifier!r} must be a plain identifier (no '.')")
        if not callable(model):
            raise SpecError(f"{model_identifier}: model must be a callable(parameters) -> model object")
        self.model = model
        self.parameters = tuple(parameters)
        self.calculated_parameters = tuple(calculated_parameters)
        self.inputs = tuple(inputs)
        self.outputs = tuple(outputs)
        self.locals = tuple(locals)
        self.description = description
        if not callable(evaluate):
            raise SpecError(f"{model_identifier}: evaluate must be a callable(model, time, inputs) -> outputs")
        if advance is not None and not callable(advance) and not isinstance(advance, RK4):
            raise SpecError(f"{model_identifier}: advance must be a callable(model, time, step, inputs), RK4(...) "
                            "or None")
        if not callable(calculate):
            raise SpecError(f"{model_identifier}: calculate must be a callable(model) -> values")
        self.evaluate = evaluate
        self.advance = advance
        self.calculate = calculate
        self.default_experiment = None if default_experiment is None else tuple(float(x) for x in default_experiment)
        self.eager_outputs = bool(eager_outputs)
        self.model_errors = tuple(model_errors)
        self.author, self.version, self.license, self.copyright = author, version, license, copyright
        # the continuous part (fmikit.continuous): declarations, then the functions of the model
        self.states, self.indicators = tuple(states), tuple(indicators)
        self.derivatives, self.event_indicators = derivatives, event_indicators
        self.on_event, self.next_event_time = on_event, next_event_time
        self.model_exchange_locals = ()
        self._validate()
        try:
            self.model_exchange_locals = _check_continuous(self, ModelExchangeLocal)
        except ContinuousError as e:
            raise SpecError(str(e)) from None

    def _validate(self):
        seen = set()
        enums = {}
        for group, cls in ((self.parameters, Parameter), (self.calculated_parameters, CalculatedParameter),
                           (self.inputs, Input), (self.outputs, Output), (self.locals, Local)):
            for v in group:
                if not isinstance(v, cls):
                    raise SpecError(f"{self.model_identifier}: {v!r} is not a {cls.__name__}")
                if v.name in seen:
                    raise SpecError(f"{self.model_identifier}: variable name {v.name!r} is used twice")
                seen.add(v.name)
                if v.enumeration is not None:
                    other = enums.setdefault(v.enumeration.name, v.enumeration)
                    if other is not v.enumeration and other.items != v.enumeration.items:
                        raise SpecError(f"{self.model_identifier}: two enumeration types are named "
                                        f"{v.enumeration.name!r}")
        self.enumerations = tuple(enums[k] for k in sorted(enums))
        inputs = {i.name for i in self.inputs}
        for o in self.outputs:
            for d in o.depends or ():
                if d not in inputs:
                    raise SpecError(f"{self.model_identifier}: output {o.name} depends on {d!r}, "
                                    f"which is not an input")
        if not self.outputs:
            raise SpecError(f"{self.model_identifier}: an FMU needs at least one output")
        if self.default_experiment is not None:
            start, stop, step = self.default_experiment
            if not (stop > start and step > 0):
                raise SpecError(f"{self.model_identifier}: default experiment {self.default_experiment} "
                                "needs stop > start and step > 0")

    @property
    def variables(self):
        """Every variable as declared (an array is one), in order: parameters, calculated parameters,
        inputs, outputs, locals, and the locals of the continuous part (:class:`ModelExchangeLocal`)."""
        return (self.parameters + self.calculated_parameters + self.inputs + self.outputs + self.locals
                + self.model_exchange_locals)

    @property
    def continuous(self):
        """True when the spec declares continuous states (it may have a Model Exchange interface)."""
        return bool(self.states)

    def derivative_names(self):
        """The name of the variable holding each state's derivative, in state order."""
        return tuple(s.derivative or f"der({s.name})" for s in self.states)

    @property
    def scalar_variables(self):
        """Every scalar in value-reference order: :attr:`variables` with each array replaced by its
        scalars (:meth:`_Variable.scalars`). The value reference of a scalar is its position here, and
        that of an array (FMI 3.0) the position of its first scalar: :meth:`value_references`."""
        return tuple(x for v in self.variables for x in v.scalars())

    def value_references(self):
        """{declared variable name: value reference}: the position of its (first) scalar in
        :attr:`scalar_variables`, so that both descriptions and one value table agree."""
        out, vr = {}, 0
        for v in self.variables:
            out[v.name] = vr
            vr += v.size
        return out

    @property
    def has_arrays(self):
        return any(v.dimensions for v in self.variables)

    def scalar_dependencies(self, output):
        """The scalar input names a scalar of ``output`` depends on (every scalar of each input it
        declares)."""
        by_name = {i.name: i for i in self.inputs}
        return tuple(x.name for d in self.output_dependencies(output) for x in by_name[d].scalars())

    @property
    def feedthrough(self):
        """True when some output depends on an input at the same instant (setting an input makes outputs stale)."""
        return any(o.depends is None or o.depends for o in self.outputs) and bool(self.inputs)

    def output_dependencies(self, output):
        """Names of the inputs ``output`` depends on (``None`` resolved to every input)."""
        return tuple(i.name for i in self.inputs) if output.depends is None else output.depends

    def require_fmi_version(self, fmi_version):
        """SpecError unless FMI ``fmi_version`` has the type of every variable: FMI 2.0 has none of FMI
        3.0's Float32, Int8, UInt8, Int16, UInt16, UInt32, Int64, UInt64 and Binary (the one check of every
        FMI 2.0 build; its message names each such variable)."""
        if int(fmi_version) != 2:
            return
        missing = [v for v in self.variables if v.type.fmi2 is None]
        if missing:
            raise SpecError(f"{self.model_identifier}: FMI 2.0 has no type for "
                            + ", ".join(f"{v._what} {v.name} ({v.type.fmi3}, kind {v.kind!r})" for v in missing)
                            + "; build it for FMI 3.0 (--fmi 3)")
