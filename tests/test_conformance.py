"""The conformance suite (fmikit.conformance) over the six arm FMUs and the example FMUs at ``strict`` (the
project's own FMUs meet fmikit's house rules too), and its power to detect faulty FMUs
(tests/conformance_faulty.py), including one that crashes its host."""
import functools
import re

import pytest

import example_fmus
from conformance_expect import NOTHING_TO_CHECK, VACUOUS
from fmikit import conformance

ARM = ("RobotArmPlant", "ReferenceTrajectory", "ProposedANFTSMC", "ANFTSMC16", "FNTSMC17", "SFSMC21")
FMUS = ARM + example_fmus.NAMES
#: the checks that share one worker per FMU; the others run in a worker each
SHARED = tuple(c for c in conformance.CHECKS if c not in conformance.ISOLATED)


@pytest.fixture(scope="module")
def paths(fmus):
    return {**fmus, **example_fmus.build()}


@functools.lru_cache(maxsize=None)
def _results(path, foreign, group):
    return {r.check: r for r in conformance.run(path, list(group), foreign=foreign, level="strict")}


def _result(paths, name, check):
    foreign = paths[FMUS[(FMUS.index(name) + 1) % len(FMUS)]]
    group = SHARED if check in SHARED else (check,)
    return _results(str(paths[name]), str(foreign), group)


@pytest.mark.parametrize("check", conformance.CHECKS)
@pytest.mark.parametrize("name", FMUS)
def test_conformance(paths, name, check):
    r = _result(paths, name, check)[check]
    print(f"{name} {check}: {r.status} ({r.seconds:.2f} s): {r.message}")
    assert r.status == "pass", r.message
    # a check with nothing to check on this FMU passes only where the table says why (tests/conformance_expect.py)
    assert (VACUOUS in r.message) == ((check, name) in NOTHING_TO_CHECK), (r.message, NOTHING_TO_CHECK)


@pytest.mark.parametrize("name", FMUS)
def test_worker_exits_cleanly(paths, name):
    host = _result(paths, name, SHARED[0]).get("host-exit")
    assert host is None, host.message


def test_the_suite_reads_ports_bounds_and_dependencies_from_the_fmu(paths):
    lib = conformance.Library(paths["ProposedANFTSMC"])
    assert lib.inputs[:4] == ["q1", "q2", "dq1", "dq2"] and "tau1" in lib.outputs
    assert lib.depends["tau1"] == set(lib.inputs)                 # direct feedthrough from every input
    assert lib.depends["s1"] == {"q1", "dq1", "qd1", "dqd1"}
    assert lib.depends["eta_hat"] == {"q1", "q2", "dq1", "dq2"}
    assert [lib.depends[n] for n in ("phi0_hat", "phi1_hat", "phi2_hat")] == [set()] * 3   # estimates: state
    bounded = {v.name for v in lib.parameters if v.min is not None or v.max is not None}
    assert "nominal.m1" in bounded
    motor = conformance.Library(paths["DCMotor"])
    assert motor.inputs == ["voltage", "load_torque"] and motor.outputs == ["speed", "current"]
    assert {v.name: float(v.min) for v in motor.parameters}["R"] == 0.0


@pytest.fixture(scope="module")
def faulty(tmp_path_factory):
    from fmikit.builder import build_fmu
    out = tmp_path_factory.mktemp("faulty")
    return {ref: build_fmu(f"conformance_faulty:{ref}", out)
            for ref in ("UNCHECKED_PARAMETER", "CRASHES_ON_LARGE_INPUT", "IGNORES_RESTORED_STATE")}


def test_an_unchecked_parameter_fails_at_strict_only(faulty):
    """Accepting a NaN parameter breaks a house rule, not FMI 2.0: advice at standard, a failure at strict."""
    (r,) = conformance.run(faulty["UNCHECKED_PARAMETER"], ["parameter-bounds"])
    assert r.status == "pass" and r.failures == [], r
    assert any(rule == "invalid-values-refused" and "k = nan accepted" in text for rule, text in r.advice), r
    r = r.at("strict")
    assert r.status == "fail" and "k = nan" in r.message and "fmi2OK" in r.message, r


def test_a_crash_fails_its_check_and_the_suite_goes_on(faulty):
    results = conformance.run(faulty["CRASHES_ON_LARGE_INPUT"], ["non-finite-inputs", "extreme-inputs",
                                                                  "step-sizes", "fmu-state"], level="strict")
    by = {r.check: r for r in results}
    assert by["extreme-inputs"].status == "fail"
    assert "killed by signal 6" in by["extreme-inputs"].message, by["extreme-inputs"]
    assert [by[c].status for c in ("non-finite-inputs", "step-sizes", "fmu-state")] == ["pass"] * 3, results


def test_a_state_that_is_not_restored_fails(faulty):
    (r,) = conformance.run(faulty["IGNORES_RESTORED_STATE"], ["fmu-state"])
    assert r.status == "fail" and "after fmi2SetFMUstate" in r.message, r


def test_assert_conforms_lists_the_failures(faulty):
    conformance.assert_conforms(faulty["UNCHECKED_PARAMETER"], ["parameter-bounds", "step-sizes"])   # standard
    with pytest.raises(AssertionError, match="parameter-bounds: house rule invalid-values-refused: k = "):
        conformance.assert_conforms(faulty["UNCHECKED_PARAMETER"], ["parameter-bounds", "step-sizes"], level="strict")


def test_console_entry_exit_code(faulty, capsys):
    assert conformance.main([str(faulty["IGNORES_RESTORED_STATE"]), "--checks", "step-sizes"]) == 0
    assert conformance.main([str(faulty["IGNORES_RESTORED_STATE"]), "--checks", "fmu-state,step-sizes"]) == 1
    out = capsys.readouterr().out
    assert re.search(r"FAIL +fmu-state", out) and re.search(r"PASS +step-sizes", out), out
    assert "FAIL FMI 2.0 §2.1.8: " in out, out            # the failure names its clause
    unchecked = str(faulty["UNCHECKED_PARAMETER"])
    assert conformance.main([unchecked, "--checks", "parameter-bounds"]) == 0              # standard: advice
    assert "advice (house rule invalid-values-refused): k = nan accepted" in capsys.readouterr().out
    assert conformance.main([unchecked, "--checks", "parameter-bounds", "--level", "strict"]) == 1
    assert "FAIL house rule invalid-values-refused: k = nan accepted" in capsys.readouterr().out
