<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="GaitSim" instantiationToken="{812b1535-c302-4e5c-be2f-543c0901a6c1}"
  description="Simulated foot-mounted IMU (zupt-gait-sim: a rapier3d foot and an IMU error model), as zupt simulate: one IMU sample per doStep at sample_period, outputs named as the ZuptEstimator's inputs, and the truth. The outputs at communication time t are the IMU sample over [t, t + sample_period] (stamped t + sample_period in zupt simulate's imu.csv) and the truth at that stamp, so that an estimator stepped from t with them gets the sample of its step."
  generationTool="zupt xtask" variableNamingConvention="flat">
  <CoSimulation modelIdentifier="GaitSim" canHandleVariableCommunicationStepSize="false" maxOutputDerivativeOrder="0" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" providesPerElementDependencies="false" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="false" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="false" providesEvaluateDiscreteStates="false"/>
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
    <Float64 name="time" valueReference="1000" causality="independent" variability="continuous" unit="s" description="simulation time (s)"/>
    <Float64 name="acc_x" valueReference="0" causality="output" variability="continuous" initial="exact" description="specific force along IMU body axis x (m/s²)" unit="m/s2" start="0.0"/>
    <Float64 name="acc_y" valueReference="1" causality="output" variability="continuous" initial="exact" description="specific force along IMU body axis y (m/s²)" unit="m/s2" start="0.0"/>
    <Float64 name="acc_z" valueReference="2" causality="output" variability="continuous" initial="exact" description="specific force along IMU body axis z (m/s²)" unit="m/s2" start="0.0"/>
    <Float64 name="gyro_x" valueReference="3" causality="output" variability="continuous" initial="exact" description="angular rate about IMU body axis x (rad/s)" unit="rad/s" start="0.0"/>
    <Float64 name="gyro_y" valueReference="4" causality="output" variability="continuous" initial="exact" description="angular rate about IMU body axis y (rad/s)" unit="rad/s" start="0.0"/>
    <Float64 name="gyro_z" valueReference="5" causality="output" variability="continuous" initial="exact" description="angular rate about IMU body axis z (rad/s)" unit="rad/s" start="0.0"/>
    <Float64 name="true_pos_n" valueReference="6" causality="output" variability="continuous" initial="exact" description="true IMU position, north (m)" unit="m" start="0.0"/>
    <Float64 name="true_pos_e" valueReference="7" causality="output" variability="continuous" initial="exact" description="true IMU position, east (m)" unit="m" start="0.0"/>
    <Float64 name="true_pos_d" valueReference="8" causality="output" variability="continuous" initial="exact" description="true IMU position, down (m)" unit="m" start="0.0"/>
    <Float64 name="true_vel_n" valueReference="9" causality="output" variability="continuous" initial="exact" description="true IMU velocity, north (m/s)" unit="m/s" start="0.0"/>
    <Float64 name="true_vel_e" valueReference="10" causality="output" variability="continuous" initial="exact" description="true IMU velocity, east (m/s)" unit="m/s" start="0.0"/>
    <Float64 name="true_vel_d" valueReference="11" causality="output" variability="continuous" initial="exact" description="true IMU velocity, down (m/s)" unit="m/s" start="0.0"/>
    <Float64 name="true_roll" valueReference="12" causality="output" variability="continuous" initial="exact" description="true roll of the IMU body frame w.r.t. NED (rad)" unit="rad" start="0.0"/>
    <Float64 name="true_pitch" valueReference="13" causality="output" variability="continuous" initial="exact" description="true pitch (rad)" unit="rad" start="0.0"/>
    <Float64 name="true_yaw" valueReference="14" causality="output" variability="continuous" initial="exact" description="true yaw (rad)" unit="rad" start="0.0"/>
    <Boolean name="true_stance" valueReference="15" causality="output" variability="discrete" initial="exact" description="true foot-flat phase of the sample" start="false"/>
    <Int32 name="scenario" valueReference="16" causality="parameter" variability="fixed" initial="exact" description="scenario: 1 straight, 2 rectangle, 3 figure8, 4 random, 5 stairs (10 steps of 0.17 m), 6 corridor (out and back, a U-turn on the spot; zupt simulate --scenario)" start="1"/>
    <Int32 name="strides" valueReference="17" causality="parameter" variability="fixed" initial="exact" description="strides of the straight and random scenarios, each way of the corridor (1 to 5000)" start="10"/>
    <Float64 name="speed" valueReference="18" causality="parameter" variability="fixed" initial="exact" description="gait speed (m/s): 0.5-2.0 walking, 2.5-4.0 running; 0 the default 1.3 m, 1.1 s walk" unit="m/s" start="0.0"/>
    <Int32 name="gait" valueReference="19" causality="parameter" variability="fixed" initial="exact" description="1 walk, 2 run (running needs a speed)" start="1"/>
    <Int32 name="foot_motion" valueReference="20" causality="parameter" variability="fixed" initial="exact" description="1 planar, 2 natural (toe-out, inversion, sway, swing yaw, stride variation)" start="1"/>
    <Float64 name="harshness" valueReference="21" causality="parameter" variability="fixed" initial="exact" description="heel-strike harshness, 0 to 1" start="0.5"/>
    <Int32 name="imu" valueReference="22" causality="parameter" variability="fixed" initial="exact" description="IMU preset: 1 ideal, 2 bmi085, 3 adis16465-2, 4 3dm-gx2" start="2"/>
    <Float64 name="sample_period" valueReference="23" causality="parameter" variability="fixed" initial="exact" description="IMU sample period (s); the communication step must equal it" unit="s" start="0.004"/>
    <Int32 name="seed" valueReference="24" causality="parameter" variability="fixed" initial="exact" description="seed of the walk and (derived) of the IMU errors, &gt;= 0" start="1"/>
    <Float64 name="acc_noise_density" valueReference="25" causality="parameter" variability="fixed" initial="exact" description="accelerometer white-noise density (m/s2/sqrt(Hz)) on all axes; -1: the preset's" start="-1.0"/>
    <Float64 name="gyro_noise_density" valueReference="26" causality="parameter" variability="fixed" initial="exact" description="gyro white-noise density (rad/s/sqrt(Hz)) on all axes; -1: the preset's" start="-1.0"/>
    <Float64 name="acc_turn_on_bias" valueReference="27" causality="parameter" variability="fixed" initial="exact" description="sigma of the accelerometer turn-on bias (m/s2) on all axes; -1: the preset's" unit="m/s2" start="-1.0"/>
    <Float64 name="gyro_turn_on_bias" valueReference="28" causality="parameter" variability="fixed" initial="exact" description="sigma of the gyro turn-on bias (rad/s) on all axes; -1: the preset's" unit="rad/s" start="-1.0"/>
    <Float64 name="acc_bias_instability" valueReference="29" causality="parameter" variability="fixed" initial="exact" description="accelerometer bias instability (m/s2) on all axes; -1: the preset's" unit="m/s2" start="-1.0"/>
    <Float64 name="gyro_bias_instability" valueReference="30" causality="parameter" variability="fixed" initial="exact" description="gyro bias instability (rad/s) on all axes; -1: the preset's" unit="rad/s" start="-1.0"/>
    <Float64 name="acc_range" valueReference="31" causality="parameter" variability="fixed" initial="exact" description="accelerometer range +- (m/s2), where it clips, on all axes; -1: the preset's" unit="m/s2" start="-1.0"/>
    <Float64 name="gyro_range" valueReference="32" causality="parameter" variability="fixed" initial="exact" description="gyro range +- (rad/s), where it clips, on all axes; -1: the preset's" unit="rad/s" start="-1.0"/>
    <Int32 name="physics" valueReference="33" causality="parameter" variability="fixed" initial="exact" description="1 single rate (8 kHz), 2 multi-rate (8 kHz around heel strike and toe off, 4 kHz between; the default, as zupt simulate --physics)" start="2"/>
    <Float64 name="mount_roll_deg" valueReference="34" causality="parameter" variability="fixed" initial="exact" description="roll of the sensor's axes on the shoe (deg, within 180; zupt simulate --mount-tilt)" start="0.0"/>
    <Float64 name="mount_pitch_deg" valueReference="35" causality="parameter" variability="fixed" initial="exact" description="pitch of the sensor's axes on the shoe (deg, nose up positive, within 180)" start="0.0"/>
    <Float64 name="mount_yaw_deg" valueReference="36" causality="parameter" variability="fixed" initial="exact" description="yaw of the sensor's axes on the shoe (deg, within 180)" start="0.0"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="0" dependencies=""/>
    <Output valueReference="1" dependencies=""/>
    <Output valueReference="2" dependencies=""/>
    <Output valueReference="3" dependencies=""/>
    <Output valueReference="4" dependencies=""/>
    <Output valueReference="5" dependencies=""/>
    <Output valueReference="6" dependencies=""/>
    <Output valueReference="7" dependencies=""/>
    <Output valueReference="8" dependencies=""/>
    <Output valueReference="9" dependencies=""/>
    <Output valueReference="10" dependencies=""/>
    <Output valueReference="11" dependencies=""/>
    <Output valueReference="12" dependencies=""/>
    <Output valueReference="13" dependencies=""/>
    <Output valueReference="14" dependencies=""/>
    <Output valueReference="15" dependencies=""/>
  </ModelStructure>
</fmiModelDescription>
