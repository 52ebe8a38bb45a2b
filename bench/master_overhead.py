"""Per-step cost of cosim.master's loop versus bare ctypes fmi2DoStep/GetReal/SetReal calls on the same FMUs.

Usage: .venv/bin/python bench/master_overhead.py [steps]
System: integrator x' = u (no feedthrough) + proportional controller u = k (r - y) (feedthrough), dependency
ordering: per step 2 DoStep, 2 GetReal, 2 SetReal. The baseline does exactly these calls with arrays built
once and a scalar copy between them; the master adds its generic staging (np.take gathers, status checks,
recording).
"""
import ctypes
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))

from cosim.master import Simulation, System  # noqa: E402
from master_fmus import build_all  # noqa: E402

STEPS = int(sys.argv[1]) if len(sys.argv) > 1 else 20000
REPEATS = 9
H = 1e-4


def make_system(fmus):
    return System({"plant": fmus.integ, "ctrl": fmus.ctrl}, [("plant.x", "ctrl.y"), ("ctrl.u", "plant.u")],
                  {"plant.x0": 1.0, "ctrl.k": 2.0, "ctrl.r": 3.0}, allow_unconnected=["plant.ival"])


def bare(system, logging_on):
    """Same FMUs instantiated by the master (initialization), then a hand-written raw ctypes loop."""
    sim = Simulation(system, H, STEPS * H, record=[], debug_logging=logging_on)
    sim.initialize()
    p, c = sim._slaves["plant"], sim._slaves["ctrl"]
    pc, cc = sim._comp["plant"], sim._comp["ctrl"]
    vr = sim._vr
    dp, dc = p._functions["fmi2DoStep"], c._functions["fmi2DoStep"]
    gp, gc = p._functions["fmi2GetReal"], c._functions["fmi2GetReal"]
    sp, sc = p._functions["fmi2SetReal"], c._functions["fmi2SetReal"]
    vx, vy = (ctypes.c_uint * 1)(vr["plant"]["x"]), (ctypes.c_uint * 1)(vr["ctrl"]["y"])
    vu_c, vu_p = (ctypes.c_uint * 1)(vr["ctrl"]["u"]), (ctypes.c_uint * 1)(vr["plant"]["u"])
    bx, bu = (ctypes.c_double * 1)(), (ctypes.c_double * 1)()
    t0 = time.perf_counter()
    for n in range(STEPS):
        t = n * H
        if dp(pc, t, H, 1) or dc(cc, t, H, 1):
            raise RuntimeError
        if gp(pc, vx, 1, bx) or sc(cc, vy, 1, bx) or gc(cc, vu_c, 1, bu) or sp(pc, vu_p, 1, bu):
            raise RuntimeError
    dt = time.perf_counter() - t0
    sim.close()
    return dt / STEPS * 1e6


def master(system, logging_on, record):
    sim = Simulation(system, H, STEPS * H, record=record, debug_logging=logging_on)
    sim.initialize()
    t0 = time.perf_counter()
    sim.advance()
    dt = time.perf_counter() - t0
    sim.close()
    return dt / STEPS * 1e6


def main():
    with tempfile.TemporaryDirectory() as d:
        system = make_system(build_all(Path(d)))
        for logging_on in (False, True):
            rows = {"bare ctypes": [], "master, no recording": [], "master, record x and u every step": []}
            for _ in range(REPEATS):
                rows["bare ctypes"].append(bare(system, logging_on))
                rows["master, no recording"].append(master(system, logging_on, []))
                rows["master, record x and u every step"].append(master(system, logging_on, ["plant.x", "ctrl.u"]))
            base = min(rows["bare ctypes"])
            print(f"loggingOn={logging_on}, {STEPS} steps, best of {REPEATS} (interleaved):")
            for name, v in rows.items():
                m = min(v)
                print(f"  {name:36s} {m:7.2f} us/step  ({(m / base - 1) * 100:+5.1f} %)")


if __name__ == "__main__":
    main()
