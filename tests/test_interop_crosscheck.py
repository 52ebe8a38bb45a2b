"""FMI cross-check artefacts: produced by the documented command, and checked against the model core.

The reference outputs (<model>_ref.csv, written by fmpy.simulate_fmu of the FMU) and a re-simulation of
every FMU from the artefacts (inputs from <model>_in.csv, options from <model>_ref.opt) must both equal,
bit for bit, the model core called directly (armcore, no FMI) on the same inputs and communication points:
a wrong FMU cannot agree with a reference it wrote itself. fmpy steps from t_n by h_n = t_{n+1} - t_n
(its grid is start + n h, so h_n moves by an ulp now and then): the core is stepped the same way.
"""
import subprocess
import sys

import numpy as np
import pytest
from fmpy.util import read_csv

from armcore.plant import Plant
from armcore.reference import Reference
from cosim import direct
from cosim.crosscheck import ROOT, compare, read_opt, simulate_from

pytestmark = pytest.mark.interop

MODELS = ["ANFTSMC16", "FNTSMC17", "ProposedANFTSMC", "ReferenceTrajectory", "RobotArmPlant", "SFSMC21"]
CONTROLLERS = {"ProposedANFTSMC": "proposed", "ANFTSMC16": "anftsmc16", "FNTSMC17": "fntsmc17",
               "SFSMC21": "sfsmc21"}
STATE = ("q1", "q2", "dq1", "dq2")
REF = ("qd1", "qd2", "dqd1", "dqd2", "ddqd1", "ddqd2")


@pytest.fixture(scope="module")
def artefacts(fmus, tmp_path_factory):
    out = tmp_path_factory.mktemp("crosscheck")
    p = subprocess.run([sys.executable, str(ROOT / "cosim" / "crosscheck.py"), "--out", str(out)],
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stdout + p.stderr
    return out


def core_outputs(model, time, inputs):
    """{output: column} of the model core (no FMI) at the points ``time``, driven by ``inputs`` as fmpy
    drives the FMU: inputs of t_n held over the step from t_n, outputs read after each step."""
    steps = np.diff(time)
    if model == "ReferenceTrajectory":
        ref = Reference()
        rows = [ref.evaluate(t) for t in time]
        return {n: np.array([r[j] for r in rows]) for j, n in enumerate(REF)}
    if model == "RobotArmPlant":
        plant = Plant()
        rows = [tuple(plant.get_state())]
        for n, h in enumerate(steps):
            plant.step(time[n], h, inputs["tau1"][n], inputs["tau2"][n])
            rows.append(tuple(plant.get_state()))
        return {name: np.array([r[j] for r in rows]) for j, name in enumerate(STATE)}
    ctrl = direct.make_controller(CONTROLLERS[model])
    names = ["tau1", "tau2"] + [d[0] for d in ctrl.DIAGNOSTICS] + [s[0] for s in ctrl.STATES]

    def row(n):                      # the outputs after a step: the law at the inputs still set (those of t_n)
        tau = ctrl.torque(*(inputs[k][n] for k in STATE + REF))
        return (*tau, *ctrl.diagnostics(), *ctrl.estimates)
    rows = [row(0)]
    for n, h in enumerate(steps):
        ctrl.torque(*(inputs[k][n] for k in STATE + REF))
        ctrl.advance(h)
        rows.append(row(n))
    return {name: np.array([r[j] for r in rows]) for j, name in enumerate(names)}


def _assert_equal_to_core(result, core, model):
    assert set(result.dtype.names[1:]) == set(core), (model, result.dtype.names)
    for name in result.dtype.names[1:]:
        got, want = result[name], core[name]
        assert got.tobytes() == want.tobytes(), (model, name, np.flatnonzero(got != want)[:3])


@pytest.mark.parametrize("model", MODELS)
def test_artefacts_equal_the_model_core(artefacts, model):
    d = artefacts / model
    opts = read_opt(d / f"{model}_ref.opt")
    assert set(opts) == {"StartTime", "StopTime", "StepSize", "RelTol"}
    has_inputs = model != "ReferenceTrajectory"
    assert (d / f"{model}_in.csv").exists() == has_inputs
    inputs = read_csv(str(d / f"{model}_in.csv")) if has_inputs else None
    ref = read_csv(str(d / f"{model}_ref.csv"))
    assert ref["time"][0] == opts["StartTime"] and abs(ref["time"][-1] - opts["StopTime"]) < 1e-9
    assert len(ref) == round((opts["StopTime"] - opts["StartTime"]) / opts["StepSize"]) + 1
    assert len(ref.dtype.names) > 1
    if has_inputs:
        assert np.array_equal(inputs["time"], ref["time"])
    core = core_outputs(model, ref["time"], inputs)
    _assert_equal_to_core(ref, core, model)                        # the reference the FMU wrote
    result = simulate_from(d / f"{model}.fmu", opts, inputs)       # a re-simulation from the files alone
    assert np.array_equal(result["time"], ref["time"])
    _assert_equal_to_core(result, core, model)
    assert compare(result, ref, opts["RelTol"]) == []


def test_compare_detects_a_deviation(artefacts):
    d = artefacts / "RobotArmPlant"
    ref = read_csv(str(d / "RobotArmPlant_ref.csv"))
    bad = ref.copy()
    bad["q1"][-1] += 1e-3
    assert compare(bad, ref, 1e-6) and compare(ref, ref, 1e-6) == []
