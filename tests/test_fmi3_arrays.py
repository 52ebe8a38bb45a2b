"""Array variables (fmikit.spec ``dimensions``): one declaration, the FMI 2.0 description's scalars
``q[1]``, ``q[2]`` and the FMI 3.0 description's Float64[2] (``<Dimension>``) with the same value
references, a Python FMU that runs them, and the master connecting an array's scalars."""
import ctypes
import math
import xml.etree.ElementTree as ET
import zipfile

import numpy as np
import pytest
from fmpy.validation import validate_fmu

from array_fmus import SINK, SOURCE
from conftest import host_runtime
from fmikit.master import ConfigurationError, Simulation, System
from fmikit.modeldescription import time_value_reference, write
from fmikit.spec import FmuSpec, Input, Output, SpecError, scalar_names


def _validate(xml, tmp_path):
    (tmp_path / "modelDescription.xml").write_bytes(xml)
    return validate_fmu(str(tmp_path))


def _variables(xml):
    return ET.fromstring(xml).find("ModelVariables")


def test_scalar_names_are_row_major_and_one_based():
    assert scalar_names("q", (2,)) == ["q[1]", "q[2]"]
    assert scalar_names("m", (2, 3)) == ["m[1,1]", "m[1,2]", "m[1,3]", "m[2,1]", "m[2,2]", "m[2,3]"]
    for bad in ((0,), (2, -1), (1.5,), (True,)):
        with pytest.raises(SpecError, match="dimensions"):
            Input("u", dimensions=bad)


@pytest.mark.parametrize("spec", [SOURCE, SINK], ids=lambda s: s.model_identifier)
def test_both_descriptions_validate_and_agree_on_value_references(spec, tmp_path):
    """fmpy validates both; the FMI 2.0 description lists each array as its scalars (consecutive value
    references), the FMI 3.0 one the array with its Dimension, at the value reference of its first
    scalar, and its other variables at the FMI 2.0 value references."""
    xml2, xml3 = write(spec, 2), write(spec, 3)
    for version, xml in ((2, xml2), (3, xml3)):
        (tmp_path / str(version)).mkdir()
        assert _validate(xml, tmp_path / str(version)) == [], version
    vr2 = {sv.get("name"): int(sv.get("valueReference")) for sv in _variables(xml2)}
    vars3 = {v.get("name"): v for v in _variables(xml3)}
    refs = spec.value_references()
    for v in spec.variables:
        assert int(vars3[v.name].get("valueReference")) == refs[v.name]
        dims = [int(d.get("start")) for d in vars3[v.name].findall("Dimension")]
        assert dims == list(v.dimensions)
        names = scalar_names(v.name, v.dimensions) if v.dimensions else [v.name]
        assert [vr2[n] for n in names] == list(range(refs[v.name], refs[v.name] + v.size))
        assert v.name not in vr2 or not v.dimensions
    assert len(vr2) == time_value_reference(spec) == int(vars3["time"].get("valueReference"))


def test_dependencies_of_an_array_are_those_of_its_scalars():
    """FMI 2.0: s depends on u[1] and u[2] (indices 1 and 2); FMI 3.0: on u (value reference 0)."""
    ms2 = ET.fromstring(write(SINK, 2)).find("ModelStructure/Outputs")
    assert [(u.get("index"), u.get("dependencies")) for u in ms2] == [("3", "1 2"), ("4", "")]
    ms3 = ET.fromstring(write(SINK, 3)).find("ModelStructure")
    assert [(o.get("valueReference"), o.get("dependencies")) for o in ms3.findall("Output")] == [("2", "0"),
                                                                                               ("3", "")]
    assert _variables(write(SINK, 3)).find("Float64").get("start") == "0.0 0.0"


def _array_fmus(tmp_path_factory, fmi_version):
    """{"src", "sink"}: the Python FMUs of SOURCE and SINK in FMI ``fmi_version``, for this machine."""
    from fmikit.builder import build_fmu
    out = tmp_path_factory.mktemp(f"array_fmus{fmi_version}")
    return {name: build_fmu(f"array_fmus:{attr}", out, runtime=host_runtime(fmi_version), fmi_version=fmi_version)
            for name, attr in (("src", "SOURCE"), ("sink", "SINK"))}


@pytest.fixture(scope="module")
def python_fmus(tmp_path_factory):
    return _array_fmus(tmp_path_factory, 2)


