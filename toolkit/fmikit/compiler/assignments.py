"""Assignments: to local variables (``a = ...``, ``a, b = b, a``, ``a = b = 0.0``, ``a += ...``), to
attributes of the model object (numbers, fixed-length lists, dicts with constant keys, embedded
sub-objects: ``self.arm = Arm(...)``) and to list items (``self.x[i] = ...``, ``self.x[:] = ...``).

A local number lives in one C variable of one kind for the whole function; an attribute in a field of
its class's struct, whose kind its first assignment fixes. Python evaluates the whole right side before
it assigns: a value that a target may overwrite is copied to a temporary first.
"""
from __future__ import annotations

import ast

from .builtin_calls import BUILTINS
from .errors import Refused
from .values import C_TYPE, V, array_element, convert, flat_values, kind_of, shape, unpack


class Assignments:
    """The assignment compiler (a part of ModelCompiler: uses its ``class_info``, ``expr``, ``index``,
    ``subscript_value`` of Expressions, ``binop`` of Operators and ``init_object`` of Calls)."""

    def s_Assign(self, fn, s):
        if (len(s.targets) == 1 and isinstance(s.targets[0], ast.Attribute) and isinstance(s.value, ast.Call)):
            f = self.expr(fn, s.value.func)
            if f.kind == "py" and isinstance(f.py, type) and f.py not in BUILTINS and \
                    not issubclass(f.py, BaseException):
                obj = self.expr(fn, s.targets[0].value)
                if obj.kind != "obj":
                    raise Refused("an object stored outside the model object")
                self.construct(fn, obj, s.targets[0].attr, f.py, s.value)
                return
        v = self.expr(fn, s.value)
        if len(s.targets) > 1 and v.kind not in C_TYPE and v.kind not in ("tuple", "str", "py", "none"):
            raise Refused("chained assignment of a list or object")
        if len(s.targets) > 1 and v.kind in C_TYPE and not v.const:
            t = fn.new_tmp(v.kind)
            fn.emit(f"{t} = {v.c};")
            v = V(v.kind, t)
        for target in s.targets:
            self.assign(fn, target, v, s)

    def s_AnnAssign(self, fn, s):
        if s.value is None:
            return
        self.assign(fn, s.target, self.expr(fn, s.value), s)

    def s_AugAssign(self, fn, s):
        t = s.target
        if isinstance(t, ast.Subscript):
            base = self.expr(fn, t.value)
            idx = self.index(fn, base, t.slice)
            cur = self.subscript_value(fn, base, idx)
            new = self.binop(fn, type(s.op), cur, self.expr(fn, s.value), s)
            self.store_subscript(fn, base, idx, new)
            return
        cur = self.expr(fn, t)
        new = self.binop(fn, type(s.op), cur, self.expr(fn, s.value), s)
        self.assign(fn, t, new, s)

    def assign(self, fn, target, v, node):
        if isinstance(target, ast.Name):
            self.assign_name(fn, target.id, v)
        elif isinstance(target, (ast.Tuple, ast.List)):
            items = unpack(v, len(target.elts))
            # Python evaluates the whole right side first: copy scalars that a target may overwrite
            safe = []
            for it in items:
                if it.kind in C_TYPE and not it.const:
                    t = fn.new_tmp(it.kind)
                    fn.emit(f"{t} = {it.c};")
                    it = V(it.kind, t)
                safe.append(it)
            for t, it in zip(target.elts, safe):
                self.assign(fn, t, it, node)
        elif isinstance(target, ast.Attribute):
            obj = self.expr(fn, target.value)
            if obj.kind != "obj":
                raise Refused(f"assignment to attribute {target.attr} of a {obj.kind}")
            self.store_attribute(fn, obj, target.attr, v)
        elif isinstance(target, ast.Subscript):
            base = self.expr(fn, target.value)
            if isinstance(target.slice, ast.Slice):
                self.store_slice(fn, base, target.slice, v)
                return
            self.store_subscript(fn, base, self.index(fn, base, target.slice), v)
        else:
            raise Refused(f"assignment to {type(target).__name__}")

    # -- local variables --------------------------------------------------------------------------------
    def local_variable(self, fn, name, kind):
        cname = "v_" + name
        while cname in fn.decls:
            cname += "_"
        fn.decls[cname] = C_TYPE[kind]
        return V(kind, cname, mutable=True)

    def assign_name(self, fn, name, v):
        """Bind local ``name``: a number lives in one C variable of one type for the whole function,
        a tuple in one C variable per item (so code compiled once, in a loop body or a branch, reads
        what any path assigned); other values are compile-time bindings, fixed once bound."""
        old = fn.vars.get(name)
        if v.kind in C_TYPE:
            if old is None:
                old = fn.vars[name] = self.local_variable(fn, name, v.kind)
            if old.kind != v.kind or not old.mutable:
                raise Refused(f"variable {name} changes type from {old.kind} to {v.kind}")
            fn.emit(f"{old.c} = {v.c};")
        elif v.kind == "tuple":
            if old is None:
                old = fn.vars[name] = self.tuple_variable(fn, name, v)
            if old.kind != "tuple" or shape(old).signature() != shape(v).signature():
                raise Refused(f"variable {name} changes type")
            self.store_tuple(fn, old, v)
        elif v.kind in ("array", "obj", "str", "text", "py", "none", "method", "closure", "dict"):
            if old is not None and (old.kind != v.kind or old.signature() != v.signature() or old.c != v.c
                                    or old.py is not v.py or old.obj is not v.obj):
                if fn.depth > 0 or old.kind in C_TYPE or old.kind == "tuple":
                    raise Refused(f"variable {name} is bound to another {v.kind} inside a branch or loop")
            elif old is None and fn.depth > 0 and name in fn.reassigned:
                raise Refused(f"variable {name} (a {v.kind}) is bound inside a branch or loop and again elsewhere")
            fn.vars[name] = v
        else:
            raise Refused(f"a local variable holding a {v.kind}")

    def tuple_variable(self, fn, name, v):
        items = []
        for i, it in enumerate(v.items):
            if it.kind in C_TYPE:
                items.append(self.local_variable(fn, f"{name}_{i}", it.kind))
            elif it.kind == "tuple":
                items.append(self.tuple_variable(fn, f"{name}_{i}", it))
            else:
                raise Refused(f"a tuple holding a {it.kind} in a variable")
        return V("tuple", items=items)

    def store_tuple(self, fn, var, v):
        targets, values = flat_values(var), flat_values(v)
        tmps = []
        for c, it in zip(targets, values):   # the whole right side first: it may read the variable
            if it == c:
                tmps.append(None)
            elif any(t in it for t in targets):
                t = fn.new_tmp(kind_of(var, c))
                fn.emit(f"{t} = {it};")
                tmps.append(t)
            else:
                tmps.append(it)
        for c, it in zip(targets, tmps):
            if it is not None:
                fn.emit(f"{c} = {it};")

    # -- attributes -------------------------------------------------------------------------------------
    def store_attribute(self, fn, obj, attr, v):
        fields = self.class_info(obj.cls).fields
        field = fields.get(attr)
        if v.kind in C_TYPE:
            if field is None:
                field = fields[attr] = V(v.kind)
            if field.kind == "float" and v.kind in ("int", "bool") or field.kind != v.kind:
                raise Refused(f"attribute {attr} changes type from {field.kind} to {v.kind}")
            fn.emit(f"{obj.c}->{attr} = {v.c};")
        elif v.kind in ("tuple", "array"):
            self.store_list_attribute(fn, obj, fields, attr, v)
        elif v.kind == "text":   # a compile-time reference: nothing in the struct
            if field is None:
                field = fields[attr] = v
            if field.kind != "text" or field.py != v.py:
                raise Refused(f"attribute {attr} holds the text of two variables (or changes type)")
        elif v.kind == "dict":
            self.store_dict_attribute(fn, obj, fields, attr, v)
        else:
            raise Refused(f"attribute {attr} holding a {v.kind}")

    def store_list_attribute(self, fn, obj, fields, attr, v):
        """``obj.attr = (...)``: a fixed-length list of floats or of ints in the struct."""
        items = unpack(v, v.length if v.kind == "array" else len(v.items))
        elem = array_element(items)
        if elem is None:
            raise Refused(f"attribute {attr}: a sequence of {', '.join(sorted({i.kind for i in items}))}")
        field = fields.get(attr)
        if field is None:
            field = fields[attr] = V("array", elem=elem, length=len(items), mutable=True)
        if field.kind != "array" or field.elem != elem or field.length != len(items):
            raise Refused(f"attribute {attr} changes type")
        tmps = []
        for it in items:   # the right side first (it may read the attribute)
            t = fn.new_tmp(elem)
            fn.emit(f"{t} = {it.c};")
            tmps.append(t)
        for i, t in enumerate(tmps):
            fn.emit(f"{obj.c}->{attr}[{i}] = {t};")

    def store_dict_attribute(self, fn, obj, fields, attr, v):
        """``obj.attr = {...}``: a dict with constant string keys, a field per number (``attr_<i>``)."""
        field = fields.get(attr)
        if field is None:
            field = fields[attr] = V("dict", items={})
            for i, (k, it) in enumerate(v.items.items()):
                if it.kind == "text":
                    field.items[k] = it
                    continue
                if it.kind not in C_TYPE:
                    raise Refused(f"attribute {attr}: a dict holding a {it.kind}")
                field.items[k] = V(it.kind, c=f"{attr}_{i}")
        if field.kind != "dict" or list(field.items) != list(v.items):
            raise Refused(f"attribute {attr} changes type")
        tmps = []
        for k, it in v.items.items():
            if field.items[k].kind != it.kind or it.kind == "text" and field.items[k].py != it.py:
                raise Refused(f"attribute {attr}[{k!r}] changes type")
            if it.kind == "text":
                continue
            t = fn.new_tmp(it.kind)
            fn.emit(f"{t} = {it.c};")
            tmps.append((field.items[k], t))
        for f, t in tmps:
            fn.emit(f"{obj.c}->{f.c} = {t};")

    def construct(self, fn, obj, attr, cls, call):
        """``obj.attr = cls(...)``: the sub-object embedded in obj's struct, initialized in place."""
        fields = self.class_info(obj.cls).fields
        field = fields.get(attr)
        if field is None:
            field = fields[attr] = V("obj", cls=cls)
        if field.kind != "obj" or field.cls is not cls:
            raise Refused(f"attribute {attr} changes type")
        self.init_object(fn, V("obj", f"(&{obj.c}->{attr})", cls=cls), cls, call)

    # -- list items -------------------------------------------------------------------------------------
    def store_subscript(self, fn, base, idx, v):
        if base.kind != "array" or not base.mutable:
            raise Refused(f"item assignment into a {base.kind}")
        fn.emit(f"{base.c}[{idx}] = {convert(fn, v, base.elem).c};")

    def store_slice(self, fn, base, slice_, v):
        """``a[:] = ...`` of a list attribute: every item."""
        if slice_.lower or slice_.upper or slice_.step or base.kind != "array":
            raise Refused("slice assignment other than a[:] = ...")
        items = unpack(v, base.length)
        if not base.mutable:
            raise Refused("assignment into a read-only sequence")
        for i, it in enumerate(items):
            fn.emit(f"{base.c}[{i}] = {convert(fn, it, base.elem).c};")
