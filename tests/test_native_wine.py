"""The win64 native FMUs, really run: a Windows build of the C host (tests/c_host/fmi2_loop_host.c) under
Wine against the linux64 build of the same host and FMUs: every output bit equal, for each controller's
DefaultExperiment and for the paper loop of each controller with the plant and the reference (a short
horizon in the default run: every FMU's inputs move; the paper's 10 s with -m slow). And the compiled
models of tests/test_native_compiler.py (DC motor pair, README pair, constructs model): the very cases of
their linux64 differential (tests/differential.py) replayed on the win64 FMU under Wine
(tests/native/replay_host.c) give the Python FMU's statuses, output bits and messages, with the
differential's floors on what the cases reached.

The win64 binaries compute sin, cos, exp and pow with fmikit/native/libm (glibc's code, the variant
glibc picks on this CPU), where linux64 calls glibc itself; with MinGW-w64's libm they differed in the
last bit on 2-10 % of the calls (docs/NATIVE.md, "win64").
"""
import subprocess
from pathlib import Path

import numpy as np
import pytest

import conftest

pytestmark = pytest.mark.interop

HERE = Path(__file__).resolve().parent
HOST = HERE / "c_host" / "fmi2_loop_host.c"
MODELS = ("RobotArmPlant", "ReferenceTrajectory", "ProposedANFTSMC", "ANFTSMC16", "FNTSMC17", "SFSMC21")
CONTROLLERS = MODELS[2:]
#: the paper loop's connections, feedthrough-free outputs first (the master's dependency ordering)
LOOP = ([f"plant.{v}=controller.{v}" for v in ("q1", "q2", "dq1", "dq2")]
        + [f"reference.{v}=controller.{v}" for v in ("qd1", "qd2", "dqd1", "dqd2", "ddqd1", "ddqd2")]
        + ["controller.tau1=plant.tau1", "controller.tau2=plant.tau2"])


@pytest.fixture(scope="module")
def wine():
    return conftest.wine()


@pytest.fixture(scope="module")
def hosts(tmp_path_factory):
    """{"linux64": path, "win64": path} of the host built with zig for both targets."""
    from fmikit.native.cs.build import fmi_headers
    d = tmp_path_factory.mktemp("loop_host")
    out = {}
    for platform, target, name in (("linux64", "x86_64-linux-gnu", "host"), ("win64", "x86_64-windows-gnu", "host.exe")):
        exe = d / name
        cmd = conftest.zig_cc(target) + ["-std=c99", "-Wall", "-Wextra", "-Werror", "-Wno-unused-parameter",
                          f"-I{fmi_headers()}", "-o", str(exe), str(HOST), "-lm"]
        if platform == "linux64":
            cmd.append("-ldl")
        r = subprocess.run(cmd, capture_output=True, text=True, cwd=d)   # not the project: see cs/build.py _run
        assert r.returncode == 0, r.stderr
        out[platform] = exe
    return out


@pytest.fixture(scope="module")
def dirs(native_fmus, tmp_path_factory):
    import zipfile
    root = tmp_path_factory.mktemp("native_fmus")
    out = {}
    for name in MODELS:
        d = root / name
        with zipfile.ZipFile(native_fmus[name]) as z:
            z.extractall(d)
        out[name] = d
    return out


_RUNS = {}


def _run(hosts, wine, platform, instances, args=(), trace=False):
    """(summary line, rows or None); each distinct run once per session (the results are deterministic)."""
    key = (str(hosts[platform]), platform, tuple((n, str(d)) for n, d in instances), tuple(args), trace)
    if key not in _RUNS:
        _RUNS[key] = _run_host(hosts, wine, platform, instances, args, trace)
    return _RUNS[key]


def _run_host(hosts, wine, platform, instances, args, trace):
    exe = hosts[platform]
    prefix = "Z:" if platform == "win64" else ""
    cmd = ([wine] if platform == "win64" else []) + [str(exe)] + (["-trace"] if trace else [])
    cmd += [f"{name}={prefix}{d}" for name, d in instances] + list(args)
    env = conftest.wine_env()
    if platform == "linux64":
        env = {"PATH": "/usr/bin:/bin"}          # no Python, nothing but libc/libm
    r = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=600)
    assert r.returncode == 0, f"{platform}: exit {r.returncode}\n{r.stdout[-2000:]}\n{r.stderr[-2000:]}"
    lines = r.stdout.splitlines()
    summary = [ln for ln in lines if ln.startswith("outputs ")][0]
    rows = None
    if trace:
        bits = [ln.split()[1:] for ln in lines if ln[:1].isdigit()]
        rows = np.array([[int(x, 16) for x in row] for row in bits], dtype=np.uint64).view(np.float64)
    return summary, rows


