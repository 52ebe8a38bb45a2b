"""modelDescription.xml of an :class:`~fmikit.spec.FmuSpec`, FMI 2.0 or FMI 3.0, written in one pass.

:func:`write` is the one writer of every fmikit FMU, Python or native: from the spec, the FMI version,
the binary that carries the FMU (:data:`PYTHON` or :data:`NATIVE`: its capability flags,
:data:`CAPABILITIES`), the interfaces it implements (Co-Simulation and/or Model Exchange, the latter from
the spec's continuous part, :mod:`fmikit.continuous`), the generation tool, the files that enter the
content hash and, for a native FMI 2.0 FMU, the C files it ships, it gives the final document. Nothing
edits it afterwards.

The spec's rules come from their one place each: causality, variability and initial from
:func:`fmikit.spec.variability` / :func:`fmikit.spec.initial`, a type's element name and the text of its
values from :mod:`fmikit.types`, units and their base units from :mod:`fmikit.units`.

* Value references follow the spec's variable order (parameters, calculated parameters, inputs, outputs,
  locals, then the locals of the continuous part: ``der(<state>)`` of each state that names no
  derivative variable, and the event indicators): those of its scalars, 0..n-1
  (:attr:`fmikit.spec.FmuSpec.scalar_variables`), so both versions, the slave's value table and a native
  variable table agree. FMI 2.0 writes an array as its scalars (``q[1]``, ``q[2]``), each with the array's
  declaration; FMI 3.0 as one variable with a ``<Dimension>`` per dimension, the value reference of its
  first scalar (:meth:`fmikit.spec.FmuSpec.value_references`) and the list of its scalars' starts, and
  after every variable the independent variable ``time`` (:func:`time_value_reference`).
* Every float variable has its unit (with a UnitDefinition; FMI 3.0 also defines ``s`` of ``time``),
  parameters and inputs their start and min/max, a strict end of a bound also the ``fmikit`` annotation
  (:func:`open_bounds`), enumerations their TypeDefinition. With Model Exchange a state has its
  ``nominal`` (and ``reinit="true"`` when the spec has an ``on_event``), a derivative its ``derivative``
  (the state's index in FMI 2.0, its value reference in FMI 3.0), and FMI 2.0 counts the event
  indicators (``numberOfEventIndicators``).
* ModelStructure: each output with its declared input dependencies (with Model Exchange also its states:
  a state output on itself, another on every state); the state derivatives on the states and inputs
  their states declare (every one by default); the initial unknowns, i.e. the outputs, the calculated
  parameters and, with Model Exchange, the states and their derivatives (FMI 2.0: depending on every
  known, as it allows in initialization mode; FMI 3.0: an output on every parameter and its declared
  inputs, a calculated parameter or a local state on every parameter, a derivative on every known); FMI
  3.0's ``<EventIndicator>`` elements.
* The GUID (FMI 2.0) or instantiationToken (FMI 3.0) is :func:`content_token`: a hash of the document
  (with an empty token) and of the files given, so it changes exactly when the FMU's content does and
  two builds of the same content agree byte for byte.
"""

import hashlib
import uuid
from xml.etree.ElementTree import Element, SubElement, fromstring

from .spec import Output, SpecError, initial, variability
from .types import BY_KIND, element
from .units import base_units

#: the FMI versions the writer writes
FMI_VERSIONS = (2, 3)

#: the binaries an fmikit FMU may carry: the Python FMU's (fmi2_python.c, fmi3_python.c: the spec runs
#: in the interpreter it starts) and the native layer (fmikit_layer.c with fmi2_cs.c or fmi3_cs.c, and
#: fmi2_me.c or fmi3_me.c: the spec's model compiled to C)
PYTHON, NATIVE = "python", "native"

#: the interfaces, by their element names
CS, ME = "CoSimulation", "ModelExchange"

_ = None
#: the Python binary needs the interpreter that runs the spec; a native one needs nothing
_NEEDS_TOOL = {PYTHON: True, NATIVE: False}

