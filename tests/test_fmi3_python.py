"""FMI 3.0 builds of Python and native FMUs (``--fmi 3``; toolkit/fmikit/pyfmu/fmi3_python.c for the
Python ones): for the arm's six FMUs, the DC motor pair (examples/dc_motor) and the README's room and
thermostat, each FMI 3.0 FMU is valid for fmpy and simulates bit for bit like its FMI 2.0 build, with
inputs that move; the Python FMI 3.0 binary enforces the FMI 3.0 state machine, the variable types and
FMU state; and a C host runs Python and native FMI 3.0 FMUs in ``env -i`` with every form of resource
path, a NULL one, and 50 load/unload cycles.
"""
import os
import re
import struct
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi3 import FMU3Slave
from fmpy.validation import validate_fmu

from conftest import fmi_headers, host_runtime, zig_cc
from cosim import build as arm_build
from cosim.fmu_specs import SPECS
from fmikit.builder import BuildError, build_fmu, fmi_versions, fmu_path

ROOT = Path(__file__).resolve().parent.parent
HERE = Path(__file__).resolve().parent

ARM = list(SPECS)
EXAMPLES = {"DCMotor": "examples.dc_motor.motor:SPEC", "PISpeedController": "examples.dc_motor.pi_speed:SPEC"}
README_MODELS = {"Room": "room", "Thermostat": "thermostat"}
MODELS = ARM + list(EXAMPLES) + list(README_MODELS)
KINDS = ("python", "native")


def readme_sources(folder):
    """room.py and thermostat.py written, as the README's guide says, into ``folder``."""
    readme = (ROOT / "README.md").read_text()
    for module in README_MODELS.values():
        m = re.search(rf"Write `{module}\.py`:\s*\n\s*```python\n(.*?)```", readme, re.S)
        assert m, f"the README shows no {module}.py"
        (folder / f"{module}.py").write_text(m.group(1))
    return folder


def cli_build(refs, out, cwd, native=False, fmi=(2, 3)):
    """``python -m fmikit.build REFS --out OUT --fmi 2,3 --platforms host [--native]``, as documented."""
    cmd = [sys.executable, "-m", "fmikit.build", *refs, "--out", str(out), "--fmi", ",".join(map(str, fmi)),
           "--platforms", "host"]
    env = {**os.environ, "PYTHONPATH": str(cwd)}
    p = subprocess.run(cmd + (["--native"] if native else []), cwd=cwd, env=env, capture_output=True, text=True,
                       timeout=600)
    assert p.returncode == 0, p.stdout + p.stderr
    return p.stdout


class Builds:
    """The FMUs of each (kind, model), one per FMI version of ``fmi`` (default (FMI 2.0, FMI 3.0)), linux64
    only, built when first asked for, the way users build them: ``cosim/build.py --fmi 2,3`` for the arm's
    Python FMUs, ``python -m fmikit.build --fmi 2,3 [--native]`` for the rest; the arm's native FMUs are the
    suite's, built by ``cosim/build.py --native --fmi 2,3`` (``native``: the native_fmus and native3_fmus
    fixtures of tests/conftest.py, by FMI version)."""

    def __init__(self, root, native, fmi=(2, 3)):
        self.root, self.native, self.fmi, self.built = root, native, tuple(fmi), {}

    def __getitem__(self, key):
        kind, name = key
        if key not in self.built:
            out = self.root / kind
            if name in SPECS:
                if kind == "python":
                    paths = arm_build.build([name], out, quiet=True, platforms="host", fmi=self.fmi)
                else:
                    paths = [self.native[v][name] for v in self.fmi]
                self.built[key] = tuple(paths)
            else:
                group = EXAMPLES if name in EXAMPLES else README_MODELS
                cwd = ROOT if group is EXAMPLES else readme_sources(self.root)
                refs = [f"{group[n]}:SPEC" if group is README_MODELS else group[n] for n in group]
                stdout = cli_build(refs, out, cwd, native=kind == "native", fmi=self.fmi)
                for n in group:
                    paths = tuple(fmu_path(out, n, v) for v in self.fmi)
                    assert all(f"built {p}" in stdout for p in paths), stdout
                    self.built[(kind, n)] = paths
        return self.built[key]


