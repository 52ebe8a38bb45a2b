"""The master on generated model descriptions (tests/description_strategies.py: valid and invalid ones, with
missing attributes, unknown types, huge value references, arrays, types the master does not run, a
DefaultExperiment or none) packed as FMUs with the generic binary, whose doStep returns each status from a
drawn time on (asking to end the simulation or not), and given drawn parameter values and step sizes.

System, Simulation, simulate() and ``python -m fmikit.master`` give a result or one clear line: a
ConfigurationError (before anything runs), a SimulationError (the rows so far); never another exception,
never a traceback, never a line that is some reader's own failure (a Python exception's name). The command
line is run in this process on every example and as a process on one FMU of each outcome. It takes its
step, stop and start times from the DefaultExperiment (given --step and --stop when that lacks either): it
gives the outcome, the rows and the line simulate() gives at those times, and when one of them is no
finite number, the line naming it (or the System's refusal, which comes first).

The default run draws 100 examples of each version, the ``slow`` one 400; each prints its counts."""
import contextlib
import io
import math
import re
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import description_strategies as gen
from fmikit.master import ConfigurationError, Result, SimulationError, System, simulate
from fmikit.master.__main__ import main

#: a reader's own failure leaking into a message (a Python exception's name, None's type), or a traceback
LEAK = re.compile(r"Traceback|NoneType|\b(Type|Key|Attribute|Index|UnboundLocal|Name|Value|Overflow|ZeroDivision|"
                  r"Assertion|Runtime|Lookup|Memory|OS)Error\b")
STEP, STOP = 0.1, 0.5
#: parameter values of every Python type the master may be given (texts without quotes: the CLI quotes them)
VALUES = st.one_of(st.sampled_from([0, 1, -1, 3, 2 ** 40, -2 ** 63 - 1, 0.5, -2.5, math.nan, math.inf, True, False]),
                   st.text(alphabet="abz _", max_size=4))


@st.composite
def cases(draw, version):
    """(description, doStep rule, {parameter: value}, step sizes)."""
    generated = draw(gen.descriptions(version))
    settable = sorted({name for name, _t, causality, _s in generated.variables
                       if name and causality in ("parameter", "input", "structuralParameter")})
    names = draw(st.lists(st.sampled_from(settable), max_size=2, unique=True)) if settable else []
    return (generated, draw(gen.step_rules()), {name: draw(VALUES) for name in names},
            draw(st.sampled_from(["constant", "differences"])))


def _cli_value(value):
    if isinstance(value, bool):
        return "true" if value else "false"
    return f"'{value}'" if isinstance(value, str) else repr(value)


def _cli_times(experiment):
    """(the options the command line is given, {option: its time} as it takes them, the first time it cannot
    take as (attribute, text, option) or None): --step and --stop given unless the DefaultExperiment has both,
    the others its numbers (--start: else 0)."""
    experiment = experiment or {}
    given = {} if "stepSize" in experiment and "stopTime" in experiment else {"--step": STEP, "--stop": STOP}
    times, unusable = dict(given), None
    for attr, option in (("stepSize", "--step"), ("stopTime", "--stop"), ("startTime", "--start")):
        if option in times:
            continue
        text = experiment.get(attr)
        try:
            times[option] = 0.0 if text is None else float(text)
        except ValueError:
            times[option] = math.nan
        if not math.isfinite(times[option]) and unusable is None:
            unusable = (attr, text, option)
    return [a for o, v in given.items() for a in (o, str(v))], times, unusable


def _clear(text, *prefixes):
    """One line that starts as the master's lines do and is no reader's own failure."""
    assert "\n" not in text and not LEAK.search(text), text
    assert text.startswith(prefixes), text


def _simulate(fmu, parameters, step_sizes, step=STEP, stop=STOP, start=0.0):
    """The outcome of simulate() ("ran", "ended early", "refused" or "failed"), its line (each asserted
    clear) and the rows it recorded (None when refused)."""
    try:
        result = simulate({"g": fmu}, step=step, stop_time=stop, start_time=start, parameters={"g": parameters},
                          allow_unconnected=True, step_sizes=step_sizes)
    except ConfigurationError as e:
        _clear(str(e), "instance 'g': ", "parameter g.", "step ", "start_time ", "stop_time ", "(stop_time ")
        return "refused", str(e), None
    except SimulationError as e:
        _clear(str(e), "FMU instance 'g': ")
        assert isinstance(e.result, Result) and e.instance == "g", e
        return "failed", str(e), len(e.result)
    assert isinstance(result, Result) and len(result) >= 1 and result.time[0] == start
    assert result.time[-1] == pytest.approx(stop) or result.note, result
    return ("ended early" if result.note else "ran"), result.note or "", len(result)


def _system_refusal(fmu, parameters):
    """The System's ConfigurationError line for the FMU and parameters (None: it takes them)."""
    try:
        System({"g": fmu}, parameters={"g": parameters}, allow_unconnected=True)
    except ConfigurationError as e:
        return str(e)
    return None


