"""The models' own arithmetic per macro step: their generated C called directly, with no FMI in between.

``python bench/campaign_arithmetic.py [SCENARIO] [--set KEY=VALUE ...] [--workers W]``

A native FMU ships the C it was built from (``sources/``: the model's generated C over
``fmikit_model.h``). This module compiles each model's C alone (the FMU's compiler and flags,
``fmikit.native.cs.build.compile_shared_library``, linux64) and couples the models in a closed loop in C
(``bench/campaign_arithmetic.c``): per macro step each model's ``evaluate`` and ``advance`` with its
inputs copied from its sources, in the order the master's loop makes the FMI layer call them. That is
the arithmetic the models need, whatever drives them: the limit a master, or a campaign of runs, can
approach but not beat. Each measured loop is checked against the master on the same FMUs and parameters:
the recorded variables at the last point are equal bit for bit (so it is the same arithmetic).

Used by ``bench/cosim_bench.py`` (the master's steps beside it) and ``bench/campaign_bench.py`` (a
campaign's wall time beside its limit: the sum over its runs of their steps times the ns per step of
their system at their step, over the workers). Alone, it prints the limit of a scenario (default: the
robustness study). Only x86-64 Linux (the linux64 build).
"""
from __future__ import annotations

import argparse
import ctypes
import functools
import hashlib
import math
import os
import shutil
import statistics
import struct
import sys
import tempfile
import time
import zipfile
from ctypes import POINTER, Structure, c_char, c_char_p, c_double, c_int, c_longlong, c_size_t, c_void_p
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

SOURCE = Path(__file__).resolve().with_suffix(".c")
#: the FMI layers' sources a native FMU ships besides its model's (not part of the model's arithmetic)
LAYER_FILES = ("fmi2_cs.c", "fmi2_me.c", "fmi3_cs.c", "fmi3_me.c", "fmikit_layer.c")
SHIM = ('#include "fmikit_model.h"\nextern const fmikit_model fmikit_model_object;\n'
        '__attribute__((visibility("default"))) const fmikit_model *fmikit_arithmetic_model(void) '
        '{ return &fmikit_model_object; }\n')


class ArithmeticUnavailable(RuntimeError):
    """The FMU ships no model C (a Python FMU), or this platform has no linux64 build."""


class _Error(Structure):
    _fields_ = [("message", c_char * 512), ("internal", c_int)]


class _Model(Structure):
    _fields_ = [("model", c_void_p), ("data", c_void_p), ("values", POINTER(c_double)), ("time", c_double),
                ("first_link", c_size_t), ("n_links", c_size_t), ("seconds", c_double)]


class _Link(Structure):
    _fields_ = [("src_model", c_size_t), ("src_vr", c_size_t), ("dst_vr", c_size_t)]


class _Loop(Structure):
    _fields_ = [("n_models", c_size_t), ("models", POINTER(_Model)), ("order", POINTER(c_size_t)),
                ("links", POINTER(_Link)), ("t0", c_double), ("h", c_double), ("err", _Error),
                ("failed_call", c_char * 16), ("failed_model", c_size_t)]


_TMP = None


def _tmp() -> Path:
    global _TMP
    if _TMP is None:
        import atexit
        _TMP = Path(tempfile.mkdtemp(prefix="campaign_arithmetic_"))
        atexit.register(shutil.rmtree, _TMP, True)
    return _TMP


def _compile(sources, include_dirs, out, defines=()):
    from fmikit.native.cs.build import NativeBuildError, compile_shared_library
    if not (sys.platform == "linux" and __import__("platform").machine() in ("x86_64", "AMD64")):
        raise ArithmeticUnavailable("the arithmetic loop is built for x86-64 Linux only")
    try:
        return compile_shared_library("linux64", sources, include_dirs, out, defines=defines)
    except NativeBuildError as e:
        raise ArithmeticUnavailable(f"the model C did not compile: {e}") from e


