"""The builder in a process that has run a Python FMU: the FMU's binary imports its bundled copy of the
model from its extraction folder (under a module name of its own), and a later build of the same model
from its source folder bundles the source folder's files, not the FMU's copy."""
import sys
from pathlib import Path

from fmpy import read_model_description

from fmikit import binding
from fmikit.builder import build_fmu, bundled_sources, load_spec
from test_native_compiler import readme_modules


def test_a_build_after_a_python_fmu_ran_in_this_process_bundles_the_source_folder(tmp_path, monkeypatch):
    first, second = tmp_path / "first", tmp_path / "second"
    first.mkdir()
    second.mkdir()
    readme_modules(first)
    monkeypatch.syspath_prepend(str(first))
    fmu = build_fmu("room:SPEC", tmp_path / "out")
    md = read_model_description(str(fmu))
    inst = binding.instance("i", fmu, md, binding.callbacks(binding.MessageSink(forward=False)), False)
    try:
        assert inst.enter_initialization(0.0, None)[0] == binding.OK
        extracted = [Path(m.__file__).parent for n, m in list(sys.modules.items())
                     if n.startswith("_fmikit_Room_") and "." not in n and getattr(m, "__file__", None)]
        assert extracted, "the FMU's entry module was not imported in this process"
        readme_modules(second)
        monkeypatch.syspath_prepend(str(second))
        module, _spec = load_spec("room:SPEC")
        bundled = {name: path for name, path in bundled_sources(module)}
        assert bundled["room.py"] == (second / "room.py").resolve(), bundled
        assert not [p for p in bundled.values() if any(e in p.parents for e in extracted)], bundled
    finally:
        inst.free()
        for name in ("room", "thermostat"):        # this test's imports of the guide: forgotten
            sys.modules.pop(name, None)
