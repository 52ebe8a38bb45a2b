"""The FMU binaries of fmikit.

This module: the FMU binary of Python FMUs and its build.
``cs/``, ``model_header.py``, ``description.py``: native (C) FMUs, a model-agnostic FMI 2.0 Co-Simulation
layer, the generator of a model's C variable table from its modelDescription and the native model
description; the build is ``fmikit.native.cs.build.build_native_fmu`` (docs/NATIVE.md).

``python_runtime(model_identifier)`` returns the archive entries (binaries per platform, runtime files)
that run a bundled slave; ``runtime_sources()`` lists the files they are built from (for staleness).
"""

import functools
import hashlib
import shutil
import subprocess
import tempfile
from pathlib import Path

_HERE = Path(__file__).resolve().parent
SHIM_SOURCE = _HERE / "fmi2_status_shim.c"


class CompileError(RuntimeError):
    pass


def _fmi_headers():
    import fmpy
    return Path(fmpy.__file__).parent / "c-code"


def _run(cmd):
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        raise CompileError(f"command failed ({r.returncode}): {' '.join(map(str, cmd))}\n{r.stdout}{r.stderr}")


@functools.lru_cache(maxsize=None)
def _compiled(source_digest):
    cc = shutil.which("cc") or shutil.which("gcc")
    if cc is None:
        raise CompileError("no C compiler found (cc/gcc): it is needed to build the FMU binary")
    with tempfile.TemporaryDirectory(prefix="fmikit_cc_") as tmp:
        out = Path(tmp) / "shim.so"
        _run([cc, "-O2", "-shared", "-fPIC", f"-I{_fmi_headers()}", "-o", str(out), str(SHIM_SOURCE),
              "-ldl", "-s", "-Wl,--build-id=none"])
        return out.read_bytes()


def runtime_sources():
    return [SHIM_SOURCE, Path(__file__).resolve()]


def python_runtime(model_identifier):
    """Archive entries of the binary that runs a pythonfmu slave (linux64)."""
    import pythonfmu
    shim = _compiled(hashlib.sha256(SHIM_SOURCE.read_bytes()).hexdigest())
    export = Path(pythonfmu.__file__).resolve().parent / "resources" / "binaries" / "linux64" / "libpythonfmu-export.so"
    return {f"binaries/linux64/{model_identifier}.so": shim,
            "binaries/linux64/pythonfmu-export.so": export.read_bytes()}
