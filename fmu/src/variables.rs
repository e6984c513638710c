//! The FMUs' variables: the row type of a variable table, and the model-description XML
//! (FMI 2.0) written from a table. The estimator's table is `crate::model::table`, GaitSim's
//! `crate::gaitsim::variables`; each is the one source of truth from which its model
//! description is generated and against which its model's get/set dispatch is tested.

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
    /// Parameter `i` of [`crate::model::params::PARAMS`].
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

/// Log categories declared in the model description.
pub const LOG_CATEGORIES: [(&str, &str); 5] = [
    (
        "logStatusWarning",
        "results computed, but worth knowing about (a sensor clipping)",
    ),
    ("logStatusDiscard", "steps refused (Discard)"),
    ("logStatusError", "calls refused (Error)"),
    ("logStatusFatal", "internal failures"),
    ("logCalls", "every call (debug logging)"),
];

/// `<LogCategories>` (the same in FMI 2.0 and 3.0).
pub(crate) fn log_categories() -> String {
    let mut x = String::from("  <LogCategories>\n");
    for (c, d) in LOG_CATEGORIES {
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
    use crate::model::table::{model_description_xml, table};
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
