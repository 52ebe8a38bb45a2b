"""Model Exchange instances in a System (fmikit/master/model_exchange.py), FMI 2.0 and FMI 3.0: the master
integrates them with fmpy's CVode and explicit Euler and runs the ME event protocol (state, time and step
events, the event iteration, the FMU asking to terminate, discrete inputs set in Event Mode). Judged against
fmpy.simulate_fmu on the corpus (tests/foreign_fmus: bouncing_ball_me, van_der_pol and their FMI 3.0 twins), the
analytic bounce times, and the arm's native plant (both interfaces) against fmpy and the CS paper loop."""
import math

import numpy as np
import pytest
from fmpy import simulate_fmu

import foreign_fmus
from fmikit.master import ConfigurationError, CVode, Euler, Simulation, SimulationError, System
from test_foreign_corpus_fmpy import bounce_times

BALLS = ("bouncing_ball_me", "bouncing_ball_me3")
OSCILLATORS = ("van_der_pol", "van_der_pol3")
OUTPUTS = {"bouncing_ball_me": ["h", "v", "bounces"], "van_der_pol": ["x0", "x1", "stepEvents"]}
STOP = {"bouncing_ball_me": 3.0, "van_der_pol": 20.0}
#: start values of the oscillators' events: a time event at 5.05 s (between two points), a step event every
#: 7th completed integrator step
EVENTS = {"kickTime": 5.05, "kick": 0.5, "stepEventEvery": 7}


def _kind(name):
    return name.rstrip("3")


def _run(name, step, solver, start=None, **kw):
    fmu = foreign_fmus.build(name)
    system = System({"m": fmu}, parameters={"m": start or {}}, allow_unconnected=True)
    sim = Simulation(system, step, STOP[_kind(name)], record=[f"m.{o}" for o in OUTPUTS[_kind(name)]], solver=solver,
                     **kw)
    return sim, sim.run()


def _fmpy(name, step, solver, start=None, **kw):
    return simulate_fmu(str(foreign_fmus.build(name)), stop_time=STOP[_kind(name)], output_interval=step,
                        solver=solver, record_events=False, start_values=start or {}, output=OUTPUTS[_kind(name)],
                        **kw)


@pytest.mark.parametrize("name, events", [(n, False) for n in BALLS + OSCILLATORS] + [(n, True) for n in OSCILLATORS])
def test_cvode_agrees_with_fmpy_at_every_communication_point(name, events):
    """rtol 1e-8 in both: within 1e-6 relative at every point (fmpy's CVodeSolver driven through the same
    sequence of calls: the rows come out bit-equal); the oscillators with and without their time and step
    events."""
    start = EVENTS if events else None
    sim, r = _run(name, 0.01, CVode(relative_tolerance=1e-8), start)
    ref = _fmpy(name, 0.01, "CVode", start, relative_tolerance=1e-8)
    assert len(r) == len(ref) == round(STOP[_kind(name)] / 0.01) + 1 and r.time.tobytes() == ref["time"].tobytes()
    for o in OUTPUTS[_kind(name)]:
        np.testing.assert_allclose(r[f"m.{o}"], ref[o], rtol=1e-6, atol=0)
        assert r[f"m.{o}"].dtype == ref[o].dtype and r[f"m.{o}"].tobytes() == ref[o].tobytes()   # fmpy's dtypes
    kinds = [e.kinds for e in sim.events]
    if name in BALLS:
        assert kinds == [("state",)] * 11 and r["m.bounces"][-1] == 11
    elif events:
        assert kinds.count(("time",)) == 1 and [e.time for e in sim.events if e.kinds == ("time",)] == [5.05]
        assert sum("step" in k for k in kinds) == r["m.stepEvents"][-1] > 100
    else:
        assert kinds == []


@pytest.mark.parametrize("name", BALLS)
def test_the_bounces_are_at_the_analytic_times(name):
    """The state events CVode locates (rtol 1e-8), v_min 0.5 m/s: 7 bounces within 1e-6 s of
    t1 = sqrt(2 h0 / g), t(k+1) = t(k) + 2 e^k v1 / g (test_foreign_corpus_fmpy.py says why 0.5 m/s)."""
    sim, r = _run(name, 0.01, CVode(relative_tolerance=1e-8), {"v_min": 0.5})
    times = [e.time for e in sim.events]
    expected = bounce_times(v_min=0.5)
    assert len(times) == len(expected) == 7 and all(e.kinds == ("state",) for e in sim.events)
    assert max(abs(a - b) for a, b in zip(times, expected)) < 1e-6
    assert r["m.h"][-1] == 0.0 and r["m.v"][-1] == 0.0


