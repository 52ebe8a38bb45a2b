"""The paper study (cosim/study.py, cosim/run.py): FMU loop == direct core loop, run.py end to end, step study."""
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from fmpy.util import read_csv

from armcore.plant import Plant
from armcore.reference import Reference
from cosim import direct, study

ROOT = Path(__file__).resolve().parent.parent
RUN = ROOT / "cosim" / "run.py"
KEYS = list(study.CONTROLLER_FMUS)
CSV_COLUMNS = ("time", "q1", "q2", "dq1", "dq2", "qd1", "qd2", "dqd1", "dqd2", "tau1", "tau2")
FIGS = ("fig1_position_tracking.png", "fig2_velocity_tracking.png", "fig3_tracking_errors.png",
        "fig4_control_torques.png", "fig5_adaptive_estimates.png", "fig6_positions_comparison.png",
        "fig7_torques_comparison.png")
METRIC_KEYS = ("iae", "isv", "t_adj", "peak_torque", "chattering")


@pytest.mark.parametrize("algorithm", study.ALGORITHMS)
@pytest.mark.parametrize("key", KEYS)
def test_fmu_loop_equals_direct_core_loop(fmus, key, algorithm):
    """Same step, same ordering, 0.1 s: every recorded column agrees to 1e-12 (relative to max(1, |value|)).

    Not bit for bit: the reference FMU evaluates Eq. 50 at its own accumulated time (ulp differences in
    qd), which the high-gain laws amplify to ~1e-16 relative in tau. With the reference at the FMU's times
    the two loops agree bit for bit (next test).
    """
    h = study.DEFAULT_STEP
    r = study.run_controller(key, step=h, stop_time=0.1, algorithm=algorithm)
    d = direct.simulate(key, step=h, stop_time=0.1, ordering=algorithm)
    assert set(r["data"]) == set(d)
    assert len(r["data"]["time"]) == len(d["time"]) == 2001
    for name, ref in d.items():
        err = np.abs(r["data"][name] - ref) / np.maximum(1.0, np.abs(ref))
        assert err.max() <= 1e-12, (key, algorithm, name, err.max())


def core_loop_at_fmu_times(key, ordering, h, n_steps):
    """The loop of cosim.direct (docs/ARCHITECTURE.md, "Timing contract") with the reference evaluated where
    the reference FMU evaluates it: at its own time t_{n-1} + h after a step (the slave advances its time by
    the step it is given), not at n h."""
    plant, ref, ctrl = Plant(), Reference(), direct.make_controller(key)
    rows = []

    def record(t, x, r, tau):
        rows.append((t, *x, *r, *tau, *ctrl.diagnostics(), *ctrl.estimates))
    if ordering == "dependencies":
        for n in range(n_steps + 1):
            t = n * h
            r = ref.evaluate(0.0 if n == 0 else (n - 1) * h + h)
            x = tuple(plant.get_state())
            tau = ctrl.torque(*x, *r)
            record(t, x, r, tau)
            if n < n_steps:
                ctrl.advance(h)
                plant.step(t, h, *tau)
        return np.array(rows)
    r, x = ref.evaluate(0.0), tuple(plant.get_state())
    inputs, tau_in = (x, r), ctrl.torque(*x, *r)
    record(0.0, x, r, tau_in)
    for n in range(n_steps):
        t = n * h
        ctrl.torque(*inputs[0], *inputs[1])
        ctrl.advance(h)
        plant.step(t, h, *tau_in)
        r_out, x_out = ref.evaluate(t + h), tuple(plant.get_state())
        tau_out = ctrl.torque(*inputs[0], *inputs[1])
        inputs, tau_in = (x_out, r_out), tau_out
        ctrl.torque(*x_out, *r_out)
        record((n + 1) * h, x_out, r_out, tau_in)
    return np.array(rows)


