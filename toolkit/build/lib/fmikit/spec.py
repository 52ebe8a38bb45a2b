"""Declaring an FMU: one :class:`FmuSpec` per model, plain data, no FMI calls.

A model author writes a core in plain Python (any class) and one spec that says:

* the **parameters** (name, start, unit, description, bounds), read by the model factory;
* the **inputs** and **outputs** (name, unit, description; an output's ``depends`` lists the inputs it
  reads at the same instant: ``()`` for a state-like output, ``None`` for "every input");
* the **model factory** ``model(parameters) -> object``, called with ``{name: value}`` of every parameter
  when the FMU leaves initialization mode (and again if a parameter changes before that). It raises any
  exception of ``model_errors`` (default ``ValueError``, ``ArithmeticError``) with a message naming the
  variable, its value and the allowed range when a value is not allowed;
* how the model is **evaluated** and **advanced**: ``evaluate(model, time, inputs) -> outputs`` (a sequence
  in ``outputs`` order) and ``advance(model, time, step, inputs)`` (from ``time`` to ``time + step``, the
  inputs held). ``inputs`` is a list in ``inputs`` order. ``advance=None`` says there is nothing to
  advance (outputs that are functions of time and inputs only): the slave then advances the time alone;
* optionally the model's **state** for FMU state save/restore: ``model.get_state()`` returning a
  JSON-serialisable value and ``model.set_state(value)``; a model without them (a function of time
  and inputs only) keeps nothing but the time, which the slave saves itself.

The builder (:mod:`fmikit.builder`) turns a spec into an FMU; :mod:`fmikit.modeldescription` writes its
modelDescription.xml; :mod:`fmikit.slave` runs it under pythonfmu. This module imports nothing but the
standard library: it is bundled into every FMU.
"""

import math
import re

_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*$")


class SpecError(ValueError):
    """The spec itself is inconsistent (a build-time error, never raised inside a running FMU)."""


def _check_name(name, what):
    if not isinstance(name, str) or not _NAME.match(name):
        raise SpecError(f"{what} name {name!r} is not a structured identifier (letters, digits, '_', '.')")
    return name


def _optional_float(x, what):
    if x is None:
        return None
    x = float(x)
    if math.isnan(x):
        raise SpecError(f"{what} is NaN")
    return x


class Parameter:
    """A fixed parameter (Real, or Boolean with ``kind="bool"``).

    ``min``/``max`` are the bounds (None: unbounded), inclusive unless ``min_open``/``max_open`` make
    that end strict (e.g. a mass > 0: ``min=0.0, min_open=True``). The model description's
    ``min``/``max`` are the same numbers (FMI 2.0 bounds are inclusive); the strict ends are the spec's.
    """

    __slots__ = ("name", "start", "unit", "description", "min", "max", "kind", "min_open", "max_open")

    def __init__(self, name, start, unit="1", description="", min=None, max=None, kind="real",
                 min_open=False, max_open=False):
        self.name = _check_name(name, "parameter")
        if kind not in ("real", "bool"):
            raise SpecError(f"parameter {name}: kind {kind!r} must be 'real' or 'bool'")
        self.kind = kind
        self.start = bool(start) if kind == "bool" else float(start)
        self.unit = unit
        self.description = description
        self.min = _optional_float(min, f"parameter {name}: min")
        self.max = _optional_float(max, f"parameter {name}: max")
        if kind == "real" and not math.isfinite(self.start):
            raise SpecError(f"parameter {name}: start {start!r} is not finite")
        if self.min is not None and self.max is not None and self.min > self.max:
            raise SpecError(f"parameter {name}: min {self.min} > max {self.max}")
        self.min_open = bool(min_open) and self.min is not None
        self.max_open = bool(max_open) and self.max is not None

    @classmethod
    def of(cls, p, name=None):
        """A Parameter from any object with ``name, default, unit, description, lower, upper`` (and
        ``kind``, ``lower_open``, ``upper_open``)."""
        return cls(name or p.name, p.default, p.unit, p.description, getattr(p, "lower", None),
                   getattr(p, "upper", None), getattr(p, "kind", "real"),
                   getattr(p, "lower_open", False), getattr(p, "upper_open", False))