def test_python_fmus_run_arrays_as_scalars_through_the_master(python_fmus):
    """The Python FMUs (FMI 2.0): the master connects the source's array output to the sink's array input
    through the scalarized names; s is u[1] + 2 u[2] of the source's values at the FMUs' own times, bit for
    bit, and the core saw the array's scalars in their order (a swap would change s)."""
    for fmu in python_fmus.values():
        assert validate_fmu(str(fmu)) == []
    system = System(python_fmus, [("src.q[1]", "sink.u[1]"), ("src.q[2]", "sink.u[2]")])
    h, n = 1e-2, 100
    result = Simulation(system, h, n * h, record=["src.q[1]", "src.q[2]", "sink.s"]).run()
    times = [0.0] + [k * h + h for k in range(n)]       # the FMU's time after each step: t_k + h
    q1 = np.array([math.sin(3.0 * t) for t in times])
    q2 = np.array([math.cos(3.0 * t) for t in times])
    assert result["src.q[1]"].tobytes() == q1.tobytes() and result["src.q[2]"].tobytes() == q2.tobytes()
    assert result["sink.s"].tobytes() == (q1 + 2.0 * q2).tobytes()


def _description_only(tmp_path, specs):
    """FMUs holding only their FMI 3.0 description (the master reads it before anything runs)."""
    fmus = {}
    for inst, spec in specs.items():
        fmus[inst] = tmp_path / f"{spec.model_identifier}.fmu"
        with zipfile.ZipFile(fmus[inst], "w") as z:
            z.writestr("modelDescription.xml", write(spec, 3))
    return fmus


WIDE_SINK = FmuSpec("WideSink", model=lambda p: None, inputs=[Input("u", "rad", dimensions=(3,))],
                    outputs=[Output("s", "rad", depends=("u",))], eager_outputs=False)


def test_the_master_names_both_arrays_of_a_size_mismatch(tmp_path):
    """A Float64[2] to a Float64[3], or a whole array to a scalar: a ConfigurationError naming both."""
    fmus = _description_only(tmp_path, {"src": SOURCE, "sink": WIDE_SINK, "sink2": SINK})
    with pytest.raises(ConfigurationError, match=r"size mismatch \(src\.q has 2 value\(s\), sink\.u 3"):
        System(fmus, [("src.q", "sink.u")], allow_unconnected=True)
    with pytest.raises(ConfigurationError, match=r"size mismatch \(src\.q has 2 value\(s\), sink2\.u\[1\] 1"):
        System(fmus, [("src.q", "sink2.u[1]")], allow_unconnected=True)


def test_an_fmi3_array_input_is_connected_whole_or_not_at_all(tmp_path):
    """Its elements are set in one call: one element connected and not the other is refused by name;
    an array is recorded by its elements' names."""
    fmus = _description_only(tmp_path, {"src": SOURCE, "sink": SINK})
    with pytest.raises(ConfigurationError, match=r"array input sink\.u is set whole: connect its elements "
                                                 r"sink\.u\[2\] too"):
        System(fmus, [("src.q[1]", "sink.u[1]")], allow_unconnected=True)
    system = System(fmus, [("src.q", "sink.u")])
    assert system.connections == [(("src", "q[1]"), ("sink", "u[1]")), (("src", "q[2]"), ("sink", "u[2]"))]
    with pytest.raises(ConfigurationError, match=r"src\.q is an array.*name its elements src\.q\[1\], src\.q\[2\]"):
        Simulation(system, 1e-2, 1e-1, record=["src.q"])


@pytest.fixture(scope="module")
def python_fmus3(tmp_path_factory):
    return _array_fmus(tmp_path_factory, 3)


RECORD = ["src.q[1]", "src.q[2]", "sink.u[1]", "sink.u[2]", "sink.s", "sink.integral"]


def _run(fmus, connections, native_loop):
    h, n = 1e-2, 50
    result = Simulation(System(fmus, connections), h, n * h, record=RECORD, native_loop=native_loop).run()
    return {name: result[name].tobytes() for name in RECORD}


BY_SCALARS = [("src.q[1]", "sink.u[1]"), ("src.q[2]", "sink.u[2]")]


@pytest.mark.parametrize("native_loop", [False, True], ids=["python-loop", "c-loop"])
@pytest.mark.parametrize("versions, connections", [
    ((3, 3), [("src.q", "sink.u")]),             # array to array: one get of 2 values, one set
    ((3, 3), BY_SCALARS),                        # the same through the elements' names
    ((3, 2), BY_SCALARS),                        # an FMI 3.0 array to FMI 2.0 scalars
    ((2, 3), BY_SCALARS),                        # FMI 2.0 scalars into an FMI 3.0 array
], ids=["fmi3-array-to-array", "fmi3-by-elements", "fmi3-to-fmi2", "fmi2-to-fmi3"])
def test_fmi3_arrays_run_bit_identical_to_the_fmi2_scalars(python_fmus, python_fmus3, versions,
                                                           connections, native_loop):
    """Every mix of FMI 3.0 arrays and FMI 2.0 scalars records the same bits as the all-FMI 2.0 system
    (s = u[1] + 2 u[2]: a swap of the elements, or a lost one, changes s and its integral)."""
    by = {2: python_fmus, 3: python_fmus3}
    fmus = {inst: by[v][inst] for inst, v in zip(("src", "sink"), versions)}
    reference = _run(python_fmus, BY_SCALARS, native_loop=False)
    assert _run(fmus, connections, native_loop) == reference


