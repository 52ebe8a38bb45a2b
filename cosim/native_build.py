"""Build the six native (C) FMUs: ``python cosim/build.py --native [--force] [--out DIR] [NAME ...]``.

Placement and naming: ``<out>/native/<ModelIdentifier>.fmu`` (default ``fmus/native/``), beside the
Python FMUs ``<out>/<ModelIdentifier>.fmu``. A native FMU has the same model identifier, variables,
value references, units, bounds, ModelStructure and DefaultExperiment as its Python twin (its own
GUID), so either folder can be given to ``cosim/run.py --fmu-dir``.

What this module knows of the arm (fmikit.native knows nothing of it): the C sources of each model
(armcore/native/), the strict bounds of each parameter (armcore's Param tables: the XML has closed
bounds only), and where the source model description comes from: ``python_model_description``.
"""
from __future__ import annotations

from pathlib import Path

import fmikit.native

ROOT = Path(__file__).resolve().parent.parent
NATIVE_CORE = ROOT / "armcore" / "native"
LAYER = Path(fmikit.native.__file__).resolve().parent

_COMMON = ["arm.c"]
_LAW = ["arm.c", "controller_base.c"]
#: model identifier -> C sources in armcore/native (the first binds the model to the layer)
SOURCES = {
    "RobotArmPlant": ["fmu_plant.c", "plant.c", "disturbance.c"] + _COMMON,
    "ReferenceTrajectory": ["fmu_reference.c", "reference.c"],
    "ProposedANFTSMC": ["fmu_proposed.c", "proposed.c"] + _LAW,
    "ANFTSMC16": ["fmu_anftsmc16.c", "anftsmc16.c"] + _LAW,
    "FNTSMC17": ["fmu_fntsmc17.c", "fntsmc17.c"] + _LAW,
    "SFSMC21": ["fmu_sfsmc21.c", "sfsmc21.c"] + _LAW,
}
CONTROLLER_KEYS = {"ProposedANFTSMC": "proposed", "ANFTSMC16": "anftsmc16", "FNTSMC17": "fntsmc17",
                   "SFSMC21": "sfsmc21"}


def native_dir(out_dir) -> Path:
    return Path(out_dir) / "native"


def parameter_specs(name):
    """(FMI name, armcore Param) of every parameter of the FMU ``name``, as the FMU specs (controller_fmu) declare them."""
    from armcore.arm import NOMINAL_ARM_SPEC
    from armcore.controllers.catalog import CONTROLLERS
    from armcore.plant import PLANT_SPEC
    from armcore.reference import REFERENCE_SPEC
    if name == "RobotArmPlant":
        return [(p.name, p) for p in PLANT_SPEC]
    if name == "ReferenceTrajectory":
        return [(p.name, p) for p in REFERENCE_SPEC]
    law = CONTROLLERS[CONTROLLER_KEYS[name]]
    return [(p.name, p) for p in law.GAIN_SPEC] + [("nominal." + p.name, p) for p in NOMINAL_ARM_SPEC]


def strict_bounds(name):
    return {n: (bool(p.lower_open), bool(p.upper_open)) for n, p in parameter_specs(name)
            if p.lower_open or p.upper_open}


def python_model_description(name) -> str:
    """The Python FMU's modelDescription.xml (the source of the native one), written from its spec by
    fmikit.modeldescription as cosim/build.py does (its GUID is replaced by the native one)."""
    from cosim import build as py_build
    from fmikit.builder import load_spec
    from fmikit.modeldescription import model_description
    _module, spec = load_spec(py_build.SPECS[name])
    return model_description(spec, generation_tool=py_build.GENERATION_TOOL).decode("utf-8")


def source_files(name):
    """Every file whose change makes the native FMU ``name`` stale."""
    from cosim import build as py_build
    from fmikit.builder import source_files as spec_sources
    files = [NATIVE_CORE / f for f in SOURCES[name]] + sorted(NATIVE_CORE.glob("*.h"))
    files += sorted((LAYER / "cs").glob("*.[ch]")) + [LAYER / "model_header.py", LAYER / "description.py"]
    files += [Path(__file__).resolve(), Path(py_build.__file__).resolve()]
    return files + [Path(f) for f in spec_sources(py_build.SPECS[name])]


def is_stale(name, out_dir) -> bool:
    fmu = native_dir(out_dir) / f"{name}.fmu"
    if not fmu.exists():
        return True
    built = fmu.stat().st_mtime
    return any(f.stat().st_mtime > built for f in source_files(name))


#: FMUs that also implement Model Exchange: their continuous states and the units of the derivatives
CONTINUOUS_STATES = {"RobotArmPlant": [("q1", "rad/s"), ("q2", "rad/s"), ("dq1", "rad/s2"), ("dq2", "rad/s2")]}


def build_one(name, out_dir, platforms=("linux64", "win64")) -> Path:
    from fmikit.native.cs.build import build_native_fmu
    xml = python_model_description(name)
    return build_native_fmu(xml, [NATIVE_CORE / f for f in SOURCES[name]], native_dir(out_dir) / f"{name}.fmu",
                            strict_bounds=strict_bounds(name), include_dirs=[NATIVE_CORE],
                            platforms=platforms, continuous_states=CONTINUOUS_STATES.get(name))


def build(names=None, out_dir=None, force=False, quiet=False, platforms=("linux64", "win64")):
    """Build the named native FMUs (default: all six) that are missing or stale; returns their paths."""
    from cosim import build as py_build
    out_dir = Path(out_dir or py_build.FMU_DIR)
    names = list(names or SOURCES)
    unknown = [n for n in names if n not in SOURCES]
    if unknown:
        raise py_build.BuildError(f"unknown FMU {', '.join(unknown)}; known: {', '.join(SOURCES)}")
    for n in names:
        if force or is_stale(n, out_dir):
            path = build_one(n, out_dir, platforms)
            if not quiet:
                print(f"built {path}")
    return [native_dir(out_dir) / f"{n}.fmu" for n in names]
