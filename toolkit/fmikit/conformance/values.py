"""The suite's values, drawn from the FMU's declarations and fmikit's type table (:mod:`fmikit.types`).

A :class:`Port` is one variable the suite drives: its row of the type table, its number of values (an array
is set and read whole), its bounds (its own ``min``/``max``, else its declared type's; an Enumeration's are its
items) and its parsed start value (an FMI 3.0 array's start is one space-separated list). A value drawn as
valid respects all of them; :func:`invalid_values` lists the values outside them (NaN and the infinities for
floats, numbers just and far outside each bound, within the type's own range).
"""
from __future__ import annotations

import math

from .. import binding, types

#: a float input or parameter without bounds is driven within start +- SPREAD * max(1, |start|)
SPREAD = 0.5
#: an integer without bounds is driven within start +- INTEGER_SPREAD
INTEGER_SPREAD = 10


class Port:
    """One variable the suite reads or sets."""

    __slots__ = ("v", "name", "row", "size", "lo", "hi", "items", "start", "causality", "variability", "array")

    def __init__(self, v, row, size):
        self.v, self.name, self.row, self.size = v, v.name, row, size
        self.causality, self.variability = v.causality, v.variability
        self.array = bool(getattr(v, "dimensions", None))
        self.items = None
        if row.kind == "enumeration":
            items = getattr(v.declaredType, "items", None) or ()
            self.items = tuple(sorted(int(i.value) for i in items)) or None
        self.lo, self.hi = self._bound("min"), self._bound("max")
        self.start = _parse_start(self)

    def _bound(self, which):
        x = getattr(self.v, which, None)
        if x is None and self.v.declaredType is not None:
            x = getattr(self.v.declaredType, which, None)
        if x is None and self.items:
            x = self.items[0] if which == "min" else self.items[-1]
        if x is None or not self.row.ordered:
            return None
        return float(x) if self.row.is_float else int(x)

    @property
    def is_float(self):
        return self.row.is_float

    def __repr__(self):
        return f"Port({self.name}: {self.v.type}{f'[{self.size}]' if self.array else ''})"


def _parse_start(port):
    """The start value as Python values (a list for an array; None when the variable declares none)."""
    text = port.v.start
    if text is None:
        return None
    if isinstance(text, (list, tuple)):
        parts = [str(x) for x in text]
    elif port.array or (isinstance(text, str) and port.row.python in (float, int) and len(text.split()) > 1):
        parts = str(text).split()
    else:
        parts = [text]
    values = [port.row.parse(p) if isinstance(p, str) else p for p in parts]
    outside = next((x for x in values if port.row.python is int and not port.row.contains(x)), None)
    if outside is not None:     # the values drawn around it would be no values of the type either
        raise ValueError(f"variable '{port.name}': start {outside} is outside {port.row.name}'s range "
                         f"[{port.row.lo}, {port.row.hi}]")
    if port.array:
        if len(values) == 1:
            values = values * port.size
        if len(values) != port.size:
            raise ValueError(f"variable '{port.name}': {len(values)} start values for {port.size} elements")
        return values
    return values[0]


def ports_of(md, version):
    """({name: Port} of every variable fmikit can drive, {name: why another is not driven})."""
    ports, undriven = {}, {}
    for v in md.modelVariables:
        row = types.of_variable(version, v.type)
        if row is None:
            undriven[v.name] = types.UNSUPPORTED_FMI3.get(v.type) or f"type {v.type} is not an FMI {version}.0 type"
            continue
        if binding.variable_kind(md, v) is None:
            undriven[v.name] = f"fmikit's binding does not read or set {v.type} variables yet"
            continue
        try:
            size = binding.size_of(v)
            ports[v.name] = Port(v, row, size)
        except (ValueError, TypeError) as e:
            undriven[v.name] = str(e)
    return ports, undriven


# ------------------------------------------------------------------------------------------------------
# values within the contract

def _scalar_start(port):
    s = port.start[0] if isinstance(port.start, list) else port.start
    if s is not None:
        return s
    if port.items:
        return port.items[0]
    return port.row.start if port.row.start is not None else 0


def _clamp(port, x):
    if port.lo is not None:
        x = max(port.lo, x)
    if port.hi is not None:
        x = min(port.hi, x)
    return x


def _valid_scalar(port, rng):
    row = port.row
    if port.items:
        return rng.choice(port.items)
    if row.python is float:
        if port.lo is not None and port.hi is not None:
            return row.rounded(port.lo + (port.hi - port.lo) * rng.random())
        s = float(_scalar_start(port))
        return row.rounded(_clamp(port, s + rng.uniform(-SPREAD, SPREAD) * max(1.0, abs(s))))
    if row.python is int:
        s = int(_scalar_start(port))
        lo = port.lo if port.lo is not None else max(row.lo, s - INTEGER_SPREAD)
        hi = port.hi if port.hi is not None else min(row.hi, s + INTEGER_SPREAD)
        return rng.randint(max(lo, row.lo), min(hi, row.hi))
    return row.sample(rng)


def valid_value(port, rng):
    """A value the declarations allow (a list of ``size`` values for an array)."""
    if port.array:
        return [_valid_scalar(port, rng) for _ in range(port.size)]
    return _valid_scalar(port, rng)


