"""The master (fmikit.master) on FMI 3.0 FMUs and on systems that mix FMI 2.0 and FMI 3.0 instances.

The native and Python FMI 3.0 builds of the six arm models compute the bits of their FMI 2.0 builds
(tests/test_fmi3_native.py): the four paper loops through the master must then record the same bits on
FMI 3.0 FMUs, and on a mixed system (FMI 3.0 plant, FMI 2.0 reference and controller), through the
Python loop and through the C loop, in both orderings.
"""

import numpy as np
import pytest

from conftest import host_runtime
from cosim import study
from cosim.fmu_specs import SPECS
from fmikit import binding
from fmikit.master import ConfigurationError, Observer, Simulation, SimulationError, System
from fmikit.native.cs.build import build_compiled_fmu

KEYS = ("proposed", "anftsmc16", "fntsmc17", "sfsmc21")


@pytest.fixture(scope="module")
def builds(native_fmus, native3_fmus):
    """{2: folder, 3: folder}: the native FMUs of the six arm models, FMI 2.0 (fmus/native/) and FMI 3.0
    (fmus/native/fmi3/), as cosim/build.py --native builds them (the suite's, tests/conftest.py)."""
    return {2: native_fmus["RobotArmPlant"].parent, 3: native3_fmus["RobotArmPlant"].parent}


def _paths(builds, key, plant=3, reference=3, controller=3):
    two, three = study.fmu_paths(key, builds[2]), study.fmu_paths(key, builds[3])
    return {inst: (three if version == 3 else two)[inst]
            for inst, version in (("plant", plant), ("reference", reference), ("controller", controller))}


def _run(paths, ordering, native_loop, stop=0.2, parameters=None, record=None):
    system = study.make_system(paths)
    sim = Simulation(system, study.DEFAULT_STEP, stop, ordering=ordering, native_loop=native_loop,
                     record=record or study.record_names(system), parameters=parameters)
    with sim:
        result = sim.run(close=False)
        assert (sim._native_loop is not None) == native_loop
        return result


def _assert_same(a, b):
    assert a.names == b.names and len(a) == len(b)
    assert np.asarray(a.time).tobytes() == np.asarray(b.time).tobytes()
    x, y = np.asarray(a.data), np.asarray(b.data)
    assert x.shape == y.shape and x.tobytes() == y.tobytes(), np.argwhere(x != y)[:3]


@pytest.fixture(scope="module")
def python_builds(tmp_path_factory):
    """{2: folder, 3: folder}: Python FMUs (linux64 binaries) of the six arm models, FMI 2.0 and FMI 3.0."""
    from fmikit.builder import build_fmu
    root = tmp_path_factory.mktemp("fmi3_master_python")
    for version in (2, 3):
        for name in SPECS:
            build_fmu(SPECS[name], root, fmi_version=version, runtime=host_runtime(version))
    return {2: root, 3: root / "fmi3"}


@pytest.mark.parametrize("key", KEYS)
def test_paper_loop_on_fmi3_python_fmus_and_mixed_records_the_fmi2_bits(python_builds, key):
    """0.1 s (2000 steps) on the Python FMUs: the FMI 2.0 loop, the FMI 3.0 loop and the mixed loops (FMI 3.0
    plant with FMI 2.0 reference and controller, and the other way round), Python and C step loops."""
    fmi2 = _run(_paths(python_builds, key, 2, 2, 2), "dependencies", native_loop=False, stop=0.1)
    assert len(fmi2) == 2001 and np.ptp(fmi2["plant.q1"]) > 0.001      # the loop does move
    for versions in ((3, 3, 3), (3, 2, 2), (2, 3, 3)):
        for native_loop in (False, True):
            _assert_same(fmi2, _run(_paths(python_builds, key, *versions), "dependencies", native_loop, stop=0.1))


