"""Build FMUs from specs: ``python -m fmikit.build SPEC_REF ... --out DIR``.

SPEC_REF is ``package.module:ATTRIBUTE`` (attribute default ``SPEC``), importable by this interpreter: from
the current folder (``python -m`` puts it first on the import path) or from an installed package. Each spec
becomes ``DIR/<ModelIdentifier>.fmu`` (:func:`fmikit.builder.build_fmu`). Exit code 0 when every FMU was built.
``--platforms all`` (the default) puts the binaries of every platform in the FMU (linux64, win64,
aarch64-linux, darwin64: an FMU for other machines and tools); ``--platforms host`` only this machine's.

``--native``: the FMU is Python-free instead: its model core is compiled to C (fmikit.compiler,
the subset of docs/COMPILER.md) and built for linux64, win64, aarch64-linux and darwin64 (``--platforms``
as above), with its C
sources in ``sources/``. A core outside the subset: exit code 1, one ``file:line: construct`` line per
construct on stderr.

``--interfaces cs`` (the default), ``me`` or ``me,cs``: the FMU implements Co-Simulation, Model Exchange or
both; Model Exchange needs the spec's continuous part (its ``states``, fmikit.continuous; docs/MODEL_EXCHANGE.md).

``--fmi 2`` (the default), ``--fmi 3`` or ``--fmi 2,3``: the FMI version(s) built, Python and native alike.
An FMI 2.0 FMU is ``DIR/<ModelIdentifier>.fmu``, an FMI 3.0 FMU ``DIR/fmi3/<ModelIdentifier>.fmu``
(:func:`fmikit.builder.fmu_path`; docs/FMI3.md). Native FMI 3.0 FMUs are built for the platforms of the
FMI 3.0 native layer (linux64 and win64; ``--platforms all`` means those).
"""

import argparse
import functools
import sys

from .builder import BuildError, build_fmu, fmi_versions, fmu_path, interfaces_of
from .pyfmu import RuntimeBuildError, python_runtime, select_platforms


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
    ap.add_argument("--fmi", default="2", metavar="2|3|2,3",
                    help="FMI version(s) to build: 2 (default), 3, or 2,3; FMI 3.0 FMUs go to OUT/fmi3/")
    ap.add_argument("--interfaces", default="cs", metavar="cs|me|me,cs",
                    help="Co-Simulation (default), Model Exchange, or both (me needs the spec's continuous states)")
    args = ap.parse_args(argv)
    try:
        platforms = select_platforms(args.platforms)
        versions = fmi_versions(args.fmi)
        interfaces = interfaces_of(args.interfaces)
    except (RuntimeBuildError, BuildError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    for ref in args.specs:
        for version in versions:
            try:
                if args.native:
                    path = _build_native(ref, args.out, platforms, version, all_platforms=args.platforms == "all",
                                         interfaces=interfaces)
                else:
                    runtime = functools.partial(python_runtime, platforms=platforms, fmi_version=version)
                    path = build_fmu(ref, args.out, runtime=runtime, requires=tuple(args.requires),
                                     fmi_version=version, interfaces=interfaces)
            except BuildError as e:
                print(f"error: {e}", file=sys.stderr)
                return 1
            print(f"built {path}")
    return 0


def native_platforms(platforms, fmi_version, all_platforms=False):
    """The platforms a native FMU of ``fmi_version`` is built for: those asked for (``all_platforms``: every
    platform that version's native layer supports); a platform it cannot build is a BuildError."""
    from .native.cs.build import PLATFORM_TUPLES, PLATFORMS
    known = PLATFORMS if fmi_version == 2 else PLATFORM_TUPLES
    if all_platforms:
        return tuple(p for p in platforms if p in known)
    unknown = [p for p in platforms if p not in known]
    if unknown:
        raise BuildError(f"native FMI {fmi_version}.0 FMUs are not built for {', '.join(unknown)}; "
                         f"known: {', '.join(known)}")
    return tuple(platforms)


def _build_native(ref, out_dir, platforms, fmi_version=2, all_platforms=False, interfaces=("CoSimulation",)):
    from .builder import load_spec
    from .compiler import CompileError
    from .native.cs.build import NativeBuildError, build_compiled_fmu
    platforms = native_platforms(platforms, fmi_version, all_platforms)
    _module, spec = load_spec(ref, fmi_version)
    try:
        return build_compiled_fmu(spec, fmu_path(out_dir, spec.model_identifier, fmi_version), platforms=platforms,
                                  fmi_version=fmi_version, interfaces=interfaces)
    except NativeBuildError as e:
        raise BuildError(f"{ref}: {e}") from None
    except CompileError as e:
        raise BuildError(f"{ref}: the model core is outside the compilable subset (docs/COMPILER.md):\n"
                         + "\n".join(e.errors)) from None


if __name__ == "__main__":
    sys.exit(main())
