"""Co-simulation step cost: our master vs the in-process model core vs bare FMI calls.

    python bench/cosim_bench.py [--step 1e-5] [--stop-time 1.0] [--repeat 3] [--no-study]

Measures, in one run on this machine, the paper loop (plant, reference, proposed controller):
  (a) master:    through fmikit.master (dependencies ordering, recording q, qd, tau every 10 steps): its
                 step loop, plain Python over prebound ctypes pointers;
  (a') generated: the same Simulation and bound call lists, stepped by a loop generated as straight-line
                 Python (every call unrolled, every object a local): what code generation would gain;
  (b) direct:    the model core called directly (the loop of cosim.direct), same integrator and ordering;
  (c) floor:     bare fmi2GetReal / fmi2SetReal / fmi2DoStep ctypes calls on the same three FMUs, buffers
                 built once, no master logic (the same 8 calls per step as the master makes);
                 (a), (a'), (b) and (c) run in turn in 20 chunks each (the order rotating), so the
                 machine's drifts hit all four alike;
  (d) the end-to-end wall time of `python cosim/run.py` (default study);
  (e) with --baseline-master FILE: another master module with the same API (e.g. an earlier version) in
      the same rotation, its rows checked equal to the master's;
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

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from cosim import build, direct, study  # noqa: E402
from fmikit.master import Simulation  # noqa: E402

STATE, REF = study.STATE, study.REFERENCE


def paper_system(fmus):
    return study.make_system({"plant": fmus["RobotArmPlant"], "reference": fmus["ReferenceTrajectory"],
                              "controller": fmus["ProposedANFTSMC"]})


RECORD = [f"plant.{v}" for v in STATE] + ["reference.qd1", "reference.qd2", "controller.tau1", "controller.tau2"]


def master_runner(fmus, step, stop):
    """(advance(n) -> None, close, sim) for the paper loop through fmikit.master."""
    sim = Simulation(paper_system(fmus), step, stop, record=RECORD, record_every=10)
    sim.initialize()
    return sim.advance, sim.close, sim


def generated_loop_source(sim):
    """Straight-line Python for the steps of ``sim`` over its bound call lists; (source, globals)."""
    env = {"fail": sim._fail, "observe": sim._observe, "sim": sim, "t0": sim.t0, "h": sim.h,
           "tc": sim._tc, "hc": sim._hc, "flag": sim._flag}
    body = ["t = t0 + n * h", "tc.value = t"]
    for i, (f, c, inst) in enumerate(sim._dosteps):
        env.update({f"d{i}": f, f"dc{i}": c, f"di{i}": inst})
        body += [f"st = d{i}(dc{i}, tc, hc, flag)", f"if st: fail(st, di{i}, 'fmi2DoStep', t, n)"]
    body += ["n += 1", "t = t0 + n * h"]
    for k, (f, c, v, nv, b, inst, fname) in enumerate(sim._step_ops):
        env.update({f"f{k}": f, f"c{k}": c, f"v{k}": v, f"n{k}": nv, f"b{k}": b, f"i{k}": inst})
        body += [f"st = f{k}(c{k}, v{k}, n{k}, b{k})", f"if st: fail(st, i{k}, {fname!r}, t, n)"]
    body += ["if n == due:", "    due = observe(n, t)"]
    bound = ", ".join(f"{name}={name}" for name in env)     # keyword defaults: locals of the loop
    lines = [f"def loop(n, end, due, *, {bound}):", "    try:", "        while n < end:"]
    lines += [" " * 12 + line for line in body]
    lines += ["    finally:", "        sim.n = n"]
    return "\n".join(lines) + "\n", env


def generated_runner(fmus, step, stop):
    """(advance(n) -> None, close): the master's Simulation stepped by a generated loop."""
    sim = Simulation(paper_system(fmus), step, stop, record=RECORD, record_every=10)
    sim.initialize()
    src, env = generated_loop_source(sim)
    exec(compile(src, "<generated master loop>", "exec"), env)
    loop = env["loop"]

    def advance(steps):
        loop(sim.n, min(sim.N, sim.n + steps), sim._due)

    return advance, sim.close, sim


