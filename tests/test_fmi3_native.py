"""Native FMI 3.0 Co-Simulation FMUs (toolkit/fmikit/native/cs/fmi3_cs.c) of the arm's C models.

The FMI 3.0 FMU of a model is built from the same C sources and variable table as its FMI 2.0 twin
(``build_native_fmu(..., fmi_version=3)``, its description from fmikit.modeldescription.write; the suite's
fmus/native/fmi3/, as ``cosim/build.py --native --fmi 3`` builds them); for each of the six, fmpy
validates it, it simulates bit for bit like the FMI 2.0 build with inputs that move, and its binaries of
both platforms export the whole FMI 3.0 API. Its FMU3Slave drives the state machine: every call outside
it is fmi3Error with a logged message naming the call and the state.
"""
import math
from pathlib import Path

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi3 import FMU3Slave
from fmpy.validation import validate_fmu

import conftest
from cosim.fmu_specs import SPECS
from fmikit.builder import load_spec
from fmikit.modeldescription import time_value_reference, write
from fmikit.native.cs.build import build_compiled_fmu, build_native_fmu

MODELS = tuple(SPECS)


@pytest.fixture(scope="module")
def cs_plant(tmp_path_factory):
    """The plant's native FMI 3.0 FMU with Co-Simulation only (linux64): its spec's core compiled to C over
    the FMI 3.0 layer, with the spec's FMI 3.0 description (the suite's plant also has Model Exchange,
    tests/test_fmi3_native_me.py)."""
    spec = load_spec(SPECS["RobotArmPlant"])[1]
    return build_compiled_fmu(spec, tmp_path_factory.mktemp("cs_plant") / "RobotArmPlant.fmu",
                              platforms=("linux64",), fmi_version=3)


@pytest.fixture(scope="module")
def fmus(native_fmus, native3_fmus):
    """Model identifier -> (FMI 2.0, FMI 3.0) native FMU of the six arm models, as cosim/build.py --native
    builds them (the suite's fmus/native/ and fmus/native/fmi3/, tests/conftest.py)."""
    return {name: (native_fmus[name], native3_fmus[name]) for name in SPECS}


@pytest.mark.parametrize("name", MODELS)
def test_fmpy_validates_the_native_fmi3_fmu_with_no_problem(fmus, name):
    fmu3 = fmus[name][1]
    assert validate_fmu(str(fmu3)) == []
    md = read_model_description(str(fmu3))
    assert md.fmiVersion == "3.0" and md.coSimulation.modelIdentifier == name


def _inputs(fmu, seed=7):
    """A piecewise-linear signal on every Float64 input (fixed seed), over 2 s."""
    md = read_model_description(str(fmu))
    names = [v.name for v in md.modelVariables if v.causality == "input"]
    rng = np.random.default_rng(seed)
    t = np.linspace(0.0, 0.2, 11)
    rows = [(ti, *rng.uniform(-2.0, 2.0, len(names))) for ti in t]
    return np.array(rows, dtype=[("time", float)] + [(n, float) for n in names])


@pytest.mark.parametrize("name", MODELS)
def test_simulate_fmu_of_the_fmi3_build_equals_the_fmi2_build_bit_for_bit(fmus, name):
    fmu2, fmu3 = fmus[name]
    inp = _inputs(fmu2)
    r2 = simulate_fmu(str(fmu2), stop_time=0.2, output_interval=1e-3, input=inp)
    r3 = simulate_fmu(str(fmu3), stop_time=0.2, output_interval=1e-3, input=inp)
    assert r2.dtype.names == r3.dtype.names and len(r2) == len(r3) == 201
    moved = 0
    for column in r2.dtype.names:
        assert r2[column].tobytes() == r3[column].tobytes(), column
        moved += column != "time" and np.ptp(r2[column]) > 0
    assert moved    # the outputs do change: the equality is not that of constants


@pytest.mark.parametrize("name", MODELS)
def test_the_binary_of_every_platform_exports_the_whole_fmi3_api(fmus, tmp_path, name):
    """The linux64 and win64 binaries (the native FMI 3.0 FMUs' platforms) export each function of
    fmi3Functions.h and nothing else named fmi*: an importer can bind every function."""
    import zipfile

    import lief
    from test_fmi3_python import fmi3_api
    api = fmi3_api()
    with zipfile.ZipFile(fmus[name][1]) as z:
        binaries = {n.split("/")[1]: z.read(n) for n in z.namelist() if n.startswith("binaries/") and not n.endswith("/")}
    assert set(binaries) == {"x86_64-linux", "x86_64-windows"}, sorted(binaries)
    for folder, data in binaries.items():
        parsed = lief.parse(list(data))
        if folder == "x86_64-windows":
            exported = {e.name for e in parsed.get_export().entries}
        else:
            exported = {s.name for s in parsed.exported_symbols}
        assert {e for e in exported if e.startswith("fmi")} == api, (folder, sorted(api ^ exported))


