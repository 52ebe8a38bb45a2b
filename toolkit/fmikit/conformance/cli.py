"""``python -m fmikit.conformance FMU... [--level standard|strict]`` (console script ``fmikit-conformance``):
the report of every FMU, one line per check and one per failure or advice; the exit code follows the level
(0: no check fails at it)."""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from .rules import LEVELS, STANDARD


def report_text(fmu, results, level, version=None):
    """The report of one FMU: a headline and each result's lines."""
    ok = all(r.ok for r in results)
    advised = sum(bool(r.advice) for r in results)
    head = f"== {Path(fmu).name}" + (f" (FMI {version}.0)" if version else "") + \
        f": {'PASS' if ok else 'FAIL'} at {level}"
    if advised and level == STANDARD:
        head += f", advice from {advised} check{'s' if advised > 1 else ''} (fmikit's house rules)"
    lines = [head]
    for r in results:
        lines += r.lines()
    return "\n".join(lines)


def _version(fmu):
    from .archive import Malformed, open_fmu
    try:
        return open_fmu(fmu).version
    except Malformed:
        return None


def _parser(checks):
    ap = argparse.ArgumentParser(prog="python -m fmikit.conformance",
                                 description="Conformance suite of FMI 2.0 / 3.0 Co-Simulation FMUs")
    ap.add_argument("fmus", nargs="+", help="FMU files")
    ap.add_argument("--checks", help=f"comma-separated subset of: {', '.join(checks)}")
    ap.add_argument("--level", choices=LEVELS, default=STANDARD,
                    help="standard: what FMI requires (fmikit's house rules are advice); strict: the house rules too")
    ap.add_argument("--foreign", help="an FMU whose state every FMU must refuse (default: the next FMU given)")
    ap.add_argument("--cycles", type=int, help="lifecycles per FMU")
    ap.add_argument("--examples", type=int, help="random examples per FMU")
    ap.add_argument("--time-limit", type=float, help="seconds each check may take (default 120)")
    ap.add_argument("--json", help="also write the results to this JSON file")
    ap.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--options", default="{}", help=argparse.SUPPRESS)
    ap.add_argument("--module", default="fmikit.conformance", help=argparse.SUPPRESS)
    return ap


def main(argv=None):
    from . import CHECKS, run
    from .worker import worker
    args = _parser(CHECKS).parse_args(argv)
    checks = args.checks.split(",") if args.checks else None
    if args.worker:
        import importlib
        try:
            worker(args.fmus[0], checks or list(importlib.import_module(args.module).FUNCTIONS),
                   json.loads(args.options), args.module)
        except Exception as e:  # noqa: BLE001 - the supervisor reports one line, never a traceback
            print(f"the worker failed: {type(e).__name__}: {e}", file=sys.stderr)
            return 3
        return 0
    missing = [p for p in args.fmus if not Path(p).is_file()]
    if missing:
        print("error: no such FMU file: " + ", ".join(missing), file=sys.stderr)
        return 2
    options = {k: v for k, v in (("cycles", args.cycles), ("examples", args.examples),
                                 ("time_limit", args.time_limit)) if v is not None}
    results = []
    try:
        for k, fmu in enumerate(args.fmus):
            foreign = args.foreign or (args.fmus[(k + 1) % len(args.fmus)] if len(args.fmus) > 1 else None)
            rs = run(fmu, checks, foreign, level=args.level, **options)
            print(report_text(fmu, rs, args.level, _version(fmu)))
            results += rs
    except ValueError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    if args.json:
        Path(args.json).write_text(json.dumps([r.as_dict() for r in results], indent=2))
    failed = sum(not r.ok for r in results)
    print(f"{len(results) - failed}/{len(results)} checks pass at {args.level}")
    return 0 if failed == 0 else 1
