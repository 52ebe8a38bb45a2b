"""Every variable type in native FMUs: a model with a parameter, input and output of each type (Real,
Integer, Boolean, String, Enumeration), a tunable parameter, a calculated parameter and exposed locals
(tests/typed_native_model.py), compiled to C by fmikit.native.compiler and built as FMI 2.0 and FMI 3.0
native FMUs. fmpy validates them, the conformance suite passes, the master connects each type to its
counterpart and records it, fmpy simulates them, their bounds messages are the Python FMU's, their FMU
state keeps every type (texts too), and a differential of random cases (parameters and inputs in and
out of their bounds, tunable changes, FMU state save/restore) gives the Python FMU's statuses, values
(floats bit for bit) and messages, in both FMI versions, with floors on what the cases reached."""
import math
import random
import struct
import sys
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import differential  # noqa: E402
from conformance_expect import assert_every_check_ran  # noqa: E402
from conftest import host_runtime  # noqa: E402
from fmikit.conformance import ERROR, OK, Library  # noqa: E402
from fmikit.spec import out_of_range  # noqa: E402

H = 0.1
PLATFORMS = ("linux64",)
NUMBER_KINDS = {"real": "Real", "integer": "Integer", "enumeration": "Integer", "bool": "Boolean"}


@pytest.fixture(scope="module")
def fmus(tmp_path_factory):
    from fmikit.builder import build_fmu
    from fmikit.native.cs.build import build_compiled_fmu
    from typed_native_model import SPEC
    root = tmp_path_factory.mktemp("typed_native")
    return {
        "python": build_fmu("typed_native_model:SPEC", root / "python"),
        "python3": build_fmu("typed_native_model:SPEC", root / "python3", fmi_version=3,
                             runtime=host_runtime(3)),
        "native": build_compiled_fmu(SPEC, root / "native" / "TypedNative.fmu", platforms=PLATFORMS),
        "native3": build_compiled_fmu(SPEC, root / "native3" / "TypedNative.fmu", platforms=PLATFORMS,
                                      fmi_version=3),
    }


@pytest.fixture(scope="module")
def libs(fmus):
    return {k: Library(fmus[k]) for k in ("python", "native")}


@pytest.mark.parametrize("which", ["native", "native3"])
def test_fmpy_validates_the_native_fmu_with_no_problem(fmus, which):
    from fmpy.validation import validate_fmu
    assert validate_fmu(str(fmus[which])) == []


def test_the_native_description_has_every_type_as_the_python_one(fmus):
    from fmpy import read_model_description
    py, nat = (read_model_description(str(fmus[k])) for k in ("python", "native"))
    assert [(v.name, v.type, v.causality, v.variability, v.start) for v in nat.modelVariables] == \
        [(v.name, v.type, v.causality, v.variability, v.start) for v in py.modelVariables]
    assert {v.type for v in nat.modelVariables} == {"Real", "Integer", "Boolean", "String", "Enumeration"}


def test_the_conformance_suite_passes(fmus):
    from fmikit.conformance import run
    assert_every_check_ran(run(fmus["native"], jobs=1, level="strict"), "TypedNative")


def test_fmpy_simulates_every_type(fmus):
    import fmpy
    start = {"u": 1.5, "count_in": -5, "switch": True, "tag": "x", "gear_in": 2, "rate": 2.0, "n_max": 3}
    for which in ("native", "native3"):
        r = fmpy.simulate_fmu(str(fmus[which]), start_values=start, output_interval=H, stop_time=1.0,
                              output=["y", "count_out", "switch_out", "is_fast", "gear_out", "steps", "dx",
                                      "doubled_rate"])
        n = len(r)
        assert n == 11, which
        assert list(r["steps"]) == list(range(n))
        # -5 // 3 + -5 % 7 = -2 + 2 = 0 (CPython's floor semantics), capped at n_max = 3
        assert list(r["count_out"]) == [min(k, 3) for k in range(n)]
        assert all(r["switch_out"]) and all(r["is_fast"]) and set(r["gear_out"]) == {2}
        assert set(r["dx"]) == {3.0} and set(r["doubled_rate"]) == {4.0}
        assert r["y"][-1] == pytest.approx(3.0, rel=1e-12)