@pytest.mark.parametrize("algorithm", study.ALGORITHMS)
@pytest.mark.parametrize("key", KEYS)
def test_fmu_loop_equals_core_loop_at_fmu_times_bit_for_bit(fmus, key, algorithm):
    """The FMU loop (0.1 s at the default step) and the model core in the same timing, every recorded
    value bit for bit: the FMI layer adds nothing to the arithmetic."""
    h = study.DEFAULT_STEP
    r = study.run_controller(key, step=h, stop_time=0.1, algorithm=algorithm)["data"]
    want = core_loop_at_fmu_times(key, algorithm, h, 2000)
    names = direct.column_names(direct.make_controller(key))
    assert set(r) == set(names)
    got = np.column_stack([r[n] for n in names])
    assert got.shape == want.shape == (2001, len(names))
    bad = {n: int(np.count_nonzero(got[:, j] != want[:, j])) for j, n in enumerate(names)}
    assert got.tobytes() == want.tobytes(), bad


def _run(*args, timeout=120):
    return subprocess.run([sys.executable, str(RUN), *map(str, args)], capture_output=True, text=True,
                          timeout=timeout, cwd=str(ROOT))


def test_run_py_end_to_end(fmus, tmp_path):
    out = tmp_path / "res"
    p = _run("--stop-time", 0.05, "--out", out)
    assert p.returncode == 0, p.stderr
    assert "Table 3" in p.stdout and "Section 4.2" in p.stdout
    for key in KEYS:
        rows = read_csv(str(out / f"{key}.csv"))
        for c in CSV_COLUMNS:
            assert c in rows.dtype.names, (key, c)
        assert rows["time"][0] == 0.0 and abs(rows["time"][-1] - 0.05) < 1e-12
    doc = json.loads((out / "metrics.json").read_text())
    assert set(doc) == {"step", "stop_time", "algorithm", "controllers"}
    assert doc["step"] == study.DEFAULT_STEP and doc["stop_time"] == 0.05 and doc["algorithm"] == "dependencies"
    assert set(doc["controllers"]) == set(KEYS)
    for m in doc["controllers"].values():
        for k in METRIC_KEYS:
            assert len(m[k]) == 2 and all(isinstance(x, float) and np.isfinite(x) for x in m[k]), k
    for f in FIGS:
        assert (out / f).stat().st_size > 10_000, f


def test_run_py_step_study(fmus, tmp_path):
    out = tmp_path / "steps"
    p = _run("--steps", "1e-3,5e-4", "--stop-time", 0.02, "--controllers", "proposed,sfsmc21", "--out", out)
    assert p.returncode == 0, p.stderr
    lines = (out / "steps.csv").read_text().splitlines()
    assert lines[0].startswith("step,controller,IAE1,IAE2,t_adj1")
    assert len(lines) == 1 + 2 * 2
    assert (out / "steps.md").read_text().startswith("| step | controller |")
    for f in ("steps_metrics.png", "steps_torques.png"):
        assert (out / f).stat().st_size > 10_000
    for h in ("0.001", "0.0005"):
        doc = json.loads((out / f"h={h}" / "metrics.json").read_text())
        assert doc["step"] == float(h) and set(doc["controllers"]) == {"proposed", "sfsmc21"}


# ---- error UX: one line on stderr, exit code 1, no traceback ------------------------------------------------

def _assert_one_line_error(p, *fragments):
    assert p.returncode == 1, (p.returncode, p.stdout, p.stderr)
    err = p.stderr.strip()
    assert "Traceback" not in p.stderr
    assert len(err.splitlines()) == 1, p.stderr
    assert err.startswith("run.py: error: ")
    for f in fragments:
        assert f in err, (f, err)
    return err


@pytest.fixture
def fmu_copy(fmus, tmp_path):
    d = tmp_path / "fmus"
    d.mkdir()
    for name, path in fmus.items():
        (d / path.name).write_bytes(path.read_bytes())
    return d


def test_missing_fmu(fmu_copy, tmp_path):
    (fmu_copy / "RobotArmPlant.fmu").unlink()
    p = _run("--fmu-dir", fmu_copy, "--controllers", "proposed", "--stop-time", 0.01, "--out", tmp_path / "o")
    _assert_one_line_error(p, "RobotArmPlant.fmu", "does not exist")


def test_corrupt_fmu(fmu_copy, tmp_path):
    (fmu_copy / "SFSMC21.fmu").write_bytes(b"this is not a zip archive")
    p = _run("--fmu-dir", fmu_copy, "--controllers", "sfsmc21", "--stop-time", 0.01, "--out", tmp_path / "o")
    _assert_one_line_error(p, "sfsmc21", "SFSMC21.fmu")


