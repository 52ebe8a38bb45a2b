"""Compare the direct loop with the paper's Table 3 (IAE and adjustment time per joint).

    .venv/bin/python -m cosim.calibrate [step ...]      (default: 1e-4 1e-5)

Prints a Markdown table per step: measured value, paper value, relative deviation.
"""

import sys
import time

from cosim.direct import simulate
from cosim.metrics import joint_metrics

#: Table 3 of the paper: key -> (IAE1, IAE2, ISV1, ISV2, t_adj1, t_adj2)
TABLE3 = {
    "proposed": (0.2262, 0.1470, 0.9257, 0.2091, 1.113, 1.042),
    "anftsmc16": (0.4222, 0.2317, 1.8680, 0.3547, 1.895, 1.593),
    "fntsmc17": (0.5221, 0.3020, 0.8396, 0.2865, 2.025, 1.744),
    "sfsmc21": (0.2702, 0.1563, 0.3657, 0.4579, 1.362, 1.237),
}
#: acceptance band of the calibration (relative), per controller
TOLERANCE = {"proposed": 0.12, "anftsmc16": 0.05, "fntsmc17": 0.05, "sfsmc21": 0.05}


def measure(key, step, stop_time=10.0):
    t0 = time.perf_counter()
    data = simulate(key, step=step, stop_time=stop_time)
    elapsed = time.perf_counter() - t0
    return [joint_metrics(data, 1), joint_metrics(data, 2)], elapsed


def table(step):
    lines = [f"### step = {step:g} s (dependencies ordering, 10 s)", "",
             "| controller | IAE1 (paper) | IAE2 (paper) | t_adj1 (paper) | t_adj2 (paper) | ISV1 | ISV2 "
             "| peak tau1/tau2 | chattering1/2 [N.m rms >20 Hz] | run time | within band |",
             "|---" * 11 + "|"]
    for key, paper in TABLE3.items():
        (m1, m2), elapsed = measure(key, step)
        got = (m1["iae"], m2["iae"], m1["adjustment_time"], m2["adjustment_time"])
        ref = (paper[0], paper[1], paper[4], paper[5])
        dev = [g / r - 1.0 for g, r in zip(got, ref)]
        ok = all(abs(d) <= TOLERANCE[key] for d in dev)
        cells = [f"{g:.4f} ({r:.4f}, {100 * d:+.1f}%)" for g, r, d in zip(got, ref, dev)]
        lines.append(f"| {key} | " + " | ".join(cells)
                     + f" | {m1['isv']:.1f} | {m2['isv']:.1f} | {m1['peak_torque']:.0f}/{m2['peak_torque']:.0f}"
                     + f" | {m1['chattering']:.3g}/{m2['chattering']:.3g} | {elapsed:.1f} s"
                     + f" | {'yes' if ok else 'NO'} (±{100 * TOLERANCE[key]:.0f}%) |")
    return "\n".join(lines)


def main(argv):
    steps = [float(a) for a in argv] or [1e-4, 1e-5]
    for step in steps:
        print(table(step), "\n", flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