def start_value(port):
    """The start value, or a valid default when the variable declares none."""
    if port.start is not None:
        return port.start
    s = _scalar_start(port)
    return [s] * port.size if port.array else s


def _other_scalar(port, x):
    row = port.row
    if port.items:
        others = [i for i in port.items if i != x]
        return others[0] if others else None
    if row.python is bool:
        return not x
    if row.python is str:
        return x + "_" if x is not None else "x"
    if row.python is bytes:
        return bytes(x or b"") + b"\x01"
    if row.python is int:
        for y in (x + 1, x - 1):
            if valid_scalar(port, y):
                return y
        return None
    s = float(x)
    for y in (s * 1.05 if s else 0.05, s * 0.95 if s else -0.05):
        y = row.rounded(y)
        if y != s and valid_scalar(port, y):
            return y
    if port.lo is not None and port.hi is not None and port.lo < port.hi:
        return row.rounded((port.lo + port.hi) / 2) if s != (port.lo + port.hi) / 2 else port.lo
    return None


def other_value(port, x):
    """Another valid value than ``x`` (an array: its first element changed); None when there is none."""
    if port.array:
        y = _other_scalar(port, x[0])
        return None if y is None else [y] + list(x[1:])
    return _other_scalar(port, x)


def nondefault_value(port):
    """A valid value other than the start value (None: none found)."""
    return other_value(port, start_value(port))


def valid_scalar(port, x):
    """``x`` is a value the declarations allow for one element of ``port``."""
    row = port.row
    if port.items:
        return x in port.items
    if row.python is float:
        return math.isfinite(x) and (port.lo is None or x >= port.lo) and (port.hi is None or x <= port.hi)
    if row.python is int:
        return (row.lo <= x <= row.hi and (port.lo is None or x >= port.lo) and (port.hi is None or x <= port.hi))
    return True


def is_valid(port, x):
    return all(valid_scalar(port, y) for y in x) if port.array else valid_scalar(port, x)


def extreme_values(port):
    """Valid values at the edges: the bounds, else large magnitudes (floats +-1e9 and 1e300, integers the
    type's range)."""
    row = port.row
    if port.items or row.python not in (float, int):
        return []
    if row.python is float:
        big = (1e9, -1e9, 1e300) if row.bits == 64 else (1e9, -1e9, 1e30)
        xs = [x for x in big if valid_scalar(port, x)]
        xs += [b for b in (port.lo, port.hi) if b is not None]
    else:
        xs = [port.lo if port.lo is not None else row.lo, port.hi if port.hi is not None else row.hi]
    out = []
    for x in xs:
        value = [x] + list(start_value(port)[1:]) if port.array else x
        if value not in out:
            out.append(value)
    return out


# ------------------------------------------------------------------------------------------------------
# values outside the contract

def invalid_scalars(port):
    """One element's values outside the declarations: NaN and the infinities (floats), and numbers just and
    far outside each bound (integers: within the type's range)."""
    row = port.row
    if row.python is float:
        out = [math.nan, math.inf, -math.inf]
        if port.lo is not None:
            out += [row.rounded(port.lo - max(1.0, abs(port.lo))), row.rounded(port.lo - 1e6 * max(1.0, abs(port.lo)))]
        if port.hi is not None:
            out += [row.rounded(port.hi + max(1.0, abs(port.hi))), row.rounded(port.hi + 1e6 * max(1.0, abs(port.hi)))]
        return out
    if row.python is int and (port.lo is not None or port.hi is not None):
        lo, hi = row.lo, row.hi
        if row.kind == "enumeration":        # an enumeration's values stay within 32 bits (types.py)
            lo, hi = -(1 << 31), (1 << 31) - 1
        out = [x for x in ((port.lo - 1, port.lo - 1000) if port.lo is not None else ()) if x >= lo]
        out += [x for x in ((port.hi + 1, port.hi + 1000) if port.hi is not None else ()) if x <= hi]
        return [x for x in out if not valid_scalar(port, x)]
    return []


def invalid_values(port):
    """Whole values of ``port`` outside the declarations (an array: its start with the first element out)."""
    if port.array:
        rest = list(start_value(port)[1:])
        return [[x] + rest for x in invalid_scalars(port)]
    return invalid_scalars(port)


def violated_bound(port, x):
    """The bound a finite invalid element ``x`` violates (None for NaN, the infinities, non-items)."""
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if port.lo is not None and x < port.lo:
        return port.lo
    if port.hi is not None and x > port.hi:
        return port.hi
    return None


def finite(values):
    """Every float among ``values`` (scalars or lists) is finite."""
    for x in values:
        if isinstance(x, list):
            if not finite(x):
                return False
        elif isinstance(x, float) and not math.isfinite(x):
            return False
    return True


def same(a, b):
    """Equal values, NaN equal to NaN (element by element for lists)."""
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b))
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return a == b


def spellings(x):
    """Ways a message may write the value ``x`` (repr, %g, NaN and infinity spellings)."""
    if isinstance(x, list):
        x = x[0]
    if isinstance(x, bool) or not isinstance(x, (int, float)):
        return (str(x),)
    if isinstance(x, int):
        return (str(x),)
    if math.isnan(x):
        return ("nan", "NaN")
    if math.isinf(x):
        return ("inf", "Inf", "Infinity") if x > 0 else ("-inf", "-Inf", "-Infinity")
    return (repr(x), f"{x:g}", str(x))
