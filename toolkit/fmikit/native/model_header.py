"""Generate a model's C variable table (``fmikit_variables.h``) from its modelDescription.xml.

Works from any FMI 2.0 model description whose value references are 0..n-1 in document order and
whose variables are Real or Boolean. FMI 2.0 bounds are inclusive; the strict (open) ends of the spec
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

from fmikit.modeldescription import open_bounds
from fmikit.spec import range_text, unit_suffix

_CAUSALITY = {"parameter": "FMIKIT_PARAMETER", "input": "FMIKIT_INPUT", "output": "FMIKIT_OUTPUT",
              "local": "FMIKIT_LOCAL", "calculatedParameter": "FMIKIT_LOCAL"}


class ModelDescriptionError(ValueError):
    """The model description cannot be turned into a native variable table."""


def c_identifier(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_]", "_", name)


def c_string(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def c_double(x: float) -> str:
    if math.isnan(x):
        return "NAN"
    if math.isinf(x):
        return "INFINITY" if x > 0 else "(-INFINITY)"
    return repr(float(x))   # shortest round trip: the C compiler reads back the same double


_FMI3_TYPES = {"Float64": "Real", "Boolean": "Boolean"}


def read_variables3(root):
    """(model identifier, instantiationToken, [dict per variable]) of an FMI 3.0 description (an
    Element), in the form of :func:`fmikit.native.model_header.read_variables`: the table holds every
    variable but the independent one, whose value reference must follow the table's (n)."""
    cs = root.find("CoSimulation")
    if cs is None:
        raise ModelDescriptionError("the model description has no CoSimulation element")
    variables, independent = [], []
    for v in root.find("ModelVariables"):
        if v.get("causality") == "independent":
            independent.append(v)
            continue
        vr = int(v.get("valueReference"))
        if vr != len(variables):
            raise ModelDescriptionError(f"variable {v.get('name')!r} has value reference {vr}, expected "
                                        f"{len(variables)} (value references must be 0..n-1 in document order)")
        if v.tag not in _FMI3_TYPES or v.find("Dimension") is not None:
            raise ModelDescriptionError(f"variable {v.get('name')!r}: type {v.tag} is not supported "
                                        "(scalar Float64 and Boolean only)")
        causality = v.get("causality", "local")
        start = v.get("start")
        if v.tag == "Boolean":
            start = 1.0 if start in ("true", "1") else 0.0
        else:
            start = float(start) if start is not None else 0.0
        min_open, max_open = open_bounds(v)
        variables.append(dict(
            name=v.get("name"), vr=vr, causality=causality, type=_FMI3_TYPES[v.tag], start=start,
            min_open=min_open, max_open=max_open,
            min=None if v.get("min") is None else float(v.get("min")),
            max=None if v.get("max") is None else float(v.get("max")),
            unit=v.get("unit", "")))
    if len(independent) != 1 or int(independent[0].get("valueReference")) != len(variables):
        raise ModelDescriptionError(f"the description needs one independent variable with value reference "
                                    f"{len(variables)} (after the others), as fmikit.modeldescription3 writes it")
    return cs.get("modelIdentifier"), root.get("instantiationToken"), variables


def read_variables(xml: str | bytes):
    """(model identifier, guid, [dict per variable]) from a model description."""
    root = ET.fromstring(xml)
    if root.get("fmiVersion", "").startswith("3."):
        return read_variables3(root)   # FMI 3.0: its own layout
    cs = root.find("CoSimulation")
    if cs is None:
        raise ModelDescriptionError("the model description has no CoSimulation element")
    variables = []
    for i, sv in enumerate(root.find("ModelVariables")):
        vr = int(sv.get("valueReference"))
        if vr != i:
            raise ModelDescriptionError(f"variable {sv.get('name')!r} has value reference {vr}, expected {i} "
                                        "(value references must be 0..n-1 in document order)")
        typ = sv[0]
        if typ.tag not in ("Real", "Boolean"):
            raise ModelDescriptionError(f"variable {sv.get('name')!r}: type {typ.tag} is not supported")
        causality = sv.get("causality", "local")
        if causality not in _CAUSALITY:
            raise ModelDescriptionError(f"variable {sv.get('name')!r}: causality {causality} is not supported")
        start = typ.get("start")
        if typ.tag == "Boolean":
            start = 1.0 if start in ("true", "1") else 0.0
        else:
            start = float(start) if start is not None else 0.0
        min_open, max_open = open_bounds(sv)
        variables.append(dict(
            name=sv.get("name"), vr=vr, causality=causality, type=typ.tag, start=start,
            min_open=min_open, max_open=max_open,
            min=None if typ.get("min") is None else float(typ.get("min")),
            max=None if typ.get("max") is None else float(typ.get("max")),
            unit=typ.get("unit", "")))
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
    lines += ["};", "", "static const fmikit_variable FMIKIT_VARIABLES[FMIKIT_N_VARIABLES] = {"]
    for v in variables:
        lo_open, hi_open = strict_bounds.get(v["name"], (v["min_open"], v["max_open"]))
        suffix = unit_suffix(v["unit"])
        text = range_text(v["min"], v["max"], lo_open, hi_open, "bool" if v["type"] == "Boolean" else "real")
        fields = [
            c_string(v["name"]), str(v["vr"]), _CAUSALITY[v["causality"]],
            "FMIKIT_REAL" if v["type"] == "Real" else "FMIKIT_BOOLEAN", c_double(v["start"]),
            "1" if v["min"] is not None else "0", "1" if v["max"] is not None else "0",
            c_double(v["min"] if v["min"] is not None else 0.0), c_double(v["max"] if v["max"] is not None else 0.0),
            "1" if lo_open else "0", "1" if hi_open else "0", c_string(suffix), c_string(text)]
        lines.append("    {" + ", ".join(fields) + "},")
    lines += ["};", "", "#endif", ""]
    return "\n".join(lines)
