"""FMI 3.0's types through fmikit's Python side: Float32, Int8 ... UInt64 and Binary beside the FMI 2.0 ones.

- the spec checks every value with its type's range (one message format) and converts it exactly;
- the Python slave reads and sets every type (its FMI 3.0 accessors) and agrees bit for bit with the
  corpus FMU tests/foreign_fmus/all_types3, of which tests/all_types_model.py is the twin;
- an FMI 2.0 build of a spec with FMI 3.0-only types is refused, naming each such variable;
- the binding reads and sets every type of all_types3 (Binary as bytes, with sizes);
- the master connects, sets and records every type: integers exact (an Int64 column is int64), Float32
  into Float64, Binary as bytes; the C step loop where it can, the Python loop where it cannot.
"""
import csv
import math
import random
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import all_types_model as M  # noqa: E402
import foreign_fmus  # noqa: E402
from fmikit import binding, types  # noqa: E402
from fmikit.master import ConfigurationError, Simulation, System  # noqa: E402
from fmikit.slave import Slave  # noqa: E402
from fmikit.spec import BoundError, Input, Parameter, SpecError  # noqa: E402

SHORT = [short for short, *_ in M.TYPES]
KIND = {short: kind for short, kind, *_ in M.TYPES}
H = 0.1


@pytest.fixture(scope="module")
def fmu():
    return foreign_fmus.build("all_types3")


# --- the spec ----------------------------------------------------------------------------------------------

@pytest.mark.parametrize("row", [t for t in types.TYPES if t.is_integer and t.kind != "enumeration"],
                         ids=lambda t: t.kind)
def test_an_integer_is_checked_with_its_type_range_and_kept_exact(row):
    p = Parameter("k", 0, kind=row.kind)
    allowed = f"[{row.lo}, {row.hi}]"
    assert p.range_text() == allowed
    for x in (row.lo, row.hi, float(row.lo) if row.bits < 53 else row.lo):
        assert p.check(x) == x and type(p.check(x)) is int
    refused = 0
    for x in (row.lo - 1, row.hi + 1, 2 ** 64, -2 ** 64):
        with pytest.raises(BoundError) as info:
            p.check(x)
        assert str(info.value) == f"k = {x!r} is outside the allowed range {allowed}"
        refused += 1
    for x in (0.5, True, "1", b"1", math.nan):
        with pytest.raises(BoundError, match=f"is not an integer; allowed range {re_escape(allowed)}"):
            p.check(x)
        refused += 1
    assert refused == 9
    # declared bounds lie within the type's range, and narrow it
    with pytest.raises(SpecError, match=rf"max {row.hi + 1} is outside the {row.fmi3} range"):
        Parameter("k", 0, kind=row.kind, max=row.hi + 1)
    assert Parameter("k", 1, kind=row.kind, min=1).range_text() == f"[1, {row.hi}]"


def re_escape(text):
    import re
    return re.escape(text)


def test_uint64_and_int64_values_are_python_ints_exact():
    u = Input("u", kind="uint64", start=2 ** 64 - 1)
    i = Input("i", kind="int64", start=2 ** 53 + 1)
    assert u.start == 18446744073709551615 and i.start == 9007199254740993
    assert float(i.start) != i.start                  # a float64 would have lost it
    assert i.check(-2 ** 63) == -2 ** 63 and u.check(0) == 0


def test_a_float32_is_rounded_to_float32_and_checked_with_its_range():
    p = Parameter("g", 0.1, "m/s2", kind="float32")
    assert p.start == float(np.float32(0.1)) and p.unit == "m/s2"
    flt_max = float(np.finfo(np.float32).max)
    assert p.check(flt_max) == flt_max and p.check(-flt_max) == -flt_max
    allowed = f"[{-flt_max!r}, {flt_max!r}]"
    assert p.range_text() == allowed
    for x in (3.5e38, -1e39, math.nan, math.inf):
        with pytest.raises(BoundError) as info:
            p.check(x)
        assert str(info.value) == f"g = {x!r} m/s2 is outside the allowed range {allowed}"
    bounded = Parameter("g", 1.0, kind="float32", min=0.0, max=2.0, max_open=True)
    assert bounded.range_text() == "[0.0, 2.0)"
    with pytest.raises(BoundError, match=r"is outside the allowed range \[0.0, 2.0\)"):
        bounded.check(2.0)
    # a Real's range stays "finite" (no bound written)
    assert Parameter("r", 0.0).range_text() == "(-inf, +inf)"


