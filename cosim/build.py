"""Build the arm's six FMUs (``python cosim/build.py [--force] [--out DIR] [--platforms all|host] [NAME ...]``).

Each FMU is made by the toolkit's builder (``fmikit.builder``) from its spec: ``plant_fmu.RobotArmPlant``,
``reference_fmu.ReferenceTrajectory`` and ``controller_fmu.<ModelIdentifier>`` for the four controllers.
Output: ``<out>/<ModelIdentifier>.fmu`` (default ``fmus/``); an FMU is rebuilt when missing, when an input
of its build changed (a hash of its sources, the toolkit's build code, its binaries' sources and the
toolkit's version, recorded in ``<ModelIdentifier>.fmu.inputs``: cosim/build_inputs.py; never file
times), or when it lacks a platform asked for. ``--platforms all`` (the default)
builds the binaries of every platform (linux64, win64, aarch64-linux, darwin64): FMUs to hand to other
machines and tools. ``--platforms host`` builds only this machine's binary: FMUs run here only, as
``python cosim/run.py`` does (quicker on a fresh machine, which otherwise compiles every cross runtime once).
``--fmi 2`` (the default), ``--fmi 3`` or ``--fmi 2,3``: the FMI version(s), for the Python FMUs and with
``--native`` for the native ones. FMI 3.0 FMUs go to a ``fmi3/`` folder beside the FMI 2.0 ones:
``<out>/fmi3/<ModelIdentifier>.fmu`` and ``<out>/native/fmi3/<ModelIdentifier>.fmu`` (docs/FMI3.md); the
native plant has a Model Exchange interface in both versions.
Installed as the console script ``fmi-arm-build``.
"""

import argparse
import functools
import sys
import zipfile
from pathlib import Path

from cosim.build_inputs import digest, is_current, record, toolkit_files
from cosim.fmu_specs import FMU_DIR, GENERATION_TOOL, SPECS  # noqa: F401 - re-exported
from fmikit.builder import BuildError, build_fmu, fmi_versions, fmu_path, source_files
from fmikit.pyfmu import RuntimeBuildError, platform_folders, python_runtime, select_platforms


def _platforms(platforms):
    try:
        return select_platforms(platforms)
    except RuntimeBuildError as e:
        raise BuildError(str(e)) from None


def platforms_of(fmu):
    """The platform folders an FMU has binaries for."""
    with zipfile.ZipFile(fmu) as z:
        return {n.split("/")[1] for n in z.namelist() if n.startswith("binaries/") and n.count("/") >= 2}


def inputs(name, fmi_version=2) -> str:
    """The digest of every input of the Python FMU ``name``'s build (cosim/build_inputs.py): the files the
    builder bundles or builds it with (fmikit.builder.source_files, the toolkit's build code, these
    scripts), the digest of its binaries' sources (C, FMI headers, build code), the FMI version and the
    generation tool. The platforms are not among them: an FMU has the platforms it was built for."""
    from fmikit.pyfmu import source_digest
    here = Path(__file__).resolve().parent
    files = source_files(SPECS[name], fmi_version=fmi_version) + toolkit_files()
    files += [here / f for f in ("build.py", "fmu_specs.py", "build_inputs.py")]
    return digest(files, model=name, fmi_version=fmi_version, generation_tool=GENERATION_TOOL,
                  binaries=source_digest(fmi_version))


def is_stale(name, out_dir=FMU_DIR, platforms="all", fmi_version=2):
    """True when the FMU is missing, was built from other inputs than the build would read now
    (:func:`inputs`), or lacks a platform of ``platforms``."""
    fmu = fmu_path(out_dir, name, fmi_version)
    if not is_current(fmu, inputs(name, fmi_version)):
        return True
    try:
        wanted = {folder for p in _platforms(platforms) for folder in platform_folders(p, fmi_version)}
        return not wanted <= platforms_of(fmu)
    except zipfile.BadZipFile:
        return True


def _versions(fmi):
    return fmi_versions(fmi) if isinstance(fmi, str) else tuple(fmi) if isinstance(fmi, (tuple, list)) else (fmi,)


