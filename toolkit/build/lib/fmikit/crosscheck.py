"""FMI cross-check artefacts (the per-model folder of the FMI cross-check rules,
fmus/2.0/cs/<platform>/<tool>/<version>/<model>/) and their re-simulation.

For each FMU, in ``<out>/<model>/``:

* ``<model>.fmu``       a copy of the FMU;
* ``<model>_in.csv``    input signals (models with inputs), sampled at every communication point;
* ``<model>_ref.csv``   reference outputs: fmpy.simulate_fmu of the FMU alone, driven by ``_in.csv``;
* ``<model>_ref.opt``   StartTime, StopTime, StepSize, RelTol.

``compare`` checks a re-simulation against the reference within RelTol
(|y - y_ref| <= RelTol * max(1, max |y_ref|) per signal).
"""
from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np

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


def structured(time, columns):
    """A structured array with a time column and the given {name: column}."""
    arr = np.empty(len(time), dtype=[("time", np.float64)] + [(n, np.float64) for n in columns])
    arr["time"] = time
    for n, col in columns.items():
        arr[n] = col
    return arr


def write_crosscheck(out_dir, fmus, signals, start=START, stop=STOP, step=STEP, reltol=RELTOL):
    """Write the artefacts of every FMU. fmus: {model: path}; signals: {model: structured input array}
    for the models with inputs. Returns {model: folder}."""
    from fmpy import read_model_description
    from fmpy.util import write_csv
    out_dir = Path(out_dir)
    written = {}
    for model, fmu in sorted(fmus.items()):
        d = out_dir / model
        d.mkdir(parents=True, exist_ok=True)
        shutil.copy2(fmu, d / f"{model}.fmu")
        md = read_model_description(str(fmu))
        signal = None
        if any(v.causality == "input" for v in md.modelVariables):
            signal = signals[model]
            write_csv(str(d / f"{model}_in.csv"), signal)
        write_opt(d / f"{model}_ref.opt", start, stop, step, reltol)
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
