"""The conformance suite (fmikit.conformance, every check) on the FMI 3.0 builds (``--fmi 3``) of the arm's
six FMUs, the DC motor pair (examples/dc_motor) and the README's room and thermostat, Python
(fmi3_python.c) and native (native/cs/fmi3_cs.c): every check passes and checks something (but where
tests/conformance_expect.py says why not), ``state-machine`` checks FMI 3.0's co-simulation state
machine. Faulty FMI 3.0 FMUs (tests/conformance_faulty.py) fail their checks, in FMI 3.0's terms.

The default run checks every FMU with small counts (QUICK_COUNTS: lifecycles and random examples); -m slow
repeats it with the suite's own counts (300 lifecycles, 40 random examples).
"""
import pytest

from conformance_expect import assert_every_check_ran
from conftest import host_runtime
from cosim.fmu_specs import SPECS
from fmikit import conformance
from fmikit.builder import build_fmu
from test_fmi3_python import Builds

KINDS = ("python", "native")
#: each FMU's foreign-state partner, built with it (an FMU of the same kind and group)
PARTNER = {**{n: "RobotArmPlant" for n in SPECS}, "RobotArmPlant": "ProposedANFTSMC",
           "DCMotor": "PISpeedController", "PISpeedController": "DCMotor",
           "Room": "Thermostat", "Thermostat": "Room"}
MODELS = list(PARTNER)
#: the default run's counts: lifecycles after the warm-up, random examples
QUICK_COUNTS = {"cycles": 20, "examples": 8}


class Fmi3Builds(Builds):
    """The FMI 3.0 FMU of each (kind, model), built when first asked for, as users build them:
    ``cosim.build`` for the arm (the suite's native ones), ``python -m fmikit.build ... --fmi 3`` for the
    others."""

    def __init__(self, root, native):
        super().__init__(root, native, fmi=(3,))

    def __getitem__(self, key):
        (path,) = super().__getitem__(key)
        return path


@pytest.fixture(scope="session")
def fmi3_builds(tmp_path_factory, native_fmus, native3_fmus):
    return Fmi3Builds(tmp_path_factory.mktemp("fmi3_conformance"), {2: native_fmus, 3: native3_fmus})


def _every_check_passes(fmi3_builds, kind, name, **counts):
    fmu, foreign = fmi3_builds[kind, name], fmi3_builds[kind, PARTNER[name]]
    assert conformance.Library(fmu).md.fmiVersion == "3.0"
    results = conformance.run(str(fmu), foreign=str(foreign), level="strict", **counts)
    for r in results:
        print(f"{kind} {name} {r.check}: {r.status} ({r.seconds:.2f} s): {r.message}")
    assert_every_check_ran(results, name)
    # the results speak FMI 3.0: the messages are made in its words (no FMI 2.0 text is rewritten)
    by = {r.check: r.message for r in results}
    assert "fmi3Error" in by["parameter-bounds"] and "fmi2" not in " ".join(by.values()), by
    return by


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("name", MODELS)
def test_every_check_passes_on_the_fmi3_build(fmi3_builds, kind, name):
    by = _every_check_passes(fmi3_builds, kind, name, **QUICK_COUNTS)
    assert f"{QUICK_COUNTS['examples']} random examples" in by["random"], by["random"]


@pytest.mark.slow
@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("name", MODELS)
def test_every_check_passes_on_the_fmi3_build_with_the_suites_counts(fmi3_builds, kind, name):
    _every_check_passes(fmi3_builds, kind, name)


# ------------------------------------------------------------------------------------------------
# the suite fails faulty FMI 3.0 FMUs

@pytest.fixture(scope="module")
def faulty3(tmp_path_factory):
    out = tmp_path_factory.mktemp("faulty3")
    return {ref: build_fmu(f"conformance_faulty:{ref}", out, runtime=host_runtime(3), fmi_version=3)
            for ref in ("UNCHECKED_PARAMETER", "IGNORES_RESTORED_STATE")}


def test_an_unchecked_parameter_of_an_fmi3_fmu_fails_at_strict(faulty3):
    (r,) = conformance.run(faulty3["UNCHECKED_PARAMETER"], ["parameter-bounds"], level="strict")
    assert r.status == "fail" and "k = nan" in r.message and "fmi3OK" in r.message, r
    assert r.at("standard").status == "pass", r             # FMI 3.0 requires no refusal of a NaN parameter


def test_an_fmi3_fmu_that_ignores_a_restored_state_fails(faulty3):
    by = {r.check: r for r in conformance.run(faulty3["IGNORES_RESTORED_STATE"], ["fmu-state", "step-sizes"])}
    assert by["fmu-state"].failures[0][0] == "FMI 3.0 §2.2.6.3", by
    assert by["fmu-state"].status == "fail" and "after fmi3SetFMUState" in by["fmu-state"].message, by
    assert by["step-sizes"].status == "pass", by


def test_the_suite_never_promises_not_to_restore_an_earlier_state(fmi3_builds):
    """fmi3DoStep's noSetFMUStatePriorToCurrentPoint = fmi3True promises that fmi3SetFMUState is no longer
    called for a time before currentCommunicationPoint (FMI 3.0, fmi3DoStep; fmi2DoStep's likewise), and
    the fmu-state check restores states taken earlier: every step of the suite passes false."""
    from fmikit import binding
    lib = conformance.Library(fmi3_builds["native", "RobotArmPlant"])
    do_step, flags = binding.Instance3.do_step, []

    def recording(self, time, step, no_prior_state=True):
        flags.append(bool(no_prior_state))
        return do_step(self, time, step, no_prior_state)

    binding.Instance3.do_step = recording
    try:
        assert "bit-identical" in conformance.check_fmu_state(lib, {})
    finally:
        binding.Instance3.do_step = do_step
    assert len(flags) > 50 and not any(flags), flags
    assert lib.findings.failures == [] and lib.findings.advice == []
