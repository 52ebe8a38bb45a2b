"""Values at compile time and their C types: the one place that decides a C type or an integer's semantics.

* :class:`V`, a value as the compiler knows it (a number with its C expression, a tuple, an object of the
  model's classes, a compile-time constant, ...);
* the number kinds of compiled code (``C_TYPE``) and Python's rules for them: literals, conversions,
  truth, arithmetic, comparisons, all computed in Python's order through ``fmikit_pyfloat.h`` (CPython's
  special cases, its exceptions) and that header's error codes with their messages;
* how the value table (``v``: a double per variable, and beside it the texts, integer cells and bytes)
  holds each kind of the spec's variables (``TABLE_KINDS``, one row per type of :mod:`fmikit.types`).

Every integer of a model core is Python's int, whatever the FMI type of the variable it came from: the
compiled code holds it in ``INT_BITS`` bits and stops with an OverflowError where Python would grow it.
An integer result is checked against its variable's range by the native layer, not here: a value outside
it (an Int8 output of 200) stops the model with the spec's message, as the Python FMU's check does.
"""
from __future__ import annotations

import ast
import math
import types

from .. import types as _types
from .errors import Refused

#: the C type of each number kind of compiled code
C_TYPE = {"float": "double", "int": "long long", "bool": "int"}
#: the width of the compiled int, a long long: fmikit_pyfloat.h's fk_i* helpers check every int operation
#: for overflow (FK_INT_OVERFLOW), c_int every int constant
INT_BITS = 64
#: the ints a double holds exactly: a larger int mixed with a float is refused (a constant) or an
#: OverflowError (fk_itof, at run time)
FLOAT_EXACT_INT = 2 ** 53

def _table_kind(row):
    """(the kind of value the compiled code reads, the C expression reading value reference {vr}) of a
    variable of type-table row ``row``, where the native layer keeps it (:attr:`fmikit.types.FmiType.
    stored`). Every integer is Python's int, held as the compiled int: a UInt64 through fk_utoi (beyond
    2**63 - 1 an OverflowError, as every int beyond INT_BITS); a Float32 is the double of its float32
    value (computed in double as Python does; the layer rounds a Float32 result). A String or a Binary
    is the compile-time reference to its value (fmikit_text(v, vr), fmikit_copy_bytes)."""
    if row.stored == "text":
        return ("text", None)
    if row.stored == "bytes":
        return ("bytes", None)
    if row.stored == "cell":
        return ("int", "fk_utoi(fmikit_cell(v, {vr})->u, &{t})" if row.kind == "uint64" else "fmikit_cell(v, {vr})->i")
    if row.is_float:
        return ("float", "v[{vr}]")
    if row.python is bool:
        return ("bool", "(v[{vr}] != 0.0)")
    return ("int", f"(({C_TYPE['int']})v[{{vr}}])")


#: the value table's view of each kind of the spec's variables (_table_kind), one row per type
TABLE_KINDS = {row.kind: _table_kind(row) for row in _types.TYPES}


#: the errors raised inside fmikit_pyfloat.h, in the order of its codes: (enum name, an expression that
#: makes Python raise that error). Their messages are taken from the running interpreter (_probe), so the
#: generated C says what this Python says; None: a limit of compiled code (_OWN_ERRORS).
_PROBES = (
    ("FK_FDIV", "1.0 / 0.0"),
    ("FK_FFLOORDIV", "1.0 // 0.0"),
    ("FK_FMOD", "1.0 % 0.0"),
    ("FK_IDIV", "1 / 0"),
    ("FK_IFLOORDIV", "1 // 0"),
    ("FK_IMOD", "1 % 0"),
    ("FK_POW_ZERO_NEG", "0.0 ** -1.0"),
    ("FK_POW_OVERFLOW", "10.0 ** 400.0"),
    ("FK_POW_COMPLEX", None),
    ("FK_MATH_DOMAIN", "math.sqrt(-1.0)"),
    ("FK_MATH_RANGE", "math.exp(1000.0)"),
    ("FK_INT_NAN", "int(math.nan)"),
    ("FK_INT_INF", "int(math.inf)"),
    ("FK_INT_OVERFLOW", None),
    ("FK_INDEX", "[0.0][1]"),
    ("FK_BIG_INT_FLOAT", None),
)
#: errors where the compiled code stops and Python would not (a documented limit of the subset)
_OWN_ERRORS = {
    "FK_POW_COMPLEX": (ValueError, "a negative number raised to a fractional power: the result is complex "
                                   "(compiled models compute real numbers only)"),
    "FK_INT_OVERFLOW": (OverflowError, f"integer beyond {INT_BITS} bits (compiled models use {INT_BITS}-bit "
                                       "integers)"),
    "FK_BIG_INT_FLOAT": (OverflowError, "integer beyond 2**53 mixed with a float (compiled models refuse it)"),
}


