"""python -m fmikit.master: run FMUs (any FMI 2.0 / 3.0 Co-Simulation or Model Exchange FMU) in the master.

    python -m fmikit.master [INST=]FMU [[INST=]FMU ...] [--connect SRC DST]... [--step H] [--stop T]
        [--start T0] [--set INST.NAME=VALUE]... [--record INST.VAR]... [--every K] [--csv FILE]
        [--model-exchange INST | --model-exchange-all] [--solver cvode|euler] [--rtol R]
        [--step-sizes constant|differences] [--ordering dependencies|jacobi]

An instance is named INST, or after its file (the stem, dots replaced by '_'). --step, --stop and --start
default to the first FMU's DefaultExperiment (stepSize, stopTime, startTime; --start else 0), as
fmpy.simulate_fmu takes them. Inputs left unconnected keep their start values.
--record defaults to every output the master reads. Prints the rows' count, last time and columns (and the
note when an FMU ended the run early) and writes the rows to --csv.

Exit status: 0 when the run reached its stop time or an FMU asked to end it; 1 when an FMU failed
(SimulationError: the rows so far are written to --csv); 2 for an invalid set-up or a broken FMU
(ConfigurationError, one line).
"""
from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from .errors import ConfigurationError, SimulationError


def _instances(specs) -> dict[str, Path]:
    fmus: dict[str, Path] = {}
    for spec in specs:
        name, sep, path = spec.partition("=")
        if not sep:
            name, path = Path(spec).stem.replace(".", "_"), spec
        if name in fmus:
            raise ConfigurationError(f"instance name {name!r} given twice (name them: INST=PATH)")
        fmus[name] = Path(path)
    return fmus


def _parameters(assignments) -> dict:
    from .parameters import parse_assignment
    out: dict = {}
    for text in assignments:
        try:
            inst, name, value = parse_assignment(text)
        except ValueError as e:
            raise ConfigurationError(str(e)) from None
        out.setdefault(inst, {})[name] = value
    return out


def _defaults(system, step, stop, start):
    """--step / --stop / --start from the first FMU's DefaultExperiment when not given (--start: else 0), as
    fmpy.simulate_fmu takes them."""
    inst, md = next(iter(system.model_descriptions.items()))
    de = md.defaultExperiment

    def declared(attr, option):
        text = getattr(de, attr, None) if de is not None else None
        if text is None:
            return None
        try:
            value = float(text)
        except (TypeError, ValueError):
            value = math.nan
        if not math.isfinite(value):
            raise ConfigurationError(f"instance '{inst}': the DefaultExperiment's {attr} {text!r} is not a finite "
                                     f"number (give {option})")
        return value

    if step is None:
        step = declared("stepSize", "--step")
    if stop is None:
        stop = declared("stopTime", "--stop")
    if start is None:
        start = declared("startTime", "--start")
        start = 0.0 if start is None else start
    if step is None or stop is None:
        raise ConfigurationError("--step and --stop are needed (the first FMU declares no DefaultExperiment "
                                 "stepSize/stopTime)")
    return step, stop, start


def parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="python -m fmikit.master", description=__doc__.split("\n\n")[0])
    ap.add_argument("fmus", nargs="+", metavar="[INST=]FMU")
    ap.add_argument("--connect", nargs=2, action="append", default=[], metavar=("SRC", "DST"),
                    help="connect output SRC (inst.var) to input DST")
    ap.add_argument("--step", type=float, default=None)
    ap.add_argument("--stop", type=float, default=None)
    ap.add_argument("--start", type=float, default=None)
    ap.add_argument("--set", action="append", default=[], metavar="INST.NAME=VALUE")
    ap.add_argument("--record", action="append", default=None, metavar="INST.VAR")
    ap.add_argument("--every", type=int, default=1, help="record every K-th communication point")
    ap.add_argument("--csv", default=None)
    me = ap.add_mutually_exclusive_group()
    me.add_argument("--model-exchange", action="append", default=[], metavar="INST",
                    help="run INST through its Model Exchange interface")
    me.add_argument("--model-exchange-all", action="store_true", help="every FMU that has Model Exchange")
    ap.add_argument("--solver", choices=("cvode", "euler"), default="cvode")
    ap.add_argument("--rtol", type=float, default=None, help="CVode's relative tolerance")
    ap.add_argument("--step-sizes", choices=("constant", "differences"), default="constant")
    ap.add_argument("--ordering", choices=("dependencies", "jacobi"), default="dependencies")
    return ap


def run(args) -> int:
    from .execution import Simulation
    from .model_exchange import CVode
    from .system import System
    system = System(_instances(args.fmus), [tuple(c) for c in args.connect], _parameters(args.set),
                    allow_unconnected=True, model_exchange=True if args.model_exchange_all else args.model_exchange)
    step, stop, start = _defaults(system, args.step, args.stop, args.start)
    solver = CVode(relative_tolerance=args.rtol) if args.solver == "cvode" else "euler"
    sim = Simulation(system, step, stop, start_time=start, ordering=args.ordering,
                     record=system.outputs() if args.record is None else args.record, record_every=args.every,
                     solver=solver, step_sizes=args.step_sizes)
    try:
        result = sim.run()
    except SimulationError as e:
        if args.csv:
            e.result.to_csv(args.csv)
        print(f"error: {e}", file=sys.stderr)
        print(f"{len(e.result)} rows recorded before the failure" + (f", written to {args.csv}" if args.csv else ""),
              file=sys.stderr)
        return 1
    if args.csv:
        result.to_csv(args.csv)
    last = f", last at t={result.time[-1]:.12g}" if len(result) else ""
    print(f"{len(result)} rows{last}; columns: time, "
          + ", ".join(result.names + list(result.columns) + list(result.texts)))
    if result.note:
        print(f"note: {result.note}")
    return 0


def main(argv=None) -> int:
    import logging
    logging.basicConfig(level=logging.WARNING, format="%(name)s: %(message)s")
    args = parser().parse_args(argv)
    try:
        return run(args)
    except (ConfigurationError, ValueError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