@pytest.fixture(scope="module")
def builds(tmp_path_factory, native_fmus, native3_fmus):
    return Builds(tmp_path_factory.mktemp("fmi3_python"), {2: native_fmus, 3: native3_fmus})


# ------------------------------------------------------------------------------------------------
# the builds: names, validity, bits

def test_fmi_versions_and_output_names():
    assert fmi_versions("2") == (2,) and fmi_versions("3") == (3,) and fmi_versions("2,3") == (2, 3)
    for bad in ("4", "", "2,x", "1"):
        with pytest.raises(BuildError, match="expected 2, 3 or 2,3"):
            fmi_versions(bad)
    assert fmu_path("out", "Room", 2) == Path("out/Room.fmu")
    assert fmu_path("out", "Room", 3) == Path("out/fmi3/Room.fmu")


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("name", MODELS)
def test_fmpy_validates_the_fmi3_build_with_no_problem(builds, kind, name):
    fmu2, fmu3 = builds[kind, name]
    assert validate_fmu(str(fmu3)) == []
    md = read_model_description(str(fmu3))
    assert md.fmiVersion == "3.0" and md.coSimulation.modelIdentifier == name
    with zipfile.ZipFile(fmu3) as z:
        binaries = {n.split("/")[1] for n in z.namelist() if n.startswith("binaries/") and n.count("/") >= 2}
    assert "x86_64-linux" in binaries and "linux64" not in binaries, binaries
    # the FMI 3.0 build has the FMI 2.0 build's variables, value references and causalities (the native
    # plant's Model Exchange derivatives included), and time after them
    md2 = read_model_description(str(fmu2))
    v2 = [(v.name, v.valueReference, v.causality) for v in md2.modelVariables]
    v3 = [(v.name, v.valueReference, v.causality) for v in md.modelVariables]
    assert v3 == v2 + [("time", len(v2), "independent")]


def _inputs(md, stop, seed=11):
    """A piecewise-linear signal on every Float64 input (fixed seed) over [0, stop], inside its bounds:
    the start value moved by up to 3 % (or by up to 2 units near 0)."""
    ins = [v for v in md.modelVariables if v.causality == "input"]
    if not ins:
        return None
    assert all(v.type in ("Real", "Float64") for v in ins)
    rng = np.random.default_rng(seed)
    t = np.linspace(0.0, stop, 11)
    data = np.zeros(len(t), dtype=[("time", float)] + [(v.name, float) for v in ins])
    data["time"] = t
    for v in ins:
        start = float(v.start or 0.0)
        spread = 2.0 if abs(start) < 50.0 else 0.03 * abs(start)
        x = start + rng.uniform(-1.0, 1.0, len(t)) * spread
        lo = float(v.min) if v.min is not None else -np.inf
        hi = float(v.max) if v.max is not None else np.inf
        data[v.name] = np.clip(x, lo, hi)
    return data


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("name", MODELS)
def test_simulate_fmu_of_the_fmi3_build_equals_the_fmi2_build_bit_for_bit(builds, kind, name):
    fmu2, fmu3 = builds[kind, name]
    md = read_model_description(str(fmu2))
    step = float(md.defaultExperiment.stepSize)
    stop = 200 * step
    inp = _inputs(md, stop)
    r2 = simulate_fmu(str(fmu2), stop_time=stop, output_interval=step, input=inp)
    r3 = simulate_fmu(str(fmu3), stop_time=stop, output_interval=step, input=inp)
    assert r2.dtype.names == r3.dtype.names and len(r2) == len(r3) == 201
    moved = 0
    for column in r2.dtype.names:
        assert r2[column].tobytes() == r3[column].tobytes(), column
        moved += column != "time" and np.ptp(r2[column]) > 0
    assert moved    # the outputs do change: the equality is not that of constants


# ------------------------------------------------------------------------------------------------
# the Python FMI 3.0 binary under fmpy's FMU3Slave