def _probe(expr):
    try:
        eval(expr, {"math": math})
    except Exception as e:  # noqa: BLE001 - we want exactly what Python raises
        return type(e), str(e)
    raise AssertionError(f"{expr} did not raise")


def pyfloat_errors():
    """[(enum name, exception class, message)] of fmikit_pyfloat.h's error codes, in their order."""
    return [(name, *(_OWN_ERRORS[name] if expr is None else _probe(expr))) for name, expr in _PROBES]


# --------------------------------------------------------------------------------------------------------
# the value

class V:
    """A value at compile time.

    kind: 'float' 'int' 'bool' (c: a C expression; py: its value when a compile-time constant),
    'str' (py), 'text' (py: the value reference of the String parameter or input whose run-time text it
    is; read in C with fmikit_text(v, vr)), 'none', 'tuple' (items), 'array' (c: pointer to the first
    element; elem, length, mutable), 'obj' (c: pointer to the struct; cls), 'py' (any other compile-time
    Python object: module, class, function), 'method' (obj, func), 'closure' (func: the nested def's
    node; scope: the Function it is defined in), 'dict' (items: constant string key -> V).
    """

    __slots__ = ("kind", "c", "py", "items", "elem", "length", "mutable", "cls", "obj", "func", "scope")

    def __init__(self, kind, c=None, py=None, items=None, elem=None, length=None, mutable=False, cls=None,
                 obj=None, func=None, scope=None):
        self.kind, self.c, self.py, self.items = kind, c, py, items
        self.elem, self.length, self.mutable, self.cls = elem, length, mutable, cls
        self.obj, self.func, self.scope = obj, func, scope

    @property
    def is_num(self):
        return self.kind in C_TYPE

    @property
    def const(self):
        return self.kind in C_TYPE and self.py is not None

    def signature(self):
        """What a specialization of a function is compiled for: the kinds and compile-time parts."""
        if self.kind in C_TYPE:
            return (self.kind,)
        if self.kind in ("str", "text"):
            return (self.kind, self.py)
        if self.kind == "tuple":
            return ("tuple",) + tuple(i.signature() for i in self.items)
        if self.kind == "array":
            return ("array", self.elem, self.length, self.mutable)
        if self.kind == "obj":
            return ("obj", self.cls)
        if self.kind == "none":
            return ("none",)
        if self.kind == "closure":
            return ("closure", id(self.func))
        if self.kind == "dict":
            return ("dict",) + tuple((k, v.signature()) for k, v in self.items.items())
        return ("py", id(self.py))


def c_float(x):
    x = float(x)
    if math.isnan(x):
        return "NAN"
    if math.isinf(x):
        return "INFINITY" if x > 0 else "(-INFINITY)"
    r = repr(x)
    return f"({r})" if r.startswith("-") else r


def c_int(x):
    limit = 2 ** (INT_BITS - 1)    # -limit has no C literal
    if not -limit < x < limit:
        raise Refused(f"integer constant {x} beyond {INT_BITS} bits")
    return f"({x}LL)" if x < 0 else f"{x}LL"


def c_string(text):
    """The C string literal of ``text`` (UTF-8; escapes for everything outside printable ASCII)."""
    out = []
    for ch in text:
        if ch in '\\"':
            out.append("\\" + ch)
        elif ch == "\n":
            out.append("\\n")
        elif 32 <= ord(ch) < 127:
            out.append(ch)
        else:
            out.extend(f"\\{b:03o}" for b in ch.encode("utf-8"))
    return '"' + "".join(out) + '"'


def const_value(x):
    """A compile-time Python value as a V, or None when it has no compile-time form."""
    if isinstance(x, bool):
        return V("bool", "1" if x else "0", py=x)
    if isinstance(x, int):
        return V("int", c_int(x), py=x)
    if isinstance(x, float):
        return V("float", c_float(x), py=x)
    if isinstance(x, str):
        return V("str", py=x)
    if x is None:
        return V("none")
    if isinstance(x, tuple):
        items = [const_value(i) for i in x]
        if any(i is None for i in items):
            return None
        return V("tuple", items=items)
    if isinstance(x, (types.ModuleType, type, types.FunctionType, types.BuiltinFunctionType)):
        return V("py", py=x)
    if isinstance(x, (list, dict, set, bytearray)):
        return None     # mutable: not a constant
    return V("py", py=x)   # any other object: a compile-time constant (its attributes are read at compile time)


