<?xml version="1.0" encoding="UTF-8"?>
<!-- A few of GrindingContact.fmu's variables exactly as its modelDescription.xml declares them
     (name, value reference, causality, variability, initial, type, declared type, units,
     ranges, start values; descriptions left out), with the units and enumerations they use:
     the unit tests of python/tests need no FMU and no cluster. modelDescription/tests/
     python_fixture.rs checks this file against the generated description. -->
<fmiModelDescription fmiVersion="2.0" modelName="GrindingContact" guid="{00000000-0000-0000-0000-000000000024}"
    variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="GrindingContact" canHandleVariableCommunicationStepSize="true"/>
  <UnitDefinitions>
    <Unit name="m">
      <BaseUnit m="1"/>
      <DisplayUnit name="mm" factor="1000"/>
      <DisplayUnit name="um" factor="1000000"/>
    </Unit>
    <Unit name="N/m">
      <BaseUnit kg="1" s="-2"/>
      <DisplayUnit name="N/mm" factor="0.001"/>
    </Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <SimpleType name="Solver">
      <Enumeration>
        <Item name="static" value="1"/>
        <Item name="explicit" value="2"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="ResponseMode">
      <Enumeration>
        <Item name="exact" value="1"/>
        <Item name="map" value="2"/>
      </Enumeration>
    </SimpleType>
  </TypeDefinitions>
  <ModelVariables>
    <ScalarVariable name="Fn" valueReference="1" causality="input" variability="continuous">
      <Real unit="N/m" displayUnit="N/mm" min="0" max="1e7" start="9300"/>
    </ScalarVariable>
    <ScalarVariable name="Ft" valueReference="2" causality="input" variability="continuous">
      <Real unit="N/m" displayUnit="N/mm" min="0" max="2e7" start="5115"/>
    </ScalarVariable>
    <ScalarVariable name="a" valueReference="3" causality="input" variability="continuous">
      <Real unit="m" displayUnit="um" min="0" max="0.001" start="1e-5"/>
    </ScalarVariable>
    <ScalarVariable name="wheel" valueReference="1000" causality="parameter" variability="fixed" initial="exact">
      <String start="A46I8V"/>
    </ScalarVariable>
    <ScalarVariable name="nu_s" valueReference="1002" causality="parameter" variability="fixed" initial="exact">
      <Real min="0.15" max="0.25" start="0.2"/>
    </ScalarVariable>
    <ScalarVariable name="seed" valueReference="1020" causality="parameter" variability="fixed" initial="exact">
      <Integer min="0" max="2147483647" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="a_d" valueReference="1030" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" displayUnit="um" min="0" max="0.001" start="2e-5"/>
    </ScalarVariable>
    <ScalarVariable name="f_d" valueReference="1031" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" displayUnit="mm" min="0" max="0.01" start="4e-4"/>
    </ScalarVariable>
    <ScalarVariable name="u_d" valueReference="1032" causality="parameter" variability="fixed" initial="exact">
      <Real min="0" max="100" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="solver" valueReference="1060" causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="Solver" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="tolerance" valueReference="1061" causality="parameter" variability="fixed" initial="exact">
      <Real min="1e-12" max="1" start="1e-6"/>
    </ScalarVariable>
    <ScalarVariable name="nWheels" valueReference="1070" causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="64" start="4"/>
    </ScalarVariable>
    <ScalarVariable name="useMachineStiffness" valueReference="1043" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="true"/>
    </ScalarVariable>
    <ScalarVariable name="responseMode" valueReference="1080" causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="ResponseMode" start="2"/>
    </ScalarVariable>
    <ScalarVariable name="lc" valueReference="10" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <ScalarVariable name="lcStd" valueReference="23" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <ScalarVariable name="converged" valueReference="26" causality="output" variability="discrete" initial="calculated">
      <Boolean/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="15"/>
      <Unknown index="16"/>
      <Unknown index="17"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="15"/>
      <Unknown index="16"/>
      <Unknown index="17"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
