<?xml version="1.0" encoding="UTF-8"?>
<!-- FMI 3.0 Co-Simulation with a parameter p_T, an input u_T, an output y_T and a local l_T of every FMI 3.0
     variable type T but Clock (value references 4k+1 ... 4k+4, in the standard's order of the types). The
     outputs are functions of the input and parameter of their type and of the number of steps taken:
     numbers y = u + p + steps (integers wrap at their width, floats add steps/2 in their own precision),
     Boolean u xor p, String p:u, Binary p followed by u, Enumeration u; locals count the steps. The start
     values sit at the types' edges (an Int64 of 2^53 + 1, a UInt64 of 2^64 - 1, ...). No value checks. -->
<fmiModelDescription fmiVersion="3.0" modelName="all_types3" instantiationToken="{3f0c2a71-9d4e-4b1a-8c55-alltypes0003}"
  generationTool="hand-written (foreign-style corpus)" description="a variable of every FMI 3.0 type">
  <CoSimulation modelIdentifier="all_types3" canHandleVariableCommunicationStepSize="true"
    canGetAndSetFMUState="true" canSerializeFMUState="true"/>
  <TypeDefinitions>
    <EnumerationType name="Level">
      <Item name="low" value="1"/>
      <Item name="mid" value="2"/>
      <Item name="high" value="3"/>
    </EnumerationType>
  </TypeDefinitions>
  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.1"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous" description="time"/>
    <Float64 name="p_f64" valueReference="1" causality="parameter" variability="fixed" start="1.5" description="Float64 parameter"/>
    <Float64 name="u_f64" valueReference="2" causality="input" variability="continuous" start="0.25" description="Float64 input"/>
    <Float64 name="y_f64" valueReference="3" causality="output" variability="continuous" initial="calculated" description="u + p + steps/2"/>
    <Float64 name="l_f64" valueReference="4" causality="local" variability="continuous" initial="calculated" description="steps/4"/>
    <Float32 name="p_f32" valueReference="5" causality="parameter" variability="fixed" start="0.1" description="Float32 parameter"/>
    <Float32 name="u_f32" valueReference="6" causality="input" variability="continuous" start="0.2" description="Float32 input"/>
    <Float32 name="y_f32" valueReference="7" causality="output" variability="continuous" initial="calculated" description="u + p + steps/2 in float32"/>
    <Float32 name="l_f32" valueReference="8" causality="local" variability="continuous" initial="calculated" description="steps/4 in float32"/>
    <Int8 name="p_i8" valueReference="9" causality="parameter" variability="fixed" min="-100" max="120" start="120" description="Int8 parameter"/>
    <Int8 name="u_i8" valueReference="10" causality="input" variability="discrete" start="7" description="Int8 input"/>
    <Int8 name="y_i8" valueReference="11" causality="output" variability="discrete" initial="calculated" description="u + p + steps, wrapping at the type's width"/>
    <Int8 name="l_i8" valueReference="12" causality="local" variability="discrete" initial="calculated" description="steps, wrapping"/>
    <UInt8 name="p_u8" valueReference="13" causality="parameter" variability="fixed" start="250" description="UInt8 parameter"/>
    <UInt8 name="u_u8" valueReference="14" causality="input" variability="discrete" start="5" description="UInt8 input"/>
    <UInt8 name="y_u8" valueReference="15" causality="output" variability="discrete" initial="calculated" description="u + p + steps, wrapping at the type's width"/>
    <UInt8 name="l_u8" valueReference="16" causality="local" variability="discrete" initial="calculated" description="steps, wrapping"/>
    <Int16 name="p_i16" valueReference="17" causality="parameter" variability="fixed" start="-32000" description="Int16 parameter"/>
    <Int16 name="u_i16" valueReference="18" causality="input" variability="discrete" start="-768" description="Int16 input"/>
    <Int16 name="y_i16" valueReference="19" causality="output" variability="discrete" initial="calculated" description="u + p + steps, wrapping at the type's width"/>
    <Int16 name="l_i16" valueReference="20" causality="local" variability="discrete" initial="calculated" description="steps, wrapping"/>
    <UInt16 name="p_u16" valueReference="21" causality="parameter" variability="fixed" min="1" max="1000" start="1000" description="UInt16 parameter"/>
    <UInt16 name="u_u16" valueReference="22" causality="input" variability="discrete" start="0" description="UInt16 input"/>
    <UInt16 name="y_u16" valueReference="23" causality="output" variability="discrete" initial="calculated" description="u + p + steps, wrapping at the type's width"/>
    <UInt16 name="l_u16" valueReference="24" causality="local" variability="discrete" initial="calculated" description="steps, wrapping"/>
    <Int32 name="p_i32" valueReference="25" causality="parameter" variability="fixed" start="2147483647" description="Int32 parameter"/>
    <Int32 name="u_i32" valueReference="26" causality="input" variability="discrete" start="0" description="Int32 input"/>
    <Int32 name="y_i32" valueReference="27" causality="output" variability="discrete" initial="calculated" description="u + p + steps, wrapping at the type's width"/>
    <Int32 name="l_i32" valueReference="28" causality="local" variability="discrete" initial="calculated" description="steps, wrapping"/>
    <UInt32 name="p_u32" valueReference="29" causality="parameter" variability="fixed" start="4000000000" description="UInt32 parameter"/>
    <UInt32 name="u_u32" valueReference="30" causality="input" variability="discrete" start="294967295" description="UInt32 input"/>
    <UInt32 name="y_u32" valueReference="31" causality="output" variability="discrete" initial="calculated" description="u + p + steps, wrapping at the type's width"/>
    <UInt32 name="l_u32" valueReference="32" causality="local" variability="discrete" initial="calculated" description="steps, wrapping"/>
    <Int64 name="p_i64" valueReference="33" causality="parameter" variability="fixed" start="9007199254740993" description="Int64 parameter"/>
    <Int64 name="u_i64" valueReference="34" causality="input" variability="discrete" start="0" description="Int64 input"/>
    <Int64 name="y_i64" valueReference="35" causality="output" variability="discrete" initial="calculated" description="u + p + steps, wrapping at the type's width"/>
    <Int64 name="l_i64" valueReference="36" causality="local" variability="discrete" initial="calculated" description="steps, wrapping"/>
    <UInt64 name="p_u64" valueReference="37" causality="parameter" variability="fixed" start="18446744073709551615" description="UInt64 parameter"/>
    <UInt64 name="u_u64" valueReference="38" causality="input" variability="discrete" start="0" description="UInt64 input"/>
    <UInt64 name="y_u64" valueReference="39" causality="output" variability="discrete" initial="calculated" description="u + p + steps, wrapping at the type's width"/>
    <UInt64 name="l_u64" valueReference="40" causality="local" variability="discrete" initial="calculated" description="steps, wrapping"/>
    <Boolean name="p_b" valueReference="41" causality="parameter" variability="fixed" start="true" description="Boolean parameter"/>
    <Boolean name="u_b" valueReference="42" causality="input" variability="discrete" start="false" description="Boolean input"/>
    <Boolean name="y_b" valueReference="43" causality="output" variability="discrete" initial="calculated" description="u xor p"/>
    <Boolean name="l_b" valueReference="44" causality="local" variability="discrete" initial="calculated" description="steps is odd"/>
    <String name="p_s" valueReference="45" causality="parameter" variability="fixed" description="String parameter">
      <Start value="p"/>
    </String>
    <String name="u_s" valueReference="46" causality="input" variability="discrete" description="String input">
      <Start value="u"/>
    </String>
    <String name="y_s" valueReference="47" causality="output" variability="discrete" initial="calculated" description="p:u"/>
    <String name="l_s" valueReference="48" causality="local" variability="discrete" initial="calculated" description="step n"/>
    <Binary name="p_bin" valueReference="49" causality="parameter" variability="fixed" maxSize="64" description="Binary parameter">
      <Start value="00ff10"/>
    </Binary>
    <Binary name="u_bin" valueReference="50" causality="input" variability="discrete" maxSize="64" description="Binary input">
      <Start value="abcd"/>
    </Binary>
    <Binary name="y_bin" valueReference="51" causality="output" variability="discrete" initial="calculated" maxSize="128" description="p followed by u"/>
    <Binary name="l_bin" valueReference="52" causality="local" variability="discrete" initial="calculated" maxSize="8" description="steps, 8 bytes little-endian"/>
    <Enumeration name="p_e" valueReference="53" causality="parameter" variability="fixed" declaredType="Level" start="2" description="Enumeration parameter"/>
    <Enumeration name="u_e" valueReference="54" causality="input" variability="discrete" declaredType="Level" start="3" description="Enumeration input"/>
    <Enumeration name="y_e" valueReference="55" causality="output" variability="discrete" declaredType="Level" initial="calculated" description="u"/>
    <Enumeration name="l_e" valueReference="56" causality="local" variability="discrete" declaredType="Level" initial="calculated" description="1 + steps mod 3"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="3" dependencies="2"/>
    <Output valueReference="7" dependencies="6"/>
    <Output valueReference="11" dependencies="10"/>
    <Output valueReference="15" dependencies="14"/>
    <Output valueReference="19" dependencies="18"/>
    <Output valueReference="23" dependencies="22"/>
    <Output valueReference="27" dependencies="26"/>
    <Output valueReference="31" dependencies="30"/>
    <Output valueReference="35" dependencies="34"/>
    <Output valueReference="39" dependencies="38"/>
    <Output valueReference="43" dependencies="42"/>
    <Output valueReference="47" dependencies="46"/>
    <Output valueReference="51" dependencies="50"/>
    <Output valueReference="55" dependencies="54"/>
    <InitialUnknown valueReference="3" dependencies="1 2"/>
    <InitialUnknown valueReference="7" dependencies="5 6"/>
    <InitialUnknown valueReference="11" dependencies="9 10"/>
    <InitialUnknown valueReference="15" dependencies="13 14"/>
    <InitialUnknown valueReference="19" dependencies="17 18"/>
    <InitialUnknown valueReference="23" dependencies="21 22"/>
    <InitialUnknown valueReference="27" dependencies="25 26"/>
    <InitialUnknown valueReference="31" dependencies="29 30"/>
    <InitialUnknown valueReference="35" dependencies="33 34"/>
    <InitialUnknown valueReference="39" dependencies="37 38"/>
    <InitialUnknown valueReference="43" dependencies="41 42"/>
    <InitialUnknown valueReference="47" dependencies="45 46"/>
    <InitialUnknown valueReference="51" dependencies="49 50"/>
    <InitialUnknown valueReference="55" dependencies="53 54"/>
  </ModelStructure>
</fmiModelDescription>