def test_the_system_drives_each_instance_through_its_fmi_version(builds):
    system = study.make_system(_paths(builds, "proposed", plant=3, reference=2, controller=2))
    assert system.apis == {"plant": binding.FMI3, "reference": binding.FMI2, "controller": binding.FMI2}
    # the master's vocabulary: an FMI 3.0 Float64 is a Real, its independent variable is no input
    v = system._vars["plant"]
    assert v["q1"].type == "Real" and v["disturbance_on"].type == "Boolean" and v["time"].causality == "independent"
    with pytest.raises(ConfigurationError, match="unconnected inputs: plant.tau1"):
        System({"plant": _paths(builds, "proposed")["plant"]}, [])


@pytest.mark.parametrize("ordering", ["dependencies", "jacobi"])
@pytest.mark.parametrize("key", KEYS)
def test_paper_loop_on_fmi3_and_mixed_fmus_records_the_fmi2_bits(builds, key, ordering):
    """0.2 s (4000 steps): the FMI 2.0 loop (Python loop), then the FMI 2.0 loop through the C loop, the
    FMI 3.0 loop and the mixed loop (FMI 3.0 plant, FMI 2.0 reference and controller), each through the
    Python loop and the C loop: identical rows."""
    fmi2 = _run(_paths(builds, key, 2, 2, 2), ordering, native_loop=False)
    assert len(fmi2) == 4001 and np.ptp(fmi2["plant.q1"]) > 0.01      # the loop does move
    _assert_same(fmi2, _run(_paths(builds, key, 2, 2, 2), ordering, native_loop=True))
    for paths in (_paths(builds, key), _paths(builds, key, plant=3, reference=2, controller=2)):
        for native_loop in (False, True):
            _assert_same(fmi2, _run(paths, ordering, native_loop))


@pytest.mark.parametrize("native_loop", [False, True])
def test_fmi3_controller_with_fmi2_plant_and_a_boolean_parameter(builds, native_loop):
    """The other mix (FMI 2.0 plant, FMI 3.0 controller) and a Boolean parameter set on an FMI 3.0
    instance (a C bool) and recorded from it: the same bits as the FMI 2.0 system."""
    params = {"plant": {"disturbance_on": False}}
    record = ["plant.q1", "plant.q2", "controller.tau1", "controller.tau2"]
    fmi2 = _run(_paths(builds, "sfsmc21", 2, 2, 2), "dependencies", False, parameters=params, record=record)
    on = _run(_paths(builds, "sfsmc21", 2, 2, 2), "dependencies", False, record=record)
    assert fmi2["plant.q1"].tobytes() != on["plant.q1"].tobytes()       # the parameter does act
    mixed = _run(_paths(builds, "sfsmc21", plant=2, reference=3, controller=3), "dependencies", native_loop,
                 parameters=params, record=record)
    _assert_same(fmi2, mixed)
    plant3 = _run(_paths(builds, "sfsmc21", plant=3), "dependencies", False, parameters=params,
                  record=record + ["plant.disturbance_on"])
    assert list(np.unique(plant3["plant.disturbance_on"])) == [0.0]
    assert plant3["plant.q1"].tobytes() == fmi2["plant.q1"].tobytes()


def test_snapshot_and_restore_of_a_mixed_system_repeat_the_same_bits(builds):
    """fmi3GetFMUState/fmi3SetFMUState next to their FMI 2.0 twins: a restored run repeats its rows."""
    system = study.make_system(_paths(builds, "proposed", plant=3, reference=2, controller=3))
    with Simulation(system, study.DEFAULT_STEP, 0.1, record=study.record_names(system)) as sim:
        sim.advance(500)
        snap = sim.snapshot()
        first = np.array(sim.advance(1000).data[500:1501])
        sim.restore(snap)
        assert sim.n == 500
        again = np.array(sim.advance(1000).data[500:1501])
        sim.free_snapshot(snap)
    assert first.tobytes() == again.tobytes() and np.ptp(first[:, 0]) > 0


