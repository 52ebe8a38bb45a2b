"""The master runs every Co-Simulation FMU of the foreign-style corpus (tests/foreign_fmus/) bit-equal to
``fmpy.simulate_fmu`` at the same fixed step: the same rows, the same times (the same last time for the FMUs
that end the run early), every column fmpy records of the same dtype, bit for bit, and the same columns but
the String and Binary outputs fmpy does not record (all_types3's: the master records them; their types are
asserted). The counts of FMUs and columns are printed.

The FMUs are the corpus's own list: every folder whose FMU fmpy reads with a Co-Simulation interface is
compared, so a new folder is covered without editing this test. Not compared, each for its reason and asserted
instead: the malformed archives (the master refuses each in one line; fmpy cannot run them either) and
``discarder`` (fmpy repeats a step refused with fmi2Discard for ever; the master's SimulationError is asserted).
``bouncing_ball``, whose fmi2DoStep never returns for a step of +inf, runs at its finite step like any other.

Both runs use the FMU's DefaultExperiment (else 0 to 1 s, step 0.1 s). The master passes
``step_sizes="differences"``, fmpy's steps t_(n+1) - t_n (docs/MASTER.md, "Step sizes"): an FMU that adds up
its steps lands where fmpy's does.
"""
import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu

import foreign_fmus
from fmikit.master import ConfigurationError, Simulation, SimulationError, System
from fmikit.spec import scalar_names

#: the corpus's malformed archives -> the one line the master refuses each with (by its end)
MALFORMED = {
    "bad_zip": "bad_zip.fmu: not a zip archive: File is not a zip file",
    "no_description": "no_description.fmu: the archive has no modelDescription.xml at its root",
    "invalid_description": "invalid_description.fmu: modelDescription.xml is not well-formed XML: mismatched "
                           "tag: line 7, column 4",
    "missing_binary": "missing_binary.fmu has no binary for this platform (binaries/linux64/missing_binary.so is "
                      "missing)",
    "unloadable_binary": "invalid ELF header",
    "zip_slip": "zip_slip.fmu: the archive member 'resources/../../zip_slip_escaped.txt' would be written outside "
                "the folder the FMU is extracted to: refused, nothing extracted",
}
#: fmpy.simulate_fmu repeats a step refused with fmi2Discard (no end asked) for ever -> the master's error
DISCARDING = {"discarder": "FMU instance 'a': fmi2DoStep returned fmi2Discard at t=0.5 (step 5 of 10) and did not "
                           "ask to end the simulation (fmi2GetBooleanStatus(fmi2Terminated) is false)"}


def _experiment(md):
    de = md.defaultExperiment
    start = float(de.startTime) if de and de.startTime else 0.0
    stop = float(de.stopTime) if de and de.stopTime else 1.0
    step = float(de.stepSize) if de and de.stepSize else 0.1
    return start, stop, step


def _fmpy_columns(md, ref):
    """{master column name: fmpy's values} of every output fmpy recorded (an array as its elements)."""
    columns = {}
    for v in md.modelVariables:
        if v.causality != "output" or v.name not in ref.dtype.names:
            continue
        values = ref[v.name]
        if values.ndim == 1:
            columns[f"a.{v.name}"] = values
            continue
        flat = values.reshape(len(values), -1)
        for k, element in enumerate(scalar_names(v.name, values.shape[1:])):
            columns[f"a.{element}"] = flat[:, k]
    return columns


def _same_bits(mine, theirs):
    """Every value the same: a number column of the same dtype and bytes, texts as strings."""
    mine, theirs = np.asarray(mine), np.asarray(theirs)
    if len(mine) != len(theirs):
        return False
    if theirs.dtype.kind in "biuf":
        return mine.dtype == theirs.dtype and mine.tobytes() == theirs.tobytes()
    return [str(x) for x in mine.tolist()] == [x.decode() if isinstance(x, bytes) else str(x) for x in theirs.tolist()]


