<?xml version="1.0" encoding="UTF-8"?>
<!-- A bouncing ball with Model Exchange only (no Co-Simulation): h' = v, v' = -g; one event indicator, h,
     whose zero crossing is a bounce (v := -e v at the state event; below v_min the ball rests). With
     maxBounces > 0 the event update of that bounce sets terminateSimulation. From h(0) = h0, v(0) = 0 the
     bounces are at t1 = sqrt(2 h0 / g), t(k+1) = t(k) + 2 e^k v1 / g with v1 = g t1. No units. -->
<fmiModelDescription fmiVersion="2.0" modelName="bouncing_ball_me" guid="{5c1a4f7e-2b90-4f1e-9d55-0b0a11ba1102}"
  generationTool="hand-written (foreign-style corpus)" numberOfEventIndicators="1">
  <ModelExchange modelIdentifier="bouncing_ball_me" completedIntegratorStepNotNeeded="true"/>
  <DefaultExperiment startTime="0" stopTime="3" stepSize="0.01"/>
  <ModelVariables>
    <ScalarVariable name="h" valueReference="0" causality="output" variability="continuous" initial="exact">
      <Real start="1" reinit="true"/>
    </ScalarVariable>
    <ScalarVariable name="der(h)" valueReference="1" causality="local" variability="continuous">
      <Real derivative="1"/>
    </ScalarVariable>
    <ScalarVariable name="v" valueReference="2" causality="output" variability="continuous" initial="exact">
      <Real start="0" reinit="true"/>
    </ScalarVariable>
    <ScalarVariable name="der(v)" valueReference="3" causality="local" variability="continuous">
      <Real derivative="3"/>
    </ScalarVariable>
    <ScalarVariable name="g" valueReference="4" causality="parameter" variability="fixed">
      <Real start="9.81"/>
    </ScalarVariable>
    <ScalarVariable name="e" valueReference="5" causality="parameter" variability="tunable">
      <Real start="0.7"/>
    </ScalarVariable>
    <ScalarVariable name="v_min" valueReference="6" causality="parameter" variability="fixed">
      <Real start="0.1"/>
    </ScalarVariable>
    <ScalarVariable name="maxBounces" valueReference="7" causality="parameter" variability="fixed">
      <Integer start="0"/>
    </ScalarVariable>
    <ScalarVariable name="bounces" valueReference="8" causality="output" variability="discrete" initial="exact">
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
      <Unknown index="4" dependencies=""/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="2" dependencies="3"/>
      <Unknown index="4" dependencies="5"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
