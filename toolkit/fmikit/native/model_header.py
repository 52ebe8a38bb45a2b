"""Generate a model's C variable table (``fmikit_variables.h``) from its modelDescription.xml.

Works from any FMI 2.0 model description whose value references are 0..n-1 in document order and
whose variables are Real, Integer, Enumeration, Boolean or String (FMI 3.0: Float64, Int32, Enumeration,
Boolean, String). FMI 2.0 bounds are inclusive; the strict (open) ends of the spec
are read from the fmikit annotation of each variable (:func:`fmikit.modeldescription.open_bounds`), so the
native layer checks exactly what the spec declares (``strict_bounds={name: (lower_open, upper_open)}``
may still override them for a description written elsewhere).

The header defines, for fmikit/native/cs/fmikit_model.h:

* ``FMIKIT_MODEL_IDENTIFIER``, ``FMIKIT_GUID``, ``FMIKIT_N_VARIABLES``;
* ``VR_<name>`` for every variable (non-identifier characters become ``_``);
* ``static const fmikit_variable FMIKIT_VARIABLES[]`` (name, value reference, causality, type, start,
  min/max with open flags, the unit suffix and the range text of the error message).
"""
from __future__ import annotations

import math
import re
import xml.etree.ElementTree as ET

from fmikit import types
from fmikit.modeldescription import open_bounds
from fmikit.spec import range_text, unit_suffix

_CAUSALITY = {"parameter": "FMIKIT_PARAMETER", "input": "FMIKIT_INPUT", "output": "FMIKIT_OUTPUT",
              "local": "FMIKIT_LOCAL", "calculatedParameter": "FMIKIT_CALCULATED"}


class ModelDescriptionError(ValueError):
    """The model description cannot be turned into a native variable table."""


def c_identifier(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_]", "_", name)


def c_string(text: str) -> str:
    """A C string literal of ``text`` (UTF-8): printable ASCII as is, every other byte (and '?', '"', '\\':
    no trigraph, no escape read wrongly) as a three-digit octal escape."""
    out = []
    for b in text.encode("utf-8"):
        ch = chr(b)
        out.append(ch if 32 <= b < 127 and ch not in '?"\\' else f"\\{b:03o}")
    return '"' + "".join(out) + '"'


def c_double(x: float) -> str:
    if math.isnan(x):
        return "NAN"
    if math.isinf(x):
        return "INFINITY" if x > 0 else "(-INFINITY)"
    return repr(float(x))   # shortest round trip: the C compiler reads back the same double


#: the type-table rows the native layer holds (:attr:`fmikit.types.FmiType.native`)
_NATIVE = tuple(t for t in types.TYPES if t.native)
#: element name (FMI 2.0 type or FMI 3.0 variable) -> the table's type (the row's name)
_TYPES = {e: t.name for t in _NATIVE for e in (t.fmi2, t.fmi3)}
_C_TYPE = {t.name: t.native for t in _NATIVE}
#: the table's type -> the spec's kind (for fmikit.spec.range_text)
_KIND = {t.name: t.kind for t in _NATIVE}


def _native(fmi_version, element):
    """True when the native layer holds variables of ``element`` (an FMI ``fmi_version`` type)."""
    row = types.of_variable(fmi_version, element)
    return row is not None and row.native is not None


#: bytes of a String value in the native layer, its terminating NUL included (FMIKIT_TEXT_SIZE)
TEXT_SIZE = 256


def _enumerations(root):
    """{type name: [(item name, value), ...]} of the description's enumeration types (FMI 2.0 and 3.0)."""
    out = {}
    defs = root.find("TypeDefinitions")
    for t in (defs if defs is not None else ()):
        items = t.find("Enumeration") if t.tag == "SimpleType" else t if t.tag == "EnumerationType" else None
        if items is not None:
            out[t.get("name")] = [(i.get("name"), int(i.get("value"))) for i in items.findall("Item")]
    return out


