<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="GaitSim" guid="{812b1535-c302-4e5c-be2f-543c0901a6c1}"
  description="Simulated foot-mounted IMU (zupt-gait-sim: a rapier3d foot and an IMU error model), as zupt simulate: one IMU sample per doStep at sample_period, outputs named as the ZuptEstimator's inputs, and the truth. The outputs at communication time t are the IMU sample over [t, t + sample_period] (stamped t + sample_period in zupt simulate's imu.csv) and the truth at that stamp, so that an estimator stepped from t with them gets the sample of its step."
  generationTool="zupt xtask" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="GaitSim" canHandleVariableCommunicationStepSize="false" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
    <Unit name="rad"><BaseUnit rad="1"/></Unit>
    <Unit name="rad/s"><BaseUnit s="-1" rad="1"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logStatusWarning" description="results computed, but worth knowing about (a sensor clipping)"/>
    <Category name="logStatusDiscard" description="steps refused (Discard)"/>
    <Category name="logStatusError" description="calls refused (Error)"/>
    <Category name="logStatusFatal" description="internal failures"/>
    <Category name="logCalls" description="every call (debug logging)"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stepSize="0.004"/>
  <ModelVariables>
    <ScalarVariable name="acc_x" valueReference="0" causality="output" variability="continuous" initial="exact" description="specific force along IMU body axis x (m/s²)">
      <Real unit="m/s2" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="acc_y" valueReference="1" causality="output" variability="continuous" initial="exact" description="specific force along IMU body axis y (m/s²)">
      <Real unit="m/s2" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="acc_z" valueReference="2" causality="output" variability="continuous" initial="exact" description="specific force along IMU body axis z (m/s²)">
      <Real unit="m/s2" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="gyro_x" valueReference="3" causality="output" variability="continuous" initial="exact" description="angular rate about IMU body axis x (rad/s)">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="gyro_y" valueReference="4" causality="output" variability="continuous" initial="exact" description="angular rate about IMU body axis y (rad/s)">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="gyro_z" valueReference="5" causality="output" variability="continuous" initial="exact" description="angular rate about IMU body axis z (rad/s)">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="true_pos_n" valueReference="6" causality="output" variability="continuous" initial="exact" description="true IMU position, north (m)">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="true_pos_e" valueReference="7" causality="output" variability="continuous" initial="exact" description="true IMU position, east (m)">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="true_pos_d" valueReference="8" causality="output" variability="continuous" initial="exact" description="true IMU position, down (m)">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="true_vel_n" valueReference="9" causality="output" variability="continuous" initial="exact" description="true IMU velocity, north (m/s)">
      <Real unit="m/s" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="true_vel_e" valueReference="10" causality="output" variability="continuous" initial="exact" description="true IMU velocity, east (m/s)">
      <Real unit="m/s" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="true_vel_d" valueReference="11" causality="output" variability="continuous" initial="exact" description="true IMU velocity, down (m/s)">
      <Real unit="m/s" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="true_roll" valueReference="12" causality="output" variability="continuous" initial="exact" description="true roll of the IMU body frame w.r.t. NED (rad)">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="true_pitch" valueReference="13" causality="output" variability="continuous" initial="exact" description="true pitch (rad)">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="true_yaw" valueReference="14" causality="output" variability="continuous" initial="exact" description="true yaw (rad)">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="true_stance" valueReference="15" causality="output" variability="discrete" initial="exact" description="true foot-flat phase of the sample">
      <Boolean start="false"/>
    </ScalarVariable>
    <ScalarVariable name="scenario" valueReference="16" causality="parameter" variability="fixed" initial="exact" description="scenario: 1 straight, 2 rectangle, 3 figure8, 4 random, 5 stairs (10 steps of 0.17 m), 6 corridor (out and back, a U-turn on the spot; zupt simulate --scenario)">
      <Integer start="1"/>
    </ScalarVariable>
    <ScalarVariable name="strides" valueReference="17" causality="parameter" variability="fixed" initial="exact" description="strides of the straight and random scenarios, each way of the corridor (1 to 5000)">
      <Integer start="10"/>
    </ScalarVariable>
    <ScalarVariable name="speed" valueReference="18" causality="parameter" variability="fixed" initial="exact" description="gait speed (m/s): 0.5-2.0 walking, 2.5-4.0 running; 0 the default 1.3 m, 1.1 s walk">
      <Real unit="m/s" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="gait" valueReference="19" causality="parameter" variability="fixed" initial="exact" description="1 walk, 2 run (running needs a speed)">
      <Integer start="1"/>
    </ScalarVariable>
    <ScalarVariable name="foot_motion" valueReference="20" causality="parameter" variability="fixed" initial="exact" description="1 planar, 2 natural (toe-out, inversion, sway, swing yaw, stride variation)">
      <Integer start="1"/>
    </ScalarVariable>
    <ScalarVariable name="harshness" valueReference="21" causality="parameter" variability="fixed" initial="exact" description="heel-strike harshness, 0 to 1">
      <Real start="0.5"/>
    </ScalarVariable>
    <ScalarVariable name="imu" valueReference="22" causality="parameter" variability="fixed" initial="exact" description="IMU preset: 1 ideal, 2 bmi085, 3 adis16465-2, 4 3dm-gx2">
      <Integer start="2"/>
    </ScalarVariable>
    <ScalarVariable name="sample_period" valueReference="23" causality="parameter" variability="fixed" initial="exact" description="IMU sample period (s); the communication step must equal it">
      <Real unit="s" start="0.004"/>
    </ScalarVariable>
    <ScalarVariable name="seed" valueReference="24" causality="parameter" variability="fixed" initial="exact" description="seed of the walk and (derived) of the IMU errors, &gt;= 0">
      <Integer start="1"/>
    </ScalarVariable>
    <ScalarVariable name="acc_noise_density" valueReference="25" causality="parameter" variability="fixed" initial="exact" description="accelerometer white-noise density (m/s2/sqrt(Hz)) on all axes; -1: the preset's">
      <Real start="-1.0"/>
    </ScalarVariable>
    <ScalarVariable name="gyro_noise_density" valueReference="26" causality="parameter" variability="fixed" initial="exact" description="gyro white-noise density (rad/s/sqrt(Hz)) on all axes; -1: the preset's">
      <Real start="-1.0"/>
    </ScalarVariable>
    <ScalarVariable name="acc_turn_on_bias" valueReference="27" causality="parameter" variability="fixed" initial="exact" description="sigma of the accelerometer turn-on bias (m/s2) on all axes; -1: the preset's">
      <Real unit="m/s2" start="-1.0"/>
    </ScalarVariable>
    <ScalarVariable name="gyro_turn_on_bias" valueReference="28" causality="parameter" variability="fixed" initial="exact" description="sigma of the gyro turn-on bias (rad/s) on all axes; -1: the preset's">
      <Real unit="rad/s" start="-1.0"/>
    </ScalarVariable>
    <ScalarVariable name="acc_bias_instability" valueReference="29" causality="parameter" variability="fixed" initial="exact" description="accelerometer bias instability (m/s2) on all axes; -1: the preset's">
      <Real unit="m/s2" start="-1.0"/>
    </ScalarVariable>
    <ScalarVariable name="gyro_bias_instability" valueReference="30" causality="parameter" variability="fixed" initial="exact" description="gyro bias instability (rad/s) on all axes; -1: the preset's">
      <Real unit="rad/s" start="-1.0"/>
    </ScalarVariable>
    <ScalarVariable name="acc_range" valueReference="31" causality="parameter" variability="fixed" initial="exact" description="accelerometer range +- (m/s2), where it clips, on all axes; -1: the preset's">
      <Real unit="m/s2" start="-1.0"/>
    </ScalarVariable>
    <ScalarVariable name="gyro_range" valueReference="32" causality="parameter" variability="fixed" initial="exact" description="gyro range +- (rad/s), where it clips, on all axes; -1: the preset's">
      <Real unit="rad/s" start="-1.0"/>
    </ScalarVariable>
    <ScalarVariable name="physics" valueReference="33" causality="parameter" variability="fixed" initial="exact" description="1 single rate (8 kHz), 2 multi-rate (8 kHz around heel strike and toe off, 4 kHz between; the default, as zupt simulate --physics)">
      <Integer start="2"/>
    </ScalarVariable>
    <ScalarVariable name="mount_roll_deg" valueReference="34" causality="parameter" variability="fixed" initial="exact" description="roll of the sensor's axes on the shoe (deg, within 180; zupt simulate --mount-tilt)">
      <Real start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="mount_pitch_deg" valueReference="35" causality="parameter" variability="fixed" initial="exact" description="pitch of the sensor's axes on the shoe (deg, nose up positive, within 180)">
      <Real start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="mount_yaw_deg" valueReference="36" causality="parameter" variability="fixed" initial="exact" description="yaw of the sensor's axes on the shoe (deg, within 180)">
      <Real start="0.0"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="1" dependencies=""/>
      <Unknown index="2" dependencies=""/>
      <Unknown index="3" dependencies=""/>
      <Unknown index="4" dependencies=""/>
      <Unknown index="5" dependencies=""/>
      <Unknown index="6" dependencies=""/>
      <Unknown index="7" dependencies=""/>
      <Unknown index="8" dependencies=""/>
      <Unknown index="9" dependencies=""/>
      <Unknown index="10" dependencies=""/>
      <Unknown index="11" dependencies=""/>
      <Unknown index="12" dependencies=""/>
      <Unknown index="13" dependencies=""/>
      <Unknown index="14" dependencies=""/>
      <Unknown index="15" dependencies=""/>
      <Unknown index="16" dependencies=""/>
    </Outputs>
  </ModelStructure>
</fmiModelDescription>
