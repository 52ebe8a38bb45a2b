"""modelDescription.xml of an :class:`~fmikit.spec.FmuSpec`, FMI 2.0 or FMI 3.0, written in one pass.

:func:`write` is the one writer of every fmikit FMU, Python or native: from the spec, the FMI version,
the binary that carries the FMU (:data:`PYTHON` or :data:`NATIVE`: its capability flags,
:data:`CAPABILITIES`), the Model Exchange interface if the binary implements one
(:class:`ModelExchange`), the generation tool, the files that enter the content hash and, for a native
FMI 2.0 FMU, the C files it ships, it gives the final document. Nothing edits it afterwards.

The spec's rules come from their one place each: causality, variability and initial from
:func:`fmikit.spec.variability` / :func:`fmikit.spec.initial`, a type's element name and the text of its
values from :mod:`fmikit.types`, units and their base units from :mod:`fmikit.units`.

* Value references follow the spec's variable order (parameters, calculated parameters, inputs, outputs,
  locals): those of its scalars, 0..n-1 (:attr:`fmikit.spec.FmuSpec.scalar_variables`), so both versions,
  the slave's value table and a native variable table agree. FMI 2.0 writes an array as its scalars
  (``q[1]``, ``q[2]``), each with the array's declaration; FMI 3.0 as one variable with a
  ``<Dimension>`` per dimension, the value reference of its first scalar
  (:meth:`fmikit.spec.FmuSpec.value_references`) and the list of its scalars' starts. After them come the
  derivatives of the Model Exchange states (``der(<state>)``, local) and, in FMI 3.0, the independent
  variable ``time`` (:func:`time_value_reference`).
* Every float variable has its unit (with a UnitDefinition; FMI 3.0 also defines ``s`` of ``time``),
  parameters and inputs their start and min/max, a strict end of a bound also the ``fmikit`` annotation
  (:func:`open_bounds`), enumerations their TypeDefinition.
* ModelStructure: each output with its declared input dependencies; the state derivatives; the initial
  unknowns, i.e. the outputs, the calculated parameters and the state derivatives (FMI 2.0: depending on
  every known, as it allows in initialization mode; FMI 3.0: an output on every parameter and its
  declared inputs, a calculated parameter on every parameter, a derivative on every known).
* The GUID (FMI 2.0) or instantiationToken (FMI 3.0) is :func:`content_token`: a hash of the document
  (with an empty token) and of the files given, so it changes exactly when the FMU's content does and
  two builds of the same content agree byte for byte.
"""

import hashlib
import uuid
from typing import NamedTuple
from xml.etree.ElementTree import Element, SubElement, fromstring

from .spec import SpecError, initial, variability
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
#: Only the native binary implements Model Exchange, without FMU state (fmi2_me.c, fmi3_me.c); every
#: Co-Simulation has it. A step is one call of the model's advance: no event mode, no early return.
CAPABILITIES = (
    # FMI 2.0 name, FMI 3.0 name                                          FMI 2.0 CS, ME     FMI 3.0 CS, ME
    ("needsExecutionTool", "needsExecutionTool",                          _NEEDS_TOOL, _,     _NEEDS_TOOL, False),
    ("completedIntegratorStepNotNeeded", _,                               _, True,            _, _),
    ("canHandleVariableCommunicationStepSize",
     "canHandleVariableCommunicationStepSize",                            True, _,            True, _),
    ("canInterpolateInputs", _,                                           False, _,           _, _),
    ("canBeInstantiatedOnlyOncePerProcess",
     "canBeInstantiatedOnlyOncePerProcess",                               False, False,       False, False),
    ("canNotUseMemoryManagementFunctions", _,                             True, True,         _, _),
    ("canGetAndSetFMUstate", "canGetAndSetFMUState",                      True, False,        True, False),
    ("canSerializeFMUstate", "canSerializeFMUState",                      True, False,        True, False),
    ("providesDirectionalDerivative", "providesDirectionalDerivative",    {NATIVE: False}, False, False, False),
    (_, "providesAdjointDerivatives",                                     _, _,               False, False),
    (_, "providesPerElementDependencies",                                 _, _,               _, False),
    (_, "needsCompletedIntegratorStep",                                   _, _,               _, False),
    (_, "providesEvaluateDiscreteStates",                                 _, _,               _, False),
    (_, "providesIntermediateUpdate",                                     _, _,               False, _),
    (_, "mightReturnEarlyFromDoStep",                                     _, _,               False, _),
    (_, "canReturnEarlyAfterIntermediateUpdate",                          _, _,               False, _),
    (_, "hasEventMode",                                                   _, _,               False, _),
)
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


