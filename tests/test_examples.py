"""examples/dc_motor: a DC motor and a PI speed controller, built by one command, valid, compliant, and run
together in the master; the physics against its derivation.

Motor (armature circuit and shaft):  L di/dt = V - R i - k_e w,   J dw/dt = k_t i - b w - T_load.
Steady state (di/dt = dw/dt = 0):    w = (k_t V - R T_load) / (R b + k_t k_e),   i = (b w + T_load) / k_t,
so the voltage that holds the speed w_ref against T_load is  V = ((R b + k_t k_e) w_ref + R T_load) / k_t.
"""
import ast

import numpy as np
import pytest
from fmpy.validation import validate_fmu
from scipy.linalg import expm

import example_fmus
from examples.dc_motor.motor import SPEC as MOTOR_SPEC
from examples.dc_motor.pi_speed import SPEC as PI_SPEC
from fmikit.master import Simulation, System, simulate

P = {p.name: p.start for p in MOTOR_SPEC.parameters}          # R, L, k_t, k_e, J, b
C = {p.name: p.start for p in PI_SPEC.parameters}             # kp, ki, v_min, v_max
H = 1e-3


@pytest.fixture(scope="module")
def fmus():
    return example_fmus.build()


def test_fmpy_validate_finds_no_problem(fmus):
    for name, path in fmus.items():
        assert validate_fmu(str(path)) == [], name


def test_compliance_checker_passes(fmus):
    from fmikit.check import check_all
    for report in check_all(fmus.values(), level="strict"):
        failed = [(n, m) for n, ok, m in report.items if not ok and n != "fmutool -check"]
        assert not failed, (report.fmu.name, failed)
        assert {n for n, _ok, _m in report.items} >= {"fmpy validate_fmu", "descriptions-units", "dependencies",
                                                      "default-experiment", "canSerializeFMUstate"}


def test_fmutool_check_passes(fmus):
    from fmikit.check import fmutool_check
    for name, path in fmus.items():
        ok, message = fmutool_check(path)
        assert ok, (name, message)


