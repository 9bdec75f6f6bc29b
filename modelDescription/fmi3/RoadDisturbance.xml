<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="RoadDisturbance" instantiationToken="{ab47b7ae-7e28-0832-05f6-5bf18b51a112}" description="ISO 8608 random road under four wheels, as actuator disturbances through a quarter-car model" version="0.1.0" generationTool="suspension-codesign 0.1.0" variableNamingConvention="structured">
  <ModelExchange modelIdentifier="RoadDisturbance" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false"/>
  <CoSimulation modelIdentifier="RoadDisturbance" canHandleVariableCommunicationStepSize="true" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false"/>
  <UnitDefinitions>
    <Unit name="1/m">
      <BaseUnit m="-1"/>
    </Unit>
    <Unit name="N.s/m">
      <BaseUnit kg="1" s="-1"/>
    </Unit>
    <Unit name="N/m">
      <BaseUnit kg="1" s="-2"/>
    </Unit>
    <Unit name="Nm">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="Nm/N">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="kg">
      <BaseUnit kg="1"/>
    </Unit>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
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
    <Float64 name="k" valueReference="1" description="ISO 8608 roughness factor (3..9: classes A-B .. G-H)" causality="parameter" variability="fixed" min="3" max="9" start="5"/>
    <Float64 name="v" valueReference="2" description="vehicle speed" causality="parameter" variability="fixed" unit="m/s" min="0.1" max="100" start="20"/>
    <Float64 name="L" valueReference="3" description="road length (also the period of the harmonic sum)" causality="parameter" variability="fixed" unit="m" min="1" max="10000" start="400"/>
    <Float64 name="t_rest" valueReference="4" description="rest before the front axle enters the road" causality="parameter" variability="fixed" unit="s" min="0" max="10000" start="5"/>
    <Float64 name="t_rest_after" valueReference="5" description="rest after the front axle leaves the road (sets the evaluation window)" causality="parameter" variability="fixed" unit="s" min="0" max="10000" start="5"/>
    <Float64 name="wheelbase" valueReference="6" description="front-rear axle distance" causality="parameter" variability="fixed" unit="m" min="0" max="100" start="1"/>
    <Int32 name="seed" valueReference="7" description="0: the default road (shipped phases); otherwise phases drawn from ChaCha8 with this seed" causality="parameter" variability="fixed" min="0" max="2147483647" start="0"/>
    <Float64 name="n0" valueReference="8" description="reference spatial frequency" causality="parameter" variability="fixed" unit="1/m" min="0.001" max="10" start="0.1"/>
    <Float64 name="n_max" valueReference="9" description="highest spatial frequency (harmonics: round(n_max L))" causality="parameter" variability="fixed" unit="1/m" min="0.01" max="100" start="10"/>
    <Float64 name="m_u" valueReference="10" description="unsprung mass per corner" causality="parameter" variability="fixed" unit="kg" min="0.001" max="10000" start="5"/>
    <Float64 name="k_t" valueReference="11" description="tyre stiffness" causality="parameter" variability="fixed" unit="N/m" min="1" max="100000000" start="100000"/>
    <Float64 name="K_s" valueReference="12" description="suspension stiffness per corner" causality="parameter" variability="fixed" unit="N/m" min="0" max="100000000" start="13000"/>
    <Float64 name="B_s" valueReference="13" description="suspension damping per corner" causality="parameter" variability="fixed" unit="N.s/m" min="0" max="100000000" start="1800"/>
    <Float64 name="G_CAL" valueReference="14" description="calibration gain from body force to actuator units" causality="parameter" variability="fixed" unit="Nm/N" min="0" max="1" start="0.004350835157910178"/>
    <Float64 name="sample_period" valueReference="15" description="sample period of the road and the quarter car" causality="parameter" variability="fixed" unit="s" min="1e-6" max="1" start="0.001"/>
    <Float64 name="d_fr" valueReference="16" description="disturbance at actuator fr" causality="output" variability="discrete" initial="calculated" unit="Nm"/>
    <Float64 name="d_fl" valueReference="17" description="disturbance at actuator fl" causality="output" variability="discrete" initial="calculated" unit="Nm"/>
    <Float64 name="d_rr" valueReference="18" description="disturbance at actuator rr" causality="output" variability="discrete" initial="calculated" unit="Nm"/>
    <Float64 name="d_rl" valueReference="19" description="disturbance at actuator rl" causality="output" variability="discrete" initial="calculated" unit="Nm"/>
    <Float64 name="zr_fr" valueReference="20" description="road height under wheel fr" causality="output" variability="discrete" initial="calculated" unit="m"/>
    <Float64 name="zr_fl" valueReference="21" description="road height under wheel fl" causality="output" variability="discrete" initial="calculated" unit="m"/>
    <Float64 name="zr_rr" valueReference="22" description="road height under wheel rr" causality="output" variability="discrete" initial="calculated" unit="m"/>
    <Float64 name="zr_rl" valueReference="23" description="road height under wheel rl" causality="output" variability="discrete" initial="calculated" unit="m"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="16" dependencies=""/>
    <Output valueReference="17" dependencies=""/>
    <Output valueReference="18" dependencies=""/>
    <Output valueReference="19" dependencies=""/>
    <Output valueReference="20" dependencies=""/>
    <Output valueReference="21" dependencies=""/>
    <Output valueReference="22" dependencies=""/>
    <Output valueReference="23" dependencies=""/>
    <InitialUnknown valueReference="16" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15"/>
    <InitialUnknown valueReference="17" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15"/>
    <InitialUnknown valueReference="18" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15"/>
    <InitialUnknown valueReference="19" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15"/>
    <InitialUnknown valueReference="20" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15"/>
    <InitialUnknown valueReference="21" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15"/>
    <InitialUnknown valueReference="22" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15"/>
    <InitialUnknown valueReference="23" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15"/>
  </ModelStructure>
</fmiModelDescription>