# ------------------------------------------------------------------------------------------------
# the state machine, under fmpy's FMU3Slave

class Host:
    """An FMU3Slave of the plant with the log messages it received."""

    def __init__(self, fmu, tmp_path, **instantiate):
        self.md = read_model_description(str(fmu))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.dir = extract(str(fmu), unzipdir=str(tmp_path / "x"))
        self.slave = FMU3Slave(guid=self.md.guid, unzipDirectory=self.dir,
                               modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName="arm")
        self.messages = []
        self.slave.instantiate(logMessage=self._log, **instantiate)

    def _log(self, env, status, category, message):
        self.messages.append((status, message.decode()))

    def fails(self, call, *args):
        """Call ``call`` on the slave: it must fail with fmi3Error and log one message, returned."""
        before = len(self.messages)
        with pytest.raises(FMICallException) as e:
            call(*args)
        assert e.value.status == 3
        assert len(self.messages) == before + 1 and self.messages[-1][0] == 3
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
def plant(cs_plant, tmp_path):
    h = Host(cs_plant, tmp_path)
    yield h
    h.close()


def test_calls_outside_the_state_machine_are_errors_that_name_the_call_and_the_state(plant):
    s = plant.slave
    msg = plant.fails(s.doStep, 0.0, 1e-3)
    assert msg == "arm: fmi3DoStep: not allowed in state Instantiated (FMI 3.0 co-simulation state machine)"
    assert "fmi3ExitInitializationMode: not allowed in state Instantiated" in plant.fails(s.exitInitializationMode)
    assert "fmi3Terminate: not allowed in state Instantiated" in plant.fails(s.terminate)
    # in Instantiated only start values exist
    assert plant.get("l1") == [1.0]
    assert "q1 has no value before fmi3EnterInitializationMode" in plant.fails(plant.get, "q1")
    s.enterInitializationMode(startTime=0.0)
    assert "fmi3EnterInitializationMode: not allowed in state Initialization Mode" in \
        plant.fails(s.enterInitializationMode)
    assert "fmi3DoStep: not allowed in state Initialization Mode" in plant.fails(s.doStep, 0.0, 1e-3)
    s.exitInitializationMode()
    s.doStep(0.0, 1e-3)
    assert "hasEventMode is false" in plant.fails(s.enterEventMode)
    s.terminate()
    assert "fmi3DoStep: not allowed in state Terminated" in plant.fails(s.doStep, 1e-3, 1e-3)
    assert "fmi3SetFloat64: not allowed in state Terminated" in plant.fails(s.setFloat64, [plant.vr["tau1"]], [1.0])
    assert plant.get("time") == [1e-3]     # values stay readable after fmi3Terminate
    s.reset()                              # and a reset starts over
    plant.initialized()
    s.doStep(0.0, 1e-3)


def test_bad_values_are_errors_with_the_one_message_and_the_instance_keeps_or_latches(plant):
    s = plant.slave
    plant.initialized()
    q1 = plant.get("q1")
    msg = plant.fails(s.setFloat64, [plant.vr["tau1"]], [math.nan])
    assert msg == ("arm: fmi3SetFloat64: input tau1 = nan N.m is outside the allowed range (-inf, +inf); the "
                   "previous value 0.0 is kept")
    assert "parameter l1 is fixed" in plant.fails(s.setFloat64, [plant.vr["l1"]], [2.0])
    assert "variable q1 (causality output) cannot be set" in plant.fails(s.setFloat64, [plant.vr["q1"]], [2.0])
    assert "only fmi3DoStep advances it" in plant.fails(s.setFloat64, [plant.vr["time"]], [2.0])
    assert f"value reference 999 does not exist (0..{plant.vr['time']})" in plant.fails(s.getFloat64, [999])
    assert f"variable q1 (value reference {plant.vr['q1']}) is a Float64, not an Int32" in \
        plant.fails(s.getInt32, [plant.vr["q1"]])
    msg = plant.fails(s.doStep, 0.0, -1.0)
    assert msg == "arm: fmi3DoStep: communication step -1.0 s at t = 0.0 s: the step must be finite and > 0 and the time finite"
    # a refused step is not a failure: the instance goes on (as the Python FMU's, fmikit/slave.py)
    s.doStep(0.0, 1e-3)
    assert plant.get("time") == [1e-3]
    s.reset()
    plant.initialized()
    assert plant.get("q1") == q1