@pytest.mark.parametrize("name", BALLS + OSCILLATORS)
def test_a_fixed_step_run_equals_fmpys_euler_bit_for_bit(name):
    """solver="euler": one explicit Euler step per communication step, fmpy's Euler at step_size =
    output_interval; every row bit-equal (the ball's 12 bounces included, the oscillators' events on)."""
    start = EVENTS if name in OSCILLATORS else None
    sim, r = _run(name, 1e-3, "euler", start)
    ref = _fmpy(name, 1e-3, "Euler", start, step_size=1e-3)
    assert len(r) == len(ref) > 3000 and r.time.tobytes() == ref["time"].tobytes()
    for o in OUTPUTS[_kind(name)]:
        assert r[f"m.{o}"].dtype == ref[o].dtype and r[f"m.{o}"].tobytes() == ref[o].tobytes(), o
    assert len(sim.events) == (12 if name in BALLS else 1 + r["m.stepEvents"][-1])


def test_euler_substeps_converge_to_cvode():
    """Euler(substeps=10) at h = 0.01 s is ten Euler steps per point: closer to CVode than one step."""
    _, exact = _run("van_der_pol", 0.01, CVode(relative_tolerance=1e-10))
    errors = [float(np.max(np.abs(_run("van_der_pol", 0.01, Euler(substeps=m))[1]["m.x0"] - exact["m.x0"])))
              for m in (1, 10)]
    assert errors[1] < errors[0] / 5 and errors[1] < 0.1


@pytest.mark.parametrize("name", BALLS)
def test_the_ball_ends_the_run_at_its_third_bounce(name, caplog):
    """maxBounces = 3: the event iteration of the third bounce sets terminateSimulation; the run ends at that
    state event's time with a last row there (after the event: v reversed, bounces 3)."""
    with caplog.at_level("WARNING", logger="fmikit.master"):
        sim, r = _run(name, 0.01, CVode(relative_tolerance=1e-8), {"maxBounces": 3, "v_min": 0.5})
    t3 = bounce_times(v_min=0.5)[2]
    assert abs(r.time[-1] - t3) < 1e-6 and r.time[-2] == pytest.approx(math.floor(t3 / 0.01) * 0.01)
    assert len(r) == math.floor(t3 / 0.01) + 2 and r["m.bounces"][-1] == 3 and r["m.v"][-1] > 0
    function = "fmi2NewDiscreteStates" if name == "bouncing_ball_me" else "fmi3UpdateDiscreteStates"
    assert r.note == sim.end_note and f"FMU instance 'm' ({function} set terminateSimulation)" in r.note
    assert [m.getMessage() for m in caplog.records if m.name == "fmikit.master"] == [r.note]
    assert sim.instance_states == {"m": "freed"}


@pytest.mark.parametrize("name", OSCILLATORS)
def test_a_discrete_input_is_set_in_event_mode_as_fmpy_sets_an_input_event(name, typed_fmu):
    """The oscillator refuses its Integer input pulse outside Event Mode. Connected to a counter (the typed
    test FMU's count_out = count_in + steps: n at t_n), the master sets it at each point in Event Mode and the
    event iteration there adds kick to x1: the rows equal fmpy's run with pulse as an input signal that
    steps at each point (an input event each: Event Mode, the input set, the iteration) bit for bit."""
    fmu = foreign_fmus.build(name)
    inputs = ["src.u", "src.count_in", "src.switch", "src.tag", "src.gear_in"]
    system = System({"src": typed_fmu, "osc": fmu}, [("src.count_out", "osc.pulse")],
                    parameters={"osc": {"kick": 0.01}}, allow_unconnected=inputs)
    r = Simulation(system, 0.01, 1.0, record=["osc.x0", "osc.x1", "osc.pulse"],
                   solver=CVode(relative_tolerance=1e-10)).run()
    times, values = [0.0], [0]
    for k in range(1, 101):
        times += [k * 0.01, k * 0.01]
        values += [k - 1, k]
    signal = np.array(list(zip(times, values)), dtype=[("time", float), ("pulse", np.int32)])
    ref = simulate_fmu(str(fmu), stop_time=1.0, output_interval=0.01, relative_tolerance=1e-10, input=signal,
                       start_values={"kick": 0.01}, record_events=False, output=["x0", "x1", "pulse"])
    assert list(r["osc.pulse"]) == list(ref["pulse"]) == list(range(101))
    assert r["osc.x0"].tobytes() == ref["x0"].tobytes() and r["osc.x1"].tobytes() == ref["x1"].tobytes()
    free = Simulation(System({"osc": fmu}, allow_unconnected=True), 0.01, 1.0, record=["osc.x1"]).run()
    assert abs(r["osc.x1"][-1] - free["osc.x1"][-1]) > 0.1                     # the kicks took effect


