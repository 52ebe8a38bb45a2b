"""The C twins of armcore (armcore/native/*.c) against the Python core, bit for bit, call by call.

Random parameters (valid ones, mostly near the paper's values, some anywhere in their range), states,
inputs, times and steps (hypothesis, derandomized). Every compared float must have the same bits
(struct.pack), and where Python raises (OverflowError in x ** y, ZeroDivisionError, a ModelError) the
C twin must report the same exception (its message starts with the exception's name; ModelError
messages must be identical). 14 000 cases in all (12 500 of the models, 1 500 of the float repr).
"""
import ctypes
import math
import random
import struct

import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from armcore.arm import NOMINAL_ARM_SPEC
from armcore.params import ParameterError
from armcore.controllers.catalog import CONTROLLERS
from armcore.plant import PLANT_SPEC, ModelError, Plant
from armcore.reference import REFERENCE_SPEC, Reference
from native_support import LAW_INDEX, build_core_library, doubles


def bits(x):
    return struct.pack("<d", x)


def same_bits(py, c, what):
    """Equal bits; NaN equals NaN whatever its sign and payload (IEEE 754 leaves them unspecified, the
    x86 result depends on which operand the compiler put first, and an FMU never returns a NaN)."""
    assert len(py) == len(c), what
    for i, (a, b) in enumerate(zip(py, c)):
        if math.isnan(a) and math.isnan(b):
            continue
        assert bits(a) == bits(b), f"{what}[{i}]: Python {a!r} ({float(a).hex()}) != C {b!r} ({float(b).hex()})"


@pytest.fixture(scope="module")
def lib(tmp_path_factory):
    return build_core_library(tmp_path_factory.mktemp("native_core"))


def _settings(n):
    return settings(derandomize=True, max_examples=n, deadline=None, database=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])


# --- strategies ------------------------------------------------------------------------------------

def _draw(p, rnd):
    """A valid value of armcore Param p: its default, a value near it, or anywhere in its range
    (log-uniform magnitudes up to 1e300)."""
    if p.kind == "bool":
        return rnd.random() < 0.5
    d = float(p.default)
    for _ in range(100):
        r = rnd.random()
        if r < 0.3:
            x = d
        elif r < 0.8:
            x = d * rnd.uniform(0.5, 1.5) if d != 0.0 else rnd.uniform(-10.0, 10.0)
        elif p.lower is not None and p.upper is not None:
            x = rnd.uniform(p.lower, p.upper)
        else:
            x = rnd.choice((-1.0, 1.0)) * 10.0 ** rnd.uniform(-300, 300)
            if p.lower is not None:
                x = p.lower + abs(x)
            elif p.upper is not None:
                x = p.upper - abs(x)
        try:
            return p.check(x)
        except ParameterError:
            continue
    return float(p.default)


def params(spec, override=None):
    """Parameter dicts of a spec, from one hypothesis-drawn seed (derandomized, reproducible; one draw
    per case keeps the cases fast)."""
    override = override or {}

    def make(seed):
        rnd = random.Random(seed)
        return {p.name: override.get(p.name, _draw(p, rnd)) for p in spec}

    return st.integers(0, 2**64 - 1).map(make)


coordinate = st.one_of(st.floats(-4.0, 4.0), st.floats(-4.0, 4.0), st.just(0.0), st.floats(-1e-6, 1e-6),
                       st.floats(-1e3, 1e3))
small = st.one_of(st.just(0.0), st.floats(-1e-3, 1e-3), st.floats(-0.5, 0.5), st.floats(-1e-9, 1e-9),
                  st.floats(-50.0, 50.0))


# --- reference -------------------------------------------------------------------------------------

@_settings(1500)
@given(p=params(REFERENCE_SPEC), t=st.one_of(st.floats(0.0, 10.0), st.floats(0.0, 1e6), st.just(0.0)))
def test_reference_outputs(lib, p, t):
    msg = ctypes.create_string_buffer(512)
    out = doubles([0.0] * 6)
    rc = lib.t_reference(doubles(p[q.name] for q in REFERENCE_SPEC), t, out, msg, 512)
    try:
        expected = Reference(**p).evaluate(t)
    except (ArithmeticError, ValueError) as e:
        assert rc == 1 and msg.value.decode().startswith(type(e).__name__), (e, msg.value)
        event(f"Python raised {type(e).__name__}")
        return
    assert rc == 0, msg.value
    event("compared")
    same_bits(expected, list(out), f"reference at t = {t!r}")


# --- plant -----------------------------------------------------------------------------------------

def _plant_case():
    return st.tuples(params(PLANT_SPEC), st.floats(1e-7, 2e-3), st.integers(1, 6), st.floats(0.9, 1.1),
                     st.booleans())


@pytest.mark.slow
@_settings(2500)
@given(case=_plant_case(), state=st.tuples(coordinate, coordinate, small, small),
       t=st.one_of(st.floats(0.0, 10.0), st.just(0.0), st.floats(0.0, 1e4)),
       tau=st.tuples(st.one_of(small, st.floats(-1e4, 1e4)), st.one_of(small, st.floats(-1e4, 1e4))))