def test_a_parameter_outside_its_bounds_fails_initialization_with_the_one_message(plant):
    s = plant.slave
    s.setFloat64([plant.vr["l1"]], [-1.0])
    s.enterInitializationMode(startTime=0.0)
    msg = plant.fails(s.exitInitializationMode)
    assert msg == "arm: fmi3ExitInitializationMode: l1 = -1.0 m is outside the allowed range (0.0, +inf)"
    s.reset()
    plant.initialized(l1=1.5)
    assert plant.get("l1") == [1.5]


def test_instantiation_refuses_a_foreign_token_and_event_mode(cs_plant, tmp_path):
    fmu = cs_plant
    md = read_model_description(str(fmu))
    unzip = extract(str(fmu), unzipdir=str(tmp_path / "y"))
    log = []
    slave = FMU3Slave(guid="{00000000-0000-0000-0000-000000000000}", unzipDirectory=unzip,
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName="other")
    with pytest.raises(Exception, match="Failed to instantiate"):
        slave.instantiate(logMessage=lambda env, st, cat, msg: log.append(msg.decode()))
    assert "instantiationToken {00000000-0000-0000-0000-000000000000} does not match" in log[-1]
    slave = FMU3Slave(guid=md.guid, unzipDirectory=unzip, modelIdentifier=md.coSimulation.modelIdentifier,
                      instanceName="events")
    with pytest.raises(Exception, match="Failed to instantiate"):
        slave.instantiate(eventModeUsed=True, logMessage=lambda env, st, cat, msg: log.append(msg.decode()))
    assert "hasEventMode is false" in log[-1]


def _run(plant, n, tau=(0.5, -0.25), t0=0.0, h=1e-3):
    s = plant.slave
    s.setFloat64([plant.vr["tau1"], plant.vr["tau2"]], list(tau))
    t = t0
    for _ in range(n):
        s.doStep(t, h)
        t += h
    return plant.get("q1", "q2", "dq1", "dq2", "time")


def test_fmu_state_restores_and_serializes_everything(cs_plant, plant, tmp_path):
    plant.initialized()
    _run(plant, 20)
    state = plant.slave.getFMUState()
    blob = plant.slave.serializeFMUState(state)
    t = plant.get("time")[0]
    ahead = _run(plant, 30, t0=t)
    plant.slave.setFMUState(state)
    assert plant.get("time") == [t]
    assert _run(plant, 30, t0=t) == ahead
    plant.slave.freeFMUState(state)
    # a fresh instance, from the serialized bytes, continues the same way
    other = Host(cs_plant, tmp_path / "other")
    restored = other.slave.deserializeFMUState(blob)
    other.slave.setFMUState(restored)
    assert _run(other, 30, t0=t) == ahead
    # bytes that are not a state of this model are refused, and the instance is unchanged
    bad = bytearray(blob)
    bad[0:8] = b"NOTSTATE"
    assert "not an FMU state of a native fmikit FMI 3.0 FMU" in other.fails(other.slave.deserializeFMUState, bytes(bad))
    assert "has 3 bytes" in other.fails(other.slave.deserializeFMUState, b"abc")
    assert other.get("time") == [ahead[-1]]
    other.close()


def test_time_is_the_independent_variable_after_the_table(plant):
    spec = load_spec(SPECS["RobotArmPlant"])[1]
    assert plant.vr["time"] == time_value_reference(spec) == len(spec.variables)
    plant.initialized()
    assert _run(plant, 3)[-1] == 0.003


# ------------------------------------------------------------------------------------------------
# win64 under Wine: the same bits as linux64

HOST3 = Path(__file__).resolve().parent / "c_host" / "fmi3_host.c"


