"""Runs of the generic master (fmikit.master) on pythonfmu test FMUs with exactly known answers."""
import logging
import os
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np  # noqa: E402
import pytest  # noqa: E402
from fmpy.util import read_csv  # noqa: E402

from fmikit.master import (ConfigurationError, Simulation, SimulationError, System, binding,  # noqa: E402
                           release_extractions, simulate)
from master_fmus import master_fmus  # noqa: E402,F401 - session fixture

H, K, R, X0 = 0.1, 2.0, 3.0, 1.0
LOOP = [("plant.x", "ctrl.y"), ("ctrl.u", "plant.u")]
RECORD = ["plant.x", "plant.u", "ctrl.u", "ctrl.y", "plant.x0"]


@pytest.fixture
def fmus(master_fmus):  # noqa: F811
    return master_fmus


def loop_system(fmus, plant=None, ctrl=None, **params):
    p = {"plant.x0": X0, "ctrl.k": K, "ctrl.r": R}
    p.update({k.replace("__", "."): v for k, v in params.items()})
    return System({"plant": plant or fmus.integ, "ctrl": ctrl or fmus.ctrl}, LOOP, p,
                  allow_unconnected=["plant.ival"])


def jacobi_recurrence(n_steps, h=H, k=K, r=R, x0=X0):
    """Contract: v_0 = k(r - x_0), v_n = k(r - x_{n-1}) (read after the step), x_{n+1} = x_n + h v_n."""
    x, v = [x0], [k * (r - x0)]
    for n in range(n_steps):
        x.append(x[n] + h * v[n])
        v.append(k * (r - x[n]))
    return np.array(x), np.array(v)


def assert_cleaned(sim, fatal=()):
    assert sim.closed
    # after fmi2Fatal an instance is deliberately not freed (pythonfmu 0.7.0 crashes later if it is)
    assert sim.instance_states == {inst: "fatal" if inst in fatal else "freed" for inst in sim.system.fmus}
    # extraction folders are shared per process: releasing removes exactly those no live instance uses
    dirs = dict(zip(sim.system.fmus, sim.extract_dirs))
    assert len(dirs) == len(sim.system.fmus) and all(os.path.isdir(d) for d in dirs.values())
    release_extractions()
    for inst, d in dirs.items():
        assert os.path.exists(d) == (binding.users(d) > 0), (inst, d)
        if inst in fatal:
            assert binding.users(d) > 0


def test_dependencies_ordering_closed_form(fmus):
    sim = Simulation(loop_system(fmus), H, 2.0, record=RECORD)
    res = sim.run()
    n = np.arange(21)
    x = R + (X0 - R) * (1 - H * K) ** n
    np.testing.assert_allclose(res.time, n * H, rtol=0, atol=0)
    np.testing.assert_allclose(res["plant.x"], x, rtol=0, atol=1e-12)
    np.testing.assert_allclose(res["plant.u"], K * (R - x), rtol=0, atol=1e-12)
    np.testing.assert_array_equal(res["ctrl.u"], res["plant.u"])
    np.testing.assert_array_equal(res["ctrl.y"], res["plant.x"])
    np.testing.assert_array_equal(res["plant.x0"], np.full(21, X0))
    assert_cleaned(sim)