class ContinuousState(NamedTuple):
    """A continuous state of the Model Exchange interface: ``name``, a scalar float output of the spec,
    and the unit of its time derivative, which the writer declares as the local ``der(<name>)``."""
    name: str
    derivative_unit: str


class ModelExchange(NamedTuple):
    """The Model Exchange interface of an FMU: its continuous states, in state order."""
    states: tuple

    @classmethod
    def of(cls, states):
        """From ``[(state name, unit of its derivative), ...]``."""
        return cls(tuple(ContinuousState(*s) for s in states))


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


def time_value_reference(spec, model_exchange=None):
    """The FMI 3.0 value reference of ``time``: after every scalar of the spec and every state derivative."""
    return len(spec.scalar_variables) + (len(model_exchange.states) if model_exchange else 0)


def write(spec, fmi_version=2, binary=PYTHON, generation_tool="fmikit", files=(), model_exchange=None,
          source_files=()):
    """The modelDescription.xml bytes of ``spec`` for FMI ``fmi_version`` (2 or 3).

    binary: :data:`PYTHON` or :data:`NATIVE`, whose capability flags the interfaces declare.
    generation_tool: the ``generationTool`` attribute.
    files: (name, bytes) of every file hashed into the GUID / instantiationToken with the document (a
        Python FMU: every other file of its archive; a native one: every source compiled into it).
    model_exchange: None (Co-Simulation only) or the :class:`ModelExchange` interface (native only).
    source_files: the C files a native FMI 2.0 FMU ships in ``sources/`` (its ``<SourceFiles>``).
    """
    _check(spec, fmi_version, binary, model_exchange, source_files)
    token = "guid" if fmi_version == 2 else "instantiationToken"
    root = _root(spec, fmi_version, token, generation_tool)
    if model_exchange is not None:
        SubElement(root, ME, {"modelIdentifier": spec.model_identifier, **capabilities(fmi_version, ME, binary)})
    cs = SubElement(root, CS, {"modelIdentifier": spec.model_identifier, **capabilities(fmi_version, CS, binary)})
    if source_files:
        listed = SubElement(cs, "SourceFiles")
        for name in source_files:
            SubElement(listed, "File", {"name": name})
    _units(root, spec, fmi_version, model_exchange)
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
    states = model_exchange.states if model_exchange else ()
    if fmi_version == 2:
        _structure2(root, spec, _variables2(root, spec, states), states)
    else:
        _variables3(root, spec, model_exchange)
        _structure3(root, spec, states)
    root.set(token, content_token(_serialize(root), files))
    return _serialize(root)


def _check(spec, fmi_version, binary, model_exchange, source_files):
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
    if model_exchange is None:
        return
    if binary != NATIVE:
        raise DescriptionError(f"the {binary} binary implements Co-Simulation only: no Model Exchange")
    outputs = {o.name: o for o in spec.outputs}
    for state in model_exchange.states:
        v = outputs.get(state.name)
        if v is None or v.dimensions or not BY_KIND[v.kind].is_float:
            raise DescriptionError(f"continuous state {state.name!r} is not a scalar float output of "
                                   f"{spec.model_identifier}")
        try:
            base_units(state.derivative_unit)
        except ValueError as e:
            raise DescriptionError(f"continuous state {state.name!r}: derivative unit: {e}") from None


def _root(spec, fmi_version, token, generation_tool):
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
        root.set("numberOfEventIndicators", "0")
    for key in ("author", "copyright", "license", "description"):
        if not root.get(key):
            del root.attrib[key]
    return root


def _units(root, spec, fmi_version, model_exchange):
    used = {v.unit for v in spec.variables if BY_KIND[v.kind].is_float}     # an array's scalars share its unit
    used |= {s.derivative_unit for s in (model_exchange.states if model_exchange else ())}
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


def _declaration(v, value_reference, fmi_version):
    """(variable attributes, type attributes) of a spec variable, in the order FMI 2.0 writes them on
    <ScalarVariable> and on its type element, and FMI 3.0 on its one element."""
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
    return head, body


def _bounds_annotation(variable, v, fmi_version):
    """The fmikit annotation of a strict end (FMI 2.0: <Tool name=...>, FMI 3.0: <Annotation type=...>)."""
    if not (v.min_open or v.max_open):
        return
    tag, key = ("Tool", "name") if fmi_version == 2 else ("Annotation", "type")
    note = SubElement(SubElement(variable, "Annotations"), tag, {key: ANNOTATION_TOOL})
    SubElement(note, "Bounds", {"minOpen": _BOOLEAN.text(v.min_open), "maxOpen": _BOOLEAN.text(v.max_open)})


