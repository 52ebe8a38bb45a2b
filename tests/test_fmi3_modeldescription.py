"""The FMI 3.0 model description written from an FmuSpec (fmikit.modeldescription.write, fmi_version=3).

Checked against fmpy's validator (XML schema of FMI 3.0, ModelStructure, start values, the
causality/variability/initial table, units) and against the FMI 2.0 description of the same spec:
every variable keeps its name, value reference, causality, variability, initial, start, bounds and unit.
"""
import xml.etree.ElementTree as ET

import pytest
from fmpy.validation import validate_fmu

from fmikit.builder import load_spec
from fmikit.modeldescription import TIME, open_bounds, time_value_reference, write
from fmikit.types import BY_KIND, element

from typed_fmu import SPEC as TYPED_SPEC

ARM_SPECS = ["plant_fmu.RobotArmPlant:SPEC", "reference_fmu.ReferenceTrajectory:SPEC",
             "controller_fmu.ProposedANFTSMC:SPEC", "controller_fmu.ANFTSMC16:SPEC",
             "controller_fmu.FNTSMC17:SPEC", "controller_fmu.SFSMC21:SPEC"]


def _specs():
    return [TYPED_SPEC] + [load_spec(ref)[1] for ref in ARM_SPECS]


def _validate(xml, tmp_path):
    (tmp_path / "modelDescription.xml").write_bytes(xml)
    return validate_fmu(str(tmp_path))


@pytest.mark.parametrize("spec", _specs(), ids=lambda s: s.model_identifier)
def test_fmpy_validates_the_fmi3_description_with_no_problem(spec, tmp_path):
    assert _validate(write(spec, 3), tmp_path) == []


def test_the_validator_does_check_fmi3_descriptions(tmp_path):
    """A description without its independent variable, or with an output missing from ModelStructure,
    is reported: the empty lists above are the validator's verdict, not its silence."""
    root = ET.fromstring(write(TYPED_SPEC, 3))
    mv = root.find("ModelVariables")
    mv.remove(mv[-1])
    assert any("independent" in p for p in _validate(ET.tostring(root), tmp_path))
    root = ET.fromstring(write(TYPED_SPEC, 3))
    ms = root.find("ModelStructure")
    ms.remove(ms.find("Output"))
    assert any("Outputs" in p for p in _validate(ET.tostring(root), tmp_path))


def _fmi2_variables(spec):
    root = ET.fromstring(write(spec, 2))
    out = {}
    for sv in root.find("ModelVariables"):
        typ = sv[0]
        out[sv.get("name")] = dict(vr=sv.get("valueReference"), causality=sv.get("causality"),
                                   variability=sv.get("variability"), initial=sv.get("initial"),
                                   start=typ.get("start"), min=typ.get("min"), max=typ.get("max"),
                                   unit=typ.get("unit"), declaredType=typ.get("declaredType"),
                                   type=typ.tag, bounds=open_bounds(sv))
    return out


def _fmi3_variables(spec):
    root = ET.fromstring(write(spec, 3))
    out = {}
    for v in root.find("ModelVariables"):
        start = v.get("start")
        if v.tag == "String" and v.find("Start") is not None:
            start = v.find("Start").get("value")
        out[v.get("name")] = dict(vr=v.get("valueReference"), causality=v.get("causality"),
                                  variability=v.get("variability"), initial=v.get("initial"),
                                  start=start, min=v.get("min"), max=v.get("max"), unit=v.get("unit"),
                                  declaredType=v.get("declaredType"), type=v.tag, bounds=open_bounds(v))
    return out


FMI2_TO_FMI3 = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean", "String": "String",
                "Enumeration": "Enumeration"}


@pytest.mark.parametrize("spec", _specs(), ids=lambda s: s.model_identifier)
def test_every_variable_keeps_its_fmi2_declaration(spec):
    v2, v3 = _fmi2_variables(spec), _fmi3_variables(spec)
    time = v3.pop(TIME)
    assert time["causality"] == "independent" and time["type"] == "Float64" and time["unit"] == "s"
    assert int(time["vr"]) == time_value_reference(spec) == len(spec.variables)
    assert set(v2) == set(v3)
    for name, a in v2.items():
        b = dict(v3[name])
        assert b.pop("type") == FMI2_TO_FMI3[a.pop("type")], name
        assert b == a, name
    # the types come from the spec's kinds
    for v in spec.variables:
        assert v3[v.name]["type"] == element(BY_KIND[v.kind], 3)


def test_strings_enumerations_and_open_bounds_follow_the_spec():
    root = ET.fromstring(write(TYPED_SPEC, 3))
    enum = root.find("TypeDefinitions/EnumerationType")
    assert enum.get("name") == "Gear"
    assert [(i.get("name"), int(i.get("value"))) for i in enum] == [(n, v) for n, v, _ in TYPED_SPEC.enumerations[0].items]
    label = root.find("ModelVariables/String[@name='label']")
    assert label.get("start") is None and label.find("Start").get("value") == "typed"
    rate = root.find("ModelVariables/Float64[@name='rate']")
    assert open_bounds(rate) == (True, False)
    assert open_bounds(root.find("ModelVariables/Float64[@name='x_start']")) == (False, False)


def test_model_structure_lists_outputs_and_initial_unknowns_with_dependencies():
    spec = TYPED_SPEC
    vr = {v.name: k for k, v in enumerate(spec.variables)}
    root = ET.fromstring(write(spec, 3))
    ms = root.find("ModelStructure")
    outputs = {int(u.get("valueReference")): u.get("dependencies").split() for u in ms.findall("Output")}
    assert outputs == {vr[o.name]: [str(vr[d]) for d in spec.output_dependencies(o)] for o in spec.outputs}
    params = [vr[p.name] for p in spec.parameters]
    initial = {int(u.get("valueReference")): sorted(map(int, u.get("dependencies").split()))
               for u in ms.findall("InitialUnknown")}
    assert initial[vr["y"]] == sorted(params)               # a state: the parameters only
    assert initial[vr["count_out"]] == sorted(params + [vr["count_in"]])
    assert initial[vr["doubled_rate"]] == sorted(params)
    assert set(initial) == {vr[v.name] for v in spec.outputs + spec.calculated_parameters}
    for u in ms:
        deps = u.get("dependencies").split()
        assert len(u.get("dependenciesKind", "").split()) == len(deps)


def test_the_instantiation_token_is_a_hash_of_the_content():
    a = write(TYPED_SPEC, 3, files=[("resources/x.py", b"1")])
    assert a == write(TYPED_SPEC, 3, files=[("resources/x.py", b"1")])
    b = write(TYPED_SPEC, 3, files=[("resources/x.py", b"2")])
    token = ET.fromstring(a).get("instantiationToken")
    assert token != ET.fromstring(b).get("instantiationToken")
    assert token.startswith("{") and len(token) == 38
    # FMI 2 and FMI 3 descriptions of one spec never share an identity
    assert token != ET.fromstring(write(TYPED_SPEC, 2, files=[("resources/x.py", b"1")])).get("guid")
