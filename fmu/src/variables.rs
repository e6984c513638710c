//! The one source of truth for the FMU's variables: a table from which the model description
//! XML is generated and against which the model's get/set dispatch is tested.

use zupt_core::Config;

/// Value reference.
pub type ValueRef = u32;

/// FMI base type of a variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VarType {
    /// fmi2Real.
    Real,
    /// fmi2Integer.
    Integer,
    /// fmi2Boolean.
    Boolean,
    /// Enumeration `DetectorKind` (set and got as Integer).
    Enumeration,
}

/// Causality.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    /// A fixed parameter.
    Parameter,
    /// An input.
    Input,
    /// An output.
    Output,
}

/// What a value reference stands for in the model.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Field {
    /// Input `i` of `acc_x, acc_y, acc_z, gyro_x, gyro_y, gyro_z`.
    Input(usize),
    /// An output.
    Output(OutputField),
    /// A parameter.
    Param(ParamField),
}

/// Outputs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OutputField {
    /// Position component (NED index).
    Pos(usize),
    /// Velocity component.
    Vel(usize),
    /// Roll (0), pitch (1), yaw (2).
    Euler(usize),
    /// Accelerometer bias component.
    BiasAcc(usize),
    /// Gyro bias component.
    BiasGyro(usize),
    /// Position σ component.
    PosStd(usize),
    /// Yaw σ.
    YawStd,
    /// Stance flag.
    Stance,
    /// Processed samples.
    Samples,
}

/// Number of Real outputs: position, velocity, roll/pitch/yaw, accelerometer bias, gyro bias,
/// position σ (three each) and yaw σ.
pub const OUTPUT_REALS: usize = 19;

impl OutputField {
    /// Index of a Real output in the model's flat output record (`None` for the non-Real ones),
    /// in the order of [`OUTPUT_REALS`].
    pub const fn real_slot(self) -> Option<usize> {
        match self {
            OutputField::Pos(i) => Some(i),
            OutputField::Vel(i) => Some(3 + i),
            OutputField::Euler(i) => Some(6 + i),
            OutputField::BiasAcc(i) => Some(9 + i),
            OutputField::BiasGyro(i) => Some(12 + i),
            OutputField::PosStd(i) => Some(15 + i),
            OutputField::YawStd => Some(18),
            OutputField::Stance | OutputField::Samples => None,
        }
    }
}

/// Parameters; each maps onto a field of [`zupt_core::Config`] (or the variant number).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ParamField {
    /// The paper's variant, 1–7.
    Variant,
    /// `sample_period_s`.
    SamplePeriod,
    /// `gravity_m_s2`.
    Gravity,
    /// `detector.kind` (1 SHOE, 2 ARE, 3 MV, 4 MAG, 5 ADAPTIVE).
    Detector,
    /// `detector.threshold`.
    DetectorThreshold,
    /// `detector.window`.
    DetectorWindow,
    /// `detector.sigma_acc_m_s2`.
    DetectorSigmaAcc,
    /// `detector.sigma_gyro_rad_s`.
    DetectorSigmaGyro,
    /// `detector.adaptive.window_s`.
    DetectorWindowS,
    /// `detector.adaptive.history_s`.
    DetectorHistory,
    /// `detector.adaptive.stance_margin_decades`.
    DetectorMargin,
    /// `initial_heading_rad`.
    InitialHeading,
    /// `alignment_samples`.
    AlignmentSamples,
    /// `process_noise.acc_m_s2`.
    NoiseAcc,
    /// `process_noise.gyro_rad_s`.
    NoiseGyro,
    /// `process_noise.acc_bias_m_s2`.
    NoiseAccBias,
    /// `process_noise.gyro_bias_rad_s`.
    NoiseGyroBias,
    /// `zupt_sigma_m_s`.
    ZuptSigma,
    /// `zaru_sigma_rad_s`.
    ZaruSigma,
    /// `initial_sigma.pos_m`.
    InitSigmaPos,
    /// `initial_sigma.vel_m_s`.
    InitSigmaVel,
    /// `initial_sigma.att_rad`.
    InitSigmaAtt,
    /// `initial_sigma.yaw_rad`.
    InitSigmaYaw,
    /// `initial_sigma.acc_bias_m_s2`.
    InitSigmaAccBias,
    /// `initial_sigma.gyro_bias_rad_s`.
    InitSigmaGyroBias,
    /// `gm_tau_acc_s[i]`.
    GmTauAcc(usize),
    /// `gm_tau_gyro_s[i]`.
    GmTauGyro(usize),
    /// `openshoe_bias_zeroing`.
    BiasZeroing,
}

