<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="SuspensionController" instantiationToken="{ceada26a-4113-09b3-9e1c-0ed1b542683a}" description="PID control architecture of the Haemers et al. active suspension (actuator class per axle, sensor and loop switches, 12 gains, saturation, delay)" version="0.1.0" generationTool="suspension-codesign 0.1.0" variableNamingConvention="structured">
  <ModelExchange modelIdentifier="SuspensionController" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false"/>
  <CoSimulation modelIdentifier="SuspensionController" canHandleVariableCommunicationStepSize="true" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false"/>
  <UnitDefinitions>
    <Unit name="%">
      <BaseUnit factor="0.01"/>
    </Unit>
    <Unit name="Nm">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="Nm.s/mm">
      <BaseUnit kg="1" m="1" s="-1" factor="1000"/>
    </Unit>
    <Unit name="Nm.s2/mm">
      <BaseUnit kg="1" m="1" factor="1000"/>
    </Unit>
    <Unit name="Nm.s3/mm">
      <BaseUnit kg="1" m="1" s="1" factor="1000"/>
    </Unit>
    <Unit name="Nm/(mm.s)">
      <BaseUnit kg="1" m="1" s="-3" factor="1000"/>
    </Unit>
    <Unit name="Nm/mm">
      <BaseUnit kg="1" m="1" s="-2" factor="1000"/>
    </Unit>
    <Unit name="mm">
      <BaseUnit m="1" factor="0.001"/>
    </Unit>
    <Unit name="mm/s^2">
      <BaseUnit m="1" s="-2" factor="0.001"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Mode changes, events and steps"/>
    <Category name="logStatusError" description="Calls that return Error, with the variable or argument at fault"/>
    <Category name="logStatusFatal" description="Calls that return Fatal (a panic inside the model)"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="30" stepSize="0.001"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" description="Simulation time" causality="independent" variability="continuous" unit="s"/>
    <Float64 name="z" valueReference="1" description="measured heave of the platform (position sensor)" causality="input" variability="continuous" unit="mm" start="0"/>
    <Float64 name="zddot" valueReference="2" description="measured heave acceleration (acceleration sensor)" causality="input" variability="continuous" unit="mm/s^2" start="0"/>
    <Float64 name="d_fr" valueReference="3" description="road disturbance at actuator fr, added after saturation" causality="input" variability="continuous" unit="Nm" start="0"/>
    <Float64 name="d_fl" valueReference="4" description="road disturbance at actuator fl, added after saturation" causality="input" variability="continuous" unit="Nm" start="0"/>
    <Float64 name="d_rr" valueReference="5" description="road disturbance at actuator rr, added after saturation" causality="input" variability="continuous" unit="Nm" start="0"/>
    <Float64 name="d_rl" valueReference="6" description="road disturbance at actuator rl, added after saturation" causality="input" variability="continuous" unit="Nm" start="0"/>
    <Int32 name="i_act_f" valueReference="7" description="actuator class on the front axle: 0 none, else 1..n_classes with output limit class_limit_k" causality="parameter" variability="tunable" min="0" max="8" start="0"/>
    <Int32 name="i_act_r" valueReference="8" description="actuator class on the rear axle: 0 none, else 1..n_classes with output limit class_limit_k" causality="parameter" variability="tunable" min="0" max="8" start="0"/>
    <Boolean name="b_sen_z" valueReference="9" description="position sensor present" causality="parameter" variability="tunable" start="false"/>
    <Boolean name="b_sen_zdd" valueReference="10" description="acceleration sensor present" causality="parameter" variability="tunable" start="false"/>
    <Boolean name="b_cl_z" valueReference="11" description="position PID loop present (needs b_sen_z)" causality="parameter" variability="tunable" start="false"/>
    <Boolean name="b_cl_zdd" valueReference="12" description="acceleration PID loop present (needs b_sen_zdd)" causality="parameter" variability="tunable" start="false"/>
    <Float64 name="kp_z_f" valueReference="13" description="proportional gain; the paper's Kp_z_f column (its Ti/Td act as parallel Ki/Kd); the paper's search space 0..2" causality="parameter" variability="tunable" unit="Nm/mm" min="0" start="0"/>
    <Float64 name="ki_z_f" valueReference="14" description="integral gain of the parallel PID Kp + Ki/s + Kd s; the paper's Ti_z_f column (its Ti/Td act as parallel Ki/Kd); the paper's search space 0..0.01" causality="parameter" variability="tunable" unit="Nm/(mm.s)" min="0" start="0"/>
    <Float64 name="kd_z_f" valueReference="15" description="derivative gain of the parallel PID Kp + Ki/s + Kd s; the paper's Td_z_f column (its Ti/Td act as parallel Ki/Kd); the paper's search space 0..0.01" causality="parameter" variability="tunable" unit="Nm.s/mm" min="0" start="0"/>
    <Float64 name="kp_z_r" valueReference="16" description="proportional gain; the paper's Kp_z_r column (its Ti/Td act as parallel Ki/Kd); the paper's search space 0..2" causality="parameter" variability="tunable" unit="Nm/mm" min="0" start="0"/>
    <Float64 name="ki_z_r" valueReference="17" description="integral gain of the parallel PID Kp + Ki/s + Kd s; the paper's Ti_z_r column (its Ti/Td act as parallel Ki/Kd); the paper's search space 0..0.01" causality="parameter" variability="tunable" unit="Nm/(mm.s)" min="0" start="0"/>
    <Float64 name="kd_z_r" valueReference="18" description="derivative gain of the parallel PID Kp + Ki/s + Kd s; the paper's Td_z_r column (its Ti/Td act as parallel Ki/Kd); the paper's search space 0..0.01" causality="parameter" variability="tunable" unit="Nm.s/mm" min="0" start="0"/>
    <Float64 name="kp_zdd_f" valueReference="19" description="proportional gain; the paper's Kp_zdd_f column (its Ti/Td act as parallel Ki/Kd); the paper's search space 0..0.05" causality="parameter" variability="tunable" unit="Nm.s2/mm" min="0" start="0"/>
    <Float64 name="ki_zdd_f" valueReference="20" description="integral gain of the parallel PID Kp + Ki/s + Kd s; the paper's Ti_zdd_f column (its Ti/Td act as parallel Ki/Kd); the paper's search space 0..0.01" causality="parameter" variability="tunable" unit="Nm.s/mm" min="0" start="0"/>
    <Float64 name="kd_zdd_f" valueReference="21" description="derivative gain of the parallel PID Kp + Ki/s + Kd s; the paper's Td_zdd_f column (its Ti/Td act as parallel Ki/Kd); the paper's search space 0..0.01" causality="parameter" variability="tunable" unit="Nm.s3/mm" min="0" start="0"/>
    <Float64 name="kp_zdd_r" valueReference="22" description="proportional gain; the paper's Kp_zdd_r column (its Ti/Td act as parallel Ki/Kd); the paper's search space 0..0.05" causality="parameter" variability="tunable" unit="Nm.s2/mm" min="0" start="0"/>
    <Float64 name="ki_zdd_r" valueReference="23" description="integral gain of the parallel PID Kp + Ki/s + Kd s; the paper's Ti_zdd_r column (its Ti/Td act as parallel Ki/Kd); the paper's search space 0..0.01" causality="parameter" variability="tunable" unit="Nm.s/mm" min="0" start="0"/>
    <Float64 name="kd_zdd_r" valueReference="24" description="derivative gain of the parallel PID Kp + Ki/s + Kd s; the paper's Td_zdd_r column (its Ti/Td act as parallel Ki/Kd); the paper's search space 0..0.01" causality="parameter" variability="tunable" unit="Nm.s3/mm" min="0" start="0"/>
    <Float64 name="sample_period" valueReference="25" description="controller sample period" causality="parameter" variability="fixed" unit="s" min="1e-6" start="0.001"/>
    <Int32 name="delay_samples" valueReference="26" description="delay of the control effort in samples (the rig's measurement and computation latency)" causality="parameter" variability="fixed" min="0" max="100" start="2"/>
    <Float64 name="u_fr" valueReference="27" description="actuator command fr: saturated front effort (delayed) plus d_fr" causality="output" variability="continuous" initial="calculated" unit="Nm"/>
    <Float64 name="u_fl" valueReference="28" description="actuator command fl: saturated front effort (delayed) plus d_fl" causality="output" variability="continuous" initial="calculated" unit="Nm"/>
    <Float64 name="u_rr" valueReference="29" description="actuator command rr: saturated rear effort (delayed) plus d_rr" causality="output" variability="continuous" initial="calculated" unit="Nm"/>
    <Float64 name="u_rl" valueReference="30" description="actuator command rl: saturated rear effort (delayed) plus d_rl" causality="output" variability="continuous" initial="calculated" unit="Nm"/>
    <Float64 name="f_front_sat" valueReference="31" description="saturated, delayed front control effort" causality="output" variability="discrete" initial="calculated" unit="Nm"/>
    <Float64 name="f_rear_sat" valueReference="32" description="saturated, delayed rear control effort" causality="output" variability="discrete" initial="calculated" unit="Nm"/>
    <Float64 name="cost_percent" valueReference="33" description="hardware cost in percent of the most expensive configuration (see the FMU documentation, Cost)" causality="output" variability="discrete" initial="calculated" unit="%"/>
    <Int32 name="n_classes" valueReference="34" description="actuator classes of the catalogue (class_limit_k, class_cost_k for k = 1..n_classes)" causality="parameter" variability="fixed" min="1" max="8" start="3"/>
    <Float64 name="class_limit_1" valueReference="35" description="largest output of actuator class 1" causality="parameter" variability="fixed" unit="Nm" min="0" start="1"/>
    <Float64 name="class_limit_2" valueReference="36" description="largest output of actuator class 2" causality="parameter" variability="fixed" unit="Nm" min="0" start="2"/>
    <Float64 name="class_limit_3" valueReference="37" description="largest output of actuator class 3" causality="parameter" variability="fixed" unit="Nm" min="0" start="5"/>
    <Float64 name="class_limit_4" valueReference="38" description="largest output of actuator class 4" causality="parameter" variability="fixed" unit="Nm" min="0" start="0"/>
    <Float64 name="class_limit_5" valueReference="39" description="largest output of actuator class 5" causality="parameter" variability="fixed" unit="Nm" min="0" start="0"/>
    <Float64 name="class_limit_6" valueReference="40" description="largest output of actuator class 6" causality="parameter" variability="fixed" unit="Nm" min="0" start="0"/>
    <Float64 name="class_limit_7" valueReference="41" description="largest output of actuator class 7" causality="parameter" variability="fixed" unit="Nm" min="0" start="0"/>
    <Float64 name="class_limit_8" valueReference="42" description="largest output of actuator class 8" causality="parameter" variability="fixed" unit="Nm" min="0" start="0"/>
    <Float64 name="class_cost_1" valueReference="43" description="raw cost of actuator class 1 per axle" causality="parameter" variability="fixed" min="0" start="5.7"/>
    <Float64 name="class_cost_2" valueReference="44" description="raw cost of actuator class 2 per axle" causality="parameter" variability="fixed" min="0" start="14.3"/>
    <Float64 name="class_cost_3" valueReference="45" description="raw cost of actuator class 3 per axle" causality="parameter" variability="fixed" min="0" start="42.9"/>
    <Float64 name="class_cost_4" valueReference="46" description="raw cost of actuator class 4 per axle" causality="parameter" variability="fixed" min="0" start="0"/>
    <Float64 name="class_cost_5" valueReference="47" description="raw cost of actuator class 5 per axle" causality="parameter" variability="fixed" min="0" start="0"/>
    <Float64 name="class_cost_6" valueReference="48" description="raw cost of actuator class 6 per axle" causality="parameter" variability="fixed" min="0" start="0"/>
    <Float64 name="class_cost_7" valueReference="49" description="raw cost of actuator class 7 per axle" causality="parameter" variability="fixed" min="0" start="0"/>
    <Float64 name="class_cost_8" valueReference="50" description="raw cost of actuator class 8 per axle" causality="parameter" variability="fixed" min="0" start="0"/>
    <Float64 name="sensor_z_cost" valueReference="51" description="raw cost of the position sensor" causality="parameter" variability="fixed" min="0" start="1.4"/>
    <Float64 name="sensor_zdd_cost" valueReference="52" description="raw cost of the acceleration sensor" causality="parameter" variability="fixed" min="0" start="4.3"/>
    <Float64 name="loop_cost" valueReference="53" description="raw cost of each PID loop" causality="parameter" variability="fixed" min="0" start="2.1"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="27" dependencies="1 2 3 4 5 6"/>
    <Output valueReference="28" dependencies="1 2 3 4 5 6"/>
    <Output valueReference="29" dependencies="1 2 3 4 5 6"/>
    <Output valueReference="30" dependencies="1 2 3 4 5 6"/>
    <Output valueReference="31" dependencies=""/>
    <Output valueReference="32" dependencies=""/>
    <Output valueReference="33" dependencies=""/>
    <InitialUnknown valueReference="27" dependencies="1 2 3 4 5 6"/>
    <InitialUnknown valueReference="28" dependencies="1 2 3 4 5 6"/>
    <InitialUnknown valueReference="29" dependencies="1 2 3 4 5 6"/>
    <InitialUnknown valueReference="30" dependencies="1 2 3 4 5 6"/>
    <InitialUnknown valueReference="31" dependencies=""/>
    <InitialUnknown valueReference="32" dependencies=""/>
    <InitialUnknown valueReference="33" dependencies=""/>
  </ModelStructure>
</fmiModelDescription>
