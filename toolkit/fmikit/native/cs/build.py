"""Build a native FMI 2.0 or 3.0 FMU from a spec and the model's C sources.

``build_native_fmu(spec, model_sources, out_path, fmi_version=2)`` writes the model description
(:func:`fmikit.modeldescription.write` with the native layer's capabilities, its Model Exchange interface
if asked for, and a GUID / instantiationToken that hashes every source compiled in), generates the
variable table from it (``fmikit/native/model_header.py``), compiles the layer of that version
(``fmi2_cs.c`` or ``fmi3_cs.c`` over ``fmikit_layer.c``, the logic they share) with the model sources into
one shared library per platform with ``python -m ziglang cc`` and zips the FMU.

Compilation: ``-O2 -ffp-contract=off -fno-builtin`` (no fused multiply-add, no libm call replaced by
inline code or constant folding of a call: the results are those of the C expressions evaluated in
IEEE double with the system libm), ``-mcpu=baseline`` (runs on every x86-64), no debug info, stripped,
no build id: the binaries are byte-identical across builds and machines with the same zig. linux64
links glibc's libm.so.6 dynamically (the libm CPython calls); win64 uses zig's MinGW-w64 runtime, whose
sin, cos, exp and pow differ from glibc's in the last bit on some arguments, so its binaries get
``fmikit/native/libm`` (glibc's results, see its README) compiled in: a model calling ``fmikit_sin`` &c.
(``fmikit_libm.h``) computes the same bits on both platforms.

Archive: sorted entries, fixed timestamps (1980-01-01), fixed permissions.
"""
from __future__ import annotations

import hashlib
import subprocess
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from fmikit import modeldescription, toolchain
from fmikit.archive import write_fmu
from fmikit.native.model_header import read_variables, variable_table_header
from fmikit.toolchain import ZIG_RUNTIME_FLAGS, fmi_headers, zig_cc

HERE = Path(__file__).resolve().parent
LAYER_SOURCES = (HERE / "fmi2_cs.c", HERE / "fmikit_layer.c", HERE / "fmikit_continuous.c", HERE / "fmikit_util.c")
LAYER_HEADERS = (HERE / "fmikit_model.h", HERE / "fmikit_layer.h", HERE / "fmi2_me.c")   # fmi2_me.c: included by fmi2_cs.c
# FMI 3.0: the layer is ``fmi3_cs.c`` over the same model API (``fmikit_model.h``) and the same generated
# variable table, so a model's C sources build both versions unchanged
LAYER3_SOURCES = (HERE / "fmi3_cs.c", HERE / "fmikit_layer.c", HERE / "fmikit_continuous.c", HERE / "fmikit_util.c")
LAYER3_HEADERS = (HERE / "fmikit_model.h", HERE / "fmikit_layer.h", HERE / "fmi3_me.c")   # fmi3_me.c: included by fmi3_cs.c
#: FMI version -> (the layer's sources, the headers and included files it is compiled with)
LAYERS = {2: (LAYER_SOURCES, LAYER_HEADERS), 3: (LAYER3_SOURCES, LAYER3_HEADERS)}
MODEL_SYMBOL = "fmikit_model_object"
LIBM = HERE.parent / "libm"
LIBM_SOURCES = tuple(sorted((LIBM / "src").glob("*.c")))
LIBM_INCLUDES = (LIBM, LIBM / "shim", LIBM / "musl", LIBM / "glibc")
#: platforms whose C runtime is not glibc: fmikit/native/libm is compiled into their binaries
OWN_LIBM = frozenset({"win64", "darwin64"})

#: platform folder -> (zig target, file suffix)
PLATFORMS = {
    "linux64": ("x86_64-linux-gnu", ".so"),
    "win64": ("x86_64-windows-gnu", ".dll"),
    "aarch64-linux": ("aarch64-linux-gnu", ".so"),
    "darwin64": ("x86_64-macos", ".dylib"),
}
#: the build's platform folder -> FMI 3.0 platform tuple (the folders of FMI 3.0 binaries)
PLATFORM_TUPLES = {"linux64": "x86_64-linux", "win64": "x86_64-windows"}

#: -O2 -fno-builtin -s (ZIG_RUNTIME_FLAGS: one build of zig's C runtime per target for every binary) and
#: the rules of the results (no contraction, no fast math, baseline CPU)
CFLAGS = (*ZIG_RUNTIME_FLAGS, "-ffp-contract=off", "-fno-fast-math", "-mcpu=baseline", "-std=c99",
          "-Wall", "-Wextra", "-Wno-unused-parameter", "-Werror", "-fvisibility=hidden")


class NativeBuildError(RuntimeError):
    pass


