"""The C toolchain every binary fmikit builds shares: zig, its runtime flags, the FMI headers, the cache.

    zig_cc() -> the command that runs zig's C compiler (the ``ziglang`` package: no system compiler)
    ZIG_RUNTIME_FLAGS -> the flags that select the build of zig's C runtime every binary links
    fmi_headers() -> the folder of the FMI 2.0 and 3.0 C headers (fmpy ships them)
    cache_dir(), cached_binary(key, make) -> the content-addressed cache of compiled binaries

Used by the Python FMU's binary (:mod:`fmikit.pyfmu`), the native FMUs (:mod:`fmikit.native.cs.build`),
the master's C step loop and the tests' C programs.

The cache is a folder, ``<user cache>/fmikit/runtime/`` (Linux: ``$XDG_CACHE_HOME`` or ``~/.cache``;
``FMIKIT_CACHE_DIR`` moves it, ``FMIKIT_CACHE_DIR=off`` disables it), with one file per binary, named by
the SHA-256 of everything its bytes depend on (:func:`binary_key`: the caller's digest of its sources and
build code, the platform, the zig version). A binary is thus compiled once per machine, not once per
process or FMU, and a changed input is compiled anew; the cache is shared by every checkout of the
project (the keys never collide). Processes that want a missing binary at once compile it once: the
first holds a lock (``<cache>/fmikit/locks/<key>.lock``) while the others wait, then read it.
"""

import contextlib
import hashlib
import os
import sys
import tempfile
from pathlib import Path

#: the flags that select which build of zig's C runtime (MinGW-w64 on win64, compiler_rt, libc stubs) a
#: program links: zig compiles that runtime once per target and per optimization mode, builtins setting and
#: stripping, MinGW-w64 in minutes on a fresh machine. Every binary fmikit builds (Python and native FMUs,
#: the master's C loop) and every test program uses this one set, so each target's runtime is built once.
ZIG_RUNTIME_FLAGS = ("-O2", "-fno-builtin", "-s")


def zig_cc():
    """The command of zig's C compiler (``python -m ziglang cc``), arguments to follow."""
    return [sys.executable, "-m", "ziglang", "cc"]


def zig_version():
    from importlib.metadata import PackageNotFoundError, version
    try:
        return version("ziglang")
    except PackageNotFoundError:
        return "unknown"


def fmi_headers():
    """Folder of the FMI 2.0 and 3.0 C headers (fmpy ships them)."""
    import fmpy
    return Path(fmpy.__file__).parent / "c-code"


def cache_dir():
    """Folder of the compiled-binary cache, or None when FMIKIT_CACHE_DIR=off."""
    env = os.environ.get("FMIKIT_CACHE_DIR")
    if env:
        return None if env.lower() == "off" else Path(env)
    if sys.platform == "win32":
        base = Path(os.environ.get("LOCALAPPDATA") or Path.home() / "AppData" / "Local")
    elif sys.platform == "darwin":
        base = Path.home() / "Library" / "Caches"
    else:
        base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    return base / "fmikit"


def binary_key(platform_folder, source_digest):
    """Cache key of one platform's binary: the sources' digest, the platform and the zig version."""
    return hashlib.sha256(f"{source_digest}\0{platform_folder}\0{zig_version()}".encode()).hexdigest()


def _cached(path):
    try:
        data = path.read_bytes()
    except OSError:
        return None
    return data or None


def _store(path, data):
    """Write atomically (a reader sees the whole file or none); a cache that cannot be written is skipped."""
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.name + ".")
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except OSError:
        pass


@contextlib.contextmanager
def _exclusive(path):
    """Hold an exclusive lock on the file ``path`` (created if need be): processes that want the same binary
    at once (parallel builds, the workers of a test run) compile it once; the others wait and read it.
    Without a lock (no fcntl, a read-only cache) each compiles: the cache stays correct, only slower."""
    try:
        import fcntl
        path.parent.mkdir(parents=True, exist_ok=True)
        f = open(path, "a")
    except (ImportError, OSError):
        yield
        return
    with f:
        try:
            fcntl.flock(f, fcntl.LOCK_EX)
        except OSError:
            pass
        yield


def cached_binary(key, make):
    """The bytes cached under ``key`` (:func:`binary_key`), else ``make()``'s (then stored). One process
    makes a missing binary while the others asking for it wait."""
    folder = cache_dir()
    path = folder / "runtime" / f"{key}.bin" if folder else None
    data = _cached(path) if path else None
    if data is not None:
        return data
    if path is None:
        return make()
    with _exclusive(folder / "locks" / f"{key}.lock"):
        data = _cached(path)
        if data is None:
            data = make()
            _store(path, data)
    return data
