<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="FopidController"
  guid="{c8f0cf43-41d3-4dd7-beb0-9ebd52b701de}"
  description="Fractional-order PID controller (FOPID, PI^lambda D^mu, eq. 22-23): u = Kp*e + Ki*D^-lambda e + Kd*D^mu e, sampled every Ts"
  version="0.1.0"
  license="MIT OR Apache-2.0"
  generationTool="fopid-fmu 0.1.0"
  variableNamingConvention="flat"
  numberOfEventIndicators="0">
  <CoSimulation
    modelIdentifier="FopidController"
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
    <Unit name="rad/s">
      <BaseUnit s="-1" rad="1"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Mode changes: initialization, reset, termination, FMU state get/set"/>
    <Category name="logStatusError" description="Every call that returns fmi2Error, with the reason"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stepSize="0.001"/>
  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="setpoint" valueReference="0" description="Reference r of the loop" causality="input" variability="continuous">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="measurement" valueReference="1" description="Measured plant output y" causality="input" variability="continuous">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="u" valueReference="2" description="Control signal u = Kp*e + Ki*D^-lambda e + Kd*D^mu e (eq. 22), limited to [u_min, u_max]; direct feedthrough at the current sample, held between samples" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="error" valueReference="3" description="Control error e = setpoint - measurement (wrapped to (-pi, pi] if wrap_error)" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="p_term" valueReference="4" description="Proportional term Kp*e" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="i_term" valueReference="5" description="Fractional integral term Ki*D^-lambda e" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="d_term" valueReference="6" description="Fractional derivative term Kd*D^mu e (filtered if derivative_filter &gt; 0)" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="saturated" valueReference="7" description="True when the unlimited control was outside [u_min, u_max], i.e. u is limited" causality="output" variability="discrete" initial="calculated">
      <Boolean/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="Kp" valueReference="10" description="Proportional gain" causality="parameter" variability="tunable" initial="exact">
      <Real start="1"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="Ki" valueReference="11" description="Integral gain" causality="parameter" variability="tunable" initial="exact">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="Kd" valueReference="12" description="Derivative gain" causality="parameter" variability="tunable" initial="exact">
      <Real start="0"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="lambda" valueReference="13" description="Integral order lambda in (0, 2)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" start="1"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="mu" valueReference="14" description="Derivative order mu in (0, 2)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" start="1"/>
    </ScalarVariable>
    <!-- index 14 -->
    <ScalarVariable name="Ts" valueReference="15" description="Controller sample period; samples at startTime + k*Ts" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0.001"/>
    </ScalarVariable>
    <!-- index 15 -->
    <ScalarVariable name="omega_low" valueReference="16" description="Lower edge of the Oustaloup band (method 2, 3)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" start="0.001"/>
    </ScalarVariable>
    <!-- index 16 -->
    <ScalarVariable name="omega_high" valueReference="17" description="Upper edge of the Oustaloup band (method 2, 3), clipped to 2/Ts" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" start="1000"/>
    </ScalarVariable>
    <!-- index 17 -->
    <ScalarVariable name="u_min" valueReference="18" description="Lower limit of u (anti-windup freezes the integrator while limited)" causality="parameter" variability="fixed" initial="exact">
      <Real start="-1000000000000"/>
    </ScalarVariable>
    <!-- index 18 -->
    <ScalarVariable name="u_max" valueReference="19" description="Upper limit of u (anti-windup freezes the integrator while limited)" causality="parameter" variability="fixed" initial="exact">
      <Real start="1000000000000"/>
    </ScalarVariable>
    <!-- index 19 -->
    <ScalarVariable name="derivative_filter" valueReference="20" description="Time constant of the first-order filter on the derivative term; 0 = no filter" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0"/>
    </ScalarVariable>
    <!-- index 20 -->
    <ScalarVariable name="method" valueReference="21" description="Discretisation: 1 = Gruenwald-Letnikov, 2 = Oustaloup, 3 = refined Oustaloup, 4 = fast full-memory Gruenwald-Letnikov (kernel compression)" causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="4" start="1"/>
    </ScalarVariable>
    <!-- index 21 -->
    <ScalarVariable name="memory_length" valueReference="22" description="Gruenwald-Letnikov history in samples; 0 = full memory (exact GL). A window L &gt; 0 neglects a tail of about max|e|*(L*Ts)^-alpha/Gamma(1-alpha)" causality="parameter" variability="fixed" initial="exact">
      <Integer min="0" max="1000000" start="0"/>
    </ScalarVariable>
    <!-- index 22 -->
    <ScalarVariable name="oustaloup_order" valueReference="23" description="Oustaloup order N: 2N+1 zero/pole pairs" causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="20" start="5"/>
    </ScalarVariable>
    <!-- index 23 -->
    <ScalarVariable name="wrap_error" valueReference="24" description="Wrap the error to (-pi, pi] (heading loops)" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="false"/>
    </ScalarVariable>
    <!-- index 24 -->
    <ScalarVariable name="fast_tolerance" valueReference="25" description="Method 4: largest relative error of the compressed GL weights over the horizon, in [1e-10, 1e-2]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" start="1e-6"/>
    </ScalarVariable>
    <!-- index 25 -->
    <ScalarVariable name="fast_horizon" valueReference="26" description="Method 4: run length over which fast_tolerance holds; 0 = stopTime - startTime if defined, else 3600 s" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="3" dependencies="1 2" dependenciesKind="dependent dependent"/> <!-- u -->
      <Unknown index="4" dependencies="1 2" dependenciesKind="dependent dependent"/> <!-- error -->
      <Unknown index="5" dependencies="1 2" dependenciesKind="dependent dependent"/> <!-- p_term -->
      <Unknown index="6" dependencies="1 2" dependenciesKind="dependent dependent"/> <!-- i_term -->
      <Unknown index="7" dependencies="1 2" dependenciesKind="dependent dependent"/> <!-- d_term -->
      <Unknown index="8" dependencies="1 2" dependenciesKind="dependent dependent"/> <!-- saturated -->
    </Outputs>
    <InitialUnknowns>
      <Unknown index="3"/> <!-- u -->
      <Unknown index="4"/> <!-- error -->
      <Unknown index="5"/> <!-- p_term -->
      <Unknown index="6"/> <!-- i_term -->
      <Unknown index="7"/> <!-- d_term -->
      <Unknown index="8"/> <!-- saturated -->
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
