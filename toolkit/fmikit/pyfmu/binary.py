"""The binary of Python FMUs: its C sources, its platforms, its cross-compilation with zig, its resources.

    compile_runtime(workdir, platforms=None, fmi_version=2) -> {platform folder: binary bytes}
    platform_folders(platform, fmi_version) -> the FMU folders of a platform (FMI 3.0: its platform tuples)
    select_platforms("all" | "host" | "linux64,win64") -> tuple of FMI platform folders
    runtime_resources(model_identifier) -> {path under resources/: bytes}

One binary per FMI version: its adapter (``fmi2_python.c``, ``fmi3_python.c``) over the version-neutral
layer and runtime (``LAYER``: each unit a ``.c`` with its header; docs/RUNTIME.md). Binaries are built
with zig (:mod:`fmikit.toolchain`) for linux64 (x86_64, glibc >= 2.17), win64 (x86_64, MinGW ABI),
aarch64-linux (glibc >= 2.17) and darwin64 (a universal Mach-O with x86_64 and arm64 slices, joined
here: zig links one architecture per file). Each is byte-reproducible: the sources are compiled from a
private copy under relative names, stripped, without build id or timestamp.
"""

import os
import platform
import shutil
import struct
import subprocess
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from fmikit.toolchain import ZIG_RUNTIME_FLAGS, fmi_headers, zig_cc

HERE = Path(__file__).resolve().parent
#: the adapter of each FMI version: its API over the layer
ADAPTERS = {2: HERE / "fmi2_python.c", 3: HERE / "fmi3_python.c"}
FMI_VERSIONS = tuple(ADAPTERS)
#: the units both binaries are compiled from, in the order of the command line (each .c has its .h)
LAYER = tuple(HERE / f"pyfmu_{unit}.c" for unit in (
    "layer", "values", "slave", "types", "table", "discovery", "resources", "files", "cpython"))
#: every header of the layer (pyfmu_types.h, the rows of the types, among them)
LAYER_HEADERS = tuple(sorted(HERE.glob("pyfmu_*.h")))

#: the FMI headers each binary is compiled with (from fmpy)
HEADERS = {2: ("fmi2Functions.h", "fmi2FunctionTypes.h", "fmi2TypesPlatform.h"),
           3: ("fmi3Functions.h", "fmi3FunctionTypes.h", "fmi3PlatformTypes.h")}

#: FMI platform folder -> (zig targets, file extension); several targets are joined into one universal file
PLATFORMS = {
    "linux64": (("x86_64-linux-gnu.2.17",), ".so"),
    "win64": (("x86_64-windows-gnu",), ".dll"),
    "aarch64-linux": (("aarch64-linux-gnu.2.17",), ".so"),
    "darwin64": (("x86_64-macos", "aarch64-macos"), ".dylib"),
}

#: platform folder -> the FMU's binary folders under FMI 3.0 (platform tuples); the darwin64 file is
#: universal (x86_64 and arm64), so it serves both darwin tuples
TUPLES3 = {"linux64": ("x86_64-linux",), "win64": ("x86_64-windows",), "aarch64-linux": ("aarch64-linux",),
           "darwin64": ("x86_64-darwin", "aarch64-darwin")}

#: the platforms of an FMU meant for other machines (``--platforms all``, the default of every build)
ALL = tuple(PLATFORMS)

#: (sys.platform prefix, machine) -> FMI platform folder of an interpreter running there
_HOST = {("linux", "x86_64"): "linux64", ("linux", "amd64"): "linux64", ("linux", "aarch64"): "aarch64-linux",
         ("linux", "arm64"): "aarch64-linux", ("win32", "amd64"): "win64", ("win32", "x86_64"): "win64",
         ("darwin", "x86_64"): "darwin64", ("darwin", "arm64"): "darwin64"}

_FLAGS = [*ZIG_RUNTIME_FLAGS, "-shared", "-fPIC", "-fvisibility=hidden", "-g0", "-std=c99", "-Wall",
          "-Wno-format-truncation", "-fno-ident", "-ffile-prefix-map=.=."]

#: what each version's binary is compiled with beyond _FLAGS: FMI 3.0's has the rows and conversions of the
#: types FMI 2.0 has not (pyfmu_types.h); the FMI 2.0 binary has none of them, so its bytes stay those it
#: had before they came
_VERSION_FLAGS = {2: [], 3: ["-DPF_FMI3_TYPES=1"]}

_LINK_FLAGS = {
    "linux": ["-Wl,--build-id=none", "-ldl", "-lpthread", "-lm"],
    "windows": [],
    "macos": [],
}


class RuntimeBuildError(RuntimeError):
    pass


def headers():
    """Folder of the FMI headers the binaries are compiled with (all of them there, else RuntimeBuildError)."""
    d = fmi_headers()
    missing = [h for v in FMI_VERSIONS for h in HEADERS[v] if not (d / h).is_file()]
    if missing:
        raise RuntimeBuildError(f"the FMI headers {', '.join(missing)} are not in {d} (fmpy installation incomplete)")
    return d


