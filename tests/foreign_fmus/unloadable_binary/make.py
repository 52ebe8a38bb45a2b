"""A valid FMI 2.0 Co-Simulation description whose linux64 binary is no shared library (a file of text
where the .so should be): loading it fails."""
import zipfile

DESCRIPTION = """<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="unloadable_binary" guid="{5a9e1d47-unloadable-binary-0010}">
  <CoSimulation modelIdentifier="unloadable_binary"/>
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
        z.writestr("binaries/linux64/unloadable_binary.so", "this is not a shared library\n" * 4)
