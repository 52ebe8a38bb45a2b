"""Cost of the slave's Python side per communication step, without an FMU binary or a master.

    python bench/slave_bench.py [--steps N]

For each of the arm's specs, a ``fmikit.slave.Slave`` subclass is driven directly: the plant and the
reference by ``do_step``; a controller by a refresh (``_fmi_refresh()`` with stale outputs: what the
binary's fmi2GetReal calls after the inputs were set, before it reads the torque in C) and ``do_step``. The law's own cost (``torque``) is printed
beside it, so the slave's overhead is the difference. Median of 5 runs, µs per call.
"""
import argparse
import statistics
import time

from cosim.build import SPECS
from fmikit.builder import load_spec
from fmikit.slave import Slave


def _slave(spec):
    cls = type(spec.model_identifier, (Slave,), {"SPEC": spec})
    s = cls(instance_name="bench", resources="")
    s.setup_experiment(0.0)
    s.enter_initialization_mode()
    s.exit_initialization_mode()
    return s


def _us(fn, n):
    runs = []
    for _ in range(5):
        t0 = time.perf_counter()
        fn(n)
        runs.append((time.perf_counter() - t0) / n * 1e6)
    return statistics.median(runs)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=50_000)
    n = ap.parse_args(argv).steps
    h = 1e-5
    for name, ref in SPECS.items():
        s = _slave(load_spec(ref)[1])

        def steps(n, s=s):
            for k in range(n):
                s._fmi_stale = False
                s.do_step(k * h, h)
        line = f"{name:20s} do_step {_us(steps, n):6.3f}"
        if s.SPEC.inputs and not s.SPEC.eager_outputs:
            def refresh(n, s=s):
                for _ in range(n):
                    s._fmi_stale = True
                    s._fmi_refresh()
            law, inputs = s._model, s._fmi_values[s._FIRST_INPUT:s._FIRST_OUTPUT]

            def law_only(n, law=law, inputs=inputs):
                for _ in range(n):
                    law.torque(*inputs)
            line += f"   refresh {_us(refresh, n):6.3f}   (the law alone {_us(law_only, n):6.3f})"
        print(line + "  µs")


if __name__ == "__main__":
    main()
