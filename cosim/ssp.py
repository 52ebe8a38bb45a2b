"""SSP 1.0 export/validation/run of the paper's closed loop (the generic part is :mod:`fmikit.ssp`).

    python cosim/ssp.py export --controller proposed --out results/paper.ssp [--stop 10]
    python cosim/ssp.py validate results/paper.ssp
    python cosim/ssp.py run results/paper.ssp [--importer ours|libcosim] [--step 1e-4] [--stop 1]
        [--ordering dependencies|jacobi] [--csv out.csv]
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from cosim.study import CONNECTIONS, REFERENCE, STATE, TORQUE  # noqa: F401 - the paper's system, defined once
from cosim.study import CONTROLLER_FMUS as CONTROLLERS
from fmikit import ssp as _ssp
from fmikit.ssp import load_ssp, read_ssp, run_ssp, validate_ssd  # noqa: F401

ROOT = Path(__file__).resolve().parent.parent


def paper_connections():
    return list(CONNECTIONS)


def paper_fmus(controller="proposed", fmu_dir=None):
    """{instance: FMU path} of the paper's loop (built if stale)."""
    from cosim import build
    ident = CONTROLLERS[controller]
    names = ["RobotArmPlant", "ReferenceTrajectory", ident]
    kw = {} if fmu_dir is None else {"out_dir": Path(fmu_dir)}
    paths = {p.stem: p for p in build.build(names, quiet=True, **kw)}
    return {"plant": paths["RobotArmPlant"], "reference": paths["ReferenceTrajectory"], "controller": paths[ident]}


def export_ssp(out, controller="proposed", parameters=None, start_time=0.0, stop_time=10.0, fmus=None):
    """The paper's system as an SSP 1.0 archive; parameters {"inst.var": value} override the defaults."""
    return _ssp.export_ssp(out, fmus or paper_fmus(controller), paper_connections(), parameters, start_time,
                           stop_time, name=f"paper_{controller}",
                           description="Two-link arm, reference and controller",
                           generation_tool="fmi-arm-cosim cosim/ssp.py")


def libcosim_run(system, step_ns, stop_time, record, parameters=None):
    """The paper's loop in libcosim (see fmikit.ssp.libcosim_run)."""
    return _ssp.libcosim_run(system, step_ns, stop_time, record, paper_connections(), parameters)


# ------------------------------------------------------------------------------------------------------
# CLI
# ------------------------------------------------------------------------------------------------------

def main(argv=None):
    ap = argparse.ArgumentParser(description="SSP export/validation/run of the paper's system")
    sub = ap.add_subparsers(dest="cmd", required=True)
    e = sub.add_parser("export")
    e.add_argument("--controller", default="proposed", choices=sorted(CONTROLLERS))
    e.add_argument("--out", default=str(ROOT / "results" / "paper.ssp"))
    e.add_argument("--stop", type=float, default=10.0)
    v = sub.add_parser("validate")
    v.add_argument("ssp")
    r = sub.add_parser("run")
    r.add_argument("ssp")
    r.add_argument("--importer", default="ours", choices=["ours", "libcosim"])
    r.add_argument("--step", type=float, default=1e-4)
    r.add_argument("--stop", type=float, default=1.0)
    r.add_argument("--ordering", default="dependencies", choices=["dependencies", "jacobi"])
    r.add_argument("--csv")
    args = ap.parse_args(argv)
    if args.cmd == "export":
        out = export_ssp(args.out, args.controller, stop_time=args.stop)
        errors = validate_ssd(out)
        print(f"wrote {out}" + ("" if not errors else "; INVALID: " + "; ".join(errors)))
        return 1 if errors else 0
    if args.cmd == "validate":
        errors = validate_ssd(args.ssp)
        print("valid SSP 1.0 SystemStructure.ssd" if not errors else "\n".join(errors))
        return 1 if errors else 0
    record = [f"plant.{n}" for n in STATE] + [f"controller.{n}" for n in TORQUE]
    if args.importer == "ours":
        res = run_ssp(args.ssp, args.step, args.stop, args.ordering, record)
        time, values = res.time, {k: res[k] for k in record}
    else:
        time, values = libcosim_run(args.ssp, round(args.step * 1e9), args.stop, record)
    import numpy as np
    table = np.column_stack([time] + [values[k] for k in record])
    if args.csv:
        np.savetxt(args.csv, table, fmt="%.17g", delimiter=",", comments="",
                   header=",".join(["time"] + record))
    print(f"{len(time)} rows to t = {time[-1]:.6g} s; final " +
          ", ".join(f"{k} = {values[k][-1]:.6g}" for k in record))
    return 0


if __name__ == "__main__":
    sys.exit(main())
