"""The parameter model: ``{instance: {variable name: value}}``, checked against the model descriptions.

One model end to end: a :class:`~fmikit.master.system.System` holds the checked values, a
:class:`~fmikit.master.execution.Simulation` may override some of them (``parameters=``), and a command
line spells one value ``INST.NAME=VALUE`` (:func:`parse_assignment`). The flat spelling
``{"inst.name": value}`` is accepted as input and normalised into the model.

A value is accepted when, before anything runs:

* the variable exists and has causality ``parameter`` or ``input``, is not ``constant`` and not
  ``initial="calculated"`` (FMI 2.0: only those may be set before initialization);
* it has the variable's type (:meth:`fmikit.types.FmiType.convert`; Real, Float32: a number, not a bool;
  Integer, Int8 ... UInt64: an integral number, a Python int, exact; Enumeration: an item's value or name;
  Boolean: true/false or 0/1; String: a str; Binary: bytes, or their hexadecimal text);
* it lies within the variable's ``min``/``max`` (taken from the variable or its declared type; inclusive,
  as FMI 2.0 defines them, unless the FMU's fmikit annotation declares an end open) and within its
  type's own range (an Int8 in [-128, 127], a Float32 within +-FLT_MAX, which it is rounded to); a float
  is finite.

Each violation is one :class:`~fmikit.master.errors.ConfigurationError` line naming instance, variable,
value and the allowed range in the toolkit's one format (:func:`fmikit.spec.out_of_range`), e.g.
``parameter controller.r2 = 2.5 is outside the allowed range (1.0, 2.0) (min/max of ProposedANFTSMC)``.
An FMU may allow less than its bounds say (a relation between parameters); it reports that itself when
it initializes.
"""
from __future__ import annotations

from typing import Callable, Mapping

from .. import types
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
    row = types.BY_NAME[var.type]
    typed = _coerce(var, row, value, label)
    items = _items(var) if var.type == "Enumeration" else ()
    if items and typed not in {int(i.value) for i in items}:
        raise ConfigurationError(f"{label} = {typed!r} is not an item of {var.declaredType.name} ("
                                 + ", ".join(f"{i.name}={i.value}" for i in items) + f") of {model_identifier}")
    if row.ordered:
        low, high, ends, which = _allowed(var, row, open_ends)
        if not (row.contains(typed) and in_range(typed, low, high, *ends)):
            allowed = range_text(low, high, *ends, kind=row.kind)
            unit = _unit(var) if row.is_float else None
            raise ConfigurationError(f"{out_of_range(label, typed, unit, allowed)} ({which} of {model_identifier})")
        return row.rounded(typed) if row.is_float else typed
    return typed


def _allowed(var, row, open_ends):
    """(lower, upper, open ends, what they are) of a value of ``var``: its min/max (of the variable or its
    declared type) within its type's own range (:attr:`fmikit.types.FmiType.bounds`: an Int8's [-128,
    127]; a Float64 only finite), the open ends where the bound is the declared one."""
    conv = float if row.is_float else int
    declared = [_bound(var, which, conv) for which in ("min", "max")]
    own = row.bounds
    low = own[0] if declared[0] is None else declared[0] if own[0] is None else max(declared[0], own[0])
    high = own[1] if declared[1] is None else declared[1] if own[1] is None else min(declared[1], own[1])
    ends = (open_ends[0] and low == declared[0], open_ends[1] and high == declared[1])
    said = {(True, True): "min/max", (True, False): "min", (False, True): "max"}.get(
        (declared[0] is not None, declared[1] is not None))
    by_type = f"{var.type} range" if (low is not None and low != declared[0]) or \
        (high is not None and high != declared[1]) else None
    which = " and ".join(w for w in (said, by_type) if w) or "finite Real"
    return low, high, ends, which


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


def _coerce(var, row, value, label):
    """``value`` in the variable's Python type (:meth:`fmikit.types.FmiType.convert`); an Enumeration also
    by its item's name, a Binary also as its hexadecimal text (the model description's form)."""
    if var.type == "Enumeration" and isinstance(value, str):
        items = {i.name: int(i.value) for i in _items(var)}
        if value in items:       # an item by its name
            return items[value]
    elif row.python is bytes and isinstance(value, str):
        try:
            return row.parse(value)
        except ValueError:
            pass
    typed = row.convert(value)
    if typed is None:
        raise ConfigurationError(f"{label}: value {value!r} is not a valid {var.type}")
    return typed