# --------------------------------------------------------------------------------------------------------
# the shape of values

def unpack(v, n):
    """The ``n`` items of a tuple or array ``v``."""
    if v.kind == "tuple":
        items = v.items
    elif v.kind == "array":
        items = [V(v.elem, f"{v.c}[{i}]") for i in range(v.length)]
    else:
        raise Refused(f"unpacking a {v.kind}")
    if len(items) != n:
        raise Refused(f"unpacking {len(items)} values into {n} targets")
    return items


def shape(v):
    """The template of a value held in C variables (a number, a tuple of them, a text, none)."""
    if v.kind in C_TYPE:
        return V(v.kind)
    if v.kind == "tuple":
        return V("tuple", items=[shape(i) for i in v.items])
    if v.kind == "none":
        return V("none")
    if v.kind == "text":   # a compile-time reference: the same variable on every path
        return v
    raise Refused(f"returning a {v.kind}")


def flat_values(v):
    """The C expressions of the numbers of ``v`` (a number or a tuple), in order."""
    if v.kind in C_TYPE:
        return [v.c]
    if v.kind == "text":
        return []
    if v.kind != "tuple":
        raise Refused(f"a {v.kind} inside a tuple value")
    return [c for it in v.items for c in flat_values(it)]


def kind_of(var, cname):
    """The number kind of the C variable ``cname`` among the items of tuple ``var``."""
    for it in var.items:
        if it.kind in C_TYPE and it.c == cname:
            return it.kind
        if it.kind == "tuple":
            k = kind_of(it, cname)
            if k:
                return k
    return None


def array_element(items):
    """The element kind of a list attribute holding ``items``: all floats or all ints (None: neither)."""
    kinds = {i.kind for i in items}
    if not items or kinds <= {"float"}:
        return "float"
    return "int" if kinds <= {"int"} else None


# --------------------------------------------------------------------------------------------------------
# Python's rules for numbers

_C_OPS = {ast.Add: "+", ast.Sub: "-", ast.Mult: "*"}
_C_CMP = {ast.Lt: "<", ast.LtE: "<=", ast.Gt: ">", ast.GtE: ">=", ast.Eq: "==", ast.NotEq: "!="}
_PY_OPS = {ast.Add: lambda a, b: a + b, ast.Sub: lambda a, b: a - b, ast.Mult: lambda a, b: a * b,
           ast.Div: lambda a, b: a / b, ast.FloorDiv: lambda a, b: a // b, ast.Mod: lambda a, b: a % b,
           ast.Pow: lambda a, b: a ** b}
PY_CMP = {ast.Lt: lambda a, b: a < b, ast.LtE: lambda a, b: a <= b, ast.Gt: lambda a, b: a > b,
          ast.GtE: lambda a, b: a >= b, ast.Eq: lambda a, b: a == b, ast.NotEq: lambda a, b: a != b}
#: fmikit_pyfloat.h's helpers of the operators that C's own would compute otherwise than Python
_FLOAT_HELPERS = {ast.Div: "fk_div", ast.FloorDiv: "fk_floordiv", ast.Mod: "fk_mod", ast.Pow: "fk_pow"}
_INT_HELPERS = {ast.Add: "fk_iadd", ast.Sub: "fk_isub", ast.Mult: "fk_imul", ast.FloorDiv: "fk_ifloordiv",
                ast.Mod: "fk_imod"}


def convert(fn, v, kind):
    """v as a value of kind 'float' or 'int' (Python's implicit conversions)."""
    if v.kind == kind:
        return v
    if kind == "float":
        if v.kind == "bool":
            return V("float", f"(({C_TYPE['float']}){v.c})", py=None if v.py is None else float(v.py))
        if v.kind == "int":
            if v.const:
                if abs(v.py) > FLOAT_EXACT_INT:
                    raise Refused(f"integer constant {v.py} beyond 2**53 mixed with a float")
                return V("float", c_float(float(v.py)), py=float(v.py))
            t = fn.new_tmp("float")
            fn.check(f"fk_itof({v.c}, &{t})")
            return V("float", t)
    if kind == "int" and v.kind == "bool":
        return V("int", f"(({C_TYPE['int']}){v.c})", py=None if v.py is None else int(v.py))
    raise Refused(f"a {v.kind} where a {kind} is needed")


