<?xml version="1.0" encoding="UTF-8"?>
<!-- The FMI 3.0 twin of bouncing_ball_me: Model Exchange only, h' = v, v' = -g, the event indicator h (a bounce:
     v := -e v at the state event; below v_min the ball rests), the maxBounces-th bounce (if > 0) sets
     terminateSimulation in fmi3UpdateDiscreteStates. No units. -->
<fmiModelDescription fmiVersion="3.0" modelName="bouncing_ball_me3" instantiationToken="{5c1a4f7e-2b90-4f1e-9d55-0b0a11ba1103}"
  generationTool="hand-written (foreign-style corpus)">
  <ModelExchange modelIdentifier="bouncing_ball_me3"/>
  <DefaultExperiment startTime="0" stopTime="3" stepSize="0.01"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous"/>
    <Float64 name="h" valueReference="1" causality="output" variability="continuous" initial="exact" start="1" reinit="true"/>
    <Float64 name="der(h)" valueReference="2" causality="local" variability="continuous" derivative="1"/>
    <Float64 name="v" valueReference="3" causality="output" variability="continuous" initial="exact" start="0" reinit="true"/>
    <Float64 name="der(v)" valueReference="4" causality="local" variability="continuous" derivative="3"/>
    <Float64 name="g" valueReference="5" causality="parameter" variability="fixed" start="9.81"/>
    <Float64 name="e" valueReference="6" causality="parameter" variability="tunable" start="0.7"/>
    <Float64 name="v_min" valueReference="7" causality="parameter" variability="fixed" start="0.1"/>
    <Int32 name="maxBounces" valueReference="8" causality="parameter" variability="fixed" start="0"/>
    <Int32 name="bounces" valueReference="9" causality="output" variability="discrete" initial="exact" start="0"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="1"/>
    <Output valueReference="3"/>
    <Output valueReference="9"/>
    <ContinuousStateDerivative valueReference="2"/>
    <ContinuousStateDerivative valueReference="4"/>
    <InitialUnknown valueReference="2"/>
    <InitialUnknown valueReference="4"/>
    <EventIndicator valueReference="1"/>
  </ModelStructure>
</fmiModelDescription>
