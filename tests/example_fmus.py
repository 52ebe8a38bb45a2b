"""The example FMUs (examples/dc_motor), built once per test session with the documented command."""
import atexit
import functools
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SPECS = ("examples.dc_motor.motor:SPEC", "examples.dc_motor.pi_speed:SPEC")
NAMES = ("DCMotor", "PISpeedController")


@functools.lru_cache(maxsize=None)
def build():
    """{model identifier: path}: ``python -m fmikit.build SPEC... --out DIR`` run from the repository root."""
    out = Path(tempfile.mkdtemp(prefix="fmikit_examples_"))
    atexit.register(shutil.rmtree, out, True)
    p = subprocess.run([sys.executable, "-m", "fmikit.build", *SPECS, "--out", str(out)], cwd=ROOT,
                       capture_output=True, text=True, timeout=300)
    if p.returncode != 0:
        raise RuntimeError(f"building the examples failed:\n{p.stdout}\n{p.stderr}")
    return {n: out / f"{n}.fmu" for n in NAMES}
