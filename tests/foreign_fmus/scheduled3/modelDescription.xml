<?xml version="1.0" encoding="UTF-8"?>
<!-- FMI 3.0 Scheduled Execution only (chapter 5): a counter in a model partition activated by a periodic
     input Clock of 10 ms. No Co-Simulation or Model Exchange interface: fmikit runs neither the interface
     nor Clock variables, and says so. -->
<fmiModelDescription fmiVersion="3.0" modelName="scheduled3" instantiationToken="{1d5e8a73-9b20-4c4f-8e61-sched0000007}"
  generationTool="hand-written (foreign-style corpus)">
  <ScheduledExecution modelIdentifier="scheduled3"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous"
      description="simulation time"/>
    <Clock name="tick" valueReference="1" causality="input" variability="discrete" intervalVariability="constant"
      intervalDecimal="0.01" description="activates the counting partition"/>
    <Int32 name="ticks" valueReference="2" causality="output" variability="discrete" clocks="1" initial="exact"
      start="0" description="how many times the partition ran"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="2"/>
  </ModelStructure>
</fmiModelDescription>
