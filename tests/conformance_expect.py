"""What a test that claims fmikit.conformance passed on an FMU asserts: every check of the suite ran (one
result each, no ``host-exit``), each is "pass" ("not checked" is not), and each checked something, but for the
(check, model) pairs of NOTHING_TO_CHECK, where the suite has nothing to check on that model and says so
(its result's message says "nothing to check"). A pair listed there that does check something fails too:
the list is the exact set.
"""
from fmikit.conformance import CHECKS, checks_me
from fmikit.conformance.archive import open_fmu

#: (check, model identifier) -> why the suite has nothing to check there; the same for every build of the
#: model (Python or native, FMI 2.0 or 3.0)
NOTHING_TO_CHECK = {
    ("non-finite-inputs", "ReferenceTrajectory"): "the reference trajectory has no input",
    ("extreme-inputs", "ReferenceTrajectory"): "the reference trajectory has no input",
}

#: the suite's words for a check that had nothing to do (fmikit.conformance: "no numeric input: nothing to
#: check", ...)
VACUOUS = "nothing to check"


def expected_vacuous(model):
    return {check for check, m in NOTHING_TO_CHECK if m == model}


def expected_checks(fmu):
    """The checks fmikit.conformance.run runs on ``fmu``: the suite's, then, on an FMU with Model Exchange,
    the Model Exchange ones (fmikit/conformance/checks_me.py)."""
    return list(CHECKS) + (list(checks_me.CHECKS) if open_fmu(fmu).md.modelExchange is not None else [])


def assert_every_check_ran(results, model, checks=None):
    """``results`` (fmikit.conformance.run's, on a build of ``model``) are exactly ``checks`` (default:
    :func:`expected_checks` of their FMU), each "pass", each with something checked but those
    NOTHING_TO_CHECK lists for ``model``."""
    if checks is None:
        checks = expected_checks(results[0].fmu) if results else CHECKS
    assert [r.check for r in results] == list(checks), results          # none missing, no host-exit
    not_passed = [(r.check, r.status, r.message) for r in results if r.status != "pass"]
    assert not_passed == [], not_passed
    vacuous = {r.check for r in results if VACUOUS in r.message}
    assert vacuous == expected_vacuous(model) & set(checks), (model, {r.check: r.message for r in results})