def check_version(fmi_version):
    if fmi_version not in ADAPTERS:
        raise RuntimeBuildError(f"fmi_version={fmi_version!r}: expected one of {', '.join(map(str, FMI_VERSIONS))}")
    return fmi_version


def sources(fmi_version=2):
    """The C files of the FMI ``fmi_version`` binary: its adapter, the layer's units and headers."""
    return [ADAPTERS[check_version(fmi_version)], *LAYER, *LAYER_HEADERS]


def platform_folders(plat, fmi_version=2):
    """The FMU's binary folders of platform ``plat`` (a key of PLATFORMS) under FMI ``fmi_version``."""
    return (plat,) if check_version(fmi_version) == 2 else TUPLES3[plat]


def host_platform():
    """The FMI platform folder of this machine (the one an FMU run here loads its binary from)."""
    import sys
    key = ("win32" if sys.platform == "win32" else sys.platform.rstrip("0123456789"), platform.machine().lower())
    try:
        return _HOST[key]
    except KeyError:
        raise RuntimeBuildError(f"no FMU binary is built for this machine ({key[0]}, {key[1]}); "
                                f"platforms: {', '.join(PLATFORMS)}") from None


def select_platforms(choice="all"):
    """Platform folders of ``choice``: "all" (every platform: FMUs meant for other machines), "host" (only
    this machine's: FMUs run here only), or a comma list (or sequence) of folders (e.g. "linux64,win64")."""
    if choice in (None, "all"):
        return ALL
    if choice == "host":
        return (host_platform(),)
    parts = choice.split(",") if isinstance(choice, str) else list(choice)
    names = tuple(dict.fromkeys(n.strip() for n in parts if n.strip()))
    unknown = [n for n in names if n not in PLATFORMS]
    if unknown or not names:
        raise RuntimeBuildError(f"platforms {choice!r}: expected all, host or a comma list of "
                                f"{', '.join(PLATFORMS)}")
    return names


def _zig(args, cwd):
    env = dict(os.environ)
    # a private cache: no machine-wide state changes the output, and parallel builds cannot collide
    env["ZIG_LOCAL_CACHE_DIR"] = str(Path(cwd) / "zig-cache")
    r = subprocess.run(zig_cc() + args, cwd=cwd, env=env, capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeBuildError(f"zig cc failed ({r.returncode}): {' '.join(args)}\n{r.stdout}{r.stderr}")


def _compile_target(target, ext, src_dir, fmi_version=2):
    adapter = ADAPTERS[fmi_version].name
    out = f"{Path(adapter).stem}-{target}{ext}"
    units = [adapter] + [p.name for p in LAYER]
    args = (["-target", target] + _FLAGS + _VERSION_FLAGS[fmi_version] + ["-Iinclude", "-o", out] + units
            + _LINK_FLAGS[target.split("-")[1]])
    _zig(args, src_dir)
    return (Path(src_dir) / out).read_bytes()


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


def prepare_sources(workdir, fmi_version=2):
    """A private copy of the binary's sources (its adapter, the layer, the FMI headers) in ``workdir``:
    relative names in the build, so no build folder reaches the binary."""
    src = Path(workdir) / f"fmi{check_version(fmi_version)}_python_src"
    if src.exists():
        shutil.rmtree(src)
    (src / "include").mkdir(parents=True)
    for path in sources(fmi_version):
        shutil.copyfile(path, src / path.name)
    d = headers()
    for h in HEADERS[fmi_version]:
        shutil.copyfile(d / h, src / "include" / h)
    return src


def compile_platform(plat, src, fmi_version=2):
    """The binary for one platform folder from the sources of :func:`prepare_sources`."""
    targets, ext = PLATFORMS[plat]
    thin = {t.split("-")[0]: _compile_target(t, ext, src, fmi_version) for t in targets}
    return universal_macho(thin) if len(thin) > 1 else next(iter(thin.values()))


def compile_runtime(workdir, platforms=None, fmi_version=2):
    """Compile the FMI ``fmi_version`` binary for each platform (default: all); returns {platform folder: bytes}.

    Every platform asked for must build: a failed cross build raises RuntimeBuildError naming each
    platform that failed, never an FMU without it. Platforms compile in parallel (one per core)."""
    src = prepare_sources(workdir, fmi_version)
    wanted = list(platforms or ALL)

    def one(plat):
        try:
            return plat, compile_platform(plat, src, fmi_version), None
        except RuntimeBuildError as e:
            return plat, None, str(e)

    with ThreadPoolExecutor(max_workers=max(1, min(len(wanted), os.cpu_count() or 1))) as pool:
        done = list(pool.map(one, wanted))
    failures = {plat: err for plat, _data, err in done if err is not None}
    if failures:
        raise RuntimeBuildError("\n".join(f"{p}: {failures[p]}" for p in sorted(failures)))
    return {plat: data for plat, data, _err in done}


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
