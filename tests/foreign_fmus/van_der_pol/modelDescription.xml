<?xml version="1.0" encoding="UTF-8"?>
<!-- A Van der Pol oscillator, Model Exchange only: x0' = x1, x1' = mu (1 - x0^2) x1 - x0. With kickTime > 0 a
     time event at kickTime adds kick to x1; with stepEventEvery > 0 every stepEventEvery-th
     fmi2CompletedIntegratorStep asks for an event (a step event, counted in stepEvents). The discrete input
     pulse may be set only in Event Mode (else fmi2Error): each change adds kick (pulse - previous) to x1 in
     the event update. No units. -->
<fmiModelDescription fmiVersion="2.0" modelName="van_der_pol" guid="{1f0e2d3c-4b5a-4678-9a0b-c1d2e3f40502}"
  generationTool="hand-written (foreign-style corpus)" numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="van_der_pol"/>
  <DefaultExperiment startTime="0" stopTime="20" stepSize="0.01"/>
  <ModelVariables>
    <ScalarVariable name="x0" valueReference="0" causality="output" variability="continuous" initial="exact">
      <Real start="2" reinit="true"/>
    </ScalarVariable>
    <ScalarVariable name="der(x0)" valueReference="1" causality="local" variability="continuous">
      <Real derivative="1"/>
    </ScalarVariable>
    <ScalarVariable name="x1" valueReference="2" causality="output" variability="continuous" initial="exact">
      <Real start="0" reinit="true"/>
    </ScalarVariable>
    <ScalarVariable name="der(x1)" valueReference="3" causality="local" variability="continuous">
      <Real derivative="3"/>
    </ScalarVariable>
    <ScalarVariable name="mu" valueReference="4" causality="parameter" variability="fixed">
      <Real start="1"/>
    </ScalarVariable>
    <ScalarVariable name="kickTime" valueReference="5" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="kick" valueReference="6" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="stepEventEvery" valueReference="7" causality="parameter" variability="fixed">
      <Integer start="0"/>
    </ScalarVariable>
    <ScalarVariable name="stepEvents" valueReference="8" causality="output" variability="discrete" initial="exact">
      <Integer start="0"/>
    </ScalarVariable>
    <ScalarVariable name="pulse" valueReference="9" causality="input" variability="discrete">
      <Integer start="0"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="1"/>
      <Unknown index="3"/>
      <Unknown index="9"/>
    </Outputs>
    <Derivatives>
      <Unknown index="2" dependencies="3"/>
      <Unknown index="4" dependencies="1 3"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="2" dependencies="3"/>
      <Unknown index="4" dependencies="1 3 5"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
