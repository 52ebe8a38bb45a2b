<?xml version="1.0" encoding="UTF-8"?>
<!-- FMI 3.0: y = A x with a 3x3 matrix parameter whose start value is written, as FMI 3.0 writes an array's
     start, as one space-separated list in row-major order (section 2.2.6.1), and vectors x (input) and y
     (output, direct feedthrough from x). No value checks, no descriptions. -->
<fmiModelDescription fmiVersion="3.0" modelName="array_start3" instantiationToken="{7e2b9d14-1c6a-4f83-b5e0-array0000006}"
  generationTool="hand-written (foreign-style corpus)">
  <CoSimulation modelIdentifier="array_start3" canHandleVariableCommunicationStepSize="true"/>
  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.1"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous"/>
    <Float64 name="A" valueReference="1" causality="parameter" variability="fixed" start="1 0 0 0 1 0 0 0 1">
      <Dimension start="3"/>
      <Dimension start="3"/>
    </Float64>
    <Float64 name="x" valueReference="2" causality="input" variability="continuous" start="1 2 3">
      <Dimension start="3"/>
    </Float64>
    <Float64 name="y" valueReference="3" causality="output" variability="continuous" initial="calculated">
      <Dimension start="3"/>
    </Float64>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="3" dependencies="2"/>
    <InitialUnknown valueReference="3" dependencies="1 2"/>
  </ModelStructure>
</fmiModelDescription>
