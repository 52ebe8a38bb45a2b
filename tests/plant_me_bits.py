"""Bits of the arm plant's Model Exchange runs in fmpy: the guard that building the plant through the
spec's declared continuous part changed nothing an importer sees.

    python tests/plant_me_bits.py FMI2_FMU FMI3_FMU --write    # record (only from the build before a change)

Each run is ``fmpy.simulate_fmu(fmi_type="ModelExchange")`` of the native plant, FMI 2.0 and 3.0, with
CVode at two tolerances and with Euler, a torque step at 0.4 s (an input event), the disturbance on,
1 s, rows every 1 ms. The record (tests/data/plant_me_bits.json) holds, per run and column, the SHA-256
of the column's bytes, the number of rows and the last value as float.hex.
"""
import hashlib
import json
import sys
from pathlib import Path

RECORD = Path(__file__).parent / "data" / "plant_me_bits.json"
STATES = ("q1", "q2", "dq1", "dq2")
#: the columns recorded: time, the states and the derivatives the description declares
COLUMNS = ("time",) + STATES + tuple(f"der({s})" for s in STATES)
#: run name -> simulate_fmu settings
RUNS = {
    "CVode-1e-8": dict(solver="CVode", relative_tolerance=1e-8),
    "CVode-1e-10": dict(solver="CVode", relative_tolerance=1e-10),
    "Euler-1e-4": dict(solver="Euler", step_size=1e-4),
}


def torque_input():
    import numpy as np
    return np.array([(0.0, 2.0, -1.0), (0.4, 2.0, -1.0), (0.4, -3.0, 4.0), (1.0, -3.0, 4.0)],
                    dtype=[("time", float), ("tau1", float), ("tau2", float)])


def column_record(values):
    return {"sha256": hashlib.sha256(values.tobytes()).hexdigest(), "rows": int(len(values)),
            "last": float(values[-1]).hex()}


def compute(fmus, columns=COLUMNS):
    """{"fmi<v>/<run>": {column: record}} of the plant FMUs ``fmus`` ({FMI version: path})."""
    from fmpy import simulate_fmu
    out = {}
    for version, path in sorted(fmus.items()):
        for name, settings in RUNS.items():
            result = simulate_fmu(str(path), fmi_type="ModelExchange", stop_time=1.0, output_interval=1e-3,
                                  input=torque_input(), output=[c for c in columns if c != "time"], **settings)
            out[f"fmi{version}/{name}"] = {c: column_record(result[c]) for c in columns}
    return out


def recorded():
    return json.loads(RECORD.read_text())


if __name__ == "__main__":
    fmus = {2: sys.argv[1], 3: sys.argv[2]}
    data = compute(fmus)
    if "--write" in sys.argv:
        RECORD.write_text(json.dumps(data, indent=1, sort_keys=True) + "\n")
        print(f"wrote {RECORD}")
    else:
        print(json.dumps(data, indent=1, sort_keys=True))
