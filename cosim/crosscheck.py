"""FMI cross-check artefacts of the arm's FMUs (``python cosim/crosscheck.py --out results/crosscheck``).

The input signals are those each model sees in the paper's closed loop (our master, dependency ordering,
proposed controller): the controllers get measured/desired states and the plant the proposed torques.
The files and their check are those of :mod:`fmikit.crosscheck`; the test
(tests/test_interop_crosscheck.py) re-simulates every FMU from them and compares within RelTol.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from fmikit.crosscheck import START, STEP, STOP, compare, read_opt, simulate_from, structured, write_crosscheck  # noqa: F401

ROOT = Path(__file__).resolve().parent.parent


def closed_loop_signals(fmus):
    from cosim.ssp import paper_connections
    from fmikit.master import simulate
    loop = {"plant": fmus["RobotArmPlant"], "reference": fmus["ReferenceTrajectory"],
            "controller": fmus["ProposedANFTSMC"]}
    record = [dst for _, dst in paper_connections()]
    return simulate(loop, paper_connections(), step=STEP, stop_time=STOP, start_time=START, record=record)


def generate(out_dir, fmus=None):
    from fmpy import read_model_description
    from cosim import build
    if fmus is None:
        fmus = {p.stem: p for p in build.build(quiet=True)}
    loop = closed_loop_signals(fmus)
    signals = {}
    for model, fmu in fmus.items():
        inputs = [v.name for v in read_model_description(str(fmu)).modelVariables if v.causality == "input"]
        if inputs:
            inst = "plant" if model == "RobotArmPlant" else "controller"
            signals[model] = structured(loop.time, {n: loop[f"{inst}.{n}"] for n in inputs})
    return write_crosscheck(out_dir, fmus, signals)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default=str(ROOT / "results" / "crosscheck"))
    args = ap.parse_args(argv)
    for model, d in generate(args.out).items():
        print(f"{model}: {', '.join(sorted(p.name for p in d.iterdir()))}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
