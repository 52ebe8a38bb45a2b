"""Staleness of the arm's FMUs by a hash of every input of their build (cosim/build_inputs.py), never by
file times: a changed source, fmikit/native/libm included, a changed flag, platform or toolkit version
makes an FMU stale; a touched but unchanged file, or a built FMU older than its sources, does not; an
FMU whose bytes are not the ones built is stale."""
import os
from pathlib import Path

import pytest

from cosim import build, build_inputs, native_build
from cosim.fmu_specs import FMU_DIR, SPECS

import fmikit.native
from fmikit.toolchain import fmi_headers

NATIVE = Path(fmikit.native.__file__).resolve().parent
LIBM = sorted(p for p in (NATIVE / "libm").rglob("*") if p.is_file())
NATIVE_PLATFORMS = ("linux64", "win64")      # those of the session's fmus/native/ (tests/conftest.py)


def test_every_file_of_the_native_layer_libm_and_compiler_is_an_input_of_each_native_fmu():
    assert len(LIBM) > 20 and any(p.suffix == ".c" for p in LIBM) and any(p.suffix == ".h" for p in LIBM)
    layer = sorted((NATIVE / "cs").glob("*.[ch]"))
    compiler = sorted((NATIVE.parent / "compiler").glob("*.py"))
    headers = sorted(Path(fmi_headers()).glob("fmi2*.h"))
    assert layer and compiler and headers
    for name in SPECS:
        files = {p.resolve() for p in native_build.source_files(name)}
        missing = [p for p in LIBM + layer + compiler + headers if p.resolve() not in files]
        assert missing == [], (name, missing)


def test_a_flag_a_platform_an_fmi_version_or_the_toolkit_version_changes_the_inputs(monkeypatch):
    name = "ProposedANFTSMC"
    base = native_build.inputs(name, NATIVE_PLATFORMS)
    assert native_build.inputs(name, ("win64", "linux64")) == base            # a set of platforms
    assert native_build.inputs(name, ("linux64",)) != base
    assert native_build.inputs(name, NATIVE_PLATFORMS, fmi_version=3) != base
    import fmikit.native.cs.build as cs_build
    monkeypatch.setattr(cs_build, "CFLAGS", cs_build.CFLAGS + ("-ffast-math",))
    assert native_build.inputs(name, NATIVE_PLATFORMS) != base
    monkeypatch.undo()
    python = build.inputs(name)
    version = build_inputs._version
    monkeypatch.setattr(build_inputs, "_version", lambda p: "0.0.0" if p == "fmikit" else version(p))
    assert native_build.inputs(name, NATIVE_PLATFORMS) != base and build.inputs(name) != python


def _changed(monkeypatch, path):
    """Every read of ``path`` (by the digest) sees one more line: the file changed, on disk it did not."""
    read = Path.read_bytes
    target = path.resolve()
    monkeypatch.setattr(Path, "read_bytes", lambda self: read(self) + (b"\n/* changed */\n" if self.resolve() == target else b""))


def _touched(path):
    """Set ``path``'s times 1000 s ahead (content unchanged); returns the undo."""
    st = path.stat()
    os.utime(path, ns=(st.st_atime_ns, st.st_mtime_ns + 10 ** 12))
    return lambda: os.utime(path, ns=(st.st_atime_ns, st.st_mtime_ns))


@pytest.mark.parametrize("libm_file", [LIBM[0].name, "sin_base.c", "fmikit_libm.h"])
def test_a_changed_libm_file_makes_every_native_fmu_stale_a_touched_one_none(native_fmus, monkeypatch, libm_file):
    path = next(p for p in LIBM if p.name == libm_file)
    assert not [n for n in SPECS if native_build.is_stale(n, FMU_DIR, NATIVE_PLATFORMS)]       # built just now
    undo = _touched(path)
    try:
        assert not [n for n in SPECS if native_build.is_stale(n, FMU_DIR, NATIVE_PLATFORMS)]
    finally:
        undo()
    _changed(monkeypatch, path)
    assert [n for n in SPECS if native_build.is_stale(n, FMU_DIR, NATIVE_PLATFORMS)] == list(SPECS)


def test_a_python_fmu_is_stale_when_its_model_source_changes_not_when_it_is_touched(fmus, monkeypatch):
    from fmikit.builder import load_spec
    module, _spec = load_spec(SPECS["SFSMC21"])
    source = Path(module.__file__)
    assert not build.is_stale("SFSMC21")
    undo = _touched(source)
    try:
        assert not build.is_stale("SFSMC21")
    finally:
        undo()
    _changed(monkeypatch, source)
    assert build.is_stale("SFSMC21") and not build.is_stale("RobotArmPlant")


def test_an_fmu_that_is_not_the_one_recorded_or_has_no_record_is_stale(tmp_path):
    fmu = tmp_path / "X.fmu"
    fmu.write_bytes(b"built")
    src = tmp_path / "src.c"
    src.write_text("int x;\n")
    inputs = build_inputs.digest([src], flags=["-O2"])
    assert not build_inputs.is_current(fmu, inputs)                              # no record
    build_inputs.record(fmu, inputs)
    assert build_inputs.is_current(fmu, inputs)
    os.utime(fmu, (0, 0))                                                         # older than its sources
    assert build_inputs.is_current(fmu, inputs)
    assert not build_inputs.is_current(fmu, build_inputs.digest([src], flags=["-O3"]))
    src.write_text("int y;\n")
    assert not build_inputs.is_current(fmu, build_inputs.digest([src], flags=["-O2"]))
    fmu.write_bytes(b"another build")
    assert not build_inputs.is_current(fmu, inputs)