@pytest.mark.interop
# the plant only: the host drives no input, so a law (here with constant inputs) would give one constant row,
# and the comparison would prove little; the FMI 2.0 natives' Wine tests drive the laws' inputs
@pytest.mark.parametrize("name, steps", [("RobotArmPlant", 20000)])
def test_the_win64_build_under_wine_equals_linux64_bit_for_bit(native3_fmus, tmp_path, name, steps):
    """A C host (tests/c_host/fmi3_host.c) built for both platforms runs the model 2 s at 1e-4 s, inputs
    at their start values: every output bit at every step equal."""
    import subprocess
    import zipfile
    from fmikit.native.cs.build import fmi_headers
    wine = conftest.wine()
    fmu = native3_fmus[name]
    md = read_model_description(str(fmu))
    unzipped = tmp_path / "x"
    zipfile.ZipFile(fmu).extractall(unzipped)
    vrs = [str(v.valueReference) for v in md.modelVariables if v.causality == "output"]
    out = {}
    for platform, target, exe, binary in (
            ("linux64", "x86_64-linux-gnu", "host", f"x86_64-linux/{name}.so"),
            ("win64", "x86_64-windows-gnu", "host.exe", f"x86_64-windows/{name}.dll")):
        cmd = conftest.zig_cc(target) + ["-std=c99", "-Wall", "-Wextra", "-Werror",
                          "-Wno-unused-parameter", f"-I{fmi_headers()}", "-o", str(tmp_path / exe), str(HOST3)]
        r = subprocess.run(cmd + (["-ldl"] if platform == "linux64" else []), capture_output=True, text=True,
                           cwd=tmp_path)                 # not the project folder: see fmikit/native/cs/build.py _run
        assert r.returncode == 0, r.stderr
        run = [str(tmp_path / exe), str(unzipped / "binaries" / binary), md.guid, str(steps), "1e-4", *vrs]
        if platform == "win64":
            run = [wine] + run[:1] + ["Z:" + run[1]] + run[2:]
            env = conftest.wine_env()
        else:
            env = {"PATH": "/usr/bin:/bin"}           # nothing but libc and libm
        r = subprocess.run(run, capture_output=True, text=True, env=env, timeout=600)
        assert r.returncode == 0, f"{platform}: {r.stderr[-2000:]}"
        out[platform] = r.stdout
    rows = out["linux64"].splitlines()
    assert len(rows) == steps and len(set(rows)) > steps // 2     # the outputs move
    assert out["win64"] == out["linux64"]


def test_start_values_set_in_instantiated_are_read_back_and_used(plant):
    s = plant.slave
    s.setFloat64([plant.vr["q1_start"], plant.vr["tau1"]], [0.25, 1.5])
    assert plant.get("q1_start", "tau1") == [0.25, 1.5]
    s.enterInitializationMode(startTime=0.5)
    assert plant.get("q1", "time") == [0.25, 0.5]       # initialization mode computes from them
    s.reset()
    assert "stop time 0.0 s is before the start time 1.0 s" in \
        plant.fails(s.enterInitializationMode, None, 1.0, 0.0)


def test_reset_returns_from_every_state_to_the_start_values(plant):
    s = plant.slave
    start = plant.get("q1_start")
    for leave_in in ("Instantiated", "Initialization Mode", "Step Mode", "Terminated"):
        s.setFloat64([plant.vr["q1_start"]], [0.75])
        if leave_in != "Instantiated":
            s.enterInitializationMode(startTime=0.0)
        if leave_in in ("Step Mode", "Terminated"):
            s.exitInitializationMode()
            s.doStep(0.0, 1e-3)
        if leave_in == "Terminated":
            s.terminate()
        s.reset()
        assert plant.get("q1_start", "time") == start + [0.0], leave_in
        assert "not allowed in state Instantiated" in plant.fails(s.doStep, 0.0, 1e-3)


def test_features_the_fmu_does_not_have_are_errors_with_the_reason(plant):
    s = plant.slave
    plant.initialized()
    assert "no structural parameters" in plant.fails(s.enterConfigurationMode)
    assert "maxOutputDerivativeOrder is 0" in plant.fails(s.getOutputDerivatives, [plant.vr["q1"]], [1])
    assert "Co-Simulation only" in plant.fails(s.fmi3EnterContinuousTimeMode, s.component)
    assert f"variable q1 (value reference {plant.vr['q1']}) is a Float64, not a String" in \
        plant.fails(s.getString, [plant.vr["q1"]])
    s.doStep(0.0, 1e-3)        # none of them changed the instance
    assert plant.get("time") == [1e-3]


def test_the_build_refuses_unknown_versions_and_reads_both_tables_alike(tmp_path):
    from fmikit.native.cs.build import NativeBuildError
    from fmikit.native.model_header import ModelDescriptionError, read_variables
    spec = load_spec(SPECS["RobotArmPlant"])[1]
    sources = [Path("RobotArmPlant_model.c")]     # refused before any source is read
    with pytest.raises(NativeBuildError, match="fmi_version=4"):
        build_native_fmu(spec, sources, tmp_path / "a.fmu", fmi_version=4)
    # the variable table of an FMI 3.0 description is that of the FMI 2.0 one
    assert read_variables(write(spec, 3))[2] == read_variables(write(spec, 2))[2]
    xml = write(spec, 3).decode().replace('causality="independent"', 'causality="local"')
    with pytest.raises(ModelDescriptionError, match="one independent variable"):
        read_variables(xml)