def test_a_binary_is_bytes_without_bounds():
    b = Input("b", kind="binary")
    assert b.start == b"" and b.range_text() == "any bytes"
    assert b.check(bytearray(b"\x01\x02")) == b"\x01\x02" and type(b.check(memoryview(b"x"))) is bytes
    for x in ("0102", 1, None, [1, 2]):
        with pytest.raises(BoundError, match="is not allowed: must be bytes"):
            b.check(x)
    with pytest.raises(SpecError, match="a Binary variable has no min/max"):
        Input("b", kind="binary", min=0)


def test_an_fmi2_build_is_refused_naming_every_fmi3_only_variable(tmp_path):
    from fmikit.builder import BuildError, build_fmu
    fmi3_only = [short for short in SHORT if types.BY_KIND[KIND[short]].fmi2 is None]
    assert len(fmi3_only) == 9          # Float32, Int8, UInt8, Int16, UInt16, UInt32, Int64, UInt64, Binary
    with pytest.raises(BuildError) as info:
        build_fmu("all_types_model:SPEC", tmp_path, fmi_version=2)
    text = str(info.value)
    assert text.startswith("AllTypes: FMI 2.0 has no type for parameter p_f32 (Float32, kind 'float32'), ")
    assert text.endswith("; build it for FMI 3.0 (--fmi 3)")
    named = [f"{what} {c}_{short} " for short in fmi3_only for what, c in
             (("parameter", "p"), ("input", "u"), ("output", "y"), ("local", "l"))]
    assert all(n in text for n in named) and len(named) == 36
    assert "p_f64" not in text and "u_i32" not in text and "y_e" not in text
    assert not list(tmp_path.iterdir())              # refused before anything was written
    # the command line, Python and native alike: the same one line, exit 1
    for native in ([], ["--native"]):
        r = subprocess.run([sys.executable, "-m", "fmikit.build", "all_types_model:SPEC", "--out", str(tmp_path),
                            "--fmi", "2", *native], capture_output=True, text=True, cwd=HERE, timeout=300)
        assert r.returncode == 1 and r.stderr == f"error: {text}\n", r.stderr


# --- the Python slave ------------------------------------------------------------------------------------------

class AllTypes(Slave):
    SPEC = M.SPEC


def _method(row):
    """The slave's FMI 3.0 accessor of a type (get_<m>/set_<m>)."""
    return {"Real": "real", "Integer": "integer", "Boolean": "boolean", "String": "string"}.get(
        row.call2, row.call3.lower())


def _slave():
    s = AllTypes(instance_name="py")
    s.setup_experiment(0.0)
    return s


def _messages(s):
    out = [m.msg for m in s.log_queue]
    s.log_queue.clear()
    return out


def test_the_slave_reads_and_sets_every_type_exactly():
    s = _slave()
    vr = M.SPEC.value_references()
    s.exit_initialization_mode()
    assert _messages(s) == []
    values = {"f64": 0.5, "f32": 0.1, "i8": -128, "u8": 255, "i16": -32768, "u16": 65535, "i32": -2 ** 31,
              "u32": 2 ** 32 - 1, "i64": -2 ** 63, "u64": 2 ** 64 - 1, "b": True, "s": "x", "bin": b"\x00\x01",
              "e": 1}
    for short, x in values.items():
        row = types.BY_KIND[KIND[short]]
        getattr(s, f"set_{_method(row)}")([vr[f"u_{short}"]], [x])
        got = getattr(s, f"get_{_method(row)}")([vr[f"u_{short}"]])[0]
        assert got == row.rounded(x) if row.is_float else got == x
        assert type(got) is row.python
    assert _messages(s) == []
    ys = {short: getattr(s, f"get_{_method(types.BY_KIND[KIND[short]])}")([vr[f"y_{short}"]])[0] for short in SHORT}
    p = {short: start for short, _k, start, _u, _b in M.TYPES}
    assert ys["u64"] == 2 ** 64 - 2 and ys["i64"] == -2 ** 63 + p["i64"] and ys["bin"] == b"\x00\xff\x10\x00\x01"
    assert ys["f32"] == M.float32(M.float32(0.1) + M.float32(0.1))
    # fmi3GetInt64 reads an Enumeration too (FMI 3.0), fmi2GetInteger an Enumeration but no Int64
    assert s.get_int64([vr["y_e"], vr["y_i64"]]) == [1, ys["i64"]]
    assert s.get_integer([vr["y_i64"]]) == [0]
    assert _messages(s) == ["py: fmi2GetInteger: variable y_i64 (value reference 36) is an Int64, not an Integer"]


