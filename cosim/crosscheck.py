"""FMI cross-check artefacts of every FMU (``python cosim/crosscheck.py --out results/crosscheck``).

For each FMU, in ``<out>/<model>/`` (the per-model folder of the FMI cross-check rules,
fmus/2.0/cs/<platform>/<tool>/<version>/<model>/):

* ``<model>.fmu``       a copy of the FMU;
* ``<model>_in.csv``    input signals (models with inputs), sampled at every communication point: the
                        signals the model sees in the paper's closed loop (our master, dependency
                        ordering, proposed controller), so the controllers get measured/desired states
                        and the plant the proposed torques;
* ``<model>_ref.csv``   reference outputs: fmpy.simulate_fmu of the FMU alone, driven by ``_in.csv``;
* ``<model>_ref.opt``   StartTime, StopTime, StepSize, RelTol.

The test (tests/test_interop_crosscheck.py) re-simulates every FMU from these files and compares within
RelTol (|y - y_ref| <= RelTol * max(1, max |y_ref|) per signal).
"""
from __future__ import annotations

import argparse
import shutil
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

START, STOP, STEP, RELTOL = 0.0, 1.0, 1e-3, 1e-6


def write_opt(path, start=START, stop=STOP, step=STEP, reltol=RELTOL):
    Path(path).write_text(f"StartTime, {start!r}\nStopTime, {stop!r}\nStepSize, {step!r}\nRelTol, {reltol!r}\n")


def read_opt(path):
    opts = {}
    for line in Path(path).read_text().splitlines():
        if "," in line:
            k, v = line.split(",", 1)
            opts[k.strip()] = float(v)
    return opts


def simulate_from(fmu, opts, inputs=None):
    """fmpy.simulate_fmu of one FMU with the cross-check options and input signals (structured array)."""
    from fmpy import read_model_description, simulate_fmu
    md = read_model_description(str(fmu))
    outputs = [v.name for v in md.modelVariables if v.causality == "output"]
    return simulate_fmu(str(fmu), start_time=opts["StartTime"], stop_time=opts["StopTime"],
                        output_interval=opts["StepSize"], relative_tolerance=opts["RelTol"],
                        input=inputs, output=outputs, fmi_type="CoSimulation")


def closed_loop_signals(fmus):
    from fmikit.master import simulate
    from cosim.ssp import paper_connections
    loop = {"plant": fmus["RobotArmPlant"], "reference": fmus["ReferenceTrajectory"],
            "controller": fmus["ProposedANFTSMC"]}
    record = [dst for _, dst in paper_connections()]
    return simulate(loop, paper_connections(), step=STEP, stop_time=STOP, start_time=START, record=record)


def _structured(time, columns):
    arr = np.empty(len(time), dtype=[("time", np.float64)] + [(n, np.float64) for n in columns])
    arr["time"] = time
    for n, col in columns.items():
        arr[n] = col
    return arr


def generate(out_dir, fmus=None):
    from fmpy import read_model_description
    from fmpy.util import write_csv
    from cosim import build
    if fmus is None:
        fmus = {p.stem: p for p in build.build(quiet=True)}
    loop = closed_loop_signals(fmus)
    out_dir = Path(out_dir)
    written = {}
    for model, fmu in sorted(fmus.items()):
        d = out_dir / model
        d.mkdir(parents=True, exist_ok=True)
        shutil.copy2(fmu, d / f"{model}.fmu")
        md = read_model_description(str(fmu))
        inputs = [v.name for v in md.modelVariables if v.causality == "input"]
        signal = None
        if inputs:
            inst = "plant" if model == "RobotArmPlant" else "controller"
            signal = _structured(loop.time, {n: loop[f"{inst}.{n}"] for n in inputs})
            write_csv(str(d / f"{model}_in.csv"), signal)
        write_opt(d / f"{model}_ref.opt")
        ref = simulate_from(d / f"{model}.fmu", read_opt(d / f"{model}_ref.opt"), signal)
        write_csv(str(d / f"{model}_ref.csv"), ref)
        written[model] = d
    return written


def compare(result, reference, reltol):
    """Problems of result vs reference (same time grid; per-signal tolerance RelTol * max(1, max|ref|))."""
    problems = []
    if len(result) != len(reference) or not np.allclose(result["time"], reference["time"], rtol=0, atol=1e-12):
        return [f"time grids differ ({len(result)} vs {len(reference)} rows)"]
    for name in reference.dtype.names[1:]:
        ref = reference[name]
        tol = reltol * max(1.0, float(np.max(np.abs(ref))))
        err = float(np.max(np.abs(result[name] - ref)))
        if not err <= tol:
            problems.append(f"{name}: max error {err:.3g} > {tol:.3g}")
    return problems


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default=str(ROOT / "results" / "crosscheck"))
    args = ap.parse_args(argv)
    for model, d in generate(args.out).items():
        print(f"{model}: {', '.join(sorted(p.name for p in d.iterdir()))}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
