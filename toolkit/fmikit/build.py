"""Build FMUs from specs: ``python -m fmikit.build SPEC_REF ... --out DIR``.

SPEC_REF is ``package.module:ATTRIBUTE`` (attribute default ``SPEC``), importable by this interpreter: from
the current folder (``python -m`` puts it first on the import path) or from an installed package. Each spec
becomes ``DIR/<ModelIdentifier>.fmu`` (:func:`fmikit.builder.build_fmu`). Exit code 0 when every FMU was built.
``--platforms all`` (the default) puts the binaries of every platform in the FMU (linux64, win64,
aarch64-linux, darwin64: an FMU for other machines and tools); ``--platforms host`` only this machine's.

``--native``: the FMU is Python-free instead: its model core is compiled to C (fmikit.native.compiler,
the subset of docs/COMPILER.md) and built for linux64, win64, aarch64-linux and darwin64 (``--platforms``
as above), with its C
sources in ``sources/``. A core outside the subset: exit code 1, one ``file:line: construct`` line per
construct on stderr.
"""

import argparse
import functools
import sys

from .builder import BuildError, build_fmu
from .native import python_runtime
from .native.runtime import RuntimeBuildError, select_platforms


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m fmikit.build", description=__doc__.splitlines()[0])
    ap.add_argument("specs", nargs="+", metavar="SPEC_REF", help="package.module[:ATTRIBUTE] of an FmuSpec")
    ap.add_argument("--out", required=True, help="output folder (created if missing)")
    ap.add_argument("--requires", action="append", default=[], metavar="PACKAGE",
                    help="a compiled package the model imports: not bundled, must be installed where the FMU runs")
    ap.add_argument("--platforms", default="all", metavar="all|host|LIST",
                    help="binaries in the FMU: all (default; for other machines), host (this machine only) or a "
                         "comma list of linux64, win64, aarch64-linux, darwin64")
    ap.add_argument("--native", action="store_true",
                    help="compile the model core to C: a Python-free FMU (docs/COMPILER.md)")
    args = ap.parse_args(argv)
    try:
        platforms = select_platforms(args.platforms)
    except RuntimeBuildError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    runtime = functools.partial(python_runtime, platforms=platforms)
    for ref in args.specs:
        try:
            if args.native:
                path = _build_native(ref, args.out, platforms)
            else:
                path = build_fmu(ref, args.out, runtime=runtime, requires=tuple(args.requires))
        except BuildError as e:
            print(f"error: {e}", file=sys.stderr)
            return 1
        print(f"built {path}")
    return 0


def _build_native(ref, out_dir, platforms):
    from pathlib import Path

    from .builder import load_spec
    from .native.compiler import CompileError
    from .native.cs.build import PLATFORMS, build_compiled_fmu
    unknown = [p for p in platforms if p not in PLATFORMS]
    if unknown:
        raise BuildError(f"unknown platform {', '.join(unknown)}; known: {', '.join(PLATFORMS)}")
    _module, spec = load_spec(ref)
    try:
        return build_compiled_fmu(spec, Path(out_dir) / f"{spec.model_identifier}.fmu", platforms=platforms)
    except CompileError as e:
        raise BuildError(f"{ref}: the model core is outside the compilable subset (docs/COMPILER.md):\n"
                         + "\n".join(e.errors)) from None


if __name__ == "__main__":
    sys.exit(main())
