"""Every FMI 3.0 type in a Python and a native FMU: tests/every_type_model.py (a parameter, an input, an
output and a local of each of the 14 types) built as a Python FMI 3.0 FMU (fmikit.builder) and a native
one (fmikit.compiler). fmpy validates both, the conformance suite passes at strict, their runs are
bit-identical under random parameters, inputs, refusals and restored states (the counts of what the runs
reached are printed and floored), the master connects and records each type, an integer result outside
its type's range stops both FMUs with the spec's message, width by width, and the FMI 2.0 build of the
spec is refused naming its FMI 3.0-only variables."""
import ctypes
import math
import struct
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import every_type_model as M  # noqa: E402
from fmikit import types  # noqa: E402
from fmikit.conformance import ERROR, OK, Library  # noqa: E402

H = 0.1
KIND = {short: kind for short, kind, *_ in M.TYPES}
ROW = {short: types.BY_KIND[kind] for short, kind in KIND.items()}
#: the variables read after each call, Float64 first (its getter brings stale outputs up to date first)
READ = [f"{c}_{k}" for c in "yl" for k in M.SHORT]


@pytest.fixture(scope="module")
def fmus(tmp_path_factory):
    from fmikit.builder import build_fmu
    from fmikit.native.cs.build import build_compiled_fmu
    root = tmp_path_factory.mktemp("every_type")
    return {"python": build_fmu("every_type_model:SPEC", root / "python", fmi_version=3),
            "native": build_compiled_fmu(M.SPEC, root / "native" / "EveryType.fmu", platforms=("linux64",),
                                         fmi_version=3)}


@pytest.fixture(scope="module")
def libs(fmus):
    return {k: Library(p) for k, p in fmus.items()}


@pytest.mark.parametrize("which", ["python", "native"])
def test_fmpy_validates_the_fmu_with_no_problem(fmus, which):
    from fmpy import read_model_description
    from fmpy.validation import validate_fmu
    assert validate_fmu(str(fmus[which])) == []
    md = read_model_description(str(fmus[which]))
    assert {v.type for v in md.modelVariables} == {t.fmi3 for t in types.TYPES} | {"Float64"}
    assert len(md.modelVariables) == 4 * 14 + 1            # and time


@pytest.mark.parametrize("which", ["python", "native"])
def test_the_conformance_suite_passes_at_strict(fmus, which):
    from fmikit.conformance import run
    results = run(fmus[which], jobs=1, level="strict")
    assert results and all(r.ok for r in results), [(r.check, r.message) for r in results if not r.ok]


def test_an_fmi2_build_is_refused_naming_the_fmi3_only_variables(tmp_path):
    from fmikit.builder import BuildError, build_fmu
    from fmikit.native.cs.build import build_compiled_fmu
    from fmikit.spec import SpecError
    fmi3_only = [short for short in M.SHORT if ROW[short].fmi2 is None]
    assert len(fmi3_only) == 9
    named = [f"{what} {c}_{short} ({ROW[short].fmi3}, kind {KIND[short]!r})" for short in fmi3_only
             for what, c in (("parameter", "p"), ("input", "u"), ("output", "y"), ("local", "l"))]
    with pytest.raises(BuildError) as python:
        build_fmu("every_type_model:SPEC", tmp_path / "python", fmi_version=2)
    with pytest.raises(SpecError) as native:
        build_compiled_fmu(M.SPEC, tmp_path / "native" / "EveryType.fmu", platforms=("linux64",), fmi_version=2)
    for text in (str(python.value), str(native.value)):
        assert text.startswith("EveryType: FMI 2.0 has no type for ") and all(n in text for n in named), text
        assert "p_f64" not in text and "u_i32" not in text and "y_e" not in text
    assert not list(tmp_path.rglob("*.fmu"))


# --- bit for bit: the Python FMU against the native one ---------------------------------------------------

def _bits(x):
    """A value as its bits: a float by its 8 bytes (-0.0 and NaN payloads count), anything else as it is."""
    return struct.pack("<d", x) if isinstance(x, float) else x


def _tail(message):
    """A message after "<instance>: <call>: " (the instance and the call that met a failure may be named
    differently; what follows is the FMUs' own)."""
    return message.split(": ", 2)[-1]


class _Transcript:
    """What one run of an FMU said: each call's status, the values it returned (when OK) and its messages."""

    def __init__(self, inst):
        self.inst, self.lines = inst, []

    def call(self, what, fn, *args):
        mark = self.inst.mark()
        result = fn(*args)
        st, values = result if isinstance(result, tuple) else (result, None)
        said = [_tail(m) for m in self.inst.messages(mark, ERROR)]
        self.lines.append((what, st, [_bits(x) for x in values] if st == OK and values is not None else None, said))
        return st, values


