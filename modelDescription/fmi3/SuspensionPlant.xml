<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="SuspensionPlant" instantiationToken="{5928ef96-a87a-6aba-e669-48782daf9220}" description="Default plant of the project: a SURROGATE of the active-suspension lab rig of Haemers et al., Machines 2021, 9(3), 55. Built from the paper's Table 1, its five published frequency-response points (u -&gt; zddot) and its published passive fitness value. It is NOT the paper's identified model, whose matrices are not available." version="0.1.0" generationTool="suspension-codesign 0.1.0" variableNamingConvention="structured">
  <ModelExchange modelIdentifier="SuspensionPlant" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="true"/>
  <CoSimulation modelIdentifier="SuspensionPlant" canHandleVariableCommunicationStepSize="true" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="true"/>
  <UnitDefinitions>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
    </Unit>
    <Unit name="N m">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="N m/s">
      <BaseUnit kg="1" m="2" s="-3"/>
    </Unit>
    <Unit name="N m/s^2">
      <BaseUnit kg="1" m="2" s="-4"/>
    </Unit>
    <Unit name="N/s">
      <BaseUnit kg="1" m="1" s="-3"/>
    </Unit>
    <Unit name="N/s^2">
      <BaseUnit kg="1" m="1" s="-4"/>
    </Unit>
    <Unit name="Nm">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
    </Unit>
    <Unit name="m/s^2">
      <BaseUnit m="1" s="-2"/>
    </Unit>
    <Unit name="mm">
      <BaseUnit m="1" factor="0.001"/>
    </Unit>
    <Unit name="mm/s">
      <BaseUnit m="1" s="-1" factor="0.001"/>
    </Unit>
    <Unit name="mm/s^2">
      <BaseUnit m="1" s="-2" factor="0.001"/>
    </Unit>
    <Unit name="mrad">
      <BaseUnit rad="1" factor="0.001"/>
    </Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit s="-1" rad="1"/>
    </Unit>
    <Unit name="rad/s^2">
      <BaseUnit s="-2" rad="1"/>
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
    <Float64 name="u_fr" valueReference="1" description="plant input 1" causality="input" variability="continuous" unit="Nm" start="0"/>
    <Float64 name="u_fl" valueReference="2" description="plant input 2" causality="input" variability="continuous" unit="Nm" start="0"/>
    <Float64 name="u_rr" valueReference="3" description="plant input 3" causality="input" variability="continuous" unit="Nm" start="0"/>
    <Float64 name="u_rl" valueReference="4" description="plant input 4" causality="input" variability="continuous" unit="Nm" start="0"/>
    <Float64 name="z" valueReference="5" description="plant output 1" causality="output" variability="continuous" initial="calculated" unit="mm"/>
    <Float64 name="zdot" valueReference="6" description="plant output 2" causality="output" variability="continuous" initial="calculated" unit="mm/s"/>
    <Float64 name="zddot" valueReference="7" description="plant output 3" causality="output" variability="continuous" initial="calculated" unit="mm/s^2"/>
    <Float64 name="theta" valueReference="8" description="plant output 4" causality="output" variability="continuous" initial="calculated" unit="mrad"/>
    <Float64 name="x_z" valueReference="9" description="heave displacement of the body CoG (up positive)" causality="local" variability="continuous" initial="exact" unit="m" nominal="0.00061" start="0"/>
    <Float64 name="x_zdot" valueReference="10" description="heave velocity" causality="local" variability="continuous" initial="exact" unit="m/s" nominal="0.0025" start="0"/>
    <Float64 name="x_theta" valueReference="11" description="pitch angle (front up positive)" causality="local" variability="continuous" initial="exact" unit="rad" nominal="0.0013" start="0"/>
    <Float64 name="x_thetadot" valueReference="12" description="pitch rate" causality="local" variability="continuous" initial="exact" unit="rad/s" nominal="0.0054" start="0"/>
    <Float64 name="x_Fz" valueReference="13" description="total vertical drive force on the body, sum of the 4 corner forces F_i" causality="local" variability="continuous" initial="exact" unit="N" nominal="36" start="0"/>
    <Float64 name="x_Fzdot" valueReference="14" description="time derivative of Fz (2nd state of the drive lag)" causality="local" variability="continuous" initial="exact" unit="N/s" nominal="220" start="0"/>
    <Float64 name="x_Mth" valueReference="15" description="pitch moment of the drive forces about the CoG, a(F_fr+F_fl)-b(F_rr+F_rl)" causality="local" variability="continuous" initial="exact" unit="N m" nominal="18" start="0"/>
    <Float64 name="x_Mthdot" valueReference="16" description="time derivative of Mth (2nd state of the drive lag)" causality="local" variability="continuous" initial="exact" unit="N m/s" nominal="110" start="0"/>
    <Float64 name="der(x_z)" valueReference="17" description="time derivative of x_z" causality="local" variability="continuous" initial="calculated" unit="m/s" derivative="9"/>
    <Float64 name="der(x_zdot)" valueReference="18" description="time derivative of x_zdot" causality="local" variability="continuous" initial="calculated" unit="m/s^2" derivative="10"/>
    <Float64 name="der(x_theta)" valueReference="19" description="time derivative of x_theta" causality="local" variability="continuous" initial="calculated" unit="rad/s" derivative="11"/>
    <Float64 name="der(x_thetadot)" valueReference="20" description="time derivative of x_thetadot" causality="local" variability="continuous" initial="calculated" unit="rad/s^2" derivative="12"/>
    <Float64 name="der(x_Fz)" valueReference="21" description="time derivative of x_Fz" causality="local" variability="continuous" initial="calculated" unit="N/s" derivative="13"/>
    <Float64 name="der(x_Fzdot)" valueReference="22" description="time derivative of x_Fzdot" causality="local" variability="continuous" initial="calculated" unit="N/s^2" derivative="14"/>
    <Float64 name="der(x_Mth)" valueReference="23" description="time derivative of x_Mth" causality="local" variability="continuous" initial="calculated" unit="N m/s" derivative="15"/>
    <Float64 name="der(x_Mthdot)" valueReference="24" description="time derivative of x_Mthdot" causality="local" variability="continuous" initial="calculated" unit="N m/s^2" derivative="16"/>
    <Float64 name="A" valueReference="25" description="state matrix (row-major)" causality="parameter" variability="fixed" start="0 1 0 0 0 0 0 0 -892.5506350841058 -123.58393408856848 -0 -0 0.017164435290078956 0 0 0 0 0 0 1 0 0 0 0 -0 -0 -124.46146481570129 -17.23312589755864 0 0 0.009573958831977022 0 0 0 0 0 0 1 0 0 0 0 0 0 -179.1389511184 -14.5960927112 0 0 0 0 0 0 0 0 0 1 0 0 0 0 0 0 -179.1389511184 -14.5960927112">
      <Dimension start="8"/>
      <Dimension start="8"/>
    </Float64>
    <Float64 name="B" valueReference="26" description="input matrix (row-major)" causality="parameter" variability="fixed" start="0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 5699.708792471913 5699.708792471913 5699.708792471913 5699.708792471913 0 0 0 0 2849.8543962359563 2849.8543962359563 -2849.8543962359563 -2849.8543962359563">
      <Dimension start="8"/>
      <Dimension start="4"/>
    </Float64>
    <Float64 name="C" valueReference="27" description="output matrix (row-major)" causality="parameter" variability="fixed" start="1000 0 0 0 0 0 0 0 0 1000 0 0 0 0 0 0 -892550.6350841058 -123583.93408856848 -0 -0 17.164435290078956 0 0 0 0 0 1000 0 0 0 0 0">
      <Dimension start="4"/>
      <Dimension start="8"/>
    </Float64>
    <Float64 name="D" valueReference="28" description="feedthrough matrix (row-major)" causality="parameter" variability="fixed" start="0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0">
      <Dimension start="4"/>
      <Dimension start="4"/>
    </Float64>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="5" dependencies="9 10 11 12 13 14 15 16"/>
    <Output valueReference="6" dependencies="9 10 11 12 13 14 15 16"/>
    <Output valueReference="7" dependencies="9 10 11 12 13 14 15 16"/>
    <Output valueReference="8" dependencies="9 10 11 12 13 14 15 16"/>
    <ContinuousStateDerivative valueReference="17" dependencies="1 2 3 4 9 10 11 12 13 14 15 16"/>
    <ContinuousStateDerivative valueReference="18" dependencies="1 2 3 4 9 10 11 12 13 14 15 16"/>
    <ContinuousStateDerivative valueReference="19" dependencies="1 2 3 4 9 10 11 12 13 14 15 16"/>
    <ContinuousStateDerivative valueReference="20" dependencies="1 2 3 4 9 10 11 12 13 14 15 16"/>
    <ContinuousStateDerivative valueReference="21" dependencies="1 2 3 4 9 10 11 12 13 14 15 16"/>
    <ContinuousStateDerivative valueReference="22" dependencies="1 2 3 4 9 10 11 12 13 14 15 16"/>
    <ContinuousStateDerivative valueReference="23" dependencies="1 2 3 4 9 10 11 12 13 14 15 16"/>
    <ContinuousStateDerivative valueReference="24" dependencies="1 2 3 4 9 10 11 12 13 14 15 16"/>
    <InitialUnknown valueReference="5" dependencies="9 10 11 12 13 14 15 16 27 28"/>
    <InitialUnknown valueReference="6" dependencies="9 10 11 12 13 14 15 16 27 28"/>
    <InitialUnknown valueReference="7" dependencies="9 10 11 12 13 14 15 16 27 28"/>
    <InitialUnknown valueReference="8" dependencies="9 10 11 12 13 14 15 16 27 28"/>
    <InitialUnknown valueReference="17" dependencies="1 2 3 4 9 10 11 12 13 14 15 16 25 26"/>
    <InitialUnknown valueReference="18" dependencies="1 2 3 4 9 10 11 12 13 14 15 16 25 26"/>
    <InitialUnknown valueReference="19" dependencies="1 2 3 4 9 10 11 12 13 14 15 16 25 26"/>
    <InitialUnknown valueReference="20" dependencies="1 2 3 4 9 10 11 12 13 14 15 16 25 26"/>
    <InitialUnknown valueReference="21" dependencies="1 2 3 4 9 10 11 12 13 14 15 16 25 26"/>
    <InitialUnknown valueReference="22" dependencies="1 2 3 4 9 10 11 12 13 14 15 16 25 26"/>
    <InitialUnknown valueReference="23" dependencies="1 2 3 4 9 10 11 12 13 14 15 16 25 26"/>
    <InitialUnknown valueReference="24" dependencies="1 2 3 4 9 10 11 12 13 14 15 16 25 26"/>
  </ModelStructure>
</fmiModelDescription>
