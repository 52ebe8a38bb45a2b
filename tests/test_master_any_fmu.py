"""The master runs any FMU the standard allows and refuses a broken one in one line: FMI 3.0 arrays sized by
a structural parameter (tests/foreign_fmus/structural_arrays3) bit-equal to fmpy.simulate_fmu, recorders with
no Real column, simulate()'s default of every output; malformed archives and descriptions, a missing or
unloadable binary are one ConfigurationError line from System, Simulation, simulate and the CLI."""
import re
import subprocess
import sys
import zipfile

import numpy as np
import pytest
from fmpy import simulate_fmu

import foreign_fmus
from fmikit.master import ConfigurationError, Simulation, System, simulate

ELEMENTS = ["x[1]", "x[2]", "x[3]", "M[1,1]", "M[1,2]", "M[2,1]", "M[2,2]", "M[3,1]", "M[3,2]"]


def test_arrays_sized_by_a_structural_parameter_run_bit_equal_to_fmpy():
    """n = 3 (the UInt64 structural parameter's start) sizes u[n], x[n], M[n, 2]; every element bit-equal."""
    fmu = foreign_fmus.build("structural_arrays3")
    system = System({"a": fmu}, allow_unconnected=True)
    assert system.outputs() == [f"a.{e}" for e in ELEMENTS]
    assert system.elements("a", "u") == ["u[1]", "u[2]", "u[3]"]
    r = Simulation(system, 0.1, 1.0, record=system.outputs(), step_sizes="differences").run()
    ref = simulate_fmu(str(fmu), output_interval=0.1, stop_time=1.0)
    assert len(r) == len(ref) == 11 and r.time.tobytes() == ref["time"].tobytes()
    got = np.column_stack([r[f"a.{e}"] for e in ELEMENTS])
    want = np.column_stack([ref["x"], ref["M"].reshape(11, 6)])
    assert got.tobytes() == want.tobytes()
    assert r["a.x[3]"][-1] == pytest.approx(6.0) and r["a.M[2,2]"][-1] == 4.0


def test_arrays_sized_by_a_structural_parameter_connect_whole():
    """a.x -> b.u, whole arrays of n = 3: b.M[i, 2] = gain b.u[i] = gain a.x[i] at every point (direct
    feedthrough from u, ordered by the dependencies)."""
    fmu = foreign_fmus.build("structural_arrays3")
    system = System({"a": fmu, "b": fmu}, [("a.x", "b.u")], allow_unconnected=["a.u"])
    assert [c[1][1] for c in system.connections] == ["u[1]", "u[2]", "u[3]"]
    r = Simulation(system, 0.1, 1.0, record=["a.x[2]", "b.M[2,2]", "b.u[2]"]).run()
    np.testing.assert_array_equal(r["b.u[2]"], r["a.x[2]"])
    np.testing.assert_array_equal(r["b.M[2,2]"], 2.0 * r["a.x[2]"])
    assert r["a.x[2]"][-1] == pytest.approx(4.0)


def test_the_structural_parameter_is_not_set_by_the_master():
    fmu = foreign_fmus.build("structural_arrays3")
    with pytest.raises(ConfigurationError, match=r"parameter a\.n: causality 'structuralParameter' cannot be set "
                                                 r"\(only parameters and inputs\)"):
        System({"a": fmu}, parameters={"a": {"n": 4}}, allow_unconnected=True)


def test_a_recorder_with_no_real_column_runs_in_both_loops():
    """Nothing recorded but the time (C loop), or only an Integer output (Python loop): rows of every point."""
    term = foreign_fmus.build("terminator")
    for native in (True, False):
        sim = Simulation(System({"t": term}), 0.5, 5.0, record=[], native_loop=native)
        r = sim.run()
        assert r.names == [] and len(r) == 11 and r.data.shape == (11, 0)
    ball = foreign_fmus.build("bouncing_ball_me")
    r = Simulation(System({"b": ball}), 0.01, 3.0, record=["b.bounces"]).run()
    assert r.names == [] and list(r.columns) == ["b.bounces"] and r["b.bounces"][-1] == 11


