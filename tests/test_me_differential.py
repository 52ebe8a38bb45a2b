"""Native and Python Model Exchange of one spec give the same bits: hypothesis draws cases (parameters,
a time, states, inputs) and both sides run the same sequence of Model Exchange calls — initialization and
its event iteration, set time, inputs and states, the states, derivatives and event indicators, an event
(the discrete update and the states after it) — comparing every status, every value bit for bit and every
message. Models: the README's room, the bouncing load, the arm's plant.

The Python side is the slave of the Python FMU (fmikit.slave, whose continuous part is fmikit/slave_me.py),
driven in this process through its Model Exchange methods (the Python FMUs' binary, fmikit/pyfmu, has no
Model Exchange entry points yet: a Python build with Model Exchange is refused).
"""
import math
import struct
import sys
from ctypes import c_double, c_size_t, c_uint

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fmikit import binding
from fmikit.modeldescription import CS, ME
from fmikit.slave import Slave

#: cases per model in the default run (FMIKIT_ME_CASES overrides it)
CASES = 1000
#: floors, as parts of the cases: those of the bouncing load whose event changed its states (a bounce), those
#: that reached the derivatives
LOAD_EVENTS_FLOOR = 0.05
REACHED_FLOOR = 0.5
VALUE = struct.Struct("<BQ")
SPECIALS = (0.0, -0.0, math.nan, math.inf, -math.inf, 1e300, -1e300, 5e-324)


def _value(chunk, scale):
    """A float from 9 drawn bytes: near the scale (6 in 8), a special value (1 in 8), any bit pattern (1 in 8)."""
    kind, u = VALUE.unpack(chunk)
    kind %= 8
    if kind < 6:
        return scale * (2.0 * ((u >> 11) / 2.0 ** 53) - 1.0)
    if kind == 6:
        return SPECIALS[u % len(SPECIALS)]
    return struct.unpack("<d", struct.pack("<Q", u))[0]


def case(spec):
    """(parameter overrides, time, states, inputs) decoded from one byte string: a parameter override in one
    case of four (a value near its start, or any value), states spread by their nominals around the
    initial ones (three nominals wide), inputs within +-10 (the plant's torques +-50)."""
    params = [p.name for p in spec.parameters if p.kind == "real"]
    starts = {p.name: p.start for p in spec.parameters}
    n, m = len(spec.states), len(spec.inputs)
    size = 2 + VALUE.size * (2 + n + m)

    def decode(data):
        overrides = {}
        if data[0] % 4 == 0 and params:
            name = params[data[1] % len(params)]
            overrides[name] = _value(data[2:2 + VALUE.size], 2.0 * max(1.0, abs(starts[name])))
        at = 2 + VALUE.size
        t = abs(_value(data[at:at + VALUE.size], 10.0))
        at += VALUE.size
        x = [_value(data[at + k * VALUE.size:at + (k + 1) * VALUE.size], 3.0 * s.nominal) for k, s in
             enumerate(spec.states)]
        at += n * VALUE.size
        u = [_value(data[at + k * VALUE.size:at + (k + 1) * VALUE.size], 50.0 if m == 2 else 10.0) for k in range(m)]
        return overrides, t, x, u
    return st.binary(min_size=size, max_size=size).map(decode)


def bits(values):
    return None if values is None else [float(v).hex() for v in values]


class Native:
    """The native ME FMU through fmikit.binding (FMI 2.0)."""

    def __init__(self, path, spec):
        from fmpy import read_model_description
        self.md = read_model_description(str(path))
        self.path, self.spec = path, spec
        self.vr = spec.value_references()
        self.sink = binding.MessageSink(keep_all=True, forward=False)
        self.cb = binding.callbacks(self.sink)

    def run(self, overrides, t, x, u):
        inst = binding.instance("case", self.path, self.md, self.cb, False, interface=binding.MODEL_EXCHANGE)
        f, c = inst.function, inst.component
        trace = []
        try:
            for name, value in overrides.items():
                trace.append(("set", f("fmi2SetReal")(c, (c_uint * 1)(self.vr[name]), 1, (c_double * 1)(value))))
            inst.setup_experiment(0.0, None)
            trace.append(("init", max(f("fmi2EnterInitializationMode")(c), inst.exit_initialization())))
            trace += self._iterate(inst)
            trace.append(("ct", inst.enter_continuous_time_mode()))
            trace.append(("time", f("fmi2SetTime")(c, t)))
            ins = [self.vr[i.name] for i in self.spec.inputs]
            if ins:
                trace.append(("inputs", f("fmi2SetReal")(c, (c_uint * len(ins))(*ins), len(ins),
                                                        (c_double * len(u))(*u))))
            n = len(x)
            trace.append(("states", f("fmi2SetContinuousStates")(c, (c_double * n)(*x), n)))
            trace += [self._vector(inst, "fmi2GetContinuousStates", n), self._vector(inst, "fmi2GetDerivatives", n),
                      self._vector(inst, "fmi2GetEventIndicators", len(self.spec.indicators))]
            trace.append(("event", inst.enter_event_mode()))
            trace += self._iterate(inst, 1)
            trace.append(self._vector(inst, "fmi2GetContinuousStates", n))
        finally:
            inst.free()
        messages = [text for name, _status, text in self.sink.messages if name == "case"]
        del self.sink.messages[:]
        return trace, messages

    @staticmethod
    def _vector(inst, name, n):
        out = (c_double * max(1, n))()
        status = inst.function(name)(inst.component, out, c_size_t(n))
        return (name, status, bits(list(out)[:n]) if status == 0 else None)

    @staticmethod
    def _iterate(inst, calls=5):
        out = []
        for _ in range(calls):
            r = inst.update_discrete_states()
            out.append(("update", r[0], r[1:] if r[0] == 0 else None))
            if r[0] != 0 or not r[1]:
                break
        return out