/// One row of the table.
#[derive(Debug, Clone)]
pub struct Variable {
    /// Value reference.
    pub vr: ValueRef,
    /// Name.
    pub name: String,
    /// Base type.
    pub ty: VarType,
    /// Causality.
    pub causality: Causality,
    /// `fixed` for parameters, `continuous` (Real) or `discrete` otherwise.
    pub variability: &'static str,
    /// `initial` attribute, if any.
    pub initial: Option<&'static str>,
    /// Unit (declared in UnitDefinitions).
    pub unit: Option<&'static str>,
    /// Start value as written in the XML.
    pub start: Option<String>,
    /// For a Real output, its index in the flat output record ([`OutputField::real_slot`]),
    /// looked up once here so that `fmi2GetReal` does not dispatch on the field per value.
    pub real_slot: Option<usize>,
    /// Description.
    pub description: String,
    /// What it stands for.
    pub field: Field,
}

/// Default variant of the FMU (the paper's recommendation: total state, RK4).
pub const DEFAULT_VARIANT: i32 = zupt_core::config::DEFAULT_VARIANT as i32;

/// Units: name and SI base-unit exponents (kg, m, s, rad).
pub const UNITS: [(&str, i32, i32, i32); 5] = [
    ("m", 1, 0, 0),
    ("m/s", 1, -1, 0),
    ("m/s2", 1, -2, 0),
    ("rad", 0, 0, 1),
    ("rad/s", 0, -1, 1),
];

/// Format an f64 start value exactly (shortest round-trip form).
pub fn real(v: f64) -> String {
    if v.is_infinite() {
        if v > 0.0 {
            "INF".into()
        } else {
            "-INF".into()
        }
    } else {
        format!("{v:?}")
    }
}

