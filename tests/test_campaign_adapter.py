"""The engine's one call into the master: runs on one reused System with per-run parameters equal the runs
of a fresh System each, bit for bit."""
from pathlib import Path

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


def test_a_freed_instance_s_library_is_loaded_once_and_unloaded_with_its_extraction(fmus, tmp_path):
    """Instances of later runs reuse the loaded library (fmpy's slave) of freed ones, and their results
    equal a first run's bit for bit; release_extractions unloads the libraries with the folders."""
    import shutil

    from fmikit.master import Simulation, binding, release_extractions
    # copies of the FMUs: extractions of their own (an earlier test of this process may hold an instance of
    # the shared FMUs for good, e.g. one that returned fmi2Fatal, which is never freed)
    paths = {k: shutil.copy(v, tmp_path / Path(v).name)
             for k, v in study.fmu_paths("proposed", fmus["RobotArmPlant"].parent).items()}
    system = adapter._system({k: str(v) for k, v in paths.items()}, study.CONNECTIONS)
    slaves, results, folders = [], [], set()
    for _ in range(3):
        sim = Simulation(system, 1e-3, 0.05, record=RECORD, parameters={"plant": {"m1": 0.55}})
        results.append(sim.run())
        slaves.append({name: inst.slave for name, inst in sim._instances.items()})
        folders |= {inst.folder for inst in sim._instances.values()}
    for name in slaves[0]:
        assert slaves[0][name] is slaves[1][name] is slaves[2][name], name
    for r in results[1:]:
        for n in RECORD:
            assert np.array_equal(r[n], results[0][n]), n
    assert len(folders) == 3 and {k[0] for k in binding._idle_slaves} >= folders
    unloaded = []
    for s in slaves[0].values():
        def counted(real=s.freeLibrary):
            unloaded.append(1)
            return real()
        s.freeLibrary = counted
    assert set(release_extractions()) >= folders
    assert len(unloaded) == 3 and not any(k[0] in folders for k in binding._idle_slaves)


def test_a_run_on_native_fmus_is_one_call_into_the_c_loop(native_fmus, monkeypatch):
    """No Python per macro step: the master hands the whole run to its C loop (one call for 2 000 steps),
    and its Python step loop never runs; the rows equal the Python loop's bit for bit."""
    from fmikit.master import Simulation, native_loop
    paths = {k: str(v) for k, v in study.fmu_paths("proposed", native_fmus["RobotArmPlant"].parent).items()}
    calls = []
    run = native_loop.NativeLoop.run
    monkeypatch.setattr(native_loop.NativeLoop, "run", lambda self, *a: calls.append(a) or run(self, *a))
    got = adapter.simulate(paths, study.CONNECTIONS, {"plant": {"m1": 0.6}}, 1e-4, 0.2, record=RECORD)
    assert len(calls) == 1 and calls[0][:2] == (0, 0) and calls[0][3] == 2000 and len(got) == 2001
    ref = Simulation(adapter._system(paths, study.CONNECTIONS), 1e-4, 0.2, record=RECORD,
                     parameters={"plant": {"m1": 0.6}}, native_loop=False).run()
    assert len(calls) == 1 and got.data.tobytes() == ref.data.tobytes()
