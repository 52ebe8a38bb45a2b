"""System structure: FMU instances, their model descriptions, connections, parameters, dependency graph.

A :class:`System` is checked when it is built and never changes afterwards; it runs no FMU. It can be
reused by any number of :class:`~fmikit.master.execution.Simulation` objects (with other parameter
values, steps or orderings): the model descriptions are read once here, and the FMUs are extracted once
per process (:mod:`fmikit.binding`).
"""
from __future__ import annotations

from pathlib import Path
from typing import Iterable, Mapping

from . import parameters as P
from .. import binding, types
from ..archive import ArchiveError, read_fmu_file
from ..types import article
from .errors import ConfigurationError


def split_ref(ref, what: str) -> tuple[str, str]:
    """'inst.var' (split at the first dot; variable names may contain dots) or ('inst', 'var')."""
    if isinstance(ref, (tuple, list)) and len(ref) == 2 and all(isinstance(x, str) for x in ref):
        return ref[0], ref[1]
    if isinstance(ref, str) and "." in ref:
        inst, var = ref.split(".", 1)
        if inst and var:
            return inst, var
    raise ConfigurationError(f"{what}: {ref!r} is not of the form 'instance.variable' or ('instance', 'variable')")


def unit_of(var) -> str | None:
    """The unit of a Real variable, from the variable or its declared type."""
    if var.unit:
        return var.unit
    if var.declaredType is not None and getattr(var.declaredType, "unit", None):
        return var.declaredType.unit
    return None


def _one_line(e: BaseException) -> str:
    text = " ".join(str(e).split())
    return f"{type(e).__name__}: {text}" if text else type(e).__name__


def read_model_description(inst: str, path: Path):
    """fmpy's description of the FMU at ``path``, in the master's vocabulary of types; a ConfigurationError
    of one line when it is missing, malformed (:func:`fmikit.archive.read_fmu_file`: not a zip, a member that
    would leave the extraction folder, an ill-formed description, another FMI version, ...), unreadable, or
    implements neither interface."""
    from fmpy import read_model_description as read

    if not path.is_file():
        raise ConfigurationError(f"instance '{inst}': FMU file {str(path)!r} does not exist")
    try:
        read_fmu_file(path)
    except ArchiveError as e:
        raise ConfigurationError(f"instance '{inst}': {path.name}: {e.line}") from None
    try:
        md = read(str(path), validate=False)
    except Exception as e:  # noqa: BLE001 - any reading problem is a configuration error
        raise ConfigurationError(f"instance '{inst}': cannot read the model description of {path}: "
                                 f"{_one_line(e)}") from e
    try:
        binding.api_of(md)
    except ValueError as e:
        raise ConfigurationError(f"instance '{inst}': {e}") from e
    if md.coSimulation is None and md.modelExchange is None:
        raise ConfigurationError(f"instance '{inst}': {path.name} implements neither Co-Simulation nor "
                                 "Model Exchange")
    if binding.api_of(md) is binding.FMI3:
        _unsigned_bounds(path, md)
    binding.speak_fmi2_types(md)
    return md


#: (FMU path, size, mtime_ns, member) -> whether the archive holds the member: a campaign instantiates the
#: same FMUs in every run, and reading a zip's directory costs more than a short run's set-up otherwise
_BINARY_PRESENT: dict[tuple, bool] = {}


def check_binary(inst: str, path: Path, md, interface: str):
    """ConfigurationError unless the FMU holds a binary of ``interface`` for this platform (the path FMI
    2.0 / FMI 3.0 give it: binaries/<platform>/<modelIdentifier><extension>)."""
    import os
    import zipfile

    from fmpy import platform, platform_tuple, sharedLibraryExtension
    folder = platform_tuple if binding.api_of(md) is binding.FMI3 else platform
    name = f"binaries/{folder}/{binding.interface_of(md, interface).modelIdentifier}{sharedLibraryExtension}"
    try:
        st = os.stat(path)
        key = (str(path), st.st_size, st.st_mtime_ns, name)
        present = _BINARY_PRESENT.get(key)
        if present is None:
            with zipfile.ZipFile(path) as z:
                present = _BINARY_PRESENT[key] = name in z.namelist()
    except (zipfile.BadZipFile, OSError) as e:
        raise ConfigurationError(f"instance '{inst}': {path} is not a readable zip file: {_one_line(e)}") from e
    if not present:
        raise ConfigurationError(f"instance '{inst}': {path.name} has no binary for this platform ({name} is "
                                 "missing)")


