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
    # offset beside the double table (Strings, integer cells, Binaries only), start text, Enumeration items
    # (count, values, text), an integer cell's start and range, a Binary's start size
    assert rows[0] == ('{"k", 0, FMIKIT_PARAMETER, FMIKIT_REAL, 2.5, 1, 0, 0.0, 0.0, 1, 0, " N/m", '
                       '"(0.0, +inf)", 0, -1, "", 0, NULL, "", {0}, {0}, {0}, 0},')
    assert rows[1].endswith('0, 0, "", "[0.0, 1.0]", 0, -1, "", 0, NULL, "", {0}, {0}, {0}, 0},')   # closed bounds, unit "1" not shown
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
    assert rows[0] == ('{"n", 0, FMIKIT_PARAMETER, FMIKIT_INTEGER, 5.0, 1, 1, 1.0, 100.0, 0, 0, "", "[1, 100]", 1, -1, '
                       '"", 0, NULL, "", {0}, {0}, {0}, 0},')
    # the text as octal escapes: no trigraph ("?"), no quote or backslash read wrongly, UTF-8 bytes
    assert rows[1] == (r'{"label", 1, FMIKIT_PARAMETER, FMIKIT_STRING, 0.0, 0, 0, 0.0, 0.0, 0, 0, "", "any text", '
                       r'0, 0, "a\077\042b\134\303\251", 0, NULL, "", {0}, {0}, {0}, 0},')
    # an Enumeration's range is its items' unless stated; its items for the "is not an item" message
    assert "static const int FMIKIT_ITEMS_2[] = {1, 4};" in h
    assert rows[2] == ('{"gear", 2, FMIKIT_INPUT, FMIKIT_ENUMERATION, 4.0, 1, 1, 1.0, 4.0, 0, 0, "", "[1, 4]", 0, -1, '
                       '"", 2, FMIKIT_ITEMS_2, "Gear (park=1, drive=4)", {0}, {0}, {0}, 0},')
    # the second String's text lies one text after the first's
    assert rows[3].startswith('{"tag", 3, FMIKIT_OUTPUT, FMIKIT_STRING, 0.0,') and ', 256, "", 0, NULL, ""' in rows[3]
    assert rows[4].startswith('{"c", 4, FMIKIT_CALCULATED, FMIKIT_REAL,')


WIDE = """<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="W" instantiationToken="{0002}">
  <CoSimulation modelIdentifier="W"/>
  <ModelVariables>
    <Int64 name="big" valueReference="0" causality="parameter" variability="fixed" start="9007199254740993"
      min="-9223372036854775808"/>
    <UInt64 name="top" valueReference="1" causality="input" start="18446744073709551615"/>
    <Binary name="blob" valueReference="2" causality="input"><Start value="00ff3f"/></Binary>
    <Float32 name="f" valueReference="3" causality="output" initial="calculated"/>
    <String name="s" valueReference="4" causality="output" initial="calculated"/>
    <Float64 name="time" valueReference="5" causality="independent" variability="continuous"/>
  </ModelVariables>
</fmiModelDescription>"""


def test_header_keeps_wide_integers_and_bytes_exact():
    """An Int64 of 2^53 + 1 and a UInt64 of 2^64 - 1 as integers (a double would move them), their ranges
    the declared or the type's; a Binary's bytes; the texts first beside the table, then the cells, then
    the bytes."""
    h = variable_table_header(WIDE)
    rows = [line.strip() for line in h.splitlines() if line.strip().startswith('{"')]
    assert rows[0] == ('{"big", 0, FMIKIT_PARAMETER, FMIKIT_INT64, 0.0, 1, 0, 0.0, 0.0, 0, 0, "", '
                       '"[-9223372036854775808, 9223372036854775807]", 0, 256, "", 0, NULL, "", {.i = 9007199254740993LL}, '
                       '{.i = (-9223372036854775807LL - 1)}, {.i = 9223372036854775807LL}, 0},')
    assert rows[1].endswith('"[0, 18446744073709551615]", 0, 264, "", 0, NULL, "", {.u = 18446744073709551615ULL}, '
                            '{.u = 0ULL}, {.u = 18446744073709551615ULL}, 0},')
    assert rows[2].endswith('"any bytes", 0, 272, "\\000\\377\\077", 0, NULL, "", {0}, {0}, {0}, 3},')
    assert rows[3].startswith('{"f", 3, FMIKIT_OUTPUT, FMIKIT_FLOAT32, 0.0, 0, 0, 0.0, 0.0, 0, 0, "", '
                              '"[-3.4028234663852886e+38, 3.4028234663852886e+38]", 0, -1,')
    assert ', 0, "", "any text", 0, 0, "",' in rows[4]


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
