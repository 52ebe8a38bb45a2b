"""FMI cross-check artefacts: produced by the documented command, and every FMU re-simulated from them
(fmpy.simulate_fmu, inputs from <model>_in.csv, options from <model>_ref.opt) matches <model>_ref.csv
within the .opt's RelTol."""
import subprocess
import sys

import pytest
from fmpy.util import read_csv

from cosim.crosscheck import ROOT, compare, read_opt, simulate_from

pytestmark = pytest.mark.interop

MODELS = ["ANFTSMC16", "FNTSMC17", "ProposedANFTSMC", "ReferenceTrajectory", "RobotArmPlant", "SFSMC21"]


@pytest.fixture(scope="module")
def artefacts(fmus, tmp_path_factory):
    out = tmp_path_factory.mktemp("crosscheck")
    p = subprocess.run([sys.executable, str(ROOT / "cosim" / "crosscheck.py"), "--out", str(out)],
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stdout + p.stderr
    return out


@pytest.mark.parametrize("model", MODELS)
def test_resimulate_from_artefacts(artefacts, model):
    d = artefacts / model
    opts = read_opt(d / f"{model}_ref.opt")
    assert set(opts) == {"StartTime", "StopTime", "StepSize", "RelTol"}
    has_inputs = model != "ReferenceTrajectory"
    assert (d / f"{model}_in.csv").exists() == has_inputs
    inputs = read_csv(str(d / f"{model}_in.csv")) if has_inputs else None
    ref = read_csv(str(d / f"{model}_ref.csv"))
    assert ref["time"][0] == opts["StartTime"] and abs(ref["time"][-1] - opts["StopTime"]) < 1e-9
    assert len(ref.dtype.names) > 1
    result = simulate_from(d / f"{model}.fmu", opts, inputs)
    assert compare(result, ref, opts["RelTol"]) == []


def test_compare_detects_a_deviation(artefacts):
    d = artefacts / "RobotArmPlant"
    ref = read_csv(str(d / "RobotArmPlant_ref.csv"))
    bad = ref.copy()
    bad["q1"][-1] += 1e-3
    assert compare(bad, ref, 1e-6) and compare(ref, ref, 1e-6) == []