def _run(cmd, platform):
    # zig runs in an empty folder of its own, never in one that contains zig's installation (a venv inside
    # the project, or the temporary root holding such a project): there zig keys its C runtime by paths
    # relative to that folder and builds MinGW-w64 again (minutes), where a run from any other folder
    # reuses the one the Python FMUs' binary was linked with (fmikit.pyfmu.binary compiles in a
    # temporary folder of its own too). Paths on the command line are absolute.
    with tempfile.TemporaryDirectory(prefix="fmikit_zig_") as cwd:
        r = subprocess.run(cmd, capture_output=True, text=True, cwd=cwd)
    if r.returncode != 0:
        raise NativeBuildError(f"compilation for {platform} failed ({r.returncode}):\n{' '.join(cmd)}\n"
                               f"{r.stdout}{r.stderr}")


def libm_objects(platform: str, out_dir) -> list[Path]:
    """fmikit/native/libm compiled for ``platform`` into ``out_dir`` (its own include folders: its shims
    stand in for glibc's internal headers and must not be seen by other sources)."""
    target, _suffix = PLATFORMS[platform]
    out_dir = Path(out_dir).resolve()
    out_dir.mkdir(parents=True, exist_ok=True)
    objects = []
    for src in LIBM_SOURCES:
        obj = out_dir / (src.stem + ".o")
        cmd = zig_cc() + ["-target", target, *CFLAGS, "-c", "-DFMIKIT_OWN_LIBM"]
        if platform != "win64":
            cmd += ["-fPIC"]
        _run(cmd + [f"-I{d}" for d in LIBM_INCLUDES] + ["-o", str(obj), str(src)], platform)
        objects.append(obj)
    return objects


def compile_shared_library(platform: str, sources, include_dirs, out_file, defines=()) -> Path:
    """Compile ``sources`` into one shared library for ``platform`` (a key of PLATFORMS); on the
    platforms of OWN_LIBM with fmikit/native/libm (FMIKIT_OWN_LIBM defined). The bytes are kept in the
    binary cache (fmikit.toolchain, keyed by :func:`_library_key`): the same inputs are compiled once."""
    target, _suffix = PLATFORMS[platform]
    out_file = Path(out_file).resolve()
    sources = [Path(s).resolve() for s in sources]
    include_dirs = [Path(d).resolve() for d in include_dirs]
    cmd = zig_cc() + ["-target", target, *CFLAGS, "-shared"]
    if platform != "win64":
        cmd += ["-fPIC"]
    if "linux" in target:
        cmd += ["-Wl,--build-id=none"]
    if "macos" in target:
        # a Mach-O library records its install name, by default the path it was written to (a temporary
        # folder): the file name alone keeps the bytes independent of where it was built
        cmd += [f"-Wl,-install_name,{out_file.name}"]
    if platform in OWN_LIBM:
        defines = (*defines, "FMIKIT_OWN_LIBM")
    flags = cmd[len(zig_cc()):] + [f"-D{d}" for d in defines]

    def make():
        objects = libm_objects(platform, out_file.parent / f"libm-{platform}") if platform in OWN_LIBM else []
        _run(zig_cc() + flags + [f"-I{d}" for d in (*include_dirs, LIBM)] + ["-o", str(out_file)]
             + [str(s) for s in sources] + [str(o) for o in objects] + ["-lm"], platform)
        return out_file.read_bytes()

    out_file.write_bytes(toolchain.cached_binary(_library_key(platform, flags, sources, include_dirs), make))
    return out_file


def _library_key(platform, flags, sources, include_dirs) -> str:
    """Cache key of a shared library (fmikit.toolchain): everything its bytes depend on, no path. The flags;
    each source's name and bytes; the headers and included C files at the top of each include folder (the
    inputs the GUID hashes, :func:`_source_digest_inputs`); fmikit/native/libm; this build code; zig's version."""
    h = hashlib.sha256()

    def add(name, data):
        h.update(f"{name}\0{len(data)}\0".encode())
        h.update(data)

    add("flags", "\0".join(flags).encode())
    for k, src in enumerate(sources):
        add(f"source {k} {src.name}", src.read_bytes())
    for k, d in enumerate(include_dirs):
        for p in sorted(d.glob("*")):
            if p.suffix in (".h", ".c") and p.is_file():
                add(f"include {k} {p.name}", p.read_bytes())
    for p in sorted(LIBM.rglob("*")):
        if p.suffix in (".c", ".h") and p.is_file():
            add("libm " + p.relative_to(LIBM).as_posix(), p.read_bytes())
    for p in (Path(__file__), Path(toolchain.__file__)):
        add(p.name, p.resolve().read_bytes())
    return toolchain.binary_key(platform, h.hexdigest())


