<?xml version="1.0" encoding="UTF-8"?>
<!-- A tank written from the FMI documentation: an inflow declared in [0, 0.1] m3/s, a level, an outflow
     through a linear valve. It refuses what it should (values outside their declared range, bad steps,
     calls its state does not allow) with fmi2Error and a reason naming the variable, the value and the
     range, and goes on with its previous values: fmikit's house rules, met by a foreign FMU. -->
<fmiModelDescription fmiVersion="2.0" modelName="tank" guid="{c2d8e6b1-4f7a-4e09-9c3d-tank00000005}"
  generationTool="hand-written (foreign-style corpus)" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="tank" canHandleVariableCommunicationStepSize="true"/>
  <UnitDefinitions>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m2"><BaseUnit m="2"/></Unit>
    <Unit name="m2/s"><BaseUnit m="2" s="-1"/></Unit>
    <Unit name="m3/s"><BaseUnit m="3" s="-1"/></Unit>
  </UnitDefinitions>
  <DefaultExperiment startTime="0" stopTime="10" stepSize="0.1"/>
  <ModelVariables>
    <ScalarVariable name="q_in" valueReference="0" causality="input" variability="continuous"
      description="inflow">
      <Real unit="m3/s" start="0.05" min="0.0" max="0.1"/>
    </ScalarVariable>
    <ScalarVariable name="area" valueReference="1" causality="parameter" variability="fixed"
      description="cross-section of the tank">
      <Real unit="m2" start="0.5" min="0.01" max="100"/>
    </ScalarVariable>
    <ScalarVariable name="k_out" valueReference="2" causality="parameter" variability="fixed"
      description="outflow per metre of level">
      <Real unit="m2/s" start="0.02" min="0" max="10"/>
    </ScalarVariable>
    <ScalarVariable name="level" valueReference="3" causality="output" variability="continuous" initial="exact"
      description="level of the liquid">
      <Real unit="m" start="0.2"/>
    </ScalarVariable>
    <ScalarVariable name="q_out" valueReference="4" causality="output" variability="continuous"
      initial="calculated" description="outflow">
      <Real unit="m3/s"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="4" dependencies=""/><Unknown index="5" dependencies=""/></Outputs>
    <InitialUnknowns><Unknown index="5" dependencies="3 4"/></InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
