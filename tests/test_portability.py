"""The arm's FMUs on "another machine": the C host (tests/c_host/fmi2_host.c) in `env -i`, in a mount
namespace where the interpreter that built the FMUs is hidden (a tmpfs over its installation and over the
test's venv), so only the system's Python is left. The FMU binary must find that Python itself
(docs/RUNTIME.md): python3 on the default search path, or FMIKIT_PYTHON naming the system's libpython in its
multiarch folder. With no Python at all, fmi2Instantiate is NULL and lists every candidate.

Needs root and `unshare` (util-linux) for the mount namespace, a C compiler and a system python3 with a
shared libpython (Debian: the libpython3.X package). Under CI=true a missing piece fails instead of skipping.
"""
import math
import os
import re
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

import conftest
from conftest import WIN64_TARGET, zig_cc
from fresh_install import need
from test_interop_c_host import ALL, extracted, host  # noqa: F401 (fixtures: the C host, the extracted FMUs)

pytestmark = pytest.mark.interop

HERE = Path(__file__).resolve().parent
SYSTEM_PYTHON = "/usr/bin/python3"


def _system_python():
    """(libpython, home) of the system's python3, asked of it."""
    need(os.path.isfile(SYSTEM_PYTHON), f"no system Python at {SYSTEM_PYTHON}")
    code = ("import os, sys, sysconfig as s; g = s.get_config_var; "
            "print(os.path.join(g('LIBDIR'), g('INSTSONAME'))); print(sys.base_prefix)")
    out = subprocess.run([SYSTEM_PYTHON, "-I", "-c", code], capture_output=True, text=True, check=True).stdout
    lib, home = out.splitlines()
    need(os.path.isfile(lib), f"the system Python has no shared libpython ({lib} is missing: on Debian "
                              "`apt-get install libpython3.X`)")
    return lib, home


def _hidden_folders():
    """The build interpreter's installation and the test's venv: what another machine would not have.
    Nothing is exempt but the system Python's own installation, which the test must leave: a build
    interpreter installed there (or at /) cannot be hidden, and the test cannot prove anything."""
    _lib, system_home = _system_python()
    folders = []
    for p in (sys.prefix, sys.base_prefix):
        p = os.path.realpath(p)
        need(p not in ("/", os.path.realpath(system_home)),
             f"the build interpreter ({sys.executable}) is installed in {p}, the system Python's installation: "
             "it cannot be hidden from the system Python")
        if p not in folders:
            folders.append(p)
    return folders


#: what elsewhere() prints (stderr) once it has checked, inside the namespace, that the build interpreter is gone
HIDDEN = "build interpreter hidden:"


def elsewhere(args, env, hide_system_bin=False):
    """Run ``args`` with ``env`` only (as `env -i`) in a mount namespace hiding the build interpreter (and,
    with hide_system_bin, every folder of the default search path, so that no Python is left). Inside the
    namespace, before ``args`` runs, it checks that the build interpreter's executable is gone and each
    hidden folder is empty, and says so on stderr (HIDDEN and the folders)."""
    need(os.geteuid() == 0, "the mount namespace needs root")
    unshare, mount = shutil.which("unshare"), shutil.which("mount")
    need(unshare is not None and mount is not None, "no unshare/mount (util-linux)")
    build = _hidden_folders()
    system = [d for d in ("/usr/local/bin", "/usr/bin", "/bin") if hide_system_bin and os.path.isdir(d)
              and not os.path.islink(d)]
    # the build folders hidden and checked first (ls lives in a system folder), the system folders last
    # (mount itself lives there)
    steps = [f"{mount} -t tmpfs none '{d}'" for d in build]
    steps += [f"test ! -e '{os.path.realpath(sys.executable)}'"] + [f"test -z \"$(ls -A '{d}')\"" for d in build]
    steps += [f"echo '{HIDDEN} {' '.join(build)}' >&2"] + [f"{mount} -t tmpfs none '{d}'" for d in system]
    script = " && ".join(steps + ["exec " + " ".join(f"'{a}'" for a in args)])
    p = subprocess.run(["env", "-i"] + [f"{k}={v}" for k, v in env.items()] + [unshare, "-m", "/bin/sh", "-c", script],
                       capture_output=True, text=True, timeout=300)
    need("unshare failed" not in p.stderr and "Operation not permitted" not in p.stderr,
         f"no mount namespace here: {p.stderr.strip()[:300]}")
    return p