def truth(v):
    """The truth value of ``v`` as a bool (a constant for the values known at compile time)."""
    if v.kind == "bool":
        return v
    if v.kind == "int":
        return V("bool", f"({v.c} != 0)", py=None if v.py is None else bool(v.py))
    if v.kind == "float":
        return V("bool", f"({v.c} != 0.0)", py=None if v.py is None else bool(v.py))
    if v.kind == "tuple":
        return const_value(bool(v.items))
    if v.kind == "array":
        return const_value(v.length > 0)
    if v.kind in ("none",):
        return const_value(False)
    if v.kind == "dict":
        return const_value(bool(v.items))
    if v.kind == "str":
        return const_value(bool(v.py))
    raise Refused(f"truth value of a {v.kind}")


def _folded(op, a, b):
    """``a op b`` of two constants computed by Python now, or None where the run-time code must raise
    as Python does (or the result has no compile-time form)."""
    try:
        r = _PY_OPS[op](a.py, b.py)
    except Exception:   # noqa: BLE001 - not folded: the run-time code raises as Python does
        return None
    return None if r is None or isinstance(r, complex) else const_value(r)


def arithmetic(fn, op, a, b):
    """``a op b`` of two numbers with Python's kinds: an int and a float give a float, ``/`` of ints is a
    float, ``int ** int`` an int for a constant exponent >= 0 (a float for a negative one); int
    operations are checked against INT_BITS."""
    if a.const and b.const:
        v = _folded(op, a, b)
        if v is not None:
            return v
    kind = "float" if "float" in (a.kind, b.kind) else "int"
    if op is ast.Div:
        if kind == "int":
            t = fn.new_tmp("float")
            fn.check(f"fk_idiv({convert(fn, a, 'int').c}, {convert(fn, b, 'int').c}, &{t})")
            return V("float", t)
        kind = "float"
    if op is ast.Pow and kind == "int":
        b = convert(fn, b, "int")
        if not b.const:
            raise Refused("int ** int with an exponent that is not a constant (the result's type depends "
                          "on its sign)")
        if b.py < 0:
            kind = "float"
        else:
            t = fn.new_tmp("int")
            fn.check(f"fk_ipow({convert(fn, a, 'int').c}, {b.c}, &{t})")
            return V("int", t)
    x, y = convert(fn, a, kind), convert(fn, b, kind)
    if kind == "float":
        if op in (ast.Add, ast.Sub, ast.Mult):
            return V("float", f"({x.c} {_C_OPS[op]} {y.c})")
        helper = _FLOAT_HELPERS.get(op)
        if helper is None:
            raise Refused(f"operator {op.__name__} on floats")
        t = fn.new_tmp("float")
        fn.check(f"{helper}({x.c}, {y.c}, &{t})")
        return V("float", t)
    helper = _INT_HELPERS.get(op)
    if helper is None:
        raise Refused(f"operator {op.__name__} on ints")
    t = fn.new_tmp("int")
    fn.check(f"{helper}({x.c}, {y.c}, &{t})")
    return V("int", t)


def unary(fn, op, v):
    """``-v``, ``+v`` (``~v`` of a constant) of a number: the negation of an int is checked."""
    if not v.is_num:
        raise Refused(f"unary {op.__name__} on a {v.kind}")
    if v.const:
        r = const_value(-v.py if op is ast.USub else (+v.py if op is ast.UAdd else ~v.py))
        if r is not None:
            return r
    if op is ast.UAdd:
        return convert(fn, v, "int") if v.kind == "bool" else v
    if op is ast.USub:
        if v.kind == "float":
            return V("float", f"(-{v.c})")
        t = fn.new_tmp("int")
        fn.check(f"fk_ineg({convert(fn, v, 'int').c}, &{t})")
        return V("int", t)
    raise Refused(f"unary {op.__name__}")


def compare_numbers(fn, op, a, b):
    """``a op b`` of two numbers: exact, as Python compares an int and a float."""
    if not (a.is_num and b.is_num):
        raise Refused(f"comparison of a {a.kind} and a {b.kind}")
    if a.const and b.const:
        return const_value(bool(PY_CMP[op](a.py, b.py)))
    kind = "float" if "float" in (a.kind, b.kind) else "int"
    x, y = convert(fn, a, kind), convert(fn, b, kind)
    return V("bool", f"({x.c} {_C_CMP[op]} {y.c})")


def printf(v, buffer):
    """(printf conversion, argument) writing the number ``v`` into a message as Python's str does; a float
    is written by fmikit_repr into ``buffer`` (32 chars)."""
    if v.kind == "float":
        return "%s", f"fmikit_repr({v.c}, {buffer})"
    if v.kind == "int":
        return "%lld", v.c
    return "%s", f'({v.c} ? "True" : "False")'