@functools.lru_cache(maxsize=None)
def _loop_library():
    from fmikit.native.cs.build import HERE
    lib = ctypes.CDLL(str(_compile([SOURCE], [HERE], _tmp() / "campaign_arithmetic.so")))
    for name, res, args in (("da_model_variables", c_size_t, [c_void_p]), ("da_model_data_size", c_size_t, [c_void_p]),
                            ("da_model_feedthrough", c_int, [c_void_p]),
                            ("da_variable_name", c_char_p, [c_void_p, c_size_t]),
                            ("da_variable_start", c_double, [c_void_p, c_size_t]),
                            ("da_start", c_int, [POINTER(_Loop)]),
                            ("da_run", c_int, [POINTER(_Loop), c_longlong, c_longlong]),
                            ("da_run_timed", c_int, [POINTER(_Loop), c_longlong, c_longlong])):
        getattr(lib, name).restype = res
        getattr(lib, name).argtypes = args
    return lib


@functools.lru_cache(maxsize=None)
def _model(digest: str, path: str):
    """The address of the fmikit_model object of the FMU at ``path`` (its shipped C compiled alone)."""
    folder = _tmp() / digest[:16]
    with zipfile.ZipFile(path) as z:
        names = [n for n in z.namelist() if n.startswith("sources/") and not n.startswith("sources/libm/")]
        if not any(n.endswith("_model.c") for n in names):
            raise ArithmeticUnavailable(f"{Path(path).name} ships no model C (sources/*_model.c): not a native FMU")
        for n in names:
            target = folder / "sources" / n[len("sources/"):]
            target.parent.mkdir(parents=True, exist_ok=True)
            target.write_bytes(z.read(n))
    src = folder / "sources"
    (src / "fmikit_arithmetic_shim.c").write_text(SHIM)
    sources = [p for p in sorted(src.glob("*.c")) if p.name not in LAYER_FILES]
    lib = ctypes.CDLL(str(_compile(sources, [src], folder / "model.so", defines=["FMIKIT_MODEL_SYMBOL=fmikit_model_object"])))
    lib.fmikit_arithmetic_model.restype = c_void_p
    return lib, lib.fmikit_arithmetic_model()


