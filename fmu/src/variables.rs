//! The one source of truth for the FMU's variables: a table from which the model description
//! XML is generated and against which the model's get/set dispatch is tested.

/// Value reference.
pub type ValueRef = u32;

/// Value reference of the independent variable `time` (s) that FMI 3.0 model descriptions
/// declare (FMI 2.0 ones leave it implicit); above every table's value references.
pub const TIME_VR: ValueRef = 1000;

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
    /// Parameter `i` of [`crate::params::PARAMS`].
    Param(usize),
    /// Variable `i` of another model of this library ([`crate::gaitsim`]).
    Other(usize),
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

/// One row of a table: variability and `initial` follow from causality and type.
pub fn row(
    vr: ValueRef,
    name: &str,
    ty: VarType,
    causality: Causality,
    unit: Option<&'static str>,
    start: Option<String>,
    description: &str,
    field: Field,
) -> Variable {
    let (variability, initial) = match (causality, ty) {
        (Causality::Parameter, _) => ("fixed", Some("exact")),
        (Causality::Input, VarType::Real) => ("continuous", None),
        (Causality::Output, VarType::Real) => ("continuous", Some("exact")),
        (Causality::Input, _) => ("discrete", None),
        (Causality::Output, _) => ("discrete", Some("exact")),
    };
    Variable {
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
    }
}

/// The variable table: inputs, outputs, then [`crate::params::PARAMS`] with a fresh model's
/// values as start values.
pub fn variables() -> Vec<Variable> {
    let mut v = Vec::new();
    let mut vr: ValueRef = 0;
    let mut push =
        |name: &str, ty, causality, unit, start: Option<String>, description: &str, field| {
            v.push(row(
                vr,
                name,
                ty,
                causality,
                unit,
                start,
                description,
                field,
            ));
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
    let m = crate::model::Model::default();
    for (i, p) in crate::params::PARAMS.iter().enumerate() {
        push(
            p.name,
            p.ty,
            Parameter,
            p.unit,
            Some((p.get)(&m).xml()),
            p.description,
            Field::Param(i),
        );
    }
    v
}

/// The table, built once per process (immutable, shared by all instances).
pub fn table() -> &'static [Variable] {
    static TABLE: std::sync::LazyLock<Vec<Variable>> = std::sync::LazyLock::new(variables);
    &TABLE
}

pub(crate) fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// What a model description says besides its variables.
pub struct Description<'a> {
    /// modelName and modelIdentifier.
    pub name: &'a str,
    /// GUID (FMI 2.0) and instantiation token (FMI 3.0).
    pub guid: &'a str,
    /// Its description attribute.
    pub description: &'a str,
    /// The enumeration type the Enumeration variables use, if any: its name and its items
    /// (name, description), valued 1, 2, …
    pub enumeration: Option<(&'a str, &'a [(&'a str, &'a str)])>,
    /// The default communication step (s).
    pub step_s: f64,
}

/// The detector kinds, in the order of their values 1, 2, … (`detector` parameter).
pub const DETECTOR_KINDS: [(&str, &str); 5] = [
    ("SHOE", "stance hypothesis optimal detector (GLRT)"),
    ("ARE", "angular rate energy"),
    ("MV", "acceleration moving variance"),
    ("MAG", "acceleration magnitude"),
    (
        "ADAPTIVE",
        "SHOE with a threshold from its own distribution over the last seconds",
    ),
];

/// The estimator's description.
fn estimator() -> Description<'static> {
    Description {
        name: "ZuptEstimator",
        guid: crate::GUID,
        description: "ZUPT-aided foot-mounted INS (Wagner, Kohl, Gyorfi 2022): the paper's seven EKF variants. Step at the IMU sample period; each doStep consumes the inputs set at its start; outputs lag the inputs by W-1 samples of the detector window (and by alignment_samples at the start; an input that starts moving is aligned on its first quiet alignment_samples, sought for 5 s, and the samples before are output at the initial state): the output samples counts the samples the filter has processed.",
        enumeration: Some(("DetectorKind", &DETECTOR_KINDS)),
        step_s: 0.004,
    }
}

/// The model description XML (FMI 2.0, co-simulation), generated from [`variables`].
pub fn model_description_xml() -> String {
    xml(&estimator(), &variables())
}

/// The FMI 3.0 model description of the estimator, from the same table.
pub fn model_description3_xml() -> String {
    crate::description3::xml(&estimator(), &variables())
}

/// `<UnitDefinitions>` (the same in FMI 2.0 and 3.0).
pub(crate) fn unit_definitions() -> String {
    let mut x = String::from("  <UnitDefinitions>\n");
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
    x + "  </UnitDefinitions>\n"
}

/// `<LogCategories>` (the same in FMI 2.0 and 3.0).
pub(crate) fn log_categories() -> String {
    let mut x = String::from("  <LogCategories>\n");
    for (c, d) in crate::instance::LOG_CATEGORIES {
        x += &format!("    <Category name=\"{c}\" description=\"{d}\"/>\n");
    }
    x + "  </LogCategories>\n"
}

/// The causality attribute.
pub(crate) fn causality(c: Causality) -> &'static str {
    match c {
        Causality::Parameter => "parameter",
        Causality::Input => "input",
        Causality::Output => "output",
    }
}

/// A model description (FMI 2.0, co-simulation) of `d` with the variables `vars`.
pub fn xml(d: &Description, vars: &[Variable]) -> String {
    let mut x = String::new();
    x += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
    x += &format!(
        "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"{}\" guid=\"",
        d.name
    );
    x += d.guid;
    x += &format!("\"\n  description=\"{}\"\n", esc(d.description));
    x += "  generationTool=\"zupt xtask\" variableNamingConvention=\"flat\" numberOfEventIndicators=\"0\">\n";
    x += &format!("  <CoSimulation modelIdentifier=\"{}\" canHandleVariableCommunicationStepSize=\"false\" canInterpolateInputs=\"false\" maxOutputDerivativeOrder=\"0\" canRunAsynchronuously=\"false\" canBeInstantiatedOnlyOncePerProcess=\"false\" canNotUseMemoryManagementFunctions=\"true\" canGetAndSetFMUstate=\"true\" canSerializeFMUstate=\"true\" providesDirectionalDerivative=\"false\"/>\n", d.name);
    x += &unit_definitions();
    if let Some((name, items)) = d.enumeration {
        x += &format!(
            "  <TypeDefinitions>\n    <SimpleType name=\"{name}\">\n      <Enumeration>\n"
        );
        for (i, (n, desc)) in items.iter().enumerate() {
            x += &format!(
                "        <Item name=\"{n}\" value=\"{}\" description=\"{desc}\"/>\n",
                i + 1
            );
        }
        x += "      </Enumeration>\n    </SimpleType>\n  </TypeDefinitions>\n";
    }
    x += &log_categories();
    x += &format!(
        "  <DefaultExperiment startTime=\"0.0\" stepSize=\"{}\"/>\n",
        real(d.step_s)
    );
    x += "  <ModelVariables>\n";
    for v in vars {
        let caus = causality(v.causality);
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
            VarType::Enumeration => {
                let ty = d.enumeration.map_or("", |e| e.0);
                format!("<Enumeration declaredType=\"{ty}\"{start}/>")
            }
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
                            || ["detector_threshold", "detector_stance_margin", "zaru_gate"]
                                .contains(&v.name.as_str()),
                        "{} has a unit (only the threshold, the margin and the gate are dimensionless)",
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