def test_the_master_connects_and_records_every_type(fmus):
    from fmikit.master import Simulation, System
    conn = [("a.y", "b.u"), ("a.count_out", "b.count_in"), ("a.switch_out", "b.switch"),
            ("a.label_out", "b.tag"), ("a.gear_out", "b.gear_in")]
    a_inputs = {"u": 1.5, "count_in": 7, "switch": True, "tag": "a", "gear_in": 2}
    system = System({"a": fmus["native"], "b": fmus["native"]}, conn,
                    parameters={"a": {**a_inputs, "label": "A"}, "b": {"label": "fast", "enabled": False}},
                    allow_unconnected=[f"a.{k}" for k in a_inputs])
    record = ["b.y", "b.count_in", "b.count_out", "b.switch", "b.switch_out", "b.tag", "b.label_out", "b.is_fast",
              "b.gear_in", "b.gear_out", "a.is_fast"]
    r = Simulation(system, H, 1.0, record=record).run()
    n = len(r)
    assert n == 11
    assert list(r.texts) == ["b.tag", "b.label_out"]
    # a: count_out = min(7 // 3 + 7 % 7 + steps, 50) = 2 + steps, reaching b one step later
    assert list(r["b.count_in"]) == [2 + k for k in range(n)]
    assert list(r["b.count_out"]) == [(2 + k) // 3 + (2 + k) % 7 + k for k in range(n)]
    assert set(r["b.switch"]) == {1.0} and set(r["b.switch_out"]) == {0.0}      # b is not enabled
    assert r["b.tag"] == ["A"] * n and r["b.label_out"] == ["fast"] * n
    assert set(r["b.is_fast"]) == {1.0} and set(r["a.is_fast"]) == {0.0}          # a: label "A", tag "a"
    assert set(r["b.gear_in"]) == {2.0} and set(r["b.gear_out"]) == {3.0}        # b: its own gear, drive
    assert list(r["b.y"]) == pytest.approx([H * H * 1.5 * k * (k - 1) / 2 for k in range(n)], rel=1e-12, abs=1e-15)


# --- the Python FMU's messages -------------------------------------------------------------------------

def _initialized(lib, **values):
    inst = lib.instantiate("typed")
    assert inst is not None
    mark = inst.mark()
    status = inst.initialize(values or None)
    return inst, status, inst.messages(mark, ERROR)


def _tail(message):
    """The message after "<instance>: <call>: " (the call's name is the same in both FMUs)."""
    return message.split(": ", 2)[2]


@pytest.mark.parametrize("values", [
    {"rate": 0.0}, {"rate": math.inf}, {"n_max": 0}, {"n_max": 101}, {"gear": 4}, {"x_start": -math.nan},
])
def test_a_parameter_outside_its_bounds_fails_with_the_python_fmus_message(libs, values):
    got = {}
    for k, lib in libs.items():
        inst, status, errors = _initialized(lib, **values)
        try:
            assert status == ERROR and errors, k
            got[k] = _tail(errors[0])
            assert inst.step(0.0, H) == ERROR
        finally:
            inst.free()
    assert got["native"] == got["python"]
    name, value = next(iter(values.items()))
    if name == "n_max":
        assert got["native"].endswith(out_of_range("n_max", value, "1", "[1, 100]"))
    if name == "gear":
        assert got["native"].endswith("gear = 4 is not an item of Gear (park=1, reverse=2, drive=3)")


@pytest.mark.parametrize("name, value", [
    ("u", 100.5), ("u", math.nan), ("count_in", -1001), ("count_in", 1001), ("gear_in", 0), ("gear_in", 7),
])
def test_an_input_outside_its_bounds_is_refused_with_the_python_fmus_message(libs, name, value):
    got = {}
    for k, lib in libs.items():
        inst, status, _ = _initialized(lib, count_in=5)
        try:
            assert status == OK
            before = inst.get(name)
            mark = inst.mark()
            assert inst.set(**{name: value}) == ERROR
            got[k] = _tail(inst.messages(mark, ERROR)[0])
            assert inst.get(name) == before
            assert inst.step(0.0, H) == OK
        finally:
            inst.free()
    assert got["native"] == got["python"]
    assert got["native"].startswith(f"input {name} = ") and got["native"].endswith("is kept")


def test_a_tunable_parameter_changes_between_steps_and_fixed_ones_are_refused(libs):
    got = {}
    for k, lib in libs.items():
        inst, status, _ = _initialized(lib, u=1.0)
        try:
            assert status == OK
            assert inst.step(0.0, H) == OK                              # x = 0.1 (rate 1)
            assert inst.set(rate=3.0) == OK
            assert inst.get("doubled_rate") == (OK, [6.0])               # recalculated
            assert inst.step(H, H) == OK                                # x = 0.1 + 0.3
            assert inst.get("y")[1][0] == pytest.approx(0.4, rel=1e-15)
            messages = []
            for values in ({"rate": 0.0}, {"x_start": 1.0}, {"n_max": 5}, {"enabled": False}, {"label": "B"},
                           {"gear": 1}, {"y": 1.0}, {"steps": 3}, {"label_out": "x"}):
                mark = inst.mark()
                assert inst.set(**values) == ERROR, (k, values)
                messages.append(_tail(inst.messages(mark, ERROR)[0]))
            got[k] = messages
            assert inst.get("rate", "n_max", "label") == (OK, [3.0, 50, "typed"])
        finally:
            inst.free()
    assert got["native"] == got["python"]
    assert got["native"][0] == ("parameter " + out_of_range("rate", 0.0, "1/s", "(0.0, 10.0]")
                                + "; the previous value 3.0 is kept")
    assert got["native"][4] == "parameter label is fixed: it cannot change after initialization (value 'B' rejected)"


def test_calls_of_the_wrong_type_are_errors_naming_the_variable(libs):
    got = {}
    for k, lib in libs.items():
        inst, status, _ = _initialized(lib)
        try:
            messages = []
            for name, fmi_type in (("count_out", "Real"), ("label_out", "Real"), ("y", "Integer"),
                                   ("gear_out", "Boolean"), ("switch", "String"), ("u", "String")):
                mark = inst.mark()
                st_, _ = inst.get_vr([lib.vr[name]], fmi_type)
                assert st_ == ERROR
                messages.append(_tail(inst.messages(mark, ERROR)[0]))
            got[k] = messages
            assert inst.get("count_out", "label_out", "switch_out", "gear_out", "is_fast") == \
                (OK, [0, "typed", False, 1, False])    # the inputs' start values: 0, false, "a", park
        finally:
            inst.free()
    assert got["native"] == got["python"]


def test_a_text_longer_than_a_native_string_is_refused_and_the_previous_kept(libs):
    inst, status, _ = _initialized(libs["native"], tag="b")
    try:
        mark = inst.mark()
        assert inst.set(tag="x" * 256) == ERROR
        assert inst.messages(mark, ERROR)[0].endswith(
            "input tag: a text of 256 bytes is longer than a String value of this FMU can be (255 bytes); the "
            "previous value 'b' is kept")
        assert inst.set(tag="é" * 127) == OK                                # 254 bytes of UTF-8
        assert inst.get("tag") == (OK, ["é" * 127])
    finally:
        inst.free()


def test_the_fmu_state_keeps_every_type(libs):
    inst, status, _ = _initialized(libs["native"], label="fast", u=2.0, count_in=4, tag="q", gear_in=1)
    names = ["y", "count_out", "switch_out", "label_out", "is_fast", "gear_out", "steps", "dx", "doubled_rate",
             "tag", "count_in", "gear_in", "rate"]
    try:
        assert status == OK and inst.step(0.0, H) == OK
        st_, saved = inst.get_state()
        assert st_ == OK
        expected = inst.get(*names)
        st_, data = inst.serialize(saved)
        assert st_ == OK
        assert inst.set(count_in=-7, tag="changed", gear_in=3, u=-1.0, rate=5.0) == OK
        assert inst.step(H, H) == OK and inst.get(*names) != expected
        assert inst.set_state(saved) == OK
        assert inst.get(*names) == expected
        assert inst.set(count_in=9, tag="again", rate=7.0) == OK and inst.step(H, H) == OK
        st_, restored = inst.deserialize(data)
        assert st_ == OK and inst.set_state(restored) == OK
        assert inst.get(*names) == expected
        inst.free_state(saved), inst.free_state(restored)
    finally:
        inst.free()


# --- bit for bit against the Python FMU ----------------------------------------------------------------

OUTPUTS = ["y", "count_out", "switch_out", "label_out", "is_fast", "gear_out", "steps", "dx", "doubled_rate"]
TEXTS = ["a", "fast", "", "b", "é ü", "a'b\"c"]
#: values each FMU refuses: a parameter's (initialization fails) and an input's (the previous value kept)
BAD_PARAMETERS = [("rate", 0.0), ("rate", 10.5), ("rate", math.nan), ("x_start", -math.inf), ("n_max", 0),
                  ("n_max", 101), ("gear", 4)]
BAD_INPUTS = [("u", 100.5), ("u", math.nan), ("count_in", -1001), ("count_in", 1001), ("gear_in", 0), ("gear_in", 7)]
TYPED_CASES = 40


def _bits(x):
    return struct.pack("<d", x) if isinstance(x, float) else x


def _typed_cases(n, seed="fmikit typed differential"):
    """``n`` cases (parameters, [(op, inputs, rate)]) with op one of step / save / restore / tune: valid
    values of every type, a refused parameter in 1 case of 4, a refused input in 1 step of 8, the tunable
    rate changed between steps (a refused value among them), and in half of the cases a save at one point
    and a restore at a later one."""
    rng = random.Random(seed)
    out = []
    for _ in range(n):
        params = {"x_start": rng.uniform(-10.0, 10.0), "rate": rng.uniform(1e-3, 10.0), "n_max": rng.randint(1, 100),
                  "enabled": rng.random() < 0.5, "label": rng.choice(TEXTS), "gear": rng.randint(1, 3)}
        if rng.random() < 0.25:
            name, value = rng.choice(BAD_PARAMETERS)
            params[name] = value
        ops = []
        for _ in range(rng.randint(1, 12)):
            op = rng.choice(("step",) * 5 + ("save", "restore", "tune"))
            row = {"u": rng.uniform(-100.0, 100.0), "count_in": rng.randint(-1000, 1000), "switch": rng.random() < 0.5,
                   "tag": rng.choice(TEXTS), "gear_in": rng.randint(1, 3)}
            if rng.random() < 0.125:
                name, value = rng.choice(BAD_INPUTS)
                row[name] = value
            ops.append((op, row, rng.choice([0.0, 10.5]) if rng.random() < 0.2 else rng.uniform(0.5, 9.5)))
        if rng.random() < 0.5:
            at = rng.randint(0, len(ops))
            ops.insert(at, ("save", {}, 0.0))
            ops.insert(rng.randint(at + 1, len(ops)), ("restore", {}, 0.0))
        out.append((params, ops))
    return out


def _run_typed(lib, parameters, ops):
    """Every observable of the case: statuses, every output's value (floats as bits), messages."""
    inst = lib.instantiate("cmp")
    mark = inst.mark()
    trace = [("init", inst.initialize(parameters))]
    saved, t = None, 0.0
    for op, row, rate in ops:
        if op == "save":
            status, state = inst.get_state()
            trace.append(("save", status))
            if status == OK:
                saved = (state, t)
        elif op == "restore":
            if saved is not None:
                trace.append(("restore", inst.set_state(saved[0])))
                t = saved[1]
        elif op == "tune":
            trace.append(("tune", inst.set(rate=rate)))
        else:
            trace.append(("set", inst.set(**row)))
            status, values = inst.get(*OUTPUTS)
            trace.append(("get", status, [_bits(x) for x in values] if status == OK else None))
            trace.append(("step", inst.step(t, H)))
            t = t + H if trace[-1][1] == OK else t
    status, values = inst.get(*OUTPUTS)
    trace.append(("final", status, [_bits(x) for x in values] if status == OK else None))
    messages = [m.replace(inst.name, "INST") for m in inst.messages(mark)]
    inst.free()
    return trace, messages


def test_native_results_equal_the_python_fmus_bit_for_bit(request, fmus, libs):
    """TYPED_CASES cases of every type (tests/typed_native_model.py) on the Python and the native FMU of
    each FMI version: the same statuses and values (floats bit for bit) call by call in all four, the
    same messages from the two of a version (differential.assert_same); with the differential's floors on
    what the cases reached (tests/differential.py)."""
    python3, native3 = Library(fmus["python3"]), Library(fmus["native3"])
    outcomes = differential.Outcomes("TypedNative (FMI 2.0 and 3.0, linux64)")
    for case in _typed_cases(TYPED_CASES):
        expected, expected3 = _run_typed(libs["python"], *case), _run_typed(python3, *case)
        differential.assert_same(expected, _run_typed(libs["native"], *case), case)
        assert expected3[0] == expected[0], case
        differential.assert_same(expected3, _run_typed(native3, *case), case)
        outcomes.add(expected[0])
    outcomes.check(request)


@pytest.mark.parametrize("version", [2, 3])
def test_a_step_after_a_failed_initialization_is_refused_in_one_wording(fmus, version):
    """fmi2DoStep/fmi3DoStep after a failed initialization: an error from both FMUs of the version (the
    differential compares that); the words are the native layer's refusal for the failure, in both."""
    words = []
    for kind in ("python", "native"):
        lib = Library(fmus[kind + ("3" if version == 3 else "")])
        inst = lib.instantiate("typed")
        mark = inst.mark()
        assert inst.initialize({"n_max": 0}) == ERROR and inst.step(0.0, H) == ERROR
        words.append([m.replace(inst.name, "INST") for m in inst.messages(mark)])
        inst.free()
    reason = f"INST: fmi{version}ExitInitializationMode: n_max = 0 is outside the allowed range [1, 100]"
    assert words[0] == words[1] == [reason, differential.native_refusal(reason, version)]


# --- what the compiler refuses of strings ----------------------------------------------------------------

class _TextCore:
    def __init__(self, label):
        self.label = label

    def outputs(self, time, inputs):
        a = self.label + "!"                        # refused: concatenation
        b = self.label < "m"                        # refused: ordering
        c = f"{self.label}"                         # refused: formatting
        d = len(self.label)                         # refused: length
        return (1.0 if self.label == "ok" else 0.0,)

    def step(self, time, step, inputs):
        pass


def test_string_operations_beyond_equality_are_compile_errors_naming_file_and_line():
    import inspect
    from fmikit.compiler import CompileError, compile_spec
    from fmikit.spec import FmuSpec, Output, Parameter
    spec = FmuSpec("TextCore", lambda p: _TextCore(p["label"]), parameters=[Parameter("label", "x", kind="string")],
                   outputs=[Output("ok")])
    with pytest.raises(CompileError) as info:
        compile_spec(spec)
    lines, first = inspect.getsourcelines(_TextCore.outputs)
    refused = [first + k for k, line in enumerate(lines) if "# refused" in line]
    assert len(refused) == 4
    where = [e.split(": ", 1)[0] for e in info.value.errors]
    assert where == [f"{__file__}:{n}" for n in refused], info.value.errors
