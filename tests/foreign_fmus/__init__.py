"""A corpus of small C FMUs written the way other tools' FMUs commonly behave, unlike fmikit's own.

Each FMU is a folder here: ``<folder>/modelDescription.xml`` and the C sources ``<folder>/*.c`` (compiled
into one shared library, named after the description's ``modelIdentifier``, for this machine: linux64 for
FMI 2.0, x86_64-linux for FMI 3.0). A folder may instead hold ``make.py`` with ``make(out_path)`` writing
an FMU that is broken on purpose (a bad zip, a missing binary, ...). Headers that several FMUs include
(``__shared__/``, e.g. the FMI 3.0 functions an FMU refuses) are on the include path of every build.

:func:`build` makes ``fmus/foreign/<folder>.fmu`` once per content (a digest of the folder's files and the
compiler flags, kept beside the FMU) under the suite's build lock, so every test process finds it made.
The folders say in their description what they do that fmikit's FMUs do not.
"""
import hashlib
import importlib.util
import subprocess
import tempfile
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent
OUT = ROOT / "fmus" / "foreign"
#: C headers several corpus FMUs include (e.g. the FMI 3.0 functions they refuse); part of every FMU's digest
SHARED = HERE / "__shared__"

#: flags of every corpus binary: plain C99, optimized, no fast math (results compared bit for bit with fmpy's)
CFLAGS = ("-std=c99", "-O2", "-fPIC", "-shared", "-ffp-contract=off", "-Wall", "-Werror")


def names():
    """The folders of the corpus (each one FMU)."""
    return sorted(p.name for p in HERE.iterdir() if p.is_dir() and not p.name.startswith("__"))


def _digest(folder):
    h = hashlib.sha256(" ".join(CFLAGS).encode())
    for f in sorted(folder.iterdir()) + sorted(SHARED.iterdir()):
        if f.is_file() and f.suffix in (".c", ".h", ".xml", ".py"):
            h.update(f.name.encode() + b"\0" + f.read_bytes() + b"\0")
    return h.hexdigest()


def _platform_folder(fmi_version):
    return "linux64" if fmi_version.startswith("2") else "x86_64-linux"


def _compile(folder, model_identifier, out_file):
    from conftest import fmi_headers, zig_cc
    sources = sorted(str(f) for f in folder.glob("*.c"))
    with tempfile.TemporaryDirectory(prefix="foreign_fmu_") as cwd:   # zig never runs inside the project
        r = subprocess.run([*zig_cc(), *CFLAGS, f"-I{fmi_headers()}", f"-I{folder}", f"-I{SHARED}", "-o",
                            str(out_file), *sources, "-lm"], capture_output=True, text=True, cwd=cwd)
    if r.returncode:
        raise RuntimeError(f"corpus FMU {folder.name} does not compile:\n{r.stdout}{r.stderr}")


def _make(folder, out):
    maker = folder / "make.py"
    if maker.exists():
        spec = importlib.util.spec_from_file_location(f"foreign_make_{folder.name}", maker)
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        module.make(out)
        return
    xml = (folder / "modelDescription.xml").read_bytes()
    root = ET.fromstring(xml)
    ident = next(e.get("modelIdentifier") for e in root if e.get("modelIdentifier"))
    with tempfile.TemporaryDirectory(prefix="foreign_fmu_") as tmp:
        lib = Path(tmp) / f"{ident}.so"
        _compile(folder, ident, lib)
        with zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as z:
            z.writestr("modelDescription.xml", xml)
            z.write(lib, f"binaries/{_platform_folder(root.get('fmiVersion', ''))}/{ident}.so")


def build(name):
    """Path of the corpus FMU ``name`` (a folder of this package), made if missing or out of date."""
    from conftest import one_process_at_a_time
    folder = HERE / name
    if not folder.is_dir():
        raise KeyError(f"no corpus FMU {name!r}; known: {', '.join(names())}")
    OUT.mkdir(parents=True, exist_ok=True)
    out, stamp = OUT / f"{name}.fmu", OUT / f"{name}.digest"
    digest = _digest(folder)
    with one_process_at_a_time("foreign-build"):
        if not (out.exists() and stamp.exists() and stamp.read_text() == digest):
            tmp = out.with_suffix(".tmp")
            _make(folder, tmp)
            tmp.replace(out)
            stamp.write_text(digest)
    return out
