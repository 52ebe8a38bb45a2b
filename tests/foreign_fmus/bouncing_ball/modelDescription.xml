<?xml version="1.0" encoding="UTF-8"?>
<!-- A bouncing ball in Co-Simulation whose fmi2DoStep integrates with a fixed internal step of 1 ms until it
     reaches t + h, as the FMI standard's reference bouncing ball does: a step of +inf never ends, a NaN or
     non-positive one returns at once with fmi2OK. The parameters declare no description. -->
<fmiModelDescription fmiVersion="2.0" modelName="bouncing_ball" guid="{3f9c1e20-77aa-4b1d-b3c4-bouncing0003}"
  generationTool="hand-written (foreign-style corpus)" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="bouncing_ball" canHandleVariableCommunicationStepSize="true"/>
  <UnitDefinitions>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
    <Unit name="1"/>
  </UnitDefinitions>
  <DefaultExperiment startTime="0" stopTime="3" stepSize="0.01"/>
  <ModelVariables>
    <ScalarVariable name="h" valueReference="0" causality="output" variability="continuous" initial="exact"
      description="height of the ball">
      <Real unit="m" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="v" valueReference="1" causality="output" variability="continuous" initial="exact"
      description="velocity of the ball">
      <Real unit="m/s" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="g" valueReference="2" causality="parameter" variability="fixed">
      <Real unit="m/s2" start="9.81"/>
    </ScalarVariable>
    <ScalarVariable name="e" valueReference="3" causality="parameter" variability="tunable">
      <Real unit="1" start="0.7" min="0.5" max="1"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="1" dependencies=""/><Unknown index="2" dependencies=""/></Outputs>
  </ModelStructure>
</fmiModelDescription>
