"""Configuration checks of the generic master (fmikit.master): every error is a ConfigurationError."""
import math
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import pytest  # noqa: E402

from fmikit.master import ConfigurationError, Simulation, System
from master_fmus import master_fmus  # noqa: E402,F401 - session fixture


@pytest.fixture
def fmus(master_fmus):  # noqa: F811
    return master_fmus


LOOP = [("plant.x", "ctrl.y"), ("ctrl.u", "plant.u")]
ALLOW = ["plant.ival"]


def system(fmus, connections=LOOP, parameters=None, allow=ALLOW, plant=None, ctrl=None):
    return System({"plant": plant or fmus.integ, "ctrl": ctrl or fmus.ctrl}, connections, parameters,
                  allow_unconnected=allow)


def test_valid_system_and_levels(fmus):
    s = system(fmus)
    assert s.levels == {("plant", "x"): 0, ("ctrl", "u"): 1}
    assert s.dependencies[("plant", "x")] == []
    assert s.dependencies[("ctrl", "u")] == ["y"]          # FMI default: all inputs
    # tuple form is equivalent
    s2 = system(fmus, connections=[(("plant", "x"), ("ctrl", "y")), (("ctrl", "u"), ("plant", "u"))])
    assert s2.connections == s.connections


def test_configuration_error_is_value_error():
    assert issubclass(ConfigurationError, ValueError)


@pytest.mark.parametrize("conn, match", [
    (("nope.x", "ctrl.y"), "unknown instance 'nope'"),
    (("plant.nope", "ctrl.y"), "instance 'plant' has no variable 'nope'"),
    (("plant.x", "ctrl.nope"), "instance 'ctrl' has no variable 'nope'"),
    (("plant.u", "ctrl.y"), r"plant\.u -> ctrl\.y: source plant\.u has causality 'input', must be an output"),
    (("plant.x", "ctrl.k"), r"target ctrl\.k has causality 'parameter', must be an input"),
    (("plant.x", "ctrl.u"), r"target ctrl\.u has causality 'output'"),
    (("plant.count", "ctrl.y"), r"plant\.count -> ctrl\.y: type mismatch \(Integer -> Real\)"),
    (("plant.x", "plant.ival"), r"type mismatch \(Real -> Integer\)"),
    (("plantx", "ctrl.y"), "not of the form"),
])
def test_bad_connection(fmus, conn, match):
    with pytest.raises(ConfigurationError, match=match):
        system(fmus, connections=[conn, ("ctrl.u", "plant.u")], allow=True)


def test_a_connection_between_types_is_rejected(fmus):
    with pytest.raises(ConfigurationError, match=r"plant\.count -> ctrl\.y: type mismatch \(Integer -> Real\)"):
        system(fmus, connections=[("plant.count", "ctrl.y"), ("ctrl.u", "plant.u")], allow=True)


def test_unit_mismatch(fmus):
    with pytest.raises(ConfigurationError, match=r"plant\.x -> ctrl\.y: unit mismatch \('rad' -> 'm'\)"):
        system(fmus, plant=fmus.integ_rad, ctrl=fmus.ctrl_m)
    system(fmus, plant=fmus.integ_rad, ctrl=fmus.ctrl_rad)     # same unit: fine
    system(fmus, plant=fmus.integ_rad, ctrl=fmus.ctrl)         # one side without unit: accepted


def test_input_fed_twice(fmus):
    with pytest.raises(ConfigurationError, match=r"input ctrl\.y is fed twice \(also by plant\.x\)"):
        system(fmus, connections=LOOP + [("ctrl.u", "ctrl.y")])


def test_unconnected_inputs(fmus):
    with pytest.raises(ConfigurationError, match=r"unconnected inputs: plant\.ival"):
        system(fmus, allow=False)
    with pytest.raises(ConfigurationError, match=r"unconnected inputs: plant\.u, plant\.ival, ctrl\.y"):
        system(fmus, connections=[], allow=False)
    system(fmus, connections=[], allow=True)
    with pytest.raises(ConfigurationError, match="instance 'plant' has no variable 'nope'"):
        system(fmus, allow=["plant.nope"])


@pytest.mark.parametrize("params, match", [
    ({"plant.nope": 1.0}, r"parameter plant\.nope: instance 'plant' has no variable 'nope'"),
    ({"nope.k": 1.0}, "unknown instance 'nope'"),
    ({"plant.x": 1.0}, r"parameter plant\.x: causality 'output' cannot be set"),
    ({"plant.x0": "a"}, r"parameter plant\.x0: value 'a' is not a valid Real"),
    ({"plant.ival": 1.5}, "not a valid Integer"),
    ({"plant.flag": 2}, "not a valid Boolean"),
])
def test_bad_parameters(fmus, params, match):
    with pytest.raises(ConfigurationError, match=match):
        system(fmus, parameters=params)


def test_parameters_nested_and_typed(fmus):
    s = system(fmus, parameters={"plant": {"x0": 1, "ival": 2, "flag": True}, "ctrl.k": 3.0})
    assert s.parameters == {"plant": {"x0": 1.0, "ival": 2, "flag": True}, "ctrl": {"k": 3.0}}


def test_algebraic_loop(fmus):
    # the unpatched integrator declares no dependencies: FMI 2.0 default = x depends on u
    with pytest.raises(ConfigurationError, match=r"algebraic loop.*plant\.x.*ctrl\.u"):
        system(fmus, plant=fmus.integ_raw)


def test_missing_fmu_and_bad_instance_name(fmus, tmp_path):
    with pytest.raises(ConfigurationError, match="does not exist"):
        System({"a": tmp_path / "missing.fmu"})
    with pytest.raises(ConfigurationError, match="without '.'"):
        System({"a.b": fmus.ctrl}, allow_unconnected=True)


@pytest.mark.parametrize("kwargs, match", [
    (dict(step=0.3, stop_time=1.0), "is not an integer"),
    (dict(step=0.0, stop_time=1.0), "positive"),
    (dict(step=0.1, stop_time=0.0), "greater than start_time"),
    (dict(step=0.1, stop_time=math.inf), r"^start_time and stop_time must be finite numbers, got start_time=0\.0, "
                                         r"stop_time=inf$"),
    (dict(step=0.1, stop_time=1.0, start_time=math.nan), "must be finite numbers, got start_time=nan"),
    (dict(step=1e-300, stop_time=1.0), r"^the recorder cannot hold 1e\+300 rows of 2 columns \(1e\+300 steps of "
                                       r"1e-300 s, recorded every 1; Maximum allowed size exceeded\): a larger step "
                                       r"or record_every is needed$"),
    (dict(step=0.1, stop_time=1.0, ordering="gauss"), "ordering"),
    (dict(step=0.1, stop_time=1.0, record=["plant.nope"]), "no variable 'nope'"),
    (dict(step=0.1, stop_time=1.0, record=["plant.x", "plant.x"]), "listed twice"),
    (dict(step=0.1, stop_time=1.0, record_every=0), "record_every"),
])
def test_bad_experiment(fmus, kwargs, match):
    with pytest.raises(ConfigurationError, match=match):
        Simulation(system(fmus), **kwargs)


def test_step_division_tolerance(fmus):
    sim = Simulation(system(fmus), step=0.1, stop_time=0.7)     # 0.7/0.1 = 6.999999999999999
    assert sim.N == 7
    sim = Simulation(system(fmus), step=1e-3, stop_time=2.0, start_time=1.0)
    assert sim.N == 1000
