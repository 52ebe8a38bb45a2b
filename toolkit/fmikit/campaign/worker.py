"""What runs on a worker: a batch of runs, each captured (status, message, metrics).

Everything here is a plain module-level function of picklable data, so it runs in any Dask worker
process (or in the client's process) without shipping code. A Dask task (:func:`run_batch`) names the
campaign's plan by its digest (the pickled :class:`fmikit.campaign.runner.Planner` the worker received
with the campaign's files) and its runs by index; it makes each run from the plan, hands it to a child process (:func:`child_main`, over :mod:`fmikit.campaign.child`'s pipes; it calls :func:`run_one`) and waits at most the
run's ``timeout_s``: past it, the child is killed with the FMU it holds, the run is a row with status
"timeout", and a new child takes the next run. It returns the batch's part, ready to be written
(:func:`fmikit.campaign.store.encode_part`).
"""
from __future__ import annotations

import atexit
import importlib
import math
import os
import pickle
import signal
import subprocess
import sys
import threading
import time
import zlib

import numpy as np

from . import adapter, child, shipping
from .store import LOST, TIMEOUT, encode_part, run_cost

#: the file name of a campaign's plan among the shipped files
PLAN = "plan.pkl"
#: the Dask worker's local directory, where the shipped files are (set in the child); None: the client's paths
FILES_ROOT = None
_METRICS: dict = {}


def metrics_function(path):
    fn = _METRICS.get(path)
    if fn is None:
        mod, _, name = path.partition(":")
        fn = getattr(importlib.import_module(mod), name)
        _METRICS[path] = fn
    return fn


def _one_line(e):
    text = " ".join(str(e).split())
    if isinstance(e, (adapter.SimulationError, adapter.ConfigurationError)):
        return text
    return f"{type(e).__name__}: {text}"


def _trajectory(result, variables, every_s, row_dt):
    """Rows every ``every_s`` seconds (and the last one); ``row_dt`` is the time between recorded rows."""
    n = len(result)
    k = max(1, int(round(every_s / row_dt)))
    idx = np.arange(0, n, k)
    if n and idx[-1] != n - 1:
        idx = np.append(idx, n - 1)
    return {"time": result.time[idx].copy(), **{v: result[v][idx].copy() for v in variables}}


#: shipped files found in this process's worker folder, by hash (a shipped file never changes: it is named by
#: its content), so that a run does not look for its FMUs again
_SHIPPED: dict = {}


def _file(common, digest):
    """Where the file of hash ``digest`` is: shipped into the worker's folder, else the client's own path."""
    found = _SHIPPED.get(digest)
    if found is not None:
        return found
    if FILES_ROOT:
        p = shipping.local_path(FILES_ROOT, digest, common["files"][digest])
        if p.is_file():
            _SHIPPED[digest] = str(p)
            return str(p)
    return common["sources"][digest]


def _use_modules(common):
    """Put the scenario folder's modules (shipped, or the client's folder) first on sys.path."""
    digest = common.get("modules")
    if not digest:
        return
    if FILES_ROOT and shipping.local_path(FILES_ROOT, digest, shipping.MODULES).is_file():
        folder = str(shipping.local_path(FILES_ROOT, digest, shipping.MODULES).parent / "modules")
    else:
        folder = common["base_dir"]
    if folder not in sys.path:
        sys.path.insert(0, folder)


def check(common):
    """None if this process can run the campaign's runs, else one line saying what is missing."""
    for digest, name in common["files"].items():
        if not os.path.isfile(_file(common, digest)):
            return f"file {name} (sha256 {digest[:12]}) was not received"
    if common["metrics"]:
        _use_modules(common)
        try:
            metrics_function(common["metrics"])
        except Exception as e:  # noqa: BLE001 - reported as one line before any run
            return f"metrics.function {common['metrics']!r} cannot be imported: {_one_line(e)}"
    return None


def run_one(common, run):
    """One run -> {"run", "status", "message", "metrics", "elapsed", "trajectory"}; never raises."""
    t0, c0 = time.perf_counter(), time.process_time()
    out = {"run": run["run"], "status": "ok", "message": "", "metrics": {}, "trajectory": None}
    try:
        _use_modules(common)
        fmus = {inst: _file(common, digest) for inst, digest in run["fmus"].items()}
        result = adapter.simulate(fmus, run["connections"], run["parameters"], run["step"],
                                  common["stop_time"], common["start_time"], common["ordering"], run["record"],
                                  common["record_every"])
    except Exception as e:  # noqa: BLE001 - every failure is a table row, the campaign goes on
        out.update(status="failed", message=_one_line(e))
    else:
        if common["metrics"]:
            try:
                m = metrics_function(common["metrics"])(result, {**run, **common["run_info"],
                                                                  "options": common["metrics_options"]})
                if not isinstance(m, dict):
                    raise TypeError(f"{common['metrics']} returned {type(m).__name__}, not a dict")
                for k, v in m.items():
                    if not isinstance(k, str) or isinstance(v, bool) or not isinstance(v, (int, float, np.number)):
                        raise TypeError(f"{common['metrics']}: metric {k!r} = {v!r} is not a number")
                metrics = {k: float(v) for k, v in m.items()}
                bad = [k for k, v in metrics.items() if not math.isfinite(v)]
                out["metrics"] = metrics
                if bad:
                    out.update(status="failed", message=f"diverged: metric {bad[0]} = {metrics[bad[0]]!r}")
            except Exception as e:  # noqa: BLE001
                out.update(status="failed", message=f"metrics: {_one_line(e)}")
        tr = common.get("trajectories")
        if tr and out["status"] == "ok":
            out["trajectory"] = _trajectory(result, tr["variables"], tr["every"], run["step"] * common["record_every"])
    out["elapsed"] = time.perf_counter() - t0
    out["cpu"] = time.process_time() - c0        # below elapsed when the machine's cores are shared
    return out


