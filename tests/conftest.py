"""Shared fixtures (the six product FMUs, built once per session if stale) and the one way a test finds
an external tool (Wine, valgrind, zig's C compiler).

Under ``CI=true`` nothing skips: a test that would skip (a missing tool, a missing package) fails instead,
naming what is missing, so a green CI run has run every test (.ci/run installs every tool).
"""
import contextlib
import fcntl
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

# Import the installed pythonfmu before any FMU runs in this process: every pythonfmu FMU prepends its
# resources folder (which bundles a copy of pythonfmu without the binaries) to sys.path, and a builder
# imported from such a copy writes FMUs without binaries.
import pythonfmu.builder  # noqa: F401,E402

ROOT = Path(__file__).resolve().parent.parent

#: CI runs (.ci/run sets CI=true): a skip is a failure
IN_CI = os.environ.get("CI", "").strip().lower() == "true"


def require_tool(tool, path, install):
    """``path`` of ``tool`` when found; otherwise skip the test saying how to install it, or under CI=true
    fail it naming the tool."""
    if path:
        return path
    message = f"{tool} is not installed ({install})"
    if IN_CI:
        pytest.fail(f"CI=true: {message}; the test cannot run", pytrace=False)
    pytest.skip(message)


def find_wine():
    """The Wine loader of 64-bit programs: $WINE, wine64 on PATH, Debian's /usr/lib/wine/wine64, wine."""
    for cand in (os.environ.get("WINE"), shutil.which("wine64"), "/usr/lib/wine/wine64", shutil.which("wine")):
        if cand and Path(cand).is_file() and os.access(cand, os.X_OK):
            return cand
    return None