def _run(lib, parameters, steps, save_at, restore_at):
    """One case: parameters, then per step the outputs and locals read, the inputs set, the step; the FMU
    state taken before step ``save_at``, serialized, and restored (from its bytes) before ``restore_at``.
    Its transcript, and what it reached: (a step OK, a refusal, a restored state)."""
    inst = lib.instantiate("cmp")
    t = _Transcript(inst)
    reached = {"stepped": False, "refused": False, "restored": False}
    saved = None
    try:
        t.call("initialize", inst.initialize, parameters)
        for k, inputs in enumerate(steps):
            if k == save_at:
                st, saved = inst.get_state()
                st, data = inst.serialize(saved) if st == OK else (st, None)
                t.lines.append(("get_state, serialize", st, None, []))
            if k == restore_at and saved is not None:
                st, restored = inst.deserialize(data)
                t.lines.append(("deserialize", st, None, []))
                st, _ = t.call("set_state", lambda: (inst.set_state(restored), None))
                reached["restored"] |= st == OK
                inst.free_state(restored)
            for name in READ:
                t.call(f"get {name}", inst.get, name)
            for name, x in inputs.items():
                t.call(f"set {name}", lambda: inst.set(**{name: x}))
            st, _ = t.call("step", lambda: (inst.step(k * H, H), None))
            reached["stepped"] |= st == OK
        for name in READ:
            t.call(f"get {name}", inst.get, name)
        if saved is not None:
            inst.free_state(saved)
    finally:
        inst.free()
    reached["refused"] = any(st != OK for _w, st, _v, _s in t.lines)
    return t.lines, reached


def _mostly(usual, rare, odds=8):
    """``usual`` values, and one time in about ``odds + 1`` a ``rare`` one (an edge, a value out of range)."""
    return st.sampled_from([False] * odds + [True]).flatmap(lambda r: rare if r else usual)


def _value(short, for_input):
    """Values of one type: in range mostly, out of it (of the declaration, of the type's) now and then."""
    row = ROW[short]
    if short == "f64":
        return _mostly(st.floats(-1e3, 1e3), st.sampled_from([1e300, -0.0, math.nan]))
    if short == "f32":
        return _mostly(st.floats(-1e3, 1e3, width=32), st.sampled_from([3e38, 2e30, math.inf]))
    if short == "i8":
        return _mostly(st.integers(-30, 30), st.sampled_from([-100, 100, 101, -128]))
    if short == "u64":
        return _mostly(st.integers(0, 50), st.sampled_from([M.U64_MAX, M.U64_MAX + 1, 2 ** 64 - 1]))
    if row.is_integer and short != "e":
        return _mostly(st.integers(-50 if row.signed else 0, 50), st.integers(row.lo, row.hi) |
                       st.sampled_from([row.lo, row.hi]))
    if short == "b":
        return st.booleans()
    if short == "s":
        return st.sampled_from(["", "a", "é ü", "a'b\"c", "x" * 200])
    if short == "bin":
        return st.binary(max_size=40)
    return _mostly(st.sampled_from([1, 2, 3]), st.sampled_from([0, 4])) if for_input else st.sampled_from([1, 2, 3])


def _sometimes(strategy, start):
    """The start value mostly (a run that gets far), another value now and then."""
    return _mostly(st.just(start), strategy, 5)


_PARAMETERS = st.fixed_dictionaries({f"p_{short}": _sometimes(_value(short, False), p)
                                     for short, _k, p, *_ in M.TYPES})
_INPUTS = st.fixed_dictionaries({}, optional={f"u_{short}": _value(short, True) for short in M.SHORT})
_CASES = st.tuples(_PARAMETERS, st.lists(_INPUTS, min_size=1, max_size=8), st.integers(0, 7), st.integers(0, 8))


