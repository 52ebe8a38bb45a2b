"""A non-Python host: tests/c_host/fmi2_host.c, compiled with the system compiler, runs the
DefaultExperiment of every FMU with the environment the README prescribes for Simulink/Dymola
(libpython preloaded, the matching python3 first on PATH)."""
import os
import shutil
import subprocess
import sys
import sysconfig
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
SOURCE = HERE / "c_host" / "fmi2_host.c"


def libpython():
    # exactly the README's command: python -c 'import sysconfig,os;print(os.path.join(...))'
    return os.path.join(sysconfig.get_config_var("LIBDIR"), sysconfig.get_config_var("LDLIBRARY"))


def host_env():
    env = dict(os.environ)
    env["LD_PRELOAD"] = libpython()
    env["PATH"] = os.path.dirname(sys.executable) + os.pathsep + env.get("PATH", "")
    env.pop("PYTHONPATH", None)          # the FMUs need no third-party package
    return env


@pytest.fixture(scope="module")
def host(tmp_path_factory):
    import fmpy
    cc = shutil.which("cc") or shutil.which("gcc")
    if cc is None:
        pytest.skip("no C compiler")
    exe = tmp_path_factory.mktemp("c_host") / "fmi2_host"
    headers = Path(fmpy.__file__).parent / "c-code"
    subprocess.run([cc, "-O2", "-Wall", "-Werror", f"-I{headers}", "-o", str(exe), str(SOURCE), "-ldl", "-lm"],
                   check=True, capture_output=True, text=True)
    return exe


def test_libpython_exists():
    assert os.path.isfile(libpython()), "this interpreter has no shared libpython: the FMUs need one"


def test_c_host_runs_every_fmu(host, fmus, extract_dir):
    dirs = {name: extract_dir(path) for name, path in fmus.items()}
    env = host_env()

    def run(name):
        return name, subprocess.run([str(host), dirs[name]], env=env, capture_output=True, text=True, timeout=300)

    with ThreadPoolExecutor(max_workers=len(dirs)) as pool:
        results = dict(pool.map(run, sorted(dirs)))
    for name, p in results.items():
        assert p.returncode == 0, f"{name}: exit {p.returncode}\n{p.stdout}\n{p.stderr}"
        assert p.stdout.startswith(f"{name} (FMI 2.0): 100000 steps of 0.0001 s to t = 10 s"), p.stdout


def test_c_host_reports_a_missing_python(host, fmus, extract_dir):
    """Without libpython preloaded, fmi2Instantiate fails cleanly (non-zero exit, no crash)."""
    d = extract_dir(fmus["ReferenceTrajectory"])
    env = {k: v for k, v in host_env().items() if k != "LD_PRELOAD"}
    p = subprocess.run([str(host), d, "0.01"], env=env, capture_output=True, text=True, timeout=60)
    assert p.returncode == 1, (p.returncode, p.stdout, p.stderr)