def test_simulate_records_every_output_by_default():
    r = simulate({"b": foreign_fmus.build("bouncing_ball_me3")}, step=0.01, stop_time=1.0)
    assert r.names == ["b.h", "b.v"] and list(r.columns) == ["b.bounces"] and len(r) == 101


@pytest.fixture(scope="module")
def broken(tmp_path_factory):
    """Broken copies of terminator: {what: (path, the one line expected, by regex)}."""
    d = tmp_path_factory.mktemp("broken")
    good = foreign_fmus.build("terminator")
    with zipfile.ZipFile(good) as z:
        xml, so = z.read("modelDescription.xml").decode(), z.read("binaries/linux64/terminator.so")

    def fmu(name, description=None, binary=so, raw=None):
        path = d / f"{name}.fmu"
        if raw is not None:
            path.write_bytes(raw)
            return path
        with zipfile.ZipFile(path, "w") as z:
            if description is not None:
                z.writestr("modelDescription.xml", description)
            if binary is not None:
                z.writestr("binaries/linux64/terminator.so", binary)
        return path

    return {
        "not a zip": (fmu("not_zip", raw=b"no zip"), r"not_zip\.fmu: not a zip archive: File is not a zip file$"),
        "no description": (fmu("no_description"), r"no_description\.fmu: the archive has no modelDescription\.xml at "
                                                  r"its root$"),
        "malformed": (fmu("malformed", xml[:200]), r"malformed\.fmu: modelDescription\.xml is not well-formed XML: "),
        "FMI 1.0": (fmu("fmi1", xml.replace('fmiVersion="2.0"', 'fmiVersion="1.0"')),
                    r"fmi1\.fmu: fmiVersion '1\.0' is neither 2\.0 nor 3\.0 \(fmikit reads FMI 2\.0 and FMI 3\.0 "
                    r"FMUs\)$"),
        "no guid": (fmu("no_guid", re.sub(r' guid="[^"]*"', "", xml)),
                    r"no_guid\.fmu: modelDescription\.xml: <fmiModelDescription> has no guid$"),
        "no modelIdentifier": (fmu("no_identifier", xml.replace(' modelIdentifier="terminator"', "")),
                               r"no_identifier\.fmu: modelDescription\.xml: <CoSimulation> has no modelIdentifier$"),
        "huge value reference": (fmu("huge_vr", xml.replace('valueReference="1"', 'valueReference="4294967296"')),
                                 r"huge_vr\.fmu: modelDescription\.xml: variable 'stopRequestTime' has no "
                                 r"valueReference that is an unsigned 32-bit number: '4294967296'$"),
        "no type element": (fmu("no_type", xml.replace('<Real start="8.8"/>', "")),
                            r"no_type\.fmu: modelDescription\.xml: variable 'stopRequestTime' has no type element "
                            r"\(<Real>, <Integer>, \.\.\.\)$"),
        "structure": (fmu("structure", xml.replace('<Unknown index="1"/>', '<Unknown index="1" dependencies="3"/>')),
                      r"structure\.fmu: modelDescription\.xml: ModelStructure: <Outputs><Unknown index='1'> names "
                      r"'3', no index of ModelVariables \(1 to 2\)$"),
        "no interface": (fmu("no_interface", re.sub(r"<CoSimulation[^>]*/>", "", xml)),
                         r"no_interface\.fmu implements neither Co-Simulation nor Model Exchange"),
        "no binary": (fmu("no_binary", xml, binary=None),
                      r"no_binary\.fmu has no binary for this platform \(binaries/linux64/terminator\.so is missing\)"),
        "bad binary": (fmu("bad_binary", xml, binary=b"\x7fELF not really"),
                       r"the binary of bad_binary\.fmu cannot be loaded: .*file too short"),
    }


@pytest.mark.parametrize("what", ["not a zip", "no description", "malformed", "FMI 1.0", "no guid",
                                  "no modelIdentifier", "huge value reference", "no type element", "structure",
                                  "no interface", "no binary", "bad binary"])