#: Every capability flag fmikit writes, one row per flag in the order of the standard's schemas: its name
#: in FMI 2.0 and in FMI 3.0 (None: that version has no such flag), then its value in each interface of
#: each version, either one for both binaries or {binary: value}; None: not written (the default holds).
#: Every interface has FMU state. A Co-Simulation step is one call of the model's advance or of the
#: toolkit's integrator (fmikit.continuous.RK4): no event mode, no early return. Model Exchange (the
#: binaries of ME_BINARIES) needs no completed integrator step (there are no step events) and evaluates
#: no discrete states apart from the event iteration.
CAPABILITIES = (
    # FMI 2.0 name, FMI 3.0 name                                          FMI 2.0 CS, ME          FMI 3.0 CS, ME
    ("needsExecutionTool", "needsExecutionTool",                          _NEEDS_TOOL, {PYTHON: True},
                                                                          _NEEDS_TOOL, _NEEDS_TOOL),
    ("completedIntegratorStepNotNeeded", _,                               _, True,                 _, _),
    ("canHandleVariableCommunicationStepSize",
     "canHandleVariableCommunicationStepSize",                            True, _,                 True, _),
    ("canInterpolateInputs", _,                                           False, _,                _, _),
    ("canBeInstantiatedOnlyOncePerProcess",
     "canBeInstantiatedOnlyOncePerProcess",                               False, False,            False, False),
    ("canNotUseMemoryManagementFunctions", _,                             True, True,              _, _),
    ("canGetAndSetFMUstate", "canGetAndSetFMUState",                      True, True,              True, True),
    ("canSerializeFMUstate", "canSerializeFMUState",                      True, True,              True, True),
    ("providesDirectionalDerivative", "providesDirectionalDerivative",    {NATIVE: False}, False,  False, False),
    (_, "providesAdjointDerivatives",                                     _, _,                    False, False),
    (_, "providesPerElementDependencies",                                 _, _,                    _, False),
    (_, "needsCompletedIntegratorStep",                                   _, _,                    _, False),
    (_, "providesEvaluateDiscreteStates",                                 _, _,                    _, False),
    (_, "providesIntermediateUpdate",                                     _, _,                    False, _),
    (_, "mightReturnEarlyFromDoStep",                                     _, _,                    False, _),
    (_, "canReturnEarlyAfterIntermediateUpdate",                          _, _,                    False, _),
    (_, "hasEventMode",                                                   _, _,                    False, _),
)
#: the binaries that implement Model Exchange (fmi2_me.c, fmi3_me.c over the native layer)
ME_BINARIES = frozenset({NATIVE})
_COLUMNS = {(2, CS): 2, (2, ME): 3, (3, CS): 4, (3, ME): 5}

_REAL, _BOOLEAN = BY_KIND["real"], BY_KIND["bool"]

#: name of the independent variable of FMI 3.0 (it requires exactly one)
TIME = "time"

#: the tool annotation of a variable with an open (strict) bound: min/max are inclusive, so the strict
#: ends, which the toolkit checks, are written as an annotation of the variable
ANNOTATION_TOOL = "fmikit"

#: elements closed by "/>" with no space before it: the File entries of <SourceFiles>, as native FMI 2.0
#: FMUs have always written them (their GUIDs hash the text); every other empty element ends in " />"
_TIGHT = frozenset({"File"})


class DescriptionError(ValueError):
    """The description cannot be written (a version or binary fmikit has not, a state that is none)."""


def capabilities(fmi_version, interface, binary):
    """{flag: "true"/"false"} of ``interface`` (:data:`CS`, :data:`ME`) of FMI ``fmi_version`` carried by
    ``binary``, in the schema's order (:data:`CAPABILITIES`)."""
    column, out = _COLUMNS[fmi_version, interface], {}
    for row in CAPABILITIES:
        value = row[column]
        if isinstance(value, dict):
            value = value.get(binary)
        if value is not None:
            out[row[fmi_version - 2]] = _BOOLEAN.text(value)
    return out


def content_token(document, files=()):
    """The GUID / instantiationToken ``{uuid}`` of ``document`` (the description with an empty token)
    and of ``files``, (archive or source name, bytes) pairs: a UUID of their SHA-256."""
    digest = hashlib.sha256(document)
    for name, data in sorted(files, key=lambda f: f[0]):
        digest.update(name.encode("utf-8") + b"\0" + data + b"\0")
    return "{" + str(uuid.UUID(bytes=digest.digest()[:16], version=5)) + "}"


def time_value_reference(spec):
    """The FMI 3.0 value reference of ``time``: after every scalar of the spec (the locals of its continuous
    part included)."""
    return len(spec.scalar_variables)


