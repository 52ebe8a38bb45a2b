"""Model Exchange interface of the native plant (fmikit/native/cs/fmi2_me.c, fmikit.modeldescription): the XML,
the derivatives against armcore bit for bit, refusals, and fmpy's CVode on ME against the CS plant."""
import ctypes
import math

import numpy as np
import pytest

STATES = ["q1", "q2", "dq1", "dq2"]


def _model(native_fmus, extract_dir, name="RobotArmPlant", instance="plant"):
    from fmpy import read_model_description
    from fmpy.fmi2 import FMU2Model
    path = native_fmus[name]
    md = read_model_description(str(path))
    fmu = FMU2Model(guid=md.guid, unzipDirectory=extract_dir(path), modelIdentifier=md.modelExchange.modelIdentifier,
                    instanceName=instance)
    return md, fmu


def test_description_declares_both_interfaces_and_validates(native_fmus):
    from fmpy import read_model_description
    from fmpy.validation import validate_fmu
    path = str(native_fmus["RobotArmPlant"])
    assert validate_fmu(path) == []
    md = read_model_description(path)
    assert md.modelExchange.modelIdentifier == md.coSimulation.modelIdentifier == "RobotArmPlant"
    assert [(d.variable.name, d.variable.derivative.name) for d in md.derivatives] == \
        [(f"der({s})", s) for s in STATES]
    by_name = {v.name: v for v in md.modelVariables}
    assert [by_name[f"der({s})"].unit for s in STATES] == ["rad/s", "rad/s", "rad/s2", "rad/s2"]
    assert all(by_name[f"der({s})"].causality == "local" for s in STATES)
    n = len(md.modelVariables)
    assert [by_name[f"der({s})"].valueReference for s in STATES] == list(range(n - 4, n))
    assert {u.variable.name for u in md.initialUnknowns} == set(STATES) | {f"der({s})" for s in STATES}
    for other in ("ReferenceTrajectory", "ProposedANFTSMC"):
        assert read_model_description(str(native_fmus[other])).modelExchange is None


def test_derivatives_are_armcores_bit_for_bit(native_fmus, extract_dir):
    """fmi2GetDerivatives and fmi2GetReal of der(x) at set times, states and torques equal
    (dq, Arm.forward_dynamics(q, dq, tau + Disturbance.torque(t))) of armcore's default plant."""
    from armcore.plant import Plant
    md, fmu = _model(native_fmus, extract_dir)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    plant = Plant()
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    fmu.newDiscreteStates()
    fmu.enterContinuousTimeMode()
    rng = np.random.default_rng(11)
    for _ in range(200):
        t = float(rng.uniform(0, 10))
        x = [float(v) for v in rng.uniform(-3, 3, 4)]
        tau = [float(v) for v in rng.uniform(-50, 50, 2)]
        fmu.setTime(t)
        fmu.setContinuousStates((ctypes.c_double * 4)(*x), 4)
        fmu.setReal([vr["tau1"], vr["tau2"]], tau)
        dx = (ctypes.c_double * 4)()
        assert fmu.fmi2GetDerivatives(fmu.component, dx, 4) == 0
        d1, d2 = plant.disturbance.torque(t)
        expected = (x[2], x[3]) + tuple(plant.arm.forward_dynamics(*x, tau[0] + d1, tau[1] + d2))
        assert [v.hex() for v in dx] == [v.hex() for v in expected]
        assert [v.hex() for v in fmu.getReal([vr[f"der({s})"] for s in STATES])] == [v.hex() for v in expected]
        assert fmu.getReal([vr[s] for s in STATES]) == x
    fmu.terminate()
    fmu.freeInstance()


def _status(f, *args):
    from fmpy.fmi1 import FMICallException
    try:
        return f(*args)
    except FMICallException as e:
        return e.status


