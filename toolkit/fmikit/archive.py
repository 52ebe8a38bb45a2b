"""The FMU archive: writing one whose bytes depend on its members alone (one writer for Python and native
FMUs), and reading one before anything of it is extracted or runs (one reader for the binding, the master,
fmikit.check and fmikit.conformance).

:func:`read_fmu_file` refuses, with an :class:`ArchiveError` of one line, a file that is no zip archive, an
archive with a member that would be written outside the folder it is extracted to ("zip slip"), no or an
ill-formed ``modelDescription.xml``, an FMI version other than 2.0 and 3.0, an interface without its
``modelIdentifier``, no GUID (FMI 3.0: instantiation token), a variable that no reader can take (no name,
no value reference that is an unsigned 32-bit number, a type the version does not have, an array dimension
that gives no size), and a ModelStructure entry naming a variable that does not exist.
:func:`extract` extracts an archive only after the first two checks.
"""
import os
import posixpath
import xml.etree.ElementTree as ET
import zipfile
import zlib
from pathlib import Path

#: every member's time stamp (the earliest a zip can hold): the build's date never enters the bytes
ZIP_DATE = (1980, 1, 1, 0, 0, 0)


def write_fmu(path, entries):
    """Write a reproducible zip archive of {archive name: bytes} to ``path`` (atomically): members sorted,
    deflated, dated :data:`ZIP_DATE`, binaries executable."""
    path = Path(path)
    tmp = path.with_suffix(".fmu.part")
    with zipfile.ZipFile(tmp, "w", compression=zipfile.ZIP_DEFLATED) as z:
        for name in sorted(entries):
            info = zipfile.ZipInfo(name, date_time=ZIP_DATE)
            info.compress_type = zipfile.ZIP_DEFLATED
            info.external_attr = (0o755 if name.startswith("binaries/") else 0o644) << 16
            z.writestr(info, entries[name])
    os.replace(tmp, path)
    return path


class ArchiveError(ValueError):
    """An FMU file no reader should take further. ``line``: what is wrong, in one line; ``part``: the part of
    the standard it breaks ("distribution": the archive; "description": the description schema;
    "model-variables": a variable); ``version``: the FMI version its description declares (2 until read)."""

    def __init__(self, line, part="distribution", version=2):
        super().__init__(line)
        self.line, self.part, self.version = line, part, version


def _escapes(name):
    """A member path that leaves the folder it is extracted to (absolute, a drive, or '..' above it)."""
    if name.startswith(("/", "\\")) or (len(name) > 1 and name[1] == ":"):
        return True
    return posixpath.normpath(name.replace("\\", "/")).split("/")[0] == ".."


def members(path):
    """The member names of the FMU archive at ``path`` (ArchiveError: not a zip archive, or a member that
    would be written outside the extraction folder)."""
    try:
        with zipfile.ZipFile(path) as z:
            names = z.namelist()
    except (zipfile.BadZipFile, zipfile.LargeZipFile, OSError, EOFError) as e:
        raise ArchiveError(f"not a zip archive: {e}") from None
    escaping = [n for n in names if _escapes(n)]
    if escaping:
        raise ArchiveError(f"the archive member {escaping[0]!r} would be written outside the folder the FMU is "
                           "extracted to: refused, nothing extracted")
    return names


def extract(path, folder):
    """Extract the FMU archive at ``path`` into ``folder`` once :func:`members` accepts it (fmpy's extraction,
    which also refuses backslashes and drive letters)."""
    from fmpy import extract as fmpy_extract
    members(path)
    fmpy_extract(str(path), str(folder))


def _variable_problem(root, version):
    """The first variable that no FMI reader can take, in one line (None: every variable can be read)."""
    from . import types
    known = set(types.BY_FMI2) if version == 2 else set(types.BY_FMI3) | set(types.UNSUPPORTED_FMI3)
    variables = root.find("ModelVariables")
    for k, var in enumerate(variables if variables is not None else (), start=1):
        if version == 2:
            if var.tag != "ScalarVariable":
                continue
            element = next(iter(var), None)
            tag = element.tag if element is not None else None
        else:
            tag = var.tag
        label = f"variable {var.get('name')!r}" if var.get("name") else f"variable {k}"
        if not var.get("name"):
            return f"{label} of ModelVariables has no name"
        vr = (var.get("valueReference") or "").strip()
        if not vr.isdigit() or int(vr) >= 1 << 32:
            return (f"{label} has no valueReference that is an unsigned 32-bit number: "
                    f"{var.get('valueReference')!r}")
        if tag is None:
            return f"{label} has no type element (<Real>, <Integer>, ...)"
        if tag not in known:
            return f"{label} is of type {tag!r}, which FMI {version}.0 does not have"
    return _dimension_problem(list(variables)) if version == 3 and variables is not None else None


