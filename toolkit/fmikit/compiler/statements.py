"""Statements other than assignments: ``if``, ``while``, ``for`` (over ``range``, a tuple unrolled, a
list attribute, ``enumerate`` of either), ``break``, ``continue``, ``return``, ``raise``, ``pass``,
expression statements and nested ``def`` (a closure, compiled where it is called).

A statement outside the subset is recorded as an error and compilation goes on with the next one, so
that one CompileError lists them all.
"""
from __future__ import annotations

import ast

from .cfunction import cond
from .errors import Refused, outside_subset
from .values import C_TYPE, V, c_string, const_value, convert, flat_values, printf, shape, truth


class Statements:
    """The statement compiler (a part of ModelCompiler: uses its ``refuse`` and ``model_errors``,
    ``expr``, ``lookup``, ``message_parts`` of Expressions, ``assign`` of Assignments and ``init_object``
    of Calls)."""

    def block(self, fn, stmts):
        for s in stmts:
            try:
                self.stmt(fn, s)
            except Refused as e:
                self.refuse(fn, s, str(e))

    def stmt(self, fn, s):
        m = getattr(self, "s_" + type(s).__name__, None)
        if m is None:
            raise outside_subset(s, "statement")
        m(fn, s)

    def s_Pass(self, fn, s):
        pass

    def s_Expr(self, fn, s):
        if isinstance(s.value, ast.Constant) and isinstance(s.value.value, str):
            return   # docstring
        self.expr(fn, s.value)

    def s_FunctionDef(self, fn, s):
        if s.decorator_list:
            raise Refused("a decorated nested function")
        fn.vars[s.name] = V("closure", func=s, scope=fn)

    # -- branches and loops -----------------------------------------------------------------------------
    def s_If(self, fn, s):
        test = truth(self.expr(fn, s.test))
        if test.const:
            self.block(fn, s.body if test.py else s.orelse)
            return
        fn.emit(f"if {cond(test.c)} {{")
        fn.indent += 1
        fn.depth += 1
        self.block(fn, s.body)
        fn.indent -= 1
        if s.orelse:
            fn.emit("} else {")
            fn.indent += 1
            self.block(fn, s.orelse)
            fn.indent -= 1
        fn.depth -= 1
        fn.emit("}")

    def s_While(self, fn, s):
        if s.orelse:
            raise Refused("while ... else")
        fn.emit("for (;;) {")
        fn.indent += 1
        test = truth(self.expr(fn, s.test))
        fn.emit(f"if (!({test.c})) break;")
        fn.loops.append((None, None))
        fn.depth += 1
        self.block(fn, s.body)
        fn.depth -= 1
        fn.loops.pop()
        fn.indent -= 1
        fn.emit("}")

    def s_Break(self, fn, s):
        if not fn.loops:
            raise Refused("break outside a loop")
        brk, _cont = fn.loops[-1]
        fn.emit(f"goto {brk};" if brk else "break;")

    def s_Continue(self, fn, s):
        if not fn.loops:
            raise Refused("continue outside a loop")
        _brk, cont = fn.loops[-1]
        fn.emit(f"goto {cont};" if cont else "continue;")

    def s_For(self, fn, s):
        if s.orelse:
            raise Refused("for ... else")
        it = s.iter
        if isinstance(it, ast.Call) and isinstance(it.func, ast.Name) and fn.vars.get(it.func.id) is None:
            f = self.lookup(fn, it.func.id, it)
            if f.kind == "py" and f.py is range:
                return self.for_range(fn, s, it)
            if f.kind == "py" and f.py is enumerate:
                if len(it.args) != 1 or it.keywords:
                    raise Refused("enumerate with a start")
                seq = self.expr(fn, it.args[0])
                return self.for_sequence(fn, s, seq, enumerate_=True)
        return self.for_sequence(fn, s, self.expr(fn, it))

    def for_range(self, fn, s, call):
        if call.keywords or not 1 <= len(call.args) <= 3:
            raise Refused("range() with these arguments")
        vals = [self.expr(fn, a) for a in call.args]
        for v in vals:
            if v.kind not in ("int", "bool"):
                raise Refused(f"range() of a {v.kind}")
        vals = [convert(fn, v, "int") for v in vals]
        start, stop, step = (const_value(0), vals[0], const_value(1)) if len(vals) == 1 else (
            (vals[0], vals[1], const_value(1)) if len(vals) == 2 else vals)
        if not step.const or step.py == 0:
            raise Refused("range() with a step that is not a non-zero constant")
        k = fn.new_tmp("int")
        n = fn.new_tmp("int")
        fn.emit(f"{n} = {stop.c};")
        cmp = "<" if step.py > 0 else ">"
        # the index never overflows: it stops at stop + step at most, and stop is a long long
        fn.emit(f"for ({k} = {start.c}; {k} {cmp} {n}; {k} += {step.c}) {{")
        fn.indent += 1
        self.assign(fn, s.target, V("int", k), s)
        self.loop_body(fn, s)

    def loop_body(self, fn, s):
        """The body of a C loop (opened by the caller) and its end."""
        cont = fn.new_label("next")
        fn.loops.append((None, cont))
        fn.depth += 1
        self.block(fn, s.body)
        fn.depth -= 1
        fn.loops.pop()
        fn.emit(f"{cont}:;")
        fn.indent -= 1
        fn.emit("}")

    def for_sequence(self, fn, s, seq, enumerate_=False):
        if seq.kind == "tuple":
            self.for_unrolled(fn, s, seq, enumerate_)
            return
        if seq.kind == "array":
            k = fn.new_tmp("int")
            fn.emit(f"for ({k} = 0; {k} < {seq.length}; {k}++) {{")
            fn.indent += 1
            item = V(seq.elem, f"{seq.c}[{k}]")
            value = V("tuple", items=[V("int", k), item]) if enumerate_ else item
            self.assign(fn, s.target, value, s)
            self.loop_body(fn, s)
            return
        raise Refused(f"for over a {seq.kind}")

    def for_unrolled(self, fn, s, seq, enumerate_):
        """``for`` over a tuple: the body once per item, in a block of its own (labels for break and
        continue)."""
        end = fn.new_label("end")
        for i, item in enumerate(seq.items):
            cont = fn.new_label("next")
            fn.emit("{")
            fn.indent += 1
            value = V("tuple", items=[const_value(i), item]) if enumerate_ else item
            self.assign(fn, s.target, value, s)
            fn.loops.append((end, cont))
            self.block(fn, s.body)
            fn.loops.pop()
            fn.emit(f"{cont}:;")
            fn.indent -= 1
            fn.emit("}")
        fn.emit(f"{end}:;")

    # -- return -----------------------------------------------------------------------------------------
    def s_Return(self, fn, s):
        if fn.is_factory:
            self.return_model(fn, s.value)
            return
        v = V("none") if s.value is None else self.expr(fn, s.value)
        if v.kind == "array":
            v = V("tuple", items=[V(v.elem, f"{v.c}[{i}]") for i in range(v.length)])
        template = shape(v)
        if fn.ret is None:
            fn.ret = template
            if template.kind != "none":
                fn.ret_outs = self.out_parameters(fn, template, "r")
        elif shape(fn.ret).signature() != template.signature():
            raise Refused("return values of different types")
        if v.kind != "none":
            for name, c in zip(fn.ret_outs, flat_values(v)):
                fn.emit(f"*{name} = {c};")
        fn.emit("return 0;")

    def return_model(self, fn, call):
        """The model factory's ``return ModelClass(...)``: the model object initialized in place."""
        f = self.expr(fn, call.func) if isinstance(call, ast.Call) else None
        if f is None or f.kind != "py" or not isinstance(f.py, type):
            raise Refused("a model factory returning something other than `ModelClass(...)`")
        if fn.model_class is not None and fn.model_class is not f.py:
            raise Refused("a model factory returning objects of two classes")
        fn.model_class = f.py
        self.init_object(fn, V("obj", "self", cls=f.py), f.py, call)
        fn.emit("return 0;")

    def out_parameters(self, fn, template, prefix):
        """The C out-parameters (pointers) of a function returning values shaped like ``template``."""
        if template.kind == "text":
            return []
        if template.kind in C_TYPE:
            name = f"{prefix}{len(fn.ret_outs) + len(fn.params)}"
            fn.params.append(f"{C_TYPE[template.kind]} *{name}")
            return [name]
        names = []
        for it in template.items:
            names += self.out_parameters(fn, it, prefix)
        return names

    # -- raise ------------------------------------------------------------------------------------------
    def s_Raise(self, fn, s):
        """``raise ExceptionClass(message)``: the message Python would give, byte for byte (the text the
        Python FMU logs: the message of a model error, else ``internal error Class('message')``)."""
        if s.cause is not None:
            raise Refused("raise ... from ...")
        exc = s.exc
        args = []
        if isinstance(exc, ast.Call):
            if exc.keywords or len(exc.args) > 1:
                raise Refused("an exception with more than one argument")
            args = exc.args
            exc = exc.func
        cls = self.exception_class(self.expr(fn, exc))
        parts = self.message_parts(fn, args[0]) if args else [""]
        model_error = issubclass(cls, self.model_errors)
        static = "".join(p for p in parts if isinstance(p, str))
        if model_error:
            head, tail = "", ""
        elif not args:
            head, tail = f"internal error {cls.__name__}(", ")"
        else:
            quote = '"' if "'" in static and '"' not in static else "'"
            if any(ch == "\\" or not 32 <= ord(ch) < 127 for ch in static):
                raise Refused("an internal-error message with a backslash or a non-ASCII character")
            parts = [p.replace(quote, "\\" + quote) if isinstance(p, str) else p for p in parts]
            head, tail = f"internal error {cls.__name__}({quote}", f"{quote})"
        self.emit_raise(fn, [head, *parts, tail], model_error)

    @staticmethod
    def exception_class(v):
        """The exception class a raise names: one whose message is its argument, as Python's own."""
        if v.kind != "py" or not (isinstance(v.py, type) and issubclass(v.py, Exception)):
            raise Refused("raise of something that is not an exception class")
        for klass in v.py.__mro__:
            if klass.__module__ != "builtins" and {"__init__", "__new__", "__str__", "__repr__"} & set(vars(klass)):
                raise Refused(f"exception class {v.py.__name__} with its own __init__, __new__, __str__ or __repr__")
        return v.py

    @staticmethod
    def emit_raise(fn, parts, model_error):
        """Fail with the message of ``parts`` (fixed text, or numbers written at run time)."""
        fmt, cargs = [], []
        buffers = 0
        for p in parts:
            if isinstance(p, str):
                fmt.append(p.replace("%", "%%"))
                continue
            conversion, arg = printf(p, f"fk_b{buffers}")
            buffers += p.kind == "float"
            fmt.append(conversion)
            cargs.append(arg)
        fn.emit("{")
        fn.indent += 1
        if buffers:
            fn.emit(f"char {', '.join(f'fk_b{i}[32]' for i in range(buffers))};")
        fn.emit(f"fmikit_fail(err, {', '.join([c_string(''.join(fmt))] + cargs)});")
        fn.emit(f"err->internal = {0 if model_error else 1};")
        fn.emit("return 1;")
        fn.indent -= 1
        fn.emit("}")