def test_the_slave_refuses_what_a_type_does_not_allow():
    s = _slave()
    vr = M.SPEC.value_references()
    s.exit_initialization_mode()
    cases = [  # (setter, name, value, the message's end)
        ("set_int8", "u_i8", 128, "input u_i8 = 128 is outside the allowed range [-128, 127]; the previous value 7 "
                                  "is kept"),
        ("set_uint64", "u_u64", -1, "input u_u64 = -1 is outside the allowed range [0, 18446744073709551615]; the "
                                    "previous value 0 is kept"),
        ("set_float32", "u_f32", 1e39, "input u_f32 = 1e+39 is outside the allowed range [-3.4028234663852886e+38, "
                                       f"3.4028234663852886e+38]; the previous value {M.float32(0.2)!r} is kept"),
        ("set_binary", "u_bin", "ab", "input u_bin = 'ab' is not allowed: must be bytes; the previous value "
                                      "b'\\xab\\xcd' is kept"),
        ("set_binary", "u_bin", None, "input u_bin: NULL is not a value"),
        ("set_uint8", "u_i8", 1, "variable u_i8 (value reference 16) is an Int8, not a UInt8"),
        ("set_int16", "y_i16", 1, "variable y_i16 (causality output) cannot be set"),
        ("set_uint32", "p_u32", 1, "parameter p_u32 is fixed: it cannot change after initialization (value 1 "
                                   "rejected)"),
    ]
    call = {_method(t): t.call3 for t in types.TYPES}
    for setter, name, value, end in cases:
        getattr(s, setter)([vr[name]], [value])
        said = _messages(s)
        assert said == [f"py: fmi3Set{call[setter[4:]]}: {end}"], (said, end)
    assert len(cases) == 8
    assert s.get_int8([vr["u_i8"]]) == [7] and s.get_binary([vr["u_bin"]]) == [b"\xab\xcd"]
    s.get_uint16([999])
    assert _messages(s) == ["py: fmi3GetUInt16: value reference 999 does not exist (0..55)"]


def test_the_slave_state_keeps_every_type_through_serialization():
    s = _slave()
    vr = M.SPEC.value_references()
    s.exit_initialization_mode()
    s.set_binary([vr["u_bin"]], [b"\x00" * 3])
    s.set_uint64([vr["u_u64"]], [2 ** 64 - 2])
    s.do_step(0.0, H)
    state = s._fmu_state_to_bytes(s._get_fmu_state())     # JSON: a Binary as its hexadecimal text
    before = [s.get_binary([vr["y_bin"]]), s.get_uint64([vr["y_u64"]]), s.get_float32([vr["l_f32"]])]
    s.set_binary([vr["u_bin"]], [b"other"])
    s.do_step(H, H)
    s._set_fmu_state(s._fmu_state_from_bytes(state))
    assert [s.get_binary([vr["y_bin"]]), s.get_uint64([vr["y_u64"]]), s.get_float32([vr["l_f32"]])] == before
    assert before[0] == [b"\x00\xff\x10\x00\x00\x00"] and before[1] == [2 ** 64 - 2] and before[2] == [0.25]
    assert _messages(s) == []