/// The variable table, with start values from [`zupt_core::Config::default`].
pub fn variables() -> Vec<Variable> {
    let d = Config::default();
    let mut v = Vec::new();
    let mut vr: ValueRef = 0;
    let mut push =
        |name: &str, ty, causality, unit, start: Option<String>, description: &str, field| {
            let (variability, initial) = match (causality, ty) {
                (Causality::Parameter, _) => ("fixed", Some("exact")),
                (Causality::Input, VarType::Real) => ("continuous", None),
                (Causality::Output, VarType::Real) => ("continuous", Some("exact")),
                (Causality::Input, _) => ("discrete", None),
                (Causality::Output, _) => ("discrete", Some("exact")),
            };
            v.push(Variable {
                vr,
                name: name.into(),
                ty,
                causality,
                variability,
                initial,
                unit,
                start,
                description: description.into(),
                real_slot: match field {
                    Field::Output(o) => o.real_slot(),
                    _ => None,
                },
                field,
            });
            vr += 1;
        };
    use Causality::*;
    use VarType::*;
    let axes = ["x", "y", "z"];
    let ned = ["n", "e", "d"];
    for (i, a) in axes.iter().enumerate() {
        push(
            &format!("acc_{a}"),
            Real,
            Input,
            Some("m/s2"),
            Some("0.0".into()),
            &format!("specific force along IMU body axis {a} (m/s²)"),
            Field::Input(i),
        );
    }
    for (i, a) in axes.iter().enumerate() {
        push(
            &format!("gyro_{a}"),
            Real,
            Input,
            Some("rad/s"),
            Some("0.0".into()),
            &format!("angular rate about IMU body axis {a} (rad/s)"),
            Field::Input(3 + i),
        );
    }
    for (i, a) in ned.iter().enumerate() {
        push(
            &format!("pos_{a}"),
            Real,
            Output,
            Some("m"),
            Some("0.0".into()),
            &format!("position, NED axis {a} (m)"),
            Field::Output(OutputField::Pos(i)),
        );
    }
    for (i, a) in ned.iter().enumerate() {
        push(
            &format!("vel_{a}"),
            Real,
            Output,
            Some("m/s"),
            Some("0.0".into()),
            &format!("velocity, NED axis {a} (m/s)"),
            Field::Output(OutputField::Vel(i)),
        );
    }
    for (i, a) in ["roll", "pitch", "yaw"].iter().enumerate() {
        push(
            a,
            Real,
            Output,
            Some("rad"),
            Some("0.0".into()),
            &format!("{a} of the IMU body frame w.r.t. NED, ZYX Euler angle (rad)"),
            Field::Output(OutputField::Euler(i)),
        );
    }
    for (i, a) in axes.iter().enumerate() {
        push(
            &format!("bias_acc_{a}"),
            Real,
            Output,
            Some("m/s2"),
            Some("0.0".into()),
            &format!("accelerometer bias estimate, body axis {a} (m/s²; measured = true + bias)"),
            Field::Output(OutputField::BiasAcc(i)),
        );
    }
    for (i, a) in axes.iter().enumerate() {
        push(
            &format!("bias_gyro_{a}"),
            Real,
            Output,
            Some("rad/s"),
            Some("0.0".into()),
            &format!("gyro bias estimate, body axis {a} (rad/s; measured = true + bias)"),
            Field::Output(OutputField::BiasGyro(i)),
        );
    }
    for (i, a) in ned.iter().enumerate() {
        push(
            &format!("pos_std_{a}"),
            Real,
            Output,
            Some("m"),
            Some("0.0".into()),
            &format!("standard deviation of position, NED axis {a} (m)"),
            Field::Output(OutputField::PosStd(i)),
        );
    }
    push(
        "yaw_std",
        Real,
        Output,
        Some("rad"),
        Some("0.0".into()),
        "standard deviation of yaw (rad)",
        Field::Output(OutputField::YawStd),
    );
    push(
        "stance",
        Boolean,
        Output,
        None,
        Some("false".into()),
        "stance decision for the sample the outputs describe",
        Field::Output(OutputField::Stance),
    );
    push(
        "samples",
        Integer,
        Output,
        None,
        Some("0".into()),
        "number of samples the filter has processed (the outputs describe sample samples-1)",
        Field::Output(OutputField::Samples),
    );
    use ParamField as P;
    push(
        "variant",
        Integer,
        Parameter,
        None,
        Some(DEFAULT_VARIANT.to_string()),
        "the paper's software variant, 1 to 7",
        Field::Param(P::Variant),
    );
    push(
        "sample_period",
        Real,
        Parameter,
        Some("s"),
        Some(real(d.sample_period_s)),
        "IMU sample period Ts (s); the communication step must equal it",
        Field::Param(P::SamplePeriod),
    );
    push(
        "gravity",
        Real,
        Parameter,
        Some("m/s2"),
        Some(real(d.gravity_m_s2)),
        "gravity magnitude g (m/s²)",
        Field::Param(P::Gravity),
    );
    push(
        "detector",
        Enumeration,
        Parameter,
        None,
        Some("5".into()),
        "stance detector: 5 ADAPTIVE (default: SHOE with a threshold from its own distribution), or at the fixed threshold 1 SHOE, 2 ARE, 3 MV, 4 MAG",
        Field::Param(P::Detector),
    );
    push(
        "detector_threshold",
        Real,
        Parameter,
        None,
        Some(real(d.detector.threshold)),
        "fixed detectors' threshold γ (stance when the statistic is below it); the adaptive detector sets its own",
        Field::Param(P::DetectorThreshold),
    );
    push(
        "detector_window",
        Integer,
        Parameter,
        None,
        Some(d.detector.window.to_string()),
        "fixed detectors' window W (samples); outputs lag the inputs by W-1 samples",
        Field::Param(P::DetectorWindow),
    );
    push(
        "detector_window_s",
        Real,
        Parameter,
        Some("s"),
        Some(real(d.detector.adaptive.window_s)),
        "adaptive detector's window as a duration (s), W = round(detector_window_s/sample_period); 0 uses detector_window",
        Field::Param(P::DetectorWindowS),
    );
    push(
        "detector_history",
        Real,
        Parameter,
        Some("s"),
        Some(real(d.detector.adaptive.history_s)),
        "adaptive detector's history (s) from which it takes its threshold",
        Field::Param(P::DetectorHistory),
    );
    push(
        "detector_sigma_acc",
        Real,
        Parameter,
        Some("m/s2"),
        Some(real(d.detector.sigma_acc_m_s2)),
        "detector accelerometer noise σ_a (m/s²)",
        Field::Param(P::DetectorSigmaAcc),
    );
    push(
        "detector_sigma_gyro",
        Real,
        Parameter,
        Some("rad/s"),
        Some(real(d.detector.sigma_gyro_rad_s)),
        "detector gyro noise σ_ω (rad/s)",
        Field::Param(P::DetectorSigmaGyro),
    );
    push(
        "initial_heading",
        Real,
        Parameter,
        Some("rad"),
        Some(real(d.initial_heading_rad)),
        "initial heading (rad)",
        Field::Param(P::InitialHeading),
    );
    push(
        "alignment_samples",
        Integer,
        Parameter,
        None,
        Some(d.alignment_samples.to_string()),
        "samples averaged for the initial roll and pitch",
        Field::Param(P::AlignmentSamples),
    );
    push(
        "process_noise_acc",
        Real,
        Parameter,
        Some("m/s2"),
        Some(real(d.process_noise.acc_m_s2)),
        "accelerometer process noise σ per sample (m/s²)",
        Field::Param(P::NoiseAcc),
    );
    push(
        "process_noise_gyro",
        Real,
        Parameter,
        Some("rad/s"),
        Some(real(d.process_noise.gyro_rad_s)),
        "gyro process noise σ per sample (rad/s)",
        Field::Param(P::NoiseGyro),
    );
    push(
        "process_noise_acc_bias",
        Real,
        Parameter,
        Some("m/s2"),
        Some(real(d.process_noise.acc_bias_m_s2)),
        "accelerometer-bias driving noise σ per sample (m/s²)",
        Field::Param(P::NoiseAccBias),
    );
    push(
        "process_noise_gyro_bias",
        Real,
        Parameter,
        Some("rad/s"),
        Some(real(d.process_noise.gyro_bias_rad_s)),
        "gyro-bias driving noise σ per sample (rad/s)",
        Field::Param(P::NoiseGyroBias),
    );
    push(
        "zupt_sigma",
        Real,
        Parameter,
        Some("m/s"),
        Some(real(d.zupt_sigma_m_s)),
        "ZUPT measurement σ per axis (m/s)",
        Field::Param(P::ZuptSigma),
    );
    push(
        "zaru_sigma",
        Real,
        Parameter,
        Some("rad/s"),
        Some(real(d.zaru_sigma_rad_s)),
        "ZARU measurement σ per axis (rad/s)",
        Field::Param(P::ZaruSigma),
    );
    push(
        "initial_sigma_pos",
        Real,
        Parameter,
        Some("m"),
        Some(real(d.initial_sigma.pos_m)),
        "initial position σ (m)",
        Field::Param(P::InitSigmaPos),
    );
    push(
        "initial_sigma_vel",
        Real,
        Parameter,
        Some("m/s"),
        Some(real(d.initial_sigma.vel_m_s)),
        "initial velocity σ (m/s)",
        Field::Param(P::InitSigmaVel),
    );
    push(
        "initial_sigma_att",
        Real,
        Parameter,
        Some("rad"),
        Some(real(d.initial_sigma.att_rad)),
        "initial roll and pitch σ (rad)",
        Field::Param(P::InitSigmaAtt),
    );
    push(
        "initial_sigma_acc_bias",
        Real,
        Parameter,
        Some("m/s2"),
        Some(real(d.initial_sigma.acc_bias_m_s2)),
        "initial accelerometer-bias σ (m/s²)",
        Field::Param(P::InitSigmaAccBias),
    );
    push(
        "initial_sigma_gyro_bias",
        Real,
        Parameter,
        Some("rad/s"),
        Some(real(d.initial_sigma.gyro_bias_rad_s)),
        "initial gyro-bias σ (rad/s)",
        Field::Param(P::InitSigmaGyroBias),
    );
    for (i, a) in axes.iter().enumerate() {
        push(
            &format!("gm_tau_acc_{a}"),
            Real,
            Parameter,
            Some("s"),
            Some(real(d.gm_tau_acc_s[i])),
            &format!("Gauss-Markov time constant, accelerometer {a} (s; variants 6, 7)"),
            Field::Param(P::GmTauAcc(i)),
        );
    }
    for (i, a) in axes.iter().enumerate() {
        push(
            &format!("gm_tau_gyro_{a}"),
            Real,
            Parameter,
            Some("s"),
            Some(real(d.gm_tau_gyro_s[i])),
            &format!("Gauss-Markov time constant, gyro {a} (s; variants 6, 7)"),
            Field::Param(P::GmTauGyro(i)),
        );
    }
    push(
        "openshoe_bias_zeroing",
        Boolean,
        Parameter,
        None,
        Some("false".into()),
        "OpenShoe's quirk: zero the bias estimates after every time update",
        Field::Param(P::BiasZeroing),
    );
    push(
        "initial_sigma_yaw",
        Real,
        Parameter,
        Some("rad"),
        Some(real(d.initial_sigma.yaw_rad)),
        "initial yaw σ (rad)",
        Field::Param(P::InitSigmaYaw),
    );
    push(
        "detector_stance_margin",
        Real,
        Parameter,
        None,
        Some(real(d.detector.adaptive.stance_margin_decades)),
        "adaptive detector: how far below the split of its history the threshold is put (decades of the statistic)",
        Field::Param(P::DetectorMargin),
    );
    v
}

