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
