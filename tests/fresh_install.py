"""Fresh virtual environments with the toolkit installed from its folder, as a user would (`pip install
./toolkit`), every package pinned to the version this test environment has: the same pinned dependencies
in every venv. Made once per test run (the first call builds, later calls reuse, from any of the run's
processes)."""
import atexit
import functools
import importlib.metadata
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
#: the repository's own distributions: installed from their folders, never pinned
OWN = {"fmikit", "fmi-arm-cosim"}


def need(condition, reason):
    """Skip when the machine lacks what a test needs; under CI the machine must have it."""
    import pytest
    if condition:
        return
    if os.environ.get("CI") == "true":
        pytest.fail(f"CI machine: {reason}")
    pytest.skip(reason)


def pins():
    """Constraint lines name==version of every distribution installed here but the repository's own."""
    seen = {}
    for d in importlib.metadata.distributions():
        name = d.metadata["Name"]
        if name and name.lower() not in OWN:
            seen.setdefault(name.lower(), f"{name}=={d.version}")
    return "\n".join(sorted(seen.values())) + "\n"


def interpreter_version(python):
    out = subprocess.run([python, "-I", "-c", "import sys; print('%d.%d' % sys.version_info[:2])"],
                         capture_output=True, text=True, check=True).stdout
    return out.strip()


@functools.lru_cache(maxsize=None)
def _session_root():
    """The test run's folder of venvs (tests/conftest.py makes it for the run's processes), or this process's."""
    shared = os.environ.get("FMIKIT_TEST_FRESH_VENVS")
    if shared and os.path.isdir(shared):
        return Path(shared)
    root = Path(tempfile.mkdtemp(prefix="fmikit_fresh_venvs_"))
    atexit.register(shutil.rmtree, root, ignore_errors=True)   # hundreds of MB per venv
    return root


@functools.lru_cache(maxsize=None)
def fresh_venv(base_python, requirements):
    """Python of a new venv of ``base_python`` in which only ``requirements`` (pip arguments, relative to
    the repository) were installed. pip runs from this environment (``pip --python``): the base needs no
    pip of its own (Debian's python3 without python3-venv's ensurepip works). Made once per test run: the
    first process that asks makes it (holding a lock), the others wait and use it."""
    import hashlib

    from conftest import one_process_at_a_time
    name = hashlib.sha256(f"{base_python}\0{requirements}".encode()).hexdigest()[:16]
    folder = _session_root() / f"venv-{name}"
    with one_process_at_a_time(f"venv-{name}"):
        if not (folder / "made").is_file():
            shutil.rmtree(folder, ignore_errors=True)         # a process that failed making it left a part
            _make_venv(base_python, requirements, folder)
            (folder / "made").write_text("")
    return folder / "bin" / "python"


def _make_venv(base_python, requirements, folder):
    r = subprocess.run([base_python, "-m", "venv", "--without-pip", str(folder)], capture_output=True, text=True)
    assert r.returncode == 0, f"{base_python} -m venv failed:\n{r.stdout}{r.stderr}"
    python = folder / "bin" / "python"
    constraints = folder / "constraints.txt"
    constraints.write_text(pins())
    r = subprocess.run([sys.executable, "-m", "pip", "--python", str(python), "install", "-q",
                        "--disable-pip-version-check", "--no-input", "-c", str(constraints), *requirements],
                       cwd=ROOT, capture_output=True, text=True, timeout=1800)
    assert r.returncode == 0, f"pip install {' '.join(requirements)} into a venv of {base_python} failed:\n" \
                              f"{r.stdout[-3000:]}{r.stderr[-3000:]}"


def installed(python, names):
    """The names among ``names`` that are importable in ``python``."""
    code = ("import importlib.util, sys; "
            "print(' '.join(n for n in sys.argv[1:] if importlib.util.find_spec(n) is not None))")
    out = subprocess.run([str(python), "-I", "-c", code, *names], capture_output=True, text=True, check=True)
    return out.stdout.split()


def base_interpreter():
    """The interpreter this test environment was made from (its venv's base)."""
    for name in (f"python{sys.version_info[0]}.{sys.version_info[1]}", "python3"):
        p = Path(sys.base_prefix) / "bin" / name
        if p.is_file():
            return str(p)
    need(False, f"no interpreter under {sys.base_prefix}/bin")


def other_installation(of):
    """Another installation of the same Python version as ``of`` (the system's, or pyenv's when ``of`` is
    the system's), or a skip/CI failure saying what is missing."""
    version = interpreter_version(of)
    candidates = [f"/usr/bin/python{version}"]
    pyenv = Path(os.environ.get("PYENV_ROOT", Path.home() / ".pyenv")) / "versions"
    if pyenv.is_dir():
        candidates += sorted(str(p / "bin" / f"python{version}") for p in pyenv.glob(f"{version}.*"))
    for c in candidates:
        if os.path.isfile(c) and os.path.realpath(c) != os.path.realpath(of) and interpreter_version(c) == version:
            return c
    need(False, f"no second installation of Python {version} (looked at {', '.join(candidates)}; on Debian "
                f"`apt-get install python{version} python{version}-venv`)")


def toolkit_venv():
    """The toolkit alone, with the extra the README's guide needs for its checks, and pytest: no study."""
    return fresh_venv(base_interpreter(), ("./toolkit[check]", "pytest"))


def system_toolkit_venv():
    """The toolkit alone (no extra) in a venv of another installation of the same Python version."""
    return fresh_venv(other_installation(base_interpreter()), ("./toolkit",))


def clean_env(python, **extra):
    """The environment of a user who activated the venv of ``python``: its bin/ first on PATH, nothing of
    this test environment (no PYTHONPATH, no VIRTUAL_ENV)."""
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV", "PYTHONHOME")}
    env["PATH"] = str(Path(python).parent) + os.pathsep + os.environ.get("PATH", "")
    env["VIRTUAL_ENV"] = str(Path(python).parent.parent)
    env.update(extra)
    return env