/// The table, built once per process (immutable, shared by all instances).
pub fn table() -> &'static [Variable] {
    static TABLE: std::sync::LazyLock<Vec<Variable>> = std::sync::LazyLock::new(variables);
    &TABLE
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The model description XML (FMI 2.0, co-simulation), generated from [`variables`].
pub fn model_description_xml() -> String {
    let vars = variables();
    let mut x = String::new();
    x += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
    x += "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"ZuptEstimator\" guid=\"";
    x += crate::GUID;
    x += "\"\n  description=\"ZUPT-aided foot-mounted INS (Wagner, Kohl, Gyorfi 2022): the paper's seven EKF variants. Step at the IMU sample period; each doStep consumes the inputs set at its start; outputs lag the inputs by W-1 samples of the detector window (and by alignment_samples at the start): the output samples counts the samples the filter has processed.\"\n";
    x += "  generationTool=\"zupt xtask\" variableNamingConvention=\"flat\" numberOfEventIndicators=\"0\">\n";
    x += "  <CoSimulation modelIdentifier=\"ZuptEstimator\" canHandleVariableCommunicationStepSize=\"false\" canInterpolateInputs=\"false\" maxOutputDerivativeOrder=\"0\" canRunAsynchronuously=\"false\" canBeInstantiatedOnlyOncePerProcess=\"false\" canNotUseMemoryManagementFunctions=\"true\" canGetAndSetFMUstate=\"true\" canSerializeFMUstate=\"true\" providesDirectionalDerivative=\"false\"/>\n";
    x += "  <UnitDefinitions>\n";
    for (u, m, s, rad) in UNITS {
        let mut b = String::new();
        if m != 0 {
            b += &format!(" m=\"{m}\"");
        }
        if s != 0 {
            b += &format!(" s=\"{s}\"");
        }
        if rad != 0 {
            b += &format!(" rad=\"{rad}\"");
        }
        x += &format!("    <Unit name=\"{u}\"><BaseUnit{b}/></Unit>\n");
    }
    x += "    <Unit name=\"s\"><BaseUnit s=\"1\"/></Unit>\n";
    x += "  </UnitDefinitions>\n";
    x += "  <TypeDefinitions>\n    <SimpleType name=\"DetectorKind\">\n      <Enumeration>\n";
    for (i, (n, d)) in [
        ("SHOE", "stance hypothesis optimal detector (GLRT)"),
        ("ARE", "angular rate energy"),
        ("MV", "acceleration moving variance"),
        ("MAG", "acceleration magnitude"),
        (
            "ADAPTIVE",
            "SHOE with a threshold from its own distribution over the last seconds",
        ),
    ]
    .iter()
    .enumerate()
    {
        x += &format!(
            "        <Item name=\"{n}\" value=\"{}\" description=\"{d}\"/>\n",
            i + 1
        );
    }
    x += "      </Enumeration>\n    </SimpleType>\n  </TypeDefinitions>\n";
    x += "  <LogCategories>\n";
    for (c, d) in crate::instance::LOG_CATEGORIES {
        x += &format!("    <Category name=\"{c}\" description=\"{d}\"/>\n");
    }
    x += "  </LogCategories>\n";
    x += "  <DefaultExperiment startTime=\"0.0\" stepSize=\"0.004\"/>\n";
    x += "  <ModelVariables>\n";
    for v in &vars {
        let caus = match v.causality {
            Causality::Parameter => "parameter",
            Causality::Input => "input",
            Causality::Output => "output",
        };
        x += &format!("    <ScalarVariable name=\"{}\" valueReference=\"{}\" causality=\"{caus}\" variability=\"{}\"", v.name, v.vr, v.variability);
        if let Some(i) = v.initial {
            x += &format!(" initial=\"{i}\"");
        }
        x += &format!(" description=\"{}\">\n      ", esc(&v.description));
        let start = v
            .start
            .as_ref()
            .map(|s| format!(" start=\"{s}\""))
            .unwrap_or_default();
        let unit = v.unit.map(|u| format!(" unit=\"{u}\"")).unwrap_or_default();
        x += &match v.ty {
            VarType::Real => format!("<Real{unit}{start}/>"),
            VarType::Integer => format!("<Integer{start}/>"),
            VarType::Boolean => format!("<Boolean{start}/>"),
            VarType::Enumeration => format!("<Enumeration declaredType=\"DetectorKind\"{start}/>"),
        };
        x += "\n    </ScalarVariable>\n";
    }
    x += "  </ModelVariables>\n  <ModelStructure>\n    <Outputs>\n";
    for (i, v) in vars.iter().enumerate() {
        if v.causality == Causality::Output {
            // No direct feed-through: outputs describe earlier samples than the current input.
            x += &format!("      <Unknown index=\"{}\" dependencies=\"\"/>\n", i + 1);
        }
    }
    x += "    </Outputs>\n  </ModelStructure>\n</fmiModelDescription>\n";
    x
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::instance::CoSimModel;
    use crate::model::Model;

    /// The checked-in `modelDescription/modelDescription.xml` is the one the table generates.
    #[test]
    fn checked_in_model_description_is_current() {
        let p = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../modelDescription/modelDescription.xml"
        );
        let on_disk = std::fs::read_to_string(p).expect("modelDescription/modelDescription.xml");
        assert!(
            on_disk == model_description_xml(),
            "{p} is stale: run `cargo xtask model-description`"
        );
    }

    /// Value references are the row indices, names are unique, and every start value in the
    /// table is what a fresh model reports for that variable, field by field.
    #[test]
    fn table_matches_model_defaults() {
        let m = Model::default();
        let mut names = std::collections::HashSet::new();
        for (i, v) in table().iter().enumerate() {
            assert_eq!(v.vr as usize, i);
            assert!(names.insert(v.name.clone()), "duplicate {}", v.name);
            let start = v
                .start
                .as_deref()
                .expect("every variable has a start value");
            match v.ty {
                VarType::Real => {
                    let got = CoSimModel::get_real(&m, v.vr).unwrap();
                    let want: f64 = if start == "INF" {
                        f64::INFINITY
                    } else {
                        start.parse().unwrap()
                    };
                    assert_eq!(got.to_bits(), want.to_bits(), "{}", v.name);
                    assert!(
                        v.unit.is_some()
                            || ["detector_threshold", "detector_stance_margin"]
                                .contains(&v.name.as_str()),
                        "{} has a unit (only the threshold and the margin are dimensionless)",
                        v.name
                    );
                }
                VarType::Integer | VarType::Enumeration => assert_eq!(
                    CoSimModel::get_integer(&m, v.vr).unwrap().to_string(),
                    start,
                    "{}",
                    v.name
                ),
                VarType::Boolean => assert_eq!(
                    CoSimModel::get_boolean(&m, v.vr).unwrap().to_string(),
                    start,
                    "{}",
                    v.name
                ),
            }
        }
        for u in table().iter().filter_map(|v| v.unit) {
            assert!(
                UNITS.iter().any(|x| x.0 == u) || u == "s",
                "unit {u} declared"
            );
        }
    }
}