def test_an_fmi3_array_is_one_get_and_one_set_of_its_values(python_fmus3):
    """src.q to sink.u: one fmi3GetFloat64 of q's value reference with 2 values into the buffer the one
    fmi3SetFloat64 of u reads (no gather)."""
    sim = Simulation(System(python_fmus3, [("src.q", "sink.u")]), 1e-2, 1e-1, record=["sink.s"])
    (stage,) = sim.layout.dependency_stages()
    (get,), (put,) = stage.reads, stage.writes
    assert (get.inst, get.function, list(get.vrs), get.n_values) == ("src", "fmi3GetFloat64",
                                                                           [SOURCE.value_references()["q"]], 2)
    assert (put.inst, put.function, list(put.vrs), put.n_values) == ("sink", "fmi3SetFloat64",
                                                                           [SINK.value_references()["u"]], 2)
    assert ctypes.addressof(get.buf) == ctypes.addressof(put.buf) and not stage.moves and not stage.takes


def test_the_fmi3_binary_reads_an_array_whole_and_refuses_a_wrong_count(python_fmus3):
    """fmi3Get/SetFloat64 on the array's value reference: its elements; a count that is not the
    variables' is fmi3Error naming it, so is the value reference of a later element."""
    from fmpy import extract, read_model_description
    from fmpy.fmi3 import FMU3Slave
    md = read_model_description(str(python_fmus3["sink"]))
    messages = []
    fmu = FMU3Slave(guid=md.guid, unzipDirectory=extract(str(python_fmus3["sink"])),
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="sink")
    fmu.instantiate(loggingOn=True, logMessage=lambda env, status, category, message:
                    messages.append(message.decode()))
    try:
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        fmu.setFloat64([0], [1.0, 5.0])
        assert fmu.getFloat64([0, 2], 3) == [1.0, 5.0, 11.0]
        for bad in (lambda: fmu.setFloat64([0], [1.0]), lambda: fmu.getFloat64([0, 2], 2),
                    lambda: fmu.getFloat64([1], 1)):
            with pytest.raises(Exception, match="fmi3Error|status 3"):
                bad()
        assert [m.removeprefix("sink: ") for m in messages[-3:]] == [
            "fmi3SetFloat64: 1 values for 1 value references whose variables hold 2 values (an array "
            "variable holds all its elements)",
            "fmi3GetFloat64: 2 values for 2 value references whose variables hold 3 values (an array "
            "variable holds all its elements)",
            "fmi3GetFloat64: value reference 1 is element 2 of the array u (value reference 0), not an FMI "
            "3.0 variable: the array's value reference reads and writes all its elements"]
    finally:
        fmu.freeInstance()


def test_a_spec_without_arrays_has_the_same_scalars_as_variables():
    spec = FmuSpec("Plain", model=lambda p: None, inputs=[Input("u")], outputs=[Output("y", depends=("u",))])
    assert spec.scalar_variables == spec.variables and not spec.has_arrays
    assert SINK.has_arrays and [v.name for v in SINK.scalar_variables] == ["u[1]", "u[2]", "s", "integral"]


def test_the_native_compiler_refuses_arrays_by_name():
    from fmikit.compiler import CompileError, compile_spec
    with pytest.raises(CompileError, match=r"ArraySink: array variables \(u\) are not compiled"):
        compile_spec(SINK)


@pytest.mark.parametrize("native_loop", [False, True], ids=["python-loop", "c-loop"])
def test_an_fmi3_array_input_fed_from_two_dependency_levels_is_set_after_both(python_fmus, python_fmus3,
                                                                              native_loop):
    """sink.u[1] from src.q[1] (level 0), sink.u[2] from mid.s (level 1, through mid's feedthrough): the
    FMI 3.0 array is set once, after mid.s is read, and records the bits of the FMI 2.0 scalars (set in
    two levels); set at level 0 it would take mid.s of the previous step."""
    connections = [("src.q[1]", "mid.u[1]"), ("src.q[2]", "mid.u[2]"),
                   ("src.q[1]", "sink.u[1]"), ("mid.s", "sink.u[2]")]
    record = ["mid.s", "sink.s", "sink.integral"]
    h, n = 1e-2, 50

    def run(sink):
        fmus = {"src": python_fmus["src"], "mid": python_fmus["sink"], "sink": sink}
        result = Simulation(System(fmus, connections), h, n * h, record=record, native_loop=native_loop).run()
        return {name: result[name].tobytes() for name in record}

    assert run(python_fmus3["sink"]) == run(python_fmus["sink"])
