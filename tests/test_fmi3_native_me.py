"""FMI 3.0 Model Exchange of the native plant (toolkit/fmikit/native/cs/fmi3_me.c over the shared layer,
its description from fmikit.modeldescription.write): fmpy validates it, simulates it bit for bit like
the FMI 2.0 native Model Exchange build, its state machine refuses calls outside it with a logged reason,
and its derivatives are the Python core's (the spec's derivatives, plant_fmu/RobotArmPlant.py) bit for bit.
"""
import ctypes
import math

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi3 import FMU3Model, FMU3Slave
from fmpy.validation import validate_fmu

from cosim.fmu_specs import SPECS
from fmikit.builder import load_spec

STATES = ["q1", "q2", "dq1", "dq2"]


@pytest.fixture(scope="module")
def builds(native_fmus, native3_fmus):
    """The FMI 2.0 and FMI 3.0 native plants, and the FMI 3.0 controller, as cosim/build.py --native builds
    them (the suite's fmus/native/, tests/conftest.py)."""
    return native_fmus["RobotArmPlant"], native3_fmus["RobotArmPlant"], native3_fmus["ProposedANFTSMC"]


def test_the_fmi3_plant_declares_model_exchange_and_validates(builds):
    _fmi2, fmi3, controller = builds
    assert validate_fmu(str(fmi3)) == []
    md = read_model_description(str(fmi3))
    assert md.fmiVersion == "3.0"
    assert md.modelExchange.modelIdentifier == md.coSimulation.modelIdentifier == "RobotArmPlant"
    assert [(d.variable.name, d.variable.derivative.name) for d in md.derivatives] == \
        [(f"der({s})", s) for s in STATES]
    by_name = {v.name: v for v in md.modelVariables}
    assert [by_name[f"der({s})"].unit for s in STATES] == ["rad/s", "rad/s", "rad/s2", "rad/s2"]
    assert all(by_name[f"der({s})"].causality == "local" for s in STATES)
    # the derivatives follow the table; the independent variable time comes after them
    n = len(md.modelVariables) - 1
    assert [by_name[f"der({s})"].valueReference for s in STATES] == list(range(n - 4, n))
    assert by_name["time"].valueReference == n and by_name["time"].causality == "independent"
    assert {f"der({s})" for s in STATES} <= {u.variable.name for u in md.initialUnknowns}
    assert read_model_description(str(controller)).modelExchange is None


@pytest.mark.parametrize("solver", ["CVode", "Euler"])
def test_fmi3_model_exchange_simulates_like_the_fmi2_build_bit_for_bit(builds, solver):
    """fmpy's simulate_fmu(fmi_type="ModelExchange") of both builds, same solver and settings, a torque
    step at 0.4 s (an input event) with the disturbance on: every row of every state, derivative and
    time is the same double."""
    fmi2, fmi3, _controller = builds
    inp = np.array([(0.0, 2.0, -1.0), (0.4, 2.0, -1.0), (0.4, -3.0, 4.0), (1.0, -3.0, 4.0)],
                   dtype=[("time", float), ("tau1", float), ("tau2", float)])
    outputs = STATES + [f"der({s})" for s in STATES]
    kw = dict(fmi_type="ModelExchange", solver=solver, stop_time=1.0, output_interval=1e-3, input=inp,
              output=outputs, relative_tolerance=1e-8, step_size=1e-4)
    r2, r3 = simulate_fmu(str(fmi2), **kw), simulate_fmu(str(fmi3), **kw)
    assert len(r3) == len(r2) > 1000
    for name in ["time"] + outputs:
        assert r3[name].tobytes() == r2[name].tobytes(), name
    assert max(abs(float(r3[s][-1] - r3[s][0])) for s in STATES) > 0.1      # the arm moved


