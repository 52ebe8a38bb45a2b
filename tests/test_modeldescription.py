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
from fmikit.modeldescription import (CAPABILITIES, CS, ME, NATIVE, PYTHON, DescriptionError, capabilities,
                                     content_token, time_value_reference, write)
from fmikit.spec import ContinuousState, EventIndicator, FmuSpec, Input, Local, Output, Parameter, SpecError

from typed_fmu import SPEC as TYPED_SPEC

PLANT = load_spec("plant_fmu.RobotArmPlant:SPEC")[1]
STATES = [("q1", "rad/s"), ("q2", "rad/s"), ("dq1", "rad/s2"), ("dq2", "rad/s2")]
SOURCES = ["fmi2_cs.c", "fmikit_layer.c", "fmikit_util.c", "RobotArmPlant_model.c"]


def _validate(xml, folder):
    folder.mkdir()
    (folder / "modelDescription.xml").write_bytes(xml)
    return validate_fmu(str(folder))


def _kinds():
    """(FMI version, binary, interfaces, source files) of every document the builds write."""
    return [(2, PYTHON, (CS,), ()), (3, PYTHON, (CS,), ()), (2, NATIVE, (CS,), SOURCES), (3, NATIVE, (CS,), ()),
            (2, NATIVE, (CS, ME), SOURCES), (3, NATIVE, (CS, ME), ()), (2, NATIVE, (ME,), ()),
            (3, NATIVE, (ME,), ())]


@pytest.mark.parametrize("kind", _kinds(), ids=lambda k: f"fmi{k[0]}-{k[1]}-{'-'.join(i[:2] for i in k[2])}")
def test_every_kind_of_description_validates_with_the_flags_of_its_binary(kind, tmp_path):
    version, binary, interfaces, sources = kind
    xml = write(PLANT, version, binary, "t", interfaces=interfaces, source_files=sources)
    assert _validate(xml, tmp_path / "fmu") == []
    root = ET.fromstring(xml)
    assert root.get("fmiVersion") == f"{version}.0"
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
        assert capabilities(version, ME, NATIVE)[state] == "true"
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
    """The plant's states declare no derivative variable: each gets the local der(<state>) after the spec's
    variables, in the unit of its state per second; ModelStructure lists them with their states and
    inputs (every one: the plant declares no narrower dependency), the outputs with their states."""
    n = len(PLANT.scalar_variables) - 4
    root2 = ET.fromstring(write(PLANT, 2, NATIVE, interfaces=(CS, ME)))
    variables = list(root2.find("ModelVariables"))
    index = {sv.get("name"): k + 1 for k, sv in enumerate(variables)}
    ders = variables[n:]
    assert [(sv.get("name"), sv.get("valueReference"), sv[0].get("unit"), sv[0].get("derivative")) for sv in ders] \
        == [(f"der({s})", str(n + k), u, str(index[s])) for k, (s, u) in enumerate(STATES)]
    assert [sv[0].get("nominal") for sv in variables[n - 4:n]] == ["1.0"] * 4      # the states' nominals
    assert all(sv[0].get("reinit") is None for sv in variables)                   # no on_event: no reinit
    derivatives = list(root2.find("ModelStructure/Derivatives"))
    assert [int(u.get("index")) for u in derivatives] == list(range(n + 1, n + 5))
    knowns = sorted([index["tau1"], index["tau2"]] + [index[s] for s, _u in STATES])
    assert all(u.get("dependencies") == " ".join(map(str, knowns)) for u in derivatives)
    assert [u.get("dependencies") for u in root2.find("ModelStructure/Outputs")] == \
        [str(index[s]) for s, _u in STATES]
    assert {int(u.get("index")) for u in root2.find("ModelStructure/InitialUnknowns")} >= set(range(n + 1, n + 5))
    assert {u.get("name") for u in root2.iter("Unit")} >= {"rad/s", "rad/s2"}
    assert root2.get("numberOfEventIndicators") == "0"
    root3 = ET.fromstring(write(PLANT, 3, NATIVE, interfaces=(CS, ME)))
    by_name = {v.get("name"): v for v in root3.find("ModelVariables")}
    refs = PLANT.value_references()
    assert [(by_name[f"der({s})"].get("valueReference"), by_name[f"der({s})"].get("derivative"))
            for s, _u in STATES] == [(str(n + k), str(refs[s])) for k, (s, _u) in enumerate(STATES)]
    assert by_name["time"].get("valueReference") == str(time_value_reference(PLANT)) == str(n + 4)
    structure = root3.find("ModelStructure")
    derivatives = [u.get("valueReference") for u in structure.iter("ContinuousStateDerivative")]
    assert derivatives == [str(n + k) for k in range(4)]
    unknowns = {u.get("valueReference"): u.get("dependencies") for u in structure.iter("InitialUnknown")}
    assert all(unknowns[str(n + k)] is None for k in range(4))     # on every known
    assert structure.find("EventIndicator") is None


def _load(**kw):
    """A bouncing load: height and velocity states, the height's derivative the velocity, one event
    indicator, a discrete update, a force input; ``kw`` overrides the spec's arguments."""
    args = dict(model=dict, parameters=[Parameter("e", 0.7, "1", "restitution")], inputs=[Input("F", "N")],
                outputs=[Output("h", "m", depends=()), Output("v", "m/s", depends=())],
                locals=[Local("a", "m/s2")],
                states=[ContinuousState("h", nominal=2.0, derivative="v"), ContinuousState("v", nominal=5.0)],
                indicators=[EventIndicator("contact", "m", "height above the floor")],
                on_event=lambda m, t, x, u: x)
    args.update(kw)
    return FmuSpec("Load", **args)


