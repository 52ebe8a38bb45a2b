"""The master's parameter model {inst: {name: value}}: checks before anything runs, per-run overrides,
reuse of one System for many Simulations (extraction once per process)."""
import math
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import fmpy  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from fmikit.master import ConfigurationError, Simulation, System, parse_assignment, release_extractions  # noqa: E402
from fmikit.master import parameters as P  # noqa: E402
from master_fmus import master_fmus  # noqa: E402,F401 - session fixture

H, X0 = 0.1, 1.0
LOOP = [("plant.x", "ctrl.y"), ("ctrl.u", "plant.u")]


@pytest.fixture
def fmus(master_fmus):  # noqa: F811
    return master_fmus


def bounded(fmus, parameters=None):
    return System({"plant": fmus.integ_bounded, "ctrl": fmus.ctrl_bounded}, LOOP, parameters,
                  allow_unconnected=["plant.ival"])


def closed_form(k, r, n, x0=X0):
    """Dependencies ordering: x_{n+1} = x_n + h k (r - x_n)."""
    return r + (x0 - r) * (1 - H * k) ** np.arange(n + 1)


def test_bounds_are_inclusive(fmus):
    s = bounded(fmus, {"ctrl": {"k": 0.5, "r": -1.0}, "plant": {"ival": 3, "x0": 10.0}})
    assert s.parameters == {"ctrl": {"k": 0.5, "r": -1.0}, "plant": {"ival": 3, "x0": 10.0}}
    bounded(fmus, {"ctrl": {"k": 4.0}, "plant": {"ival": 0}})


@pytest.mark.parametrize("params, message", [
    ({"ctrl": {"k": 4.000001}}, "parameter ctrl.k = 4.000001 is outside the allowed range [0.5, 4.0] (min/max of MasterTestController)"),
    ({"ctrl": {"k": 0.25}}, "parameter ctrl.k = 0.25 is outside the allowed range [0.5, 4.0] (min/max of MasterTestController)"),
    ({"ctrl": {"r": -2}}, "parameter ctrl.r = -2.0 is outside the allowed range [-1.0, +inf) (min of MasterTestController)"),
    ({"plant": {"x0": 11}}, "parameter plant.x0 = 11.0 is outside the allowed range (-inf, 10.0] (max of MasterTestIntegrator)"),
    ({"plant": {"ival": 4}}, "parameter plant.ival = 4 is outside the allowed range [0, 3] (min/max of MasterTestIntegrator)"),
    ({"plant": {"ival": -1}}, "parameter plant.ival = -1 is outside the allowed range [0, 3] (min/max of MasterTestIntegrator)"),
    ({"ctrl": {"k": math.nan}}, "parameter ctrl.k = nan is outside the allowed range [0.5, 4.0] (min/max of MasterTestController)"),
    ({"ctrl": {"k": -math.inf}}, "parameter ctrl.k = -inf is outside the allowed range [0.5, 4.0] (min/max of MasterTestController)"),
    ({"ctrl": {"k": True}}, "parameter ctrl.k: value True is not a valid Real"),
    ({"ctrl": {"u": 1.0}}, "parameter ctrl.u: causality 'output' cannot be set (only parameters and inputs)"),
    ({"ctrl.k": "2"}, "parameter ctrl.k: value '2' is not a valid Real"),
])
def test_one_line_error_naming_instance_variable_value_and_range(fmus, params, message):
    with pytest.raises(ConfigurationError) as info:
        bounded(fmus, params)
    assert str(info.value) == message


def test_simulation_override_is_checked_before_anything_runs(fmus, monkeypatch):
    system = bounded(fmus, {"ctrl": {"k": 2.0, "r": 3.0}})
    import fmikit.master.execution as execution

    def no_instances(*args, **kwargs):
        raise AssertionError("an FMU was instantiated")

    monkeypatch.setattr(execution, "Instance", no_instances)
    with pytest.raises(ConfigurationError, match=r"^parameter ctrl\.k = 5\.0 is outside the allowed range \[0\.5, 4\.0\]"):
        Simulation(system, H, 1.0, parameters={"ctrl": {"k": 5.0}})
    with pytest.raises(ConfigurationError, match="instance 'ctrl' has no variable 'kk'"):
        Simulation(system, H, 1.0, parameters={"ctrl": {"kk": 1.0}})


