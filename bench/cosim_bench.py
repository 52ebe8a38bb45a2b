"""Co-simulation step cost: our master vs the in-process model core vs bare FMI calls.

    python bench/cosim_bench.py [--step 1e-5] [--stop-time 1.0] [--repeat 3] [--no-study]

Measures, in one run on this machine, the paper loop (plant, reference, proposed controller):
  (a) master:  through fmikit.master (dependencies ordering, recording q, qd, tau every 10 steps);
  (b) direct:  the model core called directly (cosim.direct), same integrator and ordering;
  (c) floor:   bare fmi2GetReal / fmi2SetReal / fmi2DoStep ctypes calls on the same three FMUs, buffers
               built once, no master logic (the same 8 calls per step as the master makes);
               (a) and (c) run alternately in 20 chunks each, so the machine's drifts hit both alike;
  (d) the end-to-end wall time of `python cosim/run.py` (default study);
plus a breakdown of the floor: the cost of one FMI call through the FMU binary and the Python
model time inside it. Prints a table; the last line is one JSON object.
Each loop figure is the median of --repeat runs, after one unmeasured warm-up run of each path.
"""

import argparse
import ctypes
import json
import statistics
import subprocess
import sys
import tempfile
import time
from ctypes import c_double, c_uint
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from cosim import build, direct, study  # noqa: E402
from fmikit.master import Simulation  # noqa: E402

STATE, REF = study.STATE, study.REFERENCE


def paper_system(fmus):
    return study.make_system({"plant": fmus["RobotArmPlant"], "reference": fmus["ReferenceTrajectory"],
                              "controller": fmus["ProposedANFTSMC"]})


def master_runner(fmus, step, stop):
    """(advance(n) -> None, close) for the paper loop through fmikit.master."""
    record = [f"plant.{v}" for v in STATE] + ["reference.qd1", "reference.qd2",
                                              "controller.tau1", "controller.tau2"]
    sim = Simulation(paper_system(fmus), step, stop, record=record, record_every=10)
    sim.initialize()
    return sim.advance, sim.close


def bench_direct(step, stop):
    t0 = time.perf_counter()
    direct.simulate("proposed", step=step, stop_time=stop, record_every=10)
    wall = time.perf_counter() - t0
    return round(stop / step) / wall


class _Raw:
    """Three instances driven with raw ctypes calls."""

    def __init__(self, fmus):
        from fmpy import extract, read_model_description
        from fmpy.fmi2 import FMU2Slave
        self.dirs, self.slaves = [], {}
        for key, name in (("plant", "RobotArmPlant"), ("reference", "ReferenceTrajectory"),
                          ("controller", "ProposedANFTSMC")):
            md = read_model_description(str(fmus[name]))
            d = tempfile.mkdtemp(prefix="bench_")
            extract(str(fmus[name]), d)
            self.dirs.append(d)
            s = FMU2Slave(guid=md.guid, unzipDirectory=d, modelIdentifier=name, instanceName=key)
            s.instantiate(loggingOn=False)
            s.setupExperiment(startTime=0.0)
            s.enterInitializationMode()
            s.exitInitializationMode()
            s.vr = {v.name: v.valueReference for v in md.modelVariables}
            self.slaves[key] = s

    def close(self):
        import shutil
        for s in self.slaves.values():
            s.terminate()
            s.freeInstance()
        for d in self.dirs:
            shutil.rmtree(d, ignore_errors=True)


