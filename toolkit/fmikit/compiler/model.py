"""The compilation of one spec: :class:`ModelCompiler` (the state of the whole compilation, with the
statement, assignment, expression, operator and call compilers as its parts) and :func:`compile_spec`,
which compiles the entry points the native layer calls from the spec's model factory, ``evaluate``,
``advance``, ``calculate``, ``set_parameter`` and its continuous part (fmikit.continuous: the derivatives,
event indicators, the discrete update at an event and the next time event)."""
from __future__ import annotations

import types

from .assignments import Assignments
from .calls import Calls
from .cfile import ClassInfo, write
from .cfunction import Function
from .errors import CompileError, Refused
from .expressions import Expressions
from .operators import Operators
from .sources import assigned_names, class_member, closure_constants, function_body, function_node
from .statements import Statements
from .values import TABLE_KINDS, V, convert, guard_reads, store_result, table_inputs, table_value, unpack
from ..continuous import RK4


class ModelCompiler(Statements, Assignments, Expressions, Operators, Calls):
    """The compiler of one spec's model core: the classes met (a C struct each), the functions compiled
    (a C function per signature) and the errors found. Its parts compile statements, assignments,
    expressions, operators and calls, each over this state."""

    def __init__(self, spec):
        self.errors = []
        self.classes = {}       # class -> ClassInfo
        self.functions = {}     # (node id, signature) -> Function
        self.order = []         # Functions in completion order (callees first)
        self.model_errors = tuple(spec.model_errors)

    def refuse(self, fn, node, what):
        self.errors.append(f"{fn.where(node)}: {what}")

    def class_info(self, cls):
        if cls not in self.classes:
            self.classes[cls] = ClassInfo(cls, f"{cls.__name__}_t" if cls.__name__ not in
                                          {c.cls.__name__ for c in self.classes.values()} else
                                          f"{cls.__name__}_{len(self.classes)}_t")
        return self.classes[cls]


class CompiledModel:
    """The C source of a model (``source``) and what the build needs to know of it."""

    def __init__(self, source, file_name):
        self.source, self.file_name = source, file_name


#: the entry points of the continuous part: (spec attribute, what it returns, the C array it writes)
CONTINUOUS = (("derivatives", "states", "dx"), ("event_indicators", "indicators", "z"),
              ("on_event", "states", "x_new"), ("next_event_time", None, "next"))


def compile_spec(spec) -> CompiledModel:
    """The C source of ``spec``'s model over fmikit_model.h; raises CompileError listing every construct
    outside the subset.

    A spec with continuous states (``spec.states``, fmikit.continuous) gets its continuous part compiled
    too: the states are the model object's float attributes the declarations name, ``derivatives`` and
    ``event_indicators`` (model, time, states, inputs) write their values, ``on_event`` the states after
    the event, ``next_event_time(model, time)`` the time (compiled like ``evaluate``)."""
    if spec.has_arrays:      # the native layer's tables have one entry per declared variable
        raise CompileError([f"{spec.model_identifier}: array variables ("
                            + ", ".join(v.name for v in spec.variables if v.dimensions)
                            + ") are not compiled to native code"])
    untyped = [v for v in spec.variables if v.kind not in TABLE_KINDS]
    if untyped:              # a kind the value table has no row for: named here, before anything is compiled
        raise CompileError([f"{spec.model_identifier}: " + ", ".join(f"{v._what} {v.name} (kind {v.kind!r})"
                                                                      for v in untyped)
                            + " of a type compiled models do not hold"])
    mc = ModelCompiler(spec)
    glue = []
    cls = _configure(mc, spec, glue)
    if cls is not None:
        model = V("obj", "self", cls=cls)
        for what in ("evaluate", "advance"):
            if what == "advance" and isinstance(spec.advance, RK4):
                continue                  # the layer integrates the derivatives (fmikit_continuous.c)
            glue.append((what, _compile_entry_point(mc, spec, model, what, getattr(spec, what))))
        for what, n_of, _out in CONTINUOUS if spec.continuous else ():
            pyfunc = getattr(spec, what)
            if pyfunc is not None and (what != "event_indicators" or spec.indicators):
                glue.append((what, _compile_continuous(mc, spec, model, what, pyfunc)))
        tunable = [(vr, p) for vr, p in enumerate(spec.parameters) if p.tunable]
        if tunable:
            glue.append(("tune", _tune(mc, spec, model, tunable)))
    if mc.errors:
        raise CompileError(mc.errors)
    states = [s.attribute for s in spec.states]
    if states:
        fields = mc.class_info(cls).fields
        bad = [a for a in states if a not in fields or fields[a].kind != "float"]
        if bad:
            raise CompileError([f"{spec.model_identifier}: continuous state {', '.join(bad)} is not a float "
                                "attribute of the model object"])
    return CompiledModel(write(mc, spec, cls, glue, states), f"{spec.model_identifier}_model.c")


def _entry_function(name):
    """The Function of an entry point of fmikit_model.h (``model_<name>``): its Python function, if any,
    is set when known."""
    fn = Function(None, "", name, {}, {})
    fn.emit("int fk_e;")
    fn.emit("(void)fk_e;")
    return fn


