"""The differential cases of the compiled FMUs against their Python FMUs (tests/test_native_compiler.py)
and their replay on the win64 FMUs under Wine (tests/test_native_wine.py): the same FMI calls on two FMUs
of one spec give the same statuses, output bits (NaN payloads included) and messages, call by call; and
what the cases reached, counted with floors.

A case is (parameter overrides, [(op, inputs, step)]), op one of step / save / restore / read, drawn by
:func:`cases` from a generator seeded by the model's name: the same list in every process and every test
file, so the Wine replay runs the very cases of the linux64 differential.

:class:`Outcomes` counts the cases that took a step, had a call refused (fmi2Error) and restored a saved
FMU state, and asserts floors (a half, a tenth, a tenth): two FMUs that refused every case alike, or
never got past initialization, would otherwise agree.
"""
import functools
import math
import random
import struct
from collections import Counter

from fmikit.conformance import ERROR, OK
from fmikit.spec import BoundError

SPECIALS = [0.0, -0.0, 1.0, -1.0, 2.0, 0.5, -2.5, 3.0, math.inf, -math.inf, math.nan, 1e308, -1e308, 5e-324,
            -5e-324, 2.2250738585072014e-308, 1e-300, 1e300, 1234.5, -1234.5, 7.0, -7.0, 0.1, 1e16, -1e-16]

#: the longest communication step of a model's random cases: a case must stay cheap in the Python FMU,
#: and the DC motor makes one RK4 substep per 1e-3 s, the arm's plant one per max_step (1e-4 s by
#: default); longer steps (60 s, 2000 s) are compared by test_long_steps_match
MAX_STEP = {"DCMotor": 0.05, "RobotArmPlant": 0.01}
STEPS = (1e-3, 0.01, 0.5, 60.0, 1e-9, 2e3, 5e-5)
#: communication steps every FMU refuses (fmi2Error, the instance goes on): 1 in 16 of the drawn steps
BAD_STEPS = (0.0, -0.0, -1e-3, math.nan, math.inf, -math.inf)
#: the plant's parameter that sets the substep count: a drawn value keeps a step's substeps below 1e3
#: (1e-300 would make both FMUs loop 1e297 times); its refused values (<= 0, NaN, inf) stay drawn
WORK_PARAMETERS = {"max_step": ((0.0, -0.0, -1.0, math.inf, -math.inf, math.nan, 1e-4), 1e-5, 1.0)}
OPS = ("step",) * 6 + ("save", "restore", "read")
MAX_OPS, MAX_OVERRIDES = 12, 3


def _value(rng):
    """Any float: a special value (2 in 8), a uniform one in [-1e3, 1e3] (2 in 8) or in [-2, 2] (1 in 8),
    a small integer (2 in 8: integral exponents of negative bases), or any bit pattern (1 in 8:
    subnormals, huge, inf, NaN with any payload and sign)."""
    kind, u = rng.getrandbits(3), rng.getrandbits(64)
    if kind < 2:
        return SPECIALS[u % len(SPECIALS)]
    if kind < 5:
        return (1e3 if kind < 4 else 2.0) * (2.0 * ((u >> 11) / 2.0 ** 53) - 1.0)
    if kind < 7:
        return float((u & 0xFF) - 128)
    return struct.unpack("<d", struct.pack("<Q", u))[0]


def _in(rng, table, lo, hi):
    """A value of ``table`` (half of the draws), or log-uniform in [lo, hi]."""
    if rng.getrandbits(1):
        return table[rng.getrandbits(32) % len(table)]
    return lo * (hi / lo) ** (rng.getrandbits(53) / 2.0 ** 53)


def _near_start(rng, v, inside):
    """A value of variable ``v`` (a parameter or an input): with ``inside``, its start value moved (a
    real one by up to half of it, or by up to 1 near 0; an integer one by -1 to 2), kept only where the
    spec's own bounds allow it (else the start value); otherwise any value of its kind (mostly refused
    where it is bounded)."""
    if v.kind == "bool":
        return bool(rng.getrandbits(1))
    start = v.start if v.start is not None else (0.0 if v.kind == "real" else 0)
    if not inside:
        return _value(rng) if v.kind == "real" else rng.getrandbits(8) - 128
    if v.kind == "real":
        u = rng.getrandbits(53) / 2.0 ** 53
        x = start * (0.5 + u) if start else 2.0 * u - 1.0
    else:                                                               # integer, enumeration
        x = start + rng.getrandbits(2) - 1
    try:
        return v.check(x)
    except BoundError:
        return start


def _parameter_value(rng, p):
    """A parameter's value: 3 in 4 inside its declared range, 1 in 4 any (:func:`_near_start`)."""
    if p.name in WORK_PARAMETERS:
        return _in(rng, *WORK_PARAMETERS[p.name])
    return _near_start(rng, p, rng.getrandbits(2) != 0)


def _step(rng, steps, hi):
    if rng.getrandbits(4) == 0:
        return BAD_STEPS[rng.getrandbits(8) % len(BAD_STEPS)]
    return _in(rng, steps, 1e-6, hi)