class Host:
    """An FMU3Model of the native FMI 3.0 plant with the log messages it received."""

    def __init__(self, fmu, tmp_path, name="arm"):
        self.md = read_model_description(str(fmu))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.model = FMU3Model(guid=self.md.guid, unzipDirectory=extract(str(fmu), unzipdir=str(tmp_path / "x")),
                               modelIdentifier=self.md.modelExchange.modelIdentifier, instanceName=name)
        self.messages = []
        self.model.instantiate(logMessage=self._log)

    def _log(self, env, status, category, message):
        self.messages.append((status, message.decode()))

    def fails(self, call, *args):
        """``call(*args)`` must fail with fmi3Error and log one message, returned."""
        before = len(self.messages)
        with pytest.raises(FMICallException) as e:
            call(*args)
        assert e.value.status == 3
        assert len(self.messages) == before + 1 and self.messages[-1][0] == 3
        return self.messages[-1][1]


def _states(values):
    return (ctypes.c_double * len(values))(*values)


def test_calls_outside_the_model_exchange_state_machine_are_errors(builds, tmp_path):
    h = Host(builds[1], tmp_path)
    m = h.model
    x = _states([0.1, 0.2, 0.3, 0.4])
    assert h.fails(m.setTime, 0.5) == \
        "arm: fmi3SetTime: not allowed in state Instantiated (FMI 3.0 model exchange state machine)"
    assert "fmi3GetContinuousStateDerivatives: not allowed in state Instantiated" in \
        h.fails(m.getContinuousStateDerivatives, _states([0.0] * 4), 4)
    m.enterInitializationMode(startTime=0.0)
    assert "fmi3SetContinuousStates: not allowed in state Initialization Mode" in h.fails(m.setContinuousStates, x, 4)
    m.exitInitializationMode()                                         # -> Event Mode
    assert "fmi3SetContinuousStates: not allowed in state Event Mode" in h.fails(m.setContinuousStates, x, 4)
    assert "fmi3CompletedIntegratorStep: not allowed in state Event Mode" in h.fails(m.completedIntegratorStep)
    m.updateDiscreteStates()
    m.enterContinuousTimeMode()                                        # -> Continuous-Time Mode
    assert "fmi3EnterContinuousTimeMode: not allowed in state Continuous-Time Mode" in \
        h.fails(m.enterContinuousTimeMode)
    assert "fmi3UpdateDiscreteStates: not allowed in state Continuous-Time Mode" in h.fails(m.updateDiscreteStates)
    do_step = getattr(m.dll, "fmi3DoStep")
    before = len(h.messages)
    assert do_step(m.component, ctypes.c_double(0.0), ctypes.c_double(1e-3), 0, None, None, None, None) == 3
    assert h.messages[before:] == [(3, "arm: fmi3DoStep: not allowed in state Continuous-Time Mode (FMI 3.0 "
                                       "model exchange state machine)")]
    # bad arguments: refused with the reason, the states kept, the instance still usable
    m.setContinuousStates(x, 4)
    assert h.fails(m.setContinuousStates, _states([0.1, math.nan, 0.0, 0.0]), 4) == \
        "arm: fmi3SetContinuousStates: continuous state 1 = nan is not finite"
    assert h.fails(m.getContinuousStates, _states([0.0] * 3), 3) == \
        "arm: fmi3GetContinuousStates: continuous states: 3 given, the model has 4"
    assert h.fails(m.setTime, math.inf) == "arm: fmi3SetTime: time inf s must be finite"
    got = _states([0.0] * 4)
    m.getContinuousStates(got, 4)
    assert list(got) == list(x)
    assert m.getNumberOfContinuousStates() == 4 and m.getNumberOfEventIndicators() == 0
    m.completedIntegratorStep()
    m.enterEventMode()                                                 # -> Event Mode, and back
    m.enterContinuousTimeMode()
    m.terminate()
    assert "fmi3SetTime: not allowed in state Terminated" in h.fails(m.setTime, 1.0)
    m.freeInstance()