def _source_digest_inputs(layer, model_sources, include_dirs) -> dict[str, bytes]:
    """{name: bytes} of every source the binary is compiled from (``layer``: its layer's sources and
    headers): they enter the GUID / instantiationToken."""
    files = {}
    for p in list(layer) + [Path(s) for s in model_sources]:
        files[p.name] = p.read_bytes()
    for d in include_dirs:
        for p in sorted(Path(d).glob("*.h")):
            files.setdefault(p.name, p.read_bytes())
    for p in sorted(LIBM.rglob("*")):
        if p.suffix in (".c", ".h"):
            files["libm/" + p.relative_to(LIBM).as_posix()] = p.read_bytes()
    return files


def libm_notice() -> bytes:
    """documentation/licenses/libm.txt of an FMU with a binary of OWN_LIBM: what code it contains, under
    which licenses (glibc's part is LGPL-2.1-or-later: its full text follows), where its sources are."""
    head = (LIBM / "NOTICE.txt").read_text(encoding="utf-8")
    return (head + "\n\n" + (LIBM / "COPYRIGHT.musl").read_text(encoding="utf-8") + "\n\n"
            + (LIBM / "COPYING.LIB").read_text(encoding="utf-8")).encode("utf-8")


SOURCES_README = """C sources of this FMU's binaries (FMI 2.0 Co-Simulation; the model's C was generated from its
Python core by fmikit.native.compiler). To build the binary for another platform:

    cc -shared -fPIC -O2 -ffp-contract=off -fno-builtin -std=c99 -I. fmi2_cs.c fmikit_layer.c fmikit_continuous.c fmikit_util.c <model>_model.c -lm

(-ffp-contract=off: no fused multiply-add, so the results are Python's bit for bit.) The binaries shipped
for platforms whose C library is not glibc also contain libm/ (glibc's sin, cos, exp and pow); add
-DFMIKIT_OWN_LIBM -Ilibm/shim -Ilibm/musl -Ilibm/glibc -Ilibm and libm/src/*.c to get glibc's results there.
"""


def native_generation_tool(fmi_version) -> str:
    """The generationTool of a native FMU of ``fmi_version``."""
    return f"fmikit native (FMI {fmi_version}.0 Co-Simulation layer in C)"


def build_native_fmu(spec, model_sources, out_path, strict_bounds=None, include_dirs=None,
                     platforms=("linux64", "win64"), interfaces=(modeldescription.CS,), ship_sources=False,
                     fmi_version=2) -> Path:
    """Write the native FMU of ``spec`` for FMI ``fmi_version`` (2 or 3) to ``out_path``.

    model_sources: the model's C files (one of them defines the ``fmikit_model`` object named
    FMIKIT_MODEL_SYMBOL and includes "fmikit_variables.h"); include_dirs: folders of their headers
    (default: the folders of the sources); strict_bounds: {parameter name: (lower_open, upper_open)};
    interfaces: Co-Simulation and/or Model Exchange (``fmi2_me.c`` / ``fmi3_me.c`` over the model's hooks of
    the spec's continuous part; Model Exchange only: a Co-Simulation instantiation is refused); ship_sources
    (FMI 2.0, with Co-Simulation): the C sources in ``sources/``, listed in the description's <SourceFiles>. FMI 3.0 binaries go to the
    folders of FMI 3.0 platform tuples (``x86_64-linux``, ``x86_64-windows``).
    """
    if fmi_version not in LAYERS:
        raise NativeBuildError(f"fmi_version={fmi_version!r}: 2 or 3")
    layer_sources, layer_headers = LAYERS[fmi_version]
    model_sources = [Path(s).resolve() for s in model_sources]
    include_dirs = [Path(d).resolve() for d in (include_dirs or sorted({s.parent for s in model_sources}))]
    defines = [f"FMIKIT_MODEL_SYMBOL={MODEL_SYMBOL}"]
    interfaces = tuple(interfaces)
    if modeldescription.ME in interfaces:
        defines.append("FMIKIT_MODEL_EXCHANGE")
        if modeldescription.CS not in interfaces:
            defines.append("FMIKIT_NO_CO_SIMULATION")
    # FMI 3.0 FMUs ship no sources; FMI 2.0 lists them in the CoSimulation element
    ship_sources = ship_sources and fmi_version == 2 and modeldescription.CS in interfaces
    try:
        xml = modeldescription.write(
            spec, fmi_version, modeldescription.NATIVE, native_generation_tool(fmi_version),
            files=_source_digest_inputs(layer_sources + layer_headers, model_sources, include_dirs).items(),
            interfaces=interfaces,
            source_files=[p.name for p in list(layer_sources) + model_sources] if ship_sources else ())
    except modeldescription.DescriptionError as e:
        raise NativeBuildError(str(e)) from None
    folder = (lambda platform: platform) if fmi_version == 2 else PLATFORM_TUPLES.__getitem__
    entries, header = _binaries(xml, list(layer_sources) + model_sources, include_dirs, defines, strict_bounds,
                                platforms, folder, f"native{fmi_version}")
    if ship_sources:
        entries.update(_shipped_sources(model_sources, include_dirs, header))
    out_path = Path(out_path)
    out_path.parent.mkdir(parents=True, exist_ok=True)
    return write_fmu(out_path, entries)