def _both(hosts, wine, instances, args=(), trace=False):
    return (_run(hosts, wine, "linux64", instances, args, trace), _run(hosts, wine, "win64", instances, args, trace))


@pytest.mark.parametrize("name", CONTROLLERS)
def test_controller_default_experiment_is_bit_identical_under_wine(hosts, wine, dirs, name):
    """100 000 steps of 1e-4 s, inputs at their start values: the same FNV-1a of every output bit."""
    (lin, _), (win, _) = _both(hosts, wine, [("fmu", dirs[name])])
    assert lin.startswith("outputs ") and " steps 100000 " in lin
    assert lin == win


@pytest.mark.parametrize("name", ["RobotArmPlant", "ReferenceTrajectory"])
def test_plant_and_reference_default_experiment_bit_identical_under_wine(hosts, wine, dirs, name):
    """Every output at every one of the 100 001 points of the DefaultExperiment, bit for bit."""
    (lin, a), (win, b) = _both(hosts, wine, [("fmu", dirs[name])], trace=True)
    assert a.shape == b.shape and a.shape[0] == 100001
    assert a.tobytes() == b.tobytes()
    assert lin == win


def _loop_instances(dirs, key="ProposedANFTSMC"):
    return [("plant", dirs["RobotArmPlant"]), ("reference", dirs["ReferenceTrajectory"]), ("controller", dirs[key])]


def test_linux64_host_loop_equals_the_master_bit_for_bit(hosts, wine, dirs, native_fmus):
    """The host's paper loop (1 s at 5e-5 s) records exactly what fmikit.master records on the same FMUs."""
    from cosim import study
    from fmikit.master import Simulation
    _, rows = _run(hosts, wine, "linux64", _loop_instances(dirs), LOOP + ["1.0", "5e-5"], trace=True)
    system = study.make_system(study.fmu_paths("proposed", native_fmus["RobotArmPlant"].parent))
    res = Simulation(system, 5e-5, 1.0, record=system.real_outputs()).run()
    assert rows.shape == res.data.shape == (20001, 18)
    assert rows.tobytes() == np.ascontiguousarray(res.data).tobytes()


#: the default run: every controller's loop over a short horizon (the proposed law's over 1 s), so that each
#: of the six FMUs runs under Wine with inputs that move; -m slow repeats each over the paper's 10 s
LOOP_RUNS = [("ProposedANFTSMC", 1.0), ("ANFTSMC16", 0.2), ("FNTSMC17", 0.2), ("SFSMC21", 0.2)] + [
    pytest.param(c, 10.0, marks=pytest.mark.slow) for c in CONTROLLERS]


@pytest.mark.parametrize("controller, stop", LOOP_RUNS)
def test_paper_loop_bit_identical_under_wine(hosts, wine, dirs, controller, stop):
    """The paper loop at 5e-5 s: every recorded output (joint state, reference, torque, diagnostics,
    estimates) at every step equal on win64 and linux64, and every FMU's outputs move (the plant's and
    the controller's inputs are the loop's signals)."""
    (lin, a), (win, b) = _both(hosts, wine, _loop_instances(dirs, controller), LOOP + [repr(stop), "5e-5"], trace=True)
    assert a.shape == b.shape and a.shape[0] == round(stop / 5e-5) + 1
    assert np.isfinite(a).all()
    assert a.tobytes() == b.tobytes()
    assert lin == win
    columns = _loop_columns(dirs, controller)
    assert len(columns) == a.shape[1]
    moving = {name.split(".")[0] for k, name in enumerate(columns) if np.ptp(a[:, k]) > 0}
    assert moving == {"plant", "reference", "controller"}, moving


def _loop_columns(dirs, controller):
    """The names of the loop host's recorded columns: every output of each instance, in its description's
    order."""
    from fmpy import read_model_description
    return [f"{inst}.{v.name}" for inst, d in _loop_instances(dirs, controller)
            for v in read_model_description(str(d / "modelDescription.xml")).modelVariables if v.causality == "output"]


# --- the compiled models' differential cases on win64 --------------------------------------------------

REPLAY = HERE / "native" / "replay_host.c"
#: compiled models (tests/test_native_compiler.py) whose win64 FMU replays the differential cases
COMPILED = ("DCMotor", "PISpeedController", "CompilerConstructs", "Room", "Thermostat")
#: every case of the linux64 differential's default run
WINE_CASES = 200


