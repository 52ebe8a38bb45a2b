"""Whether a built FMU is current: the SHA-256 of every input of its build against the one recorded beside
the FMU when it was built.

An FMU's inputs are files (the model's sources, the toolkit's build code, the C sources of its binaries
with fmikit/native/libm, the FMI headers) and settings (compiler flags, platforms, FMI version, the
toolkit's and zig's versions). :func:`digest` hashes them, each file by its content under its name. The
record, ``<FMU>.inputs`` (JSON: that digest and the FMU's own SHA-256), is written by :func:`record` after
a build; :func:`is_current` is true when the record's digest is the inputs' digest now and the FMU is
the one recorded. File times play no part: a checkout, a copy or a clock set back cannot make a stale
FMU look current, nor a touched but unchanged file a current one stale. cosim/build.py (Python FMUs,
native FMI 3.0 FMUs) and cosim/native_build.py (native FMI 2.0 FMUs) decide staleness with it.
"""
from __future__ import annotations

import hashlib
import importlib
import json
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def _version(package):
    try:
        return version(package)
    except PackageNotFoundError:
        return "unknown"


#: the parts of the toolkit no FMU is built with (running, checking and campaigning code): every other file
#: of the fmikit package is an input of every build (a module added, renamed or split is one without a list
#: to update; a change to a module of these parts rebuilds nothing)
NOT_BUILD_CODE = ("campaign", "master", "conformance", "check", "crosscheck", "ssp", "binding")


def toolkit_files() -> list[Path]:
    """Every file of the installed fmikit package (sources, C files, libm, data; not bytecode caches) but
    those under NOT_BUILD_CODE."""
    package = Path(importlib.import_module("fmikit").__file__).resolve().parent
    return sorted(p for p in package.rglob("*") if p.is_file() and "__pycache__" not in p.parts
                  and p.relative_to(package).parts[0].removesuffix(".py") not in NOT_BUILD_CODE)


def _bases():
    """Folders a file's name in the digest is taken relative to: the repository, the installed toolkit's
    and fmpy's parents (the same sources give the same digest in any checkout)."""
    return (ROOT, *(Path(importlib.import_module(p).__file__).resolve().parent.parent for p in ("fmikit", "fmpy")))


def _label(path: Path, bases) -> str:
    for base in bases:
        try:
            return path.relative_to(base).as_posix()
        except ValueError:
            continue
    return path.as_posix()


def digest(files, **settings) -> str:
    """SHA-256 of ``files`` (each by its name and content) and ``settings`` (JSON-serialisable values),
    with the toolkit's and zig's versions."""
    h = hashlib.sha256()
    settings = {**settings, "fmikit": _version("fmikit"), "ziglang": _version("ziglang")}
    h.update(json.dumps(settings, sort_keys=True).encode())
    bases = _bases()
    for label, path in sorted({_label(Path(f).resolve(), bases): Path(f) for f in files}.items()):
        data = path.read_bytes()
        h.update(f"\0{label}\0{len(data)}\0".encode())
        h.update(data)
    return h.hexdigest()


def record_path(fmu) -> Path:
    fmu = Path(fmu)
    return fmu.with_name(fmu.name + ".inputs")


def _sha256(path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def record(fmu, inputs: str) -> None:
    """Write the record of ``fmu`` just built from inputs of digest ``inputs``."""
    record_path(fmu).write_text(json.dumps({"inputs": inputs, "fmu": _sha256(fmu)}) + "\n")


def is_current(fmu, inputs: str) -> bool:
    """True when ``fmu`` exists, is the FMU its record names, and was built from inputs of digest ``inputs``."""
    try:
        rec = json.loads(record_path(fmu).read_text())
        return rec["inputs"] == inputs and rec["fmu"] == _sha256(fmu)
    except (OSError, ValueError, KeyError, TypeError):
        return False
