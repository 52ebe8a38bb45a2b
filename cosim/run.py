"""Run the paper's study through the FMUs: ``python cosim/run.py [options]``.

Without options: the four controllers from the paper's initial state for 10 s at the default step
(5e-5 s), dependencies ordering, one process per controller (as many at a time as there are cores).
Builds any FMU of fmus/ that is missing or stale first, with this machine's binary only (FMUs for other
machines: ``python cosim/build.py``, every platform). Prints the Table 3 comparison and the
Section 4.2 claims; writes into results/ (``--out``): <key>.csv per controller, metrics.json and
Figs. 1-7 (PNG). ``--steps h1,h2,..`` reruns the study at each step into <out>/h=<step>/ and writes
steps.csv, steps.md and the figures steps_metrics.png, steps_torques.png.

Errors (missing/corrupt FMU, bad modelDescription, bad connection, invalid parameter, FMU error
during the run) end with one line on stderr and exit code 1 (``--debug``: the traceback and the FMU
log). After an FMU error during a run the rows recorded so far are in <out>/<key>.csv.
"""
from __future__ import annotations

import argparse
import json
import logging
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path


from cosim import study
from fmikit.campaign.progress import Progress
from fmikit.master import ConfigurationError, parse_assignment

#: full-resolution window returned for the step study's torque figure
ZOOM = (5.0, 5.05)
#: at most this many rows of each run are kept for the figures (the metrics use every step)
PLOT_ROWS = 200_001


class UsageError(Exception):
    pass


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message}\n")


def parse_args(argv):
    ap = _Parser(prog="run.py", description=__doc__.splitlines()[0],
                 formatter_class=argparse.RawDescriptionHelpFormatter, epilog="\n".join(__doc__.splitlines()[2:]))
    ap.add_argument("--controllers", default=",".join(study.CONTROLLER_FMUS),
                    help=f"comma list of {', '.join(study.CONTROLLER_FMUS)} (default: all)")
    ap.add_argument("--step", type=float, default=study.DEFAULT_STEP,
                    help=f"macro (communication) step in s (default {study.DEFAULT_STEP:g})")
    ap.add_argument("--stop-time", type=float, default=study.STOP_TIME, help="end time in s (default 10)")
    ap.add_argument("--algorithm", choices=study.ALGORITHMS, default="dependencies",
                    help="master ordering (default: dependencies; jacobi adds a one-step delay)")
    ap.add_argument("--out", default="results", help="output folder (default: results/)")
    ap.add_argument("--steps", default=None,
                    help="step study: comma list of macro steps h1,h2,... (each a full study into OUT/h=<h>/)")
    ap.add_argument("--param", action="append", default=[], metavar="INST.NAME=VALUE",
                    help="parameter of instance plant, reference or controller (the controller's applies to every "
                         "controller run), e.g. plant.m1=0.6, controller.nominal.m2=1.5 (repeatable)")
    ap.add_argument("--native", action="store_true",
                    help="use the native (C) FMUs of fmus/native/ (built when stale; docs/NATIVE.md)")
    ap.add_argument("--fmu-dir", default=None,
                    help="folder with the six FMUs, used as they are (default: fmus/, rebuilt when stale)")
    ap.add_argument("--plant-fmu", default=None, help="plant FMU to use instead of <fmu-dir>/RobotArmPlant.fmu")
    ap.add_argument("--reference-fmu", default=None,
                    help="reference FMU to use instead of <fmu-dir>/ReferenceTrajectory.fmu")
    ap.add_argument("--controller-fmu", default=None,
                    help="controller FMU to use (only with a single --controllers key)")
    ap.add_argument("--csv-step", type=float, default=1e-3,
                    help="time between CSV rows in s (default 1e-3; 0: every macro step). Metrics use every step")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1,
                    help="parallel processes (default: number of cores; 1: in this process)")
    ap.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    ap.add_argument("--debug", action="store_true", help="show tracebacks and the FMUs' log messages")
    return ap.parse_args(argv)


def parameters(args):
    """{inst: {name: value}} from the --param options (checked by the master before any run)."""
    out = {}
    for text in args.param:
        try:
            inst, name, value = parse_assignment(text)
        except ValueError as e:
            raise UsageError(f"--param: {e}") from None
        out.setdefault(inst, {})[name] = value
    return out


def _steps(text):
    try:
        steps = [float(s) for s in text.split(",") if s.strip()]
    except ValueError:
        raise UsageError(f"--steps {text!r}: expected a comma list of numbers") from None
    if not steps or any(not h > 0 for h in steps):
        raise UsageError(f"--steps {text!r}: expected positive steps")
    return steps


# ----------------------------------------------------------------------------------------------------------
# Workers
# ----------------------------------------------------------------------------------------------------------