def floor_runner(fmus, step, stop):
    """(advance(n) -> None, close) for bare FMI calls on the same three FMUs."""
    raw = _Raw(fmus)
    p, r, c = raw.slaves["plant"], raw.slaves["reference"], raw.slaves["controller"]
    # the cheapest bare calls ctypes offers: untyped pointers that keep the GIL, arguments built once
    # (the master's loop uses the same technique, so this floor is the cost of the FMI calls alone)
    proto = ctypes.PYFUNCTYPE(ctypes.c_int)
    get, put, do = (proto(ctypes.cast(p._functions[f], ctypes.c_void_p).value)
                    for f in ("fmi2GetReal", "fmi2SetReal", "fmi2DoStep"))
    cp, cr, cc = (ctypes.c_void_p(x.component) for x in (p, r, c))
    n2, n4, n6, n10 = (ctypes.c_size_t(k) for k in (2, 4, 6, 10))
    tc, hc, flag = c_double(0.0), c_double(step), ctypes.c_int(1)
    cin = (c_double * 10)()                       # the controller's inputs, filled in place
    tau = (c_double * 2)()
    dsize = ctypes.sizeof(c_double)
    p_out = (c_double * 4).from_buffer(cin, 0)
    r_out = (c_double * 6).from_buffer(cin, 4 * dsize)
    vr_p = (c_uint * 4)(*(p.vr[v] for v in STATE))
    vr_r = (c_uint * 6)(*(r.vr[v] for v in REF))
    vr_cin = (c_uint * 10)(*(c.vr[v] for v in STATE + REF))
    vr_tau = (c_uint * 2)(c.vr["tau1"], c.vr["tau2"])
    vr_ptau = (c_uint * 2)(p.vr["tau1"], p.vr["tau2"])
    # values at t0, as the master's initialization propagates them
    get(cp, vr_p, n4, p_out)
    get(cr, vr_r, n6, r_out)
    put(cc, vr_cin, n10, cin)
    get(cc, vr_tau, n2, tau)
    put(cp, vr_ptau, n2, tau)
    state = [0]

    def advance(steps):
        n0 = state[0]
        for n in range(n0, n0 + steps):
            tc.value = n * step
            do(cp, tc, hc, flag)
            do(cr, tc, hc, flag)
            do(cc, tc, hc, flag)
            get(cp, vr_p, n4, p_out)
            get(cr, vr_r, n6, r_out)
            put(cc, vr_cin, n10, cin)
            get(cc, vr_tau, n2, tau)
            put(cp, vr_ptau, n2, tau)
        state[0] = n0 + steps

    return advance, raw.close


def bench_master_floor(fmus, step, stop, chunks=20):
    """Steps per second of master and floor, run alternately in chunks so that the drifts of this
    machine's speed (seconds-scale, measured) hit both alike."""
    n_steps = round(stop / step)
    per = n_steps // chunks
    adv_m, close_m = master_runner(fmus, step, stop)
    adv_f, close_f = floor_runner(fmus, step, stop)
    wall_m = wall_f = 0.0
    try:
        for _ in range(chunks):
            t0 = time.perf_counter()
            adv_m(per)
            t1 = time.perf_counter()
            adv_f(per)
            t2 = time.perf_counter()
            wall_m += t1 - t0
            wall_f += t2 - t1
    finally:
        close_m()
        close_f()
    return per * chunks / wall_m, per * chunks / wall_f


_CALL_COSTS = r"""
import ctypes, json, sys, time
from ctypes import c_double, c_uint, c_void_p, c_size_t, c_int
sys.path.insert(0, sys.argv[1])
from cosim_bench import _Raw, STATE, REF
from cosim import build
fmus = {p.stem: p for p in build.build(quiet=True)}
raw = _Raw(fmus)
c, r = raw.slaves["controller"], raw.slaves["reference"]
N = 20000
def best(fn):
    b = 1e9
    for _ in range(5):
        t0 = time.perf_counter(); fn(); b = min(b, (time.perf_counter() - t0) / N * 1e6)
    return b
out = {}
proto = ctypes.PYFUNCTYPE(c_int)
for label, typed in (("fmpy-typed", True), ("untyped", False)):
    f = {k: (c._functions[k] if typed else proto(ctypes.cast(c._functions[k], c_void_p).value))
         for k in ("fmi2GetReal", "fmi2SetReal", "fmi2SetDebugLogging")}
    fd = r._functions["fmi2DoStep"] if typed else proto(ctypes.cast(r._functions["fmi2DoStep"], c_void_p).value)
    cc, cr = (c.component, r.component) if typed else (c_void_p(c.component), c_void_p(r.component))
    vr2 = (c_uint * 2)(c.vr["tau1"], c.vr["tau2"]); b2 = (c_double * 2)()
    vr10 = (c_uint * 10)(*(c.vr[v] for v in STATE + REF)); b10 = (c_double * 10)(1, 1.5, 0, 0, .2, 2, 0, 0, 4.2, -3)
    n2, n10 = (2, 10) if typed else (c_size_t(2), c_size_t(10))
    z = 0 if typed else c_int(0)
    zs = 0 if typed else c_size_t(0)
    tc, hc, fl = (0.0, 1e-5, 1) if typed else (c_double(0.0), c_double(1e-5), c_int(1))
    def get():
        for _ in range(N): f["fmi2GetReal"](cc, vr2, n2, b2)
    def put():
        for _ in range(N): f["fmi2SetReal"](cc, vr10, n10, b10)
    def step():
        for _ in range(N): fd(cr, tc, hc, fl)
    def noop():
        for _ in range(N): f["fmi2SetDebugLogging"](cc, z, zs, None)
    get()  # the torque is now up to date: the timed reads below are of current values
    out[label] = {"fmi2GetReal(2)": best(get), "fmi2SetReal(10)": best(put),
                  "fmi2DoStep(reference)": best(step), "no-op call": best(noop)}
raw.close()
print(json.dumps(out))
"""


