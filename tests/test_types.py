"""Every FMI 2.0 variable type through fmikit: an FMU with a parameter, input and output of each type,
a tunable parameter, a calculated parameter and exposed locals (tests/typed_fmu.py), checked by fmpy's
validator and the conformance suite, simulated by fmpy, and run in the master with every type connected
to its counterpart and recorded. Bounds: each violation (closed end, open end, NaN, infinity) is
fmi2Error with the one message format in the FMU and ConfigurationError in the master."""
import math
import sys
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from conformance_expect import assert_every_check_ran  # noqa: E402
from conftest import host_runtime  # noqa: E402
from fmikit.conformance import ERROR, OK, Library  # noqa: E402
from fmikit.master import ConfigurationError, Simulation, System  # noqa: E402
from fmikit.spec import BoundError, Enumeration, Input, Parameter, SpecError, out_of_range, range_text  # noqa: E402

H = 0.1
INPUTS_A = {"u": 1.5, "count_in": 3, "switch": True, "tag": "x", "gear_in": 2}


@pytest.fixture(scope="module")
def typed_fmu(tmp_path_factory):
    from fmikit.builder import build_fmu
    return build_fmu("typed_fmu:SPEC", tmp_path_factory.mktemp("typed"), runtime=host_runtime())


@pytest.fixture(scope="module")
def lib(typed_fmu):
    return Library(typed_fmu)


def test_the_model_description_has_each_type_with_the_fmi_table_attributes(typed_fmu):
    from fmpy import read_model_description
    from fmpy.validation import validate_fmu
    assert validate_fmu(str(typed_fmu)) == []
    md = read_model_description(str(typed_fmu))
    v = {x.name: x for x in md.modelVariables}
    expected = {   # name: (type, causality, variability, initial)
        "x_start": ("Real", "parameter", "fixed", "exact"), "rate": ("Real", "parameter", "tunable", "exact"),
        "n_max": ("Integer", "parameter", "fixed", "exact"), "enabled": ("Boolean", "parameter", "fixed", "exact"),
        "label": ("String", "parameter", "fixed", "exact"), "gear": ("Enumeration", "parameter", "fixed", "exact"),
        "doubled_rate": ("Real", "calculatedParameter", "tunable", "calculated"),
        "u": ("Real", "input", "continuous", None), "count_in": ("Integer", "input", "discrete", None),
        "switch": ("Boolean", "input", "discrete", None), "tag": ("String", "input", "discrete", None),
        "gear_in": ("Enumeration", "input", "discrete", None),
        "y": ("Real", "output", "continuous", "calculated"), "count_out": ("Integer", "output", "discrete", "calculated"),
        "switch_out": ("Boolean", "output", "discrete", "calculated"),
        "tag_out": ("String", "output", "discrete", "calculated"),
        "gear_out": ("Enumeration", "output", "discrete", "calculated"),
        "steps": ("Integer", "local", "discrete", "calculated"), "dx": ("Real", "local", "continuous", "calculated"),
    }
    assert set(v) == set(expected)
    import zipfile
    import xml.etree.ElementTree as ET
    with zipfile.ZipFile(typed_fmu) as z:
        written = {sv.get("name"): sv for sv in ET.fromstring(z.read("modelDescription.xml")).iter("ScalarVariable")}
    for name, (typ, causality, variability, initial) in expected.items():
        got = (v[name].type, v[name].causality, v[name].variability)
        assert got == (typ, causality, variability), name
        # as written (a parameter's initial is FMI 2.0's default, exact; an input has none)
        assert written[name].get("initial", "exact" if causality == "parameter" else None) == initial, name
    assert [(i.name, int(i.value)) for i in v["gear"].declaredType.items] == [("park", 1), ("reverse", 2), ("drive", 3)]
    assert v["gear"].start == "3" and v["n_max"].min == "1" and v["n_max"].max == "100"
    assert {u.variable.name for u in md.initialUnknowns} == {
        "y", "count_out", "switch_out", "tag_out", "gear_out", "doubled_rate"}


def test_the_conformance_suite_passes(typed_fmu):
    from fmikit.conformance import run
    assert_every_check_ran(run(typed_fmu, jobs=1, level="strict"), "TypedModel")


def test_fmikit_check_passes(typed_fmu):
    from fmikit.check import check_fmu
    report = check_fmu(typed_fmu, level="strict")
    assert report.ok, report.text()