class Input:
    """A continuous Real input, held over each communication step."""

    __slots__ = ("name", "unit", "description", "start")

    def __init__(self, name, unit="1", description="", start=0.0):
        self.name = _check_name(name, "input")
        self.unit, self.description, self.start = unit, description, float(start)


class Output:
    """A continuous Real output; ``depends``: names of the inputs it depends on at the same instant
    (``()``: none, e.g. a state; ``None``: every input)."""

    __slots__ = ("name", "unit", "description", "depends")

    def __init__(self, name, unit="1", description="", depends=None):
        self.name = _check_name(name, "output")
        self.unit, self.description = unit, description
        self.depends = None if depends is None else tuple(depends)


def _call_outputs(model, time, inputs):
    return model.outputs(time, inputs)


def _call_step(model, time, step, inputs):
    model.step(time, step, inputs)


class FmuSpec:
    """Everything the toolkit needs to make an FMU of a model (see the module docstring).

    model_identifier: FMU file name, class name and modelIdentifier.
    default_experiment: (start_time, stop_time, step_size) or None.
    eager_outputs: refresh the outputs at the end of fmi2DoStep (True, for cheap state-like outputs) or
        when an output is next read (False, e.g. a control law evaluated once per step after its inputs
        are set).
    """

    def __init__(self, model_identifier, model, parameters=(), inputs=(), outputs=(), description="",
                 evaluate=_call_outputs, advance=_call_step, default_experiment=(0.0, 1.0, 1e-3),
                 eager_outputs=True, model_errors=(ValueError, ArithmeticError), author="", version="1.0.0",
                 license="", copyright=""):
        self.model_identifier = _check_name(model_identifier, "model identifier")
        if "." in model_identifier:
            raise SpecError(f"model identifier {model_identifier!r} must be a plain identifier (no '.')")
        if not callable(model):
            raise SpecError(f"{model_identifier}: model must be a callable(parameters) -> model object")
        self.model = model
        self.parameters = tuple(parameters)
        self.inputs = tuple(inputs)
        self.outputs = tuple(outputs)
        self.description = description
        if not callable(evaluate):
            raise SpecError(f"{model_identifier}: evaluate must be a callable(model, time, inputs) -> outputs")
        if advance is not None and not callable(advance):
            raise SpecError(f"{model_identifier}: advance must be a callable(model, time, step, inputs) or None")
        self.evaluate = evaluate
        self.advance = advance
        self.default_experiment = None if default_experiment is None else tuple(float(x) for x in default_experiment)
        self.eager_outputs = bool(eager_outputs)
        self.model_errors = tuple(model_errors)
        self.author, self.version, self.license, self.copyright = author, version, license, copyright
        self._validate()

    def _validate(self):
        seen = set()
        for group, cls in ((self.parameters, Parameter), (self.inputs, Input), (self.outputs, Output)):
            for v in group:
                if not isinstance(v, cls):
                    raise SpecError(f"{self.model_identifier}: {v!r} is not a {cls.__name__}")
                if v.name in seen:
                    raise SpecError(f"{self.model_identifier}: variable name {v.name!r} is used twice")
                seen.add(v.name)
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
        """Every variable in value-reference order: parameters, inputs, outputs."""
        return self.parameters + self.inputs + self.outputs

    @property
    def feedthrough(self):
        """True when some output depends on an input at the same instant (setting an input makes outputs stale)."""
        return any(o.depends is None or o.depends for o in self.outputs) and bool(self.inputs)

    def output_dependencies(self, output):
        """Names of the inputs ``output`` depends on (``None`` resolved to every input)."""
        return tuple(i.name for i in self.inputs) if output.depends is None else output.depends