def _configure(mc, spec, glue):
    """model_configure: the spec's ``model=`` factory (a lambda or a function whose body builds dicts of
    the parameters and ends with ``return ModelClass(...)``, which initializes the model object in
    place). The model class, or None after an error."""
    try:
        factory = spec.model
        if not isinstance(factory, types.FunctionType):
            raise Refused("the model factory is not a Python function")
        node, filename = function_node(factory)
        fn = Function(node, filename, "configure", factory.__globals__, closure_constants(factory))
        if len(node.args.args) != 1:
            raise Refused("a model factory with other than one parameter")
        fn.locals, fn.reassigned = assigned_names(node)
        fn.is_factory = True
        guards = []
        params = {p.name: table_value(vr, p, guards) for vr, p in enumerate(spec.parameters)}
        fn.vars[node.args.args[0].arg] = V("dict", items=params)
        fn.emit("int fk_e;")
        fn.emit("(void)fk_e;")
        mc.block(fn, function_body(node))
        guard_reads(fn, guards, 2)
        if fn.model_class is None:
            raise Refused("the model factory does not return `ModelClass(...)`")
        glue.append(("configure", fn))
        return fn.model_class
    except Refused as e:
        mc.errors.append(f"{spec.model_identifier}: model factory: {e}")
        return None


def _compile_entry_point(mc, spec, model, what, pyfunc):
    """model_evaluate (``calculate``, then ``evaluate``: the outputs and locals) or model_advance: a call of
    ``pyfunc(model, time, [h,] inputs)``."""
    fn = _entry_function(what)
    if pyfunc is None:
        fn.emit("return 0;")
        return fn
    n_params, n_inputs = len(spec.parameters), len(spec.inputs)
    first_input = n_params + len(spec.calculated_parameters)
    guards = []
    try:
        fn.node, fn.filename = function_node(pyfunc)
        inputs = table_inputs(first_input, spec.inputs, guards)
        args = [model, V("float", "time")] + ([V("float", "h")] if what == "advance" else []) + [inputs]
        before = len(mc.errors)
        if what == "evaluate" and len(spec.calculated_parameters):   # the calculated parameters, with the outputs
            calculated = mc.call_function(fn, spec.calculate, [model])
            _store_results(fn, spec.calculated_parameters, calculated, n_params, "calculate")
        result = mc.call_function(fn, pyfunc, args)
        if what == "evaluate" and len(mc.errors) == before:
            _store_results(fn, spec.outputs + spec.locals, result, first_input + n_inputs, what)
        fn.emit("return 0;")
        guard_reads(fn, guards, 2)
    except Refused as e:
        mc.errors.append(f"{spec.model_identifier}: {what}: {e}")
    return fn


def _results(result, n, what):
    """The ``n`` values of ``result`` (a tuple or array)."""
    if result.kind not in ("tuple", "array"):
        raise Refused(f"{what} returns a {result.kind}, not {n} values")
    return unpack(result, n)


def _store_results(fn, variables, result, first_vr, what):
    """Write the values ``result`` (a tuple or array) computed for ``variables`` (value references from
    ``first_vr``) into the table (:func:`fmikit.compiler.values.store_result`: the layer checks each number
    against its variable's type and range)."""
    for k, (o, var) in enumerate(zip(_results(result, len(variables), what), variables)):
        fn.emit(store_result(fn, first_vr + k, o, var, f"{what}: value {k}"))


def _compile_continuous(mc, spec, model, what, pyfunc):
    """model_<what> of the continuous part: ``pyfunc(model, time, states, inputs)`` writing its values into
    the layer's array (dx, z, x_new), or ``next_event_time(model, time)`` its time into ``*next``."""
    fn = _entry_function(what)
    _what, n_of, out = next(c for c in CONTINUOUS if c[0] == what)
    try:
        fn.node, fn.filename = function_node(pyfunc)
        first_input = len(spec.parameters) + len(spec.calculated_parameters)
        args = [model, V("float", "time")]
        if n_of is not None:
            states = V("array", "x", elem="float", length=len(spec.states), mutable=False)
            args += [states, table_inputs(first_input, spec.inputs)]
        before = len(mc.errors)
        result = mc.call_function(fn, pyfunc, args)
        if len(mc.errors) == before:
            if n_of is None:
                if not result.is_num:
                    raise Refused(f"{what} returns a {result.kind}, not a time")
                fn.emit(f"*{out} = {convert(fn, result, 'float').c};")
            else:
                for k, o in enumerate(_results(result, len(getattr(spec, n_of)), what)):
                    if not o.is_num:
                        raise Refused(f"{what}: value {k} is a {o.kind}")
                    fn.emit(f"{out}[{k}] = {convert(fn, o, 'float').c};")
        fn.emit("return 0;")
    except Refused as e:
        mc.errors.append(f"{spec.model_identifier}: {what}: {e}")
    return fn


def _tune(mc, spec, model, tunable):
    """model_tune: ``model.set_parameter(name, value)`` compiled for each tunable parameter (its name a
    constant, its value read from the table)."""
    fn = _entry_function("tune")
    _found, setter = class_member(model.cls, "set_parameter")
    try:
        if not isinstance(setter, types.FunctionType):
            raise Refused(f"tunable parameter {tunable[0][1].name}: the model class has no set_parameter(name, "
                          "value) written in Python")
        fn.node, fn.filename = function_node(setter)
        fn.emit("switch (vr) {")
        for vr, p in tunable:
            fn.emit(f"case {vr}: {{   /* {p.name} */")
            guards, at = [], len(fn.lines)
            mc.call_function(fn, setter, [model, V("str", py=p.name), table_value(vr, p, guards)])
            guard_reads(fn, guards, at)
            fn.emit("    return 0;")
            fn.emit("}")
        fn.emit("default:")
        fn.emit("    return 0;")
        fn.emit("}")
    except Refused as e:
        mc.errors.append(f"{spec.model_identifier}: set_parameter: {e}")
    return fn