def direct_runner(step, stop):
    """(advance(n) -> None, close, None): the loop of cosim.direct.simulate (dependencies ordering,
    recording every 10 steps) on the model core, its state kept between chunks."""
    from armcore.plant import Plant
    from armcore.reference import Reference
    plant, ref, ctrl = Plant(), Reference(), direct.make_controller("proposed")
    evaluate, torque, advance_law, pstep = ref.evaluate, ctrl.torque, ctrl.advance, plant.step
    diag, est = ctrl.diag, ctrl.estimates
    rows = []
    state = [0]

    def advance(steps):
        append = rows.append
        n0 = state[0]
        for n in range(n0, n0 + steps):
            t = n * step
            r = evaluate(t)
            q1, q2, dq1, dq2 = plant.q1, plant.q2, plant.dq1, plant.dq2
            tau1, tau2 = torque(q1, q2, dq1, dq2, *r)
            if n % 10 == 0:
                append((t, q1, q2, dq1, dq2, *r, tau1, tau2, *diag, *est))
            advance_law(step)
            pstep(t, step, tau1, tau2)
        state[0] = n0 + steps

    return advance, rows.clear, None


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

    return advance, raw.close, None


def baseline_runner(path, fmus, step, stop):
    """(advance(n) -> None, close, sim) for the paper loop through another master module (a file with the
    same System/Simulation API, e.g. an earlier version: ``git show REV:fmikit/master.py > old.py``)."""
    import importlib.util
    spec = importlib.util.spec_from_file_location("baseline_master", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    system = mod.System({"plant": fmus["RobotArmPlant"], "reference": fmus["ReferenceTrajectory"],
                         "controller": fmus["ProposedANFTSMC"]}, study.CONNECTIONS)
    sim = mod.Simulation(system, step, stop, record=RECORD, record_every=10)
    sim.initialize()
    return sim.advance, sim.close, sim


def bench_loops(fmus, step, stop, chunks=20, baseline=None):
    """Steps per second of master, generated, floor, direct (and a baseline master), run in turn in
    chunks (rotating which goes first) so that the drifts of this machine's speed (seconds-scale) hit all
    of them alike."""
    n_steps = round(stop / step)
    per = n_steps // chunks
    runners = [master_runner(fmus, step, stop), generated_runner(fmus, step, stop), floor_runner(fmus, step, stop),
               direct_runner(step, stop)]
    if baseline:
        runners.append(baseline_runner(baseline, fmus, step, stop))
    k = len(runners)
    wall = [0.0] * k
    try:
        for c in range(chunks):
            for j in [(c + i) % k for i in range(k)]:
                t0 = time.perf_counter()
                runners[j][0](per)
                wall[j] += time.perf_counter() - t0
        a = runners[0][2].result
        for j, what in ((1, "generated loop"), (4, "baseline master")):
            b = runners[j][2].result if j < k else a
            if not (len(a) == len(b) and np.array_equal(a.data, b.data)):
                raise SystemExit(f"the {what}'s rows differ from the master's")
    finally:
        for _, close, _ in runners:
            close()
    return tuple(per * chunks / w for w in wall)


_CALL_COSTS = r"""
import ctypes, json, sys, time
from ctypes import c_double, c_uint, c_void_p, c_size_t, c_int
sys.path.insert(0, sys.argv[1])
from cosim_bench import _Raw, STATE, REF, fmu_paths
fmus = fmu_paths(sys.argv[2] if len(sys.argv) > 2 and sys.argv[2] else None)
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


def fmu_paths(fmu_dir=None):
    """{model identifier: path}: the FMUs in ``fmu_dir`` as they are, or fmus/ built when stale."""
    if fmu_dir:
        return {p.stem: p for p in sorted(Path(fmu_dir).glob("*.fmu"))}
    return {p.stem: p for p in build.build(quiet=True)}


def bench_call_costs(fmu_dir=None):
    """Per-call cost [us] of FMI calls on our FMUs (fmikit's binary: the C value table for Reals, the
    model's methods otherwise): fmpy's typed pointers vs untyped ones, in a fresh process."""
    r = subprocess.run([sys.executable, "-c", _CALL_COSTS, str(Path(__file__).parent), fmu_dir or ""],
                       capture_output=True, text=True, cwd=str(ROOT))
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
    ap.add_argument("--fmu-dir", default=None, help="use the FMUs in this folder as they are (default: fmus/, "
                                                     "rebuilt when stale)")
    ap.add_argument("--baseline-master", default=None, metavar="FILE",
                    help="also run another master module with the same API in the rotation (e.g. the one "
                         "before a change: git show REV:fmikit/master.py > FILE)")
    args = ap.parse_args(argv)

    fmus = fmu_paths(args.fmu_dir)
    # warm-up (not measured): the first seconds of a run are markedly slower on this machine (clock
    # ramp-up, caches), which would penalise whichever path runs first
    warm = min(args.stop_time, 0.3)
    bench_loops(fmus, args.step, warm, chunks=5, baseline=args.baseline_master)
    figures = []
    for _ in range(args.repeat):
        figures.append(bench_loops(fmus, args.step, args.stop_time, baseline=args.baseline_master))
    m, g, f, d, *b = (statistics.median(x) for x in zip(*figures))
    b = b[0] if b else None
    costs = bench_call_costs(args.fmu_dir)
    study = None if args.no_study else bench_study(args.study_runs)

    n = round(args.stop_time / args.step)
    print(f"paper loop (plant + reference + proposed), h = {args.step:g} s, {n} steps, median of {args.repeat}")
    print(f"{'path':<34}{'steps/s':>12}{'us/step':>10}")
    for label, v in (("(a) master (fmikit.master)", m), ("(a') generated loop, same plan", g),
                     ("(b) direct (model core, no FMI)", d), ("(c) floor (bare ctypes FMI calls)", f)):
        print(f"{label:<34}{v:>12.0f}{1e6 / v:>10.2f}")
    print(f"master / generated = {m / g:.3f}   (plain loop vs generated code on the same plan)")
    print(f"master / floor  = {m / f:.3f}   (target >= 0.9)")
    print(f"master / direct = {m / d:.3f}   (target >= 0.5)")
    print(f"generated / floor = {g / f:.3f}, generated / direct = {g / d:.3f}")
    if b is not None:
        print(f"baseline ({args.baseline_master}): {b:.0f} steps/s; baseline / floor = {b / f:.3f}, "
              f"baseline / direct = {b / d:.3f}, master / baseline = {m / b:.3f}")
    print("cost of one FMI call [us] (best of 5 x 20000; fresh process each):")
    cols = list(next(iter(next(iter(costs.values())).values())))
    print(f"{'binary path':<18}{'ctypes pointer':<16}" + "".join(f"{c:>23}" for c in cols))
    for path, by_ptr in costs.items():
        for ptr, vals in by_ptr.items():
            print(f"{path:<18}{ptr:<16}" + "".join(f"{vals[c]:>23.2f}" for c in cols))
    if study is not None:
        print(f"python cosim/run.py (default study): {study:.1f} s wall   (target <= 90 s)")
    print(json.dumps({"master_steps_per_s": round(m, 1), "generated_steps_per_s": round(g, 1),
                      "master_vs_generated": round(m / g, 4), "direct_steps_per_s": round(d, 1),
                      "floor_steps_per_s": round(f, 1), "master_vs_floor": round(m / f, 4),
                      "master_vs_direct": round(m / d, 4), "generated_vs_floor": round(g / f, 4),
                      "generated_vs_direct": round(g / d, 4),
                      "baseline_steps_per_s": None if b is None else round(b, 1),
                      "master_vs_baseline": None if b is None else round(m / b, 4),
                      "study_wall_s": None if study is None else round(study, 2)}))


if __name__ == "__main__":
    main()