@pytest.fixture(scope="module")
def typed3(tmp_path_factory):
    """The FMI 3.0 Python FMU of the every-type test model (tests/typed_fmu.py)."""
    return build_fmu("typed_fmu:SPEC", tmp_path_factory.mktemp("typed3"), fmi_version=3, runtime=host_runtime(3))


class Host:
    """An FMU3Slave of an FMU with the log messages it received."""

    def __init__(self, fmu, folder, name="inst", token=None, **instantiate):
        self.md = read_model_description(str(fmu))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.dir = extract(str(fmu), unzipdir=str(folder))
        self.slave = FMU3Slave(guid=token or self.md.guid, unzipDirectory=self.dir,
                               modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=name)
        self.messages = []
        self.slave.instantiate(logMessage=self._log, **instantiate)

    def _log(self, env, status, category, message):
        self.messages.append((status, message.decode()))

    def fails(self, call, *args):
        """Call ``call``: it must fail with fmi3Error and log at least one message; returns the last."""
        before = len(self.messages)
        with pytest.raises(FMICallException) as e:
            call(*args)
        assert e.value.status == 3
        assert len(self.messages) > before and self.messages[-1][0] == 3, self.messages[before:]
        return self.messages[-1][1]

    def initialized(self, **parameters):
        for k, v in parameters.items():
            self.slave.setFloat64([self.vr[k]], [v])
        self.slave.enterInitializationMode(startTime=0.0)
        self.slave.exitInitializationMode()
        return self

    def get(self, *names):
        return self.slave.getFloat64([self.vr[n] for n in names])

    def close(self):
        self.slave.freeInstance()


@pytest.fixture
def plant(builds, tmp_path):
    h = Host(builds["python", "RobotArmPlant"][1], tmp_path / "x", name="arm")
    yield h
    h.close()


@pytest.fixture
def typed(typed3, tmp_path):
    h = Host(typed3, tmp_path / "t", name="typed")
    yield h
    h.close()


def test_calls_outside_the_state_machine_are_errors_that_name_the_call_and_the_state(plant):
    s = plant.slave
    msg = plant.fails(s.doStep, 0.0, 1e-3)
    assert msg == "arm: fmi3DoStep: not allowed in state Instantiated (FMI 3.0 co-simulation state machine)"
    assert "fmi3ExitInitializationMode: not allowed in state Instantiated" in plant.fails(s.exitInitializationMode)
    assert "fmi3Terminate: not allowed in state Instantiated" in plant.fails(s.terminate)
    assert "fmi3GetFloat64: not allowed in state Instantiated" in plant.fails(plant.get, "q1")
    s.enterInitializationMode(startTime=0.0)
    assert "fmi3EnterInitializationMode: not allowed in state Initialization Mode" in \
        plant.fails(s.enterInitializationMode)
    assert "fmi3DoStep: not allowed in state Initialization Mode" in plant.fails(s.doStep, 0.0, 1e-3)
    s.exitInitializationMode()
    s.doStep(0.0, 1e-3)
    assert "hasEventMode is false" in plant.fails(s.enterEventMode)
    assert "fmi3UpdateDiscreteStates: not available" in plant.fails(s.updateDiscreteStates)
    s.terminate()
    assert "fmi3DoStep: not allowed in state Terminated" in plant.fails(s.doStep, 1e-3, 1e-3)
    assert "fmi3SetFloat64: not allowed in state Terminated" in plant.fails(s.setFloat64, [plant.vr["tau1"]], [1.0])
    assert plant.get("time") == [1e-3]     # values stay readable after fmi3Terminate
    s.reset()                              # and a reset starts over
    assert "fmi3DoStep: not allowed in state Instantiated" in plant.fails(s.doStep, 0.0, 1e-3)
    plant.initialized()
    s.doStep(0.0, 1e-3)


