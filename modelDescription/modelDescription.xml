<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="ZuptEstimator" guid="{5a1e9c2e-7a3b-4d0b-9a57-3f1e2d4c5b61}"
  description="ZUPT-aided foot-mounted INS (Wagner, Kohl, Gyorfi 2022): the paper's seven EKF variants. Step at the IMU sample period; each doStep consumes the inputs set at its start; outputs lag the inputs by W-1 samples of the detector window (and by alignment_samples at the start; an input that starts moving is aligned on its first quiet alignment_samples, sought for 5 s, and the samples before are output at the initial state): the output samples counts the samples the filter has processed."
  generationTool="zupt xtask" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="ZuptEstimator" canHandleVariableCommunicationStepSize="false" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
    <Unit name="rad"><BaseUnit rad="1"/></Unit>
    <Unit name="rad/s"><BaseUnit s="-1" rad="1"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <SimpleType name="DetectorKind">
      <Enumeration>
        <Item name="SHOE" value="1" description="stance hypothesis optimal detector (GLRT)"/>
        <Item name="ARE" value="2" description="angular rate energy"/>
        <Item name="MV" value="3" description="acceleration moving variance"/>
        <Item name="MAG" value="4" description="acceleration magnitude"/>
        <Item name="ADAPTIVE" value="5" description="SHOE with a threshold from its own distribution over the last seconds"/>
      </Enumeration>
    </SimpleType>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logStatusWarning" description="results computed, but worth knowing about (a sensor clipping)"/>
    <Category name="logStatusDiscard" description="steps refused (Discard)"/>
    <Category name="logStatusError" description="calls refused (Error)"/>
    <Category name="logStatusFatal" description="internal failures"/>
    <Category name="logCalls" description="every call (debug logging)"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stepSize="0.004"/>
  <ModelVariables>
    <ScalarVariable name="acc_x" valueReference="0" causality="input" variability="continuous" description="specific force along IMU body axis x (m/s²)">
      <Real unit="m/s2" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="acc_y" valueReference="1" causality="input" variability="continuous" description="specific force along IMU body axis y (m/s²)">
      <Real unit="m/s2" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="acc_z" valueReference="2" causality="input" variability="continuous" description="specific force along IMU body axis z (m/s²)">
      <Real unit="m/s2" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="gyro_x" valueReference="3" causality="input" variability="continuous" description="angular rate about IMU body axis x (rad/s)">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="gyro_y" valueReference="4" causality="input" variability="continuous" description="angular rate about IMU body axis y (rad/s)">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="gyro_z" valueReference="5" causality="input" variability="continuous" description="angular rate about IMU body axis z (rad/s)">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="pos_n" valueReference="6" causality="output" variability="continuous" initial="exact" description="position, NED axis n (m)">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="pos_e" valueReference="7" causality="output" variability="continuous" initial="exact" description="position, NED axis e (m)">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="pos_d" valueReference="8" causality="output" variability="continuous" initial="exact" description="position, NED axis d (m)">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="vel_n" valueReference="9" causality="output" variability="continuous" initial="exact" description="velocity, NED axis n (m/s)">
      <Real unit="m/s" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="vel_e" valueReference="10" causality="output" variability="continuous" initial="exact" description="velocity, NED axis e (m/s)">
      <Real unit="m/s" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="vel_d" valueReference="11" causality="output" variability="continuous" initial="exact" description="velocity, NED axis d (m/s)">
      <Real unit="m/s" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="roll" valueReference="12" causality="output" variability="continuous" initial="exact" description="roll of the IMU body frame w.r.t. NED, ZYX Euler angle (rad)">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="pitch" valueReference="13" causality="output" variability="continuous" initial="exact" description="pitch of the IMU body frame w.r.t. NED, ZYX Euler angle (rad)">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="yaw" valueReference="14" causality="output" variability="continuous" initial="exact" description="yaw of the IMU body frame w.r.t. NED, ZYX Euler angle (rad)">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="bias_acc_x" valueReference="15" causality="output" variability="continuous" initial="exact" description="accelerometer bias estimate, body axis x (m/s²; measured = true + bias)">
      <Real unit="m/s2" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="bias_acc_y" valueReference="16" causality="output" variability="continuous" initial="exact" description="accelerometer bias estimate, body axis y (m/s²; measured = true + bias)">
      <Real unit="m/s2" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="bias_acc_z" valueReference="17" causality="output" variability="continuous" initial="exact" description="accelerometer bias estimate, body axis z (m/s²; measured = true + bias)">
      <Real unit="m/s2" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="bias_gyro_x" valueReference="18" causality="output" variability="continuous" initial="exact" description="gyro bias estimate, body axis x (rad/s; measured = true + bias)">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="bias_gyro_y" valueReference="19" causality="output" variability="continuous" initial="exact" description="gyro bias estimate, body axis y (rad/s; measured = true + bias)">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="bias_gyro_z" valueReference="20" causality="output" variability="continuous" initial="exact" description="gyro bias estimate, body axis z (rad/s; measured = true + bias)">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="pos_std_n" valueReference="21" causality="output" variability="continuous" initial="exact" description="standard deviation of position, NED axis n (m)">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="pos_std_e" valueReference="22" causality="output" variability="continuous" initial="exact" description="standard deviation of position, NED axis e (m)">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="pos_std_d" valueReference="23" causality="output" variability="continuous" initial="exact" description="standard deviation of position, NED axis d (m)">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="yaw_std" valueReference="24" causality="output" variability="continuous" initial="exact" description="standard deviation of yaw (rad)">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="stance" valueReference="25" causality="output" variability="discrete" initial="exact" description="stance decision for the sample the outputs describe">
      <Boolean start="false"/>
    </ScalarVariable>
    <ScalarVariable name="samples" valueReference="26" causality="output" variability="discrete" initial="exact" description="number of samples the filter has processed (the outputs describe sample samples-1)">
      <Integer start="0"/>
    </ScalarVariable>
    <ScalarVariable name="variant" valueReference="27" causality="parameter" variability="fixed" initial="exact" description="the paper's software variant, 1 to 7">
      <Integer start="1"/>
    </ScalarVariable>
    <ScalarVariable name="sample_period" valueReference="28" causality="parameter" variability="fixed" initial="exact" description="IMU sample period Ts (s); the communication step must equal it">
      <Real unit="s" start="0.004"/>
    </ScalarVariable>
    <ScalarVariable name="gravity" valueReference="29" causality="parameter" variability="fixed" initial="exact" description="gravity magnitude g (m/s²)">
      <Real unit="m/s2" start="9.817269086191379"/>
    </ScalarVariable>
    <ScalarVariable name="detector" valueReference="30" causality="parameter" variability="fixed" initial="exact" description="stance detector: 5 ADAPTIVE (default: SHOE with a threshold from its own distribution), or at the fixed threshold 1 SHOE, 2 ARE, 3 MV, 4 MAG">
      <Enumeration declaredType="DetectorKind" start="5"/>
    </ScalarVariable>
    <ScalarVariable name="detector_threshold" valueReference="31" causality="parameter" variability="fixed" initial="exact" description="fixed detectors' threshold γ (stance when the statistic is below it); the adaptive detector sets its own">
      <Real start="30000.0"/>
    </ScalarVariable>
    <ScalarVariable name="detector_window" valueReference="32" causality="parameter" variability="fixed" initial="exact" description="fixed detectors' window W (samples); outputs lag the inputs by W-1 samples">
      <Integer start="3"/>
    </ScalarVariable>
    <ScalarVariable name="detector_window_s" valueReference="33" causality="parameter" variability="fixed" initial="exact" description="adaptive detector's window as a duration (s), W = round(detector_window_s/sample_period); 0 uses detector_window">
      <Real unit="s" start="0.02"/>
    </ScalarVariable>
    <ScalarVariable name="detector_history" valueReference="34" causality="parameter" variability="fixed" initial="exact" description="adaptive detector's history (s) from which it takes its threshold">
      <Real unit="s" start="4.0"/>
    </ScalarVariable>
    <ScalarVariable name="detector_sigma_acc" valueReference="35" causality="parameter" variability="fixed" initial="exact" description="detector accelerometer noise σ_a (m/s²)">
      <Real unit="m/s2" start="0.01"/>
    </ScalarVariable>
    <ScalarVariable name="detector_sigma_gyro" valueReference="36" causality="parameter" variability="fixed" initial="exact" description="detector gyro noise σ_ω (rad/s)">
      <Real unit="rad/s" start="0.0017453292519943296"/>
    </ScalarVariable>
    <ScalarVariable name="initial_heading" valueReference="37" causality="parameter" variability="fixed" initial="exact" description="initial heading (rad)">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="alignment_samples" valueReference="38" causality="parameter" variability="fixed" initial="exact" description="samples averaged for the initial roll and pitch">
      <Integer start="20"/>
    </ScalarVariable>
    <ScalarVariable name="process_noise_acc" valueReference="39" causality="parameter" variability="fixed" initial="exact" description="accelerometer process noise σ per sample (m/s²)">
      <Real unit="m/s2" start="0.5"/>
    </ScalarVariable>
    <ScalarVariable name="process_noise_gyro" valueReference="40" causality="parameter" variability="fixed" initial="exact" description="gyro process noise σ per sample (rad/s)">
      <Real unit="rad/s" start="0.008726646259971648"/>
    </ScalarVariable>
    <ScalarVariable name="process_noise_acc_bias" valueReference="41" causality="parameter" variability="fixed" initial="exact" description="accelerometer-bias driving noise σ per sample (m/s²)">
      <Real unit="m/s2" start="1e-7"/>
    </ScalarVariable>
    <ScalarVariable name="process_noise_gyro_bias" valueReference="42" causality="parameter" variability="fixed" initial="exact" description="gyro-bias driving noise σ per sample (rad/s)">
      <Real unit="rad/s" start="1.7453292519943295e-9"/>
    </ScalarVariable>
    <ScalarVariable name="zupt_sigma" valueReference="43" causality="parameter" variability="fixed" initial="exact" description="ZUPT measurement σ per axis (m/s)">
      <Real unit="m/s" start="0.01"/>
    </ScalarVariable>
    <ScalarVariable name="zaru_sigma" valueReference="44" causality="parameter" variability="fixed" initial="exact" description="ZARU measurement σ per axis (rad/s)">
      <Real unit="rad/s" start="0.1"/>
    </ScalarVariable>
    <ScalarVariable name="initial_sigma_pos" valueReference="45" causality="parameter" variability="fixed" initial="exact" description="initial position σ (m)">
      <Real unit="m" start="1e-5"/>
    </ScalarVariable>
    <ScalarVariable name="initial_sigma_vel" valueReference="46" causality="parameter" variability="fixed" initial="exact" description="initial velocity σ (m/s)">
      <Real unit="m/s" start="1e-5"/>
    </ScalarVariable>
    <ScalarVariable name="initial_sigma_att" valueReference="47" causality="parameter" variability="fixed" initial="exact" description="initial roll and pitch σ (rad)">
      <Real unit="rad" start="0.0017453292519943296"/>
    </ScalarVariable>
    <ScalarVariable name="initial_sigma_acc_bias" valueReference="48" causality="parameter" variability="fixed" initial="exact" description="initial accelerometer-bias σ (m/s²)">
      <Real unit="m/s2" start="0.3"/>
    </ScalarVariable>
    <ScalarVariable name="initial_sigma_gyro_bias" valueReference="49" causality="parameter" variability="fixed" initial="exact" description="initial gyro-bias σ (rad/s)">
      <Real unit="rad/s" start="0.005235987755982988"/>
    </ScalarVariable>
    <ScalarVariable name="gm_tau_acc_x" valueReference="50" causality="parameter" variability="fixed" initial="exact" description="Gauss-Markov time constant, accelerometer x (s; variants 6, 7)">
      <Real unit="s" start="100.0"/>
    </ScalarVariable>
    <ScalarVariable name="gm_tau_acc_y" valueReference="51" causality="parameter" variability="fixed" initial="exact" description="Gauss-Markov time constant, accelerometer y (s; variants 6, 7)">
      <Real unit="s" start="100.0"/>
    </ScalarVariable>
    <ScalarVariable name="gm_tau_acc_z" valueReference="52" causality="parameter" variability="fixed" initial="exact" description="Gauss-Markov time constant, accelerometer z (s; variants 6, 7)">
      <Real unit="s" start="100.0"/>
    </ScalarVariable>
    <ScalarVariable name="gm_tau_gyro_x" valueReference="53" causality="parameter" variability="fixed" initial="exact" description="Gauss-Markov time constant, gyro x (s; variants 6, 7)">
      <Real unit="s" start="100.0"/>
    </ScalarVariable>
    <ScalarVariable name="gm_tau_gyro_y" valueReference="54" causality="parameter" variability="fixed" initial="exact" description="Gauss-Markov time constant, gyro y (s; variants 6, 7)">
      <Real unit="s" start="100.0"/>
    </ScalarVariable>
    <ScalarVariable name="gm_tau_gyro_z" valueReference="55" causality="parameter" variability="fixed" initial="exact" description="Gauss-Markov time constant, gyro z (s; variants 6, 7)">
      <Real unit="s" start="100.0"/>
    </ScalarVariable>
    <ScalarVariable name="openshoe_bias_zeroing" valueReference="56" causality="parameter" variability="fixed" initial="exact" description="OpenShoe's quirk: zero the bias estimates after every time update">
      <Boolean start="false"/>
    </ScalarVariable>
    <ScalarVariable name="initial_sigma_yaw" valueReference="57" causality="parameter" variability="fixed" initial="exact" description="initial yaw σ (rad)">
      <Real unit="rad" start="0.0017453292519943296"/>
    </ScalarVariable>
    <ScalarVariable name="detector_stance_margin" valueReference="58" causality="parameter" variability="fixed" initial="exact" description="adaptive detector: how far below the split of its history the threshold is put (decades of the statistic)">
      <Real start="0.5"/>
    </ScalarVariable>
    <ScalarVariable name="zaru_gate" valueReference="59" causality="parameter" variability="fixed" initial="exact" description="ZARU gate (variants 5-7): a stance sample's ZARU is skipped when its innovation's normalised square exceeds this chi-square limit (3 degrees of freedom; 14.16 is 99.7 %); 0: no gate, as the paper's variants">
      <Real start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="zupt_lever_arm" valueReference="60" causality="parameter" variability="fixed" initial="exact" description="rolling-foot lever arm L (m): ZUPT variance zupt_sigma² + (L·|ω|)²; 0 is the paper's ZUPT, `zupt run`'s default is 0.1">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="height_hold" valueReference="61" causality="parameter" variability="fixed" initial="exact" description="stance-to-stance height constraint: 0 off (default), 1 level (every stance at the first one's height), 2 auto (at the previous stance's height unless they differ by height_hold_step)">
      <Integer start="0"/>
    </ScalarVariable>
    <ScalarVariable name="height_hold_sigma" valueReference="62" causality="parameter" variability="fixed" initial="exact" description="σ of the stance height of height_hold (m)">
      <Real unit="m" start="0.01"/>
    </ScalarVariable>
    <ScalarVariable name="height_hold_step" valueReference="63" causality="parameter" variability="fixed" initial="exact" description="height_hold auto: smallest height change between stances that is a step (m)">
      <Real unit="m" start="0.075"/>
    </ScalarVariable>
    <ScalarVariable name="process_noise_acc_vertical" valueReference="64" causality="parameter" variability="fixed" initial="exact" description="accelerometer process noise σ per sample on the navigation frame's down axis (m/s²); negative (the default, the paper): process_noise_acc on every axis; `zupt run`'s default is 0.5 with process_noise_acc = 1.5">
      <Real unit="m/s2" start="-1.0"/>
    </ScalarVariable>
    <ScalarVariable name="force_attitude" valueReference="65" causality="parameter" variability="fixed" initial="exact" description="attitude that rotates each sample's specific force: 0 the end of the interval (default, OpenShoe's and the paper's), 1 its middle (`zupt run`'s default)">
      <Integer start="0"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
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
      <Unknown index="17" dependencies=""/>
      <Unknown index="18" dependencies=""/>
      <Unknown index="19" dependencies=""/>
      <Unknown index="20" dependencies=""/>
      <Unknown index="21" dependencies=""/>
      <Unknown index="22" dependencies=""/>
      <Unknown index="23" dependencies=""/>
      <Unknown index="24" dependencies=""/>
      <Unknown index="25" dependencies=""/>
      <Unknown index="26" dependencies=""/>
      <Unknown index="27" dependencies=""/>
    </Outputs>
  </ModelStructure>
</fmiModelDescription>