def _shipped_sources(model_sources, include_dirs, header) -> dict[str, bytes]:
    """{archive name: bytes} of ``sources/``: what an importer needs to compile the FMI 2.0 binary."""
    entries = {}
    shipped = list(LAYER_SOURCES) + list(LAYER_HEADERS) + list(model_sources)
    for d in include_dirs:
        shipped += sorted(Path(d).glob("*.h"))
    shipped += [LIBM / "fmikit_libm.h"] + [fmi_headers() / f"fmi2{n}.h" for n in ("Functions", "FunctionTypes", "TypesPlatform")]
    for p in shipped:
        entries.setdefault(f"sources/{p.name}", p.read_bytes())
    entries["sources/fmikit_variables.h"] = header.encode()
    for p in sorted(LIBM.rglob("*")):
        if p.is_file() and p.suffix in (".c", ".h", ".txt", ".md", ".LIB", ".musl") or p.name.startswith("COPY"):
            if p.is_file():
                entries[f"sources/libm/{p.relative_to(LIBM).as_posix()}"] = p.read_bytes()
    entries["sources/README.txt"] = SOURCES_README.encode()
    return entries


def _binaries(xml, sources, include_dirs, defines, strict_bounds, platforms, folder, prefix):
    """({archive name: bytes}, the variable table header): modelDescription.xml (``xml``, bytes) and the binary of each
    platform (in ``binaries/<folder(platform)>/``), compiled from ``sources`` over the description's
    variable table, with the libm licence when a platform carries fmikit's libm."""
    model_identifier, _token, _vars = read_variables(xml)
    header = variable_table_header(xml, strict_bounds)
    entries = {"modelDescription.xml": xml}
    with tempfile.TemporaryDirectory(prefix=f"{prefix}_{model_identifier}_") as tmp:
        tmp = Path(tmp)
        (tmp / "fmikit_variables.h").write_text(header)
        incs = [tmp, HERE, fmi_headers()] + include_dirs

        def one(platform):
            out = tmp / platform / (model_identifier + PLATFORMS[platform][1])
            out.parent.mkdir()
            compile_shared_library(platform, sources, incs, out, defines=defines)
            return platform, out.read_bytes()

        with ThreadPoolExecutor(max_workers=2) as pool:
            for platform, data in pool.map(one, platforms):
                entries[f"binaries/{folder(platform)}/{model_identifier}{PLATFORMS[platform][1]}"] = data
    if OWN_LIBM.intersection(platforms):
        entries["documentation/licenses/libm.txt"] = libm_notice()
    return entries, header


def build_compiled_fmu(spec, out_path, platforms=("linux64", "win64"), fmi_version=2,
                       interfaces=(modeldescription.CS,)) -> Path:
    """The native FMU of ``spec`` with its model compiled from Python (fmikit.compiler; raises its
    CompileError for a core outside the subset). Its model description is the Python FMU's but for the
    GUID, the generation tool, the capability flags and (FMI 2.0) the <SourceFiles> it ships in sources/.

    interfaces: Co-Simulation and/or Model Exchange (Model Exchange from the spec's continuous part,
    fmikit.continuous, which is compiled whatever the interfaces). fmi_version: 2 or 3."""
    from fmikit.compiler import compile_spec
    spec.require_fmi_version(fmi_version)      # before anything is compiled: the builder's one check and message
    compiled = compile_spec(spec)
    strict = {p.name: (p.min_open, p.max_open) for p in spec.parameters if p.min_open or p.max_open}
    with tempfile.TemporaryDirectory(prefix=f"compiled_{spec.model_identifier}_") as tmp:
        src = Path(tmp) / compiled.file_name
        src.write_text(compiled.source, encoding="utf-8")
        return build_native_fmu(spec, [src], out_path, strict_bounds=strict, include_dirs=[Path(tmp), HERE],
                                platforms=platforms, ship_sources=True, interfaces=interfaces,
                                fmi_version=fmi_version)