@pytest.fixture(scope="module")
def typed_fmu(tmp_path_factory):
    from fmikit.builder import build_fmu
    return build_fmu("typed_fmu:SPEC", tmp_path_factory.mktemp("typed_for_me"))


def test_the_interface_is_chosen_as_documented(native_fmus):
    """An FMU with both interfaces runs as CS unless named in model_exchange; ME-only ones always as ME."""
    plant, ball = native_fmus["RobotArmPlant"], foreign_fmus.build("bouncing_ball_me")
    assert System({"p": plant, "b": ball}, allow_unconnected=True).interfaces == \
        {"p": "CoSimulation", "b": "ModelExchange"}
    assert System({"p": plant}, allow_unconnected=True, model_exchange=["p"]).interfaces == {"p": "ModelExchange"}
    assert System({"p": plant}, allow_unconnected=True, model_exchange=True).interfaces == {"p": "ModelExchange"}
    with pytest.raises(ConfigurationError, match=r"model_exchange: instance 'c': ProposedANFTSMC.fmu has no Model "
                                                 r"Exchange interface"):
        System({"c": native_fmus["ProposedANFTSMC"]}, allow_unconnected=True, model_exchange=["c"])
    with pytest.raises(ConfigurationError, match=r"model_exchange: unknown instance 'x'"):
        System({"p": plant}, allow_unconnected=True, model_exchange=["x"])
    system = System({"b": ball}, allow_unconnected=True)
    with pytest.raises(ConfigurationError, match=r"native_loop=True: the C loop steps Co-Simulation instances only; "
                                                 r"Model Exchange: b"):
        Simulation(system, 0.01, 1.0, native_loop=True).run()
    sim = Simulation(system, 0.01, 1.0)
    with pytest.raises(ConfigurationError, match=r"snapshot/restore: the solver state of the Model Exchange "
                                                 r"instances is not saved \(b\)"):
        sim.snapshot()
    with pytest.raises(ConfigurationError, match=r"solver must be 'cvode', 'euler'"):
        Simulation(system, 0.01, 1.0, solver="rk45")


STATES = ["q1", "q2", "dq1", "dq2"]


@pytest.fixture(scope="module")
def plant3(tmp_path_factory):
    """The arm's native plant as FMI 3.0 (Co-Simulation and Model Exchange), built as cosim/build.py
    --native --fmi 3 builds it."""
    from cosim import native_build as nb
    from cosim.build import build_native
    from fmikit.builder import fmu_path
    root = tmp_path_factory.mktemp("plant3_me")
    build_native(["RobotArmPlant"], out_dir=root, fmi=3, platforms=("linux64",), quiet=True)
    return fmu_path(nb.native_dir(root), "RobotArmPlant", 3)


@pytest.mark.parametrize("version", [2, 3])
def test_the_native_plant_as_model_exchange_equals_fmpy(version, native_fmus, plant3):
    """The plant alone, torques held (2, -1) N.m, 2 s: CVode at rtol 1e-8 and Euler at 1 ms equal fmpy's ME
    runs of the same FMU bit for bit."""
    fmu = native_fmus["RobotArmPlant"] if version == 2 else plant3
    inp = np.array([(0.0, 2.0, -1.0), (3.0, 2.0, -1.0)], dtype=[("time", float), ("tau1", float), ("tau2", float)])
    system = System({"plant": fmu}, parameters={"plant": {"tau1": 2.0, "tau2": -1.0}}, allow_unconnected=True,
                    model_exchange=["plant"])
    record = [f"plant.{s}" for s in STATES]
    for solver, kw in ((CVode(relative_tolerance=1e-8), dict(solver="CVode", relative_tolerance=1e-8)),
                       ("euler", dict(solver="Euler", step_size=1e-3))):
        r = Simulation(system, 1e-3, 2.0, record=record, solver=solver).run()
        ref = simulate_fmu(str(fmu), fmi_type="ModelExchange", stop_time=2.0, output_interval=1e-3, input=inp,
                           output=STATES, **kw)
        assert len(r) == len(ref) == 2001 and r.time.tobytes() == ref["time"].tobytes()
        assert all(r[f"plant.{s}"].tobytes() == ref[s].tobytes() for s in STATES)
        assert max(abs(r[f"plant.{s}"][-1]) for s in STATES) > 0.5                # the arm moved


