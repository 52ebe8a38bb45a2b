<?xml version="1.0" encoding="UTF-8"?>
<!-- An integrator y' = k u that refuses bad values with fmi2Error and a logged reason, and then refuses every
     further call but fmi2Reset, fmi2SetFMUstate (a state stored before the error), fmi2FreeFMUstate and
     fmi2FreeInstance: after fmi2Error "the simulation cannot be continued" (FMI 2.0 section 2.1.3).
     Units are declared, descriptions are not. -->
<fmiModelDescription fmiVersion="2.0" modelName="refuses_after_error" guid="{0b7d2c55-6a0e-4f1c-8d2e-refuses00002}"
  generationTool="hand-written (foreign-style corpus)" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="refuses_after_error" canHandleVariableCommunicationStepSize="true"
    canGetAndSetFMUstate="true" canSerializeFMUstate="true"/>
  <UnitDefinitions>
    <Unit name="1/s"><BaseUnit s="-1"/></Unit>
    <Unit name="1"/>
  </UnitDefinitions>
  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.01"/>
  <ModelVariables>
    <ScalarVariable name="k" valueReference="0" causality="parameter" variability="fixed">
      <Real unit="1/s" start="1" min="0" max="10"/>
    </ScalarVariable>
    <ScalarVariable name="u" valueReference="1" causality="input" variability="continuous">
      <Real unit="1" start="0.5" min="-100" max="100"/>
    </ScalarVariable>
    <ScalarVariable name="y" valueReference="2" causality="output" variability="continuous" initial="exact">
      <Real unit="1" start="0"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="3" dependencies=""/></Outputs>
  </ModelStructure>
</fmiModelDescription>