def build(names=None, out_dir=FMU_DIR, force=False, quiet=False, platforms="all", fmi=2):
    """Build the named FMUs (default: all six) that are missing, stale or lack a platform of ``platforms``
    ("all", "host" or a comma list of platform folders), for FMI version(s) ``fmi`` (2, 3, "2,3" or a
    tuple); returns the paths of all named, version by version."""
    names = list(names or SPECS)
    unknown = [n for n in names if n not in SPECS]
    if unknown:
        raise BuildError(f"unknown FMU {', '.join(unknown)}; known: {', '.join(SPECS)}")
    paths = []
    for version in _versions(fmi):
        runtime = functools.partial(python_runtime, platforms=_platforms(platforms), fmi_version=version)
        for name in names:
            if force or is_stale(name, out_dir, platforms, version):
                path = build_fmu(SPECS[name], out_dir, runtime=runtime, generation_tool=GENERATION_TOOL,
                                 fmi_version=version)
                record(path, inputs(name, version))
                if not quiet:
                    print(f"built {path}")
            paths.append(fmu_path(out_dir, name, version))
    return paths


#: the platforms of the native FMI 3.0 FMUs (those of the FMI 3.0 native layer)
NATIVE3_PLATFORMS = ("linux64", "win64")


def native3_is_stale(name, out_dir, platforms=NATIVE3_PLATFORMS):
    """True unless the native FMI 3.0 FMU was built from the inputs the build would read now."""
    from cosim import native_build
    fmu = fmu_path(native_build.native_dir(out_dir), name, 3)
    return not is_current(fmu, native_build.inputs(name, platforms, fmi_version=3))


def build_native(names=None, out_dir=FMU_DIR, force=False, quiet=False, fmi=2, platforms=NATIVE3_PLATFORMS):
    """The native FMUs (cosim/native_build.py) for FMI version(s) ``fmi``: FMI 2.0 in ``<out>/native/``,
    FMI 3.0 in ``<out>/native/fmi3/`` (the plant with Model Exchange too, as in FMI 2.0), for ``platforms`` (default linux64 and win64);
    returns the paths of all named, version by version."""
    from cosim import native_build
    names = list(names or SPECS)
    unknown = [n for n in names if n not in SPECS]
    if unknown:
        raise BuildError(f"unknown FMU {', '.join(unknown)}; known: {', '.join(SPECS)}")
    paths = []
    for version in _versions(fmi):
        if version == 2:
            paths += native_build.build(names, out_dir, force=force, quiet=quiet, platforms=tuple(platforms))
            continue
        for name in names:
            path = fmu_path(native_build.native_dir(out_dir), name, version)
            if force or native3_is_stale(name, out_dir, platforms):
                native_build.build_one(name, out_dir, platforms=tuple(platforms), fmi_version=version)
                record(path, native_build.inputs(name, platforms, fmi_version=3))
                if not quiet:
                    print(f"built {path}")
            paths.append(path)
    return paths


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("names", nargs="*", help=f"FMUs to build (default: all of {', '.join(SPECS)})")
    ap.add_argument("--out", default=str(FMU_DIR), help="output folder (default: fmus/ of the source checkout, else of the working directory)")
    ap.add_argument("--force", action="store_true", help="rebuild even when up to date")
    ap.add_argument("--platforms", default="all", metavar="all|host|LIST",
                    help="binaries to build: all (default; FMUs for other machines), host (this machine only) "
                         "or a comma list of linux64, win64, aarch64-linux, darwin64")
    ap.add_argument("--native", action="store_true",
                    help="build the native (C) FMUs into OUT/native/ instead (cosim/native_build.py)")
    ap.add_argument("--fmi", default="2", metavar="2|3|2,3",
                    help="FMI version(s): 2 (default), 3 or 2,3; FMI 3.0 FMUs go to OUT/fmi3/ (OUT/native/fmi3/)")
    args = ap.parse_args(argv)
    try:
        versions = fmi_versions(args.fmi)
        if args.native:
            from cosim import native_build
            paths = build_native(args.names, args.out, force=args.force, fmi=versions)
            args.out = str(native_build.native_dir(args.out))
        else:
            paths = build(args.names, args.out, force=args.force, platforms=args.platforms, fmi=versions)
    except BuildError as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    print(f"{len(paths)} FMUs in {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
