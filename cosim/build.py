"""Build the arm's six FMUs (``python cosim/build.py [--force] [--out DIR] [NAME ...]``).

Each FMU is made by the toolkit's builder (``fmikit.builder``) from its spec: ``plant_fmu.RobotArmPlant``,
``reference_fmu.ReferenceTrajectory`` and ``controller_fmu.<ModelIdentifier>`` for the four controllers.
Output: ``<out>/<ModelIdentifier>.fmu`` (default ``fmus/``); an FMU is rebuilt when missing or older
than a file it is built from. Installed as the console script ``fmi-arm-build``.
"""

import argparse
import sys
from pathlib import Path

from cosim.fmu_specs import FMU_DIR, GENERATION_TOOL, SPECS  # noqa: F401 - re-exported
from fmikit.builder import BuildError, build_fmu, source_files


def is_stale(name, out_dir=FMU_DIR):
    fmu = Path(out_dir) / f"{name}.fmu"
    if not fmu.exists():
        return True
    built = fmu.stat().st_mtime
    return any(f.stat().st_mtime > built for f in source_files(SPECS[name]) + [Path(__file__).resolve()])


def build(names=None, out_dir=FMU_DIR, force=False, quiet=False):
    """Build the named FMUs (default: all six) that are missing or stale; returns the paths of all named."""
    names = list(names or SPECS)
    unknown = [n for n in names if n not in SPECS]
    if unknown:
        raise BuildError(f"unknown FMU {', '.join(unknown)}; known: {', '.join(SPECS)}")
    for name in names:
        if force or is_stale(name, out_dir):
            path = build_fmu(SPECS[name], out_dir, generation_tool=GENERATION_TOOL)
            if not quiet:
                print(f"built {path}")
    return [Path(out_dir) / f"{n}.fmu" for n in names]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("names", nargs="*", help=f"FMUs to build (default: all of {', '.join(SPECS)})")
    ap.add_argument("--out", default=str(FMU_DIR), help="output folder (default: fmus/ of the source checkout, else of the working directory)")
    ap.add_argument("--force", action="store_true", help="rebuild even when up to date")
    ap.add_argument("--native", action="store_true",
                    help="build the native (C) FMUs into OUT/native/ instead (cosim/native_build.py)")
    args = ap.parse_args(argv)
    try:
        if args.native:
            from cosim import native_build
            paths = native_build.build(args.names, args.out, force=args.force)
            args.out = str(native_build.native_dir(args.out))
        else:
            paths = build(args.names, args.out, force=args.force)
    except BuildError as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    print(f"{len(paths)} FMUs in {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
