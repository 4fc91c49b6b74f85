//! Generation of the FMI 3.0 `modelDescription.xml` of `FopidController.fmu` (FMI 3.0
//! Co-Simulation) from the variable table in [`crate::controller::variables`], the single source of truth
//! it shares with the FMI 2.0 description ([`crate::controller::model_description`]).
//!
//! The FMI 2.0 → 3.0 mapping: `<ScalarVariable><Real/>` → `<Float64>`, `<Integer>` → `<Int32>`
//! (with `min`/`max`), `<Boolean>` → `<Boolean>`, the attributes moving onto the typed element;
//! `guid` → `instantiationToken` (the same string, [`GUID`]); `<ModelStructure>` refers to
//! value references instead of indices (`<Output>`, `<InitialUnknown>`). FMI 3.0 also requires
//! exactly one variable with `causality="independent"`: [`TIME_NAME`] with value reference
//! [`TIME_VALUE_REFERENCE`], which is not in the FMI 2.0 table (FMI 2.0 has no such variable).
//!
//! The checked-in `modelDescription/FopidController.fmi3.xml` must equal [`model_description`]
//! (test `fmu/tests/fmi3_model_description.rs`; `UPDATE_MODEL_DESCRIPTION=1` rewrites it).

use std::fmt::Write as _;

use crate::controller::variables::{
    Causality, GUID, Initial, LOG_CATEGORIES, MODEL_IDENTIFIER, UNITS, VARIABLES, Value, VarType,
    Variable,
};
use crate::core::Parameters;
use crate::fmi2::description::{escape, format_real};

/// Name of the independent variable (simulation time).
pub const TIME_NAME: &str = "time";

/// Value reference of the independent variable: outside the range the table uses (0–26), so
/// the FMI 2.0 table stays as it is; a test checks that no table row uses it.
pub const TIME_VALUE_REFERENCE: u32 = 1000;

/// The FMI 3.0 element name of a variable's type.
pub fn type_name(ty: VarType) -> &'static str {
    match ty {
        VarType::Real => "Float64",
        VarType::Integer => "Int32",
        VarType::Boolean => "Boolean",
        VarType::String => "String",
    }
}

fn format_value(value: Value) -> String {
    match value {
        Value::Real(x) => format_real(x),
        Value::Integer(n) => n.to_string(),
        Value::Boolean(b) => b.to_string(),
    }
}

/// The description of a log category for FMI 3.0: the table's text names FMI 2.0's status
/// (`fmi2Error`), which is `fmi3Error` here.
pub fn log_category_description(description: &str) -> String {
    description.replace("fmi2Error", "fmi3Error")
}

/// The outputs' direct dependencies: every input (the controller has direct feedthrough at the
/// current sample), as value references in table order.
pub fn output_dependencies() -> Vec<u32> {
    VARIABLES
        .iter()
        .filter(|v| v.causality == Causality::Input)
        .map(|v| v.value_reference)
        .collect()
}

