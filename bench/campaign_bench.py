"""Campaign throughput on Dask with 1 and 2 local worker processes, Python and native FMUs, and the
scheduling overhead.

``python bench/campaign_bench.py [--samples N] [--native-samples M] [--rounds R] [--stop-time T]``

The campaign: the paper's loop (plant, reference, proposed or SFSMC [21]) at h = 1e-4 s for ``--stop-time``
seconds, masses and initial errors drawn, 2 x N runs on the Python FMUs and 2 x M runs on the native
ones (when fmus/native/ holds them: ``python cosim/build.py --native``). For each round, FMU kind and
worker count (1, 2, alternating, because this shared machine's speed drifts), a LocalCluster is started,
given the campaign's files and warmed up (imports, FMU extraction: not timed), then the campaign runs
through fmikit.campaign.run_campaign into a fresh folder. Reported per configuration (median over the
rounds):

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
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

import paper_scenario  # noqa: E402  (bench/, the script's folder)



def _warm(common, runs):
    from fmikit.campaign import worker
    return worker.run_runs(common, runs)[0]["status"]


def measure(sc, systems, n_workers, tmp):
    import pandas as pd
    from distributed import Client, LocalCluster

    from fmikit.campaign import run_campaign
    from fmikit.campaign.runner import Planner, _ship
    with LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address="127.0.0.1:0", silence_logs=40) as cluster, Client(cluster) as client:
        client.wait_for_workers(n_workers)
        planner = Planner(sc, systems)
        common, runs = planner.common, [planner.run(0), planner.run(1)]
        _ship(client, planner, sc)
        # warm-up on every worker: imports, FMU extraction, first instantiation (one short run each)
        short = dict(common, stop_time=sc.start_time + 10 * runs[0]["step"], metrics=None)
        status = client.run(_warm, short, runs)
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
    ap.add_argument("--samples", type=int, default=48, help="draws per controller (runs = 2 x samples), Python FMUs")
    ap.add_argument("--native-samples", type=int, default=480, help="the same with the native FMUs (0: none)")
    ap.add_argument("--fmu-dir", default=None,
                    help="folder of the FMUs (the native ones in its native/; default: the study's fmus/)")
    ap.add_argument("--rounds", type=int, default=3, help="alternating 1-worker / 2-worker rounds")
    ap.add_argument("--stop-time", type=float, default=1.0, help="simulated time per run [s]")
    args = ap.parse_args(argv)

    from cosim import build
    from cosim.campaign import SYSTEMS, uses_native
    from cosim.study import FMU_DIR
    from fmikit.campaign import load
    build.build(quiet=True)
    tmp = tempfile.mkdtemp(prefix="campaign_bench_")
    kinds = {"python": args.samples}
    fmu_dir = Path(args.fmu_dir).resolve() if args.fmu_dir else FMU_DIR
    if args.native_samples and uses_native(fmu_dir):
        kinds["native"] = args.native_samples
    scenarios = {}
    for kind, samples in kinds.items():
        path = Path(tmp) / f"bench_{kind}.toml"
        paper_scenario.write(path, step=1e-4, stop_time=args.stop_time, samples=samples,
                             controllers=("proposed", "sfsmc21"), native=kind == "native",
                             fmu_dir=fmu_dir if args.fmu_dir and kind == "native" else None,
                             fixed={"m1": 0.5, "q1_start": 0.2},
                             draws=(("m1", 0.7, 1.3, "scale"), ("q1_start", -0.8, 0.8, "offset")))
        scenarios[kind] = load(path, SYSTEMS)
    load_before = os.getloadavg()
    rows = []
    for r in range(args.rounds):
        for kind, sc in scenarios.items():
            for n in (1, 2):
                m = measure(sc, SYSTEMS, n, tmp)
                m["round"], m["fmus"] = r, kind
                rows.append(m)
                print(f"round {r}: {kind} FMUs, {n} worker(s): {m['runs']} runs in {m['wall_s']:.2f} s = "
                      f"{m['runs_per_s']:.3f} runs/s, {m['batches']} batches, overhead {100 * m['overhead']:.2f}%, "
                      f"CPU share inside runs {100 * m['cpu_share']:.0f}%", flush=True)
    load_after = os.getloadavg()
    keys = ("runs_per_s", "overhead", "cpu_s", "cpu_share")
    med = {(kind, n): {k: statistics.median(m[k] for m in rows if m["workers"] == n and m["fmus"] == kind)
                       for k in keys} for kind in scenarios for n in (1, 2)}
    print()
    print("| FMUs | workers | runs/s (median) | overhead (median) | CPU share inside runs |")
    print("|---|---|---|---|---|")
    for (kind, n), m in med.items():
        print(f"| {kind} | {n} | {m['runs_per_s']:.3f} | {100 * m['overhead']:.2f}% | {100 * m['cpu_share']:.0f}% |")
    summary = {"stop_time": args.stop_time, "rounds": args.rounds}
    for kind in scenarios:
        one, two = med[(kind, 1)], med[(kind, 2)]
        speedup = two["runs_per_s"] / one["runs_per_s"]
        # the same work with a core per worker (CPU time of the runs instead of their wall time): the engine's
        # own scaling, apart from other processes taking CPU from the workers
        cpu_speedup = 2.0 * one["cpu_s"] / two["cpu_s"] * (1 - two["overhead"]) / (1 - one["overhead"])
        print(f"\n{kind} FMUs: 2 workers / 1 worker: {speedup:.3f} measured (target >= 1.8); {cpu_speedup:.3f} with a "
              "core per worker (CPU time of the runs, same overhead); overhead target < 5%")
        summary.update({f"{kind}_runs_per_s_1": one["runs_per_s"], f"{kind}_runs_per_s_2": two["runs_per_s"],
                        f"{kind}_speedup": speedup, f"{kind}_speedup_core_per_worker": cpu_speedup,
                        f"{kind}_overhead_1": one["overhead"], f"{kind}_overhead_2": two["overhead"],
                        f"{kind}_cpu_share_2": two["cpu_share"]})
    if "native" in scenarios:
        ratio = med[("native", 2)]["runs_per_s"] / med[("python", 2)]["runs_per_s"]
        summary["native_over_python_2"] = ratio
        print(f"native / Python FMUs, 2 workers: {ratio:.2f}x runs/s (target >= 15)")
    print(f"load average before {load_before[0]:.2f}, after {load_after[0]:.2f} (1 min; 2 cores, shared)")
    print(json.dumps({**summary, "loadavg_before": load_before[0], "loadavg_after": load_after[0], "raw": rows}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
