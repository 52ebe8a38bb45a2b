"""A non-Python host (tests/c_host/fmi2_host.c, compiled with zig's C compiler, the ziglang package) run with a plain
environment: `env -i HOME=$HOME PATH=/usr/bin:/bin`, no LD_PRELOAD, no venv on PATH. The FMU binary
finds its Python itself (docs/RUNTIME.md)."""
import os
import shutil
import subprocess
import sys
import urllib.parse
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

from conftest import fmi_headers, zig_cc

pytestmark = pytest.mark.interop

HERE = Path(__file__).resolve().parent
SOURCE = HERE / "c_host" / "fmi2_host.c"
ALL = ("RobotArmPlant", "ReferenceTrajectory", "ProposedANFTSMC", "ANFTSMC16", "FNTSMC17", "SFSMC21")


def plain_env(**extra):
    env = {"HOME": os.environ.get("HOME", "/root"), "PATH": "/usr/bin:/bin"}
    env.update(extra)
    return env


@pytest.fixture(scope="module")
def host(tmp_path_factory):
    exe = tmp_path_factory.mktemp("c_host") / "fmi2_host"
    r = subprocess.run(zig_cc() + ["-Wall", "-Werror", f"-I{fmi_headers()}", "-o", str(exe), str(SOURCE),
                                   "-ldl", "-lm"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return exe


@pytest.fixture(scope="module")
def extracted(fmus, tmp_path_factory):
    """Every FMU extracted under a folder whose name has a space and a non-ASCII letter."""
    import zipfile
    root = tmp_path_factory.mktemp("c host") / "modèles"
    dirs = {}
    for name in ALL:
        d = root / name
        with zipfile.ZipFile(fmus[name]) as z:
            z.extractall(d)
        dirs[name] = d
    return dirs


def run(host, *args, env=None, timeout=120):
    return subprocess.run([str(host)] + [str(a) for a in args], env=env or plain_env(), capture_output=True,
                          text=True, timeout=timeout)


def host_outputs(line):
    """{output name: value} of a summary line of the host (its first four outputs, printed %.17g: exact)."""
    return {k: float(v) for k, v in (w.split("=", 1) for w in line.split("outputs finite", 1)[1].split())}


def test_every_fmu_runs_one_second_of_its_default_experiment(host, extracted, fmus):
    """Each FMU alone, inputs at their start values, 1e-4 s steps for 1 s: the host's final outputs equal,
    bit for bit, those fmikit.master records for the same FMU run the same way in this process."""
    from fmikit.master import simulate

    def one(name):
        return name, run(host, extracted[name], 1.0)
    with ThreadPoolExecutor(max_workers=2) as pool:
        results = dict(pool.map(one, ALL))
    for name, p in results.items():
        assert p.returncode == 0, f"{name}: exit {p.returncode}\n{p.stdout}\n{p.stderr}"
        assert p.stdout.startswith(f"{name} (FMI 2.0): 10000 steps of 0.0001 s to t = 1 s"), p.stdout
        got = host_outputs(p.stdout.splitlines()[0])
        assert len(got) == 4, p.stdout
        res = simulate({"fmu": fmus[name]}, [], step=1e-4, stop_time=1.0, allow_unconnected=True,
                       record=[f"fmu.{n}" for n in got])
        assert len(res) == 10001
        want = {n: float(res[f"fmu.{n}"][-1]) for n in got}
        assert got == want, (name, got, want)


def _uri_forms(resources):
    """Every form FMI 2.0 allows for one folder (RFC 8089): the host must give the same run for each."""
    path = str(resources)
    quoted = urllib.parse.quote(path)                  # ' ' -> %20, 'è' -> %C3%A8
    assert "%20" in quoted and "%C3%A8" in quoted
    return {
        "file:///abs": "file://" + quoted,
        "file:/abs": "file:" + quoted,
        "file://localhost/abs": "file://localhost" + quoted,
        "lower-case hex, trailing slash": "file://" + quoted.replace("%C3%A8", "%c3%a8") + "/",
        "pathlib as_uri": Path(path).as_uri(),
    }


def test_each_resource_location_form_gives_the_same_run(host, extracted):
    d = extracted["ReferenceTrajectory"]
    outputs = {}
    for label, uri in _uri_forms(d / "resources").items():
        p = run(host, d, 0.01, 1e-3, uri)
        assert p.returncode == 0, f"{label} ({uri}): exit {p.returncode}\n{p.stdout}\n{p.stderr}"
        outputs[label] = p.stdout
    assert len(set(outputs.values())) == 1, outputs


@pytest.mark.parametrize("uri, reason", [
    ("(null)", "fmuResourceLocation is NULL"),
    ("", "fmuResourceLocation is empty"),
    ("http://example.org/resources", "is not a file URI"),
    ("file://otherhost/tmp/resources", 'host "otherhost" is not supported'),
    ("file:relative/resources", "is not an absolute file URI"),
    ("file:///no/such/folder/resources", "does not exist"),
    ("{root}", "holds no model"),
    ("{resources}%2", "bad percent-encoding"),
])
def test_a_bad_resource_location_is_null_with_a_reason(host, extracted, uri, reason):
    d = extracted["ReferenceTrajectory"]
    uri = uri.format(root=Path(d).as_uri(), resources=(d / "resources").as_uri())
    p = run(host, d, 0.01, 1e-3, uri)
    assert p.returncode == 1, (p.returncode, p.stdout, p.stderr)
    assert "fmi2Instantiate returned NULL" in p.stderr
    assert "[3][logStatusError] fmi2Instantiate: " in p.stderr and reason in p.stderr, p.stderr


@pytest.mark.parametrize("callbacks", ["no-callbacks", "no-logger"])
def test_no_callbacks_or_no_logger_never_crash(host, extracted, callbacks):
    d = extracted["ReferenceTrajectory"]
    good = run(host, d, 0.01, 1e-3, "-", callbacks)
    assert good.returncode == 0, good.stderr
    bad = run(host, d, 0.01, 1e-3, "http://x", callbacks)
    assert bad.returncode == 1 and "fmi2Instantiate returned NULL" in bad.stderr, bad.stderr


def test_isolated_from_the_host_environment(host, extracted):
    """PYTHONPATH/PYTHONHOME of the host and another python3 first on PATH do not reach the FMU."""
    d = extracted["RobotArmPlant"]
    fake = d.parent / "fake_bin"
    fake.mkdir(exist_ok=True)
    (fake / "python3").write_text("#!/bin/sh\nexit 3\n")
    (fake / "python3").chmod(0o755)
    env = plain_env(PATH=f"{fake}:/usr/bin:/bin", PYTHONPATH="/nonexistent", PYTHONHOME="/nonexistent")
    p = run(host, d, 0.01, 1e-3, env=env)
    assert p.returncode == 0, p.stderr


def _copy_without_python(extracted, tmp_path):
    """A copy of an FMU and an environment whose PATH holds no Python: only what the test names is found."""
    d = tmp_path / "ReferenceTrajectory"
    shutil.copytree(extracted["ReferenceTrajectory"], d)
    (tmp_path / "empty_bin").mkdir()
    return d, str(tmp_path / "empty_bin")


def test_no_usable_python_is_null_listing_every_candidate(host, extracted, tmp_path):
    d, no_python = _copy_without_python(extracted, tmp_path)
    p = run(host, d, 0.01, 1e-3, env=plain_env(FMIKIT_PYTHON="/nonexistent/bin/python3", PATH=no_python))
    assert p.returncode == 1 and "fmi2Instantiate returned NULL" in p.stderr, p.stderr
    text = p.stderr
    assert "no usable Python runtime" in text, text
    for candidate in ("the host's Python: none loaded", "FMIKIT_PYTHON: /nonexistent/bin/python3: no such file",
                      "python.txt: names no interpreter", f"python3, python on PATH (PATH={no_python}): none found"):
        assert candidate in text, (candidate, text)


def test_fmikit_python_and_python_txt_name_the_interpreter(host, extracted, tmp_path):
    d, no_python = _copy_without_python(extracted, tmp_path)
    p = run(host, d, 0.01, 1e-3, env=plain_env(FMIKIT_PYTHON=sys.executable, PATH=no_python))   # a venv's python
    assert p.returncode == 0, p.stderr
    txt = d / "resources" / "fmikit" / "python.txt"
    txt.write_text(txt.read_text() + sys.executable + "\n")
    p = run(host, d, 0.01, 1e-3, env=plain_env(PATH=no_python))
    assert p.returncode == 0, p.stderr


def test_50_cycles_of_dlopen_run_dlclose_in_one_process(host, extracted):
    p = run(host, "--cycles", 50, extracted["RobotArmPlant"], 0.01, 1e-3)
    assert p.returncode == 0, f"exit {p.returncode}\n{p.stdout[-2000:]}\n{p.stderr[-4000:]}"
    assert "50 cycles of dlopen/instantiate/run/free/dlclose of RobotArmPlant" in p.stdout


def test_all_six_fmus_and_a_second_instance_in_one_process(host, extracted):
    """The paper loop (inputs fed by name) with the three other controllers alongside, plus a second plant
    instance whose outputs must equal the first's at every step."""
    p = run(host, "--loop", 0.05, 1e-4, *(extracted[n] for n in ALL), "--twice")
    assert p.returncode == 0, f"exit {p.returncode}\n{p.stdout}\n{p.stderr}"
    lines = p.stdout.strip().splitlines()
    assert len(lines) == 7, lines
    assert lines[0].split(":", 1)[1].split(",", 1)[1] == lines[6].split(":", 1)[1].split(",", 1)[1]


def test_a_python_host_that_finalizes_its_interpreter_gets_errors_not_a_crash(host, extracted):
    """The host runs Python itself (the FMU uses that interpreter), then finalizes it: later FMI calls
    return fmi2Error without touching Python, and fmi2FreeInstance is clean."""
    import sysconfig
    lib = os.path.join(sysconfig.get_config_var("LIBDIR"), sysconfig.get_config_var("INSTSONAME"))
    if not os.path.isfile(lib):
        pytest.skip("this Python has no shared libpython")
    p = run(host, "--after-finalize", lib, extracted["ReferenceTrajectory"],
            env=plain_env(PYTHONHOME=sys.base_prefix))
    assert p.returncode == 0, f"exit {p.returncode}\n{p.stdout}\n{p.stderr}"
    assert "after finalization: fmi2DoStep 3, fmi2GetReal 3, fmi2FreeInstance returned" in p.stdout