def test_bad_values_name_the_fmi3_call_and_a_model_failure_latches_until_reset(plant):
    s = plant.slave
    plant.initialized()
    q1 = plant.get("q1")
    msg = plant.fails(s.setFloat64, [plant.vr["tau1"]], [float("nan")])
    assert msg.startswith("arm: fmi3SetFloat64: input tau1 = nan")
    assert "the previous value 0.0 is kept" in msg and "fmi2" not in msg
    assert "arm: fmi3SetFloat64: parameter l1 is fixed" in plant.fails(s.setFloat64, [plant.vr["l1"]], [2.0])
    assert "only fmi3DoStep advances it" in plant.fails(s.setFloat64, [plant.vr["time"]], [2.0])
    assert "unknown value reference 999" in plant.fails(s.getFloat64, [999])
    assert "variable q1 (value reference" in plant.fails(s.getInt32, [plant.vr["q1"]])
    assert "every variable of this FMU is a scalar" in plant.fails(s.getFloat64, [plant.vr["q1"]], 2)
    msg = plant.fails(s.doStep, 0.0, -1.0)
    assert "arm: fmi3DoStep: communication step -1.0 s" in msg and "fmi2" not in msg
    s.reset()
    plant.initialized()
    assert plant.get("q1") == q1


def test_a_parameter_outside_its_bounds_fails_initialization_until_reset(plant):
    s = plant.slave
    s.setFloat64([plant.vr["l1"]], [-1.0])
    s.enterInitializationMode(startTime=0.0)
    msg = plant.fails(s.exitInitializationMode)
    assert msg == "arm: fmi3ExitInitializationMode: l1 = -1.0 m is outside the allowed range (0.0, +inf)"
    # the failure latched: a step (in a state it is not allowed in) and reads are refused with its reason
    assert plant.fails(s.doStep, 0.0, 1e-3) == (
        f"arm: fmi3DoStep: refused: the instance stopped after an error ({msg}); call fmi3Reset or fmi3FreeInstance")
    msg = plant.fails(plant.get, "q1")
    assert msg.startswith("arm: fmi3GetFloat64: refused: the instance stopped after an error (arm: "
                          "fmi3ExitInitializationMode: l1 = -1.0 m") and "call fmi3Reset or fmi3FreeInstance" in msg
    s.reset()
    plant.initialized(l1=1.5)
    assert plant.get("l1") == [1.5]


def test_every_type_through_its_fmi3_call_and_enumerations_as_int64(typed):
    s, vr = typed.slave, typed.vr
    s.setInt32([vr["count_in"]], [7])
    s.setBoolean([vr["switch"]], [True])
    s.setString([vr["tag"]], ["b"])
    s.setInt64([vr["gear_in"]], [2])
    typed.initialized()
    assert s.getInt32([vr["count_out"], vr["n_max"]]) == [7, 5]
    assert s.getBoolean([vr["switch_out"]]) == [True]
    assert s.getString([vr["tag_out"]]) == ["typed:b"]
    assert s.getInt64([vr["gear_out"]]) == [2]
    s.doStep(0.0, 0.1)
    assert s.getInt32([vr["count_out"], vr["steps"]]) == [8, 1]
    # an Enumeration is an Int64 in FMI 3.0, an Integer an Int32: the other call is refused by name
    assert "variable gear_out (value reference" in typed.fails(s.getInt32, [vr["gear_out"]])
    assert "is an Enumeration" in typed.messages[-1][1]
    msg = typed.fails(s.getInt64, [vr["count_out"]])
    assert msg == f"typed: fmi3GetInt64: variable count_out (value reference {vr['count_out']}) is an Int32, not an Int64"
    assert "is a Float64 (the independent variable), not a Boolean" in typed.fails(s.getBoolean, [vr["time"]])
    # a type no variable of this FMU has: each reference refused with what it is instead, as the native FMU
    assert typed.fails(s.getUInt8, [vr["y"]]) == (f"typed: fmi3GetUInt8: variable y (value reference {vr['y']}) is a "
                                                   "Float64, not a UInt8")
    msg = typed.fails(s.setInt32, [vr["count_in"]], [5000])
    assert msg.startswith("typed: fmi3SetInt32: input count_in = 5000") and "fmi2" not in msg
    msg = typed.fails(s.setInt64, [vr["gear_in"]], [9])
    assert msg.startswith("typed: fmi3SetInt64: input gear_in") and "fmi2" not in msg
    assert typed.get("time") == [0.1]