class _Child:
    """One child process and its two pipes; started on first use, killed past a run's time limit."""

    def __init__(self, root):
        self.root = root
        self.proc = None
        self.modules = None
        self.common = None          # the common part the child holds (sent again to a new child)

    def _start(self):
        to_child, from_parent = os.pipe()
        to_parent, from_child = os.pipe()
        env = dict(os.environ)
        if self.root:               # extractions of a killed child stay inside the worker's folder (Dask removes it)
            env["TMPDIR"] = os.path.join(self.root, "fmikit-tmp")
            os.makedirs(env["TMPDIR"], exist_ok=True)
        self.proc = subprocess.Popen([sys.executable, "-c", _CHILD, str(to_child), str(from_child), self.root or ""], pass_fds=(to_child, from_child), stdin=subprocess.DEVNULL,
                                     env=env)
        os.close(to_child)
        os.close(from_child)
        self.w, self.r = from_parent, to_parent
        try:
            child.recv(self.r, _START_S)
        except (child.Timeout, child.Closed):
            raise _Died(self.stop()) from None

    def stop(self):
        """Kill the child (if any); its exit status."""
        if self.proc is None:
            return None
        for fd in (self.w, self.r):
            os.close(fd)
        if self.proc.poll() is None:
            self.proc.kill()
        code = self.proc.wait()
        self.proc = None
        self.common = None
        return code

    def tell(self, message):
        """Send ``message`` (no answer)."""
        if self.proc is None:
            self._start()
        try:
            child.send(self.w, message)
        except BrokenPipeError:
            raise _Died(self.stop()) from None

    def receive(self, timeout=None):
        """The child's next message; past ``timeout`` s the child is killed (Timeout)."""
        try:
            return child.recv(self.r, timeout)
        except child.Timeout:
            self.stop()
            raise
        except child.Closed:
            raise _Died(self.stop()) from None

    def call(self, message, timeout=None):
        self.tell(message)
        return self.receive(timeout)

    def for_campaign(self, common):
        """A child whose sys.path holds this campaign's modules (a child never mixes two campaigns' modules)."""
        if self.modules != common.get("modules"):
            self.stop()
            self.modules = common.get("modules")
        return self


class _Died(Exception):
    def __init__(self, code):
        name = signal.Signals(-code).name if code is not None and code < 0 else f"exit status {code}"
        super().__init__(f"the process running it died ({name})")


_CHILD = "import sys; from fmikit.campaign.worker import child_main; sys.exit(child_main())"
#: at most this long for a child's imports (seconds; a loaded machine can take several)
_START_S = 300.0
_IDLE: list = []
_ALL: list = []
_LOCK = threading.Lock()


def _acquire():
    root = _worker_root()
    with _LOCK:
        for i, c in enumerate(_IDLE):
            if c.root == root:
                return _IDLE.pop(i)
        c = _Child(root)
        _ALL.append(c)
        return c


def _release(c):
    with _LOCK:
        _IDLE.append(c)


@atexit.register
def _stop_children():
    for c in _ALL:
        c.stop()


def pack_runs(runs) -> bytes:
    """Run indices as a task carries them: the differences as int64, compressed (a few bytes a run: Dask keeps
    its recent messages, and a batch's task is one of them)."""
    return zlib.compress(np.diff(np.asarray(runs, dtype=np.int64), prepend=0).tobytes())


def unpack_runs(data: bytes) -> list:
    return np.cumsum(np.frombuffer(zlib.decompress(data), dtype=np.int64)).tolist()


#: plans of this process by digest (registered by the client, or read from the files a worker received)
_PLANS: dict = {}


def register_plan(digest, planner):
    _PLANS[digest] = planner


def _worker_root():
    try:
        from distributed import get_worker
        return get_worker().local_directory
    except (ImportError, ValueError):
        return None


