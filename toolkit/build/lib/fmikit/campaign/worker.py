"""What runs on a worker: a batch of runs, each captured (status, message, metrics).

Everything here is a plain module-level function of picklable data, so it runs in any Dask worker
process (or in the client's process) without shipping code.
"""
from __future__ import annotations

import importlib
import math
import os
import time

import numpy as np

from . import adapter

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


def run_one(common, run):
    """One run -> {"run", "status", "message", "metrics", "elapsed", "trajectory"}; never raises."""
    t0, c0 = time.perf_counter(), time.process_time()
    out = {"run": run["run"], "status": "ok", "message": "", "metrics": {}, "trajectory": None}
    try:
        result = adapter.simulate(run["fmus"], run["connections"], run["parameters"], run["step"],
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


def run_batch(common, runs):
    """Runs of one batch in order; adds ``worker`` (host:pid) to each result."""
    who = f"{os.uname().nodename}:{os.getpid()}"
    results = []
    for run in runs:
        r = run_one(common, run)
        r["worker"] = who
        results.append(r)
    return results
