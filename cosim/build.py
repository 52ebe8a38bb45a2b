"""Build the six FMUs into fmus/ (``python cosim/build.py [--force] [--out DIR] [NAME ...]``).

For each FMU: stage its entry script with a copy of the model core, run
pythonfmu's builder (which calls the slave's ``to_xml``: units, bounds,
ModelStructure and a content GUID come from armcore's tables), then repack the
archive reproducibly (sorted entries, fixed timestamps) with the FMI status
shim (armcore/native/fmi2_status_shim.c) as the FMU binary and pythonfmu's
export library beside it.

Binaries: linux64 always (needs a C compiler, `cc`); win64 when the MinGW-w64
cross compiler `x86_64-w64-mingw32-gcc` is installed. Without it the FMUs carry
no win64 binary rather than one without the status shim.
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
SHIM_SOURCE = CORE / "native" / "fmi2_status_shim.c"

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


def _fmi_headers():
    import fmpy
    return Path(fmpy.__file__).parent / "c-code"


def source_files(name):
    """Every file whose change makes the FMU ``name`` stale."""
    files = [SOURCES[name], SHIM_SOURCE, Path(__file__).resolve()]
    files += sorted(p for p in CORE.rglob("*.py") if "__pycache__" not in p.parts)
    return files


def is_stale(name, out_dir=FMU_DIR):
    fmu = Path(out_dir) / f"{name}.fmu"
    if not fmu.exists():
        return True
    built = fmu.stat().st_mtime
    return any(f.stat().st_mtime > built for f in source_files(name))


def _compile_shim(workdir):
    """Compile the status shim for every platform a compiler is available for."""
    headers = _fmi_headers()
    out = {}
    cc = shutil.which(os.environ.get("CC", "cc")) or shutil.which("gcc")
    if cc is None:
        raise BuildError("no C compiler found (cc/gcc): it is needed to build the FMU binary")
    linux = Path(workdir) / "shim_linux64.so"
    cmd = [cc, "-O2", "-shared", "-fPIC", "-fvisibility=default", f"-I{headers}", "-o", str(linux),
           str(SHIM_SOURCE), "-ldl", "-s", "-Wl,--build-id=none"]
    _run(cmd)
    out["linux64"] = linux.read_bytes()
    mingw = shutil.which("x86_64-w64-mingw32-gcc")
    if mingw:
        win = Path(workdir) / "shim_win64.dll"
        _run([mingw, "-O2", "-shared", f"-I{headers}", "-o", str(win), str(SHIM_SOURCE),
              "-static-libgcc", "-s", "-Wl,--no-insert-timestamp"])
        out["win64"] = win.read_bytes()
    return out


def _run(cmd):
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        raise BuildError(f"command failed ({r.returncode}): {' '.join(cmd)}\n{r.stdout}{r.stderr}")


_BUILD_ONE = r"""
import sys
from pythonfmu.builder import FmuBuilder
script, dest, core = sys.argv[1:4]
FmuBuilder.build_FMU(script, dest=dest, project_files=[core],
                     canGetAndSetFMUstate=True, canSerializeFMUstate=True)
"""


def build_one(name, out_dir=FMU_DIR, shims=None):
    """Build ``<out_dir>/<name>.fmu``; returns its path."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix=f"build_{name}_") as tmp:
        tmp = Path(tmp)
        if shims is None:
            shims = _compile_shim(tmp)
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
        _repack(built, target, name, shims)
    return target


def _repack(src, dst, name, shims):
    """Rewrite the archive reproducibly with the shim as the FMU binary."""
    entries = {}
    with zipfile.ZipFile(src) as z:
        for info in z.infolist():
            if info.is_dir() or "__pycache__" in info.filename:
                continue
            entries[info.filename] = z.read(info.filename)
    export_linux = entries.pop(f"binaries/linux64/{name}.so")
    export_win = entries.pop(f"binaries/win64/{name}.dll", None)
    entries[f"binaries/linux64/{name}.so"] = shims["linux64"]
    entries["binaries/linux64/pythonfmu-export.so"] = export_linux
    if "win64" in shims and export_win is not None:
        entries[f"binaries/win64/{name}.dll"] = shims["win64"]
        entries["binaries/win64/pythonfmu-export.dll"] = export_win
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
        with tempfile.TemporaryDirectory(prefix="build_shim_") as tmp:
            shims = _compile_shim(tmp)
            with ThreadPoolExecutor(max_workers=min(len(todo), os.cpu_count() or 2)) as pool:
                for path in pool.map(lambda n: build_one(n, out_dir, shims), todo):
                    if not quiet:
                        print(f"built {path}")
    return [Path(out_dir) / f"{n}.fmu" for n in names]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("names", nargs="*", help=f"FMUs to build (default: all of {', '.join(SOURCES)})")
    ap.add_argument("--out", default=str(FMU_DIR), help="output folder (default: fmus/)")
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
