"""Conformance suite for any FMI 2.0 or FMI 3.0 Co-Simulation FMU (``python -m fmikit.conformance FMU...``).

What an FMU must do to be used safely by a host, checked through raw FMI calls in worker processes (every
call's status an int, the FMU's messages captured by a logger). Everything the suite needs is read from the
FMU itself (:class:`~.library.Library`): the ports and their types, bounds and start values, the declared
output -> input dependencies, the capability flags. It knows no model.

Two levels (:mod:`.rules`): ``standard`` judges what FMI 2.0 / 3.0 require and names the clause of each
failure; ``strict`` adds fmikit's house rules, which ``standard`` prints as advice. Calls the standard does
not allow an importer to make (after a refused call, in a wrong state, a step that is not positive and
finite) judge house rules only. ``docs/CONFORMANCE.md`` lists each check with its level and its clause.

Checks (:data:`CHECKS`): ``parameter-bounds``, ``non-finite-inputs`` (every input's values outside its
declarations), ``extreme-inputs`` (valid values at the edges), ``step-sizes``, ``wrong-state-calls``,
``state-machine``, ``fmu-state``, ``foreign-state``, ``reset``, ``lifecycles``, ``random`` (hypothesis).
``reset``, ``lifecycles`` and ``random`` get a worker of their own (memory measured in a process that ran
nothing else). An FMU with Model Exchange also gets the checks of :mod:`.checks_me` (an FMU with Model
Exchange only: those alone run). A malformed FMU (:mod:`.archive`) gets one result, ``open``, with one
line; a check fmikit cannot run (no interface it drives, no binary for this platform) is "not checked:
<reason>".

Library use: ``run(fmu, checks=None, foreign=None, level="standard") -> [Result]``; ``assert_conforms(fmu,
..., level=...)`` raises AssertionError listing the failures (for pytest).
"""
from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from . import checks_me
from .archive import Malformed, open_fmu
from .checks import (check_extreme_inputs, check_non_finite_inputs, check_parameter_bounds, check_state_machine,
                     check_step_sizes, check_wrong_state_calls)
from .checks_state import (EXAMPLES, LIFECYCLES, RSS_LIMIT_MB, check_fmu_state, check_foreign_state,
                           check_lifecycles, check_random, check_reset)
from .library import DISCARD, ERROR, FATAL, OK, WARNING, H, Library, Probe
from .result import Result
from .rules import CLAUSES, HOUSE_RULES, LEVELS, STANDARD, STRICT, clause
from .worker import TIME_LIMIT_S, run_checks

#: the checks, in the order they report
FUNCTIONS = {
    "parameter-bounds": check_parameter_bounds,
    "non-finite-inputs": check_non_finite_inputs,
    "extreme-inputs": check_extreme_inputs,
    "step-sizes": check_step_sizes,
    "wrong-state-calls": check_wrong_state_calls,
    "state-machine": check_state_machine,
    "fmu-state": check_fmu_state,
    "foreign-state": check_foreign_state,
    "reset": check_reset,
    "lifecycles": check_lifecycles,
    "random": check_random,
}
CHECKS = tuple(FUNCTIONS)
#: checks that get a worker process of their own
ISOLATED = frozenset({"reset", "lifecycles", "random"})
#: the clause a crash or a hang of each check fails (outside a house-rule probe)
CHECK_CLAUSES = {"parameter-bounds": "status", "non-finite-inputs": "values", "extreme-inputs": "values",
                 "step-sizes": "do-step", "wrong-state-calls": "state-machine", "state-machine": "state-machine",
                 "fmu-state": "fmu-state", "foreign-state": "fmu-state", "reset": "initialize",
                 "lifecycles": "instantiate", "random": "status"}


def opened_or_result(fmu, checks, level, interface="CoSimulation"):
    """(the opened FMU, None), or (None, the results that say it cannot be checked through ``interface``)."""
    try:
        opened = open_fmu(fmu)
    except Malformed as e:
        return None, [Result(fmu, "open", failures=[(clause(e.clause, e.version), e.line)], level=level)]
    if opened.runnable_as(interface):
        return None, [Result(fmu, c, not_checked=opened.runnable_as(interface), level=level) for c in checks]
    return opened, None


