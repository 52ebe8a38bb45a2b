"""The one model-description writer (fmikit.modeldescription.write): every (FMI version, binary,
interfaces) it writes validates, the capability flags come from the one table, the GUID /
instantiationToken is the content hash of the document and the files given, the text is
ElementTree's form, and what it cannot write is refused with the reason.

The arm's FMUs built through it are byte-identical to those of the writer it replaced; the suite's FMU
tests (test_native_fmus.py, test_native_me.py, test_fmi3_native_me.py) check the built documents.
"""
import re
import xml.etree.ElementTree as ET

import pytest
from fmpy.validation import validate_fmu

from fmikit.builder import load_spec
from fmikit.modeldescription import (CAPABILITIES, CS, ME, NATIVE, PYTHON, DescriptionError, ModelExchange,
                                     capabilities, content_token, time_value_reference, write)
from fmikit.spec import FmuSpec, Input, Output, Parameter

from typed_fmu import SPEC as TYPED_SPEC

PLANT = load_spec("plant_fmu.RobotArmPlant:SPEC")[1]
STATES = ModelExchange.of([("q1", "rad/s"), ("q2", "rad/s"), ("dq1", "rad/s2"), ("dq2", "rad/s2")])
SOURCES = ["fmi2_cs.c", "fmikit_layer.c", "fmikit_util.c", "RobotArmPlant_model.c"]


def _validate(xml, folder):
    folder.mkdir()
    (folder / "modelDescription.xml").write_bytes(xml)
    return validate_fmu(str(folder))


def _kinds():
    """(FMI version, binary, Model Exchange, source files) of every document the builds write."""
    return [(2, PYTHON, None, ()), (3, PYTHON, None, ()), (2, NATIVE, None, SOURCES), (3, NATIVE, None, ()),
            (2, NATIVE, STATES, SOURCES), (3, NATIVE, STATES, ())]


@pytest.mark.parametrize("kind", _kinds(), ids=lambda k: f"fmi{k[0]}-{k[1]}{'-me' if k[2] else ''}")
def test_every_kind_of_description_validates_with_the_flags_of_its_binary(kind, tmp_path):
    version, binary, me, sources = kind
    xml = write(PLANT, version, binary, "t", model_exchange=me, source_files=sources)
    assert _validate(xml, tmp_path / "fmu") == []
    root = ET.fromstring(xml)
    assert root.get("fmiVersion") == f"{version}.0"
    interfaces = [CS] + ([ME] if me else [])
    assert [e.tag for e in root if e.tag in (CS, ME)] == sorted(interfaces, reverse=True)   # ME before CS
    for interface in interfaces:
        flags = dict(root.find(interface).attrib)
        assert flags.pop("modelIdentifier") == "RobotArmPlant"
        assert flags == capabilities(version, interface, binary)
    assert [f.get("name") for f in root.iterfind("CoSimulation/SourceFiles/File")] == list(sources)


def test_the_capability_table_has_one_row_per_flag_and_derives_every_interface():
    """A flag is written once per row; the native binary needs no tool, the Python one does; Model
    Exchange (native only) has no FMU state, Co-Simulation has it; FMI 2.0's names are not FMI 3.0's."""
    for column in (0, 1):
        names = [row[column] for row in CAPABILITIES if row[column]]
        assert len(names) == len(set(names))
    for row in CAPABILITIES:       # a value only where the version has the flag
        assert row[0] or row[2:4] == (None, None), row
        assert row[1] or row[4:6] == (None, None), row
    seen = 0
    for version in (2, 3):
        state = "canGetAndSetFMUstate" if version == 2 else "canGetAndSetFMUState"
        assert capabilities(version, CS, PYTHON)["needsExecutionTool"] == "true"
        assert capabilities(version, CS, NATIVE)["needsExecutionTool"] == "false"
        assert capabilities(version, CS, PYTHON)[state] == capabilities(version, CS, NATIVE)[state] == "true"
        assert capabilities(version, ME, NATIVE)[state] == "false"
        other = {row[3 - version] for row in CAPABILITIES} - {row[version - 2] for row in CAPABILITIES}
        for interface in (CS, ME):
            for binary in (PYTHON, NATIVE):
                flags = capabilities(version, interface, binary)
                assert not other & set(flags), (version, interface, binary)
                seen += 1
    assert seen == 8
    # the two binaries differ in Co-Simulation only where the table says so
    differ = {k for k, v in capabilities(2, CS, NATIVE).items() if capabilities(2, CS, PYTHON).get(k) != v}
    assert differ == {"needsExecutionTool", "providesDirectionalDerivative"}
    differ = {k for k, v in capabilities(3, CS, NATIVE).items() if capabilities(3, CS, PYTHON).get(k) != v}
    assert differ == {"needsExecutionTool"}


@pytest.mark.parametrize("version", [2, 3])
def test_the_token_is_the_content_hash_of_the_document_and_the_files(version):
    key = "guid" if version == 2 else "instantiationToken"
    files = [("resources/a.py", b"1"), ("binaries/linux64/x.so", b"\0\1")]
    a = write(TYPED_SPEC, version, files=files)
    token = ET.fromstring(a).get(key)
    assert token.startswith("{") and token.endswith("}") and len(token) == 38
    assert content_token(a.replace(token.encode(), b""), files) == token
    assert write(TYPED_SPEC, version, files=files[::-1]) == a                    # the order is not content
    changed = [write(TYPED_SPEC, version, files=[files[0], ("binaries/linux64/x.so", b"\0\2")]),
               write(TYPED_SPEC, version, files=[files[0], ("binaries/linux64/y.so", b"\0\1")]),
               write(TYPED_SPEC, version, files=files[:1]),
               write(TYPED_SPEC, version, generation_tool="another tool", files=files),
               write(TYPED_SPEC, 5 - version, files=files)]
    tokens = {ET.fromstring(x).get(k) for x in changed for k in ("guid", "instantiationToken")} - {None}
    assert len(tokens) == len(changed) and token not in tokens