@pytest.mark.parametrize("native_loop", [False, True])
def test_an_fmi3_failure_names_the_fmi3_call_and_carries_the_fmus_message(builds, native_loop):
    """A disturbance amplitude no bound forbids but that overflows the plant's state: its fmi3DoStep
    returns an error, and the SimulationError names the instance, the FMI 3.0 function, the step and the
    reason the FMU logged (routed to this simulation by the instance environment)."""
    plant = _paths(builds, "proposed")["plant"]
    system = System({"plant": plant}, [], allow_unconnected=True)
    sim = Simulation(system, 1e-3, 0.01, parameters={"plant": {"hf_amplitude1": 1e308, "lf_amplitude1": 1e308}},
                     native_loop=native_loop)
    with pytest.raises(SimulationError) as e:
        sim.run()
    err = e.value
    assert err.instance == "plant" and err.function == "fmi3DoStep" and err.status in (3, 4), str(err)
    assert "non-finite" in str(err) and ("fmi3Error" in str(err) or "fmi3Fatal" in str(err)), str(err)
    assert sim.closed and sim.instance_states["plant"] in ("error", "fatal", "freed")


def test_ssp_round_trip_of_a_mixed_system(builds, tmp_path):
    """export_ssp of the paper loop with an FMI 3.0 plant and FMI 2.0 reference and controller (and a
    non-default parameter of each kind of component): the SSD validates, carries both FMUs as they are,
    and load_ssp gives a system that records the bits of the system it was written from."""
    import zipfile

    from fmikit.ssp import export_ssp, load_ssp, validate_ssd
    paths = _paths(builds, "proposed", plant=3, reference=2, controller=2)
    params = {"plant.disturbance_on": False, "plant.m2": 1.25}
    out = export_ssp(tmp_path / "mixed.ssp", paths, study.CONNECTIONS, parameters=params, stop_time=0.1)
    assert validate_ssd(out) == []
    with zipfile.ZipFile(out) as z:
        ssd = z.read("SystemStructure.ssd").decode()
        for inst, path in paths.items():
            assert z.read(f"resources/{path.name}") == path.read_bytes(), inst
    assert 'name="q1" kind="output"><ssc:Real unit="rad"' in ssd.replace("\n", "").replace("  ", "")
    system = load_ssp(out)
    try:
        assert system.apis == {"plant": binding.FMI3, "reference": binding.FMI2, "controller": binding.FMI2}
        assert system.parameters["plant"]["disturbance_on"] is False and system.parameters["plant"]["m2"] == 1.25
        record = study.record_names(system)
        loaded = Simulation(system, study.DEFAULT_STEP, 0.1, record=record).run()
    finally:
        import shutil
        shutil.rmtree(system.ssp_dir, ignore_errors=True)
    direct = Simulation(study.make_system(paths, {"plant": {"disturbance_on": False, "m2": 1.25}}),
                        study.DEFAULT_STEP, 0.1, record=record).run()
    _assert_same(direct, loaded)
    default = Simulation(study.make_system(paths), study.DEFAULT_STEP, 0.1, record=record).run()
    assert default["plant.q1"].tobytes() != loaded["plant.q1"].tobytes()     # the parameters were applied


@pytest.mark.parametrize("name", ["RobotArmPlant", "ProposedANFTSMC"])
def test_check_reports_an_fmi3_fmu_in_fmi3_terms_and_passes_it(builds, name):
    """fmikit.check drives the FMI 3.0 build through the FMI 3.0 calls: every check passes, with the
    dynamic ones (dependencies, FMU state and its serialization, two live instances, the default
    experiment through the master) run, not skipped."""
    from fmikit.check import check_fmu
    report = check_fmu(builds[3] / f"{name}.fmu", fmutool_result=(True, "not run here"))
    assert report.ok, report.text()
    items = {n: m for n, _, m in report.items}
    assert "not declared" not in items["canGetAndSetFMUstate"] and "byte round trip" in items["canSerializeFMUstate"]
    assert "declared dependencies visible, none hidden" in items["dependencies"]
    assert "rows" in items["default-experiment"]


@pytest.mark.parametrize("name", ["RobotArmPlant", "SFSMC21"])
def test_conformance_suite_passes_on_fmi3_fmus_with_fmi3_state_machine(builds, name):
    """Every check of fmikit.conformance on the FMI 3.0 build (a foreign state: the FMI 2.0 build's);
    the results speak FMI 3.0 and the state machine checked is FMI 3.0's."""
    from conformance_expect import assert_every_check_ran
    from fmikit.conformance import run
    results = run(builds[3] / f"{name}.fmu", foreign=builds[2] / f"{name}.fmu", cycles=50, level="strict")
    assert_every_check_ran(results, name)
    text = {r.check: r.message for r in results}
    assert "fmi3Error" in text["parameter-bounds"] and "fmi2" not in " ".join(text.values())
    assert "Step Mode" in text["state-machine"]
    assert f"state of {name}" in text["foreign-state"]


