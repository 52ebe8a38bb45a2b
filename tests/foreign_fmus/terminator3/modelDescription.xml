<?xml version="1.0" encoding="UTF-8"?>
<!-- The FMI 3.0 twin of terminator: a counter x' = 1 whose fmi3DoStep sets terminateSimulation = true when it
     reaches stopRequestTime (FMI 3.0 section 4.2.1), returning fmi3OK. No units, no descriptions. -->
<fmiModelDescription fmiVersion="3.0" modelName="terminator3" instantiationToken="{8c4e810f-3df3-4a00-8276-176fa3c9f003}"
  generationTool="hand-written (foreign-style corpus)">
  <CoSimulation modelIdentifier="terminator3" canHandleVariableCommunicationStepSize="true"/>
  <DefaultExperiment startTime="0" stopTime="10" stepSize="0.1"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous"/>
    <Float64 name="x" valueReference="1" causality="output" variability="continuous" initial="exact" start="0"/>
    <Float64 name="stopRequestTime" valueReference="2" causality="parameter" variability="fixed" start="8.8"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="1"/>
  </ModelStructure>
</fmiModelDescription>