def test_fmikit_check_reads_the_open_ends(typed_fmu):
    import zipfile
    from fmpy import read_model_description
    from fmikit.check import parameter_bounds
    from fmikit.modeldescription import open_bounds_of
    md = read_model_description(str(typed_fmu))
    ends = open_bounds_of(zipfile.ZipFile(typed_fmu).read("modelDescription.xml"))
    assert ends == {"rate": (True, False)}
    assert parameter_bounds(md, ends)[0]
    next(v for v in md.modelVariables if v.name == "rate").start = "0.0"     # on the open end
    assert parameter_bounds(md, ends) == (False, "start value: " + out_of_range("rate", 0.0, "1/s", "(0.0, 10.0]"))


def test_fmpy_simulates_every_type(typed_fmu):
    import fmpy
    r = fmpy.simulate_fmu(str(typed_fmu), start_values={**INPUTS_A, "rate": 2.0}, output_interval=H,
                          stop_time=1.0, output=["y", "count_out", "switch_out", "gear_out", "steps", "dx",
                                                 "doubled_rate"])
    n = len(r)
    assert n == 11
    # y = x = rate * u * t exactly per step; count_out = count_in + steps
    assert r["y"][-1] == pytest.approx(2.0 * 1.5 * 1.0, rel=1e-12)
    assert list(r["steps"]) == list(range(n)) and list(r["count_out"]) == [3 + k for k in range(n)]
    assert all(r["switch_out"]) and set(r["gear_out"]) == {2}
    assert set(r["dx"]) == {3.0} and set(r["doubled_rate"]) == {4.0}


def test_the_master_connects_and_records_every_type(typed_fmu):
    conn = [("a.y", "b.u"), ("a.count_out", "b.count_in"), ("a.switch_out", "b.switch"),
            ("a.tag_out", "b.tag"), ("a.gear_out", "b.gear_in")]
    system = System({"a": typed_fmu, "b": typed_fmu}, conn,
                    parameters={"a": {**INPUTS_A, "label": "A"}, "b": {"label": "B", "enabled": False}},
                    allow_unconnected=[f"a.{k}" for k in INPUTS_A])
    record = ["b.y", "b.count_out", "b.switch_out", "b.tag_out", "b.gear_out", "b.steps", "b.count_in", "b.tag",
              "a.switch_out", "b.switch"]
    r = Simulation(system, H, 1.0, record=record).run()
    # the Real columns, then the others of their own dtypes (an Integer int32, an Enumeration int64), texts
    assert r.names == ["b.y"]
    assert {n: c.dtype.str for n, c in r.columns.items()} == {
        "b.count_out": "<i4", "b.switch_out": "|b1", "b.gear_out": "<i8", "b.steps": "<i4", "b.count_in": "<i4",
        "a.switch_out": "|b1", "b.switch": "|b1"}
    assert list(r.texts) == ["b.tag_out", "b.tag"]
    n = len(r)
    assert n == 11
    # a's outputs after its n-th step reach b at point n: count_in = 3 + n, count_out = count_in + n
    assert list(r["b.count_in"]) == [3 + k for k in range(n)]
    assert list(r["b.count_out"]) == [3 + 2 * k for k in range(n)]
    assert list(r["b.steps"]) == list(range(n))
    assert set(r["a.switch_out"]) == {True} and set(r["b.switch"]) == {True} and set(r["b.switch_out"]) == {False}
    assert set(r["b.gear_out"]) == {2}
    assert r["b.tag"] == ["A:x"] * n and r["b.tag_out"] == ["B:A:x"] * n
    # b integrates a.y = 1.5 t (held over each step): x_b(n h) = h^2 * 1.5 * sum_{k<n} k
    assert list(r["b.y"]) == pytest.approx([H * H * 1.5 * k * (k - 1) / 2 for k in range(n)], rel=1e-12, abs=1e-15)


def test_the_master_takes_an_enumeration_item_by_name(typed_fmu):
    system = System({"b": typed_fmu}, [], parameters={"b": {"gear": "reverse", "gear_in": "park"}},
                    allow_unconnected=True)
    assert system.parameters == {"b": {"gear": 2, "gear_in": 1}}


def test_an_ssp_of_every_type_validates_and_runs(typed_fmu, tmp_path):
    from fmikit.ssp import export_ssp, run_ssp, validate_ssd
    conn = [("a.y", "b.u"), ("a.count_out", "b.count_in"), ("a.switch_out", "b.switch"), ("a.tag_out", "b.tag"),
            ("a.gear_out", "b.gear_in")]
    path = export_ssp(tmp_path / "typed.ssp", {"a": typed_fmu, "b": typed_fmu}, conn,
                      parameters={"a.label": "A", "b.gear": 2, "b.n_max": 9, "b.enabled": False}, stop_time=1.0)
    assert validate_ssd(path) == []
    r = run_ssp(path, H, 1.0, record=["b.count_out", "b.switch_out", "b.tag_out", "b.gear_out"],
                allow_unconnected=True)
    n = len(r)
    # a's inputs at their start values: count_in 0, switch false, tag "a", gear_in park (1)
    assert list(r["b.count_out"]) == [2 * k for k in range(n)]
    assert set(r["b.switch_out"]) == {0.0} and set(r["b.gear_out"]) == {1.0}
    assert r["b.tag_out"] == ["typed:A:a"] * n


