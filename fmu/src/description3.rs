//! FMI 3.0 model descriptions, generated from the same variable tables as the FMI 2.0 ones
//! ([`crate::variables::xml`]): Real variables become Float64, Integer Int32, the detector
//! enumeration an `EnumerationType`, plus the independent variable `time` that FMI 3.0
//! requires ([`TIME_VR`]).

use crate::variables::{
    causality, esc, log_categories, real, unit_definitions, Causality, Description, VarType,
    Variable, TIME_VR,
};

/// The FMI 3.0 co-simulation model description of `d` with the variables `vars`.
pub fn xml(d: &Description, vars: &[Variable]) -> String {
    let mut x = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    x += &format!(
        "<fmiModelDescription fmiVersion=\"3.0\" modelName=\"{}\" instantiationToken=\"{}\"\n  description=\"{}\"\n  generationTool=\"zupt xtask\" variableNamingConvention=\"flat\">\n",
        d.name,
        d.guid,
        esc(d.description)
    );
    x += &format!(
        "  <CoSimulation modelIdentifier=\"{}\" canHandleVariableCommunicationStepSize=\"false\" maxOutputDerivativeOrder=\"0\" canBeInstantiatedOnlyOncePerProcess=\"false\" canGetAndSetFMUState=\"true\" canSerializeFMUState=\"true\" providesDirectionalDerivatives=\"false\" providesAdjointDerivatives=\"false\" providesPerElementDependencies=\"false\" providesIntermediateUpdate=\"false\" mightReturnEarlyFromDoStep=\"false\" canReturnEarlyAfterIntermediateUpdate=\"false\" hasEventMode=\"false\" providesEvaluateDiscreteStates=\"false\"/>\n",
        d.name
    );
    x += &unit_definitions();
    if let Some((name, items)) = d.enumeration {
        x += &format!("  <TypeDefinitions>\n    <EnumerationType name=\"{name}\">\n");
        for (i, (n, desc)) in items.iter().enumerate() {
            x += &format!(
                "      <Item name=\"{n}\" value=\"{}\" description=\"{}\"/>\n",
                i + 1,
                esc(desc)
            );
        }
        x += "    </EnumerationType>\n  </TypeDefinitions>\n";
    }
    x += &log_categories();
    x += &format!(
        "  <DefaultExperiment startTime=\"0.0\" stepSize=\"{}\"/>\n",
        real(d.step_s)
    );
    x += "  <ModelVariables>\n";
    x += &format!(
        "    <Float64 name=\"time\" valueReference=\"{TIME_VR}\" causality=\"independent\" variability=\"continuous\" unit=\"s\" description=\"simulation time (s)\"/>\n"
    );
    for v in vars {
        let (element, extra) = match v.ty {
            VarType::Real => (
                "Float64",
                v.unit.map(|u| format!(" unit=\"{u}\"")).unwrap_or_default(),
            ),
            VarType::Integer => ("Int32", String::new()),
            VarType::Boolean => ("Boolean", String::new()),
            VarType::Enumeration => (
                "Enumeration",
                format!(" declaredType=\"{}\"", d.enumeration.map_or("", |e| e.0)),
            ),
        };
        x += &format!(
            "    <{element} name=\"{}\" valueReference=\"{}\" causality=\"{}\" variability=\"{}\"",
            v.name,
            v.vr,
            causality(v.causality),
            v.variability
        );
        if let Some(i) = v.initial {
            x += &format!(" initial=\"{i}\"");
        }
        x += &format!(" description=\"{}\"{extra}", esc(&v.description));
        if let Some(s) = &v.start {
            x += &format!(" start=\"{s}\"");
        }
        x += "/>\n";
    }
    x += "  </ModelVariables>\n  <ModelStructure>\n";
    for v in vars.iter().filter(|v| v.causality == Causality::Output) {
        // No direct feed-through: outputs describe earlier samples than the current input.
        x += &format!(
            "    <Output valueReference=\"{}\" dependencies=\"\"/>\n",
            v.vr
        );
    }
    x += "  </ModelStructure>\n</fmiModelDescription>\n";
    x
}

#[cfg(test)]
mod tests {
    /// The checked-in FMI 3.0 model descriptions are the ones the tables generate, and no
    /// table's value reference collides with `time`'s.
    #[test]
    fn checked_in_fmi3_model_descriptions_are_current() {
        for (file, xml) in [
            (
                "ZuptEstimator.xml",
                crate::model::table::model_description3_xml(),
            ),
            ("GaitSim.xml", crate::gaitsim::model_description3_xml()),
        ] {
            let p = format!(
                "{}/../modelDescription/fmi3/{file}",
                env!("CARGO_MANIFEST_DIR")
            );
            let on_disk = std::fs::read_to_string(&p).expect("checked-in FMI 3.0 description");
            assert!(
                on_disk == xml,
                "{p} is stale: run `cargo xtask model-description`"
            );
        }
        for v in crate::model::table::table()
            .iter()
            .chain(crate::gaitsim::variables().iter())
        {
            assert!(v.vr < super::TIME_VR, "{} collides with time", v.name);
        }
    }
}
