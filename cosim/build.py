"""Build the six FMUs into fmus/ (``python cosim/build.py [--force] [--out DIR] [NAME ...]``).

For each FMU: stage its entry script with a copy of the model core, run
pythonfmu's builder (which calls the slave's ``to_xml``: units, bounds,
ModelStructure and a content GUID come from armcore's tables), then repack the
archive reproducibly (sorted entries, fixed timestamps) with fmikit's FMU
binary (fmikit/native/fmi2_python.c, which runs the pythonfmu slave itself and
replaces pythonfmu's export library) and the resources that binary reads.

Binaries: linux64 and win64 always, aarch64-linux and darwin64 where zig builds
them, all cross-compiled with the `ziglang` package (fmikit/native/runtime.py).
"""

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import zipfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
FMU_DIR = ROOT / "fmus"
CORE = ROOT / "armcore"
if __package__ in (None, ""):                         # python cosim/build.py
    sys.path.insert(0, str(ROOT))

from fmikit.native import runtime as fmu_runtime  # noqa: E402

#: model identifier -> entry script
SOURCES = {
    "RobotArmPlant": ROOT / "plant_fmu" / "RobotArmPlant.py",
    "ReferenceTrajectory": ROOT / "controller_fmu" / "ReferenceTrajectory.py",
    "ProposedANFTSMC": ROOT / "controller_fmu" / "ProposedANFTSMC.py",
    "ANFTSMC16": ROOT / "controller_fmu" / "ANFTSMC16.py",
    "FNTSMC17": ROOT / "controller_fmu" / "FNTSMC17.py",
    "SFSMC21": ROOT / "controller_fmu" / "SFSMC21.py",
}

_ZIP_DATE = (1980, 1, 1, 0, 0, 0)


class BuildError(RuntimeError):
    pass


def source_files(name):
    """Every file whose change makes the FMU ``name`` stale."""
    files = [SOURCES[name], fmu_runtime.SOURCE, Path(fmu_runtime.__file__).resolve(), Path(__file__).resolve()]
    files += sorted(p for p in CORE.rglob("*.py") if "__pycache__" not in p.parts)
    return files


def is_stale(name, out_dir=FMU_DIR):
    fmu = Path(out_dir) / f"{name}.fmu"
    if not fmu.exists():
        return True
    built = fmu.stat().st_mtime
    return any(f.stat().st_mtime > built for f in source_files(name))


def _compile_binaries(workdir):
    """The FMU binary for every platform zig builds here ({FMI platform folder: bytes})."""
    try:
        return fmu_runtime.compile_runtime(workdir)
    except fmu_runtime.RuntimeBuildError as e:
        raise BuildError(f"the FMU binary could not be compiled: {e}") from e


_BUILD_ONE = r"""
import sys
from pythonfmu.builder import FmuBuilder
script, dest, core = sys.argv[1:4]
FmuBuilder.build_FMU(script, dest=dest, project_files=[core],
                     canGetAndSetFMUstate=True, canSerializeFMUstate=True)
"""


def build_one(name, out_dir=FMU_DIR, binaries=None):
    """Build ``<out_dir>/<name>.fmu``; returns its path."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix=f"build_{name}_") as tmp:
        tmp = Path(tmp)
        if binaries is None:
            binaries = _compile_binaries(tmp)
        stage = tmp / "stage"
        stage.mkdir()
        script = stage / SOURCES[name].name
        shutil.copy2(SOURCES[name], script)
        shutil.copytree(CORE, stage / "armcore",
                        ignore=shutil.ignore_patterns("__pycache__", "*.pyc", "native"))
        raw = tmp / "raw"
        r = subprocess.run([sys.executable, "-c", _BUILD_ONE, str(script), str(raw), str(stage / "armcore")],
                           capture_output=True, text=True, cwd=str(tmp))
        if r.returncode != 0:
            raise BuildError(f"pythonfmu could not build {name}:\n{r.stdout}{r.stderr}")
        built = raw / f"{name}.fmu"
        target = out_dir / f"{name}.fmu"
        _repack(built, target, name, binaries)
    return target


def _repack(src, dst, name, binaries):
    """Rewrite the archive reproducibly with fmikit's binaries in place of pythonfmu's."""
    entries = {}
    with zipfile.ZipFile(src) as z:
        for info in z.infolist():
            if info.is_dir() or "__pycache__" in info.filename or info.filename.startswith("binaries/"):
                continue
            entries[info.filename] = z.read(info.filename)
    for platform_folder, data in binaries.items():
        entries[f"binaries/{platform_folder}/{fmu_runtime.binary_name(platform_folder, name)}"] = data
    for path, data in fmu_runtime.runtime_resources(name).items():
        entries[f"resources/{path}"] = data
    tmp = dst.with_suffix(".fmu.part")
    with zipfile.ZipFile(tmp, "w", compression=zipfile.ZIP_DEFLATED) as z:
        for fname in sorted(entries):
            info = zipfile.ZipInfo(fname, date_time=_ZIP_DATE)
            info.compress_type = zipfile.ZIP_DEFLATED
            info.external_attr = (0o755 if fname.startswith("binaries/") else 0o644) << 16
            z.writestr(info, entries[fname])
    os.replace(tmp, dst)


def build(names=None, out_dir=FMU_DIR, force=False, quiet=False):
    """Build the named FMUs (default: all) that are missing or stale; returns their paths."""
    names = list(names or SOURCES)
    unknown = [n for n in names if n not in SOURCES]
    if unknown:
        raise BuildError(f"unknown FMU {', '.join(unknown)}; known: {', '.join(SOURCES)}")
    todo = [n for n in names if force or is_stale(n, out_dir)]
    if todo:
        with tempfile.TemporaryDirectory(prefix="build_fmu_binary_") as tmp:
            binaries = _compile_binaries(tmp)
            with ThreadPoolExecutor(max_workers=min(len(todo), os.cpu_count() or 2)) as pool:
                for path in pool.map(lambda n: build_one(n, out_dir, binaries), todo):
                    if not quiet:
                        print(f"built {path}")
    return [Path(out_dir) / f"{n}.fmu" for n in names]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("names", nargs="*", help=f"FMUs to build (default: all of {', '.join(SOURCES)})")
    ap.add_argument("--out", default=str(FMU_DIR), help="output folder (default: fmus/)")
    ap.add_argument("--force", action="store_true", help="rebuild even when up to date")
    args = ap.parse_args(argv)
    try:
        paths = build(args.names, args.out, force=args.force)
    except BuildError as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    print(f"{len(paths)} FMUs in {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
