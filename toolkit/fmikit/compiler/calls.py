"""Calls: of the code's functions and methods (each compiled once per signature of its arguments, as a C
function: inheritance and ``Base.method(self, ...)`` resolved at compile time), of nested defs (closures
over the caller's variables), of the built-in functions, and of the methods of compile-time dicts and
strings; the binding of a call's arguments to the parameters (keywords, defaults, ``*t``, ``**d``).

A C function of the model takes the error and the value table first (``err``, ``v``), then its
arguments flattened (a tuple's items one by one), then pointers to its results.
"""
from __future__ import annotations

import ast
import types

from .builtin_calls import BUILTINS
from .cfunction import Function
from .errors import Refused
from .sources import assigned_names, closure_constants, free_names, function_body, function_node
from .values import C_TYPE, V, const_value


def flat_args(v):
    """The C arguments passing ``v`` (as ``Calls.parameter`` declares them)."""
    if v.kind in C_TYPE or v.kind in ("array", "obj"):
        return [v.c]
    if v.kind == "tuple":
        return [c for it in v.items for c in flat_args(it)]
    if v.kind == "dict":
        return [c for it in v.items.values() for c in flat_args(it)]
    return []


class Calls:
    """The call compiler (a part of ModelCompiler: uses its ``functions``, ``order``, ``class_info``,
    ``block`` of Statements and ``expr``, ``stable``, ``items_of`` of Expressions)."""

    # -- the C function of a Python function ------------------------------------------------------------
    def function(self, pyfunc, args, node=None, filename=None, globals_=None, closure_consts=None, captured=()):
        """The Function compiled for ``pyfunc`` (or a nested def's ``node``) at the argument values
        ``args`` (a list of V), compiling it if needed."""
        if node is None:
            node, filename = function_node(pyfunc)
            globals_ = pyfunc.__globals__
            closure_consts = closure_constants(pyfunc)
        key = (id(node), tuple(a.signature() for a in args), tuple(c.signature() for _n, c in captured))
        if key in self.functions:
            fn = self.functions[key]
            if not fn.done:
                raise Refused("recursive call")
            return fn
        base = node.name if isinstance(node, ast.FunctionDef) else "lambda"
        cname = f"fk{len(self.functions)}_{base.strip('_') or 'f'}"
        fn = Function(node, filename, cname, globals_, closure_consts)
        self.functions[key] = fn
        fn.locals, fn.reassigned = assigned_names(node)
        self.bind_parameters(fn, args)
        for name, v in captured:
            fn.vars[name] = self.parameter(fn, "c_" + name, v)
        self.block(fn, function_body(node))
        if fn.ret is None:
            fn.ret = V("none")
        fn.done = True
        self.order.append(fn)
        return fn

    def bind_parameters(self, fn, args):
        a = fn.node.args
        if a.vararg or a.kwonlyargs or a.posonlyargs:
            raise Refused("*args or keyword-only parameters")
        names = [p.arg for p in a.args] + ([a.kwarg.arg] if a.kwarg else [])
        if len(args) != len(names):
            raise Refused(f"{len(args)} arguments for {len(names)} parameters")
        for name, v in zip(names, args):
            fn.vars[name] = self.parameter(fn, name, v)

    def parameter(self, fn, name, v):
        """The parameter ``name`` of C function ``fn`` for the argument value ``v``."""
        cname = "p_" + name
        if v.kind in C_TYPE:
            fn.params.append(f"{C_TYPE[v.kind]} {cname}")
            return V(v.kind, cname, mutable=True)
        if v.kind == "array":
            fn.params.append(f"{'' if v.mutable else 'const '}{C_TYPE[v.elem]} *{cname}")
            return V("array", cname, elem=v.elem, length=v.length, mutable=v.mutable)
        if v.kind == "obj":
            fn.params.append(f"{self.class_info(v.cls).cname} *{cname}")
            return V("obj", cname, cls=v.cls)
        if v.kind == "tuple":
            return V("tuple", items=[self.parameter(fn, f"{name}_{i}", it) for i, it in enumerate(v.items)])
        if v.kind == "dict":
            return V("dict", items={k: self.parameter(fn, f"{name}_{i}", it) for i, (k, it) in enumerate(v.items.items())})
        return v   # compile-time values: part of the specialization

    def call_function(self, fn, pyfunc, args, **kw):
        """Emit the call of ``pyfunc`` (or of the nested def ``kw['node']``) from ``fn``: its result."""
        try:
            callee = self.function(pyfunc, args, **kw)
        except Refused as e:
            what = getattr(pyfunc, "__qualname__", None) or getattr(kw.get("node"), "name", "function")
            raise Refused(f"call of {what}: {e}") from None
        cargs = ["err", "v"] + [c for a in args for c in flat_args(a)]
        cargs += [c for _n, v in kw.get("captured", ()) for c in flat_args(v)]
        outs = []
        result = V("none")
        if callee.ret.kind != "none":
            result, outs = self.out_values(fn, callee.ret)
        fn.emit(f"if ({callee.cname}({', '.join(cargs + ['&' + o for o in outs])})) return 1;")
        return result

    def out_values(self, fn, template):
        """Fresh C variables holding a value shaped like ``template``: (V, [C names])."""
        if template.kind == "text":
            return template, []
        if template.kind in C_TYPE:
            t = fn.new_tmp(template.kind)
            return V(template.kind, t), [t]
        if template.kind == "tuple":
            items, names = [], []
            for it in template.items:
                v, n = self.out_values(fn, it)
                items.append(v)
                names += n
            return V("tuple", items=items), names
        raise Refused(f"a function returning {template.kind}")

    def init_object(self, fn, target, cls, call):
        """``cls.__init__(target, ...)`` of the call ``cls(...)``: the object at ``target`` initialized."""
        init = cls.__init__
        if not isinstance(init, types.FunctionType):
            raise Refused(f"class {cls.__name__} without an __init__ written in Python")
        args = self.call_arguments(fn, init, [target], call)
        self.call_function(fn, init, args)

    # -- arguments --------------------------------------------------------------------------------------
    def call_arguments(self, fn, pyfunc, leading, call):
        """Bind a call's arguments to ``pyfunc``'s parameters: the list of V in parameter order."""
        sig_node, _file = function_node(pyfunc)
        a = sig_node.args
        if a.vararg or a.kwonlyargs or a.posonlyargs:
            raise Refused(f"{pyfunc.__qualname__}: *args or keyword-only parameters")
        names = [p.arg for p in a.args]
        bound = dict(zip(names, leading))
        pos = self.items_of(fn, call.args)
        rest = names[len(leading):]
        if len(pos) > len(rest):
            raise Refused(f"{pyfunc.__qualname__}: too many arguments")
        bound.update(zip(rest, pos))
        extra = self.keyword_arguments(fn, pyfunc, call, names, bound, bool(a.kwarg))
        defaults = pyfunc.__defaults__ or ()
        for name, d in zip(names[len(names) - len(defaults):], defaults):
            if name not in bound:
                v = const_value(d)
                if v is None:
                    raise Refused(f"{pyfunc.__qualname__}: default of {name} is a {type(d).__name__}")
                bound[name] = v
        missing = [n for n in names if n not in bound]
        if missing:
            raise Refused(f"{pyfunc.__qualname__}: missing argument {', '.join(missing)}")
        return [bound[n] for n in names] + ([V("dict", items=extra)] if a.kwarg else [])

    def keyword_arguments(self, fn, pyfunc, call, names, bound, has_kwarg):
        """Bind the keywords of ``call`` (``**d`` unpacked) into ``bound``; the extra ones (for a
        ``**values`` parameter) returned."""
        extra = {}
        for kw in call.keywords:
            v = self.expr(fn, kw.value)
            if kw.arg is None:
                if v.kind != "dict":
                    raise Refused("** of something other than a dict")
                items = v.items.items()
            else:
                items = [(kw.arg, v)]
            for k, val in items:
                if k in bound or k in extra:
                    raise Refused(f"{pyfunc.__qualname__}: repeated argument {k}")
                if k in names:
                    bound[k] = val
                elif has_kwarg:
                    extra[k] = val
                else:
                    raise Refused(f"{pyfunc.__qualname__}: unexpected argument {k}")
        return extra

    # -- the call expression ----------------------------------------------------------------------------
    def e_Call(self, fn, e):
        if isinstance(e.func, ast.Attribute):
            base = self.expr(fn, e.func.value)
            if base.kind in ("dict", "str"):
                return self.compile_time_method(fn, base, e.func.attr, e)
        f = self.expr(fn, e.func)
        if f.kind == "method":
            args = self.call_arguments(fn, f.func, [f.obj], e)
            return self.call_function(fn, f.func, args)
        if f.kind == "closure":
            return self.call_closure(fn, f, e)
        if f.kind != "py":
            raise Refused(f"call of a {f.kind}")
        obj = f.py
        if isinstance(obj, types.FunctionType):
            checked = getattr(obj, "fmikit_checks_parameters", None)
            if checked is not None:
                return self.parameter_check(fn, obj, checked, e)
            args = self.call_arguments(fn, obj, [], e)
            return self.call_function(fn, obj, args)
        builtin = BUILTINS.get(obj)
        if builtin is None and isinstance(obj, type) and not issubclass(obj, BaseException):
            raise Refused(f"creating a {obj.__name__} outside `self.attribute = {obj.__name__}(...)`")
        if builtin is None:
            raise Refused(f"call of {getattr(obj, '__name__', obj)}")
        if e.keywords:
            raise Refused(f"keyword arguments to {obj.__name__}")
        return builtin(fn, [self.stable(fn, self.expr(fn, a)) for a in e.args])

    def call_closure(self, fn, f, e):
        """A call of the nested def ``f``: its free variables passed as arguments (``captured``)."""
        node = f.func
        if node.args.vararg or node.args.kwarg or node.args.kwonlyargs or node.args.defaults or e.keywords:
            raise Refused("a nested function with defaults, keywords or * parameters")
        args = [self.stable(fn, self.expr(fn, a)) for a in e.args]
        captured = [(n, f.scope.vars[n]) for n in free_names(node) if n in f.scope.vars]
        return self.call_function(fn, None, args, node=node, filename=fn.filename, globals_=fn.globals,
                                  closure_consts=fn.closure_consts, captured=captured)

    def parameter_check(self, fn, func, argument, call):
        """A call of a function marked ``func.fmikit_checks_parameters = "<argument>"``: it checks the
        parameter values of its argument ``<argument>`` (a dict) against the spec's bounds and returns
        them. The native layer makes the same check with the same message before the model is built
        (the variable table has the spec's bounds), so the compiled call is the argument itself."""
        node, _f = function_node(func)
        names = [a.arg for a in node.args.args]
        if argument not in names:
            raise Refused(f"{func.__qualname__}: fmikit_checks_parameters names no parameter")
        k = names.index(argument)
        kw = {a.arg: a.value for a in call.keywords}
        arg = kw.get(argument, call.args[k] if k < len(call.args) else None)
        if arg is None:
            raise Refused(f"{func.__qualname__}: no {argument} argument")
        v = self.expr(fn, arg)
        if v.kind != "dict":
            raise Refused(f"{func.__qualname__}: {argument} is a {v.kind}, not a dict")
        return v

    def compile_time_method(self, fn, base, name, e):
        """Methods of compile-time dicts (str keys) and strings."""
        if any(isinstance(a, ast.Starred) for a in e.args) or e.keywords:
            raise Refused(f".{name}() with * or keyword arguments")
        args = [self.expr(fn, a) for a in e.args]
        if base.kind == "dict":
            if name == "items" and not args:
                return V("tuple", items=[V("tuple", items=[V("str", py=k), v]) for k, v in base.items.items()])
            if name == "keys" and not args:
                return V("tuple", items=[V("str", py=k) for k in base.items])
            if name == "values" and not args:
                return V("tuple", items=list(base.items.values()))
            if name == "get" and 1 <= len(args) <= 2 and args[0].kind == "str":
                return base.items.get(args[0].py, args[1] if len(args) == 2 else V("none"))
            raise Refused(f"dict method {name}")
        if name in ("startswith", "endswith", "upper", "lower", "strip") and all(a.kind == "str" for a in args):
            return const_value(getattr(base.py, name)(*[a.py for a in args]))
        raise Refused(f"str method {name}")
