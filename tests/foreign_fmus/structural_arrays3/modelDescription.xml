<?xml version="1.0" encoding="UTF-8"?>
<!-- FMI 3.0 Co-Simulation with arrays whose size a structural parameter sets: n (UInt64, start 3) is the
     dimension of the input u[n], of the output x[n] (x' = gain u, one explicit step per doStep) and the first
     dimension of the output M[n, 2] (M[i, 1] = x[i], M[i, 2] = gain u[i]: direct feedthrough from u).
     No units, no descriptions. -->
<fmiModelDescription fmiVersion="3.0" modelName="structural_arrays3"
  instantiationToken="{a7d0c3b1-6e2f-4b18-8c47-5d9e0f1a2b03}" generationTool="hand-written (foreign-style corpus)">
  <CoSimulation modelIdentifier="structural_arrays3" canHandleVariableCommunicationStepSize="true"/>
  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.1"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous"/>
    <UInt64 name="n" valueReference="1" causality="structuralParameter" variability="fixed" start="3"/>
    <Float64 name="gain" valueReference="2" causality="parameter" variability="fixed" start="2"/>
    <Float64 name="u" valueReference="3" causality="input" variability="continuous" start="1 2 3">
      <Dimension valueReference="1"/>
    </Float64>
    <Float64 name="x" valueReference="4" causality="output" variability="continuous" initial="exact" start="0 0 0">
      <Dimension valueReference="1"/>
    </Float64>
    <Float64 name="M" valueReference="5" causality="output" variability="continuous" initial="calculated">
      <Dimension valueReference="1"/>
      <Dimension start="2"/>
    </Float64>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="4" dependencies=""/>
    <Output valueReference="5" dependencies="3"/>
    <InitialUnknown valueReference="5" dependencies="2 3 4"/>
  </ModelStructure>
</fmiModelDescription>