def _job(key, step, cfg):
    """One controller run (in a worker process): metrics at full resolution, data thinned for plots."""
    r = study.run_controller(key, step=step, **cfg)
    d = r.pop("data")
    n = len(d["time"])
    every = max(1, -(-n // PLOT_ROWS))
    r["plot"] = {k: v[::every].copy() for k, v in d.items()}
    sel = (d["time"] >= ZOOM[0]) & (d["time"] <= ZOOM[1])
    r["zoom"] = {k: v[sel].copy() for k, v in d.items()} if sel.any() else None
    return r


def run_jobs(jobs, n_workers):
    """jobs: [(key, step, cfg)] -> ({(key, step): result}, [(key, step, error)]).

    Progress (runs done, failed, rate, time left) on stderr when it is a terminal (fmikit.campaign.Progress).
    """
    results, errors = {}, []
    progress = Progress(len(jobs), label="runs", enabled=sys.stderr.isatty())
    if n_workers <= 1 or len(jobs) == 1:
        for key, step, cfg in jobs:
            try:
                results[(key, step)] = _job(key, step, cfg)
                progress.update(ok=1, force=True)
            except study.StudyError as e:
                errors.append((key, step, e))
                progress.update(failed=1, force=True)
        progress.close()
        return results, errors
    # longest runs first (smallest step) for a balanced pool
    order = sorted(jobs, key=lambda j: j[1])
    with ProcessPoolExecutor(max_workers=min(n_workers, len(jobs))) as pool:
        futures = {pool.submit(_job, key, step, cfg): (i, key, step) for i, (key, step, cfg) in enumerate(order)}
        for fut in as_completed(futures):
            i, key, step = futures[fut]
            try:
                results[(key, step)] = fut.result()
                progress.update(ok=1, force=True)
            except study.StudyError as e:
                errors.append((i, key, step, e))
                progress.update(failed=1, force=True)
    progress.close()
    return results, [e[1:] for e in sorted(errors, key=lambda e: e[0])]


# ----------------------------------------------------------------------------------------------------------
# Outputs
# ----------------------------------------------------------------------------------------------------------

def write_study(out, step, stop_time, algorithm, runs, figures=True):
    """metrics.json and Figs. 1-7 for {key: result} into ``out``."""
    out.mkdir(parents=True, exist_ok=True)
    doc = {"step": step, "stop_time": stop_time, "algorithm": algorithm,
           "controllers": {k: {**r["metrics"], "run_time_s": r["elapsed"], "csv": Path(r["csv"]).name}
                           for k, r in runs.items()}}
    (out / "metrics.json").write_text(json.dumps(doc, indent=2) + "\n")
    if figures:
        from cosim import figures as F
        main_key = "proposed" if "proposed" in runs else next(iter(runs))
        F.single_controller_figures(main_key, runs[main_key]["plot"], out, step)
        F.comparison_figures({k: r["plot"] for k, r in runs.items()}, out, step)


def report(step, stop_time, algorithm, runs, wall):
    m = {k: r["metrics"] for k, r in runs.items()}
    lines = [f"Study: {len(runs)} controllers, step {step:g} s, {stop_time:g} s, {algorithm} ordering, "
             f"wall time {wall:.1f} s (runs: " + ", ".join(f"{k} {r['elapsed']:.1f} s" for k, r in runs.items())
             + ")", "", "Table 3 (ours vs the paper; ISV = ∫τ² dt as defined, not comparable, see README):", "",
             study.comparison_table(m), ""]
    s = study.savings_table(m)
    if s:
        lines += ["Section 4.2 claims of the proposed controller (ours vs the paper's):", "", s, ""]
    if len(m) > 1:
        lines += [study.rankings(m), ""]
    lines += ["Other metrics (chattering: rms of τ above 20 Hz without 95-105 Hz, on t >= "
              f"{next(iter(m.values()))['chattering_window'][0]:g} s):", "",
              "| controller | peak τ1 [N·m] | peak τ2 [N·m] | chattering τ1 [N·m] | chattering τ2 [N·m] |",
              "|---|---|---|---|---|"]
    for k, v in m.items():
        lines.append(f"| {study.LABELS[k]} | {v['peak_torque'][0]:.4g} | {v['peak_torque'][1]:.4g} | "
                     f"{v['chattering'][0]:.4g} | {v['chattering'][1]:.4g} |")
    return "\n".join(lines)


def write_step_study(out, by_step, zooms, keys, figures=True):
    cols = [("iae", "IAE"), ("t_adj", "t_adj"), ("isv", "ISV"), ("peak_torque", "peak_tau"),
            ("chattering", "chattering"), ("max_late_error", "max_late_error")]
    header = ["step", "controller"] + [f"{c}{j}" for _, c in cols for j in (1, 2)]
    rows = []
    for h in sorted(by_step):
        for k in keys:
            if k in by_step[h]:
                m = by_step[h][k]
                rows.append([f"{h:g}", k] + [f"{m[name][j]:.6g}" for name, _ in cols for j in (0, 1)])
    (out / "steps.csv").write_text("\n".join(",".join(r) for r in [header] + rows) + "\n")
    md = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)] + ["| " + " | ".join(r) + " |" for r in rows]
    (out / "steps.md").write_text("\n".join(md) + "\n")
    if figures:
        from cosim import figures as F
        F.step_study_figures(by_step, zooms, out, ZOOM)
    return "\n".join(md)


