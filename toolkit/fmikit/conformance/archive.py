"""Opening an FMU file before anything of it runs: one clear line for each way it can be malformed.

:func:`open_fmu` reads the archive and its model description without extracting or loading anything. It
raises :class:`Malformed` (one line, with the clause it breaks) for a file that is no zip archive, an
archive with a member that would be written outside the extraction folder, no or an ill-formed
``modelDescription.xml``, a description fmpy cannot read, and an FMU with neither a binary nor sources. What
fmikit cannot run (no Co-Simulation interface, no binary for this platform) is not malformed: it is the
``runnable`` reason of the :class:`Opened` FMU, and the checks that need a running FMU are "not checked".
"""
from __future__ import annotations

import posixpath
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

from .rules import clause


class Malformed(Exception):
    """The FMU file is malformed: ``line`` says how, ``clause`` (a key of rules.CLAUSES) what it breaks."""

    def __init__(self, line, clause_key="distribution", version=2):
        super().__init__(line)
        self.line, self.clause, self.version = line, clause_key, version

    def text(self):
        return f"{self.line} ({clause(self.clause, self.version)})"


class Opened:
    """An FMU whose archive and description are sound: ``md`` (fmpy's reading, types as the XML writes
    them), ``version`` (2 or 3), ``runnable`` (None, or why its Co-Simulation binary cannot run here),
    ``runnable_me`` (the same of its Model Exchange binary)."""

    def __init__(self, path, md, version, runnable, runnable_me=None):
        self.path, self.md, self.version, self.runnable = Path(path), md, version, runnable
        self.runnable_me = runnable_me

    def runnable_as(self, interface):
        """None, or why the binary of ``interface`` ("CoSimulation", "ModelExchange") cannot run here."""
        return self.runnable_me if interface == "ModelExchange" else self.runnable


def _escapes(name):
    """A member path that leaves the folder it is extracted to (absolute, a drive, or '..' above it)."""
    if name.startswith(("/", "\\")) or (len(name) > 1 and name[1] == ":"):
        return True
    return posixpath.normpath(name.replace("\\", "/")).split("/")[0] == ".."


def _archive(path):
    try:
        with zipfile.ZipFile(path) as z:
            names = z.namelist()
            escaping = [n for n in names if _escapes(n)]
            if escaping:
                raise Malformed(f"the archive member {escaping[0]!r} would be written outside the folder the FMU is "
                                "extracted to: refused, nothing extracted")
            if "modelDescription.xml" not in names:
                raise Malformed("the archive has no modelDescription.xml at its root")
            return names, z.read("modelDescription.xml")
    except (zipfile.BadZipFile, zipfile.LargeZipFile, OSError, EOFError) as e:
        raise Malformed(f"not a zip archive: {e}") from None


def _variables(root, version):
    """The first variable that no FMI reader can take (no name, no value reference, a type the version
    does not have): a Malformed line, before fmpy reads the description."""
    from .. import types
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
        if var.get("valueReference") is None or not var.get("valueReference").strip().isdigit():
            return f"{label} has no valueReference that is a number: {var.get('valueReference')!r}"
        if tag not in known:
            return f"{label} is of type {tag!r}, which FMI {version}.0 does not have"
    return None


def _version(xml):
    try:
        root = ET.fromstring(xml)
    except ET.ParseError as e:
        raise Malformed(f"modelDescription.xml is not well-formed XML: {e}", "description") from None
    if root.tag != "fmiModelDescription":
        raise Malformed(f"modelDescription.xml's root element is <{root.tag}>, not <fmiModelDescription>",
                        "description")
    text = root.get("fmiVersion") or ""
    if not text.startswith(("2.", "3.")):
        raise Malformed(f"fmiVersion {text!r} is neither 2.0 nor 3.0: fmikit checks FMI 2.0 and FMI 3.0 FMUs",
                        "description")
    version = int(text[0])
    problem = _variables(root, version)
    if problem:
        raise Malformed(f"modelDescription.xml: {problem}", "model-variables", version)
    return version


def _runnable(md, names, version):
    """Why the FMU's Co-Simulation binary cannot run here (None: it can)."""
    if md.coSimulation is None:
        others = [n for n, i in (("Model Exchange", md.modelExchange),
                                 ("Scheduled Execution", getattr(md, "scheduledExecution", None))) if i is not None]
        if others == ["Scheduled Execution"]:
            return "the FMU has only a Scheduled Execution interface, which fmikit does not run"
        return (f"the FMU has no Co-Simulation interface (only {' and '.join(others) or 'none'}); fmikit's checks "
                "drive Co-Simulation FMUs")
    return _binary_runs(md.coSimulation.modelIdentifier, names, version)


def _runnable_me(md, names, version):
    """Why the FMU's Model Exchange binary cannot run here (None: it can)."""
    if md.modelExchange is None:
        return "the FMU has no Model Exchange interface"
    if md.coSimulation is None:
        return _binary_runs(md.modelExchange.modelIdentifier, names, version)
    try:    # the FMU's verdict on opening is its Co-Simulation binary's (above); this one only skips the checks
        return _binary_runs(md.modelExchange.modelIdentifier, names, version)
    except Malformed as e:
        return e.line


def _binary_runs(model_identifier, names, version):
    """Why the binary of ``model_identifier`` cannot run here (None: it can)."""
    import fmpy
    platform = fmpy.platform if version == 2 else fmpy.platform_tuple
    binary = f"binaries/{platform}/{model_identifier}{fmpy.sharedLibraryExtension}"
    if binary in names:
        return None
    platforms = sorted({n.split("/")[1] for n in names if n.startswith("binaries/") and n.count("/") >= 2})
    if not platforms and not any(n.startswith("sources/") for n in names):
        raise Malformed(f"the FMU has neither a binary ({binary} is missing) nor sources", "distribution", version)
    if platforms:
        return f"the FMU has no binary for {platform} ({binary} is missing; it has {', '.join(platforms)})"
    return "a source-code FMU: fmikit runs an FMU's binary"


def open_fmu(path) -> Opened:
    """The FMU at ``path``, read but not extracted (:class:`Malformed` when it is malformed)."""
    from fmpy import read_model_description
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"no such FMU file: {path}")
    names, xml = _archive(path)
    version = _version(xml)
    try:
        md = read_model_description(str(path), validate=False)
    except Exception as e:  # noqa: BLE001 - fmpy raises whatever its parser meets; one line says what
        raise Malformed(f"modelDescription.xml cannot be read: {type(e).__name__}: {e}", "description",
                        version) from None
    return Opened(path, md, version, _runnable(md, names, version), _runnable_me(md, names, version))
