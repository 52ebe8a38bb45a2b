"""The master's C step loop (fmikit/master/native_loop.c) against its Python loop: the same recorded bits,
the same observer calls, the same errors, on native FMUs and on the Python FMUs."""
import numpy as np
import pytest

from fmikit.master import Observer, Simulation, SimulationError


class Calls(Observer):
    """Records (n, t, plant.q1) at its points: what an observer other than the recorder saw."""

    def __init__(self, every):
        self.every = every
        self.variables = [("plant", "q1"), ("controller", "s1")]
        self.seen = []

    def start(self, obs):
        self._values, self._i = obs.values, (obs.index[self.variables[0]], obs.index[self.variables[1]])

    def observe(self, n, t):
        self.seen.append((n, t, float(self._values[self._i[0]]), float(self._values[self._i[1]])))


def _system(fmu_dir, key="proposed"):
    from cosim import study
    return study.make_system(study.fmu_paths(key, fmu_dir))


def _run(system, native_loop, ordering, stop, record_every=1, observers=(), parameters=None, record=None):
    from cosim import study
    sim = Simulation(system, study.DEFAULT_STEP, stop, ordering=ordering, record_every=record_every,
                     record=record if record is not None else study.record_names(system),
                     observers=observers, native_loop=native_loop, parameters=parameters)
    with sim:
        res = sim.run(close=False)
        assert (sim._native_loop is not None) == bool(native_loop)
        return res, sim.n


def _assert_same(a, b):
    assert a.names == b.names and len(a) == len(b)
    assert np.array_equal(a.time, b.time)
    for name in a.names:                          # every column, bit for bit (NaN never recorded here)
        assert a[name].tobytes() == b[name].tobytes(), (name, np.argwhere(a[name] != b[name])[:3])


@pytest.mark.parametrize("ordering", ["dependencies", "jacobi"])
@pytest.mark.parametrize("key", ["proposed", "sfsmc21"])
def test_native_fmus_c_loop_records_the_python_loops_bits(native_fmus, key, ordering):
    system = _system(native_fmus["RobotArmPlant"].parent, key)
    py, n_py = _run(system, False, ordering, 0.5)
    c, n_c = _run(system, True, ordering, 0.5)
    assert n_py == n_c == 10000 and len(c) == 10001
    _assert_same(py, c)


@pytest.mark.parametrize("ordering", ["dependencies", "jacobi"])
def test_python_fmus_c_loop_records_the_python_loops_bits(fmus, ordering):
    """The pythonfmu binary takes the GIL itself: the C loop can drive it (PyDLL keeps the GIL)."""
    system = _system(fmus["RobotArmPlant"].parent)
    _assert_same(_run(system, False, ordering, 0.05)[0], _run(system, True, ordering, 0.05)[0])


def test_decimation_observers_and_extra_reads_as_in_the_python_loop(native_fmus):
    """record_every 7 with a variable no connection reads (an extra read before each row), an observer
    every 5 and one every 13 (chunks end there), a step hook: same rows, same calls, same values seen."""
    system = _system(native_fmus["RobotArmPlant"].parent)
    rec = ["plant.q1", "controller.s2", "controller.tau1"]
    runs = []
    for native in (False, True):
        obs = [Calls(5), Calls(13)]
        hook = []
        sim = Simulation(system, 5e-5, 0.1, record=rec, record_every=7, observers=obs, native_loop=native,
                         step_hook=lambda n, t: hook.append((n, t)))
        runs.append((sim.run(), obs[0].seen, obs[1].seen, hook))
    (a, *seen_py), (b, *seen_c) = runs
    _assert_same(a, b)
    assert len(a) == 2000 // 7 + 1
    assert seen_py == seen_c
    assert len(seen_c[0]) == 401 and len(seen_c[2]) == 2001


def test_advance_in_pieces_and_snapshot_restore(native_fmus):
    system = _system(native_fmus["RobotArmPlant"].parent)
    full, _ = _run(system, False, "dependencies", 0.05, record_every=3)
    sim = Simulation(system, 5e-5, 0.05, record=full.names, record_every=3, native_loop=True)
    with sim:
        sim.advance(101)
        snap = sim.snapshot()
        sim.advance(250)
        sim.restore(snap)
        assert sim.n == 101
        res = sim.advance()
        _assert_same(full, res)


@pytest.mark.parametrize("fmu_kind", ["native", "python"])
def test_a_failing_step_stops_both_loops_alike(fmus, native_fmus, fmu_kind):
    """A controller gain that drives the plant state to infinity: fmi2DoStep of the plant returns
    fmi2Error mid-run; both loops raise the same SimulationError with the same partial rows."""
    d = (native_fmus if fmu_kind == "native" else fmus)["RobotArmPlant"].parent
    system = _system(d)
    errors = []
    for native in (False, True):
        with pytest.raises(SimulationError) as e:
            _run(system, native, "dependencies", 0.1, parameters={"controller": {"a3": 100.0, "epsilon": 1e-12}})
        errors.append(e.value)
    py, c = errors
    assert str(py) == str(c) and "(step 91 of 2000)" in str(c)
    assert (c.instance, c.function, c.time, c.status) == (py.instance, py.function, py.time, py.status)
    assert c.instance == "plant" and c.function == "fmi2DoStep"
    _assert_same(py.result, c.result)
    assert len(c.result) == 92


def test_used_automatically_only_when_no_fmu_needs_python(fmus, native_fmus):
    from cosim import study
    nat = _system(native_fmus["RobotArmPlant"].parent)
    mixed = study.make_system({"plant": native_fmus["RobotArmPlant"], "reference": native_fmus["ReferenceTrajectory"],
                               "controller": fmus["ProposedANFTSMC"]})
    for system, expected in ((nat, True), (mixed, False)):
        sim = Simulation(system, 5e-5, 1e-3)
        with sim:
            sim.initialize()
            assert (sim._native_loop is not None) is expected
    with Simulation(nat, 5e-5, 1e-3, native_loop=False) as sim:
        sim.initialize()
        assert sim._native_loop is None


def test_chunks_shorter_than_the_run_change_nothing(native_fmus, monkeypatch):
    """The C loop returns to Python every MAX_CHUNK steps (for Ctrl-C): chunk ends that are not
    observer points, with a decimation that does not divide the chunk, record the same rows."""
    from fmikit.master import native_loop
    system = _system(native_fmus["RobotArmPlant"].parent)
    py, _ = _run(system, False, "jacobi", 0.5, record_every=7)
    monkeypatch.setattr(native_loop, "MAX_CHUNK", 1000)
    c, n = _run(system, True, "jacobi", 0.5, record_every=7)
    assert n == 10000
    _assert_same(py, c)
