<?xml version="1.0" encoding="UTF-8"?>
<!-- A counter with no Real variable at all: Integer and Boolean inputs, an Enumeration, a String and an
     Integer parameter, Integer and Boolean outputs. It checks nothing, like many tools' FMUs. -->
<fmiModelDescription fmiVersion="2.0" modelName="integer_counter" guid="{9a41c7d2-5e3b-4d6f-a1b8-counter00004}"
  generationTool="hand-written (foreign-style corpus)" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="integer_counter" canHandleVariableCommunicationStepSize="true"/>
  <TypeDefinitions>
    <SimpleType name="Direction">
      <Enumeration>
        <Item name="up" value="1" description="count upwards"/>
        <Item name="down" value="2" description="count downwards"/>
      </Enumeration>
    </SimpleType>
  </TypeDefinitions>
  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.1"/>
  <ModelVariables>
    <ScalarVariable name="increment" valueReference="0" causality="input" variability="discrete"
      description="added at every step">
      <Integer start="1" min="0" max="100"/>
    </ScalarVariable>
    <ScalarVariable name="hold" valueReference="1" causality="input" variability="discrete"
      description="true: the count stays">
      <Boolean start="false"/>
    </ScalarVariable>
    <ScalarVariable name="direction" valueReference="2" causality="parameter" variability="fixed"
      description="counting direction">
      <Enumeration declaredType="Direction" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="limit" valueReference="3" causality="parameter" variability="fixed"
      description="largest count magnitude">
      <Integer start="1000" min="1" max="1000000"/>
    </ScalarVariable>
    <ScalarVariable name="label" valueReference="4" causality="parameter" variability="fixed"
      description="a name for the log">
      <String start="counter"/>
    </ScalarVariable>
    <ScalarVariable name="count" valueReference="5" causality="output" variability="discrete" initial="exact"
      description="the count">
      <Integer start="0"/>
    </ScalarVariable>
    <ScalarVariable name="at_limit" valueReference="6" causality="output" variability="discrete" initial="exact"
      description="the count reached the limit">
      <Boolean start="false"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="6" dependencies=""/><Unknown index="7" dependencies=""/></Outputs>
  </ModelStructure>
</fmiModelDescription>
