<?xml version="1.0" encoding="UTF-8"?>
<!-- A surface grinder (machine) with GrindingContact (contact) in the loop: a coupled grinding
     pass (docs/COUPLING.md, docs/MACHINE.md). The FMU files are looked
     up beside this file (scripts/example-machine lays them out). To use your own machine
     FMU: change the source of "machine" and the variable names of its four connections. -->
<OspSystemStructure xmlns="http://opensimulationplatform.com/MSMI/OSPSystemStructure" version="0.1">
  <StartTime>0.0</StartTime>
  <BaseStepSize>0.0005</BaseStepSize>
  <Algorithm>fixedStep</Algorithm>
  <Simulators>
    <Simulator name="machine" source="SurfaceGrinder.fmu">
      <InitialValues>
        <InitialValue variable="infeedDepth"><Real value="1e-05"/></InitialValue>
        <InitialValue variable="infeedPasses"><Integer value="14"/></InitialValue>
        <InitialValue variable="sparkOutPasses"><Integer value="6"/></InitialValue>
      </InitialValues>
    </Simulator>
    <Simulator name="contact" source="GrindingContact.fmu">
      <InitialValues>
        <!-- The machine model carries k_m: no second machine spring inside the contact. -->
        <InitialValue variable="useMachineStiffness"><Boolean value="false"/></InitialValue>
        <InitialValue variable="nWheels"><Integer value="1"/></InitialValue>
      </InitialValues>
    </Simulator>
  </Simulators>
  <Connections>
    <VariableConnection>
      <Variable simulator="machine" name="Fn"/>
      <Variable simulator="contact" name="Fn"/>
    </VariableConnection>
    <VariableConnection>
      <Variable simulator="machine" name="Ft"/>
      <Variable simulator="contact" name="Ft"/>
    </VariableConnection>
    <VariableConnection>
      <Variable simulator="machine" name="ae"/>
      <Variable simulator="contact" name="a"/>
    </VariableConnection>
    <VariableConnection>
      <Variable simulator="contact" name="contactStiffness"/>
      <Variable simulator="machine" name="contactStiffness"/>
    </VariableConnection>
  </Connections>
</OspSystemStructure>