def test_fmu_state_restores_and_serializes_and_foreign_bytes_leave_the_instance_unchanged(typed, tmp_path):
    s, vr = typed.slave, typed.vr
    typed.initialized()
    s.setFloat64([vr["u"]], [1.5])
    s.doStep(0.0, 0.1)
    state = s.getFMUState()
    s.doStep(0.1, 0.1)
    after = typed.get("y", "time")
    s.setFMUState(state)
    assert typed.get("time") == [0.1]
    s.doStep(0.1, 0.1)
    assert typed.get("y", "time") == after
    data = s.serializeFMUState(state)
    s.freeFMUState(state)
    # the serialized state restores after a reset and a new initialization
    restored = s.deserializeFMUState(data)
    s.reset()
    typed.initialized()
    s.setFMUState(restored)
    s.doStep(0.1, 0.1)
    assert typed.get("y", "time") == after
    before = typed.get("y", "time")
    bad = s.deserializeFMUState(b"not a state")
    msg = typed.fails(s.setFMUState, bad)
    assert "typed: fmi3SetFMUState: the serialized state could not be decoded" in msg and "fmi2" not in msg
    assert typed.get("y", "time") == before


def test_instantiation_refuses_a_foreign_token_and_event_mode(typed3, tmp_path):
    for token, options, reason in [
            ("{00000000-0000-0000-0000-000000000000}", {}, "does not match the instantiationToken"),
            (None, {"eventModeUsed": True}, "eventModeUsed requested, but this FMU has no event mode"),
            (None, {"requiredIntermediateVariables": [0]}, "provides no intermediate update")]:
        log = []
        md = read_model_description(str(typed3))
        unzip = extract(str(typed3), unzipdir=str(tmp_path / f"y{len(reason)}"))
        slave = FMU3Slave(guid=token or md.guid, unzipDirectory=unzip, modelIdentifier="TypedModel",
                          instanceName="other")
        with pytest.raises(Exception, match="Failed to instantiate"):
            slave.instantiate(logMessage=lambda env, st, cat, msg: log.append(msg.decode()), **options)
        assert log and log[-1].startswith("other: fmi3InstantiateCoSimulation: ") and reason in log[-1], log


# ------------------------------------------------------------------------------------------------
# a C host in env -i: resource paths, NULL, 50 load/unload cycles