def _variable(name, vr, causality, variability, tag, typ, start, enums, bounds_of):
    """One row of the table from a variable's attributes (``typ``: the element holding min/max/start)."""
    kind = _TYPES[tag]
    if causality not in _CAUSALITY:
        raise ModelDescriptionError(f"variable {name!r}: causality {causality} is not supported")
    items = None
    if kind == "Enumeration":
        declared = typ.get("declaredType") if typ.get("declaredType") is not None else None
        if declared not in enums:
            raise ModelDescriptionError(f"variable {name!r}: enumeration type {declared!r} is not defined")
        items = (declared, enums[declared])
    if kind == "Boolean":
        start = 1.0 if start in ("true", "1") else 0.0
    elif kind == "String":
        start = start if start is not None else ""
        if len(start.encode("utf-8")) >= TEXT_SIZE:
            raise ModelDescriptionError(f"variable {name!r}: start text of {len(start.encode('utf-8'))} bytes; "
                                        f"a native String value has at most {TEXT_SIZE - 1}")
    elif kind in ("Integer", "Enumeration"):
        start = float(int(start)) if start is not None else 0.0
    else:
        start = float(start) if start is not None else 0.0
    lo, hi = typ.get("min"), typ.get("max")
    if items is not None:   # an enumeration's range is that of its items unless stated
        lo = lo if lo is not None else min(v for _n, v in items[1])
        hi = hi if hi is not None else max(v for _n, v in items[1])
    min_open, max_open = bounds_of
    return dict(name=name, vr=vr, causality=causality, type=kind, start=start, min_open=min_open,
                max_open=max_open, min=None if lo is None else float(lo), max=None if hi is None else float(hi),
                unit=typ.get("unit", "") if kind == "Real" else "", tunable=variability == "tunable",
                items=items)


def _interface(root):
    """The CoSimulation element of a description, else its ModelExchange one (the modelIdentifier)."""
    for tag in ("CoSimulation", "ModelExchange"):
        if root.find(tag) is not None:
            return root.find(tag)
    raise ModelDescriptionError("the model description has neither a CoSimulation nor a ModelExchange element")


def read_variables3(root):
    """(model identifier, instantiationToken, [dict per variable]) of an FMI 3.0 description (an
    Element), in the form of :func:`fmikit.native.model_header.read_variables`: the table holds every
    variable but the independent one, whose value reference must follow the table's (n)."""
    cs = _interface(root)
    enums = _enumerations(root)
    variables, independent = [], []
    for v in root.find("ModelVariables"):
        if v.get("causality") == "independent":
            independent.append(v)
            continue
        vr = int(v.get("valueReference"))
        if vr != len(variables):
            raise ModelDescriptionError(f"variable {v.get('name')!r} has value reference {vr}, expected "
                                        f"{len(variables)} (value references must be 0..n-1 in document order)")
        if not _native(3, v.tag) or v.find("Dimension") is not None:
            raise ModelDescriptionError(f"variable {v.get('name')!r}: type {v.tag} is not supported "
                                        "(scalar Float64, Int32, Boolean, String and Enumeration only)")
        start = v.get("start")
        if v.tag == "String" and v.find("Start") is not None:
            start = v.find("Start").get("value")
        variables.append(_variable(v.get("name"), vr, v.get("causality", "local"), v.get("variability"), v.tag,
                                   v, start, enums, open_bounds(v)))
    if len(independent) != 1 or int(independent[0].get("valueReference")) != len(variables):
        raise ModelDescriptionError(f"the description needs one independent variable with value reference "
                                    f"{len(variables)} (after the others), as fmikit.modeldescription writes it")
    return cs.get("modelIdentifier"), root.get("instantiationToken"), variables