def write(spec, fmi_version=2, binary=PYTHON, generation_tool="fmikit", files=(), interfaces=(CS,),
          source_files=()):
    """The modelDescription.xml bytes of ``spec`` for FMI ``fmi_version`` (2 or 3).

    binary: :data:`PYTHON` or :data:`NATIVE`, whose capability flags the interfaces declare.
    generation_tool: the ``generationTool`` attribute.
    files: (name, bytes) of every file hashed into the GUID / instantiationToken with the document (a
        Python FMU: every other file of its archive; a native one: every source compiled into it).
    interfaces: the interfaces the FMU implements, :data:`CS` and/or :data:`ME` (Model Exchange: the
        spec's continuous part, :mod:`fmikit.continuous`).
    source_files: the C files a native FMI 2.0 FMU ships in ``sources/`` (its ``<SourceFiles>``).
    """
    interfaces = _check(spec, fmi_version, binary, interfaces, source_files)
    me = ME in interfaces
    token = "guid" if fmi_version == 2 else "instantiationToken"
    root = _root(spec, fmi_version, token, generation_tool, me)
    if me:
        SubElement(root, ME, {"modelIdentifier": spec.model_identifier, **capabilities(fmi_version, ME, binary)})
    if CS in interfaces:
        cs = SubElement(root, CS, {"modelIdentifier": spec.model_identifier,
                                   **capabilities(fmi_version, CS, binary)})
        if source_files:
            listed = SubElement(cs, "SourceFiles")
            for name in source_files:
                SubElement(listed, "File", {"name": name})
    _units(root, spec, fmi_version)
    _type_definitions(root, spec, fmi_version)
    categories = SubElement(root, "LogCategories")
    for status in ("Warning", "Discard", "Error", "Fatal"):
        SubElement(categories, "Category", {"name": f"logStatus{status}",
                                            "description": f"Log messages with fmi{fmi_version}{status} status."})
    SubElement(categories, "Category", {"name": "logAll", "description": "Log all messages."})
    if spec.default_experiment is not None:
        start, stop, step = spec.default_experiment
        SubElement(root, "DefaultExperiment", {"startTime": _REAL.text(start), "stopTime": _REAL.text(stop),
                                               "stepSize": _REAL.text(step)})
    if fmi_version == 2:
        _structure2(root, spec, _variables2(root, spec, me), me)
    else:
        _variables3(root, spec, me)
        _structure3(root, spec, me)
    root.set(token, content_token(_serialize(root), files))
    return _serialize(root)


def _check(spec, fmi_version, binary, interfaces, source_files):
    """The interfaces, checked (a DescriptionError says what cannot be written)."""
    if fmi_version not in FMI_VERSIONS:
        raise DescriptionError(f"fmi_version={fmi_version!r}: expected 2 or 3")
    if binary not in _NEEDS_TOOL:
        raise DescriptionError(f"binary={binary!r}: expected {PYTHON!r} or {NATIVE!r}")
    try:
        spec.require_fmi_version(fmi_version)      # the one check and message (FMI 2.0 has no Float32, ...)
    except SpecError as e:
        raise DescriptionError(str(e)) from None
    if source_files and fmi_version != 2:
        raise DescriptionError("FMI 3.0 lists no source files in the model description")
    interfaces = tuple(dict.fromkeys(interfaces))
    if not interfaces or any(i not in (CS, ME) for i in interfaces):
        raise DescriptionError(f"interfaces={interfaces!r}: {CS!r} and/or {ME!r}")
    if source_files and CS not in interfaces:
        raise DescriptionError("source files are listed in the CoSimulation element: a Model Exchange only FMU "
                               "ships none")
    if ME in interfaces:
        if binary not in ME_BINARIES:
            raise DescriptionError(f"the {binary} binary implements Co-Simulation only: no Model Exchange "
                                   "(a native build has it: --native)")
        if not spec.continuous:
            raise DescriptionError(f"{spec.model_identifier} declares no continuous states: no Model Exchange "
                                   "(states=[ContinuousState(...)], fmikit.continuous)")
    for v in spec.model_exchange_locals:
        try:
            base_units(v.unit)
        except ValueError as e:
            raise DescriptionError(f"{spec.model_identifier}: {v.name}: {e}") from None
    return interfaces