def _case(rng, spec, max_step):
    steps = tuple(h for h in STEPS if h <= max_step)
    settable = [p for p in spec.parameters if p.kind != "string"]
    params = []
    for _ in range(MAX_OVERRIDES):
        if settable and rng.getrandbits(1):                             # half of the slots override
            p = settable[rng.getrandbits(32) % len(settable)]
            params.append((p.name, _parameter_value(rng, p)))
    inside = rng.getrandbits(2) != 0       # 3 cases in 4 drive inputs near their start values, 1 any values
    ops = []
    for _ in range(1 + rng.getrandbits(8) % MAX_OPS):
        op = OPS[rng.getrandbits(8) % len(OPS)]
        inputs = [_near_start(rng, i, inside) for i in spec.inputs]
        ops.append((op, inputs, _step(rng, steps, min(1.0, max_step))))
    if rng.getrandbits(1):          # half of the cases also save the state at one point, restore it later
        at = rng.getrandbits(8) % (len(ops) + 1)
        ops.insert(at, ("save", [], 0.0))
        ops.insert(at + 1 + rng.getrandbits(8) % (len(ops) - at), ("restore", [], 0.0))
    return params, ops


@functools.lru_cache(maxsize=None)
def _cases(model, spec, n, max_step):
    rng = random.Random(f"fmikit differential {model}")
    return tuple(_case(rng, spec, max_step) for _ in range(n))


def cases(model, spec, n):
    """The first ``n`` differential cases of ``model`` (the same in every process: the generator is seeded
    by the model's name; the first ``n`` of a longer list are the ``n`` of a shorter one)."""
    return list(_cases(model, spec, n, MAX_STEP.get(model, 2e3)))


def bits(values):
    """Each value's 8 bytes: NaNs compare by sign and payload too."""
    return [struct.pack("<d", v) for v in values]


def run(lib, spec, params, ops, tag):
    """Every observable of the call sequence: statuses, output bits, messages (instance name as INST)."""
    inst = lib.instantiate(tag)
    mark = inst.mark()
    trace = [("init", inst.initialize(dict(params)))]
    names = [i.name for i in spec.inputs]
    saved, t = None, 0.0
    for op, inputs, h in ops:
        if op == "save":
            status, state = inst.get_state()
            trace.append(("save", status))
            if status == OK:
                if saved is not None:
                    inst.free_state(saved[0])
                saved = (state, t)
            continue
        if op == "restore":
            if saved is not None:
                trace.append(("restore", inst.set_state(saved[0])))
                t = saved[1]
            continue
        if names:
            trace.append(("set", inst.set(**dict(zip(names, inputs)))))
        status, outs = inst.outputs()
        trace.append(("get", status, bits(outs) if status == OK else None))
        if op == "step":
            trace.append(("step", inst.step(t, h)))
            t = t + h if trace[-1][1] == OK else t           # a refused step leaves the FMU's time
    status, outs = inst.outputs()
    trace.append(("final", status, bits(outs) if status == OK else None))
    messages = [m.replace(inst.name, "INST") for m in inst.messages(mark)]
    if saved is not None:
        inst.free_state(saved[0])
    inst.free()
    return trace, messages


def native_refusal(failure, version=2):
    """The native layer's refusal of a step after ``failure`` (the failure's message)."""
    v = f"fmi{version}"
    return f"INST: {v}DoStep: refused: the instance stopped after an error ({failure}); call {v}Reset or {v}FreeInstance"


def assert_same(python, other, case):
    """The Python FMU's result of ``case`` and another FMU's: the same trace, and the same messages in the
    same order, every one of them word for word (a step after a failed initialization included: both
    refuse it for the failure, differential.native_refusal)."""
    (trace_a, msgs_a), (trace_b, msgs_b) = python, other
    assert msgs_a == msgs_b, f"messages differ in case {case}:\nPython {msgs_a}\nother  {msgs_b}"
    assert trace_a == trace_b, f"case {case}"


class Outcomes:
    """What the cases of one differential reached: how many took a step (fmi2DoStep fmi2OK), had a call
    refused (fmi2Error), restored a saved FMU state (fmi2SetFMUstate fmi2OK), failed initialization."""

    #: the least share of the cases that must have reached each
    FLOORS = {"took a step": 1 / 2, "had a call refused": 1 / 10, "restored a saved state": 1 / 10}

    def __init__(self, label):
        self.label, self.counts = label, Counter()

    def add(self, trace):
        c = self.counts
        c["cases"] += 1
        c["took a step"] += any(e[0] == "step" and e[1] == OK for e in trace)
        c["had a call refused"] += any(e[1] == ERROR for e in trace)
        c["restored a saved state"] += any(e[0] == "restore" and e[1] == OK for e in trace)
        failed = trace[0][0] == "init" and trace[0][1] != OK
        c["failed initialization"] += failed
        c["stepped after a failed initialization"] += failed and any(e[0] == "step" for e in trace)

    def text(self):
        c = self.counts
        return f"{self.label}: {c['cases']} cases, " + ", ".join(
            f"{c[k]} {k}" for k in (*self.FLOORS, "failed initialization", "stepped after a failed initialization"))

    def check(self, request=None):
        """Print the counts (and keep them for the session's summary, tests/conftest.py), then assert the
        floors."""
        text = self.text()
        print(text)
        if request is not None:
            request.node.user_properties.append(("outcomes", text))
        n = self.counts["cases"]
        low = {k: self.counts[k] for k, share in self.FLOORS.items() if self.counts[k] < share * n}
        assert n and not low, f"{text}: below the floors {self.FLOORS} for {low}"
