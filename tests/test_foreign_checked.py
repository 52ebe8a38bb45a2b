"""fmikit.check and fmikit.conformance judge the foreign-style corpus (tests/foreign_fmus/) as the standard
says: every FMU that meets FMI 2.0 / 3.0 passes at ``standard`` with the advice expected here, the house
rules listed fail at ``strict``, the malformed archives get one clear line each, no run prints a
traceback, and the FMU whose doStep never returns gives its finding within the time limit with no
process left behind.

Both command lines run once over the corpus (each FMU's results judged at both levels from one run)."""
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

import foreign_fmus
from fmikit import conformance
from fmikit.conformance.result import Result

#: FMU -> the house rules conformance advises at standard (and that fail it at strict)
CONFORMANCE_ADVICE = {
    "unchecked": {"invalid-values-refused", "bad-steps-refused", "wrong-calls-refused", "foreign-states-refused"},
    "unchecked3": {"invalid-values-refused", "bad-steps-refused", "wrong-calls-refused", "foreign-states-refused"},
    "refuses_after_error": {"usable-after-refusal", "wrong-calls-refused"},
    "refuses_after_error3": {"usable-after-refusal", "wrong-calls-refused"},
    "bouncing_ball": {"invalid-values-refused", "bad-steps-refused", "wrong-calls-refused"},
    "integer_counter": {"invalid-values-refused", "bad-steps-refused", "wrong-calls-refused"},
    "array_start3": {"invalid-values-refused", "bad-steps-refused", "wrong-calls-refused"},
    "terminator": {"invalid-values-refused", "bad-steps-refused", "wrong-calls-refused"},
    "tank": set(),
    # every FMI 3.0 type driven through the binding (Float32 ... UInt64, Binary): no value is checked
    "all_types3": {"invalid-values-refused", "bad-steps-refused", "wrong-calls-refused", "foreign-states-refused"},
}
#: FMU -> the house rules fmikit.check advises at standard
CHECK_ADVICE = {
    "unchecked": set(), "unchecked3": set(), "tank": set(), "integer_counter": set(),
    "refuses_after_error": {"units-descriptions"}, "refuses_after_error3": {"units-descriptions"},
    "bouncing_ball": {"units-descriptions"}, "array_start3": {"units-descriptions"},
    "terminator": {"units-descriptions"}, "scheduled3": {"units-descriptions"},
    "all_types3": {"units-descriptions"},
}
#: malformed FMU -> a part of its one line
MALFORMED = {
    "bad_zip": "FMI 2.0 §2.3: not a zip archive",
    "no_description": "FMI 2.0 §2.3: the archive has no modelDescription.xml at its root",
    "invalid_description": "FMI 2.0 §2.2: modelDescription.xml is not well-formed XML: mismatched tag: line 7",
    "missing_binary": "FMI 2.0 §2.3: the FMU has neither a binary (binaries/linux64/missing_binary.so is missing)",
    "unloadable_binary": "FMI 2.0 §2.3: the binary of unloadable_binary could not be loaded: Failed to load "
                         "shared library binaries/linux64/unloadable_binary.so",
    "zip_slip": "FMI 2.0 §2.3: the archive member 'resources/../../zip_slip_escaped.txt' would be written outside",
}
NOT_RUN = {"scheduled3": "the FMU has only a Scheduled Execution interface, which fmikit does not run"}
CORPUS = sorted(CONFORMANCE_ADVICE) + sorted(NOT_RUN) + sorted(MALFORMED)
#: the hanging FMU's time limit in this test (s)
LIMIT = 4


def _cli(module, paths, out, *args):
    p = subprocess.run([sys.executable, "-m", module, *map(str, paths), "--json", str(out), *args],
                       capture_output=True, text=True, timeout=1500)
    return p, json.loads(out.read_text())


@pytest.fixture(scope="module")
def corpus():
    return {name: foreign_fmus.build(name) for name in CORPUS}


