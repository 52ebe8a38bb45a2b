"""The per-run cost of a campaign besides its macro steps: what a short run spends, phase by phase.

``python bench/campaign_setup.py [SCENARIO] [--set KEY=VALUE ...] [--repeat N]``

For the first run of a scenario (default: the paper loop on the native FMUs, 10 macro steps of 1 ms, the
study's metrics, as ``bench/campaign_large.py``), in this process, best of ``--repeat`` (this machine is
shared: the best is the cost, the rest is other jobs):

* the master's phases of one run: Simulation(...) (``construct``), ``initialize`` (instantiate, bind the
  call lists and the C loop, parameters, initialization), ``advance`` (the macro steps), ``close``;
* the metrics function on its result;
* ``run_one``: all of it as a worker's child does it (what the table records as a run's elapsed time);
* per run of a batch of 200: through the child's pipes (``worker.run_runs``), the worker's making of the
  run from the plan (``Planner.run``) and of its part's columns (``store.encode_part``).

The last line is one JSON object.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

import paper_scenario  # noqa: E402  (bench/, the script's folder)


def phases(planner, repeat):
    """Best time [ms] of each phase of run 0."""
    from fmikit.campaign import adapter, worker
    from fmikit.master import Simulation
    common, run = planner.common, planner.run(0)
    metrics = worker.metrics_function(common["metrics"]) if common["metrics"] else None
    fmus = {i: common["sources"][d] for i, d in run["fmus"].items()}
    best = {}
    for _ in range(repeat):
        t = [time.perf_counter()]
        sim = Simulation(adapter._system(fmus, run["connections"]), run["step"], common["stop_time"],
                         start_time=common["start_time"], record=run["record"], parameters=run["parameters"])
        t.append(time.perf_counter())
        sim.initialize()
        t.append(time.perf_counter())
        result = sim.advance()
        t.append(time.perf_counter())
        sim.close()
        t.append(time.perf_counter())
        if metrics:
            metrics(result, {**run, **common["run_info"], "options": common["metrics_options"]})
        t.append(time.perf_counter())
        worker.run_one(common, run)
        t.append(time.perf_counter())
        for name, a, b in zip(("construct", "initialize", "advance", "close", "metrics", "run_one"), t, t[1:]):
            best[name] = min(best.get(name, float("inf")), (b - a) * 1e3)
    return best


def batch_costs(planner, repeat, n=200):
    """Best time [ms] per run of: a batch through the child's pipes, Planner.run, store.encode_part."""
    from fmikit.campaign import store, worker
    runs = [planner.run(r % planner.sc.n_runs) for r in range(n)]
    worker.run_runs(planner.common, runs[:5])              # the child started, its imports done
    best = {}
    for _ in range(max(1, repeat // 50)):
        t0 = time.perf_counter()
        results = worker.run_runs(planner.common, runs)
        t1 = time.perf_counter()
        for r in range(n):
            planner.run(r % planner.sc.n_runs)
        t2 = time.perf_counter()
        store.encode_part(runs, results, store.run_cost)
        t3 = time.perf_counter()
        for name, a, b in (("run_in_child", t0, t1), ("planner_run", t1, t2), ("encode_part", t2, t3)):
            best[name] = min(best.get(name, float("inf")), (b - a) / n * 1e3)
    return best


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenario", nargs="?", default=None)
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    ap.add_argument("--repeat", type=int, default=300)
    ap.add_argument("--fmu-dir", default=None, help="with the default scenario: the FMUs' folder (native/ in it)")
    args = ap.parse_args(argv)
    from cosim.campaign import SYSTEMS
    from fmikit.campaign import load
    from fmikit.campaign.runner import Planner
    path = args.scenario
    if path is None:
        path = Path(tempfile.mkdtemp(prefix="campaign_setup_")) / "setup.toml"
        paper_scenario.write(path, step=1e-3, stop_time=0.01, samples=50, controllers=paper_scenario.CONTROLLERS_ALL,
                             native=True, fmu_dir=args.fmu_dir, fixed={"m1": 0.5, "m2": 1.5},
                             draws=(("m1", 0.7, 1.3, "scale"), ("m2", 0.7, 1.3, "scale")))
    planner = Planner(load(path, SYSTEMS, args.set), SYSTEMS)
    load_before = os.getloadavg()
    best = {**phases(planner, args.repeat), **batch_costs(planner, args.repeat)}
    run = planner.run(0)
    print(f"{planner.sc.source}: run 0 ({round((planner.sc.stop_time - planner.sc.start_time) / run['step'])} macro "
          f"steps), best of {args.repeat} [ms]:")
    for k, v in best.items():
        print(f"  {k:<12}{v:8.3f}")
    print(f"load average before {load_before[0]:.2f}, after {os.getloadavg()[0]:.2f} (1 min; 2 cores, shared)")
    print(json.dumps({"scenario": str(path), "best_ms": best, "loadavg_before": load_before[0]}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