class Python:
    """The Python FMU's slave, in this process, through the Model Exchange methods its binary calls."""

    def __init__(self, spec):
        self.spec, self.vr = spec, spec.value_references()
        self.cls = type(spec.model_identifier, (Slave,), {"SPEC": spec})

    def run(self, overrides, t, x, u):
        s = self.cls(instance_name="case")
        s.me_instantiated()
        trace = []

        def status():
            worst = max((m.status.value for m in s.log_queue[seen[0]:]), default=0)
            seen[0] = len(s.log_queue)
            return worst
        seen = [0]
        for name, value in overrides.items():
            s.set_real([self.vr[name]], [value])
            trace.append(("set", status()))
        s.setup_experiment(0.0)
        s.exit_initialization_mode()
        trace.append(("init", status()))
        trace += self._iterate(s, status)
        s.me_enter_mode("fmi2EnterContinuousTimeMode")
        trace.append(("ct", status()))
        s.me_set_time("fmi2SetTime", t)
        trace.append(("time", status()))
        ins = [self.vr[i.name] for i in self.spec.inputs]
        if ins:
            s.set_real(ins, u)
            trace.append(("inputs", status()))
        s.me_set_continuous_states("fmi2SetContinuousStates", x)
        trace.append(("states", status()))
        n = len(x)
        for name, call in (("fmi2GetContinuousStates", s.me_get_continuous_states),
                           ("fmi2GetDerivatives", s.me_get_derivatives)):
            out = call(name, n)
            trace.append((name, status(), bits(out) if out is not None else None))
        z = s.me_get_event_indicators("fmi2GetEventIndicators", len(self.spec.indicators))
        trace.append(("fmi2GetEventIndicators", status(), bits(z) if z is not None else None))
        s.me_enter_mode("fmi2EnterEventMode")
        trace.append(("event", status()))
        trace += self._iterate(s, status, 1)
        out = s.me_get_continuous_states("fmi2GetContinuousStates", n)
        trace.append(("fmi2GetContinuousStates", status(), bits(out) if out is not None else None))
        return trace, [m.msg for m in s.log_queue]

    @staticmethod
    def _iterate(s, status, calls=5):
        out = []
        for _ in range(calls):
            r = s.me_update_discrete_states("fmi2NewDiscreteStates")
            st_ = status()
            out.append(("update", st_, tuple(r) if st_ == 0 else None))
            if st_ != 0 or not r[0]:
                break
        return out


@pytest.fixture(scope="module")
def sides(tmp_path_factory):
    """{model: (spec, Native, Python)}."""
    from fmikit.builder import load_spec
    from fmikit.native.cs.build import build_compiled_fmu
    from test_native_compiler import readme_modules
    guide, out = tmp_path_factory.mktemp("me_diff_guide"), tmp_path_factory.mktemp("me_diff")
    readme_modules(guide)
    sys.path.insert(0, str(guide))
    result = {}
    for model, ref in (("Room", "room:SPEC"), ("BouncingLoad", "examples.bouncing_load.load:SPEC"),
                       ("RobotArmPlant", "plant_fmu.RobotArmPlant:SPEC")):
        spec = load_spec(ref)[1]
        path = build_compiled_fmu(spec, out / f"{model}.fmu", platforms=("linux64",), interfaces=(ME, CS))
        result[model] = (spec, Native(path, spec), Python(spec))
    return result