def _dimension_problem(variables):
    """The first FMI 3.0 array dimension that gives no size: a ``start`` that is no integer, or a
    ``valueReference`` of no variable whose start is one integer (None: every dimension has a size)."""
    starts = {(v.get("valueReference") or "").strip(): v for v in variables}
    for var in variables:
        for d in var.findall("Dimension"):
            where = f"variable {var.get('name')!r}: its <Dimension"
            if d.get("start") is not None:
                if not d.get("start").strip().isdigit():
                    return f"{where} start={d.get('start')!r}> is not a size"
                continue
            ref = (d.get("valueReference") or "").strip()
            size = starts.get(ref)
            if size is None:
                return f"{where} valueReference={d.get('valueReference')!r}> names no variable"
            if not (size.get("start") or "").strip().isdigit():
                return (f"{where} valueReference={ref!r}> names {size.get('name')!r}, whose start "
                        f"{size.get('start')!r} is not a size")
    return None


def _root_problem(root, version):
    """A required attribute of the root or of an interface that is missing (None: all are there)."""
    token = "guid" if version == 2 else "instantiationToken"
    if not root.get(token):
        return f"<fmiModelDescription> has no {token}"
    for interface in root:
        if interface.tag in ("CoSimulation", "ModelExchange", "ScheduledExecution") \
                and not interface.get("modelIdentifier"):
            return f"<{interface.tag}> has no modelIdentifier"
    return None


#: the elements of ModelStructure that name a variable and its dependencies (FMI 3.0; FMI 2.0: <Unknown>)
_STRUCTURE3 = ("Output", "ContinuousStateDerivative", "ClockedState", "InitialUnknown", "EventIndicator")


def _structure_problem(root, version):
    """The first ModelStructure entry that names no variable, or depends on one that does not exist (FMI 2.0:
    by 1-based index into ModelVariables, FMI 3.0: by value reference); None when every one does."""
    structure = root.find("ModelStructure")
    if structure is None:
        return None
    variables = root.find("ModelVariables")
    variables = list(variables) if variables is not None else []
    if version == 2:
        n = sum(v.tag == "ScalarVariable" for v in variables)
        entries = [(f"<{group.tag}><Unknown index={u.get('index')!r}>", [u.get("index") or ""],
                    u.get("dependencies")) for group in structure for u in group if u.tag == "Unknown"]
        known = {str(k) for k in range(1, n + 1)}
        what = f"no index of ModelVariables (1 to {n})"
    else:
        entries = [(f"<{e.tag} valueReference={e.get('valueReference')!r}>", [e.get("valueReference") or ""],
                    e.get("dependencies")) for e in structure if e.tag in _STRUCTURE3]
        known = {(v.get("valueReference") or "").strip() for v in variables}
        what = "no variable's value reference"
    for label, named, dependencies in entries:
        for ref in named + (dependencies or "").split():
            if ref.strip() not in known:
                return f"ModelStructure: {label} names {ref!r}, {what}"
    return None


def description_version(xml):
    """The FMI version (2 or 3) of the model description ``xml`` (bytes), once it is well-formed, of FMI 2.0
    or 3.0, and every variable can be read (ArchiveError otherwise)."""
    try:
        root = ET.fromstring(xml)
    except ET.ParseError as e:
        raise ArchiveError(f"modelDescription.xml is not well-formed XML: {e}", "description") from None
    if root.tag != "fmiModelDescription":
        raise ArchiveError(f"modelDescription.xml's root element is <{root.tag}>, not <fmiModelDescription>",
                           "description")
    text = root.get("fmiVersion") or ""
    if not text.startswith(("2.", "3.")):
        raise ArchiveError(f"fmiVersion {text!r} is neither 2.0 nor 3.0 (fmikit reads FMI 2.0 and FMI 3.0 FMUs)",
                           "description")
    version = int(text[0])
    problem = _root_problem(root, version)
    if problem:
        raise ArchiveError(f"modelDescription.xml: {problem}", "description", version)
    problem = _variable_problem(root, version)
    if problem:
        raise ArchiveError(f"modelDescription.xml: {problem}", "model-variables", version)
    problem = _structure_problem(root, version)
    if problem:
        raise ArchiveError(f"modelDescription.xml: {problem}", "model-structure", version)
    return version


def read_fmu_file(path):
    """(member names, modelDescription.xml's bytes, FMI version) of the FMU at ``path``, read but not
    extracted; ArchiveError in one line for each way the file is malformed (the module's list)."""
    names = members(path)
    if "modelDescription.xml" not in names:
        raise ArchiveError("the archive has no modelDescription.xml at its root")
    try:
        with zipfile.ZipFile(path) as z:
            xml = z.read("modelDescription.xml")
    except (zipfile.BadZipFile, zlib.error, OSError, EOFError) as e:    # a member cut short, a bad CRC
        raise ArchiveError(f"modelDescription.xml cannot be read from the archive: {e}") from None
    return names, xml, description_version(xml)
