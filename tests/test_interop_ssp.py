"""SSP 1.0 export of the paper's system: schema-valid, read by fmpy, run by our master and by libcosim."""
import subprocess
import sys
import zipfile

import numpy as np
import pytest

from fmikit.master import simulate
from cosim.ssp import (ROOT, STATE, TORQUE, export_ssp, libcosim_run, paper_connections,
                       paper_fmus, read_ssp, run_ssp, validate_ssd)

pytestmark = pytest.mark.interop

RECORD = [f"plant.{n}" for n in STATE] + [f"controller.{n}" for n in TORQUE] + ["reference.qd1"]
STEP_NS = 1953125
H = STEP_NS * 1e-9


@pytest.fixture(scope="module")
def ssp(fmus, tmp_path_factory):
    out = tmp_path_factory.mktemp("ssp") / "paper.ssp"
    p = subprocess.run([sys.executable, str(ROOT / "cosim" / "ssp.py"), "export", "--controller", "proposed",
                        "--out", str(out)], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stdout + p.stderr
    return out


def test_ssd_validates_against_fmpy_schema(ssp, tmp_path):
    assert validate_ssd(ssp) == []
    with zipfile.ZipFile(ssp) as z:
        names = set(z.namelist())
        xml = z.read("SystemStructure.ssd").decode()
    assert {"SystemStructure.ssd", "resources/RobotArmPlant.fmu", "resources/ReferenceTrajectory.fmu",
            "resources/ProposedANFTSMC.fmu"} <= names
    bad = tmp_path / "SystemStructure.ssd"
    bad.write_text(xml.replace('kind="input"', 'kind="sideways"', 1))
    assert validate_ssd(bad)


def test_ssd_content(ssp):
    fmus, connections, parameters, times, tmp = read_ssp(ssp)   # fmpy.ssp.read_ssd(validate=True)
    assert set(fmus) == {"plant", "reference", "controller"}
    assert sorted(connections) == sorted(paper_connections())
    assert parameters["plant.q1_start"] == 1.0 and parameters["plant.disturbance_on"] is True
    assert "controller.nominal.m1" in parameters
    assert times == (0.0, 10.0)


def test_our_master_runs_the_ssp(ssp):
    from_ssp = run_ssp(ssp, 1e-3, 1.0, record=RECORD)
    direct = simulate(paper_fmus("proposed"), paper_connections(), step=1e-3, stop_time=1.0, record=RECORD)
    for k in RECORD:
        assert np.array_equal(from_ssp[k], direct[k]), k


def test_libcosim_runs_the_ssp_like_our_master(ssp):
    t, lc = libcosim_run(ssp, STEP_NS, 1.0, RECORD)
    ours = run_ssp(ssp, H, 1.0, ordering="jacobi", record=RECORD)
    assert len(t) == len(ours) == 513
    # h = 1/512 s is exact in binary and in libcosim's nanoseconds: identical inputs to every step, so the
    # two masters agree bit for bit (tests/test_interop_libcosim.py)
    for k in RECORD:
        assert lc[k].tobytes() == np.asarray(ours[k]).tobytes(), (k, np.max(np.abs(lc[k] - ours[k])))


def test_ssp_parameter_values_are_applied(fmus, tmp_path):
    out = export_ssp(tmp_path / "p.ssp", "proposed", parameters={"plant.q1_start": 0.5, "plant.q2_start": -0.25})
    assert validate_ssd(out) == []
    _, lc = libcosim_run(out, STEP_NS, 0.01, ["plant.q1", "plant.q2"])
    ours = run_ssp(out, H, 0.01953125, ordering="jacobi", record=["plant.q1", "plant.q2"])
    assert lc["plant.q1"][0] == ours["plant.q1"][0] == 0.5
    assert lc["plant.q2"][0] == ours["plant.q2"][0] == -0.25