def _cases():
    import os
    return int(os.environ.get("FMIKIT_ME_CASES", CASES))


@pytest.mark.parametrize("model", ["Room", "BouncingLoad", "RobotArmPlant"])
def test_native_and_python_model_exchange_are_bit_identical(sides, model):
    spec, native, python = sides[model]
    counts = {"cases": 0, "reached derivatives": 0, "events that changed the states": 0, "refused states": 0,
              "failed": 0}

    @settings(derandomize=True, max_examples=_cases(), deadline=None, database=None,
              suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
    @given(case(spec))
    def check(c):
        a, b = native.run(*c), python.run(*c)
        assert a[1] == b[1], f"messages differ for {c}:\nnative {a[1]}\nPython {b[1]}"
        assert a[0] == b[0], f"traces differ for {c}:\nnative {a[0]}\nPython {b[0]}"
        counts["cases"] += 1
        calls = {step[0]: step for step in a[0]}
        counts["reached derivatives"] += calls.get("fmi2GetDerivatives", (0, 1))[1] == 0
        counts["refused states"] += calls.get("states", (0, 0))[1] != 0
        counts["failed"] += any(m and "refused: the instance stopped" in m for m in a[1])
        last_update = [s for s in a[0] if s[0] == "update"][-1]
        counts["events that changed the states"] += bool(last_update[1] == 0 and last_update[2][3]
                                                          and calls.get("event", (0, 1))[1] == 0)
    check()
    print(f"\n{model}: " + ", ".join(f"{k} {v}" for k, v in counts.items()))
    assert counts["cases"] >= _cases() * 0.99               # hypothesis ran them all (no filter)
    assert counts["reached derivatives"] >= REACHED_FLOOR * counts["cases"]
    assert counts["refused states"] > 0
    if model == "BouncingLoad":
        assert counts["events that changed the states"] >= LOAD_EVENTS_FLOOR * counts["cases"]


@pytest.mark.parametrize("model", ["BouncingLoad"])
def test_co_simulation_by_rk4_with_events_is_bit_identical(sides, model):
    """advance=RK4: the native FMU's Co-Simulation (fmikit_continuous.c) and the slave's (fmikit/slave_me.py)
    over random releases, heights, restitutions and steps (a time event inside a step, bounces located
    within substeps, the load coming to rest): every output and computed local, bit for bit, every step."""
    spec, native, _python = sides[model]
    vr = spec.value_references()
    names = ["h", "v", "a", "der(v)", "floor_gap"]
    cls = type(spec.model_identifier, (Slave,), {"SPEC": spec})
    counts = {"cases": 0, "steps": 0, "bounces": 0}

    @settings(derandomize=True, max_examples=max(20, _cases() // 10), deadline=None, database=None,
              suppress_health_check=[HealthCheck.too_slow])
    @given(st.floats(0.0, 0.5), st.floats(0.1, 3.0), st.floats(0.3, 0.95),
           st.lists(st.sampled_from([1e-3, 3.7e-3, 0.01, 0.05, 0.2]), min_size=5, max_size=40))
    def check(t_release, h_start, e, steps):
        params = {"t_release": t_release, "h_start": h_start, "e": e}
        inst = binding.instance("cs", native.path, native.md, native.cb, False)
        f, c = inst.function, inst.component
        for name, value in params.items():
            f("fmi2SetReal")(c, (c_uint * 1)(vr[name]), 1, (c_double * 1)(value))
        inst.setup_experiment(0.0, None)
        f("fmi2EnterInitializationMode")(c)
        assert inst.exit_initialization() == 0
        s = cls(instance_name="cs")
        for name, value in params.items():
            s.set_real([vr[name]], [value])
        s.setup_experiment(0.0)
        s.exit_initialization_mode()
        t, out = 0.0, (c_double * len(names))()
        refs = (c_uint * len(names))(*[vr[n] for n in names])
        v_before = 0.0
        try:
            for h in steps:
                assert f("fmi2DoStep")(c, t, h, 0) == 0
                s.do_step(t, h)
                t += h
                assert f("fmi2GetReal")(c, refs, len(names), out) == 0
                assert bits(list(out)) == bits(s.get_real([vr[n] for n in names])), (params, steps, t)
                counts["steps"] += 1
                counts["bounces"] += v_before < 0.0 < out[1]
                v_before = out[1]
        finally:
            inst.free()
        assert not s.log_queue, [m.msg for m in s.log_queue]
        counts["cases"] += 1
    check()
    print(f"\n{model} Co-Simulation: " + ", ".join(f"{k} {v}" for k, v in counts.items()))
    assert counts["bounces"] >= counts["cases"] // 4