def _root(spec, fmi_version, token, generation_tool, me):
    root = Element("fmiModelDescription", {
        "fmiVersion": f"{fmi_version}.0",
        "modelName": spec.model_identifier,
        token: "",
        "description": spec.description,
        "author": spec.author,
        "version": spec.version,
        "copyright": spec.copyright,
        "license": spec.license,
        "generationTool": generation_tool,
        "variableNamingConvention": "structured",
    })
    if fmi_version == 2:    # FMI 3.0 declares event indicators in ModelStructure
        root.set("numberOfEventIndicators", str(len(spec.indicators) if me else 0))
    for key in ("author", "copyright", "license", "description"):
        if not root.get(key):
            del root.attrib[key]
    return root


def _units(root, spec, fmi_version):
    used = {v.unit for v in spec.variables if BY_KIND[v.kind].is_float}     # an array's scalars share its unit
    if fmi_version == 3:
        used.add("s")       # the unit of time
    units = SubElement(root, "UnitDefinitions")
    for u in sorted(used):
        SubElement(SubElement(units, "Unit", {"name": u}), "BaseUnit", {k: str(e) for k, e in base_units(u).items()})


def _with_description(attrs, description):
    if description:
        attrs["description"] = description
    return attrs


def _type_definitions(root, spec, fmi_version):
    """FMI 2.0: <SimpleType> holding the type's element; FMI 3.0: the element named <type>Type."""
    if not spec.enumerations:
        return
    defs = SubElement(root, "TypeDefinitions")
    row = BY_KIND["enumeration"]
    for enum in spec.enumerations:
        attrs = _with_description({"name": enum.name}, enum.description)
        if fmi_version == 2:
            items = SubElement(SubElement(defs, "SimpleType", attrs), element(row, 2))
        else:
            items = SubElement(defs, element(row, 3) + "Type", attrs)
        for name, value, desc in enum.items:
            SubElement(items, "Item", _with_description({"name": name, "value": row.text(value)}, desc))


def _starts_as_children(row, fmi_version):
    """FMI 3.0 gives String and Binary starts as <Start value=...> children (one per value), the other
    types as a start attribute (a list for an array); FMI 2.0 as an attribute."""
    return fmi_version == 3 and row.python in (str, bytes)


def _declaration(v, value_reference, fmi_version, continuous=None):
    """(variable attributes, type attributes) of a spec variable, in the order FMI 2.0 writes them on
    <ScalarVariable> and on its type element, and FMI 3.0 on its one element. ``continuous``: the
    :class:`_Continuous` part of a description with Model Exchange (a state's nominal and reinit, a
    derivative's state)."""
    row = BY_KIND[v.kind]
    head = _with_description({"name": v.name, "valueReference": str(value_reference)}, v.description)
    head["causality"] = v.causality
    head["variability"] = variability(v)
    if initial(v) is not None and v.causality != "parameter":
        head["initial"] = initial(v)
    body = {}
    if v.enumeration is not None:
        body["declaredType"] = v.enumeration.name
    if v.start is not None and v.causality in ("parameter", "input") and not _starts_as_children(row, fmi_version):
        body["start"] = " ".join([row.text(v.start)] * v.size)
    if row.is_float:
        body["unit"] = v.unit
    if row.ordered:
        if v.min is not None:
            body["min"] = row.text(v.min)
        if v.max is not None:
            body["max"] = row.text(v.max)
    if continuous is not None:
        state = continuous.state.get(v.name)
        if state is not None:
            body["nominal"] = row.text(state.nominal)
        if v.name in continuous.derivative_of:
            body["derivative"] = str(continuous.reference(continuous.derivative_of[v.name], fmi_version))
        if state is not None and continuous.reinit:
            body["reinit"] = "true"
    return head, body


