"""Build the six native (C) FMUs: ``python cosim/build.py --native [--force] [--out DIR] [NAME ...]``.

Each is compiled from its Python spec by fmikit.compiler (the model C is generated from armcore's
Python; no equation is written in C by hand) and built by fmikit.native.cs.build for linux64 and win64.

An FMU is rebuilt when missing or when an input of its build changed (cosim/build_inputs.py: a hash of the
sources, fmikit/native/libm included, the flags, the platforms and the toolkit's version; never file times).

Placement and naming: ``<out>/native/<ModelIdentifier>.fmu`` (default ``fmus/native/``; FMI 3.0 builds in
``<out>/native/fmi3/``), beside the Python FMUs ``<out>/<ModelIdentifier>.fmu``. A native FMU has the same model identifier, variables,
value references, units, bounds, ModelStructure and DefaultExperiment as its Python twin (its own
GUID), so either folder can be given to ``cosim/run.py --fmu-dir``. A spec that declares continuous states
(the plant: q1, q2, dq1, dq2) gets a Model Exchange interface too, in both FMI versions, from that
declaration (fmikit.continuous).
"""
from __future__ import annotations

from pathlib import Path

from cosim.build_inputs import digest, is_current, record, toolkit_files
from cosim.fmu_specs import FMU_DIR, SPECS
from fmikit.builder import BuildError


def native_dir(out_dir) -> Path:
    return Path(out_dir) / "native"


def source_files(name, fmi_version=2):
    """Every file the native FMU ``name`` is built from: the toolkit's build code (cosim/build_inputs.py
    toolkit_files: the layer, the compiler and fmikit/native/libm/** among them), the model's sources, the
    FMI headers, the build scripts."""
    from fmikit.builder import source_files as spec_sources
    from fmikit.native.cs.build import fmi_headers
    here = Path(__file__).resolve().parent
    files = toolkit_files() + sorted(fmi_headers().glob("fmi*.h"))
    files += [here / f for f in ("native_build.py", "build.py", "fmu_specs.py", "build_inputs.py")]
    return files + [Path(f) for f in spec_sources(SPECS[name], fmi_version=fmi_version)]


def inputs(name, platforms, fmi_version=2) -> str:
    """The digest of every input of the native FMU ``name``'s build for ``platforms`` (cosim/build_inputs.py):
    its files and the compiler flags, platforms and FMI version."""
    from fmikit.native.cs.build import CFLAGS
    return digest(source_files(name, fmi_version), model=name, platforms=sorted(platforms), fmi_version=fmi_version,
                  cflags=list(CFLAGS))


def is_stale(name, out_dir, platforms=("linux64", "win64")) -> bool:
    """True unless fmus/native/<name>.fmu was built from the inputs the build would read now."""
    return not is_current(native_dir(out_dir) / f"{name}.fmu", inputs(name, platforms))


def build_one(name, out_dir, platforms=("linux64", "win64"), fmi_version=2) -> Path:
    """The native FMU ``name``: Model Exchange too when its spec declares continuous states."""
    from fmikit.builder import fmu_path, load_spec
    from fmikit.modeldescription import CS, ME
    from fmikit.native.cs.build import build_compiled_fmu
    _module, spec = load_spec(SPECS[name])
    return build_compiled_fmu(spec, fmu_path(native_dir(out_dir), name, fmi_version), platforms=platforms,
                              fmi_version=fmi_version, interfaces=(ME, CS) if spec.continuous else (CS,))


def build(names=None, out_dir=None, force=False, quiet=False, platforms=("linux64", "win64")):
    """Build the named native FMUs (default: all six) that are missing or stale; returns their paths."""
    out_dir = Path(out_dir or FMU_DIR)
    names = list(names or SPECS)
    unknown = [n for n in names if n not in SPECS]
    if unknown:
        raise BuildError(f"unknown FMU {', '.join(unknown)}; known: {', '.join(SPECS)}")
    for n in names:
        wanted = inputs(n, platforms)
        if force or not is_current(native_dir(out_dir) / f"{n}.fmu", wanted):
            path = build_one(n, out_dir, platforms)
            record(path, wanted)
            if not quiet:
                print(f"built {path}")
    return [native_dir(out_dir) / f"{n}.fmu" for n in names]