@pytest.mark.parametrize("version", [2, 3])
def test_a_named_derivative_a_local_state_event_indicators_and_reinit(version, tmp_path):
    """A derivative that is a spec variable carries the derivative attribute and adds no local; a state
    that is a local is an InitialUnknown; the indicators are locals after the derivatives (FMI 2.0
    counts them, FMI 3.0 lists them); on_event makes every state reinit; every kind validates."""
    spec = _load(outputs=[Output("h", "m", depends=())], locals=[Local("v", "m/s")])
    assert [v.name for v in spec.model_exchange_locals] == ["der(v)", "contact"]
    xml = write(spec, version, NATIVE, interfaces=(CS, ME))
    assert _validate(xml, tmp_path / "me") == []
    root = ET.fromstring(xml)
    refs = spec.value_references()
    assert list(refs) == ["e", "F", "h", "v", "der(v)", "contact"]
    variables = {v.get("name"): (v if version == 3 else v[0]) for v in root.find("ModelVariables")}
    ref = (lambda n: refs[n] + 1) if version == 2 else refs.__getitem__
    assert variables["v"].get("derivative") == str(ref("h"))
    assert variables["der(v)"].get("derivative") == str(ref("v")) and variables["der(v)"].get("unit") == "m/s2"
    assert [variables[n].get("nominal") for n in ("h", "v")] == ["2.0", "5.0"]
    assert [variables[n].get("reinit") for n in ("h", "v", "der(v)")] == ["true", "true", None]
    assert variables["contact"].get("unit") == "m" and variables["contact"].get("derivative") is None
    structure = root.find("ModelStructure")
    if version == 2:
        assert root.get("numberOfEventIndicators") == "1"
        assert [int(u.get("index")) for u in structure.find("Derivatives")] == [ref("v"), ref("der(v)")]
        assert sorted(int(u.get("index")) for u in structure.find("InitialUnknowns")) == \
            [ref("h"), ref("v"), ref("der(v)")]
    else:
        assert [int(u.get("valueReference")) for u in structure.iter("EventIndicator")] == [refs["contact"]]
        assert [int(u.get("valueReference")) for u in structure.iter("ContinuousStateDerivative")] == \
            [refs["v"], refs["der(v)"]]
        assert {int(u.get("valueReference")): u.get("dependencies") for u in structure.iter("InitialUnknown")} == \
            {refs["h"]: str(refs["e"]), refs["v"]: None, refs["der(v)"]: None}   # v: a derivative too
        assert root.find("ModelVariables")[-1].get("valueReference") == str(len(refs)) == \
            str(time_value_reference(spec))
    cs_only = ET.fromstring(write(spec, version, NATIVE))
    assert cs_only.find(ME) is None and cs_only.find("ModelStructure/Derivatives") is None
    assert all(v.get("derivative") is None and v.get("nominal") is None for v in cs_only.iter()), \
        "the Model Exchange attributes belong to descriptions with Model Exchange"
    assert _validate(write(spec, version, NATIVE, interfaces=(ME,)), tmp_path / "me_only") == []


def test_what_a_continuous_part_cannot_declare_is_refused_with_the_reason():
    cases = [
        (dict(states=[ContinuousState("F")]), "continuous state 'F' is not a scalar float output or local"),
        (dict(states=[ContinuousState("h"), ContinuousState("h")]), "continuous state 'h' is declared twice"),
        (dict(states=[ContinuousState("h", derivative="F")]), "derivative 'F' is not a scalar float output"),
        (dict(states=[ContinuousState("h", derivative="a")]), "derivative a is in m/s2, not m/s"),
        (dict(states=[ContinuousState("h", depends=("e",))]), "depends on 'e', which is neither"),
        (dict(states=[], on_event=None), "need continuous states"),
        (dict(indicators=[EventIndicator("a")]), "event indicator 'a': the name is taken"),
        (dict(outputs=[Output("h", "m/K")], states=[ContinuousState("h")]), "declare derivative_unit"),
    ]
    refused = 0
    for kwargs, message in cases:
        with pytest.raises(SpecError, match=re.escape(message)):
            _load(**kwargs)
        refused += 1
    assert refused == len(cases) == 8
    for kwargs, message in ((dict(nominal=0.0), "must be finite and > 0"), (dict(attribute="a.b"), "identifier")):
        with pytest.raises(ValueError, match=re.escape(message)):
            ContinuousState("h", **kwargs)


def test_what_the_writer_cannot_write_is_refused_with_the_reason():
    cases = [
        (PLANT, dict(fmi_version=4), "fmi_version=4"),
        (PLANT, dict(binary="java"), "binary='java'"),
        (PLANT, dict(binary=PYTHON, interfaces=(CS, ME)), "python binary implements Co-Simulation only"),
        (PLANT, dict(fmi_version=3, binary=NATIVE, source_files=["a.c"]), "FMI 3.0 lists no source files"),
        (PLANT, dict(binary=NATIVE, interfaces=()), "interfaces=(): 'CoSimulation' and/or 'ModelExchange'"),
        (PLANT, dict(binary=NATIVE, interfaces=(ME,), source_files=["a.c"]), "a Model Exchange only FMU ships none"),
        (TYPED_SPEC, dict(binary=NATIVE, interfaces=(CS, ME)), "TypedModel declares no continuous states"),
        (_load(states=[ContinuousState("h", derivative_unit="furlong/s"), ContinuousState("v")]),
         dict(binary=NATIVE), "Load: der(h): unit 'furlong/s': unknown symbol 'furlong'"),
    ]
    refused = 0
    for spec, kwargs, message in cases:
        with pytest.raises(DescriptionError, match=re.escape(message)):
            write(spec, **kwargs)
        refused += 1
    assert refused == 8
