"""Progress on stderr (fmikit.campaign.Progress), also used by cosim/run.py."""
import io
import os
import pty
import subprocess
import sys
from pathlib import Path

from fmikit.campaign import Progress

ROOT = Path(__file__).resolve().parent.parent


class _Tty(io.StringIO):
    def isatty(self):
        return True


def test_terminal_line_is_rewritten_with_rate_and_time_left():
    s = _Tty()
    p = Progress(10, stream=s, already=2, interval=0.0)
    p.update(ok=3)
    p.update(failed=1)
    text = s.getvalue()
    assert text.count("\r") == 2 and "\n" not in text
    last = text.split("\r")[-1]
    assert last.startswith("6/10 runs done, 1 failed (2 from before), ") and "runs/s" in last and "left" in last
    p.close()
    assert s.getvalue().endswith("\n") and "10/10" not in s.getvalue()


def test_pipe_gets_whole_lines_at_most_every_log_interval():
    s = io.StringIO()
    p = Progress(4, stream=s, log_interval=3600.0)
    for _ in range(4):
        p.update(ok=1)
    p.close()
    lines = s.getvalue().splitlines()
    assert lines[0].startswith("1/4 runs done, 0 failed") and lines[-1].startswith("4/4 runs done, 0 failed")
    assert len(lines) == 2 and "left" not in lines[-1]


def test_disabled_prints_nothing():
    s = _Tty()
    p = Progress(3, stream=s, enabled=False)
    p.update(ok=3)
    p.close()
    assert s.getvalue() == ""


def test_run_py_shows_progress_on_a_terminal(fmus, tmp_path):
    master, slave = pty.openpty()
    env = {**os.environ, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    p = subprocess.Popen([sys.executable, str(ROOT / "cosim" / "run.py"), "--controllers", "proposed,sfsmc21",
                          "--stop-time", "0.01", "--no-figures", "--fmu-dir", str(fmus["RobotArmPlant"].parent),
                          "--out", str(tmp_path)], stdout=subprocess.DEVNULL, stderr=slave, env=env, cwd=ROOT)
    os.close(slave)
    out = b""
    while True:
        try:
            chunk = os.read(master, 4096)
        except OSError:
            break
        if not chunk:
            break
        out += chunk
    assert p.wait(timeout=120) == 0
    os.close(master)
    text = out.decode()
    assert "2/2 runs done, 0 failed" in text and "runs/s" in text
