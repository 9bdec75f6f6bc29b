<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="SuspensionPlant" guid="{5928ef96-a87a-6aba-e669-48782daf9220}" description="Default plant of the project: a SURROGATE of the active-suspension lab rig of Haemers et al., Machines 2021, 9(3), 55. Built from the paper's Table 1, its five published frequency-response points (u -&gt; zddot) and its published passive fitness value. It is NOT the paper's identified model, whose matrices are not available." version="0.1.0" generationTool="suspension-codesign 0.1.0" variableNamingConvention="structured" numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="SuspensionPlant" completedIntegratorStepNotNeeded="true" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <CoSimulation modelIdentifier="SuspensionPlant" canHandleVariableCommunicationStepSize="true" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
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
    <!-- index="1" -->
    <ScalarVariable name="time" valueReference="0" description="Simulation time" causality="independent" variability="continuous">
      <Real unit="s"/>
    </ScalarVariable>
    <!-- index="2" -->
    <ScalarVariable name="u_fr" valueReference="1" description="plant input 1" causality="input" variability="continuous">
      <Real unit="Nm" start="0"/>
    </ScalarVariable>
    <!-- index="3" -->
    <ScalarVariable name="u_fl" valueReference="2" description="plant input 2" causality="input" variability="continuous">
      <Real unit="Nm" start="0"/>
    </ScalarVariable>
    <!-- index="4" -->
    <ScalarVariable name="u_rr" valueReference="3" description="plant input 3" causality="input" variability="continuous">
      <Real unit="Nm" start="0"/>
    </ScalarVariable>
    <!-- index="5" -->
    <ScalarVariable name="u_rl" valueReference="4" description="plant input 4" causality="input" variability="continuous">
      <Real unit="Nm" start="0"/>
    </ScalarVariable>
    <!-- index="6" -->
    <ScalarVariable name="z" valueReference="5" description="plant output 1" causality="output" variability="continuous" initial="calculated">
      <Real unit="mm"/>
    </ScalarVariable>
    <!-- index="7" -->
    <ScalarVariable name="zdot" valueReference="6" description="plant output 2" causality="output" variability="continuous" initial="calculated">
      <Real unit="mm/s"/>
    </ScalarVariable>
    <!-- index="8" -->
    <ScalarVariable name="zddot" valueReference="7" description="plant output 3" causality="output" variability="continuous" initial="calculated">
      <Real unit="mm/s^2"/>
    </ScalarVariable>
    <!-- index="9" -->
    <ScalarVariable name="theta" valueReference="8" description="plant output 4" causality="output" variability="continuous" initial="calculated">
      <Real unit="mrad"/>
    </ScalarVariable>
    <!-- index="10" -->
    <ScalarVariable name="x_z" valueReference="9" description="heave displacement of the body CoG (up positive)" causality="local" variability="continuous" initial="exact">
      <Real unit="m" nominal="0.00061" start="0"/>
    </ScalarVariable>
    <!-- index="11" -->
    <ScalarVariable name="x_zdot" valueReference="10" description="heave velocity" causality="local" variability="continuous" initial="exact">
      <Real unit="m/s" nominal="0.0025" start="0"/>
    </ScalarVariable>
    <!-- index="12" -->
    <ScalarVariable name="x_theta" valueReference="11" description="pitch angle (front up positive)" causality="local" variability="continuous" initial="exact">
      <Real unit="rad" nominal="0.0013" start="0"/>
    </ScalarVariable>
    <!-- index="13" -->
    <ScalarVariable name="x_thetadot" valueReference="12" description="pitch rate" causality="local" variability="continuous" initial="exact">
      <Real unit="rad/s" nominal="0.0054" start="0"/>
    </ScalarVariable>
    <!-- index="14" -->
    <ScalarVariable name="x_Fz" valueReference="13" description="total vertical drive force on the body, sum of the 4 corner forces F_i" causality="local" variability="continuous" initial="exact">
      <Real unit="N" nominal="36" start="0"/>
    </ScalarVariable>
    <!-- index="15" -->
    <ScalarVariable name="x_Fzdot" valueReference="14" description="time derivative of Fz (2nd state of the drive lag)" causality="local" variability="continuous" initial="exact">
      <Real unit="N/s" nominal="220" start="0"/>
    </ScalarVariable>
    <!-- index="16" -->
    <ScalarVariable name="x_Mth" valueReference="15" description="pitch moment of the drive forces about the CoG, a(F_fr+F_fl)-b(F_rr+F_rl)" causality="local" variability="continuous" initial="exact">
      <Real unit="N m" nominal="18" start="0"/>
    </ScalarVariable>
    <!-- index="17" -->
    <ScalarVariable name="x_Mthdot" valueReference="16" description="time derivative of Mth (2nd state of the drive lag)" causality="local" variability="continuous" initial="exact">
      <Real unit="N m/s" nominal="110" start="0"/>
    </ScalarVariable>
    <!-- index="18" -->
    <ScalarVariable name="der(x_z)" valueReference="17" description="time derivative of x_z" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s" derivative="10"/>
    </ScalarVariable>
    <!-- index="19" -->
    <ScalarVariable name="der(x_zdot)" valueReference="18" description="time derivative of x_zdot" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s^2" derivative="11"/>
    </ScalarVariable>
    <!-- index="20" -->
    <ScalarVariable name="der(x_theta)" valueReference="19" description="time derivative of x_theta" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s" derivative="12"/>
    </ScalarVariable>
    <!-- index="21" -->
    <ScalarVariable name="der(x_thetadot)" valueReference="20" description="time derivative of x_thetadot" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s^2" derivative="13"/>
    </ScalarVariable>
    <!-- index="22" -->
    <ScalarVariable name="der(x_Fz)" valueReference="21" description="time derivative of x_Fz" causality="local" variability="continuous" initial="calculated">
      <Real unit="N/s" derivative="14"/>
    </ScalarVariable>
    <!-- index="23" -->
    <ScalarVariable name="der(x_Fzdot)" valueReference="22" description="time derivative of x_Fzdot" causality="local" variability="continuous" initial="calculated">
      <Real unit="N/s^2" derivative="15"/>
    </ScalarVariable>
    <!-- index="24" -->
    <ScalarVariable name="der(x_Mth)" valueReference="23" description="time derivative of x_Mth" causality="local" variability="continuous" initial="calculated">
      <Real unit="N m/s" derivative="16"/>
    </ScalarVariable>
    <!-- index="25" -->
    <ScalarVariable name="der(x_Mthdot)" valueReference="24" description="time derivative of x_Mthdot" causality="local" variability="continuous" initial="calculated">
      <Real unit="N m/s^2" derivative="17"/>
    </ScalarVariable>
    <!-- index="26" -->
    <ScalarVariable name="A[1,1]" valueReference="25" description="state matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="27" -->
    <ScalarVariable name="A[1,2]" valueReference="26" description="state matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="1"/>
    </ScalarVariable>
    <!-- index="28" -->
    <ScalarVariable name="A[1,3]" valueReference="27" description="state matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="29" -->
    <ScalarVariable name="A[1,4]" valueReference="28" description="state matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="30" -->
    <ScalarVariable name="A[1,5]" valueReference="29" description="state matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="31" -->
    <ScalarVariable name="A[1,6]" valueReference="30" description="state matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="32" -->
    <ScalarVariable name="A[1,7]" valueReference="31" description="state matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="33" -->
    <ScalarVariable name="A[1,8]" valueReference="32" description="state matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="34" -->
    <ScalarVariable name="A[2,1]" valueReference="33" description="state matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="-892.5506350841058"/>
    </ScalarVariable>
    <!-- index="35" -->
    <ScalarVariable name="A[2,2]" valueReference="34" description="state matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="-123.58393408856848"/>
    </ScalarVariable>
    <!-- index="36" -->
    <ScalarVariable name="A[2,3]" valueReference="35" description="state matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="-0"/>
    </ScalarVariable>
    <!-- index="37" -->
    <ScalarVariable name="A[2,4]" valueReference="36" description="state matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="-0"/>
    </ScalarVariable>
    <!-- index="38" -->
    <ScalarVariable name="A[2,5]" valueReference="37" description="state matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0.017164435290078956"/>
    </ScalarVariable>
    <!-- index="39" -->
    <ScalarVariable name="A[2,6]" valueReference="38" description="state matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="40" -->
    <ScalarVariable name="A[2,7]" valueReference="39" description="state matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="41" -->
    <ScalarVariable name="A[2,8]" valueReference="40" description="state matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="42" -->
    <ScalarVariable name="A[3,1]" valueReference="41" description="state matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="43" -->
    <ScalarVariable name="A[3,2]" valueReference="42" description="state matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="44" -->
    <ScalarVariable name="A[3,3]" valueReference="43" description="state matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="45" -->
    <ScalarVariable name="A[3,4]" valueReference="44" description="state matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="1"/>
    </ScalarVariable>
    <!-- index="46" -->
    <ScalarVariable name="A[3,5]" valueReference="45" description="state matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="47" -->
    <ScalarVariable name="A[3,6]" valueReference="46" description="state matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="48" -->
    <ScalarVariable name="A[3,7]" valueReference="47" description="state matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="49" -->
    <ScalarVariable name="A[3,8]" valueReference="48" description="state matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="50" -->
    <ScalarVariable name="A[4,1]" valueReference="49" description="state matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="-0"/>
    </ScalarVariable>
    <!-- index="51" -->
    <ScalarVariable name="A[4,2]" valueReference="50" description="state matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="-0"/>
    </ScalarVariable>
    <!-- index="52" -->
    <ScalarVariable name="A[4,3]" valueReference="51" description="state matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="-124.46146481570129"/>
    </ScalarVariable>
    <!-- index="53" -->
    <ScalarVariable name="A[4,4]" valueReference="52" description="state matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="-17.23312589755864"/>
    </ScalarVariable>
    <!-- index="54" -->
    <ScalarVariable name="A[4,5]" valueReference="53" description="state matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="55" -->
    <ScalarVariable name="A[4,6]" valueReference="54" description="state matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="56" -->
    <ScalarVariable name="A[4,7]" valueReference="55" description="state matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0.009573958831977022"/>
    </ScalarVariable>
    <!-- index="57" -->
    <ScalarVariable name="A[4,8]" valueReference="56" description="state matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="58" -->
    <ScalarVariable name="A[5,1]" valueReference="57" description="state matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="59" -->
    <ScalarVariable name="A[5,2]" valueReference="58" description="state matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="60" -->
    <ScalarVariable name="A[5,3]" valueReference="59" description="state matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="61" -->
    <ScalarVariable name="A[5,4]" valueReference="60" description="state matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="62" -->
    <ScalarVariable name="A[5,5]" valueReference="61" description="state matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="63" -->
    <ScalarVariable name="A[5,6]" valueReference="62" description="state matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="1"/>
    </ScalarVariable>
    <!-- index="64" -->
    <ScalarVariable name="A[5,7]" valueReference="63" description="state matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="65" -->
    <ScalarVariable name="A[5,8]" valueReference="64" description="state matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="66" -->
    <ScalarVariable name="A[6,1]" valueReference="65" description="state matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="67" -->
    <ScalarVariable name="A[6,2]" valueReference="66" description="state matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="68" -->
    <ScalarVariable name="A[6,3]" valueReference="67" description="state matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="69" -->
    <ScalarVariable name="A[6,4]" valueReference="68" description="state matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="70" -->
    <ScalarVariable name="A[6,5]" valueReference="69" description="state matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="-179.1389511184"/>
    </ScalarVariable>
    <!-- index="71" -->
    <ScalarVariable name="A[6,6]" valueReference="70" description="state matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="-14.5960927112"/>
    </ScalarVariable>
    <!-- index="72" -->
    <ScalarVariable name="A[6,7]" valueReference="71" description="state matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="73" -->
    <ScalarVariable name="A[6,8]" valueReference="72" description="state matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="74" -->
    <ScalarVariable name="A[7,1]" valueReference="73" description="state matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="75" -->
    <ScalarVariable name="A[7,2]" valueReference="74" description="state matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="76" -->
    <ScalarVariable name="A[7,3]" valueReference="75" description="state matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="77" -->
    <ScalarVariable name="A[7,4]" valueReference="76" description="state matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="78" -->
    <ScalarVariable name="A[7,5]" valueReference="77" description="state matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="79" -->
    <ScalarVariable name="A[7,6]" valueReference="78" description="state matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="80" -->
    <ScalarVariable name="A[7,7]" valueReference="79" description="state matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="81" -->
    <ScalarVariable name="A[7,8]" valueReference="80" description="state matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="1"/>
    </ScalarVariable>
    <!-- index="82" -->
    <ScalarVariable name="A[8,1]" valueReference="81" description="state matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="83" -->
    <ScalarVariable name="A[8,2]" valueReference="82" description="state matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="84" -->
    <ScalarVariable name="A[8,3]" valueReference="83" description="state matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="85" -->
    <ScalarVariable name="A[8,4]" valueReference="84" description="state matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="86" -->
    <ScalarVariable name="A[8,5]" valueReference="85" description="state matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="87" -->
    <ScalarVariable name="A[8,6]" valueReference="86" description="state matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="88" -->
    <ScalarVariable name="A[8,7]" valueReference="87" description="state matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="-179.1389511184"/>
    </ScalarVariable>
    <!-- index="89" -->
    <ScalarVariable name="A[8,8]" valueReference="88" description="state matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="-14.5960927112"/>
    </ScalarVariable>
    <!-- index="90" -->
    <ScalarVariable name="B[1,1]" valueReference="89" description="input matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="91" -->
    <ScalarVariable name="B[1,2]" valueReference="90" description="input matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="92" -->
    <ScalarVariable name="B[1,3]" valueReference="91" description="input matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="93" -->
    <ScalarVariable name="B[1,4]" valueReference="92" description="input matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="94" -->
    <ScalarVariable name="B[2,1]" valueReference="93" description="input matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="95" -->
    <ScalarVariable name="B[2,2]" valueReference="94" description="input matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="96" -->
    <ScalarVariable name="B[2,3]" valueReference="95" description="input matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="97" -->
    <ScalarVariable name="B[2,4]" valueReference="96" description="input matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="98" -->
    <ScalarVariable name="B[3,1]" valueReference="97" description="input matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="99" -->
    <ScalarVariable name="B[3,2]" valueReference="98" description="input matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="100" -->
    <ScalarVariable name="B[3,3]" valueReference="99" description="input matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="101" -->
    <ScalarVariable name="B[3,4]" valueReference="100" description="input matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="102" -->
    <ScalarVariable name="B[4,1]" valueReference="101" description="input matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="103" -->
    <ScalarVariable name="B[4,2]" valueReference="102" description="input matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="104" -->
    <ScalarVariable name="B[4,3]" valueReference="103" description="input matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="105" -->
    <ScalarVariable name="B[4,4]" valueReference="104" description="input matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="106" -->
    <ScalarVariable name="B[5,1]" valueReference="105" description="input matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="107" -->
    <ScalarVariable name="B[5,2]" valueReference="106" description="input matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="108" -->
    <ScalarVariable name="B[5,3]" valueReference="107" description="input matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="109" -->
    <ScalarVariable name="B[5,4]" valueReference="108" description="input matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="110" -->
    <ScalarVariable name="B[6,1]" valueReference="109" description="input matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="5699.708792471913"/>
    </ScalarVariable>
    <!-- index="111" -->
    <ScalarVariable name="B[6,2]" valueReference="110" description="input matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="5699.708792471913"/>
    </ScalarVariable>
    <!-- index="112" -->
    <ScalarVariable name="B[6,3]" valueReference="111" description="input matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="5699.708792471913"/>
    </ScalarVariable>
    <!-- index="113" -->
    <ScalarVariable name="B[6,4]" valueReference="112" description="input matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="5699.708792471913"/>
    </ScalarVariable>
    <!-- index="114" -->
    <ScalarVariable name="B[7,1]" valueReference="113" description="input matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="115" -->
    <ScalarVariable name="B[7,2]" valueReference="114" description="input matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="116" -->
    <ScalarVariable name="B[7,3]" valueReference="115" description="input matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="117" -->
    <ScalarVariable name="B[7,4]" valueReference="116" description="input matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="118" -->
    <ScalarVariable name="B[8,1]" valueReference="117" description="input matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="2849.8543962359563"/>
    </ScalarVariable>
    <!-- index="119" -->
    <ScalarVariable name="B[8,2]" valueReference="118" description="input matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="2849.8543962359563"/>
    </ScalarVariable>
    <!-- index="120" -->
    <ScalarVariable name="B[8,3]" valueReference="119" description="input matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="-2849.8543962359563"/>
    </ScalarVariable>
    <!-- index="121" -->
    <ScalarVariable name="B[8,4]" valueReference="120" description="input matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="-2849.8543962359563"/>
    </ScalarVariable>
    <!-- index="122" -->
    <ScalarVariable name="C[1,1]" valueReference="121" description="output matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="1000"/>
    </ScalarVariable>
    <!-- index="123" -->
    <ScalarVariable name="C[1,2]" valueReference="122" description="output matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="124" -->
    <ScalarVariable name="C[1,3]" valueReference="123" description="output matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="125" -->
    <ScalarVariable name="C[1,4]" valueReference="124" description="output matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="126" -->
    <ScalarVariable name="C[1,5]" valueReference="125" description="output matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="127" -->
    <ScalarVariable name="C[1,6]" valueReference="126" description="output matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="128" -->
    <ScalarVariable name="C[1,7]" valueReference="127" description="output matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="129" -->
    <ScalarVariable name="C[1,8]" valueReference="128" description="output matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="130" -->
    <ScalarVariable name="C[2,1]" valueReference="129" description="output matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="131" -->
    <ScalarVariable name="C[2,2]" valueReference="130" description="output matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="1000"/>
    </ScalarVariable>
    <!-- index="132" -->
    <ScalarVariable name="C[2,3]" valueReference="131" description="output matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="133" -->
    <ScalarVariable name="C[2,4]" valueReference="132" description="output matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="134" -->
    <ScalarVariable name="C[2,5]" valueReference="133" description="output matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="135" -->
    <ScalarVariable name="C[2,6]" valueReference="134" description="output matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="136" -->
    <ScalarVariable name="C[2,7]" valueReference="135" description="output matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="137" -->
    <ScalarVariable name="C[2,8]" valueReference="136" description="output matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="138" -->
    <ScalarVariable name="C[3,1]" valueReference="137" description="output matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="-892550.6350841058"/>
    </ScalarVariable>
    <!-- index="139" -->
    <ScalarVariable name="C[3,2]" valueReference="138" description="output matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="-123583.93408856848"/>
    </ScalarVariable>
    <!-- index="140" -->
    <ScalarVariable name="C[3,3]" valueReference="139" description="output matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="-0"/>
    </ScalarVariable>
    <!-- index="141" -->
    <ScalarVariable name="C[3,4]" valueReference="140" description="output matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="-0"/>
    </ScalarVariable>
    <!-- index="142" -->
    <ScalarVariable name="C[3,5]" valueReference="141" description="output matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="17.164435290078956"/>
    </ScalarVariable>
    <!-- index="143" -->
    <ScalarVariable name="C[3,6]" valueReference="142" description="output matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="144" -->
    <ScalarVariable name="C[3,7]" valueReference="143" description="output matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="145" -->
    <ScalarVariable name="C[3,8]" valueReference="144" description="output matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="146" -->
    <ScalarVariable name="C[4,1]" valueReference="145" description="output matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="147" -->
    <ScalarVariable name="C[4,2]" valueReference="146" description="output matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="148" -->
    <ScalarVariable name="C[4,3]" valueReference="147" description="output matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="1000"/>
    </ScalarVariable>
    <!-- index="149" -->
    <ScalarVariable name="C[4,4]" valueReference="148" description="output matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="150" -->
    <ScalarVariable name="C[4,5]" valueReference="149" description="output matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="151" -->
    <ScalarVariable name="C[4,6]" valueReference="150" description="output matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="152" -->
    <ScalarVariable name="C[4,7]" valueReference="151" description="output matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="153" -->
    <ScalarVariable name="C[4,8]" valueReference="152" description="output matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="154" -->
    <ScalarVariable name="D[1,1]" valueReference="153" description="feedthrough matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="155" -->
    <ScalarVariable name="D[1,2]" valueReference="154" description="feedthrough matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="156" -->
    <ScalarVariable name="D[1,3]" valueReference="155" description="feedthrough matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="157" -->
    <ScalarVariable name="D[1,4]" valueReference="156" description="feedthrough matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="158" -->
    <ScalarVariable name="D[2,1]" valueReference="157" description="feedthrough matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="159" -->
    <ScalarVariable name="D[2,2]" valueReference="158" description="feedthrough matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="160" -->
    <ScalarVariable name="D[2,3]" valueReference="159" description="feedthrough matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="161" -->
    <ScalarVariable name="D[2,4]" valueReference="160" description="feedthrough matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="162" -->
    <ScalarVariable name="D[3,1]" valueReference="161" description="feedthrough matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="163" -->
    <ScalarVariable name="D[3,2]" valueReference="162" description="feedthrough matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="164" -->
    <ScalarVariable name="D[3,3]" valueReference="163" description="feedthrough matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="165" -->
    <ScalarVariable name="D[3,4]" valueReference="164" description="feedthrough matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="166" -->
    <ScalarVariable name="D[4,1]" valueReference="165" description="feedthrough matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="167" -->
    <ScalarVariable name="D[4,2]" valueReference="166" description="feedthrough matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="168" -->
    <ScalarVariable name="D[4,3]" valueReference="167" description="feedthrough matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index="169" -->
    <ScalarVariable name="D[4,4]" valueReference="168" description="feedthrough matrix (row-major)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="6" dependencies="10 11 12 13 14 15 16 17"/>
      <Unknown index="7" dependencies="10 11 12 13 14 15 16 17"/>
      <Unknown index="8" dependencies="10 11 12 13 14 15 16 17"/>
      <Unknown index="9" dependencies="10 11 12 13 14 15 16 17"/>
    </Outputs>
    <Derivatives>
      <Unknown index="18" dependencies="2 3 4 5 10 11 12 13 14 15 16 17"/>
      <Unknown index="19" dependencies="2 3 4 5 10 11 12 13 14 15 16 17"/>
      <Unknown index="20" dependencies="2 3 4 5 10 11 12 13 14 15 16 17"/>
      <Unknown index="21" dependencies="2 3 4 5 10 11 12 13 14 15 16 17"/>
      <Unknown index="22" dependencies="2 3 4 5 10 11 12 13 14 15 16 17"/>
      <Unknown index="23" dependencies="2 3 4 5 10 11 12 13 14 15 16 17"/>
      <Unknown index="24" dependencies="2 3 4 5 10 11 12 13 14 15 16 17"/>
      <Unknown index="25" dependencies="2 3 4 5 10 11 12 13 14 15 16 17"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="6" dependencies="10 11 12 13 14 15 16 17 122 123 124 125 126 127 128 129 130 131 132 133 134 135 136 137 138 139 140 141 142 143 144 145 146 147 148 149 150 151 152 153 154 155 156 157 158 159 160 161 162 163 164 165 166 167 168 169"/>
      <Unknown index="7" dependencies="10 11 12 13 14 15 16 17 122 123 124 125 126 127 128 129 130 131 132 133 134 135 136 137 138 139 140 141 142 143 144 145 146 147 148 149 150 151 152 153 154 155 156 157 158 159 160 161 162 163 164 165 166 167 168 169"/>
      <Unknown index="8" dependencies="10 11 12 13 14 15 16 17 122 123 124 125 126 127 128 129 130 131 132 133 134 135 136 137 138 139 140 141 142 143 144 145 146 147 148 149 150 151 152 153 154 155 156 157 158 159 160 161 162 163 164 165 166 167 168 169"/>
      <Unknown index="9" dependencies="10 11 12 13 14 15 16 17 122 123 124 125 126 127 128 129 130 131 132 133 134 135 136 137 138 139 140 141 142 143 144 145 146 147 148 149 150 151 152 153 154 155 156 157 158 159 160 161 162 163 164 165 166 167 168 169"/>
      <Unknown index="18" dependencies="2 3 4 5 10 11 12 13 14 15 16 17 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92 93 94 95 96 97 98 99 100 101 102 103 104 105 106 107 108 109 110 111 112 113 114 115 116 117 118 119 120 121"/>
      <Unknown index="19" dependencies="2 3 4 5 10 11 12 13 14 15 16 17 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92 93 94 95 96 97 98 99 100 101 102 103 104 105 106 107 108 109 110 111 112 113 114 115 116 117 118 119 120 121"/>
      <Unknown index="20" dependencies="2 3 4 5 10 11 12 13 14 15 16 17 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92 93 94 95 96 97 98 99 100 101 102 103 104 105 106 107 108 109 110 111 112 113 114 115 116 117 118 119 120 121"/>
      <Unknown index="21" dependencies="2 3 4 5 10 11 12 13 14 15 16 17 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92 93 94 95 96 97 98 99 100 101 102 103 104 105 106 107 108 109 110 111 112 113 114 115 116 117 118 119 120 121"/>
      <Unknown index="22" dependencies="2 3 4 5 10 11 12 13 14 15 16 17 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92 93 94 95 96 97 98 99 100 101 102 103 104 105 106 107 108 109 110 111 112 113 114 115 116 117 118 119 120 121"/>
      <Unknown index="23" dependencies="2 3 4 5 10 11 12 13 14 15 16 17 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92 93 94 95 96 97 98 99 100 101 102 103 104 105 106 107 108 109 110 111 112 113 114 115 116 117 118 119 120 121"/>
      <Unknown index="24" dependencies="2 3 4 5 10 11 12 13 14 15 16 17 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92 93 94 95 96 97 98 99 100 101 102 103 104 105 106 107 108 109 110 111 112 113 114 115 116 117 118 119 120 121"/>
      <Unknown index="25" dependencies="2 3 4 5 10 11 12 13 14 15 16 17 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 76 77 78 79 80 81 82 83 84 85 86 87 88 89 90 91 92 93 94 95 96 97 98 99 100 101 102 103 104 105 106 107 108 109 110 111 112 113 114 115 116 117 118 119 120 121"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