def test_model_description_does_not_parse(fmus, tmp_path):
    import zipfile
    bad = tmp_path / "BadPlant.fmu"
    with zipfile.ZipFile(fmus["RobotArmPlant"]) as src, zipfile.ZipFile(bad, "w") as dst:
        for info in src.infolist():
            data = src.read(info.filename)
            if info.filename == "modelDescription.xml":
                data = data[: len(data) // 2]           # truncated XML
            dst.writestr(info, data)
    p = _run("--plant-fmu", bad, "--controllers", "proposed", "--stop-time", 0.01, "--out", tmp_path / "o")
    _assert_one_line_error(p, "modelDescription.xml is not well-formed XML", "BadPlant.fmu")


def test_bad_connection(fmus, tmp_path):
    # a "plant" without q1..dq2 outputs / tau inputs
    p = _run("--plant-fmu", fmus["ReferenceTrajectory"], "--controllers", "fntsmc17", "--stop-time", 0.01,
             "--out", tmp_path / "o")
    _assert_one_line_error(p, "connection", "plant")


def test_invalid_parameter_value(fmus, tmp_path):
    p = _run("--param", "plant.m1=-1", "--controllers", "proposed", "--stop-time", 0.01, "--out", tmp_path / "o")
    _assert_one_line_error(p, "parameter plant.m1 = -1.0 kg is outside the allowed range (0.0, +inf) (min of RobotArmPlant)")


def test_invalid_controller_parameter_value_and_unknown_name(fmus, tmp_path):
    p = _run("--param", "controller.r2=3", "--controllers", "proposed", "--stop-time", 0.01, "--out", tmp_path / "o")
    _assert_one_line_error(p, "parameter controller.r2 = 3.0 is outside the allowed range (1.0, 2.0) (min/max of ProposedANFTSMC)")
    p = _run("--param", "plant.nope=1", "--controllers", "proposed", "--stop-time", 0.01, "--out", tmp_path / "o")
    _assert_one_line_error(p, "parameter plant.nope: instance 'plant' has no variable 'nope'")
    p = _run("--param", "plant.m1=abc", "--controllers", "proposed", "--stop-time", 0.01, "--out", tmp_path / "o")
    _assert_one_line_error(p, "abc")
    p = _run("--param", "ctrl.k=1", "--controllers", "proposed", "--stop-time", 0.01, "--out", tmp_path / "o")
    _assert_one_line_error(p, "unknown instance 'ctrl' (known: plant, reference, controller)")


def test_parameters_are_checked_before_any_worker_starts(fmus, tmp_path, monkeypatch, capsys):
    from cosim import run

    def no_workers(*args, **kwargs):
        raise AssertionError("a run was started")

    monkeypatch.setattr(run, "run_jobs", no_workers)
    code = run.main(["--fmu-dir", str(fmus["RobotArmPlant"].parent), "--controllers", "proposed,sfsmc21",
                     "--param", "controller.nominal.m2=-2", "--stop-time", "0.01", "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert code == 1 and "run was started" not in err
    assert err.strip() == "run.py: error: proposed: parameter controller.nominal.m2 = -2.0 kg is outside the allowed range " \
                          "(0.0, +inf) (min of ProposedANFTSMC)"


def test_fmu_error_during_run_writes_partial_results(fmus, tmp_path):
    out = tmp_path / "o"
    # k = 1e5 with h = 5e-5: the discrete loop is unstable, the plant state overflows after a few steps
    p = _run("--param", "controller.k=1e5", "--controllers", "anftsmc16", "--stop-time", 0.01, "--out", out)
    err = _assert_one_line_error(p, "fmi2DoStep", "fmi2Error", str(out / "anftsmc16.csv"))
    assert "non-finite" in err
    rows = read_csv(str(out / "anftsmc16.csv"))
    assert 1 < len(rows) < 200 and rows["time"][0] == 0.0


def test_debug_shows_traceback(fmu_copy, tmp_path):
    (fmu_copy / "RobotArmPlant.fmu").unlink()
    p = _run("--fmu-dir", fmu_copy, "--controllers", "proposed", "--stop-time", 0.01, "--debug",
             "--out", tmp_path / "o")
    assert p.returncode != 0 and "Traceback" in p.stderr
