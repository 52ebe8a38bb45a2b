"""fmikit/native/model_header.py on model descriptions that are not the arm's."""
import pytest

from fmikit.native.model_header import ModelDescriptionError, range_text, variable_table_header

XML = """<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Osc" guid="{0000}">
  <CoSimulation modelIdentifier="Osc"/>
  <ModelVariables>
    <ScalarVariable name="k" valueReference="0" causality="parameter" variability="fixed">
      <Real start="2.5" unit="N/m" min="0.0"/></ScalarVariable>
    <ScalarVariable name="zeta.x" valueReference="1" causality="parameter" variability="fixed">
      <Real start="0.1" unit="1" min="0.0" max="1.0"/></ScalarVariable>
    <ScalarVariable name="on" valueReference="2" causality="parameter" variability="fixed">
      <Boolean start="true"/></ScalarVariable>
    <ScalarVariable name="u" valueReference="3" causality="input"><Real start="0.0"/></ScalarVariable>
    <ScalarVariable name="y" valueReference="4" causality="output" initial="calculated"><Real/></ScalarVariable>
  </ModelVariables>
</fmiModelDescription>"""


def test_header_has_the_table_in_value_reference_order():
    h = variable_table_header(XML, strict_bounds={"k": (True, False)})
    assert '#define FMIKIT_MODEL_IDENTIFIER "Osc"' in h and '#define FMIKIT_GUID "{0000}"' in h
    assert "VR_zeta_x = 1," in h and "VR_y = 4," in h
    rows = [line.strip() for line in h.splitlines() if line.strip().startswith('{"')]
    # name, vr, causality, type, start, has min/max, min, max, open ends, unit suffix, range text, tunable,
    # text index (Strings only), start text, Enumeration items (count, values, text)
    assert rows[0] == ('{"k", 0, FMIKIT_PARAMETER, FMIKIT_REAL, 2.5, 1, 0, 0.0, 0.0, 1, 0, " N/m", '
                       '"(0.0, +inf)", 0, -1, "", 0, NULL, ""},')
    assert rows[1].endswith('0, 0, "", "[0.0, 1.0]", 0, -1, "", 0, NULL, ""},')   # closed bounds, unit "1" not shown
    assert rows[2].startswith('{"on", 2, FMIKIT_PARAMETER, FMIKIT_BOOLEAN, 1.0,')
    assert rows[4].startswith('{"y", 4, FMIKIT_OUTPUT, FMIKIT_REAL, 0.0, 0, 0,')


TYPED = """<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="T" guid="{0001}">
  <TypeDefinitions><SimpleType name="Gear"><Enumeration><Item name="park" value="1"/><Item name="drive" value="4"/>
  </Enumeration></SimpleType></TypeDefinitions>
  <CoSimulation modelIdentifier="T"/>
  <ModelVariables>
    <ScalarVariable name="n" valueReference="0" causality="parameter" variability="tunable">
      <Integer start="5" min="1" max="100"/></ScalarVariable>
    <ScalarVariable name="label" valueReference="1" causality="parameter" variability="fixed">
      <String start="a?&quot;b\\&#233;"/></ScalarVariable>
    <ScalarVariable name="gear" valueReference="2" causality="input"><Enumeration declaredType="Gear" start="4"/>
      </ScalarVariable>
    <ScalarVariable name="tag" valueReference="3" causality="output" initial="calculated"><String/></ScalarVariable>
    <ScalarVariable name="c" valueReference="4" causality="calculatedParameter" variability="fixed"
      initial="calculated"><Real/></ScalarVariable>
  </ModelVariables>
</fmiModelDescription>"""


def test_header_has_integer_string_and_enumeration_rows():
    h = variable_table_header(TYPED)
    rows = [line.strip() for line in h.splitlines() if line.strip().startswith('{"')]
    assert rows[0] == '{"n", 0, FMIKIT_PARAMETER, FMIKIT_INTEGER, 5.0, 1, 1, 1.0, 100.0, 0, 0, "", "[1, 100]", 1, -1, "", 0, NULL, ""},'
    # the text as octal escapes: no trigraph ("?"), no quote or backslash read wrongly, UTF-8 bytes
    assert rows[1] == (r'{"label", 1, FMIKIT_PARAMETER, FMIKIT_STRING, 0.0, 0, 0, 0.0, 0.0, 0, 0, "", "any text", '
                       r'0, 0, "a\077\042b\134\303\251", 0, NULL, ""},')
    # an Enumeration's range is its items' unless stated; its items for the "is not an item" message
    assert "static const int FMIKIT_ITEMS_2[] = {1, 4};" in h
    assert rows[2] == ('{"gear", 2, FMIKIT_INPUT, FMIKIT_ENUMERATION, 4.0, 1, 1, 1.0, 4.0, 0, 0, "", "[1, 4]", 0, -1, '
                       '"", 2, FMIKIT_ITEMS_2, "Gear (park=1, drive=4)"},')
    assert rows[3].startswith('{"tag", 3, FMIKIT_OUTPUT, FMIKIT_STRING, 0.0,') and ', 1, "", 0, NULL, ""},' in rows[3]
    assert rows[4].startswith('{"c", 4, FMIKIT_CALCULATED, FMIKIT_REAL,')


def test_range_text_is_armcores():
    from armcore.params import Param
    for p in (Param("a", 1.5, "1", "", lower=1.0, upper=2.0, lower_open=True),
              Param("b", 0.25, "1", "", upper=0.5, upper_open=True), Param("c", 1.0, "1", "")):
        assert range_text(p.lower, p.upper, p.lower_open, p.upper_open) == p.range_text()


@pytest.mark.parametrize("bad, why", [
    (XML.replace('valueReference="1"', 'valueReference="7"'), "value reference 7"),
    (XML.replace("<Real start=\"0.0\"/>", "<Binary start=\"0\"/>"), "type Binary"),
    (XML.replace("<Real start=\"0.0\"/>", "<Enumeration declaredType=\"Gear\" start=\"1\"/>"),
     "enumeration type 'Gear' is not defined"),
    (XML.replace("<CoSimulation modelIdentifier=\"Osc\"/>", ""), "neither a CoSimulation nor a ModelExchange"),
])
def test_unsupported_descriptions_are_refused_with_the_reason(bad, why):
    with pytest.raises(ModelDescriptionError, match=why):
        variable_table_header(bad)


def test_strict_bounds_of_unknown_variables_are_refused():
    with pytest.raises(ModelDescriptionError, match="nope"):
        variable_table_header(XML, strict_bounds={"nope": (True, True)})