#: the types whose outputs fmpy.simulate_fmu does not record (the master records them: compared apart)
UNRECORDED_BY_FMPY = ("String", "Binary")


def _refused(name, fmu):
    """The master's one ConfigurationError line for a malformed corpus FMU."""
    with pytest.raises(ConfigurationError) as info:
        system = System({"a": fmu}, allow_unconnected=True)
        Simulation(system, 0.1, 1.0, record=system.outputs()).run()
    text = str(info.value)
    assert "\n" not in text and text.startswith("instance 'a': ") and text.endswith(MALFORMED[name]), text


def _compare(fmu, md):
    """Run ``fmu`` in the master and in fmpy; the master's Result (asserted bit-equal to fmpy's rows)."""
    start, stop, step = _experiment(md)
    system = System({"a": fmu}, allow_unconnected=True)
    result = Simulation(system, step, stop, start_time=start, record=system.outputs(),
                        step_sizes="differences").run()
    ref = simulate_fmu(str(fmu), start_time=start, stop_time=stop, output_interval=step)
    assert len(result) == len(ref) and result.time.tobytes() == ref["time"].tobytes(), (len(result), len(ref))
    theirs = _fmpy_columns(md, ref)
    mine = {name: result[name] for name in result.names + list(result.columns) + list(result.texts)}
    types_of = {f"a.{v.name}": v.type for v in md.modelVariables if v.causality == "output"}
    extra = sorted(set(mine) - set(theirs))
    assert set(theirs) <= set(mine) and all(types_of.get(n) in UNRECORDED_BY_FMPY for n in extra), (extra, theirs)
    differing = [name for name in theirs if not _same_bits(mine[name], theirs[name])]
    assert differing == [], differing
    return result, ref, stop, len(theirs), extra


def test_the_master_runs_every_co_simulation_fmu_of_the_corpus_bit_equal_to_fmpy():
    compared, ended_early, refused, discarding, other_interfaces = [], [], [], [], []
    columns = {"compared bit for bit": 0, "of a type fmpy does not record": 0}
    for name in foreign_fmus.names():
        fmu = foreign_fmus.build(name)
        if name in MALFORMED:
            _refused(name, fmu)
            refused.append(name)
            continue
        md = read_model_description(str(fmu), validate=False)
        if md.coSimulation is None:
            other_interfaces.append(name)                     # Model Exchange or Scheduled Execution only
            continue
        if name in DISCARDING:
            start, stop, step = _experiment(md)
            with pytest.raises(SimulationError) as info:
                Simulation(System({"a": fmu}), step, stop, start_time=start).run()
            assert str(info.value) == DISCARDING[name]
            discarding.append(name)
            continue
        result, ref, stop, n_columns, extra = _compare(fmu, md)
        compared.append(name)
        columns["compared bit for bit"] += n_columns
        columns["of a type fmpy does not record"] += len(extra)
        if ref["time"][-1] < stop:                             # the FMU asked to end the run: same last time
            assert result.note and result.time[-1] == ref["time"][-1], (name, result.note)
            ended_early.append(name)
        else:
            assert result.note is None and result.time[-1] == stop, name
    print(f"{len(compared)} FMUs compared ({len(ended_early)} ending early), {len(refused)} refused, "
          f"{len(discarding)} discarding, {len(other_interfaces)} of other interfaces; columns: {columns}")
    assert len(compared) >= 14 and "all_types3" in compared, compared
    assert columns["compared bit for bit"] >= 30 and columns["of a type fmpy does not record"] >= 2, columns
    assert {"terminator", "terminator3"} <= set(ended_early) and len(ended_early) >= 2, ended_early
    assert sorted(refused) == sorted(MALFORMED) and discarding == sorted(DISCARDING)
    assert len(other_interfaces) >= 5, other_interfaces           # the ME balls and oscillators, scheduled3