@pytest.fixture(scope="module")
def judged(corpus, tmp_path_factory):
    """{fmu name: {check: Result}} of fmikit.conformance's command line over the whole corpus (each FMU's
    foreign state is the next FMU's), at standard."""
    out = tmp_path_factory.mktemp("conformance") / "results.json"
    # fewer random examples and lifecycles than the default: the corpus is judged for its verdicts, which
    # the project's FMUs' runs (tests/test_conformance.py) measure with the defaults
    p, results = _cli("fmikit.conformance", [corpus[n] for n in CORPUS], out, "--time-limit", str(LIMIT),
                      "--examples", "15", "--cycles", "100")
    by = {}
    for d in results:
        by.setdefault(Path(d["fmu"]).stem, {})[d["check"]] = Result.from_dict(d)
    return p, by


@pytest.fixture(scope="module")
def checked(corpus, tmp_path_factory):
    out = tmp_path_factory.mktemp("check") / "report.json"
    p, reports = _cli("fmikit.check", [corpus[n] for n in CORPUS], out, "--time-limit", "60")
    return p, {Path(r["fmu"]).stem: {c["check"]: Result.from_dict(c) for c in r["checks"]} for r in reports}


def test_no_run_prints_a_traceback(judged, checked):
    for p in (judged[0], checked[0]):
        assert "Traceback" not in p.stdout + p.stderr, p.stdout[-3000:] + p.stderr[-3000:]
        assert p.returncode == 1, p.stderr          # the malformed archives fail, at standard too


@pytest.mark.parametrize("name", sorted(CONFORMANCE_ADVICE))
def test_conformance_passes_at_standard_with_the_advice_expected(judged, name):
    results = judged[1][name]
    assert list(results) == list(conformance.CHECKS), results            # every check ran, none lost
    assert [(r.check, r.failures) for r in results.values() if r.failures] == []
    advised = {rule for r in results.values() for rule, _ in r.advice}
    assert advised == CONFORMANCE_ADVICE[name], advised
    failing = {r.check for r in results.values() if r.at("strict").status == "fail"}
    assert bool(failing) == bool(CONFORMANCE_ADVICE[name]), failing
    assert all(r.at("standard").status == "pass" for r in results.values())


def test_the_advice_names_what_the_fmu_did(judged):
    by = judged[1]
    lines = {n: [text for r in by[n].values() for _, text in r.advice] for n in by}
    assert "k = nan accepted (fmi2SetReal fmi2OK, fmi2EnterInitializationMode fmi2OK, " \
           "fmi2ExitInitializationMode fmi2OK)" in lines["unchecked"]
    assert "k = nan accepted (fmi3SetFloat64 fmi3OK, fmi3EnterInitializationMode fmi3OK, " \
           "fmi3ExitInitializationMode fmi3OK)" in lines["unchecked3"]
    assert any(t.startswith("input u = nan: after the refusal the input reads fmi2Error") for t in
               lines["refuses_after_error"]), lines["refuses_after_error"]
    assert any(t.startswith("input u = nan: after the refusal the input reads fmi3Error") for t in
               lines["refuses_after_error3"]), lines["refuses_after_error3"]
    assert "direction = 3 accepted (fmi2SetInteger fmi2OK, fmi2EnterInitializationMode fmi2OK, " \
           "fmi2ExitInitializationMode fmi2OK)" in lines["integer_counter"]
    # refusing everything after an error is what FMI 2.0 §2.1.3 allows: its refusals themselves are right
    assert not any(rule == "invalid-values-refused" for r in by["refuses_after_error"].values() for rule, _ in r.advice)
    # the suite's own values respect the tank's input declared [0, 0.1]: nothing of it is refused
    summary = by["tank"]["non-finite-inputs"].summary
    assert summary.startswith("7 values outside the declarations of 1 inputs: 7 refused"), summary
    assert "15 random examples" in by["tank"]["random"].summary


