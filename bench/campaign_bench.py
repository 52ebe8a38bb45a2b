"""Campaign throughput on Dask with 1 and 2 local worker processes, Python and native FMUs, the
scheduling overhead, and each campaign's wall time beside its arithmetic limit.

``python bench/campaign_bench.py [--samples N] [--native-samples M] [--rounds R] [--stop-time T]``
``python bench/campaign_bench.py --scenario FILE [--set KEY=VALUE ...] [--workers W] [--rounds R]``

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
  the speedup "with a core per worker" replaces the runs' wall time by their CPU time;
* the arithmetic limit of a campaign on native FMUs (bench/campaign_arithmetic.py): the sum over its runs of
  their macro steps times the ns per step of their models' own C, called directly, measured in this run;
  on W workers the limit is that over W. The ns per step are measured twice: the loop alone (the other
  cores idle), and W copies of it at once (every core busy, as W workers keep them: what the models'
  arithmetic costs on W cores). Reported for each: wall time / limit, and the runs' CPU time / the
  arithmetic (what the campaign costs per unit of the models' work, whatever else the cores run).

``--scenario FILE`` measures that scenario (e.g. cosim/scenarios/robustness.toml, the robustness study) on
``--workers`` local workers (default 2), ``--rounds`` times, each beside its limit: the mean of the limit
measured right before the campaign and right after it (both printed; the machine's speed drifts).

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
    from distributed import Client

    from fmikit.campaign import run_campaign
    from fmikit.campaign.runner import Planner, _ship, local_cluster
    with local_cluster(n_workers) as cluster, Client(cluster) as client:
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


def limit(sc, systems, workers):
    """The arithmetic limit of ``sc`` on ``workers`` (campaign_arithmetic.campaign_limit), or None for
    FMUs that ship no model C (Python FMUs)."""
    import campaign_arithmetic as ca
    try:
        return ca.campaign_limit(sc, systems, workers)
    except ca.ArithmeticUnavailable:
        return None


def with_limit(m, lim):
    """Add the limit's figures to a measurement ``m``: limit_s (on its workers), wall / limit, CPU / arithmetic."""
    if lim is not None:
        m.update(limit_s=lim["cpu_s"] / m["workers"], arithmetic_cpu_s=lim["cpu_s"],
                 wall_over_limit=m["wall_s"] / (lim["cpu_s"] / m["workers"]), cpu_over_arithmetic=m["cpu_s"] / lim["cpu_s"],
                 arithmetic_at_once_cpu_s=lim["cpu_s_at_once"], limit_at_once_s=lim["cpu_s_at_once"] / m["workers"],
                 wall_over_limit_at_once=m["wall_s"] / (lim["cpu_s_at_once"] / m["workers"]),
                 cpu_over_arithmetic_at_once=m["cpu_s"] / lim["cpu_s_at_once"])
    return m