def bench_call_costs():
    """Per-call cost [us] of FMI calls on our FMUs (fmikit's binary: the C value table for Reals, the
    model's methods otherwise): fmpy's typed pointers vs untyped ones, in a fresh process."""
    r = subprocess.run([sys.executable, "-c", _CALL_COSTS, str(Path(__file__).parent)], capture_output=True,
                       text=True, cwd=str(ROOT))
    if r.returncode != 0:
        raise SystemExit(f"call-cost measurement failed:\n{r.stderr}")
    return {"fmikit binary": json.loads(r.stdout.strip().splitlines()[-1])}


def bench_study(runs):
    walls = []
    for _ in range(runs):
        with tempfile.TemporaryDirectory(prefix="bench_study_") as out:
            t0 = time.perf_counter()
            r = subprocess.run([sys.executable, str(ROOT / "cosim" / "run.py"), "--out", out],
                               capture_output=True, text=True, cwd=str(ROOT))
            walls.append(time.perf_counter() - t0)
            if r.returncode != 0:
                raise SystemExit(f"cosim/run.py failed:\n{r.stdout}\n{r.stderr}")
    return statistics.median(walls)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--step", type=float, default=1e-5)
    ap.add_argument("--stop-time", type=float, default=1.0)
    ap.add_argument("--repeat", type=int, default=3, help="runs per loop figure (median)")
    ap.add_argument("--study-runs", type=int, default=1, help="runs of cosim/run.py (median)")
    ap.add_argument("--no-study", action="store_true", help="skip the end-to-end study timing")
    args = ap.parse_args(argv)

    fmus = {p.stem: p for p in build.build(quiet=True)}
    # warm-up (not measured): the first seconds of a run are markedly slower on this machine (clock
    # ramp-up, caches), which would penalise whichever path runs first
    warm = min(args.stop_time, 0.3)
    bench_master_floor(fmus, args.step, warm, chunks=2), bench_direct(args.step, warm)
    master, directs, floor = [], [], []
    for _ in range(args.repeat):
        m, f = bench_master_floor(fmus, args.step, args.stop_time)
        master.append(m)
        floor.append(f)
        directs.append(bench_direct(args.step, args.stop_time))
    m, d, f = (statistics.median(x) for x in (master, directs, floor))
    costs = bench_call_costs()
    study = None if args.no_study else bench_study(args.study_runs)

    n = round(args.stop_time / args.step)
    print(f"paper loop (plant + reference + proposed), h = {args.step:g} s, {n} steps, median of {args.repeat}")
    print(f"{'path':<34}{'steps/s':>12}{'us/step':>10}")
    for label, v in (("(a) master (fmikit.master)", m), ("(b) direct (model core, no FMI)", d),
                     ("(c) floor (bare ctypes FMI calls)", f)):
        print(f"{label:<34}{v:>12.0f}{1e6 / v:>10.2f}")
    print(f"master / floor  = {m / f:.3f}   (target >= 0.9)")
    print(f"master / direct = {m / d:.3f}   (target >= 0.5)")
    print("cost of one FMI call [us] (best of 5 x 20000; fresh process each):")
    cols = list(next(iter(next(iter(costs.values())).values())))
    print(f"{'binary path':<18}{'ctypes pointer':<16}" + "".join(f"{c:>23}" for c in cols))
    for path, by_ptr in costs.items():
        for ptr, vals in by_ptr.items():
            print(f"{path:<18}{ptr:<16}" + "".join(f"{vals[c]:>23.2f}" for c in cols))
    if study is not None:
        print(f"python cosim/run.py (default study): {study:.1f} s wall   (target <= 90 s)")
    print(json.dumps({"master_steps_per_s": round(m, 1), "direct_steps_per_s": round(d, 1),
                      "floor_steps_per_s": round(f, 1), "master_vs_floor": round(m / f, 4),
                      "master_vs_direct": round(m / d, 4),
                      "study_wall_s": None if study is None else round(study, 2)}))


if __name__ == "__main__":
    main()