def _derivative(parent, spec, state, value_reference, state_reference, fmi_version):
    """The local ``der(<state>)`` (FMI 2.0: derivative= the state's index; FMI 3.0: its value reference)."""
    row = BY_KIND[next(o for o in spec.outputs if o.name == state.name).kind]
    attrs = {"name": f"der({state.name})", "valueReference": str(value_reference), "causality": "local",
             "variability": "continuous", "initial": "calculated"}
    typed = {"unit": state.derivative_unit, "derivative": str(state_reference)}
    description = {"description": f"time derivative of {state.name}"}
    if fmi_version == 2:
        SubElement(SubElement(parent, "ScalarVariable", {**attrs, **description}), element(row, 2), typed)
    else:
        SubElement(parent, element(row, 3), {**attrs, **typed, **description})


def _variables2(root, spec, states):
    """FMI 2.0 ModelVariables; returns {scalar name: index} (1-based, as ModelStructure refers to them)."""
    variables = SubElement(root, "ModelVariables")
    index = {}
    for vr, v in enumerate(spec.scalar_variables):
        index[v.name] = vr + 1
        head, body = _declaration(v, vr, 2)
        sv = SubElement(variables, "ScalarVariable", head)
        SubElement(sv, element(BY_KIND[v.kind], 2), body)
        _bounds_annotation(sv, v, 2)
    n = len(index)
    for k, state in enumerate(states):
        _derivative(variables, spec, state, n + k, index[state.name], 2)
        index[f"der({state.name})"] = n + k + 1
    return index


def _dependencies(attrs, references):
    if references is not None:
        attrs["dependencies"] = " ".join(str(r) for r in references)
        if references:
            attrs["dependenciesKind"] = " ".join("dependent" for _ in references)
    return attrs


def _structure2(root, spec, index, states):
    structure = SubElement(root, "ModelStructure")
    outputs = SubElement(structure, "Outputs")
    scalar_outputs = [x for o in spec.outputs for x in o.scalars()]
    for o in scalar_outputs:
        deps = [index[d] for d in spec.scalar_dependencies(o)]
        SubElement(outputs, "Unknown", _dependencies({"index": str(index[o.name])}, deps))
    derivatives = [index[f"der({s.name})"] for s in states]
    if derivatives:
        listed = SubElement(structure, "Derivatives")
        for i in derivatives:
            SubElement(listed, "Unknown", {"index": str(i)})
    unknowns = SubElement(structure, "InitialUnknowns")
    for i in sorted([index[v.name] for v in scalar_outputs + list(spec.calculated_parameters)] + derivatives):
        SubElement(unknowns, "Unknown", {"index": str(i)})


def _variables3(root, spec, model_exchange):
    variables = SubElement(root, "ModelVariables")
    refs = spec.value_references()
    for v in spec.variables:
        row = BY_KIND[v.kind]
        head, body = _declaration(v, refs[v.name], 3)
        var = SubElement(variables, element(row, 3), {**head, **body})
        _bounds_annotation(var, v, 3)       # schema order: Annotations, Dimension, Start
        for d in v.dimensions:
            SubElement(var, "Dimension", {"start": str(d)})
        if v.start is not None and v.causality in ("parameter", "input") and _starts_as_children(row, 3):
            for _ in range(v.size):
                SubElement(var, "Start", {"value": row.text(v.start)})
    n = len(spec.scalar_variables)
    for k, state in enumerate(model_exchange.states if model_exchange else ()):
        _derivative(variables, spec, state, n + k, refs[state.name], 3)
    SubElement(variables, element(_REAL, 3), {
        "name": TIME, "valueReference": str(time_value_reference(spec, model_exchange)), "causality": "independent",
        "variability": "continuous", "unit": "s", "description": "Simulation time"})


def _structure3(root, spec, states):
    refs = spec.value_references()
    structure = SubElement(root, "ModelStructure")
    for o in spec.outputs:
        deps = [refs[d] for d in spec.output_dependencies(o)]
        SubElement(structure, "Output", _dependencies({"valueReference": str(refs[o.name])}, deps))
    n = len(spec.scalar_variables)
    derivatives = range(n, n + len(states))
    for vr in derivatives:
        SubElement(structure, "ContinuousStateDerivative", {"valueReference": str(vr)})
    parameters = [refs[p.name] for p in spec.parameters]
    unknowns = [(refs[o.name], sorted(parameters + [refs[d] for d in spec.output_dependencies(o)]))
                for o in spec.outputs]
    unknowns += [(refs[c.name], parameters) for c in spec.calculated_parameters]
    unknowns += [(vr, None) for vr in derivatives]        # None: on every known
    for vr, deps in sorted(unknowns, key=lambda u: u[0]):
        SubElement(structure, "InitialUnknown", _dependencies({"valueReference": str(vr)}, deps))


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