def _initialized(lib, **values):
    inst = lib.instantiate("typed")
    assert inst is not None
    mark = inst.mark()
    st = inst.initialize(values or None)
    return inst, st, inst.messages(mark, ERROR)


@pytest.mark.parametrize("name, value, allowed", [
    ("rate", 0.0, "(0.0, 10.0]"),             # the open end
    ("rate", 10.5, "(0.0, 10.0]"),            # the closed end
    ("rate", math.nan, "(0.0, 10.0]"),
    ("rate", math.inf, "(0.0, 10.0]"),
    ("x_start", -math.inf, "[-10.0, 10.0]"),
    ("n_max", 0, "[1, 100]"),
    ("n_max", 101, "[1, 100]"),
])
def test_a_parameter_outside_its_bounds_is_fmi2error_with_the_one_message(lib, name, value, allowed):
    inst, st, errors = _initialized(lib, **{name: value})
    try:
        assert st == ERROR
        unit = {"rate": "1/s", "x_start": "m"}.get(name, "1")
        typed = float(value) if name != "n_max" else value
        assert errors and errors[0].endswith(f"fmi2ExitInitializationMode: {out_of_range(name, typed, unit, allowed)}")
        assert inst.step(0.0, H) == ERROR
    finally:
        inst.free()


@pytest.mark.parametrize("name, value, allowed", [
    ("u", 100.5, "[-100.0, 100.0]"), ("u", math.nan, "[-100.0, 100.0]"), ("u", -math.inf, "[-100.0, 100.0]"),
    ("count_in", -1, "[0, 1000]"), ("count_in", 1001, "[0, 1000]"),
])
def test_an_input_outside_its_bounds_is_refused_and_the_previous_value_kept(lib, name, value, allowed):
    inst, st, _ = _initialized(lib)
    try:
        assert st == OK
        st, before = inst.get(name)
        mark = inst.mark()
        assert inst.set(**{name: value}) == ERROR
        unit = "m" if name == "u" else "1"
        msg = inst.messages(mark, ERROR)
        assert msg and msg[0].endswith(f"input {out_of_range(name, value, unit, allowed)}; the previous value "
                                       f"{before[0]!r} is kept")
        assert inst.get(name) == (OK, before)
        assert inst.step(0.0, H) == OK
    finally:
        inst.free()


def test_a_tunable_parameter_changes_between_steps_and_the_model_is_told(lib):
    inst, st, _ = _initialized(lib, u=1.0)
    try:
        assert st == OK
        assert inst.step(0.0, H) == OK                              # x = 0.1 (rate 1)
        assert inst.set(rate=3.0) == OK
        assert inst.get("doubled_rate") == (OK, [6.0])               # recalculated
        assert inst.step(H, H) == OK                                # x = 0.1 + 0.3
        assert inst.get("y")[1][0] == pytest.approx(0.4, rel=1e-15)
        mark = inst.mark()
        assert inst.set(rate=0.0) == ERROR                          # the open end, also between steps
        assert inst.messages(mark, ERROR)[0].endswith(
            "parameter " + out_of_range("rate", 0.0, "1/s", "(0.0, 10.0]") + "; the previous value 3.0 is kept")
        assert inst.set(x_start=1.0) == ERROR                       # fixed: refused after initialization
        assert inst.get("rate") == (OK, [3.0])
    finally:
        inst.free()


def test_a_tunable_parameter_changes_after_a_restored_state_of_a_model_without_state(tmp_path):
    """A model without get_state is made anew from the restored values when next needed; a tunable
    parameter set before that reaches the new model (it was refused: "the model has no set_parameter")."""
    from fmikit.builder import build_fmu
    inst = Library(build_fmu("typed_fmu:STATELESS", tmp_path, runtime=host_runtime())).instantiate("rate")
    try:
        assert inst.initialize({"rate": 2.0}) == OK and inst.set(u=1.5) == OK and inst.step(0.0, H) == OK
        st, saved = inst.get_state()
        assert st == OK and inst.step(H, H) == OK and inst.set_state(saved) == OK
        mark = inst.mark()
        assert inst.set(rate=3.0) == OK, inst.messages(mark)
        assert inst.get("y", "rate") == (OK, [4.5, 3.0])
        inst.free_state(saved)
    finally:
        inst.free()