def test_a_broken_fmu_is_one_configuration_error_line(what, broken, tmp_path):
    path, expected = broken[what]
    with pytest.raises(ConfigurationError) as info:
        simulate({"t": path}, step=0.1, stop_time=1.0)
    text = str(info.value)
    assert "\n" not in text and text.startswith("instance 't': ") and re.search(expected, text), text
    r = subprocess.run([sys.executable, "-m", "fmikit.master", f"t={path}", "--step", "0.1", "--stop", "1"],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 2 and r.stdout == "" and r.stderr.count("\n") == 1
    assert r.stderr.startswith("error: instance 't': ") and re.search(expected, r.stderr), r.stderr


def test_a_binary_removed_under_the_same_path_is_seen(tmp_path):
    """The binary check remembers each FMU file it read (a campaign instantiates the same files in every run)
    by its size and time: the same path rewritten without its binary is one line again, not a stale pass."""
    path = tmp_path / "same.fmu"
    path.write_bytes(foreign_fmus.build("terminator").read_bytes())
    assert len(simulate({"t": path}, step=0.1, stop_time=1.0)) == 11        # the check read it and passed
    with zipfile.ZipFile(foreign_fmus.build("terminator")) as src:
        members = {m: src.read(m) for m in src.namelist()}
    assert "binaries/linux64/terminator.so" in members
    with zipfile.ZipFile(path, "w") as dst:
        for member, data in members.items():
            if not member.startswith("binaries/"):
                dst.writestr(member, data)
    with pytest.raises(ConfigurationError, match=r"same\.fmu has no binary for this platform"):
        simulate({"t": path}, step=0.1, stop_time=1.0)


def _terminator_with(tmp_path, name, pattern, replacement):
    """tests/foreign_fmus/terminator with ``pattern`` of its description replaced."""
    path = tmp_path / f"{name}.fmu"
    with zipfile.ZipFile(foreign_fmus.build("terminator")) as src, zipfile.ZipFile(path, "w") as dst:
        for member in src.namelist():
            data = src.read(member)
            if member == "modelDescription.xml":
                data = re.sub(pattern, replacement, data.decode()).encode()
            dst.writestr(member, data)
    return path


def test_the_cli_runs_the_default_experiment(tmp_path):
    """Without --step, --stop and --start the command line runs the first FMU's DefaultExperiment, its start
    time included (as fmpy.simulate_fmu does): the rows fmpy gives."""
    fmu = _terminator_with(tmp_path, "experiment", r"<DefaultExperiment [^>]*/>",
                           '<DefaultExperiment startTime="0.5" stopTime="2" stepSize="0.25"/>')
    csv = tmp_path / "rows.csv"
    r = subprocess.run([sys.executable, "-m", "fmikit.master", f"t={fmu}", "--csv", str(csv)], capture_output=True,
                       text=True, timeout=300)
    assert (r.returncode, r.stderr, r.stdout) == (0, "", "7 rows, last at t=2; columns: time, t.x\n")
    ref = simulate_fmu(str(fmu), output=["x"])
    rows = np.loadtxt(csv, delimiter=",", skiprows=1, ndmin=2)
    assert rows[:, 0].tolist() == ref["time"].tolist() == [0.5, 0.75, 1.0, 1.25, 1.5, 1.75, 2.0]
    assert rows[:, 1].tolist() == ref["x"].tolist()


@pytest.mark.parametrize("attribute, text", [("stopTime", "abc"), ("stepSize", "INF"), ("stopTime", "NaN"),
                                             ("startTime", "abc")])
def test_the_cli_names_a_default_experiment_number_that_is_none(attribute, text, tmp_path):
    """--step / --stop / --start default to the DefaultExperiment: a number there that is no finite number is
    one line naming it (exit 2), not Python's float() error."""
    path = _terminator_with(tmp_path, "odd_experiment", rf'{attribute}="[^"]*"', f'{attribute}="{text}"')
    r = subprocess.run([sys.executable, "-m", "fmikit.master", f"t={path}"], capture_output=True, text=True,
                       timeout=300)
    option = {"stopTime": "--stop", "stepSize": "--step", "startTime": "--start"}[attribute]
    assert (r.returncode, r.stdout) == (2, "")
    assert r.stderr == (f"error: instance 't': the DefaultExperiment's {attribute} '{text}' is not a finite number "
                        f"(give {option})\n")
