<?xml version="1.0" encoding="UTF-8"?>
<!-- A binary for any FMI 2.0 description: every value reference of every type is accepted and keeps the
     value last set (0, false or "" before). tests/description_strategies.py packs it with generated
     descriptions; its own description declares one output. -->
<fmiModelDescription fmiVersion="2.0" modelName="generic2" guid="{00000000-generic2-anything}"
  generationTool="hand-written (foreign-style corpus)" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="generic2" canHandleVariableCommunicationStepSize="true"
    canGetAndSetFMUstate="true" canSerializeFMUstate="true"/>
  <ModelVariables>
    <ScalarVariable name="x" valueReference="0" causality="output" variability="discrete" initial="exact"
      description="a value">
      <Real start="0"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="1" dependencies=""/></Outputs>
  </ModelStructure>
</fmiModelDescription>