def _digest(path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


class ArithmeticLoop:
    """The closed loop of ``fmus`` ({instance: native FMU path}) with ``connections`` (("a.out", "b.in"), ...)
    and ``parameters`` ({instance: {name: value}}) at macro step ``step``, in C with no FMI."""

    def __init__(self, fmus, connections, parameters, step, start_time=0.0):
        lib = self.lib = _loop_library()
        self.instances = list(fmus)
        self.index = {inst: k for k, inst in enumerate(self.instances)}
        self.vr, starts, ptrs = {}, {}, {}
        self._keep = []
        for inst, path in fmus.items():
            _lib, ptr = _model(_digest(path), str(path))
            self._keep.append(_lib)
            n = lib.da_model_variables(ptr)
            self.vr[inst] = {lib.da_variable_name(ptr, i).decode(): i for i in range(n)}
            starts[inst] = [lib.da_variable_start(ptr, i) for i in range(n)]
            ptrs[inst] = ptr
        for inst, values in (parameters or {}).items():
            for name, x in values.items():
                starts[inst][self.vr[inst][name]] = float(x)
        links = {inst: [] for inst in self.instances}
        for src, dst in connections:
            (si, sv), (di, dv) = src.split(".", 1), dst.split(".", 1)
            links[di].append(_Link(self.index[si], self.vr[si][sv], self.vr[di][dv]))
        flat = [link for inst in self.instances for link in links[inst]]
        self._links = (_Link * max(1, len(flat)))(*flat)
        models, first = [], 0
        self.values = {}
        for inst in self.instances:
            ptr = ptrs[inst]
            values = (c_double * len(starts[inst]))(*starts[inst])
            data = ctypes.create_string_buffer(max(1, lib.da_model_data_size(ptr)))
            self._keep += [values, data]
            self.values[inst] = values
            models.append(_Model(ptr, ctypes.cast(data, c_void_p), values, start_time, first, len(links[inst]), 0.0))
            first += len(links[inst])
        self._models = (_Model * len(models))(*models)
        order = self._order(links, {inst: lib.da_model_feedthrough(ptrs[inst]) for inst in self.instances})
        self._order_arr = (c_size_t * len(order))(*order)
        self.loop = _Loop(len(models), self._models, self._order_arr, self._links, start_time, step)

    def _order(self, links, feedthrough):
        """Evaluation order: a model with direct feedthrough after the models feeding it (system order else)."""
        deps = {inst: ({self.instances[link.src_model] for link in links[inst]} - {inst}) if feedthrough[inst] else set()
                for inst in self.instances}
        order, done = [], set()
        while len(order) < len(self.instances):
            ready = [i for i in self.instances if i not in done and deps[i] <= done]
            if not ready:
                raise ArithmeticUnavailable("the models' direct feedthrough makes an algebraic loop")
            order.append(self.index[ready[0]])
            done.add(ready[0])
        return order

    def _check(self, status):
        if status:
            inst = self.instances[self.loop.failed_model]
            raise RuntimeError(f"{inst}: {self.loop.failed_call.decode()}: {self.loop.err.message.decode()}")

    def start(self, values=None):
        """Configure every model (start and parameter values) and evaluate at the start time."""
        for m in self._models:
            m.seconds = 0.0
        self._check(self.lib.da_start(ctypes.byref(self.loop)))

    def run(self, n0, n_steps, timed=False):
        fn = self.lib.da_run_timed if timed else self.lib.da_run
        self._check(fn(ctypes.byref(self.loop), n0, n_steps))

    def value(self, ref):
        inst, name = ref.split(".", 1)
        return self.values[inst][self.vr[inst][name]]

    def seconds(self):
        """{instance: seconds in its calls} after a timed run."""
        return {inst: m.seconds for inst, m in zip(self.instances, self._models)}


def _runs_cpu_s(loop, n, runs):
    """CPU seconds of this thread for ``runs`` full runs of ``loop`` (``n`` steps each), from the start."""
    total = 0.0
    for _ in range(runs):
        loop.start()
        t0 = time.thread_time()
        loop.run(0, n)
        total += time.thread_time() - t0
    return total


def _at_once(loop, n, runs, copies):
    """CPU seconds per run of ``loop`` when ``copies`` processes (this one and copies - 1 forks) each make
    ``runs`` runs at the same time, released together: the arithmetic with that many cores busy, as a
    campaign's workers keep them. The mean over the processes."""
    go_r, go_w = os.pipe()
    children = []
    for _ in range(copies - 1):
        out_r, out_w = os.pipe()
        pid = os.fork()
        if pid == 0:                                    # the child: wait for the start, run, report, exit
            try:
                os.read(go_r, 1)
                os.write(out_w, struct.pack("d", _runs_cpu_s(loop, n, runs)))
            finally:
                os._exit(0)
        os.close(out_w)
        children.append((pid, out_r))
    os.write(go_w, b"x" * (copies - 1))
    seconds = [_runs_cpu_s(loop, n, runs)]
    for pid, out_r in children:
        seconds.append(struct.unpack("d", os.read(out_r, 8))[0])
        os.close(out_r)
        os.waitpid(pid, 0)
    os.close(go_r)
    os.close(go_w)
    return statistics.mean(seconds) / runs


def measure(fmus, connections, parameters, step, start_time, stop_time, repeat=5, check=None, copies=1):
    """ns per macro step of the loop (median of ``repeat`` full runs from the start, in the CPU time of the
    calling thread, which runs the C loop: the models' arithmetic, whatever else shares the cores), each
    model's share (a timed run), and, with ``check`` = (recorded names, the master's last row), the
    bit-for-bit check. ``copies`` > 1: also "ns_per_step_at_once", the same loop in ``copies`` processes
    at once (:func:`_at_once`, each for about 0.5 s)."""
    n = round((stop_time - start_time) / step)
    loop = ArithmeticLoop(fmus, connections, parameters, step, start_time)
    times = [_runs_cpu_s(loop, n, 1) for _ in range(repeat)]
    if check is not None:
        names, row = check
        ours = [loop.value(r) for r in names]
        bad = [(r, a, b) for r, a, b in zip(names, ours, row) if a.hex() != float(b).hex()]
        if bad:
            raise SystemExit(f"the arithmetic loop differs from the master at the last point: {bad[:3]}")
    loop.start()
    loop.run(0, n, timed=True)
    sec = loop.seconds()
    total = sum(sec.values()) or 1.0
    ns = statistics.median(times) / n * 1e9
    out = {"ns_per_step": ns, "steps": n, "shares": {k: v / total for k, v in sec.items()},
           "ns_per_step_by_model": {k: ns * v / total for k, v in sec.items()}}
    if copies > 1:
        runs = max(1, math.ceil(0.5 / max(statistics.median(times), 1e-6)))
        out["ns_per_step_at_once"] = statistics.median(_at_once(loop, n, runs, copies) for _ in range(repeat)) / n * 1e9
    return out


def _master_last_row(fmus, connections, parameters, step, start_time, stop_time, record):
    from fmikit.campaign import adapter
    result = adapter.simulate(fmus, connections, parameters, step, stop_time, start_time, record=record)
    return [float(result[r][-1]) for r in result.names]


def campaign_limit(sc, systems, workers, repeat=3):
    """The arithmetic limit of the scenario ``sc``'s runs: {"cpu_s" (the sum over the runs of steps x ns
    per step of their system and step, the loop alone), "wall_s" (cpu_s / workers), "cpu_s_at_once" (the
    same with ``workers`` copies of the loop running at once: the cores as busy as in the campaign),
    "wall_s_at_once", "by": [{system, step, runs, ...}]}."""
    from fmikit.campaign.runner import Planner
    planner = Planner(sc, systems)
    common = planner.common
    combos = {}
    for g in range(sc.grid_size):                 # every sample of a grid point has its system and step
        run = planner.run(g)
        key = (tuple(sorted(run["fmus"].items())), run["step"])
        combos.setdefault(key, [run, 0])[1] += sc.samples
    by, cpu, cpu_at_once = [], 0.0, 0.0
    for (fmu_key, step), (run, count) in combos.items():
        fmus = {inst: common["sources"][d] for inst, d in fmu_key}
        fmus = {inst: fmus[inst] for inst in run["fmus"]}           # the system's instance order
        row = _master_last_row(fmus, run["connections"], run["parameters"], step, sc.start_time, sc.stop_time,
                               run["record"])
        names = run["record"] or []
        m = measure(fmus, run["connections"], run["parameters"], step, sc.start_time, sc.stop_time, repeat,
                    check=(names, row) if names else None, copies=max(1, workers))
        label = ", ".join(Path(p).stem for p in fmus.values())
        at_once = m.get("ns_per_step_at_once", m["ns_per_step"])
        by.append({"system": label, "step": step, "runs": count, "steps_per_run": m["steps"],
                   "ns_per_step": m["ns_per_step"], "ns_per_step_at_once": at_once,
                   "ns_per_step_by_model": m["ns_per_step_by_model"]})
        cpu += count * m["steps"] * m["ns_per_step"] * 1e-9
        cpu_at_once += count * m["steps"] * at_once * 1e-9
    w = max(1, workers)
    return {"cpu_s": cpu, "wall_s": cpu / w, "cpu_s_at_once": cpu_at_once, "wall_s_at_once": cpu_at_once / w,
            "workers": workers, "by": by}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenario", nargs="?", default=str(ROOT / "cosim" / "scenarios" / "robustness.toml"))
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args(argv)
    from cosim.campaign import SYSTEMS
    from fmikit.campaign import load
    sc = load(args.scenario, SYSTEMS, args.set)
    lim = campaign_limit(sc, SYSTEMS, args.workers, args.repeat)
    print(f"{sc.source}: {sc.n_runs} runs")
    print(f"| system | step [s] | runs | steps a run | ns per step (loop alone) | ns per step ({args.workers} at once) "
          "| ns per step by model |")
    print("|---|---|---|---|---|---|---|")
    for b in lim["by"]:
        models = ", ".join(f"{k} {v:.0f}" for k, v in b["ns_per_step_by_model"].items())
        print(f"| {b['system']} | {b['step']:g} | {b['runs']} | {b['steps_per_run']} | {b['ns_per_step']:.0f} "
              f"| {b['ns_per_step_at_once']:.0f} | {models} |")
    print(f"arithmetic: {lim['cpu_s']:.2f} s of CPU alone, {lim['cpu_s_at_once']:.2f} s with {args.workers} at once; "
          f"limit on {args.workers} workers {lim['wall_s']:.2f} s ({lim['wall_s_at_once']:.2f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
