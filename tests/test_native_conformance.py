"""The toolkit's conformance suite (fmikit.conformance, every check) on each native FMU, and the arm's own
reliability tests (tests/test_reliability_arm.py) on the native FMUs.

Every check must pass at ``strict`` (fmikit's house rules too), ``state-machine`` included (the native
layer enforces FMI 2.0's state machine, as the Python FMUs do, tests/test_conformance.py), none may be
left unchecked, and each must check something but where tests/conformance_expect.py says why not.
"""
import pytest

from conformance_expect import assert_every_check_ran
from fmikit import conformance
from test_reliability_arm import *  # noqa: F401,F403

# these two read the Python FMUs' JSON state format; a native state is a byte copy of the instance,
# checked by its header (magic, GUID, size): fmikit.conformance's foreign-state check covers refusals
del test_integrator_estimates_and_time_are_in_the_state  # noqa: F821
del test_a_state_of_this_model_with_the_wrong_content_is_refused  # noqa: F821

MODELS = ("RobotArmPlant", "ReferenceTrajectory", "ProposedANFTSMC", "ANFTSMC16", "FNTSMC17", "SFSMC21")


@pytest.fixture(scope="module")
def fmus(native_fmus):
    """The native FMUs in place of the Python ones, for the imported tests too."""
    return native_fmus


@pytest.mark.parametrize("model", MODELS)
def test_conformance_suite_passes(native_fmus, model):
    foreign = native_fmus[MODELS[(MODELS.index(model) + 1) % len(MODELS)]]
    assert_every_check_ran(conformance.run(str(native_fmus[model]), foreign=str(foreign), level="strict"), model)
