<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="RobotWorld"
  guid="{52b0e1d0-88e3-6e17-35c3-a5eb00000042}"
  description="Physics world of a wheeled mobile robot (rapier2d): differential drive with motor-driven wheels (eq. 9-11), arena, obstacles and range sensors, driven by the two FOPID loop outputs (eq. 16-17)"
  version="0.1.0"
  license="MIT OR Apache-2.0"
  generationTool="fopid-fmu 0.1.0"
  variableNamingConvention="flat"
  numberOfEventIndicators="0">
  <CoSimulation
    modelIdentifier="RobotWorld"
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
    <Unit name="1">
      <BaseUnit/>
    </Unit>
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
    <Unit name="kg">
      <BaseUnit kg="1"/>
    </Unit>
    <Unit name="kg.m2">
      <BaseUnit kg="1" m="2"/>
    </Unit>
    <Unit name="kg.m2/s">
      <BaseUnit kg="1" m="2" s="-1"/>
    </Unit>
    <Unit name="N.m">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Mode changes: initialization, reset, termination, FMU state get/set"/>
    <Category name="logStatusError" description="Every call that returns fmi2Error, with the reason"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="200" stepSize="0.001"/>
  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="u_v" valueReference="0" description="Velocity loop output u_v: u_r = u_v + u_phi, u_l = u_v - u_phi (eq. 16-17)" causality="input" variability="continuous">
      <Real unit="1" start="0"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="u_phi" valueReference="1" description="Azimuth loop output u_phi (eq. 16-17)" causality="input" variability="continuous">
      <Real unit="1" start="0"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="u_r" valueReference="2" description="Right wheel input u_r (used when wheel_inputs = true)" causality="input" variability="continuous">
      <Real unit="1" start="0"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="u_l" valueReference="3" description="Left wheel input u_l (used when wheel_inputs = true)" causality="input" variability="continuous">
      <Real unit="1" start="0"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="x" valueReference="10" description="x of the chassis centre (eq. 5)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="y" valueReference="11" description="y of the chassis centre (eq. 5)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="theta" valueReference="12" description="Heading (azimuth) theta, continuous (not wrapped)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="v" valueReference="13" description="Forward speed along the heading (eq. 14)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="omega" valueReference="14" description="Yaw rate (eq. 14)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="scan_x" valueReference="15" description="x of the pose the last scan was cast from" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="scan_y" valueReference="16" description="y of the pose the last scan was cast from" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="scan_theta" valueReference="17" description="Heading of the pose the last scan was cast from" causality="output" variability="discrete" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="scan_index" valueReference="18" description="Index of the last scan (0: cast when the world was built)" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <!-- index 14 -->
    <ScalarVariable name="collisions" valueReference="19" description="Collisions of the chassis begun so far" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <!-- index 15 -->
    <ScalarVariable name="min_clearance" valueReference="20" description="Smallest chassis-obstacle distance so far" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 16 -->
    <ScalarVariable name="goal_distance" valueReference="21" description="Distance of the chassis centre from (goal_x, goal_y)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 17 -->
    <ScalarVariable name="range_0" valueReference="1000" description="Range reading of one ray of the last scan (held between scans), clamped to the sensors&apos; max_range" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 18 -->
    <ScalarVariable name="range_1" valueReference="1001" description="Range reading of one ray of the last scan (held between scans), clamped to the sensors&apos; max_range" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 19 -->
    <ScalarVariable name="range_2" valueReference="1002" description="Range reading of one ray of the last scan (held between scans), clamped to the sensors&apos; max_range" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 20 -->
    <ScalarVariable name="range_3" valueReference="1003" description="Range reading of one ray of the last scan (held between scans), clamped to the sensors&apos; max_range" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 21 -->
    <ScalarVariable name="range_4" valueReference="1004" description="Range reading of one ray of the last scan (held between scans), clamped to the sensors&apos; max_range" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 22 -->
    <ScalarVariable name="range_5" valueReference="1005" description="Range reading of one ray of the last scan (held between scans), clamped to the sensors&apos; max_range" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 23 -->
    <ScalarVariable name="range_6" valueReference="1006" description="Range reading of one ray of the last scan (held between scans), clamped to the sensors&apos; max_range" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 24 -->
    <ScalarVariable name="range_7" valueReference="1007" description="Range reading of one ray of the last scan (held between scans), clamped to the sensors&apos; max_range" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 25 -->
    <ScalarVariable name="range_8" valueReference="1008" description="Range reading of one ray of the last scan (held between scans), clamped to the sensors&apos; max_range" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 26 -->
    <ScalarVariable name="range_9" valueReference="1009" description="Range reading of one ray of the last scan (held between scans), clamped to the sensors&apos; max_range" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 27 -->
    <ScalarVariable name="range_10" valueReference="1010" description="Range reading of one ray of the last scan (held between scans), clamped to the sensors&apos; max_range" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 28 -->
    <ScalarVariable name="range_11" valueReference="1011" description="Range reading of one ray of the last scan (held between scans), clamped to the sensors&apos; max_range" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 29 -->
    <ScalarVariable name="range_12" valueReference="1012" description="Range reading of one ray of the last scan (held between scans), clamped to the sensors&apos; max_range" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 30 -->
    <ScalarVariable name="range_13" valueReference="1013" description="Range reading of one ray of the last scan (held between scans), clamped to the sensors&apos; max_range" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 31 -->
    <ScalarVariable name="range_14" valueReference="1014" description="Range reading of one ray of the last scan (held between scans), clamped to the sensors&apos; max_range" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 32 -->
    <ScalarVariable name="range_15" valueReference="1015" description="Range reading of one ray of the last scan (held between scans), clamped to the sensors&apos; max_range" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 33 -->
    <ScalarVariable name="range_16" valueReference="1016" description="Range reading of one ray of the last scan (held between scans), clamped to the sensors&apos; max_range" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 34 -->
    <ScalarVariable name="range_17" valueReference="1017" description="Range reading of one ray of the last scan (held between scans), clamped to the sensors&apos; max_range" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 35 -->
    <ScalarVariable name="range_18" valueReference="1018" description="Range reading of one ray of the last scan (held between scans), clamped to the sensors&apos; max_range" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 36 -->
    <ScalarVariable name="range_19" valueReference="1019" description="Range reading of one ray of the last scan (held between scans), clamped to the sensors&apos; max_range" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 37 -->
    <ScalarVariable name="range_20" valueReference="1020" description="Range reading of one ray of the last scan (held between scans), clamped to the sensors&apos; max_range" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 38 -->
    <ScalarVariable name="range_21" valueReference="1021" description="Range reading of one ray of the last scan (held between scans), clamped to the sensors&apos; max_range" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 39 -->
    <ScalarVariable name="range_22" valueReference="1022" description="Range reading of one ray of the last scan (held between scans), clamped to the sensors&apos; max_range" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 40 -->
    <ScalarVariable name="range_23" valueReference="1023" description="Range reading of one ray of the last scan (held between scans), clamped to the sensors&apos; max_range" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 41 -->
    <ScalarVariable name="range_24" valueReference="1024" description="Range reading of one ray of the last scan (held between scans), clamped to the sensors&apos; max_range" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 42 -->
    <ScalarVariable name="range_25" valueReference="1025" description="Range reading of one ray of the last scan (held between scans), clamped to the sensors&apos; max_range" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 43 -->
    <ScalarVariable name="range_26" valueReference="1026" description="Range reading of one ray of the last scan (held between scans), clamped to the sensors&apos; max_range" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 44 -->
    <ScalarVariable name="range_27" valueReference="1027" description="Range reading of one ray of the last scan (held between scans), clamped to the sensors&apos; max_range" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 45 -->
    <ScalarVariable name="range_28" valueReference="1028" description="Range reading of one ray of the last scan (held between scans), clamped to the sensors&apos; max_range" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 46 -->
    <ScalarVariable name="range_29" valueReference="1029" description="Range reading of one ray of the last scan (held between scans), clamped to the sensors&apos; max_range" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 47 -->
    <ScalarVariable name="range_30" valueReference="1030" description="Range reading of one ray of the last scan (held between scans), clamped to the sensors&apos; max_range" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 48 -->
    <ScalarVariable name="range_31" valueReference="1031" description="Range reading of one ray of the last scan (held between scans), clamped to the sensors&apos; max_range" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 49 -->
    <ScalarVariable name="range_32" valueReference="1032" description="Range reading of one ray of the last scan (held between scans), clamped to the sensors&apos; max_range" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 50 -->
    <ScalarVariable name="range_33" valueReference="1033" description="Range reading of one ray of the last scan (held between scans), clamped to the sensors&apos; max_range" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 51 -->
    <ScalarVariable name="range_34" valueReference="1034" description="Range reading of one ray of the last scan (held between scans), clamped to the sensors&apos; max_range" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 52 -->
    <ScalarVariable name="range_35" valueReference="1035" description="Range reading of one ray of the last scan (held between scans), clamped to the sensors&apos; max_range" causality="output" variability="discrete" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 53 -->
    <ScalarVariable name="M" valueReference="100" description="Robot mass M (eq. 10)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" start="24"/>
    </ScalarVariable>
    <!-- index 54 -->
    <ScalarVariable name="Iv" valueReference="101" description="Yaw moment of inertia Iv (eq. 9)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2" start="0.4732"/>
    </ScalarVariable>
    <!-- index 55 -->
    <ScalarVariable name="Iw" valueReference="102" description="Wheel moment of inertia Iw (eq. 11)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2" start="0.0198"/>
    </ScalarVariable>
    <!-- index 56 -->
    <ScalarVariable name="l" valueReference="103" description="Half-track l: each wheel at distance l from the centre (eq. 9)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.36"/>
    </ScalarVariable>
    <!-- index 57 -->
    <ScalarVariable name="r" valueReference="104" description="Wheel radius r (eq. 11)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.057"/>
    </ScalarVariable>
    <!-- index 58 -->
    <ScalarVariable name="c" valueReference="105" description="Viscous friction factor c of a wheel (eq. 11)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2/s" start="0.15833"/>
    </ScalarVariable>
    <!-- index 59 -->
    <ScalarVariable name="k" valueReference="106" description="Driving gain k: wheel torque per unit input (eq. 11)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.m" start="1.7"/>
    </ScalarVariable>
    <!-- index 60 -->
    <ScalarVariable name="x0" valueReference="110" description="Start x (at rest)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <!-- index 61 -->
    <ScalarVariable name="y0" valueReference="111" description="Start y (at rest)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <!-- index 62 -->
    <ScalarVariable name="theta0" valueReference="112" description="Start heading" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <!-- index 63 -->
    <ScalarVariable name="goal_x" valueReference="113" description="Goal x (default: the scenario&apos;s goal, else 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <!-- index 64 -->
    <ScalarVariable name="goal_y" valueReference="114" description="Goal y (default: the scenario&apos;s goal, else 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <!-- index 65 -->
    <ScalarVariable name="wheel_inputs" valueReference="120" description="false: inputs u_v, u_phi mixed by eq. 16-17; true: raw wheel inputs u_r, u_l" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="false"/>
    </ScalarVariable>
    <!-- index 66 -->
    <ScalarVariable name="scenario" valueReference="130" description="Scenario file whose [world] is simulated: a path relative to resources/, an absolute path or a built-in name" causality="parameter" variability="fixed" initial="exact">
      <String start="scenario.toml"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="5" dependencies="" dependenciesKind=""/> <!-- x -->
      <Unknown index="6" dependencies="" dependenciesKind=""/> <!-- y -->
      <Unknown index="7" dependencies="" dependenciesKind=""/> <!-- theta -->
      <Unknown index="8" dependencies="" dependenciesKind=""/> <!-- v -->
      <Unknown index="9" dependencies="" dependenciesKind=""/> <!-- omega -->
      <Unknown index="10" dependencies="" dependenciesKind=""/> <!-- scan_x -->
      <Unknown index="11" dependencies="" dependenciesKind=""/> <!-- scan_y -->
      <Unknown index="12" dependencies="" dependenciesKind=""/> <!-- scan_theta -->
      <Unknown index="13" dependencies="" dependenciesKind=""/> <!-- scan_index -->
      <Unknown index="14" dependencies="" dependenciesKind=""/> <!-- collisions -->
      <Unknown index="15" dependencies="" dependenciesKind=""/> <!-- min_clearance -->
      <Unknown index="16" dependencies="" dependenciesKind=""/> <!-- goal_distance -->
      <Unknown index="17" dependencies="" dependenciesKind=""/> <!-- range_0 -->
      <Unknown index="18" dependencies="" dependenciesKind=""/> <!-- range_1 -->
      <Unknown index="19" dependencies="" dependenciesKind=""/> <!-- range_2 -->
      <Unknown index="20" dependencies="" dependenciesKind=""/> <!-- range_3 -->
      <Unknown index="21" dependencies="" dependenciesKind=""/> <!-- range_4 -->
      <Unknown index="22" dependencies="" dependenciesKind=""/> <!-- range_5 -->
      <Unknown index="23" dependencies="" dependenciesKind=""/> <!-- range_6 -->
      <Unknown index="24" dependencies="" dependenciesKind=""/> <!-- range_7 -->
      <Unknown index="25" dependencies="" dependenciesKind=""/> <!-- range_8 -->
      <Unknown index="26" dependencies="" dependenciesKind=""/> <!-- range_9 -->
      <Unknown index="27" dependencies="" dependenciesKind=""/> <!-- range_10 -->
      <Unknown index="28" dependencies="" dependenciesKind=""/> <!-- range_11 -->
      <Unknown index="29" dependencies="" dependenciesKind=""/> <!-- range_12 -->
      <Unknown index="30" dependencies="" dependenciesKind=""/> <!-- range_13 -->
      <Unknown index="31" dependencies="" dependenciesKind=""/> <!-- range_14 -->
      <Unknown index="32" dependencies="" dependenciesKind=""/> <!-- range_15 -->
      <Unknown index="33" dependencies="" dependenciesKind=""/> <!-- range_16 -->
      <Unknown index="34" dependencies="" dependenciesKind=""/> <!-- range_17 -->
      <Unknown index="35" dependencies="" dependenciesKind=""/> <!-- range_18 -->
      <Unknown index="36" dependencies="" dependenciesKind=""/> <!-- range_19 -->
      <Unknown index="37" dependencies="" dependenciesKind=""/> <!-- range_20 -->
      <Unknown index="38" dependencies="" dependenciesKind=""/> <!-- range_21 -->
      <Unknown index="39" dependencies="" dependenciesKind=""/> <!-- range_22 -->
      <Unknown index="40" dependencies="" dependenciesKind=""/> <!-- range_23 -->
      <Unknown index="41" dependencies="" dependenciesKind=""/> <!-- range_24 -->
      <Unknown index="42" dependencies="" dependenciesKind=""/> <!-- range_25 -->
      <Unknown index="43" dependencies="" dependenciesKind=""/> <!-- range_26 -->
      <Unknown index="44" dependencies="" dependenciesKind=""/> <!-- range_27 -->
      <Unknown index="45" dependencies="" dependenciesKind=""/> <!-- range_28 -->
      <Unknown index="46" dependencies="" dependenciesKind=""/> <!-- range_29 -->
      <Unknown index="47" dependencies="" dependenciesKind=""/> <!-- range_30 -->
      <Unknown index="48" dependencies="" dependenciesKind=""/> <!-- range_31 -->
      <Unknown index="49" dependencies="" dependenciesKind=""/> <!-- range_32 -->
      <Unknown index="50" dependencies="" dependenciesKind=""/> <!-- range_33 -->
      <Unknown index="51" dependencies="" dependenciesKind=""/> <!-- range_34 -->
      <Unknown index="52" dependencies="" dependenciesKind=""/> <!-- range_35 -->
    </Outputs>
    <InitialUnknowns>
      <Unknown index="5"/> <!-- x -->
      <Unknown index="6"/> <!-- y -->
      <Unknown index="7"/> <!-- theta -->
      <Unknown index="8"/> <!-- v -->
      <Unknown index="9"/> <!-- omega -->
      <Unknown index="10"/> <!-- scan_x -->
      <Unknown index="11"/> <!-- scan_y -->
      <Unknown index="12"/> <!-- scan_theta -->
      <Unknown index="13"/> <!-- scan_index -->
      <Unknown index="14"/> <!-- collisions -->
      <Unknown index="15"/> <!-- min_clearance -->
      <Unknown index="16"/> <!-- goal_distance -->
      <Unknown index="17"/> <!-- range_0 -->
      <Unknown index="18"/> <!-- range_1 -->
      <Unknown index="19"/> <!-- range_2 -->
      <Unknown index="20"/> <!-- range_3 -->
      <Unknown index="21"/> <!-- range_4 -->
      <Unknown index="22"/> <!-- range_5 -->
      <Unknown index="23"/> <!-- range_6 -->
      <Unknown index="24"/> <!-- range_7 -->
      <Unknown index="25"/> <!-- range_8 -->
      <Unknown index="26"/> <!-- range_9 -->
      <Unknown index="27"/> <!-- range_10 -->
      <Unknown index="28"/> <!-- range_11 -->
      <Unknown index="29"/> <!-- range_12 -->
      <Unknown index="30"/> <!-- range_13 -->
      <Unknown index="31"/> <!-- range_14 -->
      <Unknown index="32"/> <!-- range_15 -->
      <Unknown index="33"/> <!-- range_16 -->
      <Unknown index="34"/> <!-- range_17 -->
      <Unknown index="35"/> <!-- range_18 -->
      <Unknown index="36"/> <!-- range_19 -->
      <Unknown index="37"/> <!-- range_20 -->
      <Unknown index="38"/> <!-- range_21 -->
      <Unknown index="39"/> <!-- range_22 -->
      <Unknown index="40"/> <!-- range_23 -->
      <Unknown index="41"/> <!-- range_24 -->
      <Unknown index="42"/> <!-- range_25 -->
      <Unknown index="43"/> <!-- range_26 -->
      <Unknown index="44"/> <!-- range_27 -->
      <Unknown index="45"/> <!-- range_28 -->
      <Unknown index="46"/> <!-- range_29 -->
      <Unknown index="47"/> <!-- range_30 -->
      <Unknown index="48"/> <!-- range_31 -->
      <Unknown index="49"/> <!-- range_32 -->
      <Unknown index="50"/> <!-- range_33 -->
      <Unknown index="51"/> <!-- range_34 -->
      <Unknown index="52"/> <!-- range_35 -->
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
