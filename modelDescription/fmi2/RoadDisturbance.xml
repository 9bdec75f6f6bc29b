<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="RoadDisturbance" guid="{ab47b7ae-7e28-0832-05f6-5bf18b51a112}" description="ISO 8608 random road under four wheels, as actuator disturbances through a quarter-car model" version="0.1.0" generationTool="suspension-codesign 0.1.0" variableNamingConvention="structured" numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="RoadDisturbance" completedIntegratorStepNotNeeded="true" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <CoSimulation modelIdentifier="RoadDisturbance" canHandleVariableCommunicationStepSize="true" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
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
    <!-- index="1" -->
    <ScalarVariable name="time" valueReference="0" description="Simulation time" causality="independent" variability="continuous">
      <Real unit="s"/>
    </ScalarVariable>
    <!-- index="2" -->
    <ScalarVariable name="k" valueReference="1" description="ISO 8608 roughness factor (3..9: classes A-B .. G-H)" causality="parameter" variability="fixed">
      <Real min="3" max="9" start="5"/>
    </ScalarVariable>
    <!-- index="3" -->
    <ScalarVariable name="v" valueReference="2" description="vehicle speed" causality="parameter" variability="fixed">
      <Real unit="m/s" min="0.1" max="100" start="20"/>
    </ScalarVariable>
    <!-- index="4" -->
    <ScalarVariable name="L" valueReference="3" description="road length (also the period of the harmonic sum)" causality="parameter" variability="fixed">
      <Real unit="m" min="1" max="10000" start="400"/>
    </ScalarVariable>
    <!-- index="5" -->
    <ScalarVariable name="t_rest" valueReference="4" description="rest before the front axle enters the road" causality="parameter" variability="fixed">
      <Real unit="s" min="0" max="10000" start="5"/>
    </ScalarVariable>
    <!-- index="6" -->
    <ScalarVariable name="t_rest_after" valueReference="5" description="rest after the front axle leaves the road (sets the evaluation window)" causality="parameter" variability="fixed">
      <Real unit="s" min="0" max="10000" start="5"/>
    </ScalarVariable>
    <!-- index="7" -->
    <ScalarVariable name="wheelbase" valueReference="6" description="front-rear axle distance" causality="parameter" variability="fixed">
      <Real unit="m" min="0" max="100" start="1"/>
    </ScalarVariable>
    <!-- index="8" -->
    <ScalarVariable name="seed" valueReference="7" description="0: the default road (shipped phases); otherwise phases drawn from ChaCha8 with this seed" causality="parameter" variability="fixed">
      <Integer min="0" max="2147483647" start="0"/>
    </ScalarVariable>
    <!-- index="9" -->
    <ScalarVariable name="n0" valueReference="8" description="reference spatial frequency" causality="parameter" variability="fixed">
      <Real unit="1/m" min="0.001" max="10" start="0.1"/>
    </ScalarVariable>
    <!-- index="10" -->
    <ScalarVariable name="n_max" valueReference="9" description="highest spatial frequency (harmonics: round(n_max L))" causality="parameter" variability="fixed">
      <Real unit="1/m" min="0.01" max="100" start="10"/>
    </ScalarVariable>
    <!-- index="11" -->
    <ScalarVariable name="m_u" valueReference="10" description="unsprung mass per corner" causality="parameter" variability="fixed">
      <Real unit="kg" min="0.001" max="10000" start="5"/>
    </ScalarVariable>
    <!-- index="12" -->
    <ScalarVariable name="k_t" valueReference="11" description="tyre stiffness" causality="parameter" variability="fixed">
      <Real unit="N/m" min="1" max="100000000" start="100000"/>
    </ScalarVariable>
    <!-- index="13" -->
    <ScalarVariable name="K_s" valueReference="12" description="suspension stiffness per corner" causality="parameter" variability="fixed">
      <Real unit="N/m" min="0" max="100000000" start="13000"/>
    </ScalarVariable>
    <!-- index="14" -->
    <ScalarVariable name="B_s" valueReference="13" description="suspension damping per corner" causality="parameter" variability="fixed">
      <Real unit="N.s/m" min="0" max="100000000" start="1800"/>
    </ScalarVariable>
    <!-- index="15" -->
    <ScalarVariable name="G_CAL" valueReference="14" description="calibration gain from body force to actuator units" causality="parameter" variability="fixed">
      <Real unit="Nm/N" min="0" max="1" start="0.004350835157910178"/>
    </ScalarVariable>
    <!-- index="16" -->
    <ScalarVariable name="sample_period" valueReference="15" description="sample period of the road and the quarter car" causality="parameter" variability="fixed">
      <Real unit="s" min="1e-6" max="1" start="0.001"/>
    </ScalarVariable>
    <!-- index="17" -->
    <ScalarVariable name="d_fr" valueReference="16" description="disturbance at actuator fr" causality="output" variability="discrete" initial="calculated">
      <Real unit="Nm"/>
    </ScalarVariable>
    <!-- index="18" -->
    <ScalarVariable name="d_fl" valueReference="17" description="disturbance at actuator fl" causality="output" variability="discrete" initial="calculated">
      <Real unit="Nm"/>
    </ScalarVariable>
    <!-- index="19" -->
    <ScalarVariable name="d_rr" valueReference="18" description="disturbance at actuator rr" causality="output" variability="discrete" initial="calculated">
      <Real unit="Nm"/>
    </ScalarVariable>
    <!-- index="20" -->
    <ScalarVariable name="d_rl" valueReference="19" description="disturbance at actuator rl" causality="output" variability="discrete" initial="calculated">
      <Real unit="Nm"/>
    </ScalarVariable>
    <!-- index="21" -->
    <ScalarVariable name="zr_fr" valueReference="20" description="road height under wheel fr" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index="22" -->
    <ScalarVariable name="zr_fl" valueReference="21" description="road height under wheel fl" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index="23" -->
    <ScalarVariable name="zr_rr" valueReference="22" description="road height under wheel rr" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index="24" -->
    <ScalarVariable name="zr_rl" valueReference="23" description="road height under wheel rl" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="17" dependencies=""/>
      <Unknown index="18" dependencies=""/>
      <Unknown index="19" dependencies=""/>
      <Unknown index="20" dependencies=""/>
      <Unknown index="21" dependencies=""/>
      <Unknown index="22" dependencies=""/>
      <Unknown index="23" dependencies=""/>
      <Unknown index="24" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="17" dependencies="2 3 4 5 6 7 8 9 10 11 12 13 14 15 16"/>
      <Unknown index="18" dependencies="2 3 4 5 6 7 8 9 10 11 12 13 14 15 16"/>
      <Unknown index="19" dependencies="2 3 4 5 6 7 8 9 10 11 12 13 14 15 16"/>
      <Unknown index="20" dependencies="2 3 4 5 6 7 8 9 10 11 12 13 14 15 16"/>
      <Unknown index="21" dependencies="2 3 4 5 6 7 8 9 10 11 12 13 14 15 16"/>
      <Unknown index="22" dependencies="2 3 4 5 6 7 8 9 10 11 12 13 14 15 16"/>
      <Unknown index="23" dependencies="2 3 4 5 6 7 8 9 10 11 12 13 14 15 16"/>
      <Unknown index="24" dependencies="2 3 4 5 6 7 8 9 10 11 12 13 14 15 16"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
