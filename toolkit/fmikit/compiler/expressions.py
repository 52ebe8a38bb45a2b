"""Expressions: names, constants, displays, attributes, subscripts, f-strings, dict displays and
comprehensions over compile-time values.

Each ``e_<ast class>`` compiles one kind of node to a :class:`~.values.V` (emitting the C statements the
value needs first); operators are :class:`~.operators.Operators`', calls :class:`~.calls.Calls`'.
Operands are evaluated left to right, as Python does (``stable``).
"""
from __future__ import annotations

import ast
import builtins
import types

from .errors import Refused, outside_subset
from .sources import class_member
from .values import C_TYPE, V, const_value, truth, unpack


class Expressions:
    """The expression compiler (a part of ModelCompiler: uses its ``class_info``)."""

    def expr(self, fn, e):
        m = getattr(self, "e_" + type(e).__name__, None)
        if m is None:
            raise outside_subset(e, "expression")
        return m(fn, e)

    def e_Constant(self, fn, e):
        v = const_value(e.value)
        if v is None:
            raise Refused(f"constant {e.value!r}")
        return v

    def e_Name(self, fn, e):
        if e.id in fn.vars:
            return fn.vars[e.id]
        return self.lookup(fn, e.id, e)

    def lookup(self, fn, name, node):
        if name in fn.vars:
            return fn.vars[name]
        if name in fn.locals:
            raise Refused(f"variable {name} read before it is assigned")
        if name in fn.closure_consts:
            obj = fn.closure_consts[name]
        elif name in fn.globals:
            obj = fn.globals[name]
        elif hasattr(builtins, name):
            obj = getattr(builtins, name)
        else:
            raise Refused(f"name {name} is not defined")
        v = const_value(obj)
        if v is None:
            raise Refused(f"module-level {type(obj).__name__} {name} (only numbers, strings, tuples, functions, "
                          "classes and modules are constants)")
        return v

    def stable(self, fn, v):
        """``v`` read now: a number read from memory (an attribute, a list item) is copied to a temporary,
        so that a call compiled later in the same expression cannot change it before it is used (Python
        evaluates operands left to right)."""
        if v.kind in C_TYPE and not v.const and ("->" in v.c or "[" in v.c):
            t = fn.new_tmp(v.kind)
            fn.emit(f"{t} = {v.c};")
            return V(v.kind, t)
        if v.kind == "tuple":
            return V("tuple", items=[self.stable(fn, i) for i in v.items])
        return v

    def items_of(self, fn, nodes):
        """The values of the items of a display or of a call's positional arguments, ``*t`` unpacked."""
        items = []
        for el in nodes:
            if isinstance(el, ast.Starred):
                v = self.expr(fn, el.value)
                items += [self.stable(fn, i) for i in
                          unpack(v, v.length if v.kind == "array" else len(v.items or ()))]
            else:
                items.append(self.stable(fn, self.expr(fn, el)))
        return items

    def e_Tuple(self, fn, e):
        return V("tuple", items=self.items_of(fn, e.elts))

    e_List = e_Tuple

    # -- attributes and subscripts ----------------------------------------------------------------------
    def e_Attribute(self, fn, e):
        base = self.expr(fn, e.value)
        attr = e.attr
        if base.kind == "obj":
            return self.object_attribute(base, attr)
        if base.kind == "py":
            if not hasattr(base.py, attr):
                raise Refused(f"{getattr(base.py, '__name__', base.py)} has no attribute {attr}")
            obj = getattr(base.py, attr)
            v = const_value(obj)
            if v is None:
                raise Refused(f"attribute {attr} of type {type(obj).__name__}")
            return v
        raise Refused(f"attribute {attr} of a {base.kind}")

    def object_attribute(self, base, attr):
        """``base.attr`` of an object of the model's classes: a field of its struct, else a method or a
        constant of its class."""
        field = self.class_info(base.cls).fields.get(attr)
        if field is not None:
            if field.kind in C_TYPE:
                return V(field.kind, f"{base.c}->{attr}")
            if field.kind == "array":
                return V("array", f"{base.c}->{attr}", elem=field.elem, length=field.length, mutable=True)
            if field.kind == "obj":
                return V("obj", f"(&{base.c}->{attr})", cls=field.cls)
            if field.kind == "text":
                return field
            if field.kind == "dict":
                return V("dict", items={k: f if f.kind == "text" else V(f.kind, f"{base.c}->{f.c}")
                                        for k, f in field.items.items()})
        found, obj = class_member(base.cls, attr)
        if not found:
            raise Refused(f"attribute {attr} read before it is assigned")
        if isinstance(obj, types.FunctionType):
            return V("method", obj=base, func=obj)
        if isinstance(obj, (staticmethod, classmethod, property)):
            raise Refused(f"{type(obj).__name__} {attr}")
        v = const_value(obj)
        if v is None:
            raise Refused(f"class attribute {attr} of type {type(obj).__name__}")
        return v

    def index(self, fn, base, node):
        """C index expression (checked) into ``base`` for the subscript ``node``."""
        if isinstance(node, ast.Slice):
            raise Refused("a slice")
        i = self.expr(fn, node)
        n = base.length if base.kind == "array" else len(base.items or ())
        if i.kind not in ("int", "bool"):
            raise Refused(f"an index of type {i.kind}")
        if i.const:
            k = int(i.py)
            if not -n <= k < n:
                raise Refused(f"index {k} out of range of a sequence of {n}")
            return str(k + n if k < 0 else k)
        if base.kind != "array" and len({it.kind for it in base.items}) != 1 or \
                base.kind == "tuple" and base.items[0].kind not in C_TYPE:
            raise Refused("a run-time index into a tuple of mixed items")
        t = fn.new_tmp("int")
        fn.emit(f"{t} = {i.c};")
        if n == 0:     # every index is out of range of an empty list
            fn.emit("return fk_raise(err, FK_INDEX);")
            return t
        fn.emit(f"if ({t} < 0) {t} += {n};")
        fn.emit(f"if ({t} < 0 || {t} >= {n}) return fk_raise(err, FK_INDEX);")
        return t

    def subscript_value(self, fn, base, idx):
        if base.kind == "tuple":
            if idx.isdigit():
                return base.items[int(idx)]
            kind = base.items[0].kind
            items = ", ".join(it.c for it in base.items)
            return V(kind, f"((const {C_TYPE[kind]}[]){{{items}}})[{idx}]")
        return V(base.elem, f"{base.c}[{idx}]")

    def e_Subscript(self, fn, e):
        base = self.expr(fn, e.value)
        if base.kind == "dict":
            key = self.expr(fn, e.slice)
            if key.kind != "str" or key.py not in base.items:
                raise Refused("a dict subscript that is not a constant key of the dict")
            return base.items[key.py]
        if base.kind == "str":
            return self.string_subscript(fn, base, e.slice)
        if base.kind not in ("tuple", "array"):
            raise Refused(f"subscript of a {base.kind}")
        return self.subscript_value(fn, base, self.index(fn, base, e.slice))

    def string_subscript(self, fn, base, node):
        """``s[i]``, ``s[a:b:c]`` of a compile-time string, its index or bounds known at compile time."""
        if isinstance(node, ast.Slice):
            parts = [None if x is None else self.expr(fn, x) for x in (node.lower, node.upper, node.step)]
            if any(p is not None and not (p.kind == "int" and p.const) for p in parts):
                raise Refused("a string slice with bounds not known at compile time")
            return V("str", py=base.py[slice(*[None if p is None else p.py for p in parts])])
        i = self.expr(fn, node)
        if not (i.kind == "int" and i.const):
            raise Refused("a string index not known at compile time")
        return V("str", py=base.py[i.py])

    # -- strings ----------------------------------------------------------------------------------------
    def e_JoinedStr(self, fn, e):
        parts = self.message_parts(fn, e)
        if all(isinstance(p, str) for p in parts):
            return V("str", py="".join(parts))
        raise Refused("an f-string outside a raise")

    def message_parts(self, fn, node):
        """The parts of an exception message: str (fixed text) or V (a number written at run time)."""
        if isinstance(node, ast.JoinedStr):
            return [self.f_string_part(fn, piece) for piece in node.values]
        v = self.expr(fn, node)
        if v.kind == "str":
            return [v.py]
        if v.kind in C_TYPE:
            return [v]
        raise Refused("an exception message that is not a string")

    def f_string_part(self, fn, piece):
        """One piece of an f-string: its text when known at compile time, else the number it writes."""
        if isinstance(piece, ast.Constant):
            return piece.value
        if piece.format_spec is not None:
            raise Refused("a format specification in an f-string")
        v = self.expr(fn, piece.value)
        conv = piece.conversion
        if v.kind == "str":
            return repr(v.py) if conv == ord("r") else v.py
        if v.const or v.kind in ("none",):
            py = None if v.kind == "none" else v.py
            return repr(py) if conv == ord("r") else str(py)
        if v.kind in C_TYPE and conv in (-1, ord("r"), ord("s")):
            return v
        raise Refused(f"a {v.kind} in an f-string")

    # -- dicts (compile-time: constant string keys) -----------------------------------------------------
    def e_Dict(self, fn, e):
        items = {}
        for k, v in zip(e.keys, e.values):
            if k is None:
                d = self.expr(fn, v)
                if d.kind != "dict":
                    raise Refused("** of something other than a dict")
                items.update(d.items)
                continue
            key = self.expr(fn, k)
            if key.kind != "str":
                raise Refused("a dict key that is not a constant string")
            items[key.py] = self.expr(fn, v)
        return V("dict", items=items)

    def e_DictComp(self, fn, e):
        """``{k: v for target in SEQUENCE if CONDITION}`` over a compile-time sequence (a tuple, a dict's
        items): unrolled; every key and condition must be known at compile time."""
        if len(e.generators) != 1 or e.generators[0].is_async:
            raise Refused("a dict comprehension with more than one for")
        gen = e.generators[0]
        seq = self.expr(fn, gen.iter)
        if seq.kind != "tuple":
            raise Refused(f"a dict comprehension over a {seq.kind}")
        saved = dict(fn.vars)
        items = {}
        try:
            for item in seq.items:
                self.bind_alias(fn, gen.target, item)
                if not all(self._compile_time_truth(fn, c) for c in gen.ifs):
                    continue
                key = self.expr(fn, e.key)
                if key.kind != "str":
                    raise Refused("a dict comprehension key that is not a constant string")
                items[key.py] = self.expr(fn, e.value)
        finally:
            fn.vars = saved
        return V("dict", items=items)

    def _compile_time_truth(self, fn, node):
        t = truth(self.expr(fn, node))
        if not t.const:
            raise Refused("a comprehension condition not known at compile time")
        return t.py

    def bind_alias(self, fn, target, v):
        if isinstance(target, ast.Name):
            fn.vars[target.id] = v
        elif isinstance(target, (ast.Tuple, ast.List)):
            for t, it in zip(target.elts, unpack(v, len(target.elts))):
                self.bind_alias(fn, t, it)
        else:
            raise Refused("a comprehension target other than names")
