"""The engine's one call into the master: per-run parameters on reused FMUs give the runs a fresh master
gives, bit for bit, with each FMU extracted (its library loaded) once per process."""
import numpy as np

from cosim import study
from fmikit.campaign import adapter, worker
from fmikit.master import simulate as master_simulate

RECORD = ["plant.q1", "plant.q2", "controller.tau1", "controller.tau2"]


def test_reused_fmus_give_the_fresh_master_s_runs(fmus):
    paths = {k: str(v) for k, v in study.fmu_paths("sfsmc21", fmus["RobotArmPlant"].parent).items()}
    before = {p.split("/binaries/")[0] for p in worker.loaded_fmu_binaries()}
    for m1 in (0.4, 0.6, 0.7):
        params = {"plant": {"m1": m1, "q1_start": 0.9}, "controller": {}}
        got = adapter.simulate(paths, study.CONNECTIONS, params, 1e-3, 0.05, record=RECORD,
                               extracted=worker.extracted)
        ref = master_simulate(paths, study.CONNECTIONS, 1e-3, 0.05,
                              parameters={f"plant.{k}": v for k, v in params["plant"].items()}, record=RECORD)
        assert got.names == ref.names and np.array_equal(got.time, ref.time)
        for n in RECORD:
            assert np.array_equal(got[n], ref[n]), (m1, n)
    folders = {p.split("/binaries/")[0] for p in worker.loaded_fmu_binaries()} - before
    # the reference runs may extract afresh each time; the adapter's runs add 3 folders in all
    ours = [f for f in folders if not any(f"cosim_{i}_" in f for i in ("plant", "reference", "controller"))]
    assert len(ours) <= 3, ours
