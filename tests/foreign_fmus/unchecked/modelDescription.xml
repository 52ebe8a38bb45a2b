<?xml version="1.0" encoding="UTF-8"?>
<!-- A first-order lag y' = (k u - y) / T that checks nothing: a NaN or out-of-range parameter or input, a step
     of zero or a negative one, a call in the wrong state are all taken as they come, as FMI 2.0 allows
     (min/max say where the model is meant to operate; section 2.2.7). Units and descriptions are declared,
     so only the value house rules tell it from fmikit's FMUs. -->
<fmiModelDescription fmiVersion="2.0" modelName="unchecked" guid="{5d1a7f3e-0c2b-4c8e-9a51-unchecked0001}"
  generationTool="hand-written (foreign-style corpus)" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="unchecked" canHandleVariableCommunicationStepSize="true"
    canGetAndSetFMUstate="true" canSerializeFMUstate="true"/>
  <UnitDefinitions>
    <Unit name="s"><BaseUnit s="1"/></Unit>
    <Unit name="1"/>
  </UnitDefinitions>
  <DefaultExperiment startTime="0" stopTime="2" stepSize="0.01"/>
  <ModelVariables>
    <ScalarVariable name="k" valueReference="0" causality="parameter" variability="fixed" description="gain">
      <Real unit="1" start="2" min="0" max="10"/>
    </ScalarVariable>
    <ScalarVariable name="T" valueReference="1" causality="parameter" variability="fixed" description="time constant">
      <Real unit="s" start="0.5" min="0.001" max="100"/>
    </ScalarVariable>
    <ScalarVariable name="u" valueReference="2" causality="input" variability="continuous" description="input">
      <Real unit="1" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="y" valueReference="3" causality="output" variability="continuous" initial="exact"
      description="lagged output">
      <Real unit="1" start="0"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="4" dependencies=""/></Outputs>
  </ModelStructure>
</fmiModelDescription>
