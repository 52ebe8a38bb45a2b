"""The FMU binaries of fmikit.

This module: the FMU binary of Python FMUs and its build.
``cs/``, ``model_header.py``, ``description.py``: native (C) FMUs, a model-agnostic FMI 2.0 Co-Simulation
layer, the generator of a model's C variable table from its modelDescription and the native model
description; the build is ``fmikit.native.cs.build.build_native_fmu`` (docs/NATIVE.md).

``python_runtime(model_identifier)`` returns the archive entries (binaries per platform, runtime files)
that run a bundled slave (raising ``runtime.RuntimeBuildError`` when the binary cannot be compiled);
``runtime_sources()`` lists the files they are built from (for staleness). This package does not import
the builder, which uses it.
The binary is ``fmi2_python.c`` (docs/RUNTIME.md), cross-compiled with zig by :mod:`fmikit.native.runtime`.
"""

import functools
import hashlib
import tempfile
from pathlib import Path

from . import runtime

_HERE = Path(__file__).resolve().parent


@functools.lru_cache(maxsize=None)
def _compiled(source_digest):
    del source_digest   # the cache key: a changed source is compiled again
    with tempfile.TemporaryDirectory(prefix="fmikit_cc_") as tmp:
        return runtime.compile_runtime(tmp)


def runtime_sources():
    return [runtime.SOURCE, Path(runtime.__file__).resolve(), Path(__file__).resolve()]


def python_runtime(model_identifier):
    """Archive entries of the binary that runs a pythonfmu slave: one per platform zig builds here
    (linux64 and win64 always), and the resources/fmikit/ files the binary reads."""
    digest = hashlib.sha256(b"".join(p.read_bytes() for p in runtime_sources())).hexdigest()
    entries = {f"binaries/{plat}/{runtime.binary_name(plat, model_identifier)}": data
               for plat, data in _compiled(digest).items()}
    entries.update({f"resources/{name}": data for name, data in runtime.runtime_resources(model_identifier).items()})
    return entries