# --------------------------------------------------------------------------------------------------------
# the value table

def table_value(vr, var, guards=None):
    """The value of parameter or input ``var`` (value reference ``vr``) in the value table, as the
    compiled code sees it: float, int (an Integer, an Enumeration, an Int8 ... UInt64: Python's int), bool,
    or the reference to a String's text or a Binary's bytes (a 'text' V, elem 'string' or 'binary').
    A read that may fail (a UInt64 beyond the compiled int) is a C variable of its own: ``guards``
    (a list) gets (variable, check) for :func:`guard_reads`."""
    kind, read = TABLE_KINDS[var.kind]
    if kind in ("text", "bytes"):
        return V("text", py=vr, elem="string" if kind == "text" else "binary")
    if "{t}" in read:
        if guards is None:
            raise Refused(f"{var.causality} {var.name}: a {var.type.fmi3} read here")
        t = f"fk_read_{vr}"
        guards.append((t, f"if ((fk_e = {read.format(vr=vr, t=t)}) != 0) return fk_raise(err, fk_e);"))
        return V(kind, t)
    return V(kind, read.format(vr=vr))


def guard_reads(fn, guards, at):
    """The checked reads of ``guards`` (:func:`table_value`) that the lines of ``fn`` use, declared and
    checked before line ``at`` (an unused one is never read: Python would not fail on it either)."""
    import re
    used = [(t, check) for t, check in guards if any(re.search(rf"\b{t}\b", line) for line in fn.lines[at:])]
    for t, _check in used:
        fn.decls[t] = C_TYPE["int"]
    fn.lines[at:at] = ["    " + check for _t, check in used]


def table_inputs(first_vr, inputs, guards=None):
    """The inputs (value references from ``first_vr``) as ``evaluate`` and ``advance`` see them: the
    table's doubles as an array when every input is a float (indexable at run time), else a tuple of
    their values (unpacked, or indexed by a constant)."""
    if all(TABLE_KINDS[i.kind][0] == "float" for i in inputs):
        return V("array", f"(v + {first_vr})", elem="float", length=len(inputs), mutable=False)
    return V("tuple", items=[table_value(first_vr + k, i, guards) for k, i in enumerate(inputs)])


def table_number(fn, v, var):
    """The C double the value table holds for the number ``v`` computed for ``var``: a float variable's
    is the float of it (Python's conversion); another kind's the number itself (the layer checks it against
    its variable's range, 32 bits for an Integer, and an Enumeration's items)."""
    if TABLE_KINDS[var.kind][0] != "float" and v.kind in ("int", "bool"):
        return f"(double){v.c}"
    return convert(fn, v, "float").c


def store_result(fn, vr, v, var, what):
    """The C statement writing the value ``v`` computed for variable ``var`` (value reference ``vr``) into
    the table, as the Python FMU's check takes it: a String or a Binary is the value of a String or Binary
    parameter or input passed on; a number goes to its variable's storage (an Int8 ... UInt64 takes an int
    only: Python's check refuses a float or a bool for it, a TypeError; a Boolean or a float a bool too)."""
    row = var.type
    label = f"{what}: {var.causality} {var.name} ({_types.article(row.fmi3)})"
    if row.stored in ("text", "bytes"):
        want = "string" if row.stored == "text" else "binary"
        if v.kind != "text" or v.elem != want:
            given = f"the {'text' if v.elem == 'string' else 'bytes'} of a {v.elem.capitalize()}" \
                if v.kind == "text" else f"a {v.kind}"
            raise Refused(f"{label} gets {given}: a {row.fmi3} result must be the value of a {row.fmi3} "
                          "parameter or input")
        return f"fmikit_copy_{'text' if want == 'string' else 'bytes'}(v, {vr}, {v.py});"
    if not v.is_num:
        raise Refused(f"{label} gets a {v.kind}")
    if v.kind == "bool" and row.python is not bool:
        raise Refused(f"{label} gets a bool: the Python FMU refuses a bool for {_types.article(row.name)} "
                      "(TypeError)")
    if row.stored == "cell":
        if v.kind != "int":
            raise Refused(f"{label} gets a {v.kind}: compiled models write an int to {_types.article(row.fmi3)} "
                          "(int(x) makes one)")
        return f"fmikit_cell(v, {vr})->i = {v.c};"
    return f"v[{vr}] = {table_number(fn, v, var)};"
