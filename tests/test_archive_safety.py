"""One reader of FMU archives (fmikit.archive) for the binding's extraction, the master, fmikit.check and
fmikit.conformance: a member whose path would leave the extraction folder ("zip slip", the corpus's
tests/foreign_fmus/zip_slip) is refused before anything is extracted, in one line, and nothing is written
outside (nor inside) a folder."""
import os
import shutil
import subprocess
import sys
import tempfile
import zipfile

import pytest

import foreign_fmus
from fmikit import archive, binding
from fmikit.conformance import Malformed, open_fmu
from fmikit.master import ConfigurationError, Simulation, System, simulate

MEMBER = "resources/../../zip_slip_escaped.txt"
LINE = (f"the archive member {MEMBER!r} would be written outside the folder the FMU is extracted to: refused, "
        "nothing extracted")


@pytest.mark.parametrize("name, escapes", [
    ("resources/../../x", True), ("../x", True), ("/etc/x", True), ("\\x", True), ("C:/x", True),
    ("resources\\..\\..\\x", True), ("a/../../x", True),
    ("resources/a/../b", False), ("binaries/linux64/m.so", False), ("modelDescription.xml", False),
    ("a/..b", False),
])
def test_which_member_paths_escape(name, escapes):
    assert archive._escapes(name) is escapes


@pytest.fixture
def slip(tmp_path):
    """A copy of the corpus's zip_slip in its own folder, and a temporary folder the extraction would use."""
    folder = tmp_path / "fmus"
    folder.mkdir()
    fmu = folder / "zip_slip.fmu"
    shutil.copy(foreign_fmus.build("zip_slip"), fmu)
    temp = tmp_path / "tmp"
    temp.mkdir()
    return fmu, temp


def _written(tmp_path, fmu):
    """Every file under tmp_path but the FMU."""
    return sorted(str(p.relative_to(tmp_path)) for p in tmp_path.rglob("*") if p.is_file() and p != fmu)


def test_the_binding_extracts_nothing_of_a_zip_slip(slip, tmp_path, monkeypatch):
    fmu, temp = slip
    monkeypatch.setattr(tempfile, "tempdir", str(temp))        # the extraction folder would be made here
    with pytest.raises(archive.ArchiveError) as info:
        binding.extraction(fmu)
    assert info.value.line == LINE and info.value.part == "distribution"
    assert list(temp.iterdir()) == [] and _written(tmp_path, fmu) == []


def test_the_master_refuses_a_zip_slip_in_one_line_and_writes_nothing(slip, tmp_path, monkeypatch):
    fmu, temp = slip
    monkeypatch.setattr(tempfile, "tempdir", str(temp))
    for run in (lambda: System({"z": fmu}), lambda: simulate({"z": fmu}, step=0.1, stop_time=1.0)):
        with pytest.raises(ConfigurationError) as info:
            run()
        assert str(info.value) == f"instance 'z': zip_slip.fmu: {LINE}"
    r = subprocess.run([sys.executable, "-m", "fmikit.master", f"z={fmu}", "--step", "0.1", "--stop", "1"],
                       capture_output=True, text=True, timeout=300, env={**os.environ, "TMPDIR": str(temp)})
    assert (r.returncode, r.stdout, r.stderr) == (2, "", f"error: instance 'z': zip_slip.fmu: {LINE}\n")
    assert list(temp.iterdir()) == [] and _written(tmp_path, fmu) == []


def test_an_fmu_that_became_a_zip_slip_after_its_system_was_read_is_refused_at_extraction(tmp_path, monkeypatch):
    """The System read a sound FMU; the file is replaced before the Simulation extracts it: the binding's
    extraction refuses it (one ConfigurationError line), and no extraction folder is left."""
    fmu = tmp_path / "terminator.fmu"
    shutil.copy(foreign_fmus.build("terminator"), fmu)
    system = System({"t": fmu})
    with zipfile.ZipFile(fmu, "a") as z:
        z.writestr(MEMBER, "written outside the extraction folder\n")
    temp = tmp_path / "tmp"
    temp.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(temp))
    with pytest.raises(ConfigurationError) as info:
        Simulation(system, 0.1, 1.0).run()
    assert str(info.value) == f"instance 't': terminator.fmu: {LINE}"
    assert list(temp.iterdir()) == [] and _written(tmp_path, fmu) == []


def test_check_and_conformance_read_it_through_the_same_reader(slip):
    fmu, _temp = slip
    with pytest.raises(Malformed) as info:
        open_fmu(fmu)
    assert isinstance(info.value, archive.ArchiveError)
    assert info.value.text() == f"{LINE} (FMI 2.0 §2.3)"


_FMI3 = ('<fmiModelDescription fmiVersion="3.0" modelName="m" instantiationToken="{t}">'
         '<CoSimulation modelIdentifier="m"/><ModelVariables>'
         '<Float64 name="time" valueReference="0" causality="independent" variability="continuous"/>'
         '<UInt64 name="n" valueReference="1" causality="structuralParameter" variability="fixed" start="2"/>'
         '<Float64 name="y" valueReference="2" causality="output" variability="continuous">DIMS</Float64>'
         '</ModelVariables><ModelStructure><Output valueReference="2"/></ModelStructure></fmiModelDescription>')


@pytest.mark.parametrize("change, part, line", [
    (("DIMS", '<Dimension valueReference="1"/>'), None, None),
    (("DIMS", '<Dimension start="2"/>'), None, None),
    (("DIMS", '<Dimension start="x"/>'), "model-variables", "variable 'y': its <Dimension start='x'> is not a size"),
    (("DIMS", '<Dimension valueReference="7"/>'), "model-variables",
     "variable 'y': its <Dimension valueReference='7'> names no variable"),
    (('start="2"', 'start="two"'), "model-variables",
     "variable 'y': its <Dimension valueReference='1'> names 'n', whose start 'two' is not a size"),
    (('<Output valueReference="2"/>', '<Output valueReference="2" dependencies="1 9"/>'), "model-structure",
     "ModelStructure: <Output valueReference='2'> names '9', no variable's value reference"),
    ((' instantiationToken="{t}"', ""), "description", "<fmiModelDescription> has no instantiationToken"),
    (('valueReference="2" causality', 'valueReference="-2" causality'), "model-variables",
     "variable 'y' has no valueReference that is an unsigned 32-bit number: '-2'"),
])
def test_an_fmi3_description_no_reader_can_take_is_one_line_naming_what(change, part, line):
    xml = _FMI3.replace(*change).replace("DIMS", '<Dimension valueReference="1"/>').encode()
    if line is None:
        assert archive.description_version(xml) == 3
        return
    with pytest.raises(archive.ArchiveError) as info:
        archive.description_version(xml)
    assert (info.value.line, info.value.part, info.value.version) == (f"modelDescription.xml: {line}", part, 3)
