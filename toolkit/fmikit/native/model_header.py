"""Generate a model's C variable table (``fmikit_variables.h``) from its modelDescription.xml.

Works from any FMI 2.0 or 3.0 model description whose value references are 0..n-1 in document order and
whose variables are scalars of a type the native layer holds (:attr:`fmikit.types.FmiType.native`: every
FMI 2.0 type; every FMI 3.0 type but Clock). FMI 2.0 bounds are inclusive; the strict (open) ends of the spec
are read from the fmikit annotation of each variable (:func:`fmikit.modeldescription.open_bounds`), so the
native layer checks exactly what the spec declares (``strict_bounds={name: (lower_open, upper_open)}``
may still override them for a description written elsewhere).

The header defines, for fmikit/native/cs/fmikit_model.h:

* ``FMIKIT_MODEL_IDENTIFIER``, ``FMIKIT_GUID``, ``FMIKIT_N_VARIABLES``;
* ``VR_<name>`` for every variable (non-identifier characters become ``_``);
* ``static const fmikit_variable FMIKIT_VARIABLES[]`` (name, value reference, causality, type, start,
  min/max with open flags, the unit suffix and the range text of the error message, the place of a value
  kept beside the double table, an integer cell's exact start and range, a Binary's start bytes).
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
    return c_bytes(text.encode("utf-8"))


def c_bytes(data: bytes) -> str:
    """A C string literal of the bytes ``data`` (c_string's escapes; a NUL byte is an escape too)."""
    out = []
    for b in data:
        ch = chr(b)
        out.append(ch if 32 <= b < 127 and ch not in '?"\\' else f"\\{b:03o}")
    return '"' + "".join(out) + '"'


def c_double(x: float) -> str:
    if math.isnan(x):
        return "NAN"
    if math.isinf(x):
        return "INFINITY" if x > 0 else "(-INFINITY)"
    return repr(float(x))   # shortest round trip: the C compiler reads back the same double


def _row(fmi_version, element):
    """The type-table row of ``element`` (an FMI ``fmi_version`` type), None when the native layer does not
    hold it."""
    row = types.of_variable(fmi_version, element)
    return row if row is not None and row.native is not None else None


#: bytes of a String value in the native layer, its terminating NUL included (FMIKIT_TEXT_SIZE)
TEXT_SIZE = 256
#: bytes of a Binary value in the native layer (FMIKIT_BINARY_SIZE)
BINARY_SIZE = 256
#: bytes beside the double table of a value of each storage (fmikit_model.h: FMIKIT_TYPES' column): a
#: text, a 64-bit integer cell (fmikit_integer), a Binary (fmikit_bytes: its size, then its bytes)
_BESIDE = {"text": TEXT_SIZE, "cell": 8, "bytes": 8 + BINARY_SIZE}


def _enumerations(root):
    """{type name: [(item name, value), ...]} of the description's enumeration types (FMI 2.0 and 3.0)."""
    out = {}
    defs = root.find("TypeDefinitions")
    for t in (defs if defs is not None else ()):
        items = t.find("Enumeration") if t.tag == "SimpleType" else t if t.tag == "EnumerationType" else None
        if items is not None:
            out[t.get("name")] = [(i.get("name"), int(i.get("value"))) for i in items.findall("Item")]
    return out


def _variable(name, vr, causality, variability, row, typ, start, enums, bounds_of):
    """One row of the table from a variable's attributes (``row``: its type-table row; ``typ``: the element
    holding min/max/start)."""
    if causality not in _CAUSALITY:
        raise ModelDescriptionError(f"variable {name!r}: causality {causality} is not supported")
    items = None
    if row.kind == "enumeration":
        declared = typ.get("declaredType") if typ.get("declaredType") is not None else None
        if declared not in enums:
            raise ModelDescriptionError(f"variable {name!r}: enumeration type {declared!r} is not defined")
        items = (declared, enums[declared])
    start = row.parse(start) if start is not None else row.python()
    size, limit = (len(start.encode("utf-8")), TEXT_SIZE - 1) if row.python is str else \
        (len(start), BINARY_SIZE) if row.python is bytes else (0, 0)
    if size > limit:
        raise ModelDescriptionError(f"variable {name!r}: start value of {size} bytes; a native {row.fmi3} value "
                                    f"has at most {limit}")
    exact = int if row.is_integer else float
    lo, hi = typ.get("min"), typ.get("max")
    if items is not None:   # an enumeration's range is that of its items unless stated
        lo = lo if lo is not None else min(v for _n, v in items[1])
        hi = hi if hi is not None else max(v for _n, v in items[1])
    min_open, max_open = bounds_of
    return dict(name=name, vr=vr, causality=causality, row=row, start=start, min_open=min_open,
                max_open=max_open, min=None if lo is None else exact(lo), max=None if hi is None else exact(hi),
                unit=typ.get("unit", "") if row.is_float else "", tunable=variability == "tunable",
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
        row = _row(3, v.tag)
        if row is None or v.find("Dimension") is not None:
            raise ModelDescriptionError(f"variable {v.get('name')!r}: type {v.tag} is not supported "
                                        "(scalars of every FMI 3.0 type but Clock only)")
        start = v.get("start")
        if v.find("Start") is not None:    # a String's or a Binary's
            start = v.find("Start").get("value")
        variables.append(_variable(v.get("name"), vr, v.get("causality", "local"), v.get("variability"), row,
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
        row = _row(2, typ.tag)
        if row is None:
            raise ModelDescriptionError(f"variable {sv.get('name')!r}: type {typ.tag} is not supported")
        variables.append(_variable(sv.get("name"), vr, sv.get("causality", "local"), sv.get("variability"),
                                   row, typ, typ.get("start"), enums, open_bounds(sv)))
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
    offsets = _offsets(variables)
    for v in variables:
        lines.append("    {" + ", ".join(_fields(v, strict_bounds.get(v["name"], (v["min_open"], v["max_open"])),
                                                 offsets[v["vr"]])) + "},")
    lines += ["};", "", "#endif", ""]
    return "\n".join(lines)


def _offsets(variables):
    """{value reference: its value's place beside the double table (bytes after it), or -1}: the texts,
    then the integer cells, then the Binaries (the layout fmikit_layer.c reads)."""
    out, end = {}, 0
    for where in ("text", "cell", "bytes"):
        for v in variables:
            if v["row"].stored == where:
                out[v["vr"]], end = end, end + _BESIDE[where]
    return {v["vr"]: out.get(v["vr"], -1) for v in variables}


def c_integer(x, unsigned):
    """The initializer of a fmikit_integer holding ``x``."""
    if unsigned:
        return f"{{.u = {x}ULL}}"
    return "{.i = (-9223372036854775807LL - 1)}" if x == -2 ** 63 else f"{{.i = {x}LL}}"


def _fields(v, open_ends, offset):
    """The initializer fields of one fmikit_variable (fmikit_model.h's order)."""
    row, items, where = v["row"], v["items"], v["row"].stored
    lo_open, hi_open = open_ends
    type_lo, type_hi = row.bounds
    text = range_text(type_lo if v["min"] is None else v["min"], type_hi if v["max"] is None else v["max"],
                      lo_open, hi_open, row.kind)
    number = lambda x: c_double(float(x)) if where == "double" and x is not None else "0.0"   # noqa: E731
    fields = [
        c_string(v["name"]), str(v["vr"]), _CAUSALITY[v["causality"]], row.native, number(v["start"]),
        "1" if v["min"] is not None else "0", "1" if v["max"] is not None else "0", number(v["min"]),
        number(v["max"]), "1" if lo_open else "0", "1" if hi_open else "0", c_string(unit_suffix(v["unit"])),
        c_string(text), "1" if v["tunable"] else "0", str(offset),
        c_string(v["start"]) if where == "text" else c_bytes(v["start"]) if where == "bytes" else '""',
        str(len(items[1])) if items else "0", f"FMIKIT_ITEMS_{v['vr']}" if items else "NULL",
        c_string(f"{items[0]} ({', '.join(f'{n}={x}' for n, x in items[1])})") if items else '""']
    if where == "cell":
        unsigned = row.kind == "uint64"
        lo, hi = (type_lo if v["min"] is None else v["min"]), (type_hi if v["max"] is None else v["max"])
        fields += [c_integer(v["start"], unsigned), c_integer(lo, unsigned), c_integer(hi, unsigned), "0"]
    else:
        fields += ["{0}", "{0}", "{0}", str(len(v["start"])) if where == "bytes" else "0"]
    return fields
