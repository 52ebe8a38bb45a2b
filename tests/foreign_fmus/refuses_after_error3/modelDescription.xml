<?xml version="1.0" encoding="UTF-8"?>
<!-- FMI 3.0 twin of refuses_after_error: an integrator y' = k u that refuses bad values with fmi3Error and a
     logged reason, and then every further call but fmi3Reset, fmi3SetFMUState, fmi3FreeFMUState and
     fmi3FreeInstance: after fmi3Error "the simulation must not be continued" (FMI 3.0 section 2.2.3). -->
<fmiModelDescription fmiVersion="3.0" modelName="refuses_after_error3" instantiationToken="{64a0f2b8-3d1e-4b7a-92c5-refuses00008}"
  generationTool="hand-written (foreign-style corpus)">
  <CoSimulation modelIdentifier="refuses_after_error3" canHandleVariableCommunicationStepSize="true"
    canGetAndSetFMUState="true" canSerializeFMUState="true"/>
  <UnitDefinitions>
    <Unit name="1/s"><BaseUnit s="-1"/></Unit>
    <Unit name="1"/>
  </UnitDefinitions>
  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.01"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous"/>
    <Float64 name="k" valueReference="1" causality="parameter" variability="fixed" unit="1/s" start="1" min="0" max="10"/>
    <Float64 name="u" valueReference="2" causality="input" variability="continuous" unit="1" start="0.5" min="-100" max="100"/>
    <Float64 name="y" valueReference="3" causality="output" variability="continuous" unit="1" initial="exact" start="0"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="3" dependencies=""/>
  </ModelStructure>
</fmiModelDescription>