def test_jacobi_ordering_one_step_delay(fmus):
    res = Simulation(loop_system(fmus), H, 2.0, ordering="jacobi", record=RECORD).run()
    x, v = jacobi_recurrence(20)
    np.testing.assert_allclose(res["plant.x"], x, rtol=0, atol=1e-12)
    np.testing.assert_allclose(res["plant.u"], v, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(res["ctrl.u"], res["plant.u"])    # recorded as transferred
    # closed form: e_{n+1} = e_n - hk e_{n-1}, e_{-1} = e_0 -> roots of l^2 - l + hk
    hk = H * K
    l1, l2 = (1 + np.sqrt(1 - 4 * hk)) / 2, (1 - np.sqrt(1 - 4 * hk)) / 2
    e0, e1 = X0 - R, (1 - hk) * (X0 - R)
    b = (e1 - l1 * e0) / (l2 - l1)
    a = e0 - b
    n = np.arange(21)
    np.testing.assert_allclose(res["plant.x"], R + a * l1 ** n + b * l2 ** n, rtol=0, atol=1e-12)
    # first step identical to the dependencies ordering (initial values propagated in dependency order)
    assert res["plant.x"][1] == X0 + H * K * (R - X0)


def test_feedthrough_chain_three_fmus(fmus):
    """plant.x -> gain.in1 -> gain.out1 (feedthrough) -> ctrl.y -> ctrl.u (feedthrough) -> plant.u."""
    g = 0.5
    system = System({"plant": fmus.integ, "gain": fmus.gain_deps, "ctrl": fmus.ctrl},
                    [("plant.x", "gain.in1"), ("plant.x", "gain.in2"), ("gain.out1", "ctrl.y"),
                     ("ctrl.u", "plant.u")],
                    {"plant.x0": X0, "ctrl.k": K, "ctrl.r": R, "gain.g": g}, allow_unconnected=["plant.ival"])
    assert system.levels == {("plant", "x"): 0, ("gain", "out1"): 1, ("ctrl", "u"): 2}
    res = Simulation(system, H, 1.0, record=["plant.x", "gain.out1", "gain.out2", "ctrl.y"]).run()
    n = np.arange(11)
    x = R / g + (X0 - R / g) * (1 - H * K * g) ** n
    np.testing.assert_allclose(res["plant.x"], x, rtol=0, atol=1e-12)
    np.testing.assert_allclose(res["gain.out1"], g * x, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(res["ctrl.y"], res["gain.out1"])
    # out2 holds in2 from the previous step (no feedthrough): 0 at t0, then x_{n-1}
    np.testing.assert_allclose(res["gain.out2"], np.r_[0.0, x[:-1]], rtol=0, atol=1e-12)
    # Jacobi on the same chain: each feedthrough stage adds a delay; iterate the contract in Python
    res_j = Simulation(system, H, 1.0, ordering="jacobi", record=["plant.x", "plant.u"]).run()
    xs, y_in, u_in = [X0], g * X0, K * (R - g * X0)       # initial propagation in dependency order
    out1_read = g * X0
    for _ in range(10):
        xs.append(xs[-1] + H * u_in)                      # step all with inputs of the previous point
        out1_read, u_read = g * xs[-2], K * (R - y_in)    # read all (inputs not yet updated)
        y_in, u_in = out1_read, u_read                    # set all
    np.testing.assert_allclose(res_j["plant.x"], xs, rtol=0, atol=1e-12)


def test_record_every_and_start_time(fmus):
    sim = Simulation(loop_system(fmus), H, 2.0, start_time=1.0, record=["plant.x"], record_every=3)
    res = sim.run()
    assert len(res) == 4                                      # n = 0, 3, 6, 9 of N = 10
    np.testing.assert_array_equal(res.time, 1.0 + np.array([0, 3, 6, 9]) * H)
    x = R + (X0 - R) * (1 - H * K) ** np.array([0, 3, 6, 9])
    np.testing.assert_allclose(res["plant.x"], x, rtol=0, atol=1e-12)


def test_default_record_is_all_real_outputs(fmus):
    sim = Simulation(loop_system(fmus), H, 0.5)
    assert sim.record_names == ["plant.x", "ctrl.u"]
    res = sim.run()
    assert res.data.shape == (6, 2)


@pytest.mark.parametrize("ival, flag", [(3, True), (3, False), (0, True), (2, True)])
def test_integer_and_boolean_parameters_reach_the_fmu(fmus, ival, flag):
    """The integrator adds d = ival (2 ival when flag) to its rate: x_n = x* + (x0 - x*)(1 - hK)^n with the
    fixed point x* = R + d/K, so each value set shows in the trajectory."""
    res = Simulation(loop_system(fmus, plant__ival=ival, plant__flag=flag), H, 1.0, record=["plant.x"]).run()
    d = ival * (2.0 if flag else 1.0)
    fixed = R + d / K
    x = fixed + (X0 - fixed) * (1 - H * K) ** np.arange(11)
    np.testing.assert_allclose(res["plant.x"], x, rtol=0, atol=1e-12)


def test_csv_round_trip(fmus, tmp_path):
    res = Simulation(loop_system(fmus), H, 1.0, record=RECORD).run()
    path = res.to_csv(tmp_path / "out.csv")
    header = path.read_text().splitlines()[0]
    assert header == '"time","plant.x","plant.u","ctrl.u","ctrl.y","plant.x0"'
    traj = read_csv(path)
    assert traj.dtype.names == ("time",) + tuple(RECORD)
    np.testing.assert_array_equal(traj["time"], res.time)
    for name in RECORD:
        np.testing.assert_array_equal(traj[name], res[name])          # %.17g: bit-identical
    st = res.to_structured()
    assert st.dtype.names == traj.dtype.names


def test_a_pythonfmu_discard_asks_to_end_and_the_run_ends_there(fmus, tmp_path, caplog):
    """pythonfmu 0.7 answers fmi2GetBooleanStatus(fmi2Terminated) true after any fmi2Discard (a falsy do_step):
    by FMI 2.0 section 4.2.3 the FMU asks to end the simulation at its fmi2LastSuccessfulTime, the start of the
    refused step; the run ends there with the rows so far and a note (a discard that does not ask to end is a
    SimulationError: tests/test_master_termination.py)."""
    sim = Simulation(loop_system(fmus, plant__fail_time=0.3), H, 1.0, record=["plant.x"])
    with caplog.at_level("WARNING", logger="fmikit.master"):
        result = sim.run()
    assert len(result) == 4                                     # t = 0, 0.1, 0.2, 0.3
    np.testing.assert_allclose(result["plant.x"], R + (X0 - R) * (1 - H * K) ** np.arange(4), atol=1e-12)
    assert result.time[-1] == pytest.approx(0.3, abs=1e-12) and sim.n == 3
    assert result.note == sim.end_note and "FMU instance 'plant' (fmi2DoStep returned fmi2Discard, " \
        "fmi2GetBooleanStatus(fmi2Terminated) is true)" in result.note and "t=0.3," in result.note
    assert [r.getMessage() for r in caplog.records if r.name == "fmikit.master"] == [result.note]
    assert_cleaned(sim)
    traj = read_csv(result.to_csv(tmp_path / "partial.csv"))
    assert len(traj) == 4


def test_fatal_mid_run_frees_without_terminate(fmus):
    sim = Simulation(loop_system(fmus, plant__raise_time=0.2), H, 1.0, record=["plant.x"])
    with pytest.raises(SimulationError) as info:
        sim.run()
    e = info.value
    assert "'plant'" in str(e) and "fmi2DoStep" in str(e) and "fmi2Fatal" in str(e) and "t=0.2" in str(e)
    assert e.status == 4 and len(e.result) == 3
    assert_cleaned(sim, fatal={"plant"})
    # the process is still healthy: a fresh run afterwards works
    res = Simulation(loop_system(fmus), H, 0.5, record=["plant.x"]).run()
    assert res["plant.x"][-1] == pytest.approx(R + (X0 - R) * (1 - H * K) ** 5, abs=1e-12)


def test_keyboard_interrupt_cleans_up(fmus):
    def hook(n, t):
        if n == 5:
            raise KeyboardInterrupt

    sim = Simulation(loop_system(fmus), H, 1.0, record=["plant.x"], step_hook=hook)
    with pytest.raises(KeyboardInterrupt) as info:
        sim.run()
    assert len(info.value.result) == 6 and len(sim.result) == 6
    assert_cleaned(sim)


def test_warning_is_logged_and_run_continues(fmus, caplog):
    with caplog.at_level(logging.WARNING, logger="fmikit.master"):
        res = Simulation(loop_system(fmus, plant__warn_time=0.2), H, 0.5, record=["plant.x"]).run()
    assert len(res) == 6
    msgs = [r.getMessage() for r in caplog.records if r.levelno == logging.WARNING]
    assert any("[plant]" in m and "warning on purpose" in m for m in msgs), msgs


def test_simulate_function_writes_partial_csv(fmus, tmp_path):
    kw = dict(fmus={"plant": fmus.integ, "ctrl": fmus.ctrl}, connections=LOOP, step=H, stop_time=1.0,
              record=["plant.x"], allow_unconnected=["plant.ival"])
    res = simulate(parameters={"plant.x0": X0, "ctrl.k": K, "ctrl.r": R}, csv=tmp_path / "a.csv", **kw)
    assert len(read_csv(tmp_path / "a.csv")) == len(res) == 11
    with pytest.raises(SimulationError):
        simulate(parameters={"plant.raise_time": 0.5}, csv=tmp_path / "b.csv", **kw)
    assert len(read_csv(tmp_path / "b.csv")) == 6


def test_context_manager_and_advance(fmus):
    with Simulation(loop_system(fmus), H, 1.0, record=["plant.x"]) as sim:
        sim.advance(3)
        assert sim.n == 3 and sim.time == pytest.approx(0.3)
        sim.advance_to(0.7)
        assert sim.n == 7 and len(sim.result) == 8
    assert_cleaned(sim)


@pytest.mark.parametrize("ordering", ["dependencies", "jacobi"])
def test_snapshot_restore_bit_identical(fmus, ordering):
    system = loop_system(fmus, plant=fmus.integ_state, ctrl=fmus.ctrl_state)
    assert system.can_get_and_set_state
    reference = Simulation(system, H, 2.0, ordering=ordering, record=RECORD).run()
    with Simulation(system, H, 2.0, ordering=ordering, record=RECORD) as sim:
        sim.advance(7)
        snap = sim.snapshot()
        first = sim.advance().data.copy()
        sim.restore(snap)
        assert sim.n == 7 and len(sim.result) == 8
        second = sim.advance().data.copy()
        sim.restore(snap)                      # a snapshot can be restored more than once
        sim.advance(2)
        sim.free_snapshot(snap)
    np.testing.assert_array_equal(first, second)
    np.testing.assert_array_equal(first, reference.data)
    assert_cleaned(sim)


def test_snapshot_requires_capability(fmus):
    with Simulation(loop_system(fmus), H, 1.0) as sim:
        with pytest.raises(ConfigurationError, match="canGetAndSetFMUstate.*plant, ctrl"):
            sim.snapshot()


@pytest.mark.parametrize("order", [
    ["plant.x", "ctrl.u", "plant.x0", "plant.fail_time", "plant.raise_time", "plant.warn_time", "ctrl.k",
     "ctrl.r", "plant.u", "ctrl.y"],                                   # long runs: memmove path
    ["ctrl.r", "plant.x", "plant.warn_time", "ctrl.u", "plant.x0", "ctrl.y", "plant.fail_time", "ctrl.k",
     "plant.u", "plant.raise_time"],                                   # scattered: np.take path
])
def test_wide_recording_paths(fmus, order):
    res = Simulation(loop_system(fmus), H, 1.0, record=order, record_every=2).run()
    x = R + (X0 - R) * (1 - H * K) ** np.arange(0, 11, 2)
    expected = {"plant.x": x, "ctrl.y": x, "plant.u": K * (R - x), "ctrl.u": K * (R - x), "plant.x0": X0,
                "plant.fail_time": -1.0, "plant.raise_time": -1.0, "plant.warn_time": -1.0, "ctrl.k": K, "ctrl.r": R}
    for name in order:
        np.testing.assert_allclose(res[name], np.broadcast_to(expected[name], (6,)), rtol=0, atol=1e-12)


def test_release_gil_gives_the_same_bits(fmus):
    kept = Simulation(loop_system(fmus), H, 1.0, record=RECORD).run()
    released = Simulation(loop_system(fmus), H, 1.0, record=RECORD, release_gil=True).run()
    np.testing.assert_array_equal(released.data, kept.data)
    np.testing.assert_allclose(kept["plant.x"], R + (X0 - R) * (1 - H * K) ** np.arange(11), rtol=0, atol=1e-12)
