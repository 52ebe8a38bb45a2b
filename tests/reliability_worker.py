"""Subprocess worker of the reliability tests (a crash here cannot take the test session down).

    python reliability_worker.py lifecycle FMU N   -> JSON {"rss_growth_mb", "seconds", "sys_path_growth", ...}
    python reliability_worker.py props FMU N       -> runs the hypothesis properties (N examples each)
"""
import json
import math
import os
import resource
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from reliability_driver import ERROR, FATAL, OK, WARNING, all_finite, library, specs_of  # noqa: E402

H = 1e-3


def rss_mb():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * resource.getpagesize() / 2**20


def one_cycle(lib, k, ins, outs):
    inst = lib.instantiate(f"cycle{k}")
    assert inst is not None, "fmi2Instantiate returned NULL"
    st = inst.initialize()
    assert st == OK, (st, inst.messages())
    if ins:
        assert inst.set(**{n: 0.1 for n in ins}) == OK
    assert inst.step(0.0, H) == OK
    st, vals = inst.get(*outs)
    assert st == OK and all_finite(vals)
    assert inst.terminate() == OK
    inst.free()


def lifecycle(fmu, n):
    lib = library(fmu)
    ins, outs = lib.names("input"), lib.names("output")
    for k in range(50):                       # warm-up
        one_cycle(lib, k, ins, outs)
        del lib.messages[:]
    path0, rss0, t0 = len(sys.path), rss_mb(), time.perf_counter()
    for k in range(n):
        one_cycle(lib, k, ins, outs)
        del lib.messages[:]
    seconds = time.perf_counter() - t0
    print(json.dumps({"fmu": lib.md.coSimulation.modelIdentifier, "cycles": n, "seconds": seconds,
                      "rss_start_mb": rss0, "rss_growth_mb": rss_mb() - rss0,
                      "sys_path_growth": len(sys.path) - path0}))


# --- property-based -------------------------------------------------------------------------------------------
def props(fmu, n_examples):
    from hypothesis import HealthCheck, given, settings
    from hypothesis import strategies as st

    lib = library(fmu)
    model = lib.md.coSimulation.modelIdentifier
    specs = [(name, p) for name, p in specs_of(model) if p.kind == "real"]
    ins, outs = lib.names("input"), lib.names("output")
    special = st.sampled_from([math.nan, math.inf, -math.inf, 0.0, -0.0, 1e308, -1e308, 1e-308, 1e9, -1e9])

    def param_value(p):
        lo = p.lower if p.lower is not None else -1e3
        hi = p.upper if p.upper is not None else max(lo + 1.0, 1e3)
        valid = st.floats(min_value=float(lo), max_value=float(hi), allow_nan=False,
                          exclude_min=p.lower_open, exclude_max=p.upper_open)
        return st.one_of(st.just(float(p.default)), valid, special,
                         st.floats(allow_nan=True, allow_infinity=True))

    params = st.fixed_dictionaries({}, optional={name: param_value(p) for name, p in specs})
    value = st.one_of(st.floats(min_value=-10.0, max_value=10.0), special, st.floats())
    inputs = st.fixed_dictionaries({}, optional={n: value for n in ins}) if ins else st.just({})
    steps = st.lists(st.tuples(inputs, st.one_of(st.just(H), st.sampled_from([1e-6, 0.1, 0.0, -H, math.nan]))),
                     min_size=1, max_size=8)
    counter = [0]

    @settings(max_examples=n_examples, deadline=None, derandomize=True, database=None,
              suppress_health_check=list(HealthCheck))
    @given(params, steps)
    def prop(pvals, seq):
        counter[0] += 1
        inst = lib.instantiate(f"prop{counter[0]}")
        assert inst is not None
        try:
            statuses = [inst.setup()]
            if pvals:
                statuses.append(inst.set_parameters(pvals))
            statuses += [inst.enter(), inst.exit()]
            bad_param = any(not (math.isfinite(v) and _inside(p_of[k], v)) for k, v in pvals.items())
            if bad_param:
                assert statuses[-1] == ERROR, (pvals, statuses)
            t = 0.0
            for vals, h in seq:
                if vals:
                    s = inst.set(**vals)
                    statuses.append(s)
                    if not all(math.isfinite(x) for x in vals.values()) and statuses[-2] == OK:
                        assert s == ERROR
                s, out = inst.get(*outs)
                statuses.append(s)
                if s == OK:
                    assert all_finite(out), (pvals, seq, out)
                s = inst.step(t, h)
                statuses.append(s)
                if not (h > 0 and math.isfinite(h)):
                    assert s == ERROR
                t += h if math.isfinite(h) and h > 0 else 0.0
            s, out = inst.get(*outs)
            statuses.append(s)
            if s == OK:
                assert all_finite(out), (pvals, seq, out)
            statuses.append(inst.terminate())
            assert set(statuses) <= {OK, WARNING, ERROR}, statuses
            assert FATAL not in statuses
        finally:
            inst.free()
            del lib.messages[:]

    p_of = dict(specs)
    prop()
    print(json.dumps({"fmu": model, "examples": counter[0]}))


def _inside(p, x):
    if p.lower is not None and (x < p.lower or (p.lower_open and x == p.lower)):
        return False
    if p.upper is not None and (x > p.upper or (p.upper_open and x == p.upper)):
        return False
    return True


def _nondefault(lib):
    p = {}
    for name, value in (("max_step", 3e-4), ("l1", 1.3), ("q1_start", 0.2), ("qd1_offset", 0.3),
                        ("slow_rate", 2.0), ("nominal.m1", 0.9), ("lambda1", 0.9), ("K1", 7.0)):
        if name in lib.var:
            p[name] = value
    return p


def reset(fmu, n):
    lib = library(fmu)
    model = lib.md.coSimulation.modelIdentifier
    outs, ins = lib.names("output"), lib.names("input")
    a, fresh = lib.instantiate("reset_a"), lib.instantiate("reset_fresh")
    try:
        assert a.initialize(_nondefault(lib)) == OK
        for k in range(n):
            if ins:
                assert a.set(**{n: 0.3 * (k + 1) for n in ins}) == OK
            assert a.step(k * H, H) == OK
        assert a.reset() == OK
        assert a.initialize() == OK
        assert fresh.initialize() == OK
        assert a.get(*outs) == fresh.get(*outs)
        for k in range(n):
            if ins:
                assert a.set(**{n: 0.1 for n in ins}) == OK and fresh.set(**{n: 0.1 for n in ins}) == OK
            assert a.step(k * H, H) == OK and fresh.step(k * H, H) == OK
            assert a.get(*outs) == fresh.get(*outs)
        # reset also clears an error: a bad parameter, reset, defaults -> usable again
        assert a.reset() == OK
        bad = {"ReferenceTrajectory": {"slow_rate": -1.0}}.get(model, {"nominal.m1": -1.0, "m1": -1.0})
        bad = {k: v for k, v in bad.items() if k in lib.var}
        assert a.initialize(bad) != OK
        assert a.reset() == OK
        assert a.initialize() == OK
        assert a.step(0.0, H) == OK
    finally:
        a.free()
        fresh.free()
    print(json.dumps({"fmu": model, "reset": "ok"}))


if __name__ == "__main__":
    mode, fmu, n = sys.argv[1], sys.argv[2], int(sys.argv[3])
    {"lifecycle": lifecycle, "props": props, "reset": reset}[mode](fmu, n)
