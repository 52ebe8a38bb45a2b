"""Build the six native (C) FMUs: ``python cosim/build.py --native [--force] [--out DIR] [NAME ...]``.

Each is compiled from its Python spec by fmikit.compiler (the model C is generated from armcore's
Python; no equation is written in C by hand) and built by fmikit.native.cs.build for linux64 and win64.

Placement and naming: ``<out>/native/<ModelIdentifier>.fmu`` (default ``fmus/native/``), beside the
Python FMUs ``<out>/<ModelIdentifier>.fmu``. A native FMU has the same model identifier, variables,
value references, units, bounds, ModelStructure and DefaultExperiment as its Python twin (its own
GUID), so either folder can be given to ``cosim/run.py --fmu-dir``. The plant also has a Model Exchange
interface (its continuous states q1, q2, dq1, dq2; derivatives from ``plant_fmu.RobotArmPlant.derivatives``).
"""
from __future__ import annotations

from pathlib import Path

import fmikit.compiler
import fmikit.native
from cosim.fmu_specs import FMU_DIR, SPECS
from fmikit.builder import BuildError

LAYER = Path(fmikit.native.__file__).resolve().parent
COMPILER = Path(fmikit.compiler.__file__).resolve().parent


def native_dir(out_dir) -> Path:
    return Path(out_dir) / "native"


def source_files(name):
    """Every file whose change makes the native FMU ``name`` stale."""
    from fmikit.builder import source_files as spec_sources
    files = sorted((LAYER / "cs").glob("*.[ch]")) + sorted(LAYER.glob("*.py")) + sorted((LAYER / "cs").glob("*.py"))
    files += sorted(COMPILER.glob("*.py"))
    files += [Path(__file__).resolve(), Path(__file__).resolve().parent / "fmu_specs.py"]
    return files + [Path(f) for f in spec_sources(SPECS[name])]


def is_stale(name, out_dir) -> bool:
    fmu = native_dir(out_dir) / f"{name}.fmu"
    if not fmu.exists():
        return True
    built = fmu.stat().st_mtime
    return any(f.stat().st_mtime > built for f in source_files(name))


#: FMUs that also implement Model Exchange: their continuous states and the units of the derivatives
CONTINUOUS_STATES = {"RobotArmPlant": [("q1", "rad/s"), ("q2", "rad/s"), ("dq1", "rad/s2"), ("dq2", "rad/s2")]}


def build_one(name, out_dir, platforms=("linux64", "win64")) -> Path:
    from fmikit.builder import load_spec
    from fmikit.native.cs.build import build_compiled_fmu
    module, spec = load_spec(SPECS[name])
    return build_compiled_fmu(spec, native_dir(out_dir) / f"{name}.fmu", platforms=platforms,
                              continuous_states=CONTINUOUS_STATES.get(name),
                              derivatives=getattr(module, "derivatives", None))


def build(names=None, out_dir=None, force=False, quiet=False, platforms=("linux64", "win64")):
    """Build the named native FMUs (default: all six) that are missing or stale; returns their paths."""
    out_dir = Path(out_dir or FMU_DIR)
    names = list(names or SPECS)
    unknown = [n for n in names if n not in SPECS]
    if unknown:
        raise BuildError(f"unknown FMU {', '.join(unknown)}; known: {', '.join(SPECS)}")
    for n in names:
        if force or is_stale(n, out_dir):
            path = build_one(n, out_dir, platforms)
            if not quiet:
                print(f"built {path}")
    return [native_dir(out_dir) / f"{n}.fmu" for n in names]
