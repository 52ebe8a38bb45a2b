"""The built-in functions of the subset: ``abs min max float int bool len`` and ``math.sqrt sin cos exp
fabs copysign floor ceil trunc isfinite isnan isinf``, each compiled from its arguments' values (already
evaluated, left to right) with CPython's results and exceptions (fmikit_pyfloat.h).

``BUILTINS`` maps each Python function to its compiler ``f(fn, args) -> V``.
"""
from __future__ import annotations

import math

from .errors import Refused
from .values import V, const_value, convert, truth


def _one_float(fn, args, name):
    if len(args) != 1 or not args[0].is_num:
        raise Refused(f"{name}() of these arguments")
    return convert(fn, args[0], "float")


def _float(fn, args):
    return _one_float(fn, args, "float")


def _int(fn, args):
    if len(args) != 1 or not args[0].is_num:
        raise Refused("int() of these arguments")
    v = args[0]
    if v.kind in ("int", "bool"):
        return convert(fn, v, "int")
    t = fn.new_tmp("int")
    fn.check(f"fk_ftoi({v.c}, &{t})")
    return V("int", t)


def _bool(fn, args):
    if len(args) != 1:
        raise Refused("bool() of these arguments")
    return truth(args[0])


def _len(fn, args):
    if len(args) != 1 or args[0].kind not in ("tuple", "array", "str"):
        raise Refused("len() of these arguments")
    v = args[0]
    return const_value(v.length if v.kind == "array" else len(v.items if v.kind == "tuple" else v.py))


def _abs(fn, args):
    if len(args) != 1 or not args[0].is_num:
        raise Refused("abs() of these arguments")
    v = args[0]
    if v.kind == "float":
        return V("float", f"fabs({v.c})")
    t = fn.new_tmp("int")
    fn.check(f"fk_iabs({convert(fn, v, 'int').c}, &{t})")
    return V("int", t)


def _minmax(fn, args, which):
    if len(args) == 1 and args[0].kind == "tuple":
        args = args[0].items
    if len(args) < 2 or not all(a.is_num for a in args):
        raise Refused(f"{which}() of these arguments")
    kinds = {a.kind for a in args}
    if len(kinds) > 1:
        raise Refused(f"{which}() of mixed {', '.join(sorted(kinds))} (the result's type depends on the values)")
    kind = kinds.pop()
    prefix = "fk_f" if kind == "float" else "fk_i"
    acc = args[0]
    for b in args[1:]:
        t = fn.new_tmp(kind)
        fn.emit(f"{t} = {prefix}{which}2({acc.c}, {b.c});")
        acc = V(kind, t)
    return acc


def _math_1(name):
    """math.<name> of one float, through fmikit_pyfloat.h's fk_<name> (math domain / range errors)."""
    def compile_call(fn, args):
        x = _one_float(fn, args, "math." + name)
        t = fn.new_tmp("float")
        fn.check(f"fk_{name}({x.c}, &{t})")
        return V("float", t)
    return compile_call


def _fabs(fn, args):
    return V("float", f"fabs({_one_float(fn, args, 'math.fabs').c})")


def _copysign(fn, args):
    if len(args) != 2 or not all(a.is_num for a in args):
        raise Refused("math.copysign() of these arguments")
    x, y = (convert(fn, a, "float") for a in args)
    return V("float", f"copysign({x.c}, {y.c})")


def _to_int(name, helper):
    """math.<name>: an int from a float through ``helper`` (NaN, inf: Python's ValueError, OverflowError)."""
    def compile_call(fn, args):
        if len(args) != 1 or not args[0].is_num:
            raise Refused(f"math.{name}() of these arguments")
        v = args[0]
        if v.kind != "float":
            return convert(fn, v, "int")
        t = fn.new_tmp("int")
        fn.check(f"{helper}({v.c}, &{t})")
        return V("int", t)
    return compile_call


def _predicate(name):
    """math.<name> (isfinite, isnan, isinf) of a float; an int or a bool is finite (a constant)."""
    def compile_call(fn, args):
        if len(args) != 1 or not args[0].is_num:
            raise Refused(f"math.{name}() of these arguments")
        v = args[0]
        if v.kind != "float":
            return const_value(name == "isfinite")
        return V("bool", f"fk_{name}({v.c})")
    return compile_call


BUILTINS = {
    float: _float, int: _int, bool: _bool, len: _len, abs: _abs,
    min: lambda fn, args: _minmax(fn, args, "min"), max: lambda fn, args: _minmax(fn, args, "max"),
    math.sqrt: _math_1("sqrt"), math.sin: _math_1("sin"), math.cos: _math_1("cos"), math.exp: _math_1("exp"),
    math.fabs: _fabs, math.copysign: _copysign,
    math.ceil: _to_int("ceil", "fk_ceil"), math.floor: _to_int("floor", "fk_floor"),
    math.trunc: _to_int("trunc", "fk_ftoi"),
    math.isfinite: _predicate("isfinite"), math.isnan: _predicate("isnan"), math.isinf: _predicate("isinf"),
}
