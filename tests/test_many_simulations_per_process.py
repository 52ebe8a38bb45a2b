"""Several paper-loop simulations in one fresh Python process, 20 processes in a row: every one exits 0.

pythonfmu's export library aborted such processes at exit now and then (a use-after-free in its unload
hook, "corrupted double-linked list", exit 134); the FMU binary now owns the FMI API and leaves nothing to
run at exit."""
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
RUNS = 20


def test_twenty_processes_each_running_several_simulations_exit_cleanly(fmus, tmp_path):
    # 3 steps x 4 controllers: 12 simulations a process, each instantiating and freeing the three FMUs; the
    # exit path is what failed, so the steps are coarse (1 000 steps at most): the loading is what counts
    cmd = [sys.executable, str(ROOT / "cosim" / "run.py"), "--steps", "1e-4,2e-4,5e-4", "--stop-time", "0.1",
           "--jobs", "1", "--no-figures", "--fmu-dir", str(next(iter(fmus.values())).parent)]
    codes = []
    for k in range(RUNS):
        r = subprocess.run(cmd + ["--out", str(tmp_path / f"run{k}")], capture_output=True, text=True, timeout=300)
        codes.append(r.returncode)
        assert r.returncode == 0, f"run {k}: exit {r.returncode}\n{r.stdout[-2000:]}\n{r.stderr[-4000:]}"
    assert codes == [0] * RUNS
    for k in range(RUNS):                       # every process ran its 12 simulations
        assert len((tmp_path / f"run{k}" / "steps.csv").read_text().splitlines()) == 1 + 12