def run(fmu, checks=None, foreign=None, jobs=2, level=STANDARD, module=__name__, clauses=None, **options):
    """Run the checks on ``fmu`` in worker processes; the :class:`Result` of each, judged at ``level``.

    foreign: another FMU whose serialized state ``foreign-state`` offers to this one. options: ``cycles``
    (lifecycles), ``examples`` (random), ``time_limit`` (s, per check). ``module``: where the check functions
    are (``FUNCTIONS``; :mod:`fmikit.check` runs its dynamic checks here too).
    """
    import importlib
    if module == __name__ and (checks is None or any(c in checks_me.FUNCTIONS for c in checks)):
        # the Model Exchange checks (checks_me) after the others, on an FMU with Model Exchange
        cs = [c for c in (FUNCTIONS if checks is None else checks) if c not in checks_me.FUNCTIONS]
        me = [c for c in (checks_me.CHECKS if checks is None else checks) if c in checks_me.FUNCTIONS]
        out = run(fmu, cs, foreign, jobs, level, module, clauses, **options) if cs else []
        if out and out[0].check == "open":
            return out
        md = open_fmu(fmu).md
        # an FMU with Model Exchange only: its Co-Simulation checks are "not checked", its ME ones run
        if out and out[0].not_checked and checks is None and not (md.coSimulation is None and md.modelExchange):
            return out
        if checks is not None or md.modelExchange is not None:
            out += run(fmu, me, None, 1, level, checks_me.__name__, checks_me.CHECK_CLAUSES, **options)
        return out
    functions = importlib.import_module(module).FUNCTIONS
    checks = list(functions if checks is None else checks)
    unknown = [c for c in checks if c not in functions]
    if unknown:
        raise ValueError(f"unknown check(s) {', '.join(unknown)}; known: {', '.join(functions)}")
    if level not in LEVELS:
        raise ValueError(f"level {level!r} must be one of {', '.join(LEVELS)}")
    opened, results = opened_or_result(fmu, checks, level, getattr(importlib.import_module(module), "INTERFACE",
                                                                   "CoSimulation"))
    if results is not None:
        return results
    if foreign:
        options["foreign"] = str(foreign)
    isolated = ISOLATED if module == __name__ else frozenset()
    shared = [c for c in checks if c not in isolated]
    groups = ([shared] if shared else []) + [[c] for c in checks if c in isolated]
    clauses = CHECK_CLAUSES if clauses is None else clauses
    with ThreadPoolExecutor(max_workers=max(1, jobs)) as pool:
        parts = list(pool.map(lambda g: run_checks(fmu, g, options, module, opened.version, clauses, level),
                              groups))
    results = [r for part in parts for r in part]
    opening = [r for r in results if r.check == "open"]
    if opening:
        return opening[:1]
    order = {c: k for k, c in enumerate(checks)}
    return sorted(results, key=lambda r: order.get(r.check, len(order)))


def assert_conforms(fmu, checks=None, foreign=None, level=STANDARD, **options):
    """Raise AssertionError listing every check of ``fmu`` that fails at ``level`` (for test suites)."""
    failed = [r for r in run(fmu, checks, foreign, level=level, **options) if not r.ok]
    if failed:
        raise AssertionError(f"{Path(fmu).name}: " + "\n".join(f"{r.check}: {r.message}" for r in failed))


def main(argv=None):
    from .cli import main as cli_main
    return cli_main(argv)


__all__ = ["CHECKS", "ISOLATED", "FUNCTIONS", "LEVELS", "STANDARD", "STRICT", "CLAUSES", "HOUSE_RULES",
           "Result", "Library", "Probe", "H", "run", "assert_conforms", "main", "open_fmu", "Malformed",
           "LIFECYCLES", "EXAMPLES", "RSS_LIMIT_MB", "TIME_LIMIT_S", "OK", "WARNING", "DISCARD", "ERROR",
           "FATAL"] + [f.__name__ for f in FUNCTIONS.values()]
