"""Observers of the master (fmikit.master.observers): several per run, decimation, step hook, rewinding on
restore, and the gather/recording paths of the layout giving the same bits."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np  # noqa: E402
import pytest  # noqa: E402

from fmikit.master import ConfigurationError, Observer, Simulation, System, TimeSeriesObserver  # noqa: E402
from fmikit.master import algorithm  # noqa: E402
from master_fmus import master_fmus  # noqa: E402,F401 - session fixture

H, K, R, X0 = 0.1, 2.0, 3.0, 1.0
LOOP = [("plant.x", "ctrl.y"), ("ctrl.u", "plant.u")]


@pytest.fixture
def fmus(master_fmus):  # noqa: F811
    return master_fmus


def loop_system(fmus, plant=None, ctrl=None):
    return System({"plant": plant or fmus.integ, "ctrl": ctrl or fmus.ctrl}, LOOP,
                  {"plant": {"x0": X0}, "ctrl": {"k": K, "r": R}}, allow_unconnected=["plant.ival"])


def x_exact(n):
    return R + (X0 - R) * (1 - H * K) ** np.asarray(n)


class PeakObserver(Observer):
    """A custom observer: max |u| over its points and the points it saw."""

    def __init__(self, every):
        self.every = every
        self.variables = [("ctrl", "u")]
        self.points = []

    def start(self, obs):
        self.values, self.i = obs.values, obs.index[("ctrl", "u")]
        self.peak = 0.0

    def observe(self, n, t):
        self.points.append(n)
        self.peak = max(self.peak, abs(self.values[self.i]))

    def rewind(self, n):
        self.points = [p for p in self.points if p <= n]


def test_full_rate_and_decimating_recorders_and_step_hook(fmus):
    system = loop_system(fmus)
    slow = TimeSeriesObserver(system, ["ctrl.u", "plant.x0", "plant.x"], every=4)
    peak = PeakObserver(every=3)
    seen = []

    def hook(n, t):
        seen.append((n, t, len(sim.result), slow.rows))

    sim = Simulation(system, H, 2.0, record=["plant.x", "ctrl.u"], observers=[slow, peak], step_hook=hook)
    full = sim.run()
    n = np.arange(21)
    np.testing.assert_allclose(full["plant.x"], x_exact(n), rtol=0, atol=1e-12)
    dec = slow.result
    np.testing.assert_array_equal(dec.time, full.time[::4])
    np.testing.assert_array_equal(dec["plant.x"], full["plant.x"][::4])
    np.testing.assert_array_equal(dec["ctrl.u"], full["ctrl.u"][::4])
    np.testing.assert_array_equal(dec["plant.x0"], np.full(6, X0))      # an extra read, only where due
    assert peak.points == list(range(0, 21, 3))
    assert peak.peak == np.max(np.abs(full["ctrl.u"][::3]))
    # the hook runs at every point, after the observers attached before it
    assert [s[0] for s in seen] == list(range(21))
    assert all(t == 0.0 + m * H for m, t, _, _ in seen)
    assert all(rows == m + 1 and slow_rows == m // 4 + 1 for m, _, rows, slow_rows in seen)


def test_restore_rewinds_every_observer(fmus):
    system = loop_system(fmus, plant=fmus.integ_state, ctrl=fmus.ctrl_state)
    ref_slow = TimeSeriesObserver(system, ["plant.x"], every=3)
    Simulation(system, H, 2.0, record=["plant.x"], observers=[ref_slow]).run()
    slow, peak = TimeSeriesObserver(system, ["plant.x"], every=3), PeakObserver(every=5)
    with Simulation(system, H, 2.0, record=["plant.x"], observers=[slow, peak]) as sim:
        sim.advance(7)
        snap = sim.snapshot()
        sim.advance()
        sim.restore(snap)
        assert slow.rows == 3 and peak.points == [0, 5] and len(sim.result) == 8
        sim.advance()
    np.testing.assert_array_equal(slow.result.data, ref_slow.result.data)
    np.testing.assert_array_equal(slow.result.time, ref_slow.result.time)
    assert peak.points == [0, 5, 10, 15, 20]


def test_bad_observers(fmus):
    system = loop_system(fmus)
    with pytest.raises(ConfigurationError, match="is not a fmikit.master.Observer"):
        Simulation(system, H, 1.0, observers=[object()])
    with pytest.raises(ConfigurationError, match="every must be a positive integer, got 0"):
        TimeSeriesObserver(system, ["plant.x"], every=0)
    with pytest.raises(ConfigurationError, match="instance 'plant' has no variable 'nope'"):
        TimeSeriesObserver(system, ["plant.nope"])
    with pytest.raises(ConfigurationError, match="step_hook must be callable"):
        Simulation(system, H, 1.0, step_hook=3)


def chain(fmus):
    return System({"plant": fmus.integ, "gain": fmus.gain_deps, "ctrl": fmus.ctrl},
                  [("plant.x", "gain.in1"), ("plant.x", "gain.in2"), ("gain.out1", "ctrl.y"), ("ctrl.u", "plant.u")],
                  {"plant.x0": X0, "ctrl.k": K, "ctrl.r": R, "gain.g": 0.5}, allow_unconnected=["plant.ival"])


@pytest.mark.parametrize("ordering", ["dependencies", "jacobi"])
def test_gather_and_recording_paths_give_the_same_bits(fmus, monkeypatch, ordering):
    """gain.in1/in2 share one source (a gather into I); scattered recorded columns. memmove runs
    (default) and np.take (forced) must give identical rows."""
    record = ["ctrl.u", "gain.out2", "plant.x", "gain.in2", "ctrl.y", "gain.g"]
    runs = Simulation(chain(fmus), H, 1.0, ordering=ordering, record=record).run()
    monkeypatch.setattr(algorithm, "MAX_MOVE_RUNS", 0)
    sim = Simulation(chain(fmus), H, 1.0, ordering=ordering, record=record)
    assert any(st.takes for st in sim.layout.dependency_stages())
    takes = sim.run()
    np.testing.assert_array_equal(takes.data, runs.data)
    np.testing.assert_array_equal(runs["gain.in2"], runs["plant.x"])      # connected input: value transferred
    np.testing.assert_array_equal(runs["gain.g"], np.full(11, 0.5))