@pytest.fixture(scope="module")
def boolean_pair(tmp_path_factory):
    """A Python FMI 2.0 FMU with Boolean ports (tests/typed_fmu.py) and a native FMI 3.0 one
    (tests/bool_gate.py)."""
    import bool_gate
    from fmikit.builder import build_fmu
    out = tmp_path_factory.mktemp("boolean_pair")
    return (build_fmu("typed_fmu:SPEC", out),
            build_compiled_fmu(bool_gate.SPEC, out / "BoolGate.fmu", platforms=("linux64",), fmi_version=3))


def test_a_boolean_from_fmi3_to_fmi2_is_copied_between_their_c_types(boolean_pair):
    """gate.on_out (FMI 3.0, a C bool, true: the gate's input starts true) -> t.switch (FMI 2.0, a C
    int, set false before the run): t.switch_out follows the gate's true only through the copy between
    the two buffers (without it, t.switch would read the int buffer's initial 0). The C loop, which does
    not copy between C types, says so."""
    from fmikit.master.native_loop import NativeLoopUnavailable
    typed, gate = boolean_pair
    system = System({"gate": gate, "t": typed}, [("gate.on_out", "t.switch")], allow_unconnected=True,
                    parameters={"t": {"switch": False}})
    assert system.apis == {"gate": binding.FMI3, "t": binding.FMI2}
    rows = Simulation(system, 1e-2, 0.05, record=["gate.level", "gate.on_out", "t.switch_out"]).run()
    assert rows.names == ["gate.level"] and list(rows.columns) == ["gate.on_out", "t.switch_out"]
    assert list(rows["gate.level"]) == [1.0] * 6
    for name in rows.columns:
        assert rows[name].dtype == bool and list(rows[name]) == [True] * 6, (name, list(rows[name]))
    alone = Simulation(System({"t": typed}, [], allow_unconnected=True, parameters={"t": {"switch": False}}),
                       1e-2, 0.05, record=["t.switch_out"]).run()
    assert list(alone["t.switch_out"]) == [False] * 6          # what t does without the connection
    with pytest.raises(NativeLoopUnavailable, match="does not convert values between C types"):
        Simulation(system, 1e-2, 0.05, native_loop=True).run()


class _Seen(Observer):
    """An observer other than the recorder: (n, t, plant.q1, controller.s1) at its points."""

    def __init__(self, every):
        self.every, self.variables, self.seen = every, [("plant", "q1"), ("controller", "s1")], []

    def start(self, obs):
        self._values, self._i = obs.values, [obs.index[v] for v in self.variables]

    def observe(self, n, t):
        self.seen.append((n, t, *(float(self._values[i]) for i in self._i)))

    def rewind(self, n):
        self.seen = [s for s in self.seen if s[0] <= n]


def test_c_loop_decimation_observers_and_extra_reads_on_a_mixed_system(builds):
    """record_every 7 with an output no connection reads (an extra fmi3GetFloat64 before each row), an
    observer every 5 (the C loop's chunks end there): the C loop records and shows what the Python loop
    does."""
    system = study.make_system(_paths(builds, "proposed", plant=3, reference=2, controller=3))
    runs = []
    for native in (False, True):
        obs = _Seen(5)
        sim = Simulation(system, 5e-5, 0.1, record=["plant.q1", "controller.s2", "controller.tau1"],
                         record_every=7, observers=[obs], native_loop=native)
        with sim:
            runs.append((sim.run(close=False), obs.seen))
            assert (sim._native_loop is not None) == native
    (a, seen_a), (b, seen_b) = runs
    _assert_same(a, b)
    assert len(a) == 2000 // 7 + 1 and len(seen_a) == 401 and seen_a == seen_b