def _unsigned_bounds(path: Path, md):
    """The ``min``/``max`` of the UInt8 ... UInt64 variables, which fmpy 0.3.32 does not read (it reads them
    of the types whose name starts with "Float" or "Int"), from the description itself."""
    import xml.etree.ElementTree as ET
    import zipfile
    unsigned = {v.name: v for v in md.modelVariables if v.type.startswith("UInt")}
    if not unsigned:
        return
    with zipfile.ZipFile(path) as z:
        variables = ET.fromstring(z.read("modelDescription.xml")).find("ModelVariables")
    for e in variables if variables is not None else ():
        v = unsigned.get(e.get("name"))
        if v is not None:
            v.min = v.min if v.min is not None else e.get("min")
            v.max = v.max if v.max is not None else e.get("max")


#: the kinds the master reads, sets, connects and records (FMI 2.0 type names: those the binding reads)
KINDS = tuple(binding.FMI3_KINDS.values())


def _mismatch(source: str, target: str) -> str:
    """Why an output of type ``source`` is not connected to an input of type ``target``."""
    s, t = types.BY_NAME[source], types.BY_NAME[target]
    if s.is_float and t.is_float or s.is_integer and t.is_integer and "enumeration" not in (s.kind, t.kind):
        return f"{article(target)} does not hold every {source} value exactly"
    return "an output goes to an input of its own type, a Float32 to a Float64, an integer to a wider one"


def _items(var):
    """The (name, value) items of an Enumeration variable's declared type."""
    t = var.declaredType
    return [(i.name, int(i.value)) for i in (t.items if t is not None else ())]


class Element:
    """One element of an FMI 3.0 array variable, under its scalarized name (``q[1]``, ``m[1,2]``:
    :func:`fmikit.spec.scalar_names`): the array's declaration (value reference, unit, causality, ...),
    ``array`` the fmpy variable, ``element`` its position (row-major, from 0) and ``size`` the array's."""

    def __init__(self, array, name: str, element: int, size: int):
        self.array, self.name, self.element, self.size = array, name, element, size
        self.dimensions = None

    def __getattr__(self, attr):
        return getattr(self.array, attr)


def array_elements(var) -> list[Element]:
    """The elements of an FMI 3.0 array variable ``var`` in value order (its dimensions fixed, or set by
    structural parameters: their start values, :func:`fmikit.binding.dimensions_of`)."""
    from ..spec import scalar_names
    dims = binding.dimensions_of(var)
    names = scalar_names(var.name, dims)
    return [Element(var, n, k, len(names)) for k, n in enumerate(names)]


def read_open_bounds(path: Path) -> dict:
    """{name: (min_open, max_open)} of the FMU's variables with an open bound (fmikit's annotation)."""
    import zipfile

    from ..modeldescription import open_bounds_of
    with zipfile.ZipFile(path) as z:
        return open_bounds_of(z.read("modelDescription.xml"))


