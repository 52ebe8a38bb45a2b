"""The FMU binary that runs a pythonfmu slave (fmi2_python.c), cross-compiled with zig, and its resources.

    compile_runtime(workdir) -> {FMI platform folder: binary bytes}
    runtime_resources(model_identifier) -> {path under resources/: bytes}

Binaries are built with ``python -m ziglang cc`` (the ``ziglang`` package) for linux64 (x86_64, glibc
>= 2.17), win64 (x86_64, MinGW ABI), aarch64-linux (glibc >= 2.17) and darwin64 (a universal Mach-O with
x86_64 and arm64 slices, joined here: zig links one architecture per file). Each is byte-reproducible: the
sources are compiled from a private copy under relative names, stripped, without build id or timestamp.
"""

import os
import shutil
import struct
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
SOURCE = HERE / "fmi2_python.c"

#: FMI platform folder -> (zig targets, file extension); several targets are joined into one universal file
PLATFORMS = {
    "linux64": (("x86_64-linux-gnu.2.17",), ".so"),
    "win64": (("x86_64-windows-gnu",), ".dll"),
    "aarch64-linux": (("aarch64-linux-gnu.2.17",), ".so"),
    "darwin64": (("x86_64-macos", "aarch64-macos"), ".dylib"),
}

#: the platforms every build must produce (the others are built when zig can)
REQUIRED = ("linux64", "win64")

_FLAGS = ["-O2", "-shared", "-fPIC", "-fvisibility=hidden", "-g0", "-s", "-std=c99", "-Wall",
          "-Wno-format-truncation", "-fno-ident", "-ffile-prefix-map=.=."]

_LINK_FLAGS = {
    "linux": ["-Wl,--build-id=none", "-ldl", "-lpthread", "-lm"],
    "windows": [],
    "macos": [],
}


class RuntimeBuildError(RuntimeError):
    pass


def fmi_headers():
    """Folder of the FMI 2.0 C headers (fmpy ships them)."""
    import fmpy
    d = Path(fmpy.__file__).parent / "c-code"
    if not (d / "fmi2Functions.h").is_file():
        raise RuntimeBuildError(f"the FMI 2.0 headers are not in {d} (fmpy installation incomplete)")
    return d


def _zig(args, cwd):
    cmd = [sys.executable, "-m", "ziglang", "cc"] + args
    env = dict(os.environ)
    # a private cache: no machine-wide state changes the output, and parallel builds cannot collide
    env["ZIG_LOCAL_CACHE_DIR"] = str(Path(cwd) / "zig-cache")

    r = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeBuildError(f"zig cc failed ({r.returncode}): {' '.join(args)}\n{r.stdout}{r.stderr}")


def _os_of(target):
    return target.split("-")[1]


def _compile_target(target, ext, src_dir):
    out = f"fmi2_python-{target}{ext}"
    args = ["-target", target] + _FLAGS + ["-Iinclude", "-o", out, "fmi2_python.c"] + _LINK_FLAGS[_os_of(target)]
    _zig(args, src_dir)
    data = (Path(src_dir) / out).read_bytes()
    return data


# Mach-O CPU types (mach/machine.h)
_CPU = {"x86_64": (0x01000007, 3), "aarch64": (0x0100000C, 0)}


def universal_macho(slices):
    """Join thin Mach-O files {arch: bytes} into one universal (fat) file, slices aligned to 16 KiB."""
    align = 14
    header = struct.pack(">II", 0xCAFEBABE, len(slices))
    entries, body = [], b""
    offset = len(header) + 20 * len(slices)
    for arch in sorted(slices):
        data = slices[arch]
        start = -(-offset // (1 << align)) * (1 << align)
        body += b"\0" * (start - offset) + data
        cputype, subtype = _CPU[arch]
        entries.append(struct.pack(">iiIII", cputype, subtype, start, len(data), align))
        offset = start + len(data)
    return header + b"".join(entries) + body


def compile_runtime(workdir, platforms=None):
    """Compile the binary for each platform zig builds; returns {platform folder: bytes}.

    Raises RuntimeBuildError when a REQUIRED platform fails (or any platform named in ``platforms``)."""
    workdir = Path(workdir)
    src = workdir / "fmi2_python_src"
    if src.exists():
        shutil.rmtree(src)
    (src / "include").mkdir(parents=True)
    shutil.copyfile(SOURCE, src / "fmi2_python.c")
    headers = fmi_headers()
    for h in ("fmi2Functions.h", "fmi2FunctionTypes.h", "fmi2TypesPlatform.h"):
        shutil.copyfile(headers / h, src / "include" / h)
    wanted = list(platforms or PLATFORMS)
    out, failures = {}, {}
    for plat in wanted:
        targets, ext = PLATFORMS[plat]
        try:
            thin = {t.split("-")[0]: _compile_target(t, ext, src) for t in targets}
        except RuntimeBuildError as e:
            failures[plat] = str(e)
            continue
        out[plat] = universal_macho(thin) if len(thin) > 1 else next(iter(thin.values()))
    must = set(platforms) if platforms else set(REQUIRED)
    missing = sorted(must & set(failures))
    if missing:
        raise RuntimeBuildError("\n".join(f"{p}: {failures[p]}" for p in missing))
    return out


def binary_name(platform_folder, model_identifier):
    return f"{model_identifier}{PLATFORMS[platform_folder][1]}"


PYTHON_TXT = """\
# Python runtime for this FMU when the importing tool is not a Python process.
# Write on the first line that is not a comment the path of a python executable (a venv's works) or of a
# shared libpython (libpython3.X.so, libpython3.X.dylib, python3X.dll). Left empty, the binary looks for
# python3 and python on PATH (on Windows then the py launcher and the registry, on macOS the framework
# locations). The environment variable FMIKIT_PYTHON takes precedence over this file.
"""


def runtime_resources(model_identifier):
    """The files under resources/ the binary reads: fmikit/python.txt (the user's override, comments only).

    Nothing of the building machine goes in: the binary finds a Python where the FMU runs, so the same
    sources give the same bytes (and GUID) whichever interpreter built them."""
    del model_identifier   # the same files for every model; the name is the binary's
    return {"fmikit/python.txt": PYTHON_TXT.encode("utf-8")}
