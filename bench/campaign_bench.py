"""Campaign throughput on Dask with 1 and 2 local worker processes, and the scheduling overhead.

``python bench/campaign_bench.py [--samples N] [--rounds R] [--stop-time T]``

The campaign: the paper's loop (plant, reference, proposed or SFSMC [21]) at h = 1e-4 s for ``--stop-time``
seconds, masses and initial errors drawn, 2 x N runs. For each round and each worker count (1, 2,
alternating, because this shared machine's speed drifts), a LocalCluster is started and warmed up
(imports, FMU extraction: not timed), then the campaign runs through fmikit.campaign.run_campaign into a
fresh folder. Reported per configuration (median over the rounds):

* throughput: runs / wall time of run_campaign (planning, batching, scheduling, part files, merge);
* overhead: 1 - (sum of the run times measured inside the workers) / (wall time x workers), i.e. the
  fraction of the workers' time not spent inside runs (scheduling, transfers, idle tail, writing parts);
* CPU share: the runs' process CPU time / their wall time (below 100% when other processes take the cores);
  the speedup "with a core per worker" replaces the runs' wall time by their CPU time.

The load average of the machine before and after is printed: other processes share the 2 cores.
The last line is one JSON object.
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import tempfile
import textwrap
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

SCENARIO = """
[system]
name = "paper"
[simulation]
step = 1e-4
stop_time = {stop_time}
[parameters.plant]
m1 = 0.5
q1_start = 0.2
[metrics]
function = "cosim.campaign:campaign_metrics"
[campaign]
seed = 1
samples = {samples}
grid.system.controller = ["proposed", "sfsmc21"]
[campaign.draws.plant.m1]
distribution = "uniform"
low = 0.7
high = 1.3
apply = "scale"
[campaign.draws.plant.q1_start]
distribution = "uniform"
low = -0.8
high = 0.8
apply = "offset"
"""


def _warm(common, runs):
    from fmikit.campaign import worker
    return worker.run_batch(common, runs)[0]["status"]


def measure(sc, systems, n_workers, tmp):
    import pandas as pd
    from distributed import Client, LocalCluster

    from fmikit.campaign import plan, run_campaign
    with LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True, dashboard_address=":0",
                      silence_logs=40) as cluster, Client(cluster) as client:
        client.wait_for_workers(n_workers)
        common, runs = plan(sc, systems)
        # warm-up on every worker: imports, FMU extraction, first instantiation (one short run each)
        short = dict(common, stop_time=sc.start_time + 10 * runs[0]["step"], metrics=None)
        status = client.run(_warm, short, runs[:2])
        assert set(status.values()) == {"ok"}, status
        out = Path(tempfile.mkdtemp(prefix=f"bench_{n_workers}w_", dir=tmp))
        s = run_campaign(sc, out, systems, client=client, progress=False)
    timings = pd.read_parquet(out / "timings.parquet")
    inside = float(timings["elapsed_s"].sum())
    cpu = float(timings["cpu_s"].sum())
    assert s["failed"] == 0 and not s["missing"]
    return {"workers": n_workers, "runs": s["runs"], "wall_s": s["wall_s"], "runs_per_s": s["runs"] / s["wall_s"],
            "inside_s": inside, "cpu_s": cpu, "cpu_share": cpu / inside,
            "overhead": 1.0 - inside / (s["wall_s"] * n_workers),
            "batches": len(list((out / "parts").glob("runs-*.parquet")))}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=48, help="draws per controller (runs = 2 x samples)")
    ap.add_argument("--rounds", type=int, default=3, help="alternating 1-worker / 2-worker rounds")
    ap.add_argument("--stop-time", type=float, default=1.0, help="simulated time per run [s]")
    args = ap.parse_args(argv)

    from cosim import build
    from cosim.campaign import SYSTEMS
    from fmikit.campaign import load
    build.build(quiet=True)
    tmp = tempfile.mkdtemp(prefix="campaign_bench_")
    path = Path(tmp) / "bench.toml"
    path.write_text(textwrap.dedent(SCENARIO.format(stop_time=args.stop_time, samples=args.samples)))
    sc = load(path, SYSTEMS)
    load_before = os.getloadavg()
    rows = []
    for r in range(args.rounds):
        for n in (1, 2):
            m = measure(sc, SYSTEMS, n, tmp)
            m["round"] = r
            rows.append(m)
            print(f"round {r}: {n} worker(s): {m['runs']} runs in {m['wall_s']:.2f} s = {m['runs_per_s']:.3f} runs/s, "
                  f"{m['batches']} batches, overhead {100 * m['overhead']:.2f}%, CPU share inside runs "
                  f"{100 * m['cpu_share']:.0f}%", flush=True)
    load_after = os.getloadavg()
    keys = ("runs_per_s", "overhead", "cpu_s", "cpu_share")
    med = {n: {k: statistics.median(m[k] for m in rows if m["workers"] == n) for k in keys} for n in (1, 2)}
    speedup = med[2]["runs_per_s"] / med[1]["runs_per_s"]
    # the same work with a core per worker (CPU time of the runs instead of their wall time): the engine's
    # own scaling, apart from other processes taking CPU from the workers
    cpu_speedup = 2.0 * med[1]["cpu_s"] / med[2]["cpu_s"] * (1 - med[2]["overhead"]) / (1 - med[1]["overhead"])
    print()
    print("| workers | runs/s (median) | overhead (median) | CPU share inside runs |")
    print("|---|---|---|---|")
    for n in (1, 2):
        print(f"| {n} | {med[n]['runs_per_s']:.3f} | {100 * med[n]['overhead']:.2f}% | {100 * med[n]['cpu_share']:.0f}% |")
    print(f"\n2 workers / 1 worker: {speedup:.3f} measured (target >= 1.8); {cpu_speedup:.3f} with a core per worker "
          "(CPU time of the runs, same overhead); overhead target < 5%")
    print(f"load average before {load_before[0]:.2f}, after {load_after[0]:.2f} (1 min; 2 cores, shared)")
    print(json.dumps({"runs": rows[0]["runs"], "stop_time": args.stop_time, "rounds": args.rounds,
                      "runs_per_s_1": med[1]["runs_per_s"], "runs_per_s_2": med[2]["runs_per_s"], "speedup": speedup,
                      "speedup_core_per_worker": cpu_speedup, "cpu_share_1": med[1]["cpu_share"],
                      "cpu_share_2": med[2]["cpu_share"],
                      "overhead_1": med[1]["overhead"], "overhead_2": med[2]["overhead"],
                      "loadavg_before": load_before[0], "loadavg_after": load_after[0], "raw": rows}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
