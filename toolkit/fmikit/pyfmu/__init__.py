"""The binary of Python FMUs and its build: apart from the Python-free native layer (:mod:`fmikit.native`).

``python_runtime(model_identifier, platforms, fmi_version=2)`` returns the archive entries (binaries per
platform, runtime files) that run a bundled slave under FMI 2.0 or FMI 3.0 (raising
``RuntimeBuildError`` when a binary cannot be compiled); ``runtime_sources()`` lists the files they are
built from (for staleness). This package does not import the builder, which uses it.

The binaries (docs/RUNTIME.md, docs/FMI3.md) are C: one version-neutral layer (``pyfmu_layer.c``: the
instance, its state machine, the slave's calls, the FMU state; ``pyfmu_values.c``: the values by type,
over the rows of ``pyfmu_types.h``) and the runtime under it (``pyfmu_slave.c``, ``pyfmu_table.c``,
``pyfmu_discovery.c``, ``pyfmu_resources.c``, ``pyfmu_files.c``, ``pyfmu_cpython.c``), with a thin
adapter per FMI version over a name table (``fmi2_python.c``, ``fmi3_python.c``; the functions both pass
straight to the layer are the rows of ``pyfmu_calls.h``), cross-compiled with zig by
:mod:`fmikit.pyfmu.binary`.

Compiled binaries are kept in the content-addressed cache of :mod:`fmikit.toolchain`: one file per
platform and FMI version, named by the SHA-256 of everything the bytes depend on (the C sources, the FMI
headers, the build code, the zig version).
"""

import functools
import hashlib
import os
from pathlib import Path

from fmikit import toolchain

from . import binary
from .binary import (ALL, PLATFORMS, RuntimeBuildError, host_platform, platform_folders,  # noqa: F401
                     select_platforms)


@functools.lru_cache(maxsize=None)
def _compiled(source_digest, platform_folder, fmi_version=2):
    """The binary of one platform: from this process, else from the disk cache, else compiled (and stored)."""
    def make():
        import tempfile
        with tempfile.TemporaryDirectory(prefix="fmikit_cc_") as tmp:
            return binary.compile_runtime(tmp, [platform_folder], fmi_version)[platform_folder]
    return toolchain.cached_binary(toolchain.binary_key(platform_folder, source_digest), make)


def runtime_sources(fmi_version=2):
    """Every file the FMI ``fmi_version`` binary is built from: its C sources and the build code."""
    build = [Path(binary.__file__).resolve(), Path(__file__).resolve(), Path(toolchain.__file__).resolve()]
    return binary.sources(fmi_version) + build


def source_digest(fmi_version=2):
    """SHA-256 of everything the FMI ``fmi_version`` binaries are compiled from: the sources, the build code,
    the FMI headers."""
    h = hashlib.sha256()
    files = runtime_sources(fmi_version) + [binary.headers() / name for name in binary.HEADERS[fmi_version]]
    for p in files:
        data = p.read_bytes()
        h.update(f"{p.name}\0{len(data)}\0".encode())
        h.update(data)
    return h.hexdigest()


def compiled_binaries(platforms=None, fmi_version=2):
    """{platform folder: binary bytes} for ``platforms`` (default all); missing ones compiled in parallel."""
    wanted = select_platforms(platforms)
    digest = source_digest(fmi_version)
    from concurrent.futures import ThreadPoolExecutor
    with ThreadPoolExecutor(max_workers=max(1, min(len(wanted), os.cpu_count() or 1))) as pool:
        return dict(zip(wanted, pool.map(lambda plat: _compiled(digest, plat, fmi_version), wanted)))


def python_runtime(model_identifier, platforms=None, fmi_version=2):
    """Archive entries of the binary that runs a pythonfmu slave under FMI ``fmi_version`` (2 or 3): one per
    platform of ``platforms`` ("all", the default: linux64, win64, aarch64-linux, darwin64; "host": this
    machine's only; or a list of folders), in that version's binary folders (FMI 3.0: x86_64-linux,
    x86_64-windows, aarch64-linux, x86_64-darwin and aarch64-darwin), and the resources/fmikit/ files the
    binary reads."""
    entries = {f"binaries/{folder}/{binary.binary_name(plat, model_identifier)}": data
               for plat, data in compiled_binaries(platforms, fmi_version).items()
               for folder in platform_folders(plat, fmi_version)}
    entries.update({f"resources/{name}": data for name, data in binary.runtime_resources(model_identifier).items()})
    return entries
