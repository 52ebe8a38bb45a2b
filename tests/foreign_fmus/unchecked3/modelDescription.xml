<?xml version="1.0" encoding="UTF-8"?>
<!-- FMI 3.0 twin of unchecked: a first-order lag y' = (k u - y) / T that checks nothing (FMI 3.0 names
     fmi3Discard as a fitting answer to a min/max violation but requires none, section 2.2.3). Units and
     descriptions are declared. -->
<fmiModelDescription fmiVersion="3.0" modelName="unchecked3" instantiationToken="{a83c5e17-2f9d-4a60-b1e4-unchecked012}"
  generationTool="hand-written (foreign-style corpus)">
  <CoSimulation modelIdentifier="unchecked3" canHandleVariableCommunicationStepSize="true"
    canGetAndSetFMUState="true" canSerializeFMUState="true"/>
  <UnitDefinitions>
    <Unit name="s"><BaseUnit s="1"/></Unit>
    <Unit name="1"/>
  </UnitDefinitions>
  <DefaultExperiment startTime="0" stopTime="2" stepSize="0.01"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous" unit="s"
      description="simulation time"/>
    <Float64 name="k" valueReference="1" causality="parameter" variability="fixed" unit="1" start="2" min="0" max="10"
      description="gain"/>
    <Float64 name="T" valueReference="2" causality="parameter" variability="fixed" unit="s" start="0.5" min="0.001"
      max="100" description="time constant"/>
    <Float64 name="u" valueReference="3" causality="input" variability="continuous" unit="1" start="1"
      description="input"/>
    <Float64 name="y" valueReference="4" causality="output" variability="continuous" unit="1" initial="exact" start="0"
      description="lagged output"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="4" dependencies=""/>
  </ModelStructure>
</fmiModelDescription>
