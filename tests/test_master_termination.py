"""An FMU that asks to end the simulation ends it (FMI 2.0 fmi2Discard + fmi2Terminated, FMI 3.0
terminateSimulation): the rows up to there, bit-equal to fmpy.simulate_fmu (same rows, same last time), a
note logged and on the Result, exit 0 from the CLI; fmi2Discard without it is a SimulationError that says so.
The corpus FMUs are tests/foreign_fmus/terminator, terminator3 and discarder."""
import subprocess
import sys

import numpy as np
import pytest
from fmpy import simulate_fmu

import foreign_fmus
from fmikit.master import Simulation, SimulationError, System, simulate

TERMINATORS = {"terminator": "fmi2DoStep returned fmi2Discard, fmi2GetBooleanStatus(fmi2Terminated) is true",
               "terminator3": "fmi3DoStep set terminateSimulation"}


@pytest.mark.parametrize("name", sorted(TERMINATORS))
def test_the_run_ends_where_the_fmu_asks_bit_equal_to_fmpy(name, caplog):
    """step_sizes="differences" passes fmpy's steps t_(n+1) - t_n: every row bit-equal, 89 rows to 8.8 s."""
    fmu = foreign_fmus.build(name)
    ref = simulate_fmu(str(fmu), output_interval=0.1, stop_time=10.0)
    with caplog.at_level("WARNING", logger="fmikit.master"):
        sim = Simulation(System({"t": fmu}), 0.1, 10.0, record=["t.x"], step_sizes="differences")
        result = sim.run()
    assert len(result) == len(ref) == 89
    assert result.time.tobytes() == ref["time"].tobytes() and result["t.x"].tobytes() == ref["x"].tobytes()
    assert result.time[-1] == ref["time"][-1] == 8.8
    assert result.note == sim.end_note == (f"the simulation ended at t=8.8, step 88 of 100, at the request of FMU "
                                           f"instance 't' ({TERMINATORS[name]}); 89 rows recorded")
    assert [r.getMessage() for r in caplog.records if r.name == "fmikit.master"] == [result.note]
    assert sim.closed and set(sim.instance_states.values()) == {"freed"}


@pytest.mark.parametrize("name", sorted(TERMINATORS))
@pytest.mark.parametrize("native", [True, False])
def test_with_the_constant_step_the_rows_end_at_the_same_point(name, native):
    """The default step h (what the pinned paper loop runs): the same 89 rows and times, in the C loop and
    the Python loop alike; x is the FMU's sum of 0.1 (fmpy's sum of t_(n+1) - t_n differs in its last bits)."""
    fmu = foreign_fmus.build(name)
    ref = simulate_fmu(str(fmu), output_interval=0.1, stop_time=10.0)
    sim = Simulation(System({"t": fmu}), 0.1, 10.0, record=["t.x"], native_loop=native)
    result = sim.run(close=False)
    assert (sim._native_loop is not None) == native
    sim.close()
    assert len(result) == 89 and result.time.tobytes() == ref["time"].tobytes()
    assert result["t.x"].tobytes() == np.array([sum([0.1] * k) for k in range(89)]).tobytes()
    assert np.max(np.abs(result["t.x"] - ref["x"])) < 1e-13 and np.sum(result["t.x"] != ref["x"]) == 79


@pytest.mark.parametrize("step_sizes, native", [("differences", None), ("constant", True), ("constant", False)])
def test_the_other_instances_finish_the_step_and_decimated_rows_end_at_the_request(step_sizes, native):
    """Two instances asking at 8.8 s and 9.3 s, recorded every 3rd point: the first ends the run at 8.8 s, the
    second finishes that step (after the C loop stopped at the first, or in the Python loop), and the last
    row (point 88, not a multiple of 3) is recorded at 8.8 s."""
    fmu, fmu3 = foreign_fmus.build("terminator"), foreign_fmus.build("terminator3")
    system = System({"early": fmu3, "late": fmu}, parameters={"late": {"stopRequestTime": 9.3}})
    sim = Simulation(system, 0.1, 10.0, record=["early.x", "late.x"], record_every=3, step_sizes=step_sizes,
                     native_loop=native)
    result = sim.run()
    assert len(result) == 88 // 3 + 2 and result.time[-1] == 8.8 and result.time[-2] == pytest.approx(8.7)
    assert result["early.x"][-1] == result["late.x"][-1] == pytest.approx(8.8)    # both did the last step
    assert "FMU instance 'early' (fmi3DoStep set terminateSimulation)" in result.note
    assert "'late'" not in result.note