def test_the_python_twin_computes_the_bits_of_the_c_fmu(fmu):
    """The slave and all_types3 (C, through the binding) over 20 steps with random inputs of every type."""
    inst, cvars = _c_instance(fmu)
    s = _slave()
    vr = M.SPEC.value_references()
    s.exit_initialization_mode()
    rng, compared = random.Random(26), 0
    try:
        for n in range(20):
            inputs = {short: _draw(rng, types.BY_KIND[KIND[short]]) for short in SHORT}
            assert inst.set([cvars[f"u_{k}"] for k in SHORT], [inputs[k] for k in SHORT]) == binding.OK
            for short, x in inputs.items():
                getattr(s, f"set_{_method(types.BY_KIND[KIND[short]])}")([vr[f"u_{short}"]], [x])
            names = [f"{c}_{k}" for c in "yl" for k in SHORT]
            st, c_values = inst.get([cvars[n_] for n_ in names])
            py_values = [getattr(s, f"get_{_method(types.BY_KIND[KIND[n_.split('_')[1]]])}")([vr[n_]])[0]
                         for n_ in names]
            assert st == binding.OK and c_values == py_values, n
            assert all(type(a) is type(b) for a, b in zip(c_values, py_values))
            compared += len(names)
            assert inst.do_step(n * H, H) == binding.OK
            s.do_step(n * H, H)
        assert _messages(s) == []
    finally:
        inst.terminate(20 * H)
        inst.free()
    assert compared == 20 * 28


def _draw(rng, row):
    if row.kind == "enumeration":
        return rng.choice((1, 2, 3))
    if row.python is str:
        return "".join(rng.choice("abc:") for _ in range(rng.randrange(8)))
    if row.is_float:
        return row.rounded(rng.choice((-1.0, 1.0)) * rng.random() * 10 ** rng.randrange(-3, 30))
    return row.sample(rng)


def _c_instance(fmu):
    from fmikit.master.system import read_model_description
    md = read_model_description("c", fmu)
    inst = binding.instance("c", fmu, md, binding.callbacks(binding.MessageSink(forward=False)), False)
    assert inst.enter_initialization(0.0, None)[0] == binding.OK and inst.exit_initialization() == binding.OK
    return inst, {v.name: v for v in md.modelVariables}


# --- the binding -------------------------------------------------------------------------------------------

def test_the_binding_reads_and_sets_every_type_with_the_fmi3_calls(fmu):
    import fmpy
    inst, cvars = _c_instance(fmu)
    try:
        kinds = {v.type for v in cvars.values()}
        assert kinds == {t.name for t in types.TYPES}         # the kinds: FMI 2.0 names where FMI 2.0 has them
        assert {binding.row_of(binding.FMI3, v).fmi3 for v in cvars.values()} == set(types.BY_FMI3)
        values = [7.5, 3.25, -5, 200, 12345, 54321, -7, 3000000000, -2 ** 62, 2 ** 63, False, "text",
                  b"\x01" * 64, 1]
        assert inst.set([cvars[f"u_{k}"] for k in SHORT], values) == binding.OK
        st, got = inst.get([cvars[f"u_{k}"] for k in SHORT])
        assert st == binding.OK and got == values
        # one call per type: fmi3GetBinary with its sizes, fmi3GetUInt64 ... (raw, as the master calls them)
        f = inst.slave._functions
        st, ys = binding.get_values(f, inst.component, [cvars["y_bin"].valueReference, cvars["l_bin"].valueReference],
                                    "Binary", binding.FMI3)
        assert st == binding.OK and ys == [b"\x00\xff\x10" + b"\x01" * 64, bytes(8)]
        assert binding.set_values(f, inst.component, [cvars["u_bin"].valueReference], [b"\x01" * 65], "Binary",
                                  binding.FMI3) == binding.ERROR          # more than the FMU takes
        assert binding.FMI3.function("get", "UInt64") == "fmi3GetUInt64"
        assert binding.FMI3.function("set", "Enumeration") == "fmi3SetInt64"
        assert binding.FMI3.ctype["Float32"] is fmpy.fmi3.fmi3Float32
    finally:
        inst.terminate(0.0)
        inst.free()


# --- the master --------------------------------------------------------------------------------------------

def _expected(n, p, u, short):
    """all_types3's output y of type ``short`` at point n (after n steps) for parameter p and input u."""
    return M.output(KIND[short], p, u, n)