def test_the_paper_loop_with_the_plant_as_model_exchange_converges_to_the_co_simulation_loop(native_fmus):
    """Plant (ME, CVode restarted at every point: its torque input is connected), reference and proposed
    controller at h = 0.1 ms for 0.2 s, against the CS loop (RK4 plant) that the pinned results are of:
    measured max |difference| of the states 4.5e-4 at rtol 1e-8 and 9.0e-6 at 1e-10; it shrinks with the
    tolerance."""
    from cosim import study
    paths = {"plant": native_fmus["RobotArmPlant"], "reference": native_fmus["ReferenceTrajectory"],
             "controller": native_fmus["ProposedANFTSMC"]}
    record = [f"plant.{s}" for s in STATES]
    cs = Simulation(System(paths, study.CONNECTIONS), 1e-4, 0.2, record=record).run()
    me_system = System(paths, study.CONNECTIONS, model_exchange=["plant"])
    diffs = {}
    for rtol in (1e-8, 1e-10):
        me = Simulation(me_system, 1e-4, 0.2, record=record, solver=CVode(relative_tolerance=rtol)).run()
        assert me.time.tobytes() == cs.time.tobytes()
        diffs[rtol] = max(float(np.max(np.abs(me[n] - cs[n]))) for n in record)
    assert max(abs(cs[n][-1]) for n in record) > 1.0                          # the arm moved
    assert diffs[1e-10] < 1e-4 and diffs[1e-10] < diffs[1e-8] / 10


def test_a_failing_model_exchange_call_is_a_simulation_error_naming_it(native_fmus):
    """A torque of 1e300 N.m: the plant refuses its non-finite state (CVode) or derivative (Euler) with
    fmi2Error and a reason; the run stops there with the rows so far."""
    system = System({"plant": native_fmus["RobotArmPlant"]}, parameters={"plant": {"tau1": 1e300}},
                    allow_unconnected=True, model_exchange=["plant"])
    for solver, function in (("cvode", "fmi2SetContinuousStates"), ("euler", "fmi2GetDerivatives")):
        sim = Simulation(system, 1e-3, 1.0, solver=solver)
        with pytest.raises(SimulationError) as info:
            sim.run()
        e = info.value
        assert e.function == function and e.status == 3 and e.instance == "plant" and len(e.result) >= 1
        assert f"FMU instance 'plant': {function} returned fmi2Error at t=" in str(e) and "is not finite" in str(e)
        assert sim.instance_states == {"plant": "freed"}


def test_ctrl_c_inside_cvode_stops_the_run_and_cleans_up(monkeypatch):
    """A KeyboardInterrupt raised in CVode's right-hand side (a ctypes callback, where ctypes would print and
    drop it) stops CVode and is raised by the run, which closes its instances and keeps its rows."""
    from fmikit.master import model_exchange
    calls = {"n": 0}
    get_dx = model_exchange._Calls.get_dx

    def interrupted(self, p, n):
        calls["n"] += 1
        if calls["n"] == 100:
            raise KeyboardInterrupt
        return get_dx(self, p, n)

    monkeypatch.setattr(model_exchange._Calls, "get_dx", interrupted)
    system = System({"m": foreign_fmus.build("van_der_pol")}, allow_unconnected=True)
    sim = Simulation(system, 0.01, 20.0, record=["m.x0"])
    with pytest.raises(KeyboardInterrupt) as info:
        sim.run()
    assert calls["n"] == 100 and 1 < len(info.value.result) < 2001 and sim.instance_states == {"m": "freed"}
