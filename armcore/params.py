"""Parameter specifications: one table per model, used for validation and
for the FMU model descriptions (description, unit, min/max, start)."""

import math


class ParameterError(ValueError):
    """A parameter value outside its allowed range (names variable, value, range)."""


class Param:
    """One scalar parameter.

    ``lower``/``upper`` are bounds (None = unbounded); ``lower_open``/``upper_open``
    make them strict. ``kind`` is "real" or "bool".
    """

    __slots__ = ("name", "default", "unit", "description", "lower", "upper",
                 "lower_open", "upper_open", "kind")

    def __init__(self, name, default, unit, description, lower=None, upper=None,
                 lower_open=False, upper_open=False, kind="real"):
        self.name = name
        self.default = default
        self.unit = unit
        self.description = description
        self.lower = lower
        self.upper = upper
        self.lower_open = lower_open
        self.upper_open = upper_open
        self.kind = kind

    def range_text(self):
        if self.kind == "bool":
            return "true or false"
        lo = "-inf" if self.lower is None else repr(float(self.lower))
        hi = "+inf" if self.upper is None else repr(float(self.upper))
        left = "(" if (self.lower is None or self.lower_open) else "["
        right = ")" if (self.upper is None or self.upper_open) else "]"
        return f"{left}{lo}, {hi}{right}"

    def check(self, value, owner=""):
        """Return ``value`` as float (or bool); raise ParameterError if not allowed."""
        label = f"{owner}{self.name}"
        if self.kind == "bool":
            if isinstance(value, bool) or value in (0, 1):
                return bool(value)
            raise ParameterError(f"{label} = {value!r} is not allowed: must be true or false")
        try:
            x = float(value)
        except (TypeError, ValueError):
            raise ParameterError(f"{label} = {value!r} is not a number; allowed range {self.range_text()}") from None
        ok = math.isfinite(x)
        if ok and self.lower is not None:
            ok = x > self.lower if self.lower_open else x >= self.lower
        if ok and self.upper is not None:
            ok = x < self.upper if self.upper_open else x <= self.upper
        if not ok:
            unit = "" if self.unit in ("1", "") else f" {self.unit}"
            raise ParameterError(
                f"{label} = {value!r}{unit} is outside the allowed range {self.range_text()}")
        return x


def positive(name, default, unit, description):
    return Param(name, default, unit, description, lower=0.0, lower_open=True)


def nonnegative(name, default, unit, description):
    return Param(name, default, unit, description, lower=0.0)


def free(name, default, unit, description):
    return Param(name, default, unit, description)


def validated(spec, values, owner=""):
    """Check a mapping of values against a spec tuple, filling defaults.

    Returns a dict name -> checked value. Unknown names raise ParameterError.
    """
    names = {p.name for p in spec}
    for key in values:
        if key not in names:
            raise ParameterError(f"unknown parameter {owner}{key!r}; known: {', '.join(sorted(names))}")
    out = {}
    for p in spec:
        out[p.name] = p.check(values.get(p.name, p.default), owner)
    return out


# For fmikit.native.compiler: ``validated`` checks the values of its argument ``values`` against the spec's
# bounds and returns them; the native layer makes the same check, with the same message, from the FMU's
# variable table (the spec's bounds), so the compiled model uses ``values`` as they are.
validated.fmikit_checks_parameters = "values"