@pytest.fixture(scope="module")
def replay_host(tmp_path_factory):
    from fmikit.native.cs.build import fmi_headers
    exe = tmp_path_factory.mktemp("replay_host") / "replay_host.exe"
    # the suite's zig flags and a folder outside the project: the C runtime the FMUs were linked with
    # (another flag set or the project folder would build MinGW-w64 again, minutes)
    r = subprocess.run(conftest.zig_cc(conftest.WIN64_TARGET) + ["-std=c99", "-Wall", "-Wextra", "-Werror",
                                   f"-I{fmi_headers()}", "-o", str(exe), str(REPLAY)], capture_output=True, text=True,
                       cwd=exe.parent)
    assert r.returncode == 0, r.stderr
    return exe


@pytest.fixture(scope="module")
def compiled_win64(tmp_path_factory):
    """Model identifier -> (Python FMU Library, extracted win64 compiled FMU, spec) of the compiled models."""
    import zipfile
    from fmikit.conformance import Library
    from test_native_compiler import compiled_builds
    out = tmp_path_factory.mktemp("compiled_win64_x")
    result = {}
    for _name, (py, nat, spec) in compiled_builds(tmp_path_factory, "compiled_win64", ("win64",)).items():
        d = out / "x" / spec.model_identifier
        with zipfile.ZipFile(nat) as z:
            z.extractall(d)
        result[spec.model_identifier] = (Library(py), d, spec)
    return result


def _hex(x):
    import struct
    return struct.pack("<d", x)[::-1].hex()


def _script(lib, spec, cases):
    """The replay host's script of ``cases``: the calls of differential.run, in order."""
    outs = [lib.vr[n] for n in lib.outputs]
    ins = [lib.vr[i.name] for i in spec.inputs]
    get = f"get {len(outs)} " + " ".join(map(str, outs))
    lines = []
    for k, (params, ops) in enumerate(cases):
        overrides = dict(params)
        lines += [f"case wine{k}",
                  f"init {len(overrides)} " + " ".join(f"{lib.vr[n]} {_hex(x)}" for n, x in overrides.items())]
        for op, inputs, h in ops:
            if op in ("save", "restore"):
                lines.append(op)
                continue
            if ins:
                lines.append(f"set {len(ins)} " + " ".join(f"{v} {_hex(x)}" for v, x in zip(ins, inputs)))
            lines.append(get)
            if op == "step":
                lines.append(f"step {_hex(h)}")
        lines += [get, "end"]
    return "\n".join(lines) + "\n"


def _parse(text):
    """[(trace, messages)] per case from the host's output, as differential.run returns them."""
    import struct
    from differential import bits
    results, trace, messages = [], None, None
    for line in text.splitlines():
        kind, _, rest = line.partition(" ")
        if kind == "instantiated":
            trace, messages = [], []
        elif kind == "msg":
            if messages is not None:
                messages.append(rest.partition(" ")[2].replace("\\n", "\n").replace("\\\\", "\\"))
        elif kind == "end":
            gets = [i for i, x in enumerate(trace) if x[0] == "get"]
            trace[gets[-1]] = ("final",) + trace[gets[-1]][1:]          # the last get is run()'s "final"
            results.append((trace, [m.replace(f"wine{len(results)}", "INST") for m in messages]))
            trace = messages = None
        elif kind == "get":
            st, *values = rest.split()
            x = [struct.unpack("<d", bytes.fromhex(v)[::-1])[0] for v in values]
            trace.append(("get", int(st), bits(x) if int(st) == 0 else None))
        else:
            trace.append((kind, int(rest)))
    return results


@pytest.mark.parametrize("model", COMPILED)
def test_compiled_fmu_cases_bit_identical_under_wine(request, wine, replay_host, compiled_win64, model):
    """The linux64 differential's very cases of each compiled model (differential.cases: parameters,
    inputs, step sizes, FMU state save/restore, errors): the win64 FMU under Wine gives the Python FMU's
    statuses, output bits (NaN payloads too) and messages, call by call; the cases reach the
    differential's floors here too."""
    import differential
    py, d, spec = compiled_win64[model]
    cases = differential.cases(model, spec, WINE_CASES)
    dll = d / "binaries" / "win64" / f"{spec.model_identifier}.dll"
    from fmpy import read_model_description
    guid = read_model_description(str(d / "modelDescription.xml")).guid
    r = subprocess.run([wine, str(replay_host), f"Z:{dll}", guid, "file:///Z:" + (d / "resources").as_posix()],
                       input=_script(py, spec, cases), capture_output=True, text=True, timeout=600,
                       env=conftest.wine_env())
    assert r.returncode == 0, r.stderr[-2000:]
    got = _parse(r.stdout)
    assert len(got) == len(cases)
    outcomes = differential.Outcomes(f"{model} (win64 under Wine)")
    for c, result in zip(cases, got):
        expected = differential.run(py, spec, *c, "py")
        differential.assert_same(expected, result, c)
        outcomes.add(result[0])
    outcomes.check(request)


