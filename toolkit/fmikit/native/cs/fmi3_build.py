"""Build a native FMI 3.0 Co-Simulation FMU: ``build_native_fmu(xml, sources, out, fmi_version=3)``.

The FMI 3.0 side of :mod:`fmikit.native.cs.build`, with its compiler, flags, platforms and archive
rules: the source description is an FMI 3.0 one (:func:`fmikit.modeldescription3.model_description3`
of the model's spec), the layer is ``fmi3_cs.c`` over the same model API (``fmikit_model.h``) and the
same generated variable table, so a model's C sources build both versions unchanged.

What differs from FMI 2.0: the description's ``instantiationToken`` (a hash of the description and of
every source compiled into the binary) in place of the GUID, FMI 3.0 capability names, and the binary
folders, named by FMI 3.0 platform tuples (``x86_64-linux``, ``x86_64-windows``).
"""
from __future__ import annotations

import hashlib
import tempfile
import uuid
import xml.etree.ElementTree as ET
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from fmikit.builder import write_fmu
from fmikit.modeldescription import open_bounds
from fmikit.native.description import _edit_tag

HERE = Path(__file__).resolve().parent
LAYER3_SOURCES = (HERE / "fmi3_cs.c", HERE / "fmikit_util.c")
LAYER3_HEADERS = (HERE / "fmikit_model.h",)

GENERATION_TOOL3 = "fmikit native (FMI 3.0 Co-Simulation layer in C)"

#: the build's platform folder (fmikit.native.cs.build.PLATFORMS) -> FMI 3.0 platform tuple
PLATFORM_TUPLES = {"linux64": "x86_64-linux", "win64": "x86_64-windows"}

#: CoSimulation attributes of a native FMI 3.0 FMU (what fmi3_cs.c implements)
CAPABILITIES3 = {
    "needsExecutionTool": "false",
    "canHandleVariableCommunicationStepSize": "true",
    "canBeInstantiatedOnlyOncePerProcess": "false",
    "canGetAndSetFMUState": "true",
    "canSerializeFMUState": "true",
    "providesDirectionalDerivative": "false",
    "providesAdjointDerivatives": "false",
    "providesIntermediateUpdate": "false",
    "mightReturnEarlyFromDoStep": "false",
    "hasEventMode": "false",
}

_TYPES = {"Float64": "Real", "Boolean": "Boolean"}


def read_variables3(root):
    """(model identifier, instantiationToken, [dict per variable]) of an FMI 3.0 description (an
    Element), in the form of :func:`fmikit.native.model_header.read_variables`: the table holds every
    variable but the independent one, whose value reference must follow the table's (n)."""
    from fmikit.native.model_header import ModelDescriptionError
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
        if v.tag not in _TYPES or v.find("Dimension") is not None:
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
            name=v.get("name"), vr=vr, causality=causality, type=_TYPES[v.tag], start=start,
            min_open=min_open, max_open=max_open,
            min=None if v.get("min") is None else float(v.get("min")),
            max=None if v.get("max") is None else float(v.get("max")),
            unit=v.get("unit", "")))
    if len(independent) != 1 or int(independent[0].get("valueReference")) != len(variables):
        raise ModelDescriptionError(f"the description needs one independent variable with value reference "
                                    f"{len(variables)} (after the others), as fmikit.modeldescription3 writes it")
    return cs.get("modelIdentifier"), root.get("instantiationToken"), variables


def native_model_description3(source_xml: str, native_sources: dict[str, bytes]) -> str:
    """modelDescription.xml of the native FMI 3.0 FMU: the source document with the generation tool,
    the capabilities and an instantiationToken hashed from it and from ``native_sources``."""
    ET.fromstring(source_xml)   # well-formed
    xml = _edit_tag(source_xml, "fmiModelDescription", {"instantiationToken": "",
                                                        "generationTool": GENERATION_TOOL3})
    xml = _edit_tag(xml, "CoSimulation", CAPABILITIES3)
    digest = hashlib.sha256(xml.encode("utf-8"))
    for name in sorted(native_sources):
        digest.update(name.encode() + b"\0" + native_sources[name] + b"\0")
    token = "{" + str(uuid.UUID(bytes=digest.digest()[:16], version=5)) + "}"
    return _edit_tag(xml, "fmiModelDescription", {"instantiationToken": token})


def build_native_fmu3(model_description_xml: str, model_sources, out_path, strict_bounds=None,
                      include_dirs=None, platforms=("linux64", "win64"), continuous_states=None) -> Path:
    """Write the native FMI 3.0 Co-Simulation FMU ``out_path`` (arguments as
    :func:`fmikit.native.cs.build.build_native_fmu`)."""
    from fmikit.native.cs import build as b
    from fmikit.native.model_header import read_variables, variable_table_header
    if continuous_states:
        raise b.NativeBuildError("FMI 3.0 native FMUs are Co-Simulation only: continuous_states (Model "
                                 "Exchange) is not supported for fmi_version=3")
    root = ET.fromstring(model_description_xml)
    if not root.get("fmiVersion", "").startswith("3."):
        raise b.NativeBuildError(f"fmi_version=3 needs an FMI 3.0 model description (this one is "
                                 f"fmiVersion={root.get('fmiVersion')!r}): write it with "
                                 "fmikit.modeldescription3.model_description3")
    model_sources = [Path(s).resolve() for s in model_sources]
    include_dirs = [Path(d).resolve() for d in (include_dirs or sorted({s.parent for s in model_sources}))]
    files = {p.name: p.read_bytes() for p in LAYER3_SOURCES + LAYER3_HEADERS}
    for name, data in b._source_digest_inputs(model_sources, include_dirs).items():
        files.setdefault(name, data)
    files.pop("fmi2_cs.c", None), files.pop("fmi2_me.c", None)   # not compiled into this binary
    xml = native_model_description3(model_description_xml, files)
    model_identifier, _token, _vars = read_variables(xml)
    header = variable_table_header(xml, strict_bounds)
    out_path = Path(out_path)
    out_path.parent.mkdir(parents=True, exist_ok=True)
    entries = {"modelDescription.xml": xml.encode("utf-8")}
    with tempfile.TemporaryDirectory(prefix=f"native3_{model_identifier}_") as tmp:
        tmp = Path(tmp)
        (tmp / "fmikit_variables.h").write_text(header)
        incs = [tmp, HERE, b.fmi_headers()] + include_dirs
        sources = list(LAYER3_SOURCES) + model_sources

        def one(platform):
            suffix = b.PLATFORMS[platform][1]
            out = tmp / platform / (model_identifier + suffix)
            out.parent.mkdir()
            b.compile_shared_library(platform, sources, incs, out, defines=[f"FMIKIT_MODEL_SYMBOL={b.MODEL_SYMBOL}"])
            return platform, out.read_bytes()

        with ThreadPoolExecutor(max_workers=2) as pool:
            for platform, data in pool.map(one, platforms):
                entries[f"binaries/{PLATFORM_TUPLES[platform]}/{model_identifier}{b.PLATFORMS[platform][1]}"] = data
    if b.OWN_LIBM.intersection(platforms):
        entries["documentation/licenses/libm.txt"] = b.libm_notice()
    return write_fmu(out_path, entries)
