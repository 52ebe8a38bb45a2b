"""A valid FMI 2.0 description beside a member whose path leaves the extraction folder ("../..."): an
archive that would write outside the folder it is extracted to ("zip slip")."""
import zipfile

DESCRIPTION = """<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="zip_slip" guid="{2c7b8e90-zip-slip-0011}">
  <CoSimulation modelIdentifier="zip_slip"/>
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
        z.writestr("resources/../../zip_slip_escaped.txt", "written outside the extraction folder\n")
