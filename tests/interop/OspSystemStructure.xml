<?xml version="1.0" encoding="utf-8"?>
<!-- Closed loop of two FopidController instances for libcosim, in the OSP system
     structure format. "controller" is a FOPID (Kp 2, Ki 0.5, lambda 0.87, Kd 0.01, mu 0.9,
     setpoint 1); "plant" is a second instance configured as an exact discrete integrator
     (Kp 0, Ki 1, lambda 1: u = Ts * sum of its setpoint), fed with the controller's u; its u
     is the controller's measurement. The same system as SystemStructure.ssd; the Python test
     tests/python/test_interop_libcosim.py copies the freshly built FMU next to this file. -->
<OspSystemStructure xmlns="http://opensimulationplatform.com/MSMI/OSPSystemStructure" version="0.1">
  <StartTime>0.0</StartTime>
  <BaseStepSize>0.001</BaseStepSize>
  <Algorithm>fixedStep</Algorithm>
  <Simulators>
    <Simulator name="controller" source="FopidController.fmu" stepSize="0.001">
      <InitialValues>
        <InitialValue variable="setpoint"><Real value="1.0"/></InitialValue>
        <InitialValue variable="Kp"><Real value="2.0"/></InitialValue>
        <InitialValue variable="Ki"><Real value="0.5"/></InitialValue>
        <InitialValue variable="lambda"><Real value="0.87"/></InitialValue>
        <InitialValue variable="Kd"><Real value="0.01"/></InitialValue>
        <InitialValue variable="mu"><Real value="0.9"/></InitialValue>
      </InitialValues>
    </Simulator>
    <Simulator name="plant" source="FopidController.fmu" stepSize="0.001">
      <InitialValues>
        <InitialValue variable="Kp"><Real value="0.0"/></InitialValue>
        <InitialValue variable="Ki"><Real value="1.0"/></InitialValue>
        <InitialValue variable="lambda"><Real value="1.0"/></InitialValue>
      </InitialValues>
    </Simulator>
  </Simulators>
  <Connections>
    <VariableConnection>
      <Variable simulator="controller" name="u"/>
      <Variable simulator="plant" name="setpoint"/>
    </VariableConnection>
    <VariableConnection>
      <Variable simulator="plant" name="u"/>
      <Variable simulator="controller" name="measurement"/>
    </VariableConnection>
  </Connections>
</OspSystemStructure>