def test_the_master_connects_and_records_every_type(fmu):
    """a.y_T -> b.u_T for the 14 types; every column of its type's dtype, every value exact."""
    conn = [(f"a.y_{k}", f"b.u_{k}") for k in SHORT]
    system = System({"a": fmu, "b": fmu}, conn, allow_unconnected=[f"a.u_{k}" for k in SHORT])
    record = [f"b.y_{k}" for k in SHORT] + [f"a.l_{k}" for k in SHORT]
    r = Simulation(system, H, 1.0, record=record).run()
    n_rows = len(r)
    assert n_rows == 11
    assert r.names == ["b.y_f64", "a.l_f64"] and list(r.texts) == ["b.y_s", "a.l_s"]
    for name in record:
        row = types.BY_KIND[KIND[name.split("_")[1]]]
        column = r[name]
        if row.python is not str:
            assert np.asarray(column).dtype == np.dtype(row.dtype), name
    p = {short: start for short, _k, start, _u, _b in M.TYPES}
    u = {short: start for short, _k, _p, start, _b in M.TYPES}
    checked = 0
    for n in range(n_rows):
        for k in SHORT:
            a_y = _expected(n, p[k], u[k], k)
            assert _plain(r[f"b.y_{k}"][n]) == _expected(n, p[k], a_y, k), (n, k)
            assert _plain(r[f"a.l_{k}"][n]) == M.local(KIND[k], n), (n, k)
            checked += 2
    assert checked == 11 * 28
    assert r["b.y_u64"][1] == 0 and r["b.y_u64"][0] == 2 ** 64 - 2       # wrapped, exact
    assert int(r["b.y_i64"][3]) == 2 * (2 ** 53 + 1) + 6


def _plain(x):
    """A recorded value as a Python value (a numpy scalar's item)."""
    return x.item() if isinstance(x, np.generic) else x


def test_the_master_records_what_fmpy_records(fmu):
    import fmpy
    names = [f"y_{k}" for k in SHORT if k not in ("s", "bin")]
    ref = fmpy.simulate_fmu(str(fmu), output_interval=H, stop_time=1.0, output=names)
    r = Simulation(System({"x": fmu}, [], allow_unconnected=True), H, 1.0, record=[f"x.{n}" for n in names]).run()
    assert len(ref) == len(r) == 11
    for n in names:
        assert r[f"x.{n}"].dtype == ref[n].dtype and r[f"x.{n}"].tobytes() == ref[n].tobytes(), n
    structured = r.to_structured()
    assert [structured.dtype[f"x.{n}"] for n in names] == [ref.dtype[n] for n in names]


def test_the_master_sets_a_value_of_every_type(fmu):
    values = {"p_f64": -2.5, "p_f32": 0.1, "p_i8": -100, "p_u8": 0, "p_i16": 32767, "p_u16": 1, "p_i32": -2 ** 31,
              "p_u32": 0, "p_i64": -2 ** 63, "p_u64": 2 ** 64 - 1, "p_b": False, "p_s": "q", "p_bin": "0102",
              "p_e": "high", "u_bin": b"", "u_u64": 1, "u_f32": 0.25}
    system = System({"x": fmu}, [], parameters={"x": values}, allow_unconnected=True)
    typed = system.parameters["x"]
    assert typed["p_f32"] == float(np.float32(0.1)) and typed["p_bin"] == b"\x01\x02" and typed["p_e"] == 3
    assert type(typed["p_u64"]) is int and typed["p_u64"] == 2 ** 64 - 1
    r = Simulation(system, H, 0.2, record=[f"x.y_{k}" for k in SHORT]).run()
    p = {k: typed.get(f"p_{k}", start) for k, _kind, start, _u, _b in M.TYPES}
    u = {k: typed.get(f"u_{k}", start) for k, _kind, _p, start, _b in M.TYPES}
    for n in range(3):
        for k in SHORT:
            assert _plain(r[f"x.y_{k}"][n]) == _expected(n, p[k], u[k], k), (n, k)
    assert r["x.y_bin"][0] == b"\x01\x02" and r["x.y_u64"][0] == 0     # (2^64 - 1) + 1 wraps


