<?xml version="1.0" encoding="UTF-8"?>
<!-- The FMI 3.0 twin of van_der_pol: Model Exchange only, x0' = x1, x1' = mu (1 - x0^2) x1 - x0; a time event
     at kickTime (if > 0) adds kick to x1; every stepEventEvery-th fmi3CompletedIntegratorStep (if > 0) asks
     for an event, counted in stepEvents. The discrete input pulse may be set only in Event Mode (else
     fmi3Error): each change adds kick (pulse - previous) to x1 in the event update. No units. -->
<fmiModelDescription fmiVersion="3.0" modelName="van_der_pol3" instantiationToken="{1f0e2d3c-4b5a-4678-9a0b-c1d2e3f40503}"
  generationTool="hand-written (foreign-style corpus)">
  <ModelExchange modelIdentifier="van_der_pol3" needsCompletedIntegratorStep="true"/>
  <DefaultExperiment startTime="0" stopTime="20" stepSize="0.01"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous"/>
    <Float64 name="x0" valueReference="1" causality="output" variability="continuous" initial="exact" start="2" reinit="true"/>
    <Float64 name="der(x0)" valueReference="2" causality="local" variability="continuous" derivative="1"/>
    <Float64 name="x1" valueReference="3" causality="output" variability="continuous" initial="exact" start="0" reinit="true"/>
    <Float64 name="der(x1)" valueReference="4" causality="local" variability="continuous" derivative="3"/>
    <Float64 name="mu" valueReference="5" causality="parameter" variability="fixed" start="1"/>
    <Float64 name="kickTime" valueReference="6" causality="parameter" variability="fixed" start="0"/>
    <Float64 name="kick" valueReference="7" causality="parameter" variability="fixed" start="0"/>
    <Int32 name="stepEventEvery" valueReference="8" causality="parameter" variability="fixed" start="0"/>
    <Int32 name="stepEvents" valueReference="9" causality="output" variability="discrete" initial="exact" start="0"/>
    <Int32 name="pulse" valueReference="10" causality="input" variability="discrete" start="0"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="1"/>
    <Output valueReference="3"/>
    <Output valueReference="9"/>
    <ContinuousStateDerivative valueReference="2"/>
    <ContinuousStateDerivative valueReference="4"/>
    <InitialUnknown valueReference="2"/>
    <InitialUnknown valueReference="4"/>
  </ModelStructure>
</fmiModelDescription>