def _cli(argv):
    """(exit status, stdout, stderr) of python -m fmikit.master's main() in this process."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(argv)
    return code, out.getvalue(), err.getvalue()


def _check_cli(code, out, err, csv):
    """The command line's outcome ("ran", "ended early", "failed", "refused"), its line (the note, the error)
    and its rows (None when refused) from its exit status, stdout and stderr (the log's lines, "fmikit...: ",
    apart)."""
    errors = [line for line in err.splitlines() if not line.startswith("fmikit.")]
    if code == 0:
        lines = out.splitlines()
        rows = re.match(r"(\d+) rows, last at t=\S+; columns: time", lines[0])
        assert errors == [] and rows, (out, errors)
        assert len(lines) == 1 or (len(lines) == 2 and lines[1].startswith("note: the simulation ended")), out
        assert csv.is_file()
        return ("ended early" if len(lines) == 2 else "ran"), lines[1][len("note: "):] if len(lines) == 2 else "", \
            int(rows.group(1))
    assert out == "" and errors and errors[0].startswith("error: "), (code, out, errors)
    line = errors[0][len("error: "):]
    _clear(line, "instance 'g': ", "FMU instance 'g': ", "parameter g.", "step ", "start_time ", "stop_time ",
           "(stop_time ")
    if code == 1:
        rows = re.fullmatch(rf"(\d+) rows recorded before the failure, written to {re.escape(str(csv))}",
                            errors[1]) if len(errors) == 2 else None
        assert rows and csv.is_file(), errors
        return "failed", line, int(rows.group(1))
    assert code == 2 and len(errors) == 1, (code, errors)
    return "refused", line, None


def _run(version, examples):
    counts = {"examples": 0, "ran": 0, "ended early": 0, "refused": 0, "failed": 0, "refused by the reader": 0,
              "cli at its DefaultExperiment": 0, "cli given --step --stop": 0, "cli at a start time not 0": 0,
              "cli naming a DefaultExperiment time": 0}
    folder = Path(tempfile.mkdtemp(prefix="master_generated_"))
    samples = {}

    @settings(max_examples=examples, deadline=None, derandomize=True, database=None,
              suppress_health_check=list(HealthCheck))
    @given(cases(version))
    def run(case):
        generated, rule, parameters, step_sizes = case
        counts["examples"] += 1
        k = counts["examples"]
        fmu = gen.pack(generated, folder / f"generated_{k}.fmu", rule)
        outcome, line, _rows = _simulate(fmu, parameters, step_sizes)
        counts[outcome] += 1
        counts["refused by the reader"] += line.startswith(f"instance 'g': {fmu.name}: ")
        csv = folder / f"generated_{k}.csv"
        options, times, unusable = _cli_times(generated.experiment)
        argv = [f"g={fmu}", "--csv", str(csv), "--step-sizes", step_sizes, *options,
                *(f"--set=g.{n}={_cli_value(v)}" for n, v in parameters.items())]
        code, out, err = _cli(argv)
        cli = _check_cli(code, out, err, csv)
        if unusable is None:        # the outcome, line and rows of simulate() at the times it took
            expected = _simulate(fmu, parameters, step_sizes, times["--step"], times["--stop"], times["--start"])
            assert cli == expected, (cli, expected, argv)
            counts["cli at a start time not 0"] += times["--start"] != 0 and cli[0] != "refused"
        else:                       # the System's refusal, else the DefaultExperiment time it cannot take
            attr, text, option = unusable
            first = _system_refusal(fmu, parameters) or (f"instance 'g': the DefaultExperiment's {attr} {text!r} is "
                                                         f"not a finite number (give {option})")
            assert cli == ("refused", first, None), (cli, first, argv)
            counts["cli naming a DefaultExperiment time"] += first.endswith(f"(give {option})")
        counts["cli given --step --stop" if options else "cli at its DefaultExperiment"] += 1
        samples.setdefault(cli[0], argv)

    run()
    for outcome, argv in sorted(samples.items()):          # one of each outcome as a process of its own
        p = subprocess.run([sys.executable, "-m", "fmikit.master", *argv], capture_output=True, text=True,
                           timeout=120)
        assert "Traceback" not in p.stderr, p.stderr
        assert _check_cli(p.returncode, p.stdout, p.stderr, Path(argv[2]))[0] == outcome, (outcome, p.stderr)
    counts["processes"] = len(samples)
    print(f"FMI {version}.0:", counts)
    return counts


@pytest.mark.parametrize("version", [2, 3])
def test_the_master_gives_a_result_or_one_clear_line_on_generated_descriptions(version):
    counts = _run(version, 100)
    assert counts["examples"] == 100 and counts["processes"] >= 3, counts
    assert counts["ran"] >= 3 and counts["ended early"] >= 5 and counts["failed"] >= 4, counts
    assert counts["refused"] >= 40 and counts["refused by the reader"] >= 20, counts
    assert counts["cli at its DefaultExperiment"] >= 40 and counts["cli given --step --stop"] >= 15, counts
    assert counts["cli at a start time not 0"] >= 1 and counts["cli naming a DefaultExperiment time"] >= 3, counts


@pytest.mark.slow
@pytest.mark.parametrize("version", [2, 3])
def test_the_master_on_many_generated_descriptions(version):
    counts = _run(version, 400)
    assert counts["ran"] >= 15 and counts["ended early"] >= 8 and counts["failed"] >= 20, counts
    assert counts["refused"] >= 150 and counts["cli at a start time not 0"] >= 4, counts