def test_python_and_native_are_bit_identical_under_random_runs(libs):
    counts = {"cases": 0, "stepped": 0, "refused": 0, "restored": 0, "calls": 0}

    @settings(max_examples=60, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
    @given(_CASES)
    def compare(case):
        parameters, steps, save_at, restore_at = case
        python, reached = _run(libs["python"], parameters, steps, save_at, restore_at)
        native, reached_native = _run(libs["native"], parameters, steps, save_at, restore_at)
        assert native == python
        assert reached_native == reached
        counts["cases"] += 1
        counts["calls"] += len(python)
        for k, v in reached.items():
            counts[k] += v

    compare()
    print(f"\nevery type, Python vs native: {counts}")
    n = counts["cases"]
    assert counts["stepped"] >= n / 2 and counts["refused"] >= n / 10 and counts["restored"] >= n / 10, counts


# --- an integer result outside its type's range, width by width ----------------------------------------------

@pytest.fixture(scope="module")
def widths(tmp_path_factory):
    from fmikit.builder import build_fmu
    from fmikit.native.cs.build import build_compiled_fmu
    root = tmp_path_factory.mktemp("widths")
    return {"python": Library(build_fmu("every_type_model:WIDTHS", root / "python", fmi_version=3)),
            "native": Library(build_compiled_fmu(M.WIDTHS, root / "native" / "IntegerWidths.fmu",
                                                 platforms=("linux64",), fmi_version=3))}


def _outcome(lib, inputs, output):
    """(status, value when OK, messages) of reading ``output`` after setting ``inputs``."""
    inst = lib.instantiate("w")
    try:
        assert inst.initialize(None) == OK and inst.set(**inputs) == OK
        mark = inst.mark()
        st_, got = inst.get(output)
        return st_, got if st_ == OK else None, [_tail(m) for m in inst.messages(mark, ERROR)]
    finally:
        inst.free()


@pytest.mark.parametrize("short", [short for short, _k in M.INTEGERS])
def test_an_integer_result_one_past_its_type_stops_both_fmus_with_the_specs_message(widths, short):
    """hi + 1 (s = hi + 1) and lo - 1 (d = lo - 1) of each integer type; hi and lo themselves pass. An Int64
    result beyond 64 bits, and a UInt64 input beyond 2**63 - 1, meet the compiled int's limit first
    (docs/COMPILER.md): the native FMU stops too, with the compiled code's OverflowError."""
    row = ROW[short]
    beyond_64_bits = "integer beyond 64 bits (compiled models use 64-bit integers)"
    cases = [(f"s_{short}", {f"a_{short}": row.hi, f"b_{short}": 1}, row.hi + 1),
             (f"d_{short}", {f"a_{short}": row.lo, f"b_{short}": 1}, row.lo - 1),
             (f"s_{short}", {f"a_{short}": row.hi, f"b_{short}": 0}, row.hi),
             (f"d_{short}", {f"a_{short}": row.lo, f"b_{short}": 0}, row.lo)]
    refused = {"python": 0, "native": 0}
    for output, inputs, result in cases:
        python, native = (_outcome(widths[k], inputs, output) for k in ("python", "native"))
        in_range = row.lo <= result <= row.hi
        assert python == ((OK, [result], []) if in_range else
                          (ERROR, None, [f"output {output} = {result} is outside the allowed range [{row.lo}, "
                                         f"{row.hi}]"])), (output, inputs)
        if (short == "i64" and not in_range) or (short == "u64" and inputs[f"a_{short}"] > M.U64_MAX):
            assert native == (ERROR, None, [beyond_64_bits]), (output, inputs, native)
        else:
            assert native == python, (output, inputs)
        refused["python"] += python[0] == ERROR
        refused["native"] += native[0] == ERROR
    assert refused == {"python": 2, "native": 3 if short == "u64" else 2}


def test_a_float32_result_is_rounded_and_one_beyond_its_range_stops_both_fmus(widths):
    flt_max = types.FLT_MAX
    allowed = f"[{-flt_max!r}, {flt_max!r}]"
    cases = [("s_f32", {"a_f32": flt_max, "b_f32": flt_max}, (ERROR, None, [
                 f"output s_f32 = {2 * flt_max!r} is outside the allowed range {allowed}"])),
             ("d_f32", {"a_f32": -flt_max, "b_f32": flt_max}, (ERROR, None, [
                 f"output d_f32 = {-2 * flt_max!r} is outside the allowed range {allowed}"])),
             ("s_f32", {"a_f32": flt_max, "b_f32": 0.0}, (OK, [flt_max], [])),
             ("s_f32", {"a_f32": M.float32(0.1), "b_f32": M.float32(0.2)},
              (OK, [M.float32(M.float32(0.1) + M.float32(0.2))], []))]   # the double sum, rounded to float32
    for output, inputs, expected in cases:
        python, native = (_outcome(widths[k], inputs, output) for k in ("python", "native"))
        assert python == native == expected, (output, python, native)
    assert M.float32(0.1) + M.float32(0.2) != cases[-1][2][1][0]


# --- the native FMU's own: its storage, its limits -----------------------------------------------------------

@pytest.mark.parametrize("which", ["python", "native"])
def test_each_fmu_holds_every_value_of_every_type_exactly(libs, which):
    inst = libs[which].instantiate("x")
    values = {"u_f64": -0.0, "u_f32": M.float32(-9.99e29), "u_i8": -100, "u_u8": 255, "u_i16": -32768,
              "u_u16": 65535, "u_i32": -2 ** 31, "u_u32": 2 ** 32 - 1, "u_i64": -2 ** 63, "u_u64": M.U64_MAX,
              "u_b": True, "u_s": "é", "u_bin": bytes(range(256)), "u_e": 1}
    try:
        assert inst.initialize({"p_i64": 2 ** 63 - 1, "p_u8": 255}) == OK
        assert inst.set(**values) == OK
        st_, got = inst.get(*values, "p_i64", "p_u8")
        assert st_ == OK and [_bits(x) for x in got] == [_bits(x) for x in values.values()] + [2 ** 63 - 1, 255]
        assert [type(x) for x in got[:-2]] == [ROW[n[2:]].python for n in values]
        # a Binary longer than the native block holds: refused, the previous value kept (the Python FMU takes it)
        mark = inst.mark()
        if which == "native":
            assert inst.set(u_bin=b"\x01" * 257) == ERROR
            assert [_tail(m) for m in inst.messages(mark, ERROR)] == [
                "input u_bin: a value of 257 bytes is longer than a Binary value of this FMU can be (256 bytes); the "
                f"previous value {bytes(range(256))!r} is kept"]
            assert inst.get("u_bin") == (OK, [bytes(range(256))])
        else:
            assert inst.set(u_bin=b"\x01" * 257) == OK and inst.get("u_bin") == (OK, [b"\x01" * 257])
            assert inst.set(u_bin=bytes(range(256))) == OK
        # the FMU state keeps every value of every type, through its bytes too
        names = list(values) + READ
        st_, before = inst.get(*names)
        st_, saved = inst.get_state()
        st_, data = inst.serialize(saved)
        assert st_ == OK and inst.step(0.0, H) == OK
        assert inst.set(u_i64=5, u_u64=6, u_bin=b"", u_s="", u_f32=1.5, u_e=2) == OK
        assert inst.get(*names) != (OK, before)
        st_, restored = inst.deserialize(data)
        assert st_ == OK and inst.set_state(restored) == OK
        st_, after = inst.get(*names)
        assert st_ == OK and [_bits(x) for x in after] == [_bits(x) for x in before]
        inst.free_state(saved), inst.free_state(restored)
    finally:
        inst.free()


def _raw(lib, name, *argtypes):
    f = getattr(lib._loader.dll, name)
    f.argtypes, f.restype = [ctypes.c_void_p, *argtypes], ctypes.c_int
    return f


def test_the_python_binary_refuses_a_wrong_reference_or_pointer_naming_the_variable(libs):
    """Through the Python FMU's own entry points: a reference of another type or none, a NULL Binary with
    bytes, each fmi3Error with a message naming it, the instance usable after; a NULL Binary of no bytes is
    the empty value; the bytes a Binary get returns stay readable until the next String or Binary get."""
    lib = libs["python"]
    inst = lib.instantiate("raw")
    vr, n = lib.vr, len(lib.vr)
    vrs = ctypes.c_uint32 * 1
    try:
        assert inst.initialize() == OK
        get_u64 = _raw(lib, "fmi3GetUInt64", ctypes.POINTER(ctypes.c_uint32), ctypes.c_size_t,
                       ctypes.POINTER(ctypes.c_uint64), ctypes.c_size_t)
        get_bin = _raw(lib, "fmi3GetBinary", ctypes.POINTER(ctypes.c_uint32), ctypes.c_size_t,
                       ctypes.POINTER(ctypes.c_size_t), ctypes.POINTER(ctypes.c_void_p), ctypes.c_size_t)
        set_bin = _raw(lib, "fmi3SetBinary", ctypes.POINTER(ctypes.c_uint32), ctypes.c_size_t,
                       ctypes.POINTER(ctypes.c_size_t), ctypes.POINTER(ctypes.c_void_p), ctypes.c_size_t)
        out64, sizes, ptrs = (ctypes.c_uint64 * 1)(), (ctypes.c_size_t * 2)(), (ctypes.c_void_p * 2)()
        cases = [
            (lambda: get_u64(inst.c, vrs(vr["y_f64"]), 1, out64, 1),
             f"fmi3GetUInt64: variable y_f64 (value reference {vr['y_f64']}) is a Float64, not a UInt64"),
            (lambda: get_u64(inst.c, vrs(vr["y_e"]), 1, out64, 1),
             f"fmi3GetUInt64: variable y_e (value reference {vr['y_e']}) is an Enumeration (read and written with "
             "fmi3GetInt64/fmi3SetInt64), not a UInt64"),
            (lambda: get_bin(inst.c, vrs(n + 5), 1, sizes, ptrs, 1),
             f"fmi3GetBinary: unknown value reference {n + 5} (this FMU has value references 0..{n - 1})"),
            (lambda: set_bin(inst.c, vrs(vr["u_bin"]), 1, (ctypes.c_size_t * 1)(3), (ctypes.c_void_p * 1)(None), 1),
             f"fmi3SetBinary: u_bin (value reference {vr['u_bin']}): a NULL pointer with a size of 3 bytes (NULL "
             "is the empty value only)"),
            (lambda: set_bin(inst.c, vrs(vr["u_bin"]), 1, None, (ctypes.c_void_p * 1)(None), 1),
             "fmi3SetBinary: NULL value size array"),
        ]
        for call, said in cases:
            mark = inst.mark()
            assert call() == ERROR
            assert [_tail(m) for m in inst.messages(mark, ERROR)] == [said.split(": ", 1)[1]], said
        assert inst.get("u_bin") == (OK, [M.SPEC.inputs[12].start]) and inst.step(0.0, H) == OK
        assert set_bin(inst.c, vrs(vr["u_bin"]), 1, (ctypes.c_size_t * 1)(0), (ctypes.c_void_p * 1)(None), 1) == OK
        assert inst.get("u_bin") == (OK, [b""])
        two = (ctypes.c_uint32 * 2)(vr["p_bin"], vr["y_bin"])
        assert get_bin(inst.c, two, 2, sizes, ptrs, 2) == OK
        got = [ctypes.string_at(ptrs[k], sizes[k]) for k in range(2)]
        assert inst.get("y_f64", "u_i64")[0] == OK      # no String or Binary get: the bytes stay
        assert [ctypes.string_at(ptrs[k], sizes[k]) for k in range(2)] == got == [M.SPEC.parameters[12].start, b""]
    finally:
        inst.free()


# --- the master ------------------------------------------------------------------------------------------------

def _record(a, b):
    """a.y_T -> b.u_T for the 14 types; b's outputs and a's locals recorded over 1 s."""
    from fmikit.master import Simulation, System
    conn = [(f"a.y_{k}", f"b.u_{k}") for k in M.SHORT]
    system = System({"a": a, "b": b}, conn, parameters={"a": {"p_i8": 100}},
                    allow_unconnected=[f"a.u_{k}" for k in M.SHORT])
    return Simulation(system, H, 1.0, record=[f"b.y_{k}" for k in M.SHORT] + [f"a.l_{k}" for k in M.SHORT]).run()


def _column(r, name):
    column = r[name]
    return column.tobytes() if isinstance(column, np.ndarray) and column.dtype != object else list(column)


def test_the_master_connects_and_records_every_type(fmus):
    runs = {(a, b): _record(fmus[a], fmus[b]) for a, b in (("native", "native"), ("python", "native"),
                                                          ("native", "python"), ("python", "python"))}
    r = runs["native", "native"]
    assert len(r) == 11 and list(r.texts) == ["b.y_s", "a.l_s"]
    checked = 0
    for name in [f"b.y_{k}" for k in M.SHORT] + [f"a.l_{k}" for k in M.SHORT]:
        row = ROW[name.split("_")[1]]
        if row.python is not str:
            assert np.asarray(r[name]).dtype == np.dtype(row.dtype), name
        for other in runs.values():
            assert _column(other, name) == _column(r, name), name
        checked += 1
    assert checked == 28
    n = np.arange(11)
    assert list(r["a.l_i8"]) == list(n % 100 - 3) and list(r["a.l_u64"]) == list(n)
    assert list(r["a.l_f32"]) == list((n / 8).astype(np.float32)) and r["a.l_bin"][3] == b"\x00\xff\x10"
    # b: y_s = u_s = a.y_s = a's u_s; y_bin = a's u_bin; y_e = a.y_e (3: u_b = a.y_b = True differs from p_b... )
    assert set(r["b.y_s"]) == {"u"} and set(r["b.y_bin"]) == {b"\xab\xcd"}
    # b.u_u64 = a.y_u64 = 8 // 2 + (2**63 - 1) // 4 + n of the same row (b's outputs feed through from its
    # inputs), exact beyond 2**53
    a_y_u64 = 4 + (2 ** 63 - 1) // 4
    assert [int(x) for x in r["b.y_u64"][1:]] == [(a_y_u64 + k) // 2 + (2 ** 63 - 1) // 4 + k for k in range(1, 11)]
