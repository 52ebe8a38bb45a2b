"""fmikit.check and fmikit.conformance on generated model descriptions (tests/description_strategies.py):
valid and invalid ones — missing attributes, unknown types, huge value references, arrays, types the
toolkit does not run — packed as FMUs with a binary that accepts any value reference. Each gives a report
or one clear line: never a traceback, never a check that could not complete, never a dead worker.

The default run draws 10 descriptions of each version, the ``slow`` one 60; each prints its counts (a
``default-experiment failed`` is one whose DefaultExperiment cannot be run: a number that is none, an
interval or step that cannot be run)."""
import tempfile
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings

import description_strategies as gen
from fmikit import conformance
from fmikit.check import check_fmu

#: conformance checks run on each generated FMU (one worker: the isolated ones would each start another)
CHECKS = ["parameter-bounds", "non-finite-inputs", "extreme-inputs", "step-sizes", "fmu-state"]
#: what a result may never say: the suite's own code failed, or the worker died, on an FMU that never crashes
BROKEN = ("Traceback", "the check could not complete", "the worker failed", "the host process", "the worker was")


def _clean(result):
    text = " ".join([result.message, result.summary, *(m for _, m in result.failures),
                     *(m for _, m in result.advice)])
    assert not any(b in text for b in BROKEN), result
    assert result.status in ("pass", "fail", "not checked"), result


def _judge(version, examples):
    counts = {"examples": 0, "malformed": 0, "ran": 0, "not checked": 0, "undriven": 0,
              "default-experiment failed": 0}
    folder = Path(tempfile.mkdtemp(prefix="generated_fmus_"))

    @settings(max_examples=examples, deadline=None, derandomize=True, database=None,
              suppress_health_check=list(HealthCheck))
    @given(gen.descriptions(version))
    def judge(generated):
        counts["examples"] += 1
        fmu = gen.pack(generated, folder / f"generated_{counts['examples']}.fmu")
        report = check_fmu(fmu, fmutool_result=(None, "not run here"), time_limit=30)
        assert report.text().startswith(f"== {fmu.name}")
        for r in report.results:
            _clean(r)
        counts["default-experiment failed"] += any(r.check == "default-experiment" and r.status == "fail"
                                                   for r in report.results)
        results = conformance.run(fmu, CHECKS, jobs=1, time_limit=30)
        for r in results:
            _clean(r)
        checks = [r.check for r in results]
        if checks == ["open"]:
            counts["malformed"] += 1
            assert len(results[0].failures) == 1 and "\n" not in results[0].failures[0][1], results
        elif all(r.status == "not checked" for r in results):
            counts["not checked"] += 1
        else:
            assert checks == CHECKS, results
            counts["ran"] += 1
            counts["undriven"] += any("not driven:" in r.summary for r in results)

    judge()
    print(f"FMI {version}.0:", counts)
    return counts


@pytest.mark.parametrize("version", [2, 3])
def test_generated_descriptions_give_a_report_or_one_line(version):
    counts = _judge(version, 10)
    assert counts["examples"] == 10
    assert counts["ran"] >= 3 and counts["malformed"] >= 3 and counts["default-experiment failed"] >= 1, counts


@pytest.mark.slow
@pytest.mark.parametrize("version", [2, 3])
def test_many_generated_descriptions(version):
    counts = _judge(version, 60)
    assert counts["ran"] >= 10 and counts["malformed"] >= 5 and counts["default-experiment failed"] >= 3, counts
    if version == 3:
        assert counts["undriven"] >= 1, counts          # Clocks and unknown types are named as not driven