@pytest.fixture(scope="module")
def cycle_host(tmp_path_factory):
    exe = tmp_path_factory.mktemp("c_host3") / "fmi3_cycle_host"
    r = subprocess.run(zig_cc() + ["-Wall", "-Werror", f"-I{fmi_headers()}", "-o", str(exe),
                                   str(HERE / "c_host" / "fmi3_cycle_host.c"), "-ldl", "-lm"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return exe


def plain_env():
    return {"HOME": os.environ.get("HOME", "/root"), "PATH": "/usr/bin:/bin"}


@pytest.fixture(scope="module")
def extracted3(builds, tmp_path_factory):
    """The plant's Python and native FMI 3.0 FMUs extracted under a folder with a space and a non-ASCII
    letter in its name: {kind: (folder, binary, token, value references of q1 and time)}."""
    root = tmp_path_factory.mktemp("c host") / "modèles"
    out = {}
    for kind in KINDS:
        fmu = builds[kind, "RobotArmPlant"][1]
        d = root / kind
        with zipfile.ZipFile(fmu) as z:
            z.extractall(d)
        md = read_model_description(str(fmu))
        vr = {v.name: v.valueReference for v in md.modelVariables}
        out[kind] = (d, d / "binaries" / "x86_64-linux" / "RobotArmPlant.so", md.guid, [vr["q1"], vr["time"]])
    return out


def run_host(host, binary, token, resources, cycles, vrs, steps=20, timeout=300):
    args = [host, binary, token, resources, cycles, steps, 1e-3, *vrs]
    return subprocess.run([str(a) for a in args], env=plain_env(), capture_output=True, text=True, timeout=timeout)


@pytest.mark.interop
@pytest.mark.parametrize("kind", KINDS)
def test_a_c_host_in_env_i_takes_every_form_of_resource_path(cycle_host, extracted3, kind):
    d, binary, token, vrs = extracted3[kind]
    res = str(d / "resources")
    assert " " in res and "è" in res
    forms = {"trailing separator": res + os.sep, "no trailing separator": res, "two trailing": res + "//",
             "file URI": (d / "resources").as_uri()}
    lines = {}
    for label, path in forms.items():
        p = run_host(cycle_host, binary, token, path, 1, vrs)
        assert p.returncode == 0, f"{label}: exit {p.returncode}\n{p.stdout}\n{p.stderr}"
        lines[label] = p.stdout
    assert len(set(lines.values())) == 1, lines
    q1, t = (struct.unpack("<d", struct.pack("<Q", int(x, 16)))[0] for x in lines["no trailing separator"].split())
    want = 0.0
    for _ in range(20):
        want += 1e-3
    assert t == want and np.isfinite(q1)


@pytest.mark.interop
@pytest.mark.parametrize("kind", KINDS)
def test_a_null_or_missing_resource_path_is_a_clear_error_not_a_crash(cycle_host, extracted3, kind):
    d, binary, token, vrs = extracted3[kind]
    p = run_host(cycle_host, binary, token, "--null", 1, vrs)
    if kind == "python":
        assert p.returncode == 3, (p.returncode, p.stderr)
        assert "host: fmi3InstantiateCoSimulation: resourcePath is NULL: this FMU needs its resources folder" \
            in p.stderr, p.stderr
        p = run_host(cycle_host, binary, token, str(d / "nowhere"), 1, vrs)
        assert p.returncode == 3 and "does not exist" in p.stderr, p.stderr
        p = run_host(cycle_host, binary, token, "resources/", 1, vrs)
        assert p.returncode == 3 and "is not an absolute path" in p.stderr, p.stderr
    else:
        # the native FMU needs no resources: a NULL path runs it
        assert p.returncode == 0, p.stderr


@pytest.mark.interop
@pytest.mark.parametrize("kind", KINDS)
def test_50_load_run_unload_cycles_in_one_process_give_the_same_bits(cycle_host, extracted3, kind):
    d, binary, token, vrs = extracted3[kind]
    p = run_host(cycle_host, binary, token, str(d / "resources") + os.sep, 50, vrs, steps=10, timeout=600)
    assert p.returncode == 0, f"exit {p.returncode}\n{p.stderr[-3000:]}"
    lines = p.stdout.splitlines()
    assert len(lines) == 50 and len(set(lines)) == 1, lines[:3]


def fmi3_api():
    """The names of every function of fmi3Functions.h."""
    header = (Path(fmi_headers()) / "fmi3Functions.h").read_text()
    api = set(re.findall(r"#define (fmi3\w+)\s+fmi3FullName", header))
    assert len(api) > 70
    return api


def test_the_fmi3_binary_of_every_platform_exports_the_whole_fmi3_api():
    """linux64, win64, aarch64-linux and darwin64 (both slices of the universal file) binaries export each
    function of fmi3Functions.h, and nothing else named fmi*: an importer can bind every function, also
    those of features the FMU lacks."""
    import lief

    from fmikit.pyfmu import PLATFORMS, compiled_binaries
    api = fmi3_api()
    binaries = compiled_binaries(tuple(PLATFORMS), fmi_version=3)
    assert set(binaries) == set(PLATFORMS)
    for plat, data in binaries.items():
        if plat == "darwin64":
            fat = lief.MachO.parse(list(data))
            assert fat.size == 2, plat
            for i in range(fat.size):
                exported = {f.name[1:] for f in fat.at(i).exported_functions if f.name.startswith("_fmi")}
                assert exported == api, (plat, i, sorted(api ^ exported))
            continue
        parsed = lief.parse(list(data))
        if plat == "win64":
            exported = {e.name for e in parsed.get_export().entries}
        else:
            exported = {s.name for s in parsed.exported_symbols}
        assert {e for e in exported if e.startswith("fmi")} == api, plat
