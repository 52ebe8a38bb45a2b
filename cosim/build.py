"""Build the arm's six FMUs (``python cosim/build.py [--force] [--out DIR] [--platforms all|host] [NAME ...]``).

Each FMU is made by the toolkit's builder (``fmikit.builder``) from its spec: ``plant_fmu.RobotArmPlant``,
``reference_fmu.ReferenceTrajectory`` and ``controller_fmu.<ModelIdentifier>`` for the four controllers.
Output: ``<out>/<ModelIdentifier>.fmu`` (default ``fmus/``); an FMU is rebuilt when missing or older
than a file it is built from, or when it lacks a platform asked for. ``--platforms all`` (the default)
builds the binaries of every platform (linux64, win64, aarch64-linux, darwin64): FMUs to hand to other
machines and tools. ``--platforms host`` builds only this machine's binary: FMUs run here only, as
``python cosim/run.py`` does (quicker on a fresh machine, which otherwise compiles every cross runtime once).
Installed as the console script ``fmi-arm-build``.
"""

import argparse
import functools
import sys
import zipfile
from pathlib import Path

from cosim.fmu_specs import FMU_DIR, GENERATION_TOOL, SPECS  # noqa: F401 - re-exported
from fmikit.builder import BuildError, build_fmu, source_files
from fmikit.native import python_runtime
from fmikit.native.runtime import RuntimeBuildError, select_platforms


def _platforms(platforms):
    try:
        return select_platforms(platforms)
    except RuntimeBuildError as e:
        raise BuildError(str(e)) from None


def platforms_of(fmu):
    """The platform folders an FMU has binaries for."""
    with zipfile.ZipFile(fmu) as z:
        return {n.split("/")[1] for n in z.namelist() if n.startswith("binaries/") and n.count("/") >= 2}


def is_stale(name, out_dir=FMU_DIR, platforms="all"):
    fmu = Path(out_dir) / f"{name}.fmu"
    if not fmu.exists():
        return True
    built = fmu.stat().st_mtime
    if any(f.stat().st_mtime > built for f in source_files(SPECS[name]) + [Path(__file__).resolve()]):
        return True
    try:
        return not set(_platforms(platforms)) <= platforms_of(fmu)
    except zipfile.BadZipFile:
        return True


def build(names=None, out_dir=FMU_DIR, force=False, quiet=False, platforms="all"):
    """Build the named FMUs (default: all six) that are missing, stale or lack a platform of ``platforms``
    ("all", "host" or a comma list of platform folders); returns the paths of all named."""
    names = list(names or SPECS)
    unknown = [n for n in names if n not in SPECS]
    if unknown:
        raise BuildError(f"unknown FMU {', '.join(unknown)}; known: {', '.join(SPECS)}")
    runtime = functools.partial(python_runtime, platforms=_platforms(platforms))
    for name in names:
        if force or is_stale(name, out_dir, platforms):
            path = build_fmu(SPECS[name], out_dir, runtime=runtime, generation_tool=GENERATION_TOOL)
            if not quiet:
                print(f"built {path}")
    return [Path(out_dir) / f"{n}.fmu" for n in names]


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
    args = ap.parse_args(argv)
    try:
        if args.native:
            from cosim import native_build
            paths = native_build.build(args.names, args.out, force=args.force)
            args.out = str(native_build.native_dir(args.out))
        else:
            paths = build(args.names, args.out, force=args.force, platforms=args.platforms)
    except BuildError as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    print(f"{len(paths)} FMUs in {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