def assert_hidden(p):
    """The run ``p`` of elsewhere() went past its check that the build interpreter was gone."""
    assert f"{HIDDEN} {' '.join(_hidden_folders())}" in p.stderr, (p.returncode, p.stderr[-2000:])


def finite_values(stdout):
    values = [float(v) for v in re.findall(r" \w+=(\S+)", stdout)]
    assert values and all(math.isfinite(v) for v in values), stdout
    return values


def test_the_hidden_build_interpreter_is_really_gone(host):
    """The namespace does what the other tests rely on: the build interpreter's files are not there, and
    neither the venv nor the build installation (a folder under /usr/local too) is exempt."""
    folders = _hidden_folders()
    assert os.path.realpath(sys.base_prefix) in folders and os.path.realpath(sys.prefix) in folders, folders
    p = elsewhere(["/bin/sh", "-c", f"test ! -e '{os.path.realpath(sys.executable)}'"], env={})
    assert p.returncode == 0, (folders, p.stderr)
    assert_hidden(p)


def test_the_six_fmus_run_with_only_the_system_python3(host, extracted):
    """env -i (no PATH at all: the default search path) and the build interpreter hidden: the binary asks the
    system's python3 for its libpython. The paper loop with all six FMUs, every output finite."""
    lib, _home = _system_python()
    p = elsewhere([host, "--loop", 0.02, 1e-4, *(extracted[n] for n in ALL)], env={})
    assert p.returncode == 0, f"exit {p.returncode}\n{p.stdout}\n{p.stderr}"
    assert_hidden(p)
    # the libpython the FMUs loaded (the host reads it off its own memory map) is the system Python's
    loaded = {line.split(" ", 1)[1] for line in p.stderr.splitlines() if line.startswith("loaded ")}
    assert loaded == {os.path.realpath(lib)}, (loaded, lib, p.stderr[-2000:])
    lines = p.stdout.strip().splitlines()
    assert [line.split(" ", 1)[0] for line in lines] == list(ALL), lines
    assert all(" 200 steps of 0.0001 s" in line for line in lines), lines
    finite_values(p.stdout)


def test_fmikit_python_names_the_system_multiarch_libpython(host, extracted, tmp_path):
    """FMIKIT_PYTHON = the system's libpython where the distribution puts it (Debian: lib/<triplet>/), no
    Python on PATH: the binary finds the home above the library, not two folders up."""
    lib, home = _system_python()
    assert Path(lib).parent.parent != Path(home), f"{lib}: not a multiarch layout, the test would prove nothing"
    (tmp_path / "empty").mkdir()
    p = elsewhere([host, extracted["RobotArmPlant"], 0.05, 1e-4],
                  env={"FMIKIT_PYTHON": lib, "PATH": str(tmp_path / "empty")})
    assert p.returncode == 0, f"exit {p.returncode}\n{p.stdout}\n{p.stderr}"
    assert_hidden(p)
    assert p.stdout.startswith("RobotArmPlant (FMI 2.0): 500 steps of 0.0001 s"), p.stdout
    finite_values(p.stdout)


def test_no_python_at_all_is_null_listing_every_candidate(host, extracted):
    p = elsewhere([host, extracted["ReferenceTrajectory"], 0.01, 1e-3], env={}, hide_system_bin=True)
    assert p.returncode == 1 and "fmi2Instantiate returned NULL" in p.stderr, (p.returncode, p.stdout, p.stderr)
    assert_hidden(p)
    text = p.stderr
    assert "no usable Python runtime; tried, in order:" in text, text
    expected = ["the host's Python: none loaded in this process", "FMIKIT_PYTHON: not set",
                "resources/fmikit/python.txt: names no interpreter",
                "python3, python on PATH (PATH unset: the default ", "): none found",
                "Set FMIKIT_PYTHON to a Python executable or libpython, or name one in "]
    positions = [text.find(e) for e in expected]
    assert all(i >= 0 for i in positions) and positions == sorted(positions), (expected, text)