fn write_variable(x: &mut String, v: &Variable) {
    let _ = write!(
        x,
        r#"    <{} name="{}" valueReference="{}" description="{}" causality="{}" variability="{}""#,
        type_name(v.var_type),
        escape(v.name),
        v.value_reference,
        escape(v.description),
        v.causality.as_str(),
        v.variability.as_str()
    );
    if let Some(initial) = v.initial {
        let _ = write!(x, r#" initial="{}""#, initial.as_str());
    }
    if let Some(unit) = v.unit {
        let _ = write!(x, r#" unit="{}""#, escape(unit));
    }
    if let Some(min) = v.min {
        let _ = write!(x, r#" min="{min}""#);
    }
    if let Some(max) = v.max {
        let _ = write!(x, r#" max="{max}""#);
    }
    if let Some(start) = v.start() {
        let _ = write!(x, r#" start="{}""#, format_value(start));
    }
    let _ = writeln!(x, "/>");
}

/// The complete FMI 3.0 `modelDescription.xml` of `FopidController.fmu` (Co-Simulation).
///
/// Deterministic (no generation date), so the checked-in copy can be compared byte for byte.
pub fn model_description() -> String {
    let defaults = Parameters::default();
    let mut x = String::new();
    // `write!` into a String cannot fail; the results are ignored on purpose.
    let _ = writeln!(x, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(x, "<fmiModelDescription");
    let _ = writeln!(x, r#"  fmiVersion="3.0""#);
    let _ = writeln!(x, r#"  modelName="{MODEL_IDENTIFIER}""#);
    let _ = writeln!(x, r#"  instantiationToken="{GUID}""#);
    let _ = writeln!(
        x,
        r#"  description="{}""#,
        escape(
            "Fractional-order PID controller (FOPID, PI^lambda D^mu, eq. 22-23): \
             u = Kp*e + Ki*D^-lambda e + Kd*D^mu e, sampled every Ts"
        )
    );
    let _ = writeln!(x, r#"  version="{}""#, env!("CARGO_PKG_VERSION"));
    let _ = writeln!(x, r#"  license="{}""#, escape(env!("CARGO_PKG_LICENSE")));
    let _ = writeln!(
        x,
        r#"  generationTool="fopid-fmu {}""#,
        env!("CARGO_PKG_VERSION")
    );
    let _ = writeln!(x, r#"  variableNamingConvention="flat">"#);

    let _ = writeln!(x, "  <CoSimulation");
    let _ = writeln!(x, r#"    modelIdentifier="{MODEL_IDENTIFIER}""#);
    let _ = writeln!(x, r#"    needsExecutionTool="false""#);
    let _ = writeln!(x, r#"    canBeInstantiatedOnlyOncePerProcess="false""#);
    let _ = writeln!(x, r#"    canGetAndSetFMUState="true""#);
    let _ = writeln!(x, r#"    canSerializeFMUState="true""#);
    let _ = writeln!(x, r#"    providesDirectionalDerivatives="false""#);
    let _ = writeln!(x, r#"    providesAdjointDerivatives="false""#);
    let _ = writeln!(x, r#"    providesPerElementDependencies="true""#);
    let _ = writeln!(x, r#"    canHandleVariableCommunicationStepSize="true""#);
    let _ = writeln!(x, r#"    maxOutputDerivativeOrder="0""#);
    let _ = writeln!(x, r#"    providesIntermediateUpdate="false""#);
    let _ = writeln!(x, r#"    mightReturnEarlyFromDoStep="false""#);
    let _ = writeln!(x, r#"    canReturnEarlyAfterIntermediateUpdate="false""#);
    let _ = writeln!(x, r#"    hasEventMode="false""#);
    let _ = writeln!(x, r#"    providesEvaluateDiscreteStates="false"/>"#);

    let _ = writeln!(x, "  <UnitDefinitions>");
    for unit in &UNITS {
        let _ = writeln!(x, r#"    <Unit name="{}">"#, escape(unit.name));
        let mut base = String::new();
        if unit.s != 0 {
            let _ = write!(base, r#" s="{}""#, unit.s);
        }
        if unit.rad != 0 {
            let _ = write!(base, r#" rad="{}""#, unit.rad);
        }
        let _ = writeln!(x, "      <BaseUnit{base}/>");
        let _ = writeln!(x, "    </Unit>");
    }
    let _ = writeln!(x, "  </UnitDefinitions>");

    let _ = writeln!(x, "  <LogCategories>");
    for (name, description) in LOG_CATEGORIES {
        let _ = writeln!(
            x,
            r#"    <Category name="{name}" description="{}"/>"#,
            escape(&log_category_description(description))
        );
    }
    let _ = writeln!(x, "  </LogCategories>");

    let _ = writeln!(
        x,
        r#"  <DefaultExperiment startTime="0" stepSize="{}"/>"#,
        format_real(defaults.ts)
    );

    let _ = writeln!(x, "  <ModelVariables>");
    let _ = writeln!(
        x,
        r#"    <Float64 name="{TIME_NAME}" valueReference="{TIME_VALUE_REFERENCE}" description="Simulation time (the independent variable)" causality="independent" variability="continuous" unit="s"/>"#
    );
    for v in &VARIABLES {
        write_variable(&mut x, v);
    }
    let _ = writeln!(x, "  </ModelVariables>");

    // Outputs depend directly on both inputs at the current sample (feedthrough). Their
    // initial values depend on all knowns (inputs and parameters): no `dependencies` list,
    // which FMI 3.0 §2.4.8 reads as "depends on all knowns".
    let inputs = output_dependencies();
    let dependencies = inputs
        .iter()
        .map(u32::to_string)
        .collect::<Vec<_>>()
        .join(" ");
    let kinds = vec!["dependent"; inputs.len()].join(" ");
    let outputs = VARIABLES
        .iter()
        .filter(|v| v.causality == Causality::Output);
    let _ = writeln!(x, "  <ModelStructure>");
    for v in outputs.clone() {
        let _ = writeln!(
            x,
            r#"    <Output valueReference="{}" dependencies="{dependencies}" dependenciesKind="{kinds}"/> <!-- {} -->"#,
            v.value_reference, v.name
        );
    }
    for v in outputs.filter(|v| v.initial == Some(Initial::Calculated)) {
        let _ = writeln!(
            x,
            r#"    <InitialUnknown valueReference="{}"/> <!-- {} -->"#,
            v.value_reference, v.name
        );
    }
    let _ = writeln!(x, "  </ModelStructure>");
    let _ = writeln!(x, "</fmiModelDescription>");
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_variable_appears_once_with_its_fmi3_type_and_value_reference() {
        let xml = model_description();
        for v in &VARIABLES {
            let needle = format!(
                r#"<{} name="{}" valueReference="{}""#,
                type_name(v.var_type),
                v.name,
                v.value_reference
            );
            assert_eq!(xml.matches(&needle).count(), 1, "{}", v.name);
        }
        assert_eq!(xml.matches(r#"causality="independent""#).count(), 1);
        assert!(xml.contains(&format!(r#"instantiationToken="{GUID}""#)));
        assert!(
            !xml.contains("fmi2"),
            "an FMI 2.0 name leaked into the FMI 3.0 text"
        );
        assert!(!xml.contains("ScalarVariable"));
    }

    #[test]
    fn the_time_variable_does_not_collide_with_the_table() {
        assert!(
            VARIABLES
                .iter()
                .all(|v| v.value_reference != TIME_VALUE_REFERENCE)
        );
        assert!(VARIABLES.iter().all(|v| v.name != TIME_NAME));
    }

    #[test]
    fn log_category_descriptions_name_the_fmi3_status() {
        assert_eq!(
            log_category_description("Every call that returns fmi2Error"),
            "Every call that returns fmi3Error"
        );
    }
}
