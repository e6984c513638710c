//! The estimator's variable table (inputs, outputs, then [`super::params::PARAMS`] with a
//! fresh model's values as start values) and its model descriptions.

use crate::variables::{
    row, xml, Causality, Description, Field, OutputField, ValueRef, VarType, Variable,
};

/// The variable table: inputs, outputs, then [`super::params::PARAMS`] with a fresh model's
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
    let m = super::Model::default();
    for (i, p) in super::params::PARAMS.iter().enumerate() {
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
