<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="3.0"
  modelName="FopidController"
  instantiationToken="{c8f0cf43-41d3-4dd7-beb0-9ebd52b701de}"
  description="Fractional-order PID controller (FOPID, PI^lambda D^mu, eq. 22-23): u = Kp*e + Ki*D^-lambda e + Kd*D^mu e, sampled every Ts"
  version="0.1.0"
  license="MIT OR Apache-2.0"
  generationTool="fopid-fmu 0.1.0"
  variableNamingConvention="flat">
  <CoSimulation
    modelIdentifier="FopidController"
    needsExecutionTool="false"
    canBeInstantiatedOnlyOncePerProcess="false"
    canGetAndSetFMUState="true"
    canSerializeFMUState="true"
    providesDirectionalDerivatives="false"
    providesAdjointDerivatives="false"
    providesPerElementDependencies="true"
    canHandleVariableCommunicationStepSize="true"
    maxOutputDerivativeOrder="0"
    providesIntermediateUpdate="false"
    mightReturnEarlyFromDoStep="false"
    canReturnEarlyAfterIntermediateUpdate="false"
    hasEventMode="false"
    providesEvaluateDiscreteStates="false"/>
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
    <Category name="logStatusError" description="Every call that returns fmi3Error, with the reason"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stepSize="0.001"/>
  <ModelVariables>
    <Float64 name="time" valueReference="1000" description="Simulation time (the independent variable)" causality="independent" variability="continuous" unit="s"/>
    <Float64 name="setpoint" valueReference="0" description="Reference r of the loop" causality="input" variability="continuous" start="0"/>
    <Float64 name="measurement" valueReference="1" description="Measured plant output y" causality="input" variability="continuous" start="0"/>
    <Float64 name="u" valueReference="2" description="Control signal u = Kp*e + Ki*D^-lambda e + Kd*D^mu e (eq. 22), limited to [u_min, u_max]; direct feedthrough at the current sample, held between samples" causality="output" variability="continuous" initial="calculated"/>
    <Float64 name="error" valueReference="3" description="Control error e = setpoint - measurement (wrapped to (-pi, pi] if wrap_error)" causality="output" variability="continuous" initial="calculated"/>
    <Float64 name="p_term" valueReference="4" description="Proportional term Kp*e" causality="output" variability="continuous" initial="calculated"/>
    <Float64 name="i_term" valueReference="5" description="Fractional integral term Ki*D^-lambda e" causality="output" variability="continuous" initial="calculated"/>
    <Float64 name="d_term" valueReference="6" description="Fractional derivative term Kd*D^mu e (filtered if derivative_filter &gt; 0)" causality="output" variability="continuous" initial="calculated"/>
    <Boolean name="saturated" valueReference="7" description="True when the unlimited control was outside [u_min, u_max], i.e. u is limited" causality="output" variability="discrete" initial="calculated"/>
    <Float64 name="Kp" valueReference="10" description="Proportional gain" causality="parameter" variability="tunable" initial="exact" start="1"/>
    <Float64 name="Ki" valueReference="11" description="Integral gain" causality="parameter" variability="tunable" initial="exact" start="0"/>
    <Float64 name="Kd" valueReference="12" description="Derivative gain" causality="parameter" variability="tunable" initial="exact" start="0"/>
    <Float64 name="lambda" valueReference="13" description="Integral order lambda in (0, 2)" causality="parameter" variability="fixed" initial="exact" unit="1" start="1"/>
    <Float64 name="mu" valueReference="14" description="Derivative order mu in (0, 2)" causality="parameter" variability="fixed" initial="exact" unit="1" start="1"/>
    <Float64 name="Ts" valueReference="15" description="Controller sample period; samples at startTime + k*Ts" causality="parameter" variability="fixed" initial="exact" unit="s" start="0.001"/>
    <Float64 name="omega_low" valueReference="16" description="Lower edge of the Oustaloup band (method 2, 3)" causality="parameter" variability="fixed" initial="exact" unit="rad/s" start="0.001"/>
    <Float64 name="omega_high" valueReference="17" description="Upper edge of the Oustaloup band (method 2, 3), clipped to 2/Ts" causality="parameter" variability="fixed" initial="exact" unit="rad/s" start="1000"/>
    <Float64 name="u_min" valueReference="18" description="Lower limit of u (anti-windup freezes the integrator while limited)" causality="parameter" variability="fixed" initial="exact" start="-1000000000000"/>
    <Float64 name="u_max" valueReference="19" description="Upper limit of u (anti-windup freezes the integrator while limited)" causality="parameter" variability="fixed" initial="exact" start="1000000000000"/>
    <Float64 name="derivative_filter" valueReference="20" description="Time constant of the first-order filter on the derivative term; 0 = no filter" causality="parameter" variability="fixed" initial="exact" unit="s" start="0"/>
    <Int32 name="method" valueReference="21" description="Discretisation: 1 = Gruenwald-Letnikov, 2 = Oustaloup, 3 = refined Oustaloup, 4 = fast full-memory Gruenwald-Letnikov (kernel compression)" causality="parameter" variability="fixed" initial="exact" min="1" max="4" start="1"/>
    <Int32 name="memory_length" valueReference="22" description="Gruenwald-Letnikov history in samples; 0 = full memory (exact GL). A window L &gt; 0 neglects a tail of about max|e|*(L*Ts)^-alpha/Gamma(1-alpha)" causality="parameter" variability="fixed" initial="exact" min="0" max="1000000" start="0"/>
    <Int32 name="oustaloup_order" valueReference="23" description="Oustaloup order N: 2N+1 zero/pole pairs" causality="parameter" variability="fixed" initial="exact" min="1" max="20" start="5"/>
    <Boolean name="wrap_error" valueReference="24" description="Wrap the error to (-pi, pi] (heading loops)" causality="parameter" variability="fixed" initial="exact" start="false"/>
    <Float64 name="fast_tolerance" valueReference="25" description="Method 4: largest relative error of the compressed GL weights over the horizon, in [1e-10, 1e-2]" causality="parameter" variability="fixed" initial="exact" unit="1" start="1e-6"/>
    <Float64 name="fast_horizon" valueReference="26" description="Method 4: run length over which fast_tolerance holds; 0 = stopTime - startTime if defined, else 3600 s" causality="parameter" variability="fixed" initial="exact" unit="s" start="0"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="2" dependencies="0 1" dependenciesKind="dependent dependent"/> <!-- u -->
    <Output valueReference="3" dependencies="0 1" dependenciesKind="dependent dependent"/> <!-- error -->
    <Output valueReference="4" dependencies="0 1" dependenciesKind="dependent dependent"/> <!-- p_term -->
    <Output valueReference="5" dependencies="0 1" dependenciesKind="dependent dependent"/> <!-- i_term -->
    <Output valueReference="6" dependencies="0 1" dependenciesKind="dependent dependent"/> <!-- d_term -->
    <Output valueReference="7" dependencies="0 1" dependenciesKind="dependent dependent"/> <!-- saturated -->
    <InitialUnknown valueReference="2"/> <!-- u -->
    <InitialUnknown valueReference="3"/> <!-- error -->
    <InitialUnknown valueReference="4"/> <!-- p_term -->
    <InitialUnknown valueReference="5"/> <!-- i_term -->
    <InitialUnknown valueReference="6"/> <!-- d_term -->
    <InitialUnknown valueReference="7"/> <!-- saturated -->
  </ModelStructure>
</fmiModelDescription>