FAKE_PYTHON2 = '#include <stdio.h>\nint main(void) { printf("version=2.7\\n"); return 0; }\n'
FAKE_LIBPYTHON = ('__declspec(dllexport) const char *Py_GetVersion(void) { return "3.11.0 (not a Python)"; }\n'
                  '__declspec(dllexport) int Py_IsInitialized(void) { return 0; }\n')


def test_the_win64_search_under_wine(fmus, tmp_path):
    """The Windows half of the search, in the win64 binary under Wine (no Windows Python exists here): an
    interpreter on PATH is run and its answer read (a fake python3.exe answering Python 2.7), the py launcher
    is tried, the PEP 514 registry is read (an entry whose python311.dll is missing), and FMIKIT_PYTHON naming
    a DLL is loaded and asked for its version and file, whose folders hold no standard library."""
    wine = conftest.require_tool("Wine (wine64)", conftest.find_wine(), "apt-get install wine64; .ci/run installs it")
    import fmpy
    headers = Path(fmpy.__file__).parent / "c-code"

    def zig(source_text, out, *flags):
        src = tmp_path / (out.stem + ".c")
        src.write_text(source_text)
        subprocess.run(zig_cc(WIN64_TARGET) + [*flags, "-o", str(out), str(src)], check=True, capture_output=True,
                       text=True, cwd=tmp_path)

    probe = tmp_path / "fmi2_probe_win.exe"
    subprocess.run(zig_cc(WIN64_TARGET) + [f"-I{headers}", "-o", str(probe), str(HERE / "c_host" / "fmi2_probe_win.c")],
                   check=True, capture_output=True, text=True, cwd=tmp_path)
    (tmp_path / "bin").mkdir()
    zig(FAKE_PYTHON2, tmp_path / "bin" / "python3.exe")
    (tmp_path / "fakelib").mkdir()
    zig(FAKE_LIBPYTHON, tmp_path / "fakelib" / "python311.dll", "-shared")
    d = tmp_path / "fmu"
    with zipfile.ZipFile(fmus["RobotArmPlant"]) as z:
        z.extractall(d)
    from fmpy import read_model_description
    guid = read_model_description(str(fmus["RobotArmPlant"])).guid

    def win(path):
        return "Z:" + str(path).replace("/", "\\")

    env = {"HOME": os.environ.get("HOME", "/root"), "PATH": "/usr/bin:/bin", "WINEDEBUG": "-all",
           "WINEPREFIX": str(tmp_path / "wineprefix")}
    key = r"HKCU\Software\Python\PythonCore\3.11\InstallPath"
    r = subprocess.run([wine, "reg", "add", key, "/ve", "/d", win(tmp_path / "nopython"), "/f"], env=env,
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout + r.stderr
    args = [wine, str(probe), win(d / "binaries" / "win64" / "RobotArmPlant.dll"), guid,
            "file:///Z:" + str(d / "resources")]
    p = subprocess.run(args, env={**env, "WINEPATH": win(tmp_path / "bin")}, capture_output=True, text=True,
                       timeout=300)
    out = p.stdout
    assert p.returncode == 0 and "fmi2Instantiate=NULL" in out, (p.returncode, out, p.stderr)
    expected = ["the host's Python: none running in this process", "FMIKIT_PYTHON: not set",
                "python.txt: names no interpreter",
                f"python3 on PATH: {win(tmp_path / 'bin' / 'python3.exe')}: Python 2.7 is too old",
                "the py launcher (py -3): cannot run it",
                r"the registry (PEP 514): HKEY_CURRENT_USER\Software\Python\PythonCore\3.11: "
                + win(tmp_path / "nopython" / "python311.dll") + ": no such file"]
    positions = [out.find(e) for e in expected]
    assert all(i >= 0 for i in positions) and positions == sorted(positions), (expected, out)

    fake = win(tmp_path / "fakelib" / "python311.dll")
    p = subprocess.run(args, env={**env, "FMIKIT_PYTHON": fake}, capture_output=True, text=True, timeout=300)
    assert "fmi2Instantiate=NULL" in p.stdout, (p.stdout, p.stderr)
    assert (f"FMIKIT_PYTHON: {fake}: no standard library of Python 3.11 in the folder of {fake} or above it "
            r"(looked for Lib\encodings or python311.zip)") in p.stdout, p.stdout
