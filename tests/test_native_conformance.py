"""The FMU reliability suite (tests/test_reliability_*.py) run on the native FMUs.

The test functions are imported unchanged; the module-level ``fmus`` fixture below overrides the
session fixture of conftest.py, so each test (and its ``lib`` fixture) gets fmus/native/<id>.fmu.
Two tests read the Python FMUs' JSON state format (an implementation detail: a native state is a byte
copy of the instance); their native counterparts are below.
"""
import json

import pytest

from native_support import driver_messages_for_this_module, route_fmu_messages_to_the_driver  # noqa: F401
from reliability_driver import ERROR, OK, library
from test_reliability_inputs import *  # noqa: F401,F403
from test_reliability_lifecycle import *  # noqa: F401,F403
from test_reliability_state import *  # noqa: F401,F403

del test_adaptive_estimates_and_time_are_in_the_state  # noqa: F821
del test_state_of_another_model_or_garbage_is_refused_and_instance_unchanged  # noqa: F821


pytestmark = pytest.mark.usefixtures("driver_messages_for_this_module")


@pytest.fixture(scope="module")
def fmus(native_fmus):
    return native_fmus


def test_native_state_of_another_model_or_garbage_is_refused_and_instance_unchanged(fmus):
    plant, ctrl = library(fmus["RobotArmPlant"]), library(fmus["ProposedANFTSMC"])
    other = library(fmus["ANFTSMC16"])
    route_fmu_messages_to_the_driver()
    p, c, o = plant.instantiate("nx_plant"), ctrl.instantiate("nx_ctrl"), other.instantiate("nx_other")
    try:
        assert p.initialize() == OK and c.initialize() == OK and o.initialize() == OK
        st, sp = p.get_state()
        st, plant_bytes = p.serialize(sp)
        st, so = o.get_state()
        st, other_bytes = o.serialize(so)
        before = c.get(*ctrl.names("output"))[1]
        for blob in (plant_bytes, other_bytes, other_bytes[:100], b"not a state", b"",
                     json.dumps({"model": "ProposedANFTSMC", "values": [1.0]}).encode()):
            mark = len(ctrl.messages)
            st, s = c.deserialize(blob) if blob else (ERROR, None)
            assert st == ERROR, blob[:20]
            if blob:
                msgs = [m for s_, m in c.messages(mark) if s_ == ERROR]
                assert msgs and "fmi2DeSerializeFMUstate" in msgs[0], msgs
            assert c.get(*ctrl.names("output")) == (OK, before)
        # a live state handle of another model (same layer, other GUID): refused by fmi2SetFMUstate
        mark = len(ctrl.messages)
        assert c.set_state(so) == ERROR
        msgs = [m for s_, m in c.messages(mark) if s_ == ERROR]
        assert msgs and "belongs to 'ANFTSMC16'" in msgs[0] and "unchanged" in msgs[0], msgs
        assert c.get(*ctrl.names("output")) == (OK, before)
        assert c.step(0.0, 1e-3) == OK
        p.free_state(sp)
        o.free_state(so)
    finally:
        p.free()
        c.free()
        o.free()