@pytest.mark.parametrize("values, message", [
    ({"p_i8": -101}, "parameter x.p_i8 = -101 is outside the allowed range [-100, 120] (min/max of all_types3)"),
    ({"p_u16": 0}, "parameter x.p_u16 = 0 is outside the allowed range [1, 1000] (min/max of all_types3)"),
    ({"p_u8": 256}, "parameter x.p_u8 = 256 is outside the allowed range [0, 255] (UInt8 range of all_types3)"),
    ({"p_i64": 2 ** 63}, "parameter x.p_i64 = 9223372036854775808 is outside the allowed range "
                         "[-9223372036854775808, 9223372036854775807] (Int64 range of all_types3)"),
    ({"p_u64": -1}, "parameter x.p_u64 = -1 is outside the allowed range [0, 18446744073709551615] (UInt64 range "
                    "of all_types3)"),
    ({"p_i32": 2 ** 31}, "parameter x.p_i32 = 2147483648 is outside the allowed range [-2147483648, 2147483647] "
                         "(Integer range of all_types3)"),
    ({"p_f32": 1e39}, "parameter x.p_f32 = 1e+39 is outside the allowed range [-3.4028234663852886e+38, "
                      "3.4028234663852886e+38] (Float32 range of all_types3)"),
    ({"u_f32": math.nan}, "parameter x.u_f32 = nan is outside the allowed range [-3.4028234663852886e+38, "
                          "3.4028234663852886e+38] (Float32 range of all_types3)"),
    ({"p_f64": math.inf}, "parameter x.p_f64 = inf is outside the allowed range (-inf, +inf) (finite Real of "
                          "all_types3)"),
    ({"p_i16": 1.5}, "parameter x.p_i16: value 1.5 is not a valid Int16"),
    ({"p_bin": "zz"}, "parameter x.p_bin: value 'zz' is not a valid Binary"),
    ({"p_bin": 5}, "parameter x.p_bin: value 5 is not a valid Binary"),
    ({"p_f32": "1"}, "parameter x.p_f32: value '1' is not a valid Float32"),
    ({"y_u32": 1}, "parameter x.y_u32: causality 'output' cannot be set (only parameters and inputs)"),
])
def test_the_master_refuses_a_value_its_type_does_not_hold(fmu, values, message):
    with pytest.raises(ConfigurationError) as info:
        System({"x": fmu}, [], parameters={"x": values}, allow_unconnected=True)
    assert str(info.value) == message


def test_a_float32_goes_into_a_float64_and_integers_into_wider_ones(fmu):
    """The target's type holds every value of the source's exactly: allowed (a copy between the buffers)."""
    conn = [("a.y_f32", "b.u_f64"), ("a.y_i8", "b.u_i16"), ("a.y_u32", "b.u_i64")]
    system = System({"a": fmu, "b": fmu}, conn, allow_unconnected=True)
    r = Simulation(system, H, 0.5, record=["b.y_f64", "b.y_i16", "b.y_i64"]).run()
    p = {short: start for short, _k, start, _u, _b in M.TYPES}
    u = {short: start for short, _k, _p, start, _b in M.TYPES}
    for n in range(len(r)):
        a_f32 = M.output("float32", p["f32"], u["f32"], n)
        assert r["b.y_f64"][n] == M.output("real", p["f64"], a_f32, n)      # the float32 value, exactly
        assert r["b.y_i16"][n] == M.output("int16", p["i16"], M.output("int8", p["i8"], u["i8"], n), n)
        assert r["b.y_i64"][n] == M.output("int64", p["i64"], M.output("uint32", p["u32"], u["u32"], n), n)
    assert len(r) == 6 and r["b.y_i16"][1] == -32127       # a.y_i8 = 7 + 120 + 1 wraps to -128
    refused = 0
    for src, dst, why in [("a.y_f64", "b.u_f32", "a Float32 does not hold every Real value exactly"),
                          ("a.y_u64", "b.u_i64", "an Int64 does not hold every UInt64 value exactly"),
                          ("a.y_i16", "b.u_i8", "an Int8 does not hold every Int16 value exactly"),
                          ("a.y_e", "b.u_i64", "an output goes to an input of its own type, a Float32 to a "
                                               "Float64, an integer to a wider one"),
                          ("a.y_b", "b.u_u8", "an output goes to an input of its own type")]:
        with pytest.raises(ConfigurationError, match=re_escape(f"{src} -> {dst}: type mismatch (")) as info:
            System({"a": fmu, "b": fmu}, [(src, dst)], allow_unconnected=True)
        assert why in str(info.value)
        refused += 1
    assert refused == 5


