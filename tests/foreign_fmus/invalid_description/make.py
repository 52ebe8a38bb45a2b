"""A modelDescription.xml that is not well-formed XML: an element left open, as an editor left it."""
import zipfile

DESCRIPTION = """<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="invalid_description" guid="{invalid}">
  <CoSimulation modelIdentifier="invalid_description"/>
  <ModelVariables>
    <ScalarVariable name="x" valueReference="0" causality="output">
      <Real start="0"/>
  </ModelVariables>
</fmiModelDescription>
"""


def make(out):
    with zipfile.ZipFile(out, "w") as z:
        z.writestr("modelDescription.xml", DESCRIPTION)