# ----------------------------------------------------------------------------------------------------------

def _configure_logging(debug):
    if debug:
        logging.basicConfig(level=logging.DEBUG, format="%(levelname)s %(name)s: %(message)s", stream=sys.stderr)
    else:
        # FMU messages are collected by cosim.study and named in the one-line error; nothing else on stderr
        logging.getLogger("cosim").addHandler(logging.NullHandler())
        logging.getLogger("cosim").propagate = False


def _main(args):
    keys = [k.strip() for k in args.controllers.split(",") if k.strip()]
    unknown = [k for k in keys if k not in study.CONTROLLER_FMUS]
    if not keys or unknown:
        raise UsageError(f"--controllers: unknown {', '.join(unknown) or '(none given)'}; "
                         f"known: {', '.join(study.CONTROLLER_FMUS)}")
    if args.controller_fmu and len(keys) != 1:
        raise UsageError("--controller-fmu needs exactly one --controllers key")
    params = parameters(args)
    steps = _steps(args.steps) if args.steps else [args.step]
    out = Path(args.out)

    if args.fmu_dir is None:
        from cosim import build
        needed = [study.CONTROLLER_FMUS[k] for k in keys if not args.controller_fmu]
        needed += [n for n, opt in ((study.PLANT_FMU, args.plant_fmu), (study.REFERENCE_FMU, args.reference_fmu))
                   if not opt]
        if args.native:
            from cosim import native_build
            native_build.build(needed, quiet=not args.debug)
            fmu_dir = native_build.native_dir(study.FMU_DIR)
        else:
            build.build(needed, quiet=not args.debug, platforms="host")   # run here only
            fmu_dir = study.FMU_DIR
    else:
        fmu_dir = Path(args.fmu_dir)

    cfg = dict(stop_time=args.stop_time, algorithm=args.algorithm, fmu_dir=fmu_dir, plant_fmu=args.plant_fmu,
               reference_fmu=args.reference_fmu, controller_fmu=args.controller_fmu, parameters=params,
               csv_step=args.csv_step)
    # the master's configuration check in this process, before any worker starts: FMU files, model
    # descriptions, connections, and every parameter's name, type, causality, variability and min/max
    for k in keys:
        try:
            study.make_system(study.fmu_paths(k, fmu_dir, args.plant_fmu, args.reference_fmu, args.controller_fmu),
                              params)
        except ConfigurationError as e:
            raise study.StudyError(f"{k}: {study._one_line(e)}") from e

    def folder(h):
        return out / f"h={h:g}" if args.steps else out

    jobs = [(k, h, {**cfg, "out_dir": folder(h)}) for h in steps for k in keys]
    t0 = time.perf_counter()
    results, errors = run_jobs(jobs, args.jobs)
    wall = time.perf_counter() - t0
    if errors:
        k, h, e = errors[0]
        more = [f"{k2} (h={h2:g})" if args.steps else k2 for k2, h2, _ in errors[1:]]
        msg = str(e) + (f" [also failed: {', '.join(more)}]" if more else "")
        raise study.StudyError(msg) from e

    by_step, zooms = {}, {}
    for h in steps:
        runs = {k: results[(k, h)] for k in keys}
        write_study(folder(h), h, args.stop_time, args.algorithm, runs, figures=not args.no_figures)
        print(report(h, args.stop_time, args.algorithm, runs, wall if not args.steps else
                     sum(r["elapsed"] for r in runs.values())))
        print(f"\nwrote {folder(h)}/: " + ", ".join(f"{k}.csv" for k in keys) + ", metrics.json"
              + ("" if args.no_figures else ", fig1..fig7 *.png") + "\n", flush=True)
        by_step[h] = {k: r["metrics"] for k, r in runs.items()}
        zooms[h] = {k: r["zoom"] for k, r in runs.items() if r["zoom"] is not None}
    if args.steps:
        out.mkdir(parents=True, exist_ok=True)
        print("Step study:\n")
        print(write_step_study(out, by_step, zooms, keys, figures=not args.no_figures))
        print(f"\nwrote {out}/steps.csv, steps.md" + ("" if args.no_figures else ", steps_metrics.png, steps_torques.png")
              + f" (wall time {wall:.1f} s)")
    return 0


def main(argv=None):
    args = parse_args(argv)
    _configure_logging(args.debug)
    try:
        return _main(args)
    except KeyboardInterrupt:
        if args.debug:
            raise
        print("run.py: interrupted", file=sys.stderr)
        return 130
    except Exception as e:  # noqa: BLE001 - one line, no traceback (--debug shows it)
        if args.debug:
            raise
        kind = "" if isinstance(e, (study.StudyError, UsageError, ConfigurationError)) else f"{type(e).__name__}: "
        text = " ".join(f"{kind}{e}".split())
        print(f"run.py: error: {text}" + ("" if kind == "" else " (--debug shows the traceback)"), file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
