<?xml version="1.0" encoding="UTF-8"?>
<!-- A counter x' = 1 whose fmi2DoStep refuses a step from t >= failTime with fmi2Discard and stays at t
     (fmi2Terminated false, fmi2LastSuccessfulTime t): the step could be retried, the simulation is not to end.
     No units, no descriptions. -->
<fmiModelDescription fmiVersion="2.0" modelName="discarder" guid="{8c4e810f-3df3-4a00-8276-176fa3c9f0d2}"
  generationTool="hand-written (foreign-style corpus)" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="discarder" canHandleVariableCommunicationStepSize="true"/>
  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.1"/>
  <ModelVariables>
    <ScalarVariable name="x" valueReference="0" causality="output" variability="continuous" initial="exact">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="failTime" valueReference="1" causality="parameter" variability="fixed">
      <Real start="0.5"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="1"/></Outputs>
  </ModelStructure>
</fmiModelDescription>