def read_variables(xml: str | bytes):
    """(model identifier, guid, [dict per variable]) from a model description."""
    root = ET.fromstring(xml)
    if root.get("fmiVersion", "").startswith("3."):
        return read_variables3(root)   # FMI 3.0: its own layout
    cs = _interface(root)
    enums = _enumerations(root)
    variables = []
    for i, sv in enumerate(root.find("ModelVariables")):
        vr = int(sv.get("valueReference"))
        if vr != i:
            raise ModelDescriptionError(f"variable {sv.get('name')!r} has value reference {vr}, expected {i} "
                                        "(value references must be 0..n-1 in document order)")
        typ = sv[0]
        if not _native(2, typ.tag):
            raise ModelDescriptionError(f"variable {sv.get('name')!r}: type {typ.tag} is not supported")
        variables.append(_variable(sv.get("name"), vr, sv.get("causality", "local"), sv.get("variability"),
                                   typ.tag, typ, typ.get("start"), enums, open_bounds(sv)))
    return cs.get("modelIdentifier"), root.get("guid"), variables


def variable_table_header(xml: str | bytes, strict_bounds: dict | None = None) -> str:
    """C source of ``fmikit_variables.h`` for the model description ``xml``."""
    strict_bounds = dict(strict_bounds or {})
    model_identifier, guid, variables = read_variables(xml)
    names = {v["name"] for v in variables}
    unknown = sorted(set(strict_bounds) - names)
    if unknown:
        raise ModelDescriptionError(f"strict bounds given for unknown variables: {', '.join(unknown)}")
    lines = [
        f"/* Generated by fmikit/native/model_header.py from the modelDescription of {model_identifier}:",
        " * do not edit. */",
        "#ifndef FMIKIT_VARIABLES_H",
        "#define FMIKIT_VARIABLES_H",
        "#include <math.h>",
        '#include "fmikit_model.h"',
        "",
        f"#define FMIKIT_MODEL_IDENTIFIER {c_string(model_identifier)}",
        f"#define FMIKIT_GUID {c_string(guid)}",
        f"#define FMIKIT_N_VARIABLES {len(variables)}",
        "",
        "enum {",
    ]
    idents = set()
    for v in variables:
        ident = "VR_" + c_identifier(v["name"])
        if ident in idents:
            raise ModelDescriptionError(f"two variables map to the C name {ident}")
        idents.add(ident)
        lines.append(f"    {ident} = {v['vr']},")
    item_lines = []
    for v in variables:   # the values of each enumeration variable's items
        if v["items"] is not None:
            item_lines.append(f"static const int FMIKIT_ITEMS_{v['vr']}[] = "
                              f"{{{', '.join(str(x) for _n, x in v['items'][1])}}};")
    lines += ["};", "", *item_lines, "", "static const fmikit_variable FMIKIT_VARIABLES[FMIKIT_N_VARIABLES] = {"]
    n_texts = 0
    for v in variables:
        lo_open, hi_open = strict_bounds.get(v["name"], (v["min_open"], v["max_open"]))
        suffix = unit_suffix(v["unit"])
        text = range_text(v["min"], v["max"], lo_open, hi_open, _KIND[v["type"]])
        if v["type"] == "String":
            text_index, start_text, n_texts = n_texts, v["start"], n_texts + 1
        else:
            text_index, start_text = -1, ""
        items = v["items"]
        fields = [
            c_string(v["name"]), str(v["vr"]), _CAUSALITY[v["causality"]], _C_TYPE[v["type"]],
            c_double(v["start"] if v["type"] != "String" else 0.0),
            "1" if v["min"] is not None else "0", "1" if v["max"] is not None else "0",
            c_double(v["min"] if v["min"] is not None else 0.0), c_double(v["max"] if v["max"] is not None else 0.0),
            "1" if lo_open else "0", "1" if hi_open else "0", c_string(suffix), c_string(text),
            "1" if v["tunable"] else "0", str(text_index), c_string(start_text),
            str(len(items[1])) if items else "0", f"FMIKIT_ITEMS_{v['vr']}" if items else "NULL",
            c_string(f"{items[0]} ({', '.join(f'{n}={x}' for n, x in items[1])})") if items else '""']
        lines.append("    {" + ", ".join(fields) + "},")
    lines += ["};", "", "#endif", ""]
    return "\n".join(lines)