def test_plant_step(lib, case, state, t, tau):
    p, h, n, f, exact = case
    # substep counts 1..6 and around the ceil boundary (max_step = h/n exactly: the -1e-9 of substeps)
    p = dict(p, max_step=h / n if exact else h / n * f)
    c_state = doubles(state)
    msg = ctypes.create_string_buffer(512)
    nsub = ctypes.c_longlong(0)
    rc = lib.t_plant_step(doubles(p[q.name] for q in PLANT_SPEC), c_state, t, h, tau[0], tau[1],
                          ctypes.byref(nsub), msg, 512)
    plant = Plant(**p)
    plant.set_state(state)
    assert plant.substeps(h) == nsub.value
    try:
        plant.step(t, h, *tau)
    except ModelError as e:
        assert rc == 1 and msg.value.decode() == str(e)
        event("ModelError (same message)")
        return
    except (ArithmeticError, ValueError) as e:
        assert rc == 1 and msg.value.decode().startswith(type(e).__name__), (e, msg.value)
        event(f"Python raised {type(e).__name__}")
        return
    assert rc == 0, msg.value
    event(f"compared, {nsub.value} substeps")
    same_bits(plant.get_state(), list(c_state), f"plant state after a step of {h!r} s ({nsub.value} substeps)")


@_settings(500)
@given(p=params(PLANT_SPEC), state=st.tuples(coordinate, coordinate, small, small), t=st.floats(0.0, 10.0),
       tau=st.tuples(small, small))
def test_plant_derivatives(lib, p, state, t, tau):
    """The right-hand side the native plant offers for Model Exchange: (dq, M^-1 (tau + tau_d(t) - C dq - G))."""
    dx = doubles([0.0] * 4)
    msg = ctypes.create_string_buffer(512)
    rc = lib.t_plant_derivatives(doubles(p[q.name] for q in PLANT_SPEC), doubles(state), t, tau[0], tau[1], dx, msg, 512)
    plant = Plant(**p)
    try:
        d1, d2 = plant.disturbance.torque(t)
        a = plant.arm.forward_dynamics(*state, tau[0] + d1, tau[1] + d2)
    except (ArithmeticError, ValueError) as e:
        assert rc == 1 and msg.value.decode().startswith(type(e).__name__)
        return
    assert rc == 0, msg.value
    same_bits((state[2], state[3]) + a, list(dx), "plant derivatives")


# --- controllers -----------------------------------------------------------------------------------

def _controller_case(key):
    law = CONTROLLERS[key]
    return st.tuples(params(law.GAIN_SPEC), params(NOMINAL_ARM_SPEC),
                     st.tuples(*[st.one_of(st.floats(-20.0, 20.0), st.just(0.0), st.floats(0.0, 1e3))] * 3))


@pytest.mark.slow
@pytest.mark.parametrize("key", list(CONTROLLERS))
@_settings(2000)
@given(data=st.data(), q=st.tuples(coordinate, coordinate, small, small), err=st.tuples(small, small, small, small),
       dd=st.tuples(small, small), h=st.floats(1e-6, 1e-2))
def test_controller_law(lib, key, data, q, err, dd, h):
    law = CONTROLLERS[key]
    gains, nominal, est = data.draw(_controller_case(key), label="gains, nominal, estimates")
    q1, q2, dq1, dq2 = q
    inputs = (q1, q2, dq1, dq2, q1 - err[0], q2 - err[1], dq1 - err[2], dq2 - err[3], dd[0], dd[1])
    out = doubles([0.0] * 11)
    msg = ctypes.create_string_buffer(512)
    rc = lib.t_controller(LAW_INDEX[key], doubles(gains[p.name] for p in law.GAIN_SPEC),
                          doubles(nominal[p.name] for p in NOMINAL_ARM_SPEC), doubles(est), doubles(inputs),
                          h, out, msg, 512)
    try:
        c = law(nominal=nominal, **gains)
    except (ArithmeticError, ValueError) as e:
        assert rc == 1 and msg.value.decode().startswith(type(e).__name__), (e, msg.value)
        event(f"construction raised {type(e).__name__}")
        return
    ns = len(law.STATES)
    c.set_state(list(est[:ns]))
    try:
        tau = c.torque(*inputs)
    except (ArithmeticError, ValueError, TypeError) as e:
        # TypeError: x ** y of a negative base is complex in Python (the proposed law's P with a
        # negative inner coefficient); the C twin reports it at that pow
        assert rc == 2 and msg.value.decode().startswith(type(e).__name__), (e, msg.value)
        event(f"torque raised {type(e).__name__}")
        return
    assert rc == 0, msg.value
    nd = len(law.DIAGNOSTICS)
    got = list(out)
    event("compared" if all(map(math.isfinite, tau)) else "compared, non-finite torque")
    same_bits(tau, got[0:2], f"{key} torque")
    same_bits(c.diagnostics(), got[2:2 + nd], f"{key} diagnostics")
    same_bits(c.rates, got[5:5 + ns], f"{key} rates")
    c.advance(h)
    same_bits(c.get_state(), got[8:8 + ns], f"{key} estimates after advance({h!r})")


# --- the layer's repr of floats (error messages) ---------------------------------------------------

@_settings(1500)
@given(x=st.one_of(st.floats(), st.floats(-1e3, 1e3), st.floats(-1e-3, 1e-3), st.integers(-10**17, 10**17).map(float)))
def test_repr_matches_python(lib, x):
    buf = ctypes.create_string_buffer(64)
    assert lib.t_repr(x, buf).decode() == repr(x)