def _planner(plan):
    """The Planner of ``plan`` (a Planner, or the digest of a shipped one); None when it was not received."""
    if not isinstance(plan, str):
        return plan
    p = _PLANS.get(plan)
    if p is None:
        root = _worker_root()
        path = shipping.local_path(root, plan, PLAN) if root else None
        if path is None or not path.is_file():
            return None
        if len(_PLANS) >= 8:                    # a worker serving many campaigns keeps the latest ones
            _PLANS.pop(next(iter(_PLANS)))
        p = _PLANS[plan] = pickle.loads(path.read_bytes())
    return p


#: runs handed to the child in one message: its wait on the worker is shared by that many runs, and the
#: message stays small (a batch can hold thousands of runs; the child keeps only this many run dicts)
RUNS_PER_MESSAGE = 32


def run_runs(common, runs):
    """Runs (their dicts) in order, each in the child within its ``timeout_s``; adds ``worker`` (host:pid).

    The child is given RUNS_PER_MESSAGE runs at a time and answers run by run, so it waits on this process
    once per message, not once per run; a run's time limit counts from the previous run's answer. After a
    run that timed out (its child killed) or died with its child, a new child takes the runs after it."""
    who = f"{os.uname().nodename}:{os.getpid()}"
    results = []
    c = _acquire().for_campaign(common)
    try:
        while len(results) < len(runs):
            t0 = time.perf_counter()
            try:
                if c.common is not common:
                    c.tell(("common", common))
                    c.common = common
                while len(results) < len(runs):
                    # sent only while the child waits for it: neither process can block the other on a full pipe
                    chunk = runs[len(results):len(results) + RUNS_PER_MESSAGE]
                    c.tell(("runs", chunk))
                    for _ in chunk:
                        results.append(_row(c.receive(runs[len(results)]["timeout_s"]), t0, who))
                        t0 = time.perf_counter()
                continue                            # every run answered
            except child.Timeout:
                status, message = TIMEOUT, (f"timeout: no result within {runs[len(results)]['timeout_s']:g} s "
                                            "(simulation.timeout_s); the process running it was killed")
            except _Died as e:
                status, message = LOST, f"worker lost: {e}"
            results.append(_row({"run": runs[len(results)]["run"], "status": status, "message": message,
                                 "metrics": {}, "trajectory": None}, t0, who))
    finally:
        _release(c)
    return results


def _row(r, t0, who):
    """A run's result as the table records it: with its elapsed time (measured here when the child could not
    say), its CPU time (NaN then) and the worker."""
    r.setdefault("elapsed", time.perf_counter() - t0)
    r.setdefault("cpu", float("nan"))
    r["worker"] = who
    return r


def run_batch(plan, runs):
    """The Dask task of a batch: the runs ``runs`` (:func:`pack_runs`, or a list of indices) of ``plan``
    (:func:`_planner`); returns the batch's part (:func:`fmikit.campaign.store.encode_part`)."""
    planner = _planner(plan)
    if planner is None:
        raise RuntimeError(f"the campaign's plan {plan[:12]} was not received by this worker")
    batch = [planner.run(r) for r in (unpack_runs(runs) if isinstance(runs, bytes) else runs)]
    return encode_part(batch, run_runs(planner.common, batch), run_cost)


def preflight(common, plan=None):
    """None if this worker can run the campaign (files and plan received, metrics importable), else one line."""
    if plan is not None and _planner(plan) is None:
        return f"the campaign's plan (sha256 {plan[:12]}) was not received"
    c = _acquire().for_campaign(common)
    try:
        return c.call(("check", common))
    finally:
        _release(c)


def release_extractions():
    """The FMU extraction folders of this process's children (emptied): one per FMU and child."""
    folders = []
    with _LOCK:
        idle = list(_IDLE)
    for c in idle:
        if c.proc is not None:
            folders += c.call(("release",))
    return folders


def _watch_parent(parent):
    while True:
        if os.getppid() != parent:
            os._exit(1)
        time.sleep(0.5)


def child_main(argv=None):
    """The child process: runs what its worker sends (fmikit.campaign.child's pipes) until the pipe closes."""
    global FILES_ROOT
    argv = sys.argv[1:] if argv is None else argv
    rfd, wfd, root = int(argv[0]), int(argv[1]), argv[2]
    threading.Thread(target=_watch_parent, args=(os.getppid(),), daemon=True).start()
    FILES_ROOT = root or None
    child.send(wfd, "ready")                     # imports done: a run's time limit counts from here
    common = None
    while True:
        try:
            kind, *args = child.recv(rfd)
        except child.Closed:
            return 0
        if kind == "common":                   # what the next runs share, sent once per batch
            common = args[0]
        elif kind == "runs":                   # one answer per run, in order
            for run in args[0]:
                child.send(wfd, run_one(common, run))
        elif kind == "check":
            child.send(wfd, check(*args))
        elif kind == "release":
            from fmikit.master import release_extractions
            child.send(wfd, release_extractions())
        else:
            child.send(wfd, ValueError(f"unknown message {kind!r}"))