def test_the_hanging_step_is_one_finding_and_the_other_checks_go_on(judged):
    ball = judged[1]["bouncing_ball"]
    hang = [text for rule, text in ball["step-sizes"].advice if rule == "bad-steps-refused"]
    assert f"fmi2DoStep(0.0, inf) did not return within {LIMIT} s: the worker was stopped and the other checks " \
           "go on" in hang, hang
    assert len(hang) == 4, hang                   # the three probes before it are kept: 0, -0.001, nan accepted
    after = conformance.CHECKS[conformance.CHECKS.index("step-sizes") + 1:]
    assert all(ball[c].summary for c in after), {c: ball[c] for c in after}    # each check after it ran


def _processes_with(text):
    found = []
    for pid in os.listdir("/proc"):
        if not pid.isdigit() or int(pid) == os.getpid():
            continue
        try:
            cmd = Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
        except OSError:
            continue
        if text in cmd:
            found.append((pid, cmd))
    return found


def test_a_hang_ends_within_the_time_limit_and_leaves_no_process(corpus):
    ball = str(corpus["bouncing_ball"])
    t0 = time.monotonic()
    (r,) = conformance.run(ball, ["step-sizes"], time_limit=LIMIT)
    seconds = time.monotonic() - t0
    assert any(f"did not return within {LIMIT} s" in text for _, text in r.advice), r
    # the watchdog ends the worker at the limit; the supervisor's own kill would come GRACE_S later
    assert seconds < LIMIT + conformance.worker.GRACE_S, seconds
    assert _processes_with(f"--worker {ball}") == []


def test_a_scheduled_execution_fmu_is_not_checked_with_its_reason(judged, checked):
    for name, reason in NOT_RUN.items():
        results = judged[1][name]
        assert [r.status for r in results.values()] == ["not checked"] * len(conformance.CHECKS)
        assert {r.not_checked for r in results.values()} == {reason}
        report = checked[1][name]
        dynamic = [r for c, r in report.items() if c in ("dependencies", "default-experiment")]
        assert [r.not_checked for r in dynamic] == [reason, reason]
        assert report["fmpy validate_fmu"].status == "pass"               # the description is still checked


@pytest.mark.parametrize("name", sorted(MALFORMED))
def test_a_malformed_fmu_gets_one_clear_line(judged, checked, name):
    for by in (judged[1], checked[1]):
        results = by[name]
        opening = results["open"]
        assert opening.status == "fail" and len(opening.failures) == 1, opening
        clause, line = opening.failures[0]
        assert f"{clause}: {line}".startswith(MALFORMED[name]), (clause, line)
    assert list(judged[1][name]) == ["open"]


@pytest.mark.parametrize("name", sorted(CHECK_ADVICE))
def test_check_judges_at_both_levels(checked, name):
    results = checked[1][name]
    assert [(c, r.failures) for c, r in results.items() if r.failures] == []
    advised = {rule for r in results.values() for rule, _ in r.advice}
    assert advised == CHECK_ADVICE[name], advised
    strict_ok = all(r.at("strict").ok for r in results.values())
    assert strict_ok == (not CHECK_ADVICE[name])


def test_check_runs_what_the_standard_allows(checked):
    by = checked[1]
    assert "the FMU asked to end the simulation at t = 8.8 s" in by["terminator"]["default-experiment"].summary
    assert by["integer_counter"]["default-experiment"].summary.startswith("[0.0, 1.0] s step 0.1 s: 10 steps")
    dependencies = by["array_start3"]["dependencies"].summary
    assert "(read in Initialization Mode): 1 declared dependencies visible" in dependencies, dependencies
    assert "1 inputs x 2 outputs: 0 declared dependencies" in by["tank"]["dependencies"].summary
    assert by["bouncing_ball"]["default-experiment"].summary.startswith("[0.0, 3.0] s step 0.01 s: 300 steps")
    assert by["unchecked3"]["canGetAndSetFMUstate"].title == "canGetAndSetFMUState"
