"""The parameter model: ``{instance: {variable name: value}}``, checked against the model descriptions.

One model end to end: a :class:`~fmikit.master.system.System` holds the checked values, a
:class:`~fmikit.master.execution.Simulation` may override some of them (``parameters=``), and a command
line spells one value ``INST.NAME=VALUE`` (:func:`parse_assignment`). The flat spelling
``{"inst.name": value}`` is accepted as input and normalised into the model.

A value is accepted when, before anything runs:

* the variable exists and has causality ``parameter`` or ``input``, is not ``constant`` and not
  ``initial="calculated"`` (FMI 2.0: only those may be set before initialization);
* it has the variable's type (Real: a number, not a bool; Integer: an integral number; Enumeration: an
  item's value or name; Boolean: true/false or 0/1; String: a str);
* it lies within the variable's ``min``/``max`` (taken from the variable or its declared type; inclusive,
  as FMI 2.0 defines them, unless the FMU's fmikit annotation declares an end open), and a Real is
  finite.

Each violation is one :class:`~fmikit.master.errors.ConfigurationError` line naming instance, variable,
value and the allowed range in the toolkit's one format (:func:`fmikit.spec.out_of_range`), e.g.
``parameter controller.r2 = 2.5 is outside the allowed range (1.0, 2.0) (min/max of ProposedANFTSMC)``.
An FMU may allow less than its bounds say (a relation between parameters); it reports that itself when
it initializes.
"""
from __future__ import annotations

import math
from typing import Callable, Mapping

from ..spec import in_range, out_of_range, range_text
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
    """``"INST.NAME=VALUE"`` -> (inst, name, value); VALUE is true/false, an int, a float, or a text in
    quotes (``'drive'`` or ``"drive"``: a String, or an Enumeration item by name).

    Raises ValueError with a one-line message; the master checks the instance, name and value later.
    """
    if "=" not in text:
        raise ValueError(f"parameter {text!r} is not of the form INST.NAME=VALUE")
    ref, raw = (s.strip() for s in text.split("=", 1))
    inst, _, name = ref.partition(".")
    if not inst or not name:
        raise ValueError(f"parameter {text!r} is not of the form INST.NAME=VALUE")
    if len(raw) >= 2 and raw[0] == raw[-1] and raw[0] in "'\"":
        return inst, name, raw[1:-1]
    low = raw.lower()
    if low in ("true", "false"):
        return inst, name, low == "true"
    for conv in (int, float):
        try:
            return inst, name, conv(raw)
        except ValueError:
            pass
    raise ValueError(f"parameter {text!r}: value {raw!r} is not a number, true/false or a quoted text")


def check(parameters: Mapping | None, lookup: Callable, model_identifiers: Mapping[str, str],
          open_ends: Mapping[str, Mapping] | None = None) -> Parameters:
    """The checked and typed ``{inst: {name: value}}``.

    lookup((inst, name), label) -> the fmpy ScalarVariable (raises ConfigurationError for an unknown
    instance or variable); model_identifiers: {inst: model identifier} (named in range errors);
    open_ends: {inst: {name: (min_open, max_open)}} (:func:`fmikit.modeldescription.open_bounds_of`).
    """
    out: Parameters = {}
    open_ends = open_ends or {}
    for inst, values in normalize(parameters).items():
        for name, value in values.items():
            label = f"parameter {inst}.{name}"
            var = lookup((inst, name), label)
            ends = open_ends.get(inst, {}).get(name, (False, False))
            out.setdefault(inst, {})[name] = check_value(var, value, label, model_identifiers[inst], ends)
    return out


def check_value(var, value, label: str, model_identifier: str, open_ends=(False, False)):
    """``value`` converted to the variable's Python type, or ConfigurationError (see the module doc)."""
    if var.causality not in ("parameter", "input"):
        raise ConfigurationError(f"{label}: causality '{var.causality}' cannot be set (only parameters and inputs)")
    if var.variability == "constant" or var.initial == "calculated":
        raise ConfigurationError(f"{label}: variability '{var.variability}', initial '{var.initial}' cannot be set")
    typed = _coerce(var, value, label)
    items = _items(var) if var.type == "Enumeration" else ()
    if items and typed not in {int(i.value) for i in items}:
        raise ConfigurationError(f"{label} = {typed!r} is not an item of {var.declaredType.name} ("
                                 + ", ".join(f"{i.name}={i.value}" for i in items) + f") of {model_identifier}")
    if var.type in ("Real", "Integer", "Enumeration"):
        conv = float if var.type == "Real" else int
        low, high = (_bound(var, which, conv) for which in ("min", "max"))
        finite = var.type != "Real" or math.isfinite(typed)
        if not (finite and in_range(typed, low, high, *open_ends)):
            which = ("min/max" if low is not None and high is not None else "min" if low is not None
                     else "max" if high is not None else "finite Real")
            allowed = range_text(low, high, *open_ends, kind="real" if var.type == "Real" else "integer")
            unit = _unit(var) if var.type == "Real" else None
            raise ConfigurationError(f"{out_of_range(label, typed, unit, allowed)} ({which} of {model_identifier})")
    return typed


def _items(var):
    return tuple(getattr(var.declaredType, "items", None) or ()) if var.declaredType is not None else ()


def _unit(var):
    if var.unit:
        return var.unit
    return getattr(var.declaredType, "unit", None) if var.declaredType is not None else None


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
            if var.type == "Enumeration" and isinstance(value, str):
                items = {i.name: int(i.value) for i in _items(var)}
                if value in items:       # an item by its name
                    return items[value]
            elif not isinstance(value, (bool, str)) and int(value) == value:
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
