"""The parameter model: ``{instance: {variable name: value}}``, checked against the model descriptions.

One model end to end: a :class:`~fmikit.master.system.System` holds the checked values, a
:class:`~fmikit.master.execution.Simulation` may override some of them (``parameters=``), and a command
line spells one value ``INST.NAME=VALUE`` (:func:`parse_assignment`). The flat spelling
``{"inst.name": value}`` is accepted as input and normalised into the model.

A value is accepted when, before anything runs:

* the variable exists and has causality ``parameter`` or ``input``, is not ``constant`` and not
  ``initial="calculated"`` (FMI 2.0: only those may be set before initialization);
* it has the variable's type (Real: a number, not a bool; Integer/Enumeration: an integral number;
  Boolean: true/false or 0/1; String: a str); a Real is not NaN;
* it lies within the variable's ``min``/``max`` (inclusive, as FMI 2.0 defines them; taken from the
  variable or its declared type).

Each violation is one :class:`~fmikit.master.errors.ConfigurationError` line naming instance, variable,
value and what is allowed, e.g. ``parameter controller.r2 = 2.5 is outside [1.0, 2.0] (min/max of
ProposedANFTSMC)``. An FMU may allow less than its min/max say (an open interval, a relation between
parameters); it reports that itself when it initializes.
"""
from __future__ import annotations

import math
from typing import Callable, Mapping

from .errors import ConfigurationError

Parameters = dict[str, dict[str, object]]


def normalize(parameters: Mapping | None) -> Parameters:
    """``{inst: {name: value}}`` from the model or the flat spelling ``{"inst.name": value}`` (may be mixed)."""
    out: Parameters = {}
    for key, value in (parameters or {}).items():
        if isinstance(value, Mapping):
            if not isinstance(key, str) or not key:
                raise ConfigurationError(f"parameters: instance name {key!r} is not a non-empty string")
            for name, v in value.items():
                if not isinstance(name, str) or not name:
                    raise ConfigurationError(f"parameters: {key}: variable name {name!r} is not a non-empty string")
                out.setdefault(key, {})[name] = v
        else:
            if not (isinstance(key, str) and "." in key and key.split(".", 1)[0] and key.split(".", 1)[1]):
                raise ConfigurationError(f"parameter: {key!r} is not of the form 'instance.variable'")
            inst, name = key.split(".", 1)
            out.setdefault(inst, {})[name] = value
    return out


def merge(base: Mapping, override: Mapping | None) -> Parameters:
    """``base`` with the values of ``override`` replacing or adding to it (both in the model's form)."""
    out = {inst: dict(values) for inst, values in base.items()}
    for inst, values in (override or {}).items():
        out.setdefault(inst, {}).update(values)
    return out


def parse_assignment(text: str) -> tuple[str, str, object]:
    """``"INST.NAME=VALUE"`` -> (inst, name, value); VALUE is true/false, an int or a float.

    Raises ValueError with a one-line message; the master checks the instance, name and value later.
    """
    if "=" not in text:
        raise ValueError(f"parameter {text!r} is not of the form INST.NAME=VALUE")
    ref, raw = (s.strip() for s in text.split("=", 1))
    inst, _, name = ref.partition(".")
    if not inst or not name:
        raise ValueError(f"parameter {text!r} is not of the form INST.NAME=VALUE")
    low = raw.lower()
    if low in ("true", "false"):
        return inst, name, low == "true"
    for conv in (int, float):
        try:
            return inst, name, conv(raw)
        except ValueError:
            pass
    raise ValueError(f"parameter {text!r}: value {raw!r} is not a number or true/false")


def check(parameters: Mapping | None, lookup: Callable, model_identifiers: Mapping[str, str]) -> Parameters:
    """The checked and typed ``{inst: {name: value}}``.

    lookup((inst, name), label) -> the fmpy ScalarVariable (raises ConfigurationError for an unknown
    instance or variable); model_identifiers: {inst: model identifier} (named in range errors).
    """
    out: Parameters = {}
    for inst, values in normalize(parameters).items():
        for name, value in values.items():
            label = f"parameter {inst}.{name}"
            var = lookup((inst, name), label)
            out.setdefault(inst, {})[name] = check_value(var, value, label, model_identifiers[inst])
    return out


def check_value(var, value, label: str, model_identifier: str):
    """``value`` converted to the variable's Python type, or ConfigurationError (see the module doc)."""
    if var.causality not in ("parameter", "input"):
        raise ConfigurationError(f"{label}: causality '{var.causality}' cannot be set (only parameters and inputs)")
    if var.variability == "constant" or var.initial == "calculated":
        raise ConfigurationError(f"{label}: variability '{var.variability}', initial '{var.initial}' cannot be set")
    typed = _coerce(var, value, label)
    if var.type == "Real" and math.isnan(typed):
        raise ConfigurationError(f"{label} = {typed!r} is not a number")
    if var.type in ("Real", "Integer", "Enumeration"):
        conv = float if var.type == "Real" else int
        low, high = (_bound(var, which, conv) for which in ("min", "max"))
        if (low is not None and typed < low) or (high is not None and typed > high):
            which = "min/max" if low is not None and high is not None else ("min" if low is not None else "max")
            lo = "-inf" if low is None else repr(low)
            hi = "inf" if high is None else repr(high)
            raise ConfigurationError(f"{label} = {typed!r} is outside [{lo}, {hi}] ({which} of {model_identifier})")
    return typed


def _bound(var, which: str, conv):
    text = getattr(var, which, None)
    if text is None and var.declaredType is not None:
        text = getattr(var.declaredType, which, None)
    return None if text is None else conv(text)


def _coerce(var, value, label):
    try:
        if var.type == "Real":
            if not isinstance(value, (bool, str)):
                return float(value)
        elif var.type in ("Integer", "Enumeration"):
            if not isinstance(value, (bool, str)) and int(value) == value:
                return int(value)
        elif var.type == "Boolean":
            if value in (0, 1, True, False) and not isinstance(value, str):
                return bool(value)
        elif var.type == "String":
            if isinstance(value, str):
                return value
    except (TypeError, ValueError, OverflowError):
        pass
    raise ConfigurationError(f"{label}: value {value!r} is not a valid {var.type}")