def test_override_applies_to_its_run_only(fmus):
    system = bounded(fmus, {"ctrl": {"k": 2.0, "r": 3.0}, "plant": {"x0": X0}})
    base = Simulation(system, H, 1.0, record=["plant.x"]).run()
    sim = Simulation(system, H, 1.0, record=["plant.x"], parameters={"ctrl": {"k": 1.0}, "plant": {"x0": 0.5}})
    assert sim.parameters == {"ctrl": {"k": 1.0, "r": 3.0}, "plant": {"x0": 0.5}}
    over = sim.run()
    again = Simulation(system, H, 1.0, record=["plant.x"]).run()
    np.testing.assert_allclose(base["plant.x"], closed_form(2.0, 3.0, 10), rtol=0, atol=1e-12)
    np.testing.assert_allclose(over["plant.x"], closed_form(1.0, 3.0, 10, x0=0.5), rtol=0, atol=1e-12)
    np.testing.assert_array_equal(again.data, base.data)
    assert system.parameters == {"ctrl": {"k": 2.0, "r": 3.0}, "plant": {"x0": X0}}
    # the same values given to a fresh System give the same bits
    fresh = Simulation(bounded(fmus, {"ctrl": {"k": 1.0, "r": 3.0}, "plant": {"x0": 0.5}}), H, 1.0,
                       record=["plant.x"]).run()
    np.testing.assert_array_equal(fresh.data, over.data)


def test_one_system_many_simulations_extracts_once(fmus, monkeypatch):
    system = bounded(fmus, {"ctrl": {"r": 3.0}, "plant": {"x0": X0}})
    release_extractions()
    calls = []
    real_extract = fmpy.extract

    def counting_extract(filename, *args, **kwargs):
        calls.append(Path(filename).name)
        return real_extract(filename, *args, **kwargs)

    monkeypatch.setattr(fmpy, "extract", counting_extract)
    finals, folders = [], set()
    for k in (0.5, 1.0, 2.0, 4.0):
        with Simulation(system, H, 0.5, record=["plant.x"], parameters={"ctrl": {"k": k}}) as sim:
            finals.append(sim.run(close=False)["plant.x"][-1])
            folders.update(sim.extract_dirs)
    assert sorted(calls) == ["ControllerBounded.fmu", "IntegratorBounded.fmu"]
    assert len(folders) == 2
    np.testing.assert_allclose(finals, [closed_form(k, 3.0, 5)[-1] for k in (0.5, 1.0, 2.0, 4.0)], rtol=0, atol=1e-12)
    # two live Simulations of one System share the extraction and run independently
    a = Simulation(system, H, 0.5, record=["plant.x"], parameters={"ctrl": {"k": 1.0}})
    b = Simulation(system, H, 0.5, record=["plant.x"], parameters={"ctrl": {"k": 2.0}})
    a.advance(2), b.advance(5), a.advance()
    np.testing.assert_allclose(a.result["plant.x"], closed_form(1.0, 3.0, 5), rtol=0, atol=1e-12)
    np.testing.assert_allclose(b.result["plant.x"], closed_form(2.0, 3.0, 5), rtol=0, atol=1e-12)
    assert a.extract_dirs == b.extract_dirs
    a.close(), b.close()
    assert len(calls) == 2


def test_normalize_and_merge():
    assert P.normalize({"a.x": 1, "b": {"y": 2, "n.m": 3}, "a.p.q": 4}) == {"a": {"x": 1, "p.q": 4},
                                                                          "b": {"y": 2, "n.m": 3}}
    with pytest.raises(ConfigurationError, match="'ax' is not of the form 'instance.variable'"):
        P.normalize({"ax": 1})
    assert P.merge({"a": {"x": 1}}, {"a": {"y": 2}, "b": {"z": 3}}) == {"a": {"x": 1, "y": 2}, "b": {"z": 3}}


@pytest.mark.parametrize("text, expected", [
    ("plant.m1=0.6", ("plant", "m1", 0.6)),
    ("controller.nominal.m2 = 1.5", ("controller", "nominal.m2", 1.5)),
    ("plant.disturbance_on=False", ("plant", "disturbance_on", False)),
    ("plant.n=3", ("plant", "n", 3)),
    ("controller.k=1e5", ("controller", "k", 1e5)),
    ("b.gear='drive'", ("b", "gear", "drive")),
    ('b.label="1.5"', ("b", "label", "1.5")),
])
def test_parse_assignment(text, expected):
    got = parse_assignment(text)
    assert got == expected and type(got[2]) is type(expected[2])


@pytest.mark.parametrize("text, match", [
    ("m1=0.6", "not of the form INST.NAME=VALUE"),
    ("plant.m1", "not of the form INST.NAME=VALUE"),
    (".m1=1", "not of the form INST.NAME=VALUE"),
    ("plant.m1=abc", "value 'abc' is not a number, true/false or a quoted text"),
    ("plant.m1='abc", "value \"'abc\" is not a number"),
])
def test_parse_assignment_errors(text, match):
    with pytest.raises(ValueError, match=match):
        parse_assignment(text)
