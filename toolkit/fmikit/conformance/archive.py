"""Opening an FMU file before anything of it runs: one clear line for each way it can be malformed.

:func:`open_fmu` reads the archive and its model description without extracting or loading anything. It
raises :class:`Malformed` (one line, with the clause it breaks) for what :func:`fmikit.archive.read_fmu_file`
refuses (the one reader of the binding, the master and the checks: no zip archive, a member that would be
written outside the extraction folder, no or an ill-formed ``modelDescription.xml``, a variable no reader can
take, ...), a description fmpy cannot read, and an FMU with neither a binary nor sources. What
fmikit cannot run (no Co-Simulation interface, no binary for this platform) is not malformed: it is the
``runnable`` reason of the :class:`Opened` FMU, and the checks that need a running FMU are "not checked".
"""
from __future__ import annotations

from pathlib import Path

from ..archive import ArchiveError, read_fmu_file
from .rules import clause


class Malformed(ArchiveError):
    """The FMU file is malformed: ``line`` says how, ``clause`` (a key of rules.CLAUSES) what it breaks."""

    def __init__(self, line, clause_key="distribution", version=2):
        super().__init__(line, clause_key, version)
        self.clause = clause_key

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
    try:
        names, _xml, version = read_fmu_file(path)
    except ArchiveError as e:
        raise Malformed(e.line, e.part, e.version) from None
    try:
        md = read_model_description(str(path), validate=False)
    except Exception as e:  # noqa: BLE001 - fmpy raises whatever its parser meets; one line says what
        raise Malformed(f"modelDescription.xml cannot be read: {type(e).__name__}: {e}", "description",
                        version) from None
    return Opened(path, md, version, _runnable(md, names, version), _runnable_me(md, names, version))