class _Continuous:
    """What a description with Model Exchange writes of the spec's continuous part: the states by name,
    the state each derivative variable is the derivative of, whether an event may reinit the states
    (the spec has on_event), and the references (FMI 2.0: 1-based index; FMI 3.0: value reference)."""

    def __init__(self, spec):
        self.spec = spec
        self.state = {s.name: s for s in spec.states}
        self.derivative_of = dict(zip(spec.derivative_names(), (s.name for s in spec.states)))
        self.reinit = spec.on_event is not None
        self.vr = spec.value_references()     # continuous variables are scalars: vr + 1 is the FMI 2.0 index

    def reference(self, name, fmi_version):
        return self.vr[name] + (1 if fmi_version == 2 else 0)

    def derivative_dependencies(self, state, fmi_version):
        """The references of what ``state``'s derivative depends on: the declared states and inputs, or
        every state and input (the inputs' scalars in FMI 2.0)."""
        names = state.depends if state.depends is not None else \
            [s.name for s in self.spec.states] + [i.name for i in self.spec.inputs]
        return sorted(self._references(names, fmi_version))

    def output_dependencies(self, output, inputs, fmi_version):
        """An output's knowns in Model Exchange: the inputs it declares and the states: itself when it is
        a state, else every state (a conservative declaration)."""
        states = [output.name] if output.name in self.state else list(self.state)
        return sorted(set(inputs) | set(self._references(states, fmi_version)))

    def _references(self, names, fmi_version):
        by_name = {v.name: v for v in self.spec.inputs}
        out = []
        for name in names:
            if fmi_version == 2 and name in by_name:
                out += [self.vr[name] + 1 + k for k in range(by_name[name].size)]
            else:
                out.append(self.reference(name, fmi_version))
        return out


def _bounds_annotation(variable, v, fmi_version):
    """The fmikit annotation of a strict end (FMI 2.0: <Tool name=...>, FMI 3.0: <Annotation type=...>)."""
    if not (v.min_open or v.max_open):
        return
    tag, key = ("Tool", "name") if fmi_version == 2 else ("Annotation", "type")
    note = SubElement(SubElement(variable, "Annotations"), tag, {key: ANNOTATION_TOOL})
    SubElement(note, "Bounds", {"minOpen": _BOOLEAN.text(v.min_open), "maxOpen": _BOOLEAN.text(v.max_open)})


def _variables2(root, spec, me):
    """FMI 2.0 ModelVariables; returns {scalar name: index} (1-based, as ModelStructure refers to them)."""
    variables = SubElement(root, "ModelVariables")
    continuous = _Continuous(spec) if me else None
    index = {}
    for vr, v in enumerate(spec.scalar_variables):
        index[v.name] = vr + 1
        head, body = _declaration(v, vr, 2, continuous)
        sv = SubElement(variables, "ScalarVariable", head)
        SubElement(sv, element(BY_KIND[v.kind], 2), body)
        _bounds_annotation(sv, v, 2)
    return index


def _dependencies(attrs, references):
    if references is not None:
        attrs["dependencies"] = " ".join(str(r) for r in references)
        if references:
            attrs["dependenciesKind"] = " ".join("dependent" for _ in references)
    return attrs


def _initial_unknowns(spec, me):
    """The spec variables that are InitialUnknowns: the outputs and calculated parameters and, with Model
    Exchange, the states and their derivatives (all of them calculated)."""
    out = {v.name: v for v in spec.outputs + spec.calculated_parameters}
    if me:
        by_name = {v.name: v for v in spec.variables}
        for name in [s.name for s in spec.states] + list(spec.derivative_names()):
            out.setdefault(name, by_name[name])
    return list(out.values())


def _structure2(root, spec, index, me):
    structure = SubElement(root, "ModelStructure")
    continuous = _Continuous(spec) if me else None
    outputs = SubElement(structure, "Outputs")
    for o in [x for o in spec.outputs for x in o.scalars()]:
        deps = [index[d] for d in spec.scalar_dependencies(o)]
        if continuous is not None:
            deps = continuous.output_dependencies(o, deps, 2)
        SubElement(outputs, "Unknown", _dependencies({"index": str(index[o.name])}, deps))
    derivatives = [index[d] for d in spec.derivative_names()] if me else []
    if derivatives:
        listed = SubElement(structure, "Derivatives")
        for state, i in zip(spec.states, derivatives):
            SubElement(listed, "Unknown", _dependencies({"index": str(i)},
                                                        continuous.derivative_dependencies(state, 2)))
    unknowns = SubElement(structure, "InitialUnknowns")
    for i in sorted(index[x.name] for v in _initial_unknowns(spec, me) for x in v.scalars()):
        SubElement(unknowns, "Unknown", {"index": str(i)})