def test_refusals_are_errors_with_a_reason(native_fmus, extract_dir):
    from fmpy import read_model_description
    from fmikit.binding import MessageSink, callbacks
    sink = MessageSink()
    cb = callbacks(sink)
    md, fmu = _model(native_fmus, extract_dir)
    fmu.instantiate(callbacks=cb, loggingOn=False)
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    assert _status(fmu.fmi2SetContinuousStates, fmu.component, (ctypes.c_double * 4)(), 4) == 3   # Event Mode
    assert sink.last["plant"] == ("plant: fmi2SetContinuousStates: not allowed in state event mode (FMI 2.0 model "
                                  "exchange state machine)")
    fmu.newDiscreteStates()
    fmu.enterContinuousTimeMode()
    before = (ctypes.c_double * 4)()
    assert fmu.fmi2GetContinuousStates(fmu.component, before, 4) == 0
    bad = (ctypes.c_double * 4)(0.1, math.inf, 0.0, 0.0)
    assert _status(fmu.fmi2SetContinuousStates, fmu.component, bad, 4) == 3        # non-finite state: fmi2Error
    assert sink.last["plant"] == "plant: fmi2SetContinuousStates: continuous state 1 = inf is not finite"
    assert _status(fmu.fmi2SetContinuousStates, fmu.component, bad, 3) == 3        # wrong count
    assert _status(fmu.fmi2GetEventIndicators, fmu.component, bad, 1) == 3         # there are none
    do_step = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_void_p, ctypes.c_double, ctypes.c_double, ctypes.c_int)(
        ("fmi2DoStep", fmu.dll))
    assert do_step(fmu.component, 0.0, 1e-3, 0) == 3                                # a CS call on an ME instance
    assert sink.last["plant"] == ("plant: fmi2DoStep: not allowed in state continuous-time mode (FMI 2.0 model "
                                  "exchange state machine)")
    after = (ctypes.c_double * 4)()
    assert fmu.fmi2GetContinuousStates(fmu.component, after, 4) == 0      # still usable, states kept
    assert list(after) == list(before) and all(map(math.isfinite, after))
    fmu.terminate()
    fmu.freeInstance()
    # a controller has no Model Exchange: fmi2Instantiate(fmi2ModelExchange) returns NULL with a reason
    from fmpy.fmi2 import FMU2Slave, fmi2ModelExchange
    path = native_fmus["ProposedANFTSMC"]
    cmd = read_model_description(str(path))
    ctl = FMU2Slave(guid=cmd.guid, unzipDirectory=extract_dir(path), modelIdentifier="ProposedANFTSMC",
                    instanceName="c")
    component = ctl.fmi2Instantiate(b"c", fmi2ModelExchange, cmd.guid.encode(), b"", ctypes.byref(cb), 0, 0)
    assert component is None
    assert sink.last["c"].startswith("c: fmi2Instantiate: ProposedANFTSMC implements FMI 2.0 Co-Simulation only")
    ctl.freeLibrary()


@pytest.mark.interop
def test_cvode_on_model_exchange_matches_the_co_simulation_plant(native_fmus):
    """fmpy's CVode on the ME interface vs the CS plant (RK4, substeps <= max_step = 1e-4 s) under the
    same constant torque with the disturbance on, 2 s, rows every 1 ms. Measured max |difference| over
    the four states: 5.8e-5 at rtol 1e-6, 3.8e-6 at 1e-8, 3.4e-8 at 1e-10 (docs/NATIVE.md): it
    shrinks with the tolerance, so ME and CS integrate the same equations."""
    from fmpy import simulate_fmu
    fmu = str(native_fmus["RobotArmPlant"])
    inp = np.array([(0.0, 2.0, -1.0), (3.0, 2.0, -1.0)], dtype=[("time", float), ("tau1", float), ("tau2", float)])
    cs = simulate_fmu(fmu, fmi_type="CoSimulation", stop_time=2.0, output_interval=1e-3, input=inp, output=STATES)
    diffs = {}
    for rtol in (1e-8, 1e-10):
        me = simulate_fmu(fmu, fmi_type="ModelExchange", solver="CVode", relative_tolerance=rtol, stop_time=2.0,
                          output_interval=1e-3, input=inp, output=STATES)
        assert np.array_equal(me["time"], cs["time"])
        diffs[rtol] = max(float(np.max(np.abs(me[s] - cs[s]))) for s in STATES)
    assert max(abs(float(cs[s][-1])) for s in STATES) > 0.5          # the arm moved
    assert diffs[1e-10] < 1e-6                                      # 1e-10 rtol: within 1e-6 rad, rad/s
    assert diffs[1e-10] < diffs[1e-8] / 10                          # and it converges to the CS result