def bench_scenario(args):
    """--scenario: that campaign on --workers local workers, --rounds times, beside its arithmetic limit."""
    from cosim.campaign import SYSTEMS
    from fmikit.campaign import load
    sc = load(args.scenario, SYSTEMS, args.set)
    tmp = tempfile.mkdtemp(prefix="campaign_bench_")
    load_before = os.getloadavg()
    rows = []
    for r in range(args.rounds):
        # the limit brackets the campaign, measured right before and right after it: this shared machine's
        # speed drifts by tens of percent within minutes, and the mean of the two is the speed the campaign had
        before = limit(sc, SYSTEMS, args.workers)
        m = measure(sc, SYSTEMS, args.workers, tmp)
        after = limit(sc, SYSTEMS, args.workers) if before is not None else None
        lim = None if before is None else {k: (before[k] + after[k]) / 2 for k in ("cpu_s", "cpu_s_at_once")}
        m = with_limit(m, lim)
        if lim is not None:
            m.update(arithmetic_cpu_s_before=before["cpu_s"], arithmetic_cpu_s_after=after["cpu_s"])
        m["round"] = r
        rows.append(m)
        line = (f"round {r}: {sc.source}: {m['runs']} runs on {args.workers} workers in {m['wall_s']:.1f} s, "
                f"overhead {100 * m['overhead']:.2f}%, CPU share {100 * m['cpu_share']:.0f}%")
        if lim is not None:
            line += (f"; arithmetic alone {lim['cpu_s']:.1f} s CPU (before {before['cpu_s']:.1f}, after "
                     f"{after['cpu_s']:.1f}), limit {m['limit_s']:.1f} s: wall / limit = "
                     f"{m['wall_over_limit']:.3f}, runs' CPU / arithmetic = {m['cpu_over_arithmetic']:.3f}; "
                     f"arithmetic {args.workers} at once {lim['cpu_s_at_once']:.1f} s CPU, limit "
                     f"{m['limit_at_once_s']:.1f} s: wall / limit = {m['wall_over_limit_at_once']:.3f}, runs' CPU / "
                     f"arithmetic = {m['cpu_over_arithmetic_at_once']:.3f}")
        print(line, flush=True)
    load_after = os.getloadavg()
    print(f"load average before {load_before[0]:.2f}, after {load_after[0]:.2f} (1 min; 2 cores, shared)")
    print(json.dumps({"scenario": sc.source, "workers": args.workers, "loadavg_before": load_before[0],
                      "loadavg_after": load_after[0], "raw": rows}))
    return 0


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default=None, help="measure this scenario file instead (with --workers, --set)")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="with --scenario: override a key")
    ap.add_argument("--workers", type=int, default=2, help="with --scenario: local worker processes")
    ap.add_argument("--samples", type=int, default=48, help="draws per controller (runs = 2 x samples), Python FMUs")
    ap.add_argument("--native-samples", type=int, default=480, help="the same with the native FMUs (0: none)")
    ap.add_argument("--fmu-dir", default=None,
                    help="folder of the FMUs (the native ones in its native/; default: the study's fmus/)")
    ap.add_argument("--rounds", type=int, default=3, help="alternating 1-worker / 2-worker rounds")
    ap.add_argument("--stop-time", type=float, default=1.0, help="simulated time per run [s]")
    args = ap.parse_args(argv)
    if args.scenario:
        return bench_scenario(args)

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
            lim = limit(sc, SYSTEMS, 1)
            for n in (1, 2):
                m = with_limit(measure(sc, SYSTEMS, n, tmp), lim)
                m["round"], m["fmus"] = r, kind
                rows.append(m)
                print(f"round {r}: {kind} FMUs, {n} worker(s): {m['runs']} runs in {m['wall_s']:.2f} s = "
                      f"{m['runs_per_s']:.3f} runs/s, {m['batches']} batches, overhead {100 * m['overhead']:.2f}%, "
                      f"CPU share inside runs {100 * m['cpu_share']:.0f}%"
                      + (f"; limit {m['limit_s']:.2f} s, wall / limit {m['wall_over_limit']:.3f}, CPU / arithmetic "
                         f"{m['cpu_over_arithmetic']:.3f}" if lim else ""), flush=True)
    return report(args, scenarios, rows, load_before)


def report(args, scenarios, rows, load_before):
    """The medians of the rounds: a table, the ratios, one JSON line."""
    load_after = os.getloadavg()
    keys = ("runs_per_s", "overhead", "cpu_s", "cpu_share")
    med = {(kind, n): {k: statistics.median(m[k] for m in rows if m["workers"] == n and m["fmus"] == kind)
                       for k in keys} for kind in scenarios for n in (1, 2)}
    print()
    print("| FMUs | workers | runs/s (median) | overhead (median) | CPU share inside runs | wall / limit | CPU / arithmetic |")
    print("|---|---|---|---|---|---|---|")
    for (kind, n), m in med.items():
        lim = [x for x in rows if x["workers"] == n and x["fmus"] == kind and "wall_over_limit" in x]
        ratios = (f"{statistics.median(x['wall_over_limit'] for x in lim):.3f} | "
                  f"{statistics.median(x['cpu_over_arithmetic'] for x in lim):.3f}") if lim else "- | -"
        print(f"| {kind} | {n} | {m['runs_per_s']:.3f} | {100 * m['overhead']:.2f}% | {100 * m['cpu_share']:.0f}% | {ratios} |")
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
