<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="Navigator"
  guid="{3e7a9c41-7e45-7fc6-8225-bc5300000034}"
  description="Reference layer of a wheeled mobile robot: the scenario&apos;s reference (eq. 20-21, 29-30), then the navigator (map, planner, path follower, safety check) or the obstacle avoidance of section 3C, from the plant&apos;s pose and range scans to the setpoints v_d and theta_d of the two FOPID loops"
  version="0.1.0"
  license="MIT OR Apache-2.0"
  generationTool="fopid-fmu 0.1.0"
  variableNamingConvention="flat"
  numberOfEventIndicators="0">
  <CoSimulation
    modelIdentifier="Navigator"
    needsExecutionTool="false"
    canHandleVariableCommunicationStepSize="true"
    canInterpolateInputs="false"
    maxOutputDerivativeOrder="0"
    canRunAsynchronuously="false"
    canBeInstantiatedOnlyOncePerProcess="false"
    canNotUseMemoryManagementFunctions="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"
    providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit s="-1" rad="1"/>
    </Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Mode changes: initialization, reset, termination, FMU state get/set"/>
    <Category name="logStatusError" description="Every call that returns fmi2Error, with the reason"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="200" stepSize="0.001"/>
  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="x" valueReference="10" description="x of the chassis centre (eq. 5), from RobotWorld" causality="input" variability="continuous">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="y" valueReference="11" description="y of the chassis centre (eq. 5), from RobotWorld" causality="input" variability="continuous">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="theta" valueReference="12" description="Heading (azimuth) theta, continuous, from RobotWorld" causality="input" variability="continuous">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="v" valueReference="13" description="Forward speed (eq. 14), from RobotWorld" causality="input" variability="continuous">
      <Real unit="m/s" start="0"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="omega" valueReference="14" description="Yaw rate (eq. 14), from RobotWorld" causality="input" variability="continuous">
      <Real unit="rad/s" start="0"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="scan_x" valueReference="15" description="x of the pose the last scan was cast from" causality="input" variability="discrete">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="scan_y" valueReference="16" description="y of the pose the last scan was cast from" causality="input" variability="discrete">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="scan_theta" valueReference="17" description="Heading of the pose the last scan was cast from" causality="input" variability="discrete">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="scan_index" valueReference="18" description="Index of the last scan: a new scan is integrated into the map when it changes" causality="input" variability="discrete">
      <Integer min="0" start="0"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="range_0" valueReference="1000" description="Range reading of one ray of the last scan, from RobotWorld" causality="input" variability="discrete">
      <Real unit="m" start="4"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="range_1" valueReference="1001" description="Range reading of one ray of the last scan, from RobotWorld" causality="input" variability="discrete">
      <Real unit="m" start="4"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="range_2" valueReference="1002" description="Range reading of one ray of the last scan, from RobotWorld" causality="input" variability="discrete">
      <Real unit="m" start="4"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="range_3" valueReference="1003" description="Range reading of one ray of the last scan, from RobotWorld" causality="input" variability="discrete">
      <Real unit="m" start="4"/>
    </ScalarVariable>
    <!-- index 14 -->
    <ScalarVariable name="range_4" valueReference="1004" description="Range reading of one ray of the last scan, from RobotWorld" causality="input" variability="discrete">
      <Real unit="m" start="4"/>
    </ScalarVariable>
    <!-- index 15 -->
    <ScalarVariable name="range_5" valueReference="1005" description="Range reading of one ray of the last scan, from RobotWorld" causality="input" variability="discrete">
      <Real unit="m" start="4"/>
    </ScalarVariable>
    <!-- index 16 -->
    <ScalarVariable name="range_6" valueReference="1006" description="Range reading of one ray of the last scan, from RobotWorld" causality="input" variability="discrete">
      <Real unit="m" start="4"/>
    </ScalarVariable>
    <!-- index 17 -->
    <ScalarVariable name="range_7" valueReference="1007" description="Range reading of one ray of the last scan, from RobotWorld" causality="input" variability="discrete">
      <Real unit="m" start="4"/>
    </ScalarVariable>
    <!-- index 18 -->
    <ScalarVariable name="range_8" valueReference="1008" description="Range reading of one ray of the last scan, from RobotWorld" causality="input" variability="discrete">
      <Real unit="m" start="4"/>
    </ScalarVariable>
    <!-- index 19 -->
    <ScalarVariable name="range_9" valueReference="1009" description="Range reading of one ray of the last scan, from RobotWorld" causality="input" variability="discrete">
      <Real unit="m" start="4"/>
    </ScalarVariable>
    <!-- index 20 -->
    <ScalarVariable name="range_10" valueReference="1010" description="Range reading of one ray of the last scan, from RobotWorld" causality="input" variability="discrete">
      <Real unit="m" start="4"/>
    </ScalarVariable>
    <!-- index 21 -->
    <ScalarVariable name="range_11" valueReference="1011" description="Range reading of one ray of the last scan, from RobotWorld" causality="input" variability="discrete">
      <Real unit="m" start="4"/>
    </ScalarVariable>
    <!-- index 22 -->
    <ScalarVariable name="range_12" valueReference="1012" description="Range reading of one ray of the last scan, from RobotWorld" causality="input" variability="discrete">
      <Real unit="m" start="4"/>
    </ScalarVariable>
    <!-- index 23 -->
    <ScalarVariable name="range_13" valueReference="1013" description="Range reading of one ray of the last scan, from RobotWorld" causality="input" variability="discrete">
      <Real unit="m" start="4"/>
    </ScalarVariable>
    <!-- index 24 -->
    <ScalarVariable name="range_14" valueReference="1014" description="Range reading of one ray of the last scan, from RobotWorld" causality="input" variability="discrete">
      <Real unit="m" start="4"/>
    </ScalarVariable>
    <!-- index 25 -->
    <ScalarVariable name="range_15" valueReference="1015" description="Range reading of one ray of the last scan, from RobotWorld" causality="input" variability="discrete">
      <Real unit="m" start="4"/>
    </ScalarVariable>
    <!-- index 26 -->
    <ScalarVariable name="range_16" valueReference="1016" description="Range reading of one ray of the last scan, from RobotWorld" causality="input" variability="discrete">
      <Real unit="m" start="4"/>
    </ScalarVariable>
    <!-- index 27 -->
    <ScalarVariable name="range_17" valueReference="1017" description="Range reading of one ray of the last scan, from RobotWorld" causality="input" variability="discrete">
      <Real unit="m" start="4"/>
    </ScalarVariable>
    <!-- index 28 -->
    <ScalarVariable name="range_18" valueReference="1018" description="Range reading of one ray of the last scan, from RobotWorld" causality="input" variability="discrete">
      <Real unit="m" start="4"/>
    </ScalarVariable>
    <!-- index 29 -->
    <ScalarVariable name="range_19" valueReference="1019" description="Range reading of one ray of the last scan, from RobotWorld" causality="input" variability="discrete">
      <Real unit="m" start="4"/>
    </ScalarVariable>
    <!-- index 30 -->
    <ScalarVariable name="range_20" valueReference="1020" description="Range reading of one ray of the last scan, from RobotWorld" causality="input" variability="discrete">
      <Real unit="m" start="4"/>
    </ScalarVariable>
    <!-- index 31 -->
    <ScalarVariable name="range_21" valueReference="1021" description="Range reading of one ray of the last scan, from RobotWorld" causality="input" variability="discrete">
      <Real unit="m" start="4"/>
    </ScalarVariable>
    <!-- index 32 -->
    <ScalarVariable name="range_22" valueReference="1022" description="Range reading of one ray of the last scan, from RobotWorld" causality="input" variability="discrete">
      <Real unit="m" start="4"/>
    </ScalarVariable>
    <!-- index 33 -->
    <ScalarVariable name="range_23" valueReference="1023" description="Range reading of one ray of the last scan, from RobotWorld" causality="input" variability="discrete">
      <Real unit="m" start="4"/>
    </ScalarVariable>
    <!-- index 34 -->
    <ScalarVariable name="range_24" valueReference="1024" description="Range reading of one ray of the last scan, from RobotWorld" causality="input" variability="discrete">
      <Real unit="m" start="4"/>
    </ScalarVariable>
    <!-- index 35 -->
    <ScalarVariable name="range_25" valueReference="1025" description="Range reading of one ray of the last scan, from RobotWorld" causality="input" variability="discrete">
      <Real unit="m" start="4"/>
    </ScalarVariable>
    <!-- index 36 -->
    <ScalarVariable name="range_26" valueReference="1026" description="Range reading of one ray of the last scan, from RobotWorld" causality="input" variability="discrete">
      <Real unit="m" start="4"/>
    </ScalarVariable>
    <!-- index 37 -->
    <ScalarVariable name="range_27" valueReference="1027" description="Range reading of one ray of the last scan, from RobotWorld" causality="input" variability="discrete">
      <Real unit="m" start="4"/>
    </ScalarVariable>
    <!-- index 38 -->
    <ScalarVariable name="range_28" valueReference="1028" description="Range reading of one ray of the last scan, from RobotWorld" causality="input" variability="discrete">
      <Real unit="m" start="4"/>
    </ScalarVariable>
    <!-- index 39 -->
    <ScalarVariable name="range_29" valueReference="1029" description="Range reading of one ray of the last scan, from RobotWorld" causality="input" variability="discrete">
      <Real unit="m" start="4"/>
    </ScalarVariable>
    <!-- index 40 -->
    <ScalarVariable name="range_30" valueReference="1030" description="Range reading of one ray of the last scan, from RobotWorld" causality="input" variability="discrete">
      <Real unit="m" start="4"/>
    </ScalarVariable>
    <!-- index 41 -->
    <ScalarVariable name="range_31" valueReference="1031" description="Range reading of one ray of the last scan, from RobotWorld" causality="input" variability="discrete">
      <Real unit="m" start="4"/>
    </ScalarVariable>
    <!-- index 42 -->
    <ScalarVariable name="range_32" valueReference="1032" description="Range reading of one ray of the last scan, from RobotWorld" causality="input" variability="discrete">
      <Real unit="m" start="4"/>
    </ScalarVariable>
    <!-- index 43 -->
    <ScalarVariable name="range_33" valueReference="1033" description="Range reading of one ray of the last scan, from RobotWorld" causality="input" variability="discrete">
      <Real unit="m" start="4"/>
    </ScalarVariable>
    <!-- index 44 -->
    <ScalarVariable name="range_34" valueReference="1034" description="Range reading of one ray of the last scan, from RobotWorld" causality="input" variability="discrete">
      <Real unit="m" start="4"/>
    </ScalarVariable>
    <!-- index 45 -->
    <ScalarVariable name="range_35" valueReference="1035" description="Range reading of one ray of the last scan, from RobotWorld" causality="input" variability="discrete">
      <Real unit="m" start="4"/>
    </ScalarVariable>
    <!-- index 46 -->
    <ScalarVariable name="v_d" valueReference="200" description="Setpoint v_d of the velocity loop (eq. 18)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 47 -->
    <ScalarVariable name="theta_d" valueReference="201" description="Setpoint theta_d of the azimuth loop (eq. 19; eq. 20-21 towards a waypoint)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- index 48 -->
    <ScalarVariable name="arrived" valueReference="202" description="The position is within the tolerance of the scenario&apos;s goal" causality="output" variability="discrete" initial="calculated">
      <Boolean/>
    </ScalarVariable>
    <!-- index 49 -->
    <ScalarVariable name="steering" valueReference="203" description="The navigator or the avoidance layer changed the reference" causality="output" variability="discrete" initial="calculated">
      <Boolean/>
    </ScalarVariable>
    <!-- index 50 -->
    <ScalarVariable name="unreachable" valueReference="204" description="The navigator&apos;s map proves the goal unreachable for the robot&apos;s footprint (reason logged)" causality="output" variability="discrete" initial="calculated">
      <Boolean/>
    </ScalarVariable>
    <!-- index 51 -->
    <ScalarVariable name="scenario" valueReference="130" description="Scenario file whose reference, [avoidance], [navigation] and [world] are used: a path relative to resources/, an absolute path or a built-in name" causality="parameter" variability="fixed" initial="exact">
      <String start="scenario.toml"/>
    </ScalarVariable>
    <!-- index 52 -->
    <ScalarVariable name="navigation" valueReference="131" description="Navigate (map, planner, path follower, safety check); false: the [avoidance] layer only (default: the scenario&apos;s choice)" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="true"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="46" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/> <!-- v_d -->
      <Unknown index="47" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/> <!-- theta_d -->
      <Unknown index="48" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/> <!-- arrived -->
      <Unknown index="49" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/> <!-- steering -->
      <Unknown index="50" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/> <!-- unreachable -->
    </Outputs>
    <InitialUnknowns>
      <Unknown index="46"/> <!-- v_d -->
      <Unknown index="47"/> <!-- theta_d -->
      <Unknown index="48"/> <!-- arrived -->
      <Unknown index="49"/> <!-- steering -->
      <Unknown index="50"/> <!-- unreachable -->
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
