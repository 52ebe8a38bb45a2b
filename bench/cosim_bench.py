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
and the native (C) FMUs side by side (docs/PERFORMANCE.md, docs/NATIVE.md):
  (n1) master on native FMUs: its C step loop (fmikit.master.native_loop, used automatically);
  (n2) master on native FMUs with its Python step loop (native_loop=False);
  (n3) master on the Python FMUs with the C step loop (native_loop=True);
       n1-n3 join the rotation above; their rows are checked equal (bit for bit) to the master's (a);
  (n0) the three models' own arithmetic: their generated C (shipped in the native FMUs) called directly in a
       closed loop, no FMI (bench/campaign_arithmetic.py), in the same rotation; its values at the end are
       checked equal (bit for bit) to n1's; n1 / n0 is the master's cost over the models' own (target <= 1.5);
  (n4) the C host tests/c_host/fmi2_loop_host.c running the paper loop on the native FMUs (no Python):
       ns per FMU-step (loop time / (steps x 3)), without and with recording every output every step;
  (n5) the step study `python cosim/run.py --steps 1e-3,1e-4,1e-5 --no-figures` wall time, Python FMUs
       vs --native (unless --no-study).
plus a breakdown of the floor: the cost of one FMI call through the FMU binary and the Python
model time inside it. Prints a table; the last line is one JSON object.
Each loop figure is the median of --repeat runs, after one unmeasured warm-up run of each path.
"""

import argparse
import ctypes
import json
import os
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


RECORD = [f"plant.{v}" for v in STATE] + ["reference.qd1", "reference.qd2", "controller.tau1", "controller.tau2"]


def master_runner(fmus, step, stop, native_loop=None):
    """(advance(n) -> None, close, sim) for the paper loop through fmikit.master."""
    sim = Simulation(paper_system(fmus), step, stop, record=RECORD, record_every=10, native_loop=native_loop)
    sim.initialize()
    return sim.advance, sim.close, sim


def generated_loop_source(sim):
    """Straight-line Python for the steps of ``sim`` over its bound call lists; (source, globals)."""
    env = {"fail": sim._fail, "observe": sim._observe, "sim": sim, "t0": sim.t0, "h": sim.h,
           "tc": sim._tc, "hc": sim._hc, "flag": sim._flag}
    body = ["t = t0 + n * h", "tc.value = t"]
    # the master's own bound calls (its do-step partials), unrolled: only the loop around them differs
    for i, ((_, _, name, inst), call) in enumerate(zip(sim._dosteps, sim._loop_dosteps)):
        env.update({f"d{i}": call, f"di{i}": name})
        body += [f"st = d{i}()", f"if st: fail(st, di{i}, {inst.DO_STEP!r}, t, n)"]
    body += ["n += 1", "t = t0 + n * h"]
    for k, (f, c, v, nv, b, inst, fname, m) in enumerate(sim._step_ops):
        env.update({f"f{k}": f, f"c{k}": c, f"v{k}": v, f"n{k}": nv, f"b{k}": b, f"i{k}": inst, f"m{k}": m})
        call = f"f{k}(c{k}, v{k}, n{k}, b{k})" if m is None else f"f{k}(c{k}, v{k}, n{k}, b{k}, m{k})"
        body += [f"st = {call}", f"if st: fail(st, i{k}, {fname!r}, t, n)"]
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


def bench_loops(fmus, step, stop, chunks=20, baseline=None, native=None):
    """Steps per second of master, generated, floor, direct (a baseline master), and with ``native`` (the
    native FMUs' paths) n1, n2, n3 and n0, run in turn in chunks (rotating which goes first) so that the
    drifts of this machine's speed (seconds-scale) hit all of them alike. Returns (m, g, f, d, b, n1, n2, n3,
    n0), None for what was not run."""
    n_steps = round(stop / step)
    per = n_steps // chunks
    runners = [master_runner(fmus, step, stop), generated_runner(fmus, step, stop), floor_runner(fmus, step, stop),
               direct_runner(step, stop)]
    names = ["m", "g", "f", "d"]
    if baseline:
        runners.append(baseline_runner(baseline, fmus, step, stop))
        names.append("b")
    if native:
        runners += [master_runner(native, step, stop), master_runner(native, step, stop, native_loop=False),
                    master_runner(fmus, step, stop, native_loop=True), arithmetic_runner(native, step, stop)]
        names += ["n1", "n2", "n3", "n0"]
        if runners[-4][2]._native_loop is None or runners[-2][2]._native_loop is None:
            raise SystemExit("the master's C loop is not in use where it should be")
    k = len(runners)
    wall = [0.0] * k
    try:
        for c in range(chunks):
            for j in [(c + i) % k for i in range(k)]:
                t0 = time.perf_counter()
                runners[j][0](per)
                wall[j] += time.perf_counter() - t0
        a = runners[0][2].result
        for key, what in (("g", "generated loop"), ("b", "baseline master"), ("n1", "native FMUs' C loop"),
                          ("n2", "native FMUs' Python loop"), ("n3", "Python FMUs' C loop")):
            if key not in names:
                continue
            b = runners[names.index(key)][2].result
            if not (len(a) == len(b) and a.data.tobytes() == b.data.tobytes()):
                raise SystemExit(f"the {what}'s rows differ from the master's")
        if "n0" in names:                          # the models' own C computed what the master's FMUs did
            loop, last = runners[names.index("n0")][2], runners[names.index("n1")][2].result
            if (per * chunks) % 10 == 0 and len(last) > per * chunks // 10:
                row = [float(last[r][per * chunks // 10]) for r in RECORD]
                if [loop.value(r).hex() for r in RECORD] != [x.hex() for x in row]:
                    raise SystemExit("the models' own C loop differs from the master on the native FMUs")
    finally:
        for _, close, _ in runners:
            close()
    rates = dict(zip(names, (per * chunks / w for w in wall)))
    return tuple(rates.get(x) for x in ("m", "g", "f", "d", "b", "n1", "n2", "n3", "n0"))


def arithmetic_runner(native, step, stop):
    """(advance(n) -> None, close, loop): the paper loop's models' own C in a closed loop (no FMI)."""
    import campaign_arithmetic as ca
    fmus = {"plant": native["RobotArmPlant"], "reference": native["ReferenceTrajectory"],
            "controller": native["ProposedANFTSMC"]}
    loop = ca.ArithmeticLoop(fmus, study.CONNECTIONS, {}, step)
    loop.start()
    state = [0]

    def advance(steps):
        loop.run(state[0], steps)
        state[0] += steps

    return advance, lambda: None, loop


def native_fmu_paths():
    from cosim import native_build
    return {p.stem: p for p in native_build.build(quiet=True)}


def bench_c_host(native, step, stop, repeat=5):
    """ns per FMU-step of tests/c_host/fmi2_loop_host.c (zig-built, linux64) on the native paper loop, best
    of ``repeat`` runs inside each process: (without recording, recording every output every step)."""
    import zipfile
    from fmikit.toolchain import fmi_headers, zig_cc
    with tempfile.TemporaryDirectory(prefix="bench_host_") as tmp:
        tmp = Path(tmp)
        exe = tmp / "host"
        subprocess.run(zig_cc() + ["-target", "x86_64-linux-gnu", "-O2", "-std=c99", f"-I{fmi_headers()}", "-o",
                                   str(exe), str(ROOT / "tests" / "c_host" / "fmi2_loop_host.c"), "-lm", "-ldl"],
                       check=True, capture_output=True)
        args = []
        for inst, name in (("plant", "RobotArmPlant"), ("reference", "ReferenceTrajectory"),
                           ("controller", "ProposedANFTSMC")):
            with zipfile.ZipFile(native[name]) as z:
                z.extractall(tmp / name)
            args.append(f"{inst}={tmp / name}")
        args += [f"plant.{v}=controller.{v}" for v in STATE] + [f"reference.{v}=controller.{v}" for v in REF]
        args += ["controller.tau1=plant.tau1", "controller.tau2=plant.tau2", repr(stop), repr(step)]
        out = []
        for flags in (["-norecord"], []):
            r = subprocess.run(["env", "-i", "PATH=/usr/bin:/bin", str(exe), "-repeat", str(repeat), *flags, *args],
                               capture_output=True, text=True, check=True)
            out.append(float(r.stdout.split("ns_per_fmu_step")[1].split()[0]))
        return tuple(out)


def bench_step_study(runs=1):
    """Wall time [s] of `python cosim/run.py --steps 1e-3,1e-4,1e-5 --no-figures`: (Python FMUs, native),
    median of ``runs``, the two alternating."""
    walls = {False: [], True: []}
    for _ in range(runs):
        for native in (True, False):
            with tempfile.TemporaryDirectory(prefix="bench_steps_") as out:
                cmd = [sys.executable, str(ROOT / "cosim" / "run.py"), "--steps", "1e-3,1e-4,1e-5", "--no-figures",
                       "--out", out] + (["--native"] if native else [])
                t0 = time.perf_counter()
                r = subprocess.run(cmd, capture_output=True, text=True, cwd=str(ROOT))
                walls[native].append(time.perf_counter() - t0)
                if r.returncode != 0:
                    raise SystemExit(f"{' '.join(cmd)} failed:\n{r.stdout}\n{r.stderr}")
    return statistics.median(walls[False]), statistics.median(walls[True])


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
    ap.add_argument("--no-native", action="store_true", help="skip the native FMUs' figures (n1-n5)")
    ap.add_argument("--baseline-master", default=None, metavar="FILE",
                    help="also run another master module with the same API in the rotation (e.g. the one "
                         "before a change: git show REV:fmikit/master.py > FILE)")
    args = ap.parse_args(argv)

    fmus = fmu_paths(args.fmu_dir)
    native = None if args.no_native else native_fmu_paths()
    load_before = os.getloadavg()
    # warm-up (not measured): the first seconds of a run are markedly slower on this machine (clock
    # ramp-up, caches), which would penalise whichever path runs first
    warm = min(args.stop_time, 0.3)
    bench_loops(fmus, args.step, warm, chunks=5, baseline=args.baseline_master, native=native)
    figures = []
    for _ in range(args.repeat):
        figures.append(bench_loops(fmus, args.step, args.stop_time, baseline=args.baseline_master, native=native))
    m, g, f, d, b, n1, n2, n3, n0 = (None if x[0] is None else statistics.median(x) for x in zip(*figures))
    costs = bench_call_costs(args.fmu_dir)
    host = None if native is None else bench_c_host(native, args.step, args.stop_time)
    study = None if args.no_study else bench_study(args.study_runs)
    steps_study = None if args.no_study or native is None else bench_step_study(args.study_runs)
    load_after = os.getloadavg()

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
    if native is not None:
        print("native (C) FMUs, same loop and rotation (rows bit-identical to (a)):")
        for label, v in (("(n1) master, native FMUs, C loop", n1), ("(n2) master, native FMUs, Py loop", n2),
                         ("(n3) master, Python FMUs, C loop", n3), ("(n0) the models' own C, no FMI", n0)):
            print(f"{label:<34}{v:>12.0f}{1e6 / v:>10.2f}")
        print(f"n0 / n1 = {n0 / n1:.3f}   (master on native FMUs over the models' own arithmetic, per step; "
              "target <= 1.5)")
        print(f"n1 / a = {n1 / m:.1f}x   (master on native vs on Python FMUs; target >= 10)")
        print(f"n2 / a = {n2 / m:.1f}x   (Python loop on native FMUs), n3 / a = {n3 / m:.2f}x (C loop on Python FMUs)")
        print(f"(n4) C host, native paper loop: {host[0]:.0f} ns per FMU-step without recording, {host[1]:.0f} ns "
              f"recording every output every step   (target <= 1000)")
        if steps_study is not None:
            print(f"(n5) cosim/run.py --steps 1e-3,1e-4,1e-5 --no-figures: Python FMUs {steps_study[0]:.1f} s, "
                  f"native {steps_study[1]:.1f} s wall: {steps_study[0] / steps_study[1]:.1f}x   (target >= 5)")
    print(f"load average (1, 5, 15 min) before {tuple(round(x, 2) for x in load_before)}, after "
          f"{tuple(round(x, 2) for x in load_after)} on {os.cpu_count()} cores")
    print(json.dumps({"master_steps_per_s": round(m, 1), "generated_steps_per_s": round(g, 1),
                      "master_vs_generated": round(m / g, 4), "direct_steps_per_s": round(d, 1),
                      "floor_steps_per_s": round(f, 1), "master_vs_floor": round(m / f, 4),
                      "master_vs_direct": round(m / d, 4), "generated_vs_floor": round(g / f, 4),
                      "generated_vs_direct": round(g / d, 4),
                      "baseline_steps_per_s": None if b is None else round(b, 1),
                      "master_vs_baseline": None if b is None else round(m / b, 4),
                      "study_wall_s": None if study is None else round(study, 2),
                      "native_master_c_loop_steps_per_s": None if n1 is None else round(n1, 1),
                      "native_master_py_loop_steps_per_s": None if n2 is None else round(n2, 1),
                      "python_fmus_c_loop_steps_per_s": None if n3 is None else round(n3, 1),
                      "models_arithmetic_steps_per_s": None if n0 is None else round(n0, 1),
                      "native_master_over_arithmetic": None if n0 is None else round(n0 / n1, 4),
                      "native_vs_python_master": None if n1 is None else round(n1 / m, 2),
                      "c_host_ns_per_fmu_step": None if host is None else round(host[0], 1),
                      "c_host_recording_ns_per_fmu_step": None if host is None else round(host[1], 1),
                      "step_study_python_s": None if steps_study is None else round(steps_study[0], 2),
                      "step_study_native_s": None if steps_study is None else round(steps_study[1], 2),
                      "load_before": load_before, "load_after": load_after}))


if __name__ == "__main__":
    main()