class System:
    """FMU instances, connections and parameter/start values, checked on construction.

    fmus:        {instance name: path to .fmu}
    connections: [("src.out", "dst.in"), ...] or [(("src", "out"), ("dst", "in")), ...]
    parameters:  {inst: {name: value}} (the parameter model, :mod:`fmikit.master.parameters`; the flat
                 spelling {"inst.name": value} is accepted too); parameters or inputs, set before
                 fmi2EnterInitializationMode, checked against type, causality, variability and min/max.
    allow_unconnected: False (every input must be connected), True (any input may be left unconnected), or
                 an iterable of "inst.var" names that may stay unconnected.

    model_exchange: the instances run through their Model Exchange interface (an iterable of instance
                 names, or True: every FMU that has one); the master integrates them
                 (:mod:`fmikit.master.model_exchange`). An FMU with both interfaces runs as Co-Simulation
                 unless named here; an FMU with Model Exchange only always runs through it.

    Attributes: ``fmus`` {inst: Path}, ``model_descriptions`` {inst: fmpy ModelDescription},
    ``interfaces`` {inst: "CoSimulation" or "ModelExchange"},
    ``connections`` [((src inst, output), (dst inst, input))], ``fed_by`` {(inst, input): (inst, output)},
    ``parameters`` {inst: {name: typed value}}, ``dependencies`` {(inst, output): [inputs it depends on]},
    ``levels`` {(inst, output): topological level of every connected output}.
    """

    def __init__(self, fmus: Mapping[str, str | Path], connections: Iterable = (),
                 parameters: Mapping | None = None, allow_unconnected: bool | Iterable[str] = False,
                 model_exchange: bool | Iterable[str] = ()):
        if not isinstance(fmus, Mapping) or not fmus:
            raise ConfigurationError("the system has no FMU instances (fmus: {instance name: path to .fmu})")
        self.fmus: dict[str, Path] = {}
        self.model_descriptions = {}
        #: {inst: fmikit.binding.FMI2 or FMI3}: the API each instance is driven through
        self.apis: dict = {}
        self._vars: dict[str, dict] = {}
        #: {inst: {name: (min_open, max_open)}}: the open bounds an fmikit FMU declares
        self.open_bounds: dict[str, dict] = {}
        for inst, path in fmus.items():
            if not isinstance(inst, str) or not inst or "." in inst:
                raise ConfigurationError(f"instance name {inst!r} must be a non-empty string without '.'")
            path = Path(path)
            md = read_model_description(inst, path)
            self.fmus[inst] = path
            self.model_descriptions[inst] = md
            self.apis[inst] = binding.api_of(md)
            self._vars[inst] = {}
            for v in md.modelVariables:
                try:
                    binding.size_of(v)
                except ValueError as e:
                    raise ConfigurationError(f"instance '{inst}': {e}") from e
                self._vars[inst][v.name] = v
            # an FMI 3.0 Float64 array is connected whole or by its elements' scalarized names: each
            # element is a variable of its own here, read and set with the whole array
            for v in md.modelVariables:
                if v.type == "Real" and getattr(v, "dimensions", None):
                    for e in array_elements(v):
                        if e.name in self._vars[inst]:
                            raise ConfigurationError(f"instance '{inst}': the element {e.name} of the array "
                                                     f"{v.name} has the name of another variable")
                        self._vars[inst][e.name] = e
            self.open_bounds[inst] = read_open_bounds(path)
        self.interfaces = self._interfaces(model_exchange)
        self._arrays = {(inst, v.array.name) for inst, vs in self._vars.items() for v in vs.values()
                        if isinstance(v, Element)}
        self.connections, self.fed_by = self._connections(connections)
        self._check_unconnected(allow_unconnected)
        self.parameters = self.check_parameters(parameters)
        self.dependencies = self._dependencies()
        self.levels = self._levels()

    def _interfaces(self, model_exchange) -> dict[str, str]:
        """{inst: interface}: Model Exchange where asked (or the only one), else Co-Simulation."""
        if model_exchange is True:
            asked = {inst for inst, md in self.model_descriptions.items() if md.modelExchange is not None}
        elif model_exchange is None or model_exchange is False:
            asked = set()
        elif isinstance(model_exchange, str) or not isinstance(model_exchange, Iterable):
            raise ConfigurationError(f"model_exchange must be True or a list of instance names, got {model_exchange!r}")
        else:
            asked = set(model_exchange)
            if not all(isinstance(a, str) for a in asked):
                raise ConfigurationError(f"model_exchange must be True or a list of instance names, got "
                                         f"{model_exchange!r}")
        out = {}
        for inst in sorted(asked - set(self.fmus), key=str):
            raise ConfigurationError(f"model_exchange: unknown instance {inst!r} (known: {', '.join(self.fmus)})")
        for inst, md in self.model_descriptions.items():
            if inst in asked and md.modelExchange is None:
                raise ConfigurationError(f"model_exchange: instance '{inst}': {self.fmus[inst].name} has no Model "
                                         "Exchange interface")
            me = inst in asked or md.coSimulation is None
            out[inst] = binding.MODEL_EXCHANGE if me else binding.CO_SIMULATION
        return out

    def model_identifier(self, inst: str) -> str:
        """The model identifier of the interface ``inst`` runs through."""
        return binding.interface_of(self.model_descriptions[inst], self.interfaces[inst]).modelIdentifier

    # -- checks ----------------------------------------------------------------------------------------------

    def _lookup(self, ref: tuple[str, str], label: str, whole: bool = False):
        """The variable ``ref`` names (ConfigurationError if none, or of a type or size the master does
        not read); ``whole``: an FMI 3.0 Float64 array is accepted (a connection or allow_unconnected)."""
        inst, name = ref
        if inst not in self._vars:
            raise ConfigurationError(f"{label}: unknown instance '{inst}' (known: {', '.join(self._vars)})")
        v = self._vars[inst].get(name)
        if v is None:
            raise ConfigurationError(f"{label}: instance '{inst}' has no variable '{name}'")
        if v.type not in KINDS:
            why = types.UNSUPPORTED_FMI3.get(v.type, f"it reads {', '.join(binding.FMI3_KINDS)}")
            raise ConfigurationError(f"{label}: {inst}.{name} is of FMI 3.0 type {v.type}, which the master "
                                     f"does not read or set ({why})")
        if binding.size_of(v) != 1 and not (whole and self.elements(inst, name) != [name]):
            if self.elements(inst, name) == [name]:
                raise ConfigurationError(f"{label}: {inst}.{name} is an array of {v.type} values, which the "
                                         "master does not read or set (it connects Float64 arrays)")
            raise ConfigurationError(f"{label}: {inst}.{name} is an array, which the master reads and sets "
                                     "only in a connection; name its elements "
                                     + ", ".join(f"{inst}.{n}" for n in self.elements(inst, name)))
        return v

    def elements(self, inst: str, name: str) -> list[str]:
        """The names of the elements of ``inst.name`` when it is an FMI 3.0 Float64 array (of an element:
        those of its array), else ``[name]``."""
        v = self._vars[inst].get(name)
        array = getattr(v, "array", v)
        if v is None or not getattr(array, "dimensions", None) or v.type != "Real":
            return [name]
        return [e.name for e in array_elements(array)] if (inst, array.name) in self._arrays else [name]

    def is_element(self, inst: str, name: str) -> bool:
        return isinstance(self._vars[inst].get(name), Element)

    def check_parameters(self, parameters: Mapping | None) -> P.Parameters:
        """``parameters`` checked and typed as ``{inst: {name: value}}`` (ConfigurationError otherwise)."""
        ids = {inst: self.model_identifier(inst) for inst in self.model_descriptions}
        return P.check(parameters, self._lookup_settable, ids, self.open_bounds)

    def _lookup_settable(self, ref, label):
        v = self._lookup(ref, label)
        if isinstance(v, Element):
            raise ConfigurationError(f"{label}: {ref[0]}.{ref[1]} is an element of the FMI 3.0 array "
                                     f"{ref[0]}.{v.array.name}, which the master sets only from a connection")
        return v

    def _connections(self, connections):
        checked: list[tuple[tuple[str, str], tuple[str, str]]] = []
        fed_by: dict[tuple[str, str], tuple[str, str]] = {}
        for conn in connections:
            if not (isinstance(conn, (tuple, list)) and len(conn) == 2):
                raise ConfigurationError(f"connection {conn!r} is not a pair (source, target)")
            src = split_ref(conn[0], f"connection {conn!r} source")
            dst = split_ref(conn[1], f"connection {conn!r} target")
            label = f"connection {src[0]}.{src[1]} -> {dst[0]}.{dst[1]}"
            sv = self._lookup(src, label + ": source", whole=True)
            dv = self._lookup(dst, label + ": target", whole=True)
            if sv.causality != "output":
                raise ConfigurationError(f"{label}: source {src[0]}.{src[1]} has causality "
                                         f"'{sv.causality}', must be an output")
            if dv.causality != "input":
                raise ConfigurationError(f"{label}: target {dst[0]}.{dst[1]} has causality "
                                         f"'{dv.causality}', must be an input")
            if not types.holds(types.BY_NAME[dv.type], types.BY_NAME[sv.type]):
                raise ConfigurationError(f"{label}: type mismatch ({sv.type} -> {dv.type}); "
                                         + _mismatch(sv.type, dv.type))
            if sv.type == "Enumeration" and _items(sv) != _items(dv):
                raise ConfigurationError(f"{label}: the enumerations differ ({_items(sv)} -> {_items(dv)})")
            su, du = unit_of(sv), unit_of(dv)
            if su is not None and du is not None and su != du:
                raise ConfigurationError(f"{label}: unit mismatch ('{su}' -> '{du}')")
            # a whole array: its elements in order, to those of an array of the same size
            src_names, dst_names = self._whole(src, sv), self._whole(dst, dv)
            if len(src_names) != len(dst_names) or (src_names == [src[1]]) != (dst_names == [dst[1]]):
                raise ConfigurationError(f"{label}: size mismatch ({src[0]}.{src[1]} has {len(src_names)} "
                                         f"value(s), {dst[0]}.{dst[1]} {len(dst_names)}; connect an array "
                                         "to one of the same size, or the arrays' elements by name)")
            for s_name, d_name in zip(src_names, dst_names):
                s_ref, d_ref = (src[0], s_name), (dst[0], d_name)
                if d_ref in fed_by:
                    other = fed_by[d_ref]
                    raise ConfigurationError(f"{label}: input {dst[0]}.{d_name} is fed twice "
                                             f"(also by {other[0]}.{other[1]})")
                fed_by[d_ref] = s_ref
                checked.append((s_ref, d_ref))
        # an FMI 3.0 array input is set whole: each of its elements is connected, or none
        for inst, name in sorted(self._arrays):
            v = self._vars[inst][name]
            if v.causality == "input":
                names = self.elements(inst, name)
                fed = [n for n in names if (inst, n) in fed_by]
                if fed and len(fed) != len(names):
                    missing = ", ".join(f"{inst}.{n}" for n in names if (inst, n) not in fed_by)
                    raise ConfigurationError(f"the FMI 3.0 array input {inst}.{name} is set whole: connect "
                                             f"its elements {missing} too")
        return checked, fed_by

    def _whole(self, ref, var) -> list[str]:
        """The element names of ``ref`` if it names a whole FMI 3.0 array, else ``[its name]``."""
        return self.elements(*ref) if ref in self._arrays else [ref[1]]

    def _check_unconnected(self, allow_unconnected):
        if allow_unconnected is True:
            return
        allowed = set()
        if allow_unconnected not in (False, None):
            allowed = {split_ref(r, "allow_unconnected") for r in allow_unconnected}
            for ref in list(allowed):
                self._lookup(ref, "allow_unconnected", whole=True)
                allowed |= {(ref[0], n) for n in self._whole(ref, None)}
        # an FMI 3.0 array is listed as its elements
        missing = [f"{inst}.{v.name}" for inst, vs in self._vars.items() for v in vs.values()
                   if v.causality == "input" and (inst, v.name) not in self._arrays
                   and (inst, v.name) not in self.fed_by and (inst, v.name) not in allowed]
        if missing:
            raise ConfigurationError("unconnected inputs: " + ", ".join(missing)
                                     + " (connect them or pass allow_unconnected=True / a list of names)")

    # -- dependency graph ------------------------------------------------------------------------------------

    def _dependencies(self) -> dict[tuple[str, str], list[str]]:
        """{(inst, output): [input names it depends on directly]} with the FMI 2.0 default (all inputs)."""
        deps = {}
        for inst, md in self.model_descriptions.items():
            def each(names):   # an FMI 3.0 array: its elements (each depends on every element it names)
                return [e for n in names for e in self._whole((inst, n), None)]
            inputs = each(v.name for v in md.modelVariables if v.causality == "input")
            for unknown in md.outputs:
                on = (list(inputs) if unknown.dependencies is None
                      else each(d.name for d in unknown.dependencies if d.causality == "input"))
                for out in self._whole((inst, unknown.variable.name), None):
                    deps[(inst, out)] = list(on)
            # an output missing from ModelStructure (FMI 2.0 requires it listed) gets the default
            for v in self._vars[inst].values():
                if v.causality == "output" and (inst, v.name) not in deps and (inst, v.name) not in self._arrays:
                    deps[(inst, v.name)] = list(inputs)
        return deps

    def _levels(self) -> dict[tuple[str, str], int]:
        """Topological level of every connected source output (0: no feedthrough from a connected input)."""
        order = list(self.fmus)
        sources = sorted({src for src, _ in self.connections}, key=lambda p: (order.index(p[0]), p[1]))
        preds = {s: [self.fed_by[(s[0], i)] for i in self.dependencies.get(s, []) if (s[0], i) in self.fed_by]
                 for s in sources}
        level: dict = {}
        visiting: list = []

        def visit(node):
            if node in level:
                return level[node]
            if node in visiting:
                cycle = visiting[visiting.index(node):] + [node]
                raise ConfigurationError("algebraic loop through direct feedthrough: "
                                         + " -> ".join(f"{a}.{b}" for a, b in cycle))
            visiting.append(node)
            lv = 1 + max((visit(p) for p in preds[node]), default=-1)
            visiting.pop()
            level[node] = lv
            return lv

        for s in sources:
            visit(s)
        return level

    # -- queries ---------------------------------------------------------------------------------------------

    def value_reference(self, inst: str, name: str) -> int:
        """The value reference of ``inst.name`` (of an FMI 3.0 array's element: the array's)."""
        return self._vars[inst][name].valueReference

    def value_order(self, inst: str, name: str) -> tuple[int, int]:
        """(value reference, element): the order of the values of a get or set of ``inst``."""
        v = self._vars[inst][name]
        return v.valueReference, getattr(v, "element", 0)

    def call_value_references(self, inst: str, names) -> list[int]:
        """The value references of a get or set of ``names`` (in value order; an FMI 3.0 array's elements
        complete and consecutive): one per scalar, one per array."""
        return [self._vars[inst][n].valueReference for n in names if getattr(self._vars[inst][n], "element", 0) == 0]

    def real_outputs(self) -> list[str]:
        """"inst.var" of every Real output, in system order."""
        return [f"{inst}.{n}" for inst, md in self.model_descriptions.items()
                for v in md.modelVariables if v.causality == "output" and v.type == "Real"
                for n in self._whole((inst, v.name), None)]

    def outputs(self) -> list[str]:
        """"inst.var" of every output the master reads (Real first, then the other kinds; an FMI 3.0 array
        as its elements), in system order; outputs of a type the master does not read are left out."""
        real, other = [], []
        for inst, md in self.model_descriptions.items():
            for v in md.modelVariables:
                if v.causality != "output" or v.type not in KINDS:
                    continue
                if v.type == "Real":
                    real += [f"{inst}.{n}" for n in self._whole((inst, v.name), None)]
                elif binding.size_of(v) == 1:
                    other.append(f"{inst}.{v.name}")
        return real + other

    @property
    def me_instances(self) -> list[str]:
        """The instances run through Model Exchange."""
        return [inst for inst, i in self.interfaces.items() if i == binding.MODEL_EXCHANGE]

    @property
    def can_get_and_set_state(self) -> bool:
        return all(binding.interface_of(md, self.interfaces[inst]).canGetAndSetFMUstate
                   for inst, md in self.model_descriptions.items())