@pytest.mark.parametrize("version", [2, 3])
def test_the_text_is_elementtrees_form_but_the_tight_source_file_entries(version):
    """Parsed and written again by xml.etree.ElementTree (indent of two spaces): the same bytes, for a
    spec whose texts need every escape; the <File> entries alone end in "/>" with no space."""
    spec = FmuSpec("Escapes", model=dict, description='a & b < c > d "e"\tf\ng\rh \u00e9\u2211',
                   parameters=[Parameter("k", 1.0, "m", "<k> & \"k\"")], inputs=[Input("u", "rad")],
                   outputs=[Output("y", "m", "y\n(two lines)", depends=("u",))], author="\u00c5 & \u00d8")
    sources = ["a.c", "b&c.c"] if version == 2 else ()
    xml = write(spec, version, NATIVE, source_files=sources)
    root = ET.fromstring(xml)
    assert root.get("description") == spec.description
    ET.indent(root, space="  ")
    body = ET.tostring(root, encoding="utf-8", xml_declaration=False)
    again = b'<?xml version="1.0" encoding="UTF-8"?>\n' + body + b"\n"
    tight = [f'<File name="{n.replace("&", "&amp;")}"'.encode() for n in sources]
    for t in tight:
        assert t + b"/>" in xml and t + b" />" in again
        again = again.replace(t + b" />", t + b"/>")
    assert again == xml


def test_model_exchange_declares_the_derivatives_after_the_variables_in_both_versions():
    n = len(PLANT.scalar_variables)
    root2 = ET.fromstring(write(PLANT, 2, NATIVE, model_exchange=STATES))
    variables = list(root2.find("ModelVariables"))
    index = {sv.get("name"): k + 1 for k, sv in enumerate(variables)}
    ders = variables[n:]
    assert [(sv.get("name"), sv.get("valueReference"), sv[0].get("unit"), sv[0].get("derivative")) for sv in ders] \
        == [(f"der({s.name})", str(n + k), s.derivative_unit, str(index[s.name])) for k, s in enumerate(STATES.states)]
    assert [int(u.get("index")) for u in root2.find("ModelStructure/Derivatives")] == list(range(n + 1, n + 5))
    assert {int(u.get("index")) for u in root2.find("ModelStructure/InitialUnknowns")} >= set(range(n + 1, n + 5))
    assert {u.get("name") for u in root2.iter("Unit")} >= {"rad/s", "rad/s2"}
    root3 = ET.fromstring(write(PLANT, 3, NATIVE, model_exchange=STATES))
    by_name = {v.get("name"): v for v in root3.find("ModelVariables")}
    refs = PLANT.value_references()
    assert [(by_name[f"der({s.name})"].get("valueReference"), by_name[f"der({s.name})"].get("derivative"))
            for s in STATES.states] == [(str(n + k), str(refs[s.name])) for k, s in enumerate(STATES.states)]
    assert by_name["time"].get("valueReference") == str(time_value_reference(PLANT, STATES)) == str(n + 4)
    structure = root3.find("ModelStructure")
    derivatives = [u.get("valueReference") for u in structure.iter("ContinuousStateDerivative")]
    assert derivatives == [str(n + k) for k in range(4)]
    unknowns = {u.get("valueReference"): u.get("dependencies") for u in structure.iter("InitialUnknown")}
    assert all(unknowns[str(n + k)] is None for k in range(4))     # on every known


def test_what_the_writer_cannot_write_is_refused_with_the_reason():
    cases = [
        (dict(fmi_version=4), "fmi_version=4"),
        (dict(binary="java"), "binary='java'"),
        (dict(binary=PYTHON, model_exchange=STATES), "python binary implements Co-Simulation only"),
        (dict(fmi_version=3, binary=NATIVE, source_files=["a.c"]), "FMI 3.0 lists no source files"),
        (dict(binary=NATIVE, model_exchange=ModelExchange.of([("tau1", "N.m/s")])),
         "continuous state 'tau1' is not a scalar float output of RobotArmPlant"),
        (dict(binary=NATIVE, model_exchange=ModelExchange.of([("nothing", "1")])), "'nothing' is not"),
        (dict(binary=NATIVE, model_exchange=ModelExchange.of([("q1", "furlong")])),
         "continuous state 'q1': derivative unit: unit 'furlong': unknown symbol"),
    ]
    cases.append((dict(binary=NATIVE, model_exchange=ModelExchange.of([("count_out", "1/s")])),
                  "'count_out' is not a scalar float output of TypedModel"))
    refused = 0
    for k, (kwargs, message) in enumerate(cases):
        with pytest.raises(DescriptionError, match=re.escape(message)):
            write(TYPED_SPEC if k == len(cases) - 1 else PLANT, **kwargs)
        refused += 1
    assert refused == 8