def test_a_discard_that_does_not_ask_to_end_is_a_simulation_error_that_says_so():
    fmu = foreign_fmus.build("discarder")
    for native in (True, False):
        sim = Simulation(System({"d": fmu}), 0.1, 1.0, record=["d.x"], native_loop=native)
        with pytest.raises(SimulationError) as info:
            sim.run()
        e = info.value
        assert str(e) == ("FMU instance 'd': fmi2DoStep returned fmi2Discard at t=0.5 (step 5 of 10) and did not "
                          "ask to end the simulation (fmi2GetBooleanStatus(fmi2Terminated) is false)")
        assert (e.instance, e.function, e.status) == ("d", "fmi2DoStep", 2) and len(e.result) == 6
        assert e.result["d.x"][-1] == pytest.approx(0.5) and sim.instance_states == {"d": "freed"}
        assert sim.end_note is None


def test_the_cli_ends_with_exit_0_and_the_note(tmp_path):
    for name in sorted(TERMINATORS):
        csv = tmp_path / f"{name}.csv"
        r = subprocess.run([sys.executable, "-m", "fmikit.master", str(foreign_fmus.build(name)), "--csv", str(csv),
                            "--step-sizes", "differences"], capture_output=True, text=True, timeout=300)
        assert r.returncode == 0, r.stderr
        assert r.stdout.splitlines()[0] == f"89 rows, last at t=8.8; columns: time, {name}.x"
        assert r.stdout.splitlines()[1].startswith("note: the simulation ended at t=8.8, step 88 of 100")
        assert "Traceback" not in r.stderr and len(csv.read_text().splitlines()) == 90
    r = subprocess.run([sys.executable, "-m", "fmikit.master", str(foreign_fmus.build("discarder"))],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 1 and "Traceback" not in r.stderr
    assert r.stderr.splitlines()[0].startswith("error: FMU instance 'discarder': fmi2DoStep returned fmi2Discard")


def test_simulate_ends_early_too():
    result = simulate({"t": foreign_fmus.build("terminator3")}, step=0.1, stop_time=10.0)
    assert result.names == ["t.x"] and len(result) == 89 and result.note.startswith("the simulation ended at t=8.8")


def _generic3_with(tmp_path, rule):
    """tests/foreign_fmus/generic3 (one output x) whose fmi3DoStep returns as ``rule`` says (resources/step.txt)."""
    import zipfile

    import description_strategies as gen
    with zipfile.ZipFile(foreign_fmus.build("generic3")) as z:
        xml = z.read("modelDescription.xml").decode()
    return gen.pack(gen.Generated(3, xml, "generic3", {}), tmp_path / f"generic3_{rule.status}.fmu", rule)


@pytest.mark.parametrize("native", [True, False])
def test_terminate_simulation_with_fmi3_warning_ends_the_run_as_fmpy_does(tmp_path, native, caplog):
    """terminateSimulation is defined with fmi3Warning as with fmi3OK (FMI 3.0 section 4.2.1): the run ends at
    the step that set it (the C loop stops at the warning, before it reads its own flag), with fmpy's rows;
    the warning is logged in FMI 3.0's words."""
    import description_strategies as gen
    fmu = _generic3_with(tmp_path, gen.StepRule(0.2, 1, True))
    ref = simulate_fmu(str(fmu), output_interval=0.1, stop_time=0.5)
    with caplog.at_level("WARNING", logger="fmikit.master"):
        sim = Simulation(System({"g": fmu}), 0.1, 0.5, record=["g.x"], native_loop=native)
        result = sim.run(close=False)
    assert (sim._native_loop is not None) == native
    sim.close()
    assert len(result) == len(ref) == 4 and result.time.tobytes() == ref["time"].tobytes()
    assert result.note == ("the simulation ended at t=0.3, step 3 of 5, at the request of FMU instance 'g' "
                           "(fmi3DoStep set terminateSimulation); 4 rows recorded")
    said = [r.getMessage() for r in caplog.records if r.name == "fmikit.master"]
    assert said == ["FMU instance 'g': fmi3DoStep returned fmi3Warning at t=0.2", result.note]


def test_an_fmi3_fatal_is_named_in_fmi3_words(tmp_path, caplog):
    import description_strategies as gen
    fmu = _generic3_with(tmp_path, gen.StepRule(0.2, 4, False))
    with caplog.at_level("WARNING", logger="fmikit.master"), pytest.raises(SimulationError) as info:
        Simulation(System({"g": fmu}), 0.1, 0.5, record=["g.x"]).run()
    assert str(info.value).startswith("FMU instance 'g': fmi3DoStep returned fmi3Fatal at t=0.2 (step 2 of 5): ")
    said = [r.getMessage() for r in caplog.records if r.name == "fmikit.master"]
    assert said == ["FMU instance 'g' returned fmi3Fatal: not freed, its library stays loaded (freeing it crashes "
                    "pythonfmu 0.7.0 later)"]
