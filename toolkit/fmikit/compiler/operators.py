"""Operators: ``+ - * / // % **``, unary ``- + not``, comparisons (chained too), ``and``/``or`` and
conditional expressions. What they compute on numbers is Python's rule (:mod:`.values`); here is the
order of evaluation and what they do with compile-time values (strings, tuples, None, a String
variable's text).
"""
from __future__ import annotations

import ast

from .cfunction import cond
from .errors import Refused
from .sources import may_call
from .values import C_TYPE, PY_CMP, V, arithmetic, c_string, compare_numbers, const_value, truth, unary

_OP_NAMES = {ast.Lt: "<", ast.LtE: "<=", ast.Gt: ">", ast.GtE: ">=", ast.In: "in", ast.NotIn: "not in",
             ast.Is: "is", ast.IsNot: "is not"}


class Operators:
    """The operator compiler (a part of ModelCompiler: uses ``expr`` and ``stable`` of Expressions)."""

    # -- operators --------------------------------------------------------------------------------------
    def e_BinOp(self, fn, e):
        left = self.expr(fn, e.left)
        if may_call(e.right):
            left = self.stable(fn, left)
        return self.binop(fn, type(e.op), left, self.expr(fn, e.right), e)

    def binop(self, fn, op, a, b, node):
        if a.kind == "str" and b.kind == "str" and op is ast.Add:
            return V("str", py=a.py + b.py)
        if a.kind == "tuple" and b.kind == "tuple" and op is ast.Add:
            return V("tuple", items=a.items + b.items)
        if (a.kind in ("tuple",) and b.kind == "int" and b.const) and op is ast.Mult:
            return V("tuple", items=a.items * max(0, b.py))
        if not (a.is_num and b.is_num):
            raise Refused(f"operator {op.__name__} on {a.kind} and {b.kind}")
        return arithmetic(fn, op, a, b)

    def e_UnaryOp(self, fn, e):
        v = self.expr(fn, e.operand)
        op = type(e.op)
        if op is ast.Not:
            t = truth(v)
            return V("bool", f"(!{t.c})", py=None if t.py is None else (not t.py))
        return unary(fn, op, v)

    def e_BoolOp(self, fn, e):
        """``a and b``, ``a or b``: a compile-time first operand folds as in Python; else both operands
        must be numbers of one kind (the result's type would depend on the values)."""
        is_and = isinstance(e.op, ast.And)
        values = list(e.values)
        first = self.expr(fn, values[0])
        if len(values) == 1:
            return first
        rest = ast.BoolOp(op=e.op, values=values[1:], lineno=e.lineno) if len(values) > 2 else values[1]
        t0 = truth(first)
        if t0.const:
            if t0.py != is_and:     # `False and x` / `True or x`: the first operand
                return first
            return self.expr(fn, rest)
        kind = first.kind
        if kind not in C_TYPE:
            raise Refused(f"and/or on a {kind}")
        t = fn.new_tmp(kind)
        fn.emit(f"{t} = {first.c};")
        test = truth(V(kind, t)).c
        fn.emit(f"if {cond(test)} {{" if is_and else f"if (!{test}) {{")
        fn.indent += 1
        second = self.expr(fn, rest)
        if second.kind != kind:
            raise Refused(f"and/or of a {kind} and a {second.kind} (the result's type depends on the values)")
        fn.emit(f"{t} = {second.c};")
        fn.indent -= 1
        fn.emit("}")
        return V(kind, t)

    def e_Compare(self, fn, e):
        """``a < b``, chained ``a < b < c`` (each operand evaluated once, the chain stopping at the first
        false comparison)."""
        left = self.expr(fn, e.left)
        if any(may_call(c) for c in e.comparators):
            left = self.stable(fn, left)
        opened = 0
        t = None
        for op, right_node in zip(e.ops, e.comparators):
            right = self.expr(fn, right_node)
            c = self.compare(fn, type(op), left, right)
            if c.const and not c.py:
                if t is None:
                    return const_value(False)
            if t is None and len(e.ops) == 1:
                return c
            if t is None:
                t = fn.new_tmp("bool")
                fn.emit(f"{t} = 0;")
            fn.emit(f"if {cond(c.c)} {{")
            fn.indent += 1
            opened += 1
            if right.kind in C_TYPE and not right.const:
                tmp = fn.new_tmp(right.kind)
                fn.emit(f"{tmp} = {right.c};")
                right = V(right.kind, tmp)
            left = right
        fn.emit(f"{t} = 1;")
        for _ in range(opened):
            fn.indent -= 1
            fn.emit("}")
        return V("bool", t)

    def compare(self, fn, op, a, b):
        if op in (ast.Is, ast.IsNot):
            if a.kind == "none" or b.kind == "none":
                same = a.kind == b.kind
                return const_value(same if op is ast.Is else not same)
            raise Refused("`is` on something other than None")
        if a.kind == "str" and b.kind == "str":
            return const_value(bool(PY_CMP[op](a.py, b.py)))
        if "text" in (a.kind, b.kind):
            return self.compare_text(op, a, b)
        if op in (ast.In, ast.NotIn):
            if b.kind == "tuple" and all(i.kind == "str" for i in b.items) and a.kind == "str":
                r = a.py in [i.py for i in b.items]
                return const_value(r if op is ast.In else not r)
            raise Refused("`in` other than a constant string in a tuple of strings")
        return compare_numbers(fn, op, a, b)

    def compare_text(self, op, a, b):
        """== / != of the text of a String variable and a literal (or another such text)."""
        if "binary" in (a.elem, b.elem):
            raise Refused("comparison of a Binary variable's bytes (compiled models pass a Binary value on "
                          "only: to a Binary output, local or attribute)")
        if op not in (ast.Eq, ast.NotEq) or not {a.kind, b.kind} <= {"text", "str"}:
            raise Refused(f"comparison {_OP_NAMES.get(op, op.__name__)} of a String variable's text and a "
                          f"{b.kind if a.kind == 'text' else a.kind} (only == and != with a string literal)")
        x, y = (f"fmikit_text(v, {t.py})" if t.kind == "text" else c_string(t.py) for t in (a, b))
        return V("bool", f"(strcmp({x}, {y}) {'==' if op is ast.Eq else '!='} 0)")

    def e_IfExp(self, fn, e):
        test = truth(self.expr(fn, e.test))
        if test.const:
            return self.expr(fn, e.body if test.py else e.orelse)
        fn.emit(f"if {cond(test.c)} {{")
        fn.indent += 1
        a = self.expr(fn, e.body)
        if a.kind not in C_TYPE:
            raise Refused(f"a conditional expression giving a {a.kind}")
        t = fn.new_tmp(a.kind)
        fn.emit(f"{t} = {a.c};")
        fn.indent -= 1
        fn.emit("} else {")
        fn.indent += 1
        b = self.expr(fn, e.orelse)
        if b.kind != a.kind:
            raise Refused(f"a conditional expression giving a {a.kind} or a {b.kind}")
        fn.emit(f"{t} = {b.c};")
        fn.indent -= 1
        fn.emit("}")
        return V(a.kind, t)
