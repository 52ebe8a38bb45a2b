<?xml version="1.0" encoding="UTF-8"?>
<!-- A binary for any FMI 3.0 description: every value reference of every type is accepted and keeps the
     values last set; an array's number of values is read from resources/sizes.txt ("vr n" per line, 1 when
     absent). tests/description_strategies.py packs it with generated descriptions. -->
<fmiModelDescription fmiVersion="3.0" modelName="generic3" instantiationToken="{00000000-generic3-anything}"
  generationTool="hand-written (foreign-style corpus)">
  <CoSimulation modelIdentifier="generic3" canHandleVariableCommunicationStepSize="true"
    canGetAndSetFMUState="true" canSerializeFMUState="true"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous"
      description="simulation time"/>
    <Float64 name="x" valueReference="1" causality="output" variability="discrete" initial="exact" start="0"
      description="a value"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="1" dependencies=""/>
  </ModelStructure>
</fmiModelDescription>
