"""Pinned results of the paper loop through the FMUs: guards speed work against changing any bit.

    python tests/pinned_results.py --write    # re-pin deliberately (after a change of the equations)

The pin is the state, torque and estimates at the end of a 0.05 s run at the default step, for every
controller and both orderings, stored as float.hex in tests/data/pinned_results.json.
"""
import json
import sys
from pathlib import Path

PIN = Path(__file__).parent / "data" / "pinned_results.json"
STOP = 0.05
COLUMNS = ("q1", "q2", "dq1", "dq2", "tau1", "tau2")


def compute():
    from cosim import build, study
    build.build(quiet=True)
    out = {}
    for key in study.CONTROLLER_FMUS:
        for algorithm in study.ALGORITHMS:
            r = study.run_controller(key, stop_time=STOP, algorithm=algorithm)
            data = r["data"]
            cols = list(COLUMNS) + sorted(n for n in data if n.endswith("_hat"))
            out[f"{key}/{algorithm}"] = {c: float(data[c][-1]).hex() for c in cols}
    return out


if __name__ == "__main__":
    if "--write" in sys.argv:
        PIN.write_text(json.dumps(compute(), indent=1, sort_keys=True) + "\n")
        print(f"wrote {PIN}")
    else:
        print(json.dumps(compute(), indent=1, sort_keys=True))