def test_the_c_step_loop_transfers_the_numbers_and_leaves_binary_to_python(fmu):
    from fmikit.master.native_loop import NativeLoopUnavailable
    numbers = [k for k in SHORT if types.BY_KIND[KIND[k]].ordered or k == "b"]
    conn = [(f"a.y_{k}", f"b.u_{k}") for k in numbers]
    system = System({"a": fmu, "b": fmu}, conn, allow_unconnected=True)
    runs = {}
    for loop in (False, True):
        with Simulation(system, H, 1.0, record=["b.y_f64", "a.y_f64"], native_loop=loop) as sim:
            runs[loop] = sim.run(close=False)
            assert (sim._native_loop is not None) == loop
    assert runs[True].data.tobytes() == runs[False].data.tobytes() and len(runs[True]) == 11
    # a Binary connection: the Python loop (unasked), a clear refusal (asked)
    system = System({"a": fmu, "b": fmu}, conn + [("a.y_bin", "b.u_bin")], allow_unconnected=True)
    r = Simulation(system, H, 1.0, record=["b.y_f64", "a.y_f64"]).run()
    assert r.data.tobytes() == runs[False].data.tobytes()
    with pytest.raises(NativeLoopUnavailable, match="the C loop does not transfer FMI 3.0 Binary values"):
        Simulation(system, H, 1.0, record=["b.y_f64"], native_loop=True).run()


def test_the_csv_of_every_type_is_exact(fmu, tmp_path):
    system = System({"x": fmu}, [], parameters={"x": {"u_bin": b"\x00\x7f"}}, allow_unconnected=True)
    record = [f"x.y_{k}" for k in SHORT]
    r = Simulation(system, H, 0.3, record=record).run()
    path = r.to_csv(tmp_path / "all.csv")
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    assert header == ["time", "x.y_f64"] + [n for n in record if n not in ("x.y_f64", "x.y_s")] + ["x.y_s"]
    assert len(body) == 4
    cells = dict(zip(header, zip(*body)))
    assert cells["x.y_u64"] == ("18446744073709551615", "0", "1", "2")
    assert cells["x.y_i64"][0] == "9007199254740993"
    assert cells["x.y_bin"] == ("00ff10007f",) * 4 and cells["x.y_s"] == ("p:u",) * 4
    assert cells["x.y_b"] == ("1",) * 4
    assert [np.float32(float(x)) for x in cells["x.y_f32"]] == list(r["x.y_f32"])          # exact
    assert [float(x) for x in cells["x.y_f32"]] == [float(x) for x in r["x.y_f32"]]


def test_the_fmi3_description_of_every_type_validates(tmp_path):
    """The one writer gives the spec's every type (from the type table); fmpy's validator accepts it."""
    import zipfile
    import xml.etree.ElementTree as ET
    from fmpy.validation import validate_fmu
    from fmikit.modeldescription import write
    xml = write(M.SPEC, 3)
    with zipfile.ZipFile(tmp_path / "d.fmu", "w") as z:
        z.writestr("modelDescription.xml", xml)
    assert validate_fmu(str(tmp_path / "d.fmu")) == []
    elements = {v.get("name"): v for v in ET.fromstring(xml).find("ModelVariables")}
    for short, kind, p, _u, _b in M.TYPES:
        row = types.BY_KIND[kind]
        assert elements[f"p_{short}"].tag == row.fmi3
        start = elements[f"p_{short}"].find("Start")
        text = start.get("value") if start is not None else elements[f"p_{short}"].get("start")
        assert row.parse(text) == (row.rounded(p) if row.is_float else p), short