def test_a_call_of_the_wrong_type_is_an_error(lib):
    inst, st, _ = _initialized(lib)
    try:
        for name in ("count_out", "switch_out", "tag_out", "gear_out", "label"):
            mark = inst.mark()
            st, _ = inst.get_vr([lib.vr[name]], "Real")
            assert st == ERROR and f"variable {name}" in inst.messages(mark, ERROR)[0]
        assert inst.set_vr([lib.vr["count_in"]], [1.0], "Real") == ERROR
        assert inst.set_vr([lib.vr["u"]], [1], "Integer") == ERROR
        assert inst.set_vr([lib.vr["gear_in"]], [7], "Integer") == ERROR     # not an item of Gear
        assert inst.get("count_out", "tag_out", "switch_out", "gear_out") == (OK, [0, "typed:a", False, 1])
    finally:
        inst.free()


@pytest.mark.parametrize("values, message", [
    ({"rate": 0.0}, "parameter b.rate = 0.0 1/s is outside the allowed range (0.0, 10.0] (min/max of TypedModel)"),
    ({"rate": 11.0}, "parameter b.rate = 11.0 1/s is outside the allowed range (0.0, 10.0] (min/max of TypedModel)"),
    ({"rate": math.nan}, "parameter b.rate = nan 1/s is outside the allowed range (0.0, 10.0] (min/max of TypedModel)"),
    ({"u": math.inf}, "parameter b.u = inf m is outside the allowed range [-100.0, 100.0] (min/max of TypedModel)"),
    ({"n_max": 0}, "parameter b.n_max = 0 is outside the allowed range [1, 100] (min/max of TypedModel)"),
    ({"gear": 4}, "parameter b.gear = 4 is not an item of Gear (park=1, reverse=2, drive=3) of TypedModel"),
    ({"gear": "neutral"}, "parameter b.gear: value 'neutral' is not a valid Enumeration"),
])
def test_the_master_refuses_a_bound_violation_before_anything_runs(typed_fmu, values, message):
    with pytest.raises(ConfigurationError) as info:
        System({"b": typed_fmu}, [], parameters={"b": values}, allow_unconnected=True)
    assert str(info.value) == message


# --- the spec alone (no FMU) ---------------------------------------------------------------------------

def test_one_range_formatter_for_every_kind():
    assert range_text(0.0, None, True) == "(0.0, +inf)"
    assert range_text(None, 2, False, True, kind="integer") == "(-inf, 2)"
    assert range_text(kind="bool") == "true or false"
    p = Parameter("k", 1.0, "N/m", min=0.0, max=4.0, min_open=True)
    for bad in (0.0, 4.5, math.nan, math.inf, -math.inf):
        with pytest.raises(BoundError) as info:
            p.check(bad)
        assert str(info.value) == f"k = {bad!r} N/m is outside the allowed range (0.0, 4.0]"
    assert p.check(4.0) == 4.0 and p.check(1e-300) == 1e-300


def test_a_spec_that_contradicts_itself_is_refused():
    gear = Enumeration("G", ["a", "b"])
    with pytest.raises(SpecError, match="start"):
        Parameter("k", 0.0, min=0.0, min_open=True)
    with pytest.raises(SpecError, match="start"):
        Input("g", kind="enumeration", enumeration=gear, start=5)
    with pytest.raises(SpecError, match="no min/max"):
        Parameter("s", "x", kind="string", min=0)
    with pytest.raises(SpecError, match="needs enumeration"):
        Parameter("g", 1, kind="enumeration")


def test_the_native_variable_table_takes_the_open_ends_from_the_spec():
    from fmikit.modeldescription import write
    from fmikit.native.model_header import variable_table_header
    from fmikit.spec import FmuSpec, Output
    spec = FmuSpec("OpenEnds", model=dict, outputs=[Output("y")],
                   parameters=[Parameter("m", 1.0, "kg", "mass", min=0.0, min_open=True),
                               Parameter("r", 1.5, "1", "exponent", min=1.0, max=2.0, min_open=True, max_open=True),
                               Parameter("c", 0.0, "1", "closed", min=0.0, max=1.0)])
    rows = {line.split(",")[0].strip(' {"'): line for line in variable_table_header(write(spec, 2)).splitlines()
            if line.startswith("    {")}
    # open flags, unit suffix and range text as the one formatter writes them
    assert '1, 0, " kg", "(0.0, +inf)",' in rows["m"]
    assert '1, 1, "", "(1.0, 2.0)",' in rows["r"]
    assert '0, 0, "", "[0.0, 1.0]",' in rows["c"]
