"""A valid FMI 2.0 Co-Simulation description and no binaries folder at all (no sources either)."""
import zipfile

DESCRIPTION = """<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="missing_binary" guid="{0f3c6b2a-missing-binary-0009}">
  <CoSimulation modelIdentifier="missing_binary"/>
  <ModelVariables>
    <ScalarVariable name="x" valueReference="0" causality="output" variability="continuous" initial="exact"
      description="a value">
      <Real start="0"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="1"/></Outputs>
  </ModelStructure>
</fmiModelDescription>
"""


def make(out):
    with zipfile.ZipFile(out, "w") as z:
        z.writestr("modelDescription.xml", DESCRIPTION)
