"""The paper's study as a scenario (cosim/scenarios/paper.toml) reproduces `python cosim/run.py`'s metrics.json."""
import json
import os
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

from cosim import campaign as cc
from cosim import study
from fmikit.campaign import load, plan, worker

ROOT = Path(__file__).resolve().parent.parent
PAPER = ROOT / "cosim" / "scenarios" / "paper.toml"
ROBUSTNESS = ROOT / "cosim" / "scenarios" / "robustness.toml"
ENV = {**os.environ, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")}


def _run_py(out, *args):
    r = subprocess.run([sys.executable, str(ROOT / "cosim" / "run.py"), "--out", str(out), "--no-figures",
                        "--fmu-dir", str(study.FMU_DIR), *args], env=ENV, cwd=ROOT, capture_output=True, text=True,
                       timeout=600)
    assert r.returncode == 0, r.stderr
    return json.loads((Path(out) / "metrics.json").read_text())["controllers"]


def _same(table_row, metrics):
    return {f"{k}{j + 1}": table_row[f"metric.{k}{j + 1}"] for k in cc.METRIC_NAMES for j in range(2)} == \
        {f"{k}{j + 1}": metrics[k][j] for k in cc.METRIC_NAMES for j in range(2)}


def test_paper_scenario_runs_are_the_study_runs(fmus, tmp_path):
    """Short horizon, in this process (no Dask): the table's metrics equal run.py's, bit for bit."""
    sc = load(PAPER, cc.SYSTEMS, ["simulation.stop_time=0.3"])
    common, runs = plan(sc, cc.SYSTEMS)
    assert [r["columns"]["system.controller"] for r in runs] == list(study.CONTROLLER_FMUS)
    assert all(r["step"] == study.DEFAULT_STEP and r["parameters"] == {} for r in runs)
    results = worker.run_runs(common, runs)
    expected = _run_py(tmp_path, "--stop-time", "0.3")
    for run, res in zip(runs, results):
        assert res["status"] == "ok", res["message"]
        key = run["columns"]["system.controller"]
        assert _same({f"metric.{k}": v for k, v in res["metrics"].items()}, expected[key])


def test_paper_scenario_reproduces_metrics_json(fmus, tmp_path):
    """The shipped scenario as it is (10 s at 5e-5 s) through the CLI on a local Dask cluster."""
    r = subprocess.run([sys.executable, str(ROOT / "cosim" / "campaign.py"), str(PAPER), "--out",
                        str(tmp_path / "campaign"), "--no-progress"], env=ENV, cwd=ROOT, capture_output=True,
                       text=True, timeout=900)
    assert r.returncode == 0, r.stderr
    df = pd.read_parquet(tmp_path / "campaign" / "runs.parquet")
    expected = _run_py(tmp_path / "study")
    assert list(df["system.controller"]) == list(expected)
    for _, row in df.iterrows():
        assert row["status"] == "ok"
        assert _same(row, expected[row["system.controller"]]), row["system.controller"]


def test_robustness_scenario_is_the_issue_s_study(fmus):
    sc = load(ROBUSTNESS, cc.SYSTEMS)
    common, runs = plan(sc, cc.SYSTEMS)
    assert {r["columns"]["system.controller"] for r in runs} == set(study.CONTROLLER_FMUS)
    assert sorted({r["step"] for r in runs}) == [1e-4, 5e-4, 1e-3]
    from armcore.arm import TRUE_ARM
    from armcore.reference import Reference
    ref = Reference()
    qd0 = ref.evaluate(0.0)
    for r in runs:
        p = r["parameters"]["plant"]
        for name in ("m1", "m2", "J1", "J2"):                      # +-30% around the paper's true arm
            assert 0.7 * TRUE_ARM[name] <= p[name] <= 1.3 * TRUE_ARM[name]
        f = r["columns"]["factor.disturbance"]
        assert 0.5 <= f <= 4.0 and p["lf_amplitude1"] == 2.0 * f and p["hf_amplitude2"] == 0.5 * f
        s = r["columns"]["factor.initial_error"]              # e(0) = s x the paper's e(0) = (0.8, -0.5) rad
        assert p["q1_start"] - qd0[0] == pytest.approx(0.8 * s, abs=1e-12)
        assert p["q2_start"] - qd0[1] == pytest.approx(-0.5 * s, abs=1e-12)
        if s == 1.0:                                          # the paper's initial state
            assert (p["q1_start"], p["q2_start"]) == pytest.approx((1.0, 1.5), abs=1e-12)
    assert sorted({r["columns"]["factor.initial_error"] for r in runs}) == [0.25, 0.5, 0.75, 1.0]


def test_paper_system_runs_native_by_default_when_the_native_fmus_exist(fmus, native_fmus, tmp_path):
    from cosim import native_build
    native_dir = native_build.native_dir(study.FMU_DIR)
    for native, folder in ((None, native_dir), (True, native_dir), (False, study.FMU_DIR)):
        spec = cc.paper_system({} if native is None else {"native": native}, ROOT)
        assert {Path(p).parent for p in spec.fmus.values()} == {folder}, native
    # a folder without native twins: Python FMUs by default, and native = true names what is missing
    (tmp_path / "fmus").mkdir()
    for p in fmus.values():
        (tmp_path / "fmus" / p.name).write_bytes(p.read_bytes())
    spec = cc.paper_system({"fmu_dir": "fmus"}, tmp_path)
    assert {Path(p).parent for p in spec.fmus.values()} == {tmp_path / "fmus"}
    with pytest.raises(cc.OptionError, match="native.*does not exist.*cosim/build.py --native"):
        cc.paper_system({"fmu_dir": "fmus", "native": True}, tmp_path)
    with pytest.raises(cc.OptionError, match="expected true or false"):
        cc.paper_system({"native": "yes"}, ROOT)


def test_native_campaign_table_equals_the_python_table_bit_for_bit(fmus, native_fmus, tmp_path):
    """The robustness scenario, shortened, through the CLI: every column but the FMU hashes is equal."""
    tables = {}
    for native in ("true", "false"):
        out = tmp_path / native
        r = subprocess.run([sys.executable, str(ROOT / "cosim" / "campaign.py"), str(ROBUSTNESS), "--out", str(out),
                            "--no-progress", "--workers", "1", "--set", f"system.native={native}",
                            "--set", "campaign.samples=2", "--set", "simulation.stop_time=0.1",
                            "--set", "campaign.grid.simulation.step=[1e-3]"],
                           env=ENV, cwd=ROOT, capture_output=True, text=True, timeout=900)
        assert r.returncode == 0, r.stderr
        tables[native] = pd.read_parquet(out / "runs.parquet")
    native, python = tables["true"], tables["false"]
    assert len(native) == 32 and set(native["status"]) == {"ok"}
    hashes = [c for c in native.columns if c.startswith("fmu.")]
    assert hashes == ["fmu.plant", "fmu.reference", "fmu.controller"]
    assert not (native[hashes].to_numpy() == python[hashes].to_numpy()).any()      # other files ...
    pd.testing.assert_frame_equal(native.drop(columns=hashes), python.drop(columns=hashes), check_exact=True)