def _variables3(root, spec, me):
    variables = SubElement(root, "ModelVariables")
    continuous = _Continuous(spec) if me else None
    refs = spec.value_references()
    for v in spec.variables:
        row = BY_KIND[v.kind]
        head, body = _declaration(v, refs[v.name], 3, continuous)
        var = SubElement(variables, element(row, 3), {**head, **body})
        _bounds_annotation(var, v, 3)       # schema order: Annotations, Dimension, Start
        for d in v.dimensions:
            SubElement(var, "Dimension", {"start": str(d)})
        if v.start is not None and v.causality in ("parameter", "input") and _starts_as_children(row, 3):
            for _ in range(v.size):
                SubElement(var, "Start", {"value": row.text(v.start)})
    SubElement(variables, element(_REAL, 3), {
        "name": TIME, "valueReference": str(time_value_reference(spec)), "causality": "independent",
        "variability": "continuous", "unit": "s", "description": "Simulation time"})


def _structure3(root, spec, me):
    """Schema order: Output, ContinuousStateDerivative, InitialUnknown, EventIndicator."""
    refs = spec.value_references()
    structure = SubElement(root, "ModelStructure")
    continuous = _Continuous(spec) if me else None
    for o in spec.outputs:
        deps = [refs[d] for d in spec.output_dependencies(o)]
        if continuous is not None:
            deps = continuous.output_dependencies(o, deps, 3)
        SubElement(structure, "Output", _dependencies({"valueReference": str(refs[o.name])}, deps))
    derivatives = [refs[d] for d in spec.derivative_names()] if me else []
    for state, vr in zip(spec.states if me else (), derivatives):
        SubElement(structure, "ContinuousStateDerivative",
                   _dependencies({"valueReference": str(vr)}, continuous.derivative_dependencies(state, 3)))
    parameters = [refs[p.name] for p in spec.parameters]
    unknowns = []
    for v in _initial_unknowns(spec, me):
        if refs[v.name] in derivatives:
            deps = None                                     # None: on every known
        elif isinstance(v, Output):
            deps = sorted(parameters + [refs[d] for d in spec.output_dependencies(v)])
        else:                                               # a calculated parameter, a state that is a local
            deps = parameters
        unknowns.append((refs[v.name], deps))
    for vr, deps in sorted(unknowns, key=lambda u: u[0]):
        SubElement(structure, "InitialUnknown", _dependencies({"valueReference": str(vr)}, deps))
    for indicator in spec.indicators if me else ():
        SubElement(structure, "EventIndicator", {"valueReference": str(refs[indicator.name])})


def _escape(text):
    """An attribute value as XML text (the escapes of xml.etree.ElementTree, in its order)."""
    for raw, escaped in (("&", "&amp;"), ("<", "&lt;"), (">", "&gt;"), ('"', "&quot;"), ("\r", "&#13;"),
                         ("\n", "&#10;"), ("\t", "&#09;")):
        text = text.replace(raw, escaped)
    return text


def _lines(e, depth, out):
    head = "  " * depth + "<" + e.tag + "".join(f' {k}="{_escape(v)}"' for k, v in e.items())
    if len(e) == 0:
        out.append(head + ("/>" if e.tag in _TIGHT else " />"))
        return
    out.append(head + ">")
    for child in e:
        _lines(child, depth + 1, out)
    out.append("  " * depth + f"</{e.tag}>")


def _serialize(root):
    """The document as bytes: UTF-8, two spaces a level, attributes in the order they were set."""
    out = ['<?xml version="1.0" encoding="UTF-8"?>']
    _lines(root, 0, out)
    return ("\n".join(out) + "\n").encode("utf-8")


def open_bounds_of(xml):
    """{variable name: (min_open, max_open)} of the variables of a model description (bytes or str) that
    have an open end."""
    out = {}
    mv = fromstring(xml).find("ModelVariables")
    for sv in (mv if mv is not None else ()):
        ends = open_bounds(sv)
        if any(ends):
            out[sv.get("name")] = ends
    return out


def open_bounds(scalar_variable):
    """(min_open, max_open) of a variable element of a model description, FMI 2.0 or 3.0 (the fmikit
    annotation; (False, False) without it)."""
    for tool in scalar_variable.iter():
        # FMI 2.0: <Tool name="fmikit">; FMI 3.0: <Annotation type="fmikit">
        if (tool.tag, tool.get("name") or tool.get("type")) in (("Tool", ANNOTATION_TOOL),
                                                                 ("Annotation", ANNOTATION_TOOL)):
            b = tool.find("Bounds")
            if b is not None:
                return b.get("minOpen") == "true", b.get("maxOpen") == "true"
    return False, False