@contextlib.contextmanager
def one_process_at_a_time(name):
    """Hold the suite's lock ``name`` (a file under fmus/): the suite runs in several processes
    (pytest-xdist, ``-n auto``), and what they share (the FMUs built into fmus/, the Wine prefix) is made
    by one while the others wait, then find it made."""
    path = ROOT / "fmus" / f".{name}.lock"
    with open(path, "a") as f:
        fcntl.flock(f, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(f, fcntl.LOCK_UN)


_WINE_READY = []


def wine():
    """Path of Wine (runs the win64 binaries), or skip/fail as :func:`require_tool`. The suite's prefix is
    created here by one process (Wine's first start writes it: two at once can break it)."""
    path = require_tool("Wine (wine64)", find_wine(), "apt-get install wine64; .ci/run installs it")
    if not _WINE_READY:
        env = wine_env()
        with one_process_at_a_time("wine-prefix"):
            if not (Path(env["WINEPREFIX"]) / "system.reg").exists():
                subprocess.run([path, "wineboot", "--init"], env=env, capture_output=True, timeout=600)
        _WINE_READY.append(path)
    return path


def wine_env(base=None):
    """Environment for a Wine run: ``base`` (default: this process's environment) with Wine's messages off
    and the suite's one Wine prefix, ``$WINEPREFIX`` or ``~/.wine-fmikit-tests`` (not the user's ~/.wine).
    Wine creates a prefix on its first start (tens of seconds on a fresh machine): the tests share one."""
    env = dict(os.environ if base is None else base)
    home = Path(os.environ.get("HOME") or Path.home())
    env.update(WINEDEBUG="-all", WINEPREFIX=os.environ.get("WINEPREFIX") or str(home / ".wine-fmikit-tests"))
    return env


def valgrind():
    return require_tool("valgrind", shutil.which("valgrind"), "apt-get install valgrind; .ci/run installs it")


#: zig targets of the test programs run here (linux) and under Wine (win64)
LINUX_TARGET, WIN64_TARGET = "x86_64-linux-gnu", "x86_64-windows-gnu"


def zig_cc(target=LINUX_TARGET):
    """The C compiler the project depends on (the ziglang package: no system compiler is needed), for
    ``target``, with the FMU binaries' runtime flags (``-O2 -fno-builtin -s``, fmikit's ZIG_RUNTIME_FLAGS):
    zig builds its C runtime (MinGW-w64, compiler_rt) once per target, optimization mode, builtins setting
    and stripping, and MinGW-w64 takes minutes on a fresh machine, so every test program reuses the one
    the FMU binaries were linked with."""
    from fmikit.toolchain import ZIG_RUNTIME_FLAGS
    return [sys.executable, "-m", "ziglang", "cc", "-target", target, *ZIG_RUNTIME_FLAGS]


def host_runtime(fmi_version=2):
    """The runtime argument of ``fmikit.builder.build_fmu`` for a Python FMU that runs here only: its binary
    for this machine's platform alone (no win64 link: on a fresh machine that waits minutes for zig's
    MinGW-w64 runtime, and the file's place in the run's order assumes it does not)."""
    import functools

    from fmikit.pyfmu import python_runtime
    return functools.partial(python_runtime, platforms="host", fmi_version=fmi_version)


def fmi_headers():
    import fmpy
    return Path(fmpy.__file__).parent / "c-code"


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    """Under CI=true a skipped test (not an expected failure) is reported failed, with the skip's reason."""
    outcome = yield
    report = outcome.get_result()
    if IN_CI and report.skipped and not hasattr(report, "wasxfail"):
        reason = report.longrepr[2] if isinstance(report.longrepr, tuple) else str(report.longrepr)
        report.outcome = "failed"
        report.longrepr = f"CI=true: a test may not skip ({reason})"


@pytest.hookimpl(hookwrapper=True)
def pytest_make_collect_report(collector):
    """Under CI=true a module that skips at import (pytest.importorskip) fails to collect instead."""
    outcome = yield
    report = outcome.get_result()
    if IN_CI and report.skipped:
        reason = report.longrepr[2] if isinstance(report.longrepr, tuple) else str(report.longrepr)
        report.outcome = "failed"
        report.longrepr = f"CI=true: a test module may not skip ({reason})"


#: the session fixtures that build into fmus/ (under a lock: one process builds, the others wait)
SHARED_BUILDS = ("fmus", "native_fmus", "native3_fmus")


def waits_for_win64(item):
    """Whether a test links for win64, itself (marker links_win64) or through a session build: on a fresh
    machine it waits for zig's MinGW-w64 runtime."""
    return bool(set(SHARED_BUILDS) & set(item.fixturenames)) or item.get_closest_marker("links_win64") is not None


def pytest_collection_modifyitems(config, items):
    """Under pytest-xdist, the order in which test files go to the processes: the first file that needs
    the FMUs of fmus/, then every file whose tests link nothing for win64, then the rest. The first win64
    link on a clean machine compiles zig's MinGW-w64 runtime (minutes, one core); meanwhile the other
    processes run the files that do not wait for it. ``--no-loadscope-reorder`` (pyproject.toml) keeps
    this order."""
    if not hasattr(config, "workerinput"):
        return
    files = {}
    for item in items:
        files.setdefault(item.nodeid.split("::")[0], []).append(item)
    needs = {f: any(waits_for_win64(i) for i in its) for f, its in files.items()}
    by_size = sorted(files, key=lambda f: -len(files[f]))        # as xdist's own order: the largest first
    first = [f for f in by_size if needs[f]][:1]
    order = first + [f for f in by_size if not needs[f]] + [f for f in by_size if needs[f] and f not in first]
    items[:] = [i for f in order for i in files[f]]


@pytest.fixture(scope="session")
def fmus():
    """Model identifier -> path of the built FMU in fmus/ (rebuilt when stale)."""
    from cosim import build
    with one_process_at_a_time("fmus-build"):
        paths = build.build(quiet=True)
    return {p.stem: p for p in paths}


@pytest.fixture
def extract_dir():
    """Extract FMUs into temporary folders that are removed afterwards."""
    made = []

    def _extract(fmu):
        from fmpy import extract
        d = tempfile.mkdtemp(prefix="fmutest_")
        made.append(d)
        extract(str(fmu), d)
        return d

    yield _extract
    for d in made:
        shutil.rmtree(d, ignore_errors=True)


@pytest.fixture(scope="session")
def native_fmus():
    """Model identifier -> path of the native FMU in fmus/native/ (rebuilt when stale)."""
    from cosim import native_build
    with one_process_at_a_time("fmus-build"):
        paths = native_build.build(quiet=True)
    return {p.stem: p for p in paths}


@pytest.fixture(scope="session")
def native3_fmus():
    """Model identifier -> path of the native FMI 3.0 FMU in fmus/native/fmi3/ (linux64 and win64, the
    plant with Model Exchange too), built as ``python cosim/build.py --native --fmi 3`` builds it (rebuilt
    when stale)."""
    from cosim import build
    with one_process_at_a_time("fmus-build"):
        paths = build.build_native(fmi=3, quiet=True)
    return {p.stem: p for p in paths}


def pytest_terminal_summary(terminalreporter):
    """The counts of what each differential test's cases reached (tests/differential.py Outcomes), one line
    per test, at the end of every run (also from the pytest-xdist processes: they travel with the report)."""
    lines = sorted({value for reports in terminalreporter.stats.values() for r in reports
                    if getattr(r, "when", None) == "call"
                    for key, value in getattr(r, "user_properties", ()) if key == "outcomes"})
    if lines:
        terminalreporter.section("differential cases: what they reached")
        for line in lines:
            terminalreporter.line(line)


#: the folder of the fresh venvs of tests/fresh_install.py, shared by the run's processes (made and removed
#: by the main process: pytest-xdist's processes start after pytest_configure and inherit it)
FRESH_VENVS = "FMIKIT_TEST_FRESH_VENVS"


def pytest_configure(config):
    if not hasattr(config, "workerinput") and FRESH_VENVS not in os.environ:
        os.environ[FRESH_VENVS] = tempfile.mkdtemp(prefix="fmikit_fresh_venvs_")
        config._fmikit_fresh_venvs = os.environ[FRESH_VENVS]
    if not hasattr(config, "workerinput") and getattr(config.option, "numprocesses", None):
        config._fmikit_mingw = _start_mingw_runtime()
        config._fmikit_compile = _start_compiling_installed_packages()
    if not hasattr(config, "workerinput"):
        _compile_project_sources()


def _start_compiling_installed_packages():
    """The README's test command installs with ``pip install --no-compile``: pip compiles on one core while
    the other waits, and the start of a test run, which waits for the MinGW-w64 runtime, leaves a core
    idle. So the bytecode of the installed packages is written here, in the background, on every core
    (``compileall -j 0``: quick when it is written already). Where PYTHONDONTWRITEBYTECODE is set no
    import writes it, and every process would compile pandas and the rest again."""
    import importlib.util
    import sysconfig

    import numpy
    if Path(importlib.util.cache_from_source(numpy.__file__)).exists():
        return None                           # compiled by pip, or by an earlier run
    folders = sorted({sysconfig.get_paths()[k] for k in ("purelib", "platlib")})
    try:
        return subprocess.Popen([sys.executable, "-m", "compileall", "-q", "-j", "0", *folders],
                                stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    except OSError:
        return None


#: the project's own Python packages (installed editable: pip compiles none of them)
PROJECT_PACKAGES = ("toolkit/fmikit", "cosim", "armcore", "controller_fmu", "plant_fmu", "reference_fmu",
                    "examples", "bench", "tests")


def _compile_project_sources():
    """Write the bytecode of the project's packages once, before the test processes start. Where
    PYTHONDONTWRITEBYTECODE is set (CI environments often set it), every one of the suite's hundreds of
    Python processes (CLIs, Dask workers, simulation children, builds) would otherwise compile every
    project module it imports; compileall writes it whatever that setting, and a stale file is compiled
    again."""
    import compileall
    for name in PROJECT_PACKAGES:
        folder = ROOT / name
        if folder.is_dir():
            compileall.compile_dir(str(folder), quiet=2, workers=0)


def _start_mingw_runtime():
    """zig builds its MinGW-w64 C runtime at the first win64 link of a zig installation: minutes on one core,
    while every test process that links for win64 waits for it. Linking a one-line DLL in the background
    from the start of a run of several processes overlaps it with the first tests (when the runtime is
    already built, the link takes a second)."""
    folder = Path(tempfile.mkdtemp(prefix="fmikit_mingw_"))
    (folder / "one.c").write_text("int one(void) { return 1; }\n")
    try:
        proc = subprocess.Popen([*zig_cc(WIN64_TARGET), "-shared", "one.c", "-o", "one.dll"], cwd=folder,
                                stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    except OSError:
        proc = None                           # no zig: the tests that need it say so
    return proc, folder


def pytest_unconfigure(config):
    folder = getattr(config, "_fmikit_fresh_venvs", None)
    if folder:
        shutil.rmtree(folder, ignore_errors=True)          # hundreds of MB per venv
        os.environ.pop(FRESH_VENVS, None)
    proc, folder = getattr(config, "_fmikit_mingw", (None, None))
    for p in (proc, getattr(config, "_fmikit_compile", None)):
        if p is not None and p.poll() is None:
            p.terminate()
            p.wait()
    if folder:
        shutil.rmtree(folder, ignore_errors=True)