def test_model_code_imports_nothing_of_fmikit_but_the_spec():
    import examples.dc_motor.motor as motor
    import examples.dc_motor.pi_speed as pi
    for module in (motor, pi):
        tree = ast.parse(open(module.__file__).read())
        imported = {n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)}
        imported |= {a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
        assert {m for m in imported if m.startswith("fmikit")} == {"fmikit.spec"}, module.__name__
        assert imported <= {"fmikit.spec", "math"}, imported


def _analytic_motor(n_points, voltage, load):
    """Exact solution of the linear motor from rest at t = n H: x_{n+1} = e^{AH} x_n + A^{-1}(e^{AH} - I) B u
    (exact for an input held over each step); (w, i) per point."""
    R, L, kt, ke, J, b = (P[k] for k in ("R", "L", "k_t", "k_e", "J", "b"))
    A = np.array([[-R / L, -ke / L], [kt / J, -b / J]])          # state (i, w)
    Ad = expm(A * H)
    forced = np.linalg.solve(A, (Ad - np.eye(2)) @ np.array([voltage / L, -load / J]))
    x, out = np.zeros(2), []
    for _ in range(n_points):
        out.append((x[1], x[0]))
        x = Ad @ x + forced
    return np.array(out)


@pytest.mark.parametrize("voltage, load", [(12.0, 0.0), (6.0, 0.2)])
def test_motor_open_loop_step_response_is_the_analytic_solution(fmus, voltage, load):
    r = simulate({"motor": fmus["DCMotor"]}, [], step=H, stop_time=3.0, allow_unconnected=True,
                 parameters={"motor": {"voltage": voltage, "load_torque": load}})
    exact = _analytic_motor(len(r), voltage, load)
    # RK4 substeps of 1 ms on time constants of 0.1 s and 0.5 s: global error ~1e-11 of the response
    scale = np.abs(exact).max(axis=0)
    np.testing.assert_allclose(r["motor.speed"], exact[:, 0], rtol=0, atol=1e-9 * scale[0])
    np.testing.assert_allclose(r["motor.current"], exact[:, 1], rtol=0, atol=1e-9 * scale[1])


def _closed_loop(fmus, speed_ref, load, stop):
    system = System({"motor": fmus["DCMotor"], "pi": fmus["PISpeedController"]},
                    [("motor.speed", "pi.speed"), ("pi.voltage", "motor.voltage")],
                    parameters={"pi": {"speed_ref": speed_ref}, "motor": {"load_torque": load}},
                    allow_unconnected=["pi.speed_ref", "motor.load_torque"])
    return Simulation(system, H, stop).run()


@pytest.mark.parametrize("speed_ref, load", [(1.0, 0.0), (0.5, 0.05), (-0.8, -0.02)])
def test_closed_loop_reaches_the_reference_with_the_derived_voltage(fmus, speed_ref, load):
    r = _closed_loop(fmus, speed_ref, load, stop=8.0)
    R, kt, ke, b = P["R"], P["k_t"], P["k_e"], P["b"]
    speed, voltage, current = r["motor.speed"], r["pi.voltage"], r["motor.current"]
    # integral action: zero steady-state error, at the voltage and current the steady state needs
    assert speed[-1] == pytest.approx(speed_ref, abs=1e-6 * abs(speed_ref))
    assert voltage[-1] == pytest.approx(((R * b + kt * ke) * speed_ref + R * load) / kt, rel=1e-5)
    assert current[-1] == pytest.approx((b * speed_ref + load) / kt, rel=1e-5)
    assert np.all(voltage <= C["v_max"]) and np.all(voltage >= C["v_min"])
    assert np.abs(voltage).max() == C["v_max"], "the step demands more than the limit: the output saturates"


def test_both_orderings_agree_at_steady_state(fmus):
    system = System({"motor": fmus["DCMotor"], "pi": fmus["PISpeedController"]},
                    [("motor.speed", "pi.speed"), ("pi.voltage", "motor.voltage")],
                    parameters={"pi": {"speed_ref": 1.0}, "motor": {"load_torque": 0.0}},
                    allow_unconnected=["pi.speed_ref", "motor.load_torque"])
    dep = Simulation(system, H, 8.0).run()
    jac = Simulation(system, H, 8.0, ordering="jacobi").run()
    assert not np.array_equal(dep["motor.speed"], jac["motor.speed"])      # Jacobi delays the voltage a step
    assert jac["motor.speed"][-1] == pytest.approx(dep["motor.speed"][-1], abs=1e-6)


def _pi_alone(fmus, kp, ki, sequence):
    """Drive the PI FMU alone: sequence of (speed_ref, speed, steps); the voltage read before each step."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave
    path = fmus["PISpeedController"]
    md = read_model_description(str(path))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    slave = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(path)), modelIdentifier="PISpeedController",
                      instanceName="pi")
    slave.instantiate()
    slave.setupExperiment(startTime=0.0)
    slave.setReal([vr["kp"], vr["ki"]], [kp, ki])
    slave.enterInitializationMode()
    slave.exitInitializationMode()
    out, t = [], 0.0
    for ref, speed, steps in sequence:
        for _ in range(steps):
            slave.setReal([vr["speed_ref"], vr["speed"]], [ref, speed])
            out.append(slave.getReal([vr["voltage"]])[0])
            slave.doStep(t, H)
            t += H
    slave.terminate()
    slave.freeInstance()
    return out


def test_pi_law_is_kp_e_plus_the_euler_sum_of_ki_e(fmus):
    kp, ki, ref, speed = 2.0, 50.0, 1.0, 0.9
    e = ref - speed
    v = _pi_alone(fmus, kp, ki, [(ref, speed, 100)])
    integral = 0.0
    for n in range(100):
        assert v[n] == kp * e + integral, n
        integral += ki * e * H


def test_anti_windup_holds_the_integral_while_saturated(fmus):
    """Saturated from the first step (kp e = 1000 V > v_max): the integral stays 0, so when the error
    changes sign the output leaves saturation at once (a wound-up integral, 100 ms x ki x 10 rad/s = 200 V,
    would hold it at v_max)."""
    kp, ki = 100.0, 200.0
    v = _pi_alone(fmus, kp, ki, [(10.0, 0.0, 100), (10.0, 10.05, 3)])
    assert v[:100] == [C["v_max"]] * 100
    e = 10.0 - 10.05
    assert v[100] == kp * e                               # -5 V: the integral is still 0
    assert v[101] == kp * e + ki * e * H


def test_master_refuses_a_parameter_outside_the_declared_bounds_before_running(fmus):
    from fmikit.master import ConfigurationError
    with pytest.raises(ConfigurationError, match=r"^parameter motor\.R = -1\.0 Ohm is outside the allowed range \(0\.0, \+inf\)"):
        System({"motor": fmus["DCMotor"]}, [], parameters={"motor": {"R": -1.0}}, allow_unconnected=True)


def test_a_strict_bound_is_refused_by_the_master_and_by_the_fmu(fmus):
    """R = 0 is inside the XML's inclusive [0, inf) but not allowed (R > 0, the spec's open end): the
    master refuses it before running, and the FMU itself at initialization (the core has no check)."""
    from fmikit.conformance import ERROR, Library
    from fmikit.master import ConfigurationError
    with pytest.raises(ConfigurationError, match=r"R = 0\.0 Ohm is outside the allowed range \(0\.0, \+inf\)"):
        simulate({"motor": fmus["DCMotor"]}, [], step=H, stop_time=0.01, allow_unconnected=True,
                 parameters={"motor": {"R": 0.0}})
    inst = Library(fmus["DCMotor"]).instantiate("motor")
    try:
        mark = inst.mark()
        assert inst.initialize({"R": 0.0}) == ERROR
        assert inst.messages(mark, ERROR)[0].endswith("R = 0.0 Ohm is outside the allowed range (0.0, +inf)")
    finally:
        inst.free()
