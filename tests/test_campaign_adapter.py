"""The engine's one call into the master: runs on one reused System with per-run parameters equal the runs
of a fresh System each, bit for bit."""
import numpy as np

from cosim import study
from fmikit.campaign import adapter
from fmikit.master import simulate as master_simulate

RECORD = ["plant.q1", "plant.q2", "controller.tau1", "controller.tau2"]


def test_reused_system_gives_the_fresh_master_s_runs(fmus):
    paths = {k: str(v) for k, v in study.fmu_paths("sfsmc21", fmus["RobotArmPlant"].parent).items()}
    systems = []
    for m1 in (0.4, 0.6, 0.7):
        params = {"plant": {"m1": m1, "q1_start": 0.9}}
        got = adapter.simulate(paths, study.CONNECTIONS, params, 1e-3, 0.05, record=RECORD)
        ref = master_simulate(paths, study.CONNECTIONS, 1e-3, 0.05, parameters=params, record=RECORD)
        assert got.names == ref.names and np.array_equal(got.time, ref.time)
        for n in RECORD:
            assert np.array_equal(got[n], ref[n]), (m1, n)
        systems.append(adapter._system(paths, study.CONNECTIONS))
    assert systems[0] is systems[1] is systems[2]           # one System for every run of this process
    assert got["plant.q1"][0] == 0.9


def test_a_freed_instance_s_library_is_loaded_once_and_unloaded_with_its_extraction(fmus):
    """Instances of later runs reuse the loaded library (fmpy's slave) of freed ones, and their results
    equal a first run's bit for bit; release_extractions unloads the libraries with the folders."""
    from fmikit.master import Simulation, binding, release_extractions
    paths = {k: str(v) for k, v in study.fmu_paths("proposed", fmus["RobotArmPlant"].parent).items()}
    system = adapter._system(paths, study.CONNECTIONS)
    release_extractions()
    assert not any(k[0] in binding._extracted.values() for k in binding._idle_slaves)
    slaves, results = [], []
    for _ in range(3):
        sim = Simulation(system, 1e-3, 0.05, record=RECORD, parameters={"plant": {"m1": 0.55}})
        results.append(sim.run())
        slaves.append({name: inst.slave for name, inst in sim._instances.items()})
    for name in slaves[0]:
        assert slaves[0][name] is slaves[1][name] is slaves[2][name], name
    for r in results[1:]:
        for n in RECORD:
            assert np.array_equal(r[n], results[0][n]), n
    folders = set(binding._extracted.values())
    assert {k[0] for k in binding._idle_slaves} >= folders and len(folders) == 3
    unloaded = []
    for s in slaves[0].values():
        def counted(real=s.freeLibrary):
            unloaded.append(1)
            return real()
        s.freeLibrary = counted
    assert set(release_extractions()) >= folders
    assert len(unloaded) == 3 and not any(k[0] in folders for k in binding._idle_slaves)