EVERY_TYPE_HOST = HERE / "native" / "every_type_host.c"


@pytest.fixture(scope="module")
def every_type(tmp_path_factory):
    """{platform: (host, binary, token)}: tests/native/every_type_host.c and the native FMI 3.0 FMU of
    tests/every_type_model.py, for linux64 and win64."""
    import zipfile
    from fmikit.native.cs.build import build_compiled_fmu, fmi_headers
    from fmpy import read_model_description
    import every_type_model
    d = tmp_path_factory.mktemp("every_type_host")
    fmu = build_compiled_fmu(every_type_model.SPEC, d / "EveryType.fmu", platforms=("linux64", "win64"), fmi_version=3)
    with zipfile.ZipFile(fmu) as z:
        z.extractall(d / "x")
    token = read_model_description(str(fmu)).instantiationToken
    out = {}
    for platform, target, name, lib in (("linux64", conftest.LINUX_TARGET, "host", "x86_64-linux/EveryType.so"),
                                        ("win64", conftest.WIN64_TARGET, "host.exe", "x86_64-windows/EveryType.dll")):
        exe = d / name
        cmd = conftest.zig_cc(target) + ["-std=c99", "-Wall", "-Wextra", "-Werror", f"-I{fmi_headers()}", "-o",
                                         str(exe), str(EVERY_TYPE_HOST)] + (["-ldl"] if platform == "linux64" else [])
        r = subprocess.run(cmd, capture_output=True, text=True, cwd=d)
        assert r.returncode == 0, r.stderr
        out[platform] = (exe, d / "x" / "binaries" / lib, token)
    return out


def test_every_fmi3_type_of_a_native_fmu_is_the_same_under_wine(every_type, wine):
    """Every FMI 3.0 type at its edges, the messages that print them, a step and the FMU state through its
    bytes: the win64 binary under Wine prints what the linux64 one prints, line by line (its C runtime
    formats a 64-bit integer as glibc does)."""
    said = {}
    for platform, (exe, binary, token) in every_type.items():
        prefix, cmd = ("Z:", [wine]) if platform == "win64" else ("", [])
        r = subprocess.run(cmd + [str(exe), prefix + str(binary), token], capture_output=True, text=True, timeout=600,
                           env=conftest.wine_env() if platform == "win64" else {"PATH": "/usr/bin:/bin"})
        assert r.returncode == 0, f"{platform}: {r.stdout[-2000:]}{r.stderr[-2000:]}"
        said[platform] = r.stdout.splitlines()
    assert said["win64"] == said["linux64"]
    lines = said["linux64"]
    assert lines[-1] == "end" and len(lines) > 90
    # y_u64 = (2^63 - 1) // 2 + (2^63 - 1) // 4, y_i64 = -2^63 // 2 - (-2^63) // 4 (and y_e = 3), exact
    assert "get u64 0 6917529027641081854" in lines and "get i64 0 -2305843009213693952 3" in lines
    assert "get bin 0 256 " + bytes(range(256)).hex() in lines
    refusals = [ln for ln in lines if ln.startswith("msg 3 ")]
    assert [ln.split(": ", 2)[2][:60] for ln in refusals] == [
        "input u_i8 = 101 is outside the allowed range [-100, 100]; t",
        "input u_u64 = 18446744073709551615 is outside the allowed ra",
        "parameter p_u64 = 18446744073709551615 is outside the allowe",
        "parameter p_u32 is fixed: it cannot change after initializat",
        "input u_f32 = 3.0000000054977558e+38 is outside the allowed ",
        "input u_bin: a value of 257 bytes is longer than a Binary va"]
    assert refusals[1].endswith("[0, 9223372036854775807]; the previous value 9223372036854775807 is kept")
    assert refusals[5].endswith(f"the previous value {bytes(range(256))!r} is kept")
