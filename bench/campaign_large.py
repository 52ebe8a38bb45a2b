"""A large campaign of short runs: the client's and the workers' peak memory, and the throughput.

``python bench/campaign_large.py [--runs N] [--workers W] [--stop-time T] [--python] [--scheduler-process]``

The paper's loop (plant, reference, one of the four controllers) on the native FMUs (``--python``: the
Python ones) for ``--stop-time`` seconds at h = 1e-3 s, the masses drawn: N runs (rounded up to a multiple
of 4), through fmikit.campaign.run_campaign with the study's metrics, on W single-threaded workers:

* by default a LocalCluster, whose scheduler runs in the client's process;
* ``--scheduler-process``: a ``dask scheduler`` process and one ``dask worker --nworkers W`` process
  (as docs/CAMPAIGNS.md shows for campaigns of 10^6 runs and more), the client connecting to it.

Reported: runs, wall time, runs/s; the client process's peak RSS (its own maximum resident set: with a
LocalCluster, the scheduler's included), its RSS when the merge starts (the peak of the run loop, sampled
every 0.2 s) and after the merge; the peak RSS of the merge's own process (a merge of more than
``fmikit.campaign.store.MERGE_IN_PROCESS_RUNS`` runs has one); the scheduler process's peak RSS
(``--scheduler-process``); each worker's peak RSS and its child's. The last line is one JSON object.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import resource
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

import paper_scenario  # noqa: E402  (bench/, the script's folder)


def _rss_mb(pid="self", field="VmRSS"):
    with open(f"/proc/{pid}/status") as f:
        return next(int(ln.split()[1]) / 1024 for ln in f if ln.startswith(field))


class _Sampler:
    """The client's RSS every 0.2 s: its maximum so far (the run loop's peak, read when the merge starts)."""

    def __init__(self):
        self.peak, self.stop = 0.0, False
        threading.Thread(target=self._run, daemon=True).start()

    def _run(self):
        while not self.stop:
            self.peak = max(self.peak, _rss_mb())
            time.sleep(0.2)


def _worker_peak():
    import resource as r
    return (r.getrusage(r.RUSAGE_SELF).ru_maxrss + r.getrusage(r.RUSAGE_CHILDREN).ru_maxrss) / 1024


def _child_peaks():
    from fmikit.campaign import worker as w
    out = []
    for c in w._ALL:
        if c.proc is not None:
            with open(f"/proc/{c.proc.pid}/status") as f:
                out += [int(ln.split()[1]) / 1024 for ln in f if ln.startswith("VmHWM")]
    return out


def _scheduler_processes(workers, folder):
    """(scheduler process, worker process, address): `dask scheduler` and `dask worker --nworkers W`."""
    dask = str(Path(sys.executable).parent / "dask")
    from fmikit.campaign.runner import WORKER_CONFIG
    # the workers a campaign starts itself have WORKER_CONFIG; these get it the way docs/CAMPAIGNS.md shows
    env = {**os.environ, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""),
           **{"DASK_" + k.upper().replace(".", "__").replace("-", "_"): str(v) for k, v in WORKER_CONFIG.items()}}
    sched_file = folder / "scheduler.json"
    sched = subprocess.Popen([dask, "scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                              "--scheduler-file", str(sched_file)], env=env, cwd=folder,
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    for _ in range(600):
        if sched_file.exists() and sched_file.stat().st_size:
            break
        time.sleep(0.1)
    work = subprocess.Popen([dask, "worker", "--scheduler-file", str(sched_file), "--nworkers", str(workers),
                             "--nthreads", "1", "--no-dashboard", "--host", "127.0.0.1"], env=env, cwd=folder,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return sched, work, json.loads(sched_file.read_text())["address"]


def run(sc, systems, out, args, client):
    """run_campaign on ``client``; (summary, wall, client RSS when the merge started, after it)."""
    from fmikit.campaign import run_campaign, store
    sampler = _Sampler()
    at_merge = {}
    merge = store.Store.merge

    def measured_merge(self, *a, **k):
        at_merge["loop_peak"] = max(sampler.peak, _rss_mb())
        r = merge(self, *a, **k)
        at_merge["after"] = _rss_mb()
        at_merge.update(self.last_merge)
        return r

    store.Store.merge = measured_merge
    try:
        t0 = time.perf_counter()
        s = run_campaign(sc, out, systems, client=client, progress=not args.no_progress)
        wall = time.perf_counter() - t0
    finally:
        store.Store.merge = merge
        sampler.stop = True
    return s, wall, at_merge


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=100_000)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--stop-time", type=float, default=0.01)
    ap.add_argument("--python", action="store_true", help="the Python FMUs instead of the native ones")
    ap.add_argument("--fmu-dir", default=None, help="folder of the FMUs (native ones in its native/; default: fmus/)")
    ap.add_argument("--scheduler-process", action="store_true",
                    help="a `dask scheduler` process and `dask worker` processes instead of a LocalCluster")
    ap.add_argument("--no-progress", action="store_true")
    args = ap.parse_args(argv)

    from distributed import Client

    from cosim import build, native_build
    from cosim.campaign import SYSTEMS
    from fmikit.campaign import load
    from fmikit.campaign.runner import local_cluster
    if args.fmu_dir is None:
        build.build(quiet=True)
        if not args.python:
            native_build.build(quiet=True)
    tmp = Path(tempfile.mkdtemp(prefix="campaign_large_"))
    path = tmp / "large.toml"
    paper_scenario.write(path, step=1e-3, stop_time=args.stop_time, samples=math.ceil(args.runs / 4),
                         controllers=paper_scenario.CONTROLLERS_ALL, native=not args.python,
                         fmu_dir=args.fmu_dir, fixed={"m1": 0.5, "m2": 1.5},
                         draws=(("m1", 0.7, 1.3, "scale"), ("m2", 0.7, 1.3, "scale")))
    sc = load(path, SYSTEMS)
    load_before = os.getloadavg()
    sched_mb = None
    if args.scheduler_process:
        sched, work, address = _scheduler_processes(args.workers, tmp)
        try:
            with Client(address, timeout=60) as client:
                client.wait_for_workers(args.workers, timeout=300)
                s, wall, at_merge = run(sc, SYSTEMS, tmp / "out", args, client)
                workers, children = client.run(_worker_peak), client.run(_child_peaks)
                sched_mb = _rss_mb(sched.pid, "VmHWM")
        finally:
            for p in (work, sched):
                p.terminate()
                p.wait(timeout=60)
    else:
        with local_cluster(args.workers) as cluster, Client(cluster) as client:
            client.wait_for_workers(args.workers)
            s, wall, at_merge = run(sc, SYSTEMS, tmp / "out", args, client)
            workers, children = client.run(_worker_peak), client.run(_child_peaks)
    client_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    out_mb = sum(p.stat().st_size for p in (tmp / "out").rglob("*") if p.is_file()) / 1e6
    where = "a scheduler process" if args.scheduler_process else "a LocalCluster (scheduler in the client)"
    print(f"{s['runs']} runs in {wall:.1f} s = {s['runs'] / wall:.1f} runs/s on {args.workers} workers of {where}, "
          f"{s['failed']} failed; client peak RSS {client_mb:.0f} MB (run loop {at_merge['loop_peak']:.0f} MB, "
          f"after the merge {at_merge['after']:.0f} MB)"
          + (f"; the merge's own process peak RSS {at_merge['peak_rss_mb']:.0f} MB" if at_merge["fresh_process"] else "")
          + (f"; scheduler peak RSS {sched_mb:.0f} MB" if sched_mb is not None else "")
          + "; worker peak RSS (process; its child) "
          + ", ".join(f"{workers[w]:.0f}; {', '.join(f'{c:.0f}' for c in children[w])}" for w in workers)
          + f" MB; output folder {out_mb:.0f} MB")
    print(f"load average before {load_before[0]:.2f}, after {os.getloadavg()[0]:.2f} (1 min; 2 cores, shared)")
    print(json.dumps({"runs": s["runs"], "failed": s["failed"], "wall_s": wall, "runs_per_s": s["runs"] / wall,
                      "client_peak_rss_mb": client_mb, "client_run_loop_peak_rss_mb": at_merge["loop_peak"],
                      "client_after_merge_rss_mb": at_merge["after"], "merge_fresh_process": at_merge["fresh_process"],
                      "merge_process_peak_rss_mb": at_merge["peak_rss_mb"] if at_merge["fresh_process"] else None, "scheduler_process": args.scheduler_process,
                      "scheduler_peak_rss_mb": sched_mb, "worker_peak_rss_mb": list(workers.values()),
                      "child_peak_rss_mb": list(children.values()), "output_mb": out_mb,
                      "fmus": "python" if args.python else "native", "loadavg_before": load_before[0],
                      "loadavg_after": os.getloadavg()[0]}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