def test_co_simulation_instances_refuse_model_exchange_and_controllers_have_none(builds, tmp_path):
    _fmi2, fmi3, controller = builds
    md = read_model_description(str(fmi3))
    messages = []
    log = lambda env, status, category, message: messages.append(message.decode())   # noqa: E731
    cs = FMU3Slave(guid=md.guid, unzipDirectory=extract(str(fmi3), unzipdir=str(tmp_path / "cs")),
                   modelIdentifier="RobotArmPlant", instanceName="cs")
    cs.instantiate(logMessage=log)
    cs.enterInitializationMode(startTime=0.0)
    component = ctypes.c_void_p(cs.component)                          # FMU3Slave binds no ME function
    assert cs.dll.fmi3GetContinuousStates(component, _states([0.0] * 4), ctypes.c_size_t(4)) == 3
    assert messages[-1] == "cs: fmi3GetContinuousStates: not allowed: the instance was instantiated for Co-Simulation"
    cs.exitInitializationMode()                                        # Step Mode, not Event Mode
    assert cs.dll.fmi3SetTime(component, ctypes.c_double(0.5)) == 3
    assert messages[-1] == "cs: fmi3SetTime: not allowed in state Step Mode (FMI 3.0 co-simulation state machine)"
    cs.doStep(0.0, 1e-3)
    cs.terminate()
    cs.freeInstance()
    cmd = read_model_description(str(controller))
    ctl = FMU3Model(guid=cmd.guid, unzipDirectory=extract(str(controller), unzipdir=str(tmp_path / "c")),
                    modelIdentifier="ProposedANFTSMC", instanceName="c")
    with pytest.raises(Exception, match="Failed to instantiate"):
        ctl.instantiate(logMessage=log)
    assert messages[-1] == "c: fmi3InstantiateModelExchange: ProposedANFTSMC implements FMI 3.0 Co-Simulation only"
    ctl.freeLibrary()


PARAMETER_SETS = [{}, {"l1": 1.3, "m2": 2.5, "J1": 4.0, "disturbance_on": False, "lf_amplitude1": 3.0}]


@pytest.mark.parametrize("parameters", PARAMETER_SETS, ids=["defaults", "changed"])
def test_derivatives_are_the_python_cores_bit_for_bit(builds, tmp_path, parameters):
    """fmi3GetContinuousStateDerivatives and fmi3GetFloat64 of der(x) at random times, states and
    torques (fixed seed) equal the spec's derivatives (plant_fmu/RobotArmPlant.py) of its Python model with the
    same parameters, every bit."""
    _module, spec = load_spec(SPECS["RobotArmPlant"])
    values = {p.name: p.start for p in spec.parameters} | parameters
    core = spec.model(values)
    h = Host(builds[1], tmp_path)
    m = h.model
    for name, value in parameters.items():
        if isinstance(value, bool):
            m.setBoolean([h.vr[name]], [value])
        else:
            m.setFloat64([h.vr[name]], [value])
    m.enterInitializationMode(startTime=0.0)
    m.exitInitializationMode()
    m.updateDiscreteStates()
    m.enterContinuousTimeMode()
    der = [h.vr[f"der({s})"] for s in STATES]
    rng = np.random.default_rng(20)
    for _ in range(200):
        t = float(rng.uniform(0, 10))
        x = [float(v) for v in rng.uniform(-3, 3, 4)]
        tau = [float(v) for v in rng.uniform(-50, 50, 2)]
        m.setTime(t)
        m.setContinuousStates(_states(x), 4)
        m.setFloat64([h.vr["tau1"], h.vr["tau2"]], tau)
        core.q1, core.q2, core.dq1, core.dq2 = x
        expected = [float(v).hex() for v in spec.derivatives(core, t, x, tau)]
        dx = _states([0.0] * 4)
        m.getContinuousStateDerivatives(dx, 4)
        assert [v.hex() for v in dx] == expected
        assert [v.hex() for v in m.getFloat64(der)] == expected
        assert m.getFloat64([h.vr[s] for s in STATES]) == x
    m.terminate()
    m.freeInstance()
