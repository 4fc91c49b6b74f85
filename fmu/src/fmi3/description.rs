//! The generic FMI 3.0 `modelDescription.xml` writer ([`write_model_description`]) of a model
//! of the FMI 3.0 shell, from the same variable table as its FMI 2.0 description
//! ([`crate::fmi2::xml::write_model_description`]), so the two cannot disagree.
//!
//! The FMI 2.0 → 3.0 mapping: `<ScalarVariable><Real/>` → `<Float64>`, `<Integer>` → `<Int32>`
//! (with `min`/`max`), `<Boolean>` → `<Boolean>`, `<String>` → `<String>` with a `<Start>`
//! child, the attributes moving onto the typed element; `guid` → `instantiationToken` (the
//! same string); `<ModelStructure>` refers to value references instead of indices
//! (`<Output>`, `<InitialUnknown>`). FMI 3.0 also requires exactly one variable with
//! `causality="independent"`: [`TIME_NAME`] with the model's
//! [`Fmi3Model::TIME_VALUE_REFERENCE`], which is not in the FMI 2.0 table (FMI 2.0 has no such
//! variable).

use std::fmt::Write as _;

use super::TIME_NAME;
use super::model::Fmi3Model;
use crate::fmi2::description::{
    Causality, Initial, OutputDependencies, VarType, Variable, escape, format_value,
};
use crate::fmi2::xml::{
    dependency_lists, write_default_experiment, write_header, write_identity, write_log_categories,
    write_unit_and_range, write_units,
};

/// The FMI 3.0 element name of a variable's type.
pub fn type_name(ty: VarType) -> &'static str {
    match ty {
        VarType::Real => "Float64",
        VarType::Integer => "Int32",
        VarType::Boolean => "Boolean",
        VarType::String => "String",
    }
}

/// The description of a log category for FMI 3.0: the table's text names FMI 2.0's status
/// (`fmi2Error`), which is `fmi3Error` here.
pub fn log_category_description(description: &str) -> String {
    description.replace("fmi2Error", "fmi3Error")
}

/// The direct dependencies of the output `output` within a step, as value references in
/// table order: every input for a feedthrough output, none for a state output.
pub fn output_dependencies<M: Fmi3Model>(model: &M, output: &Variable<M::Id>) -> Vec<u32> {
    match model.output_dependencies(output) {
        OutputDependencies::AllInputs => model
            .variables()
            .iter()
            .filter(|v| v.causality == Causality::Input)
            .map(|v| v.value_reference)
            .collect(),
        OutputDependencies::NoInputs => Vec::new(),
    }
}

fn write_variable<M: Fmi3Model>(x: &mut String, model: &M, v: &Variable<M::Id>) {
    let _ = write!(x, "    <{}", type_name(v.var_type));
    write_identity(x, v);
    write_unit_and_range(x, v);
    if v.var_type == VarType::String {
        // FMI 3.0 §2.4.7.5: a String's start value is a child element.
        match model.string_start(v) {
            Some(start) => {
                let _ = writeln!(x, ">");
                let _ = writeln!(x, r#"      <Start value="{}"/>"#, escape(&start));
                let _ = writeln!(x, "    </String>");
            }
            None => {
                let _ = writeln!(x, "/>");
            }
        }
        return;
    }
    if let Some(start) = model.start(v) {
        let _ = write!(x, r#" start="{}""#, format_value(start));
    }
    let _ = writeln!(x, "/>");
}

/// The complete FMI 3.0 `modelDescription.xml` (Co-Simulation) of `model`.
///
/// Deterministic (no generation date), so a checked-in copy can be compared byte for byte.
pub fn write_model_description<M: Fmi3Model>(model: &M) -> String {
    let identifier = M::MODEL_IDENTIFIER;
    let table = model.variables();
    let mut x = String::new();
    // `write!` into a String cannot fail; the results are ignored on purpose.
    write_header::<M>(&mut x, "3.0", ("instantiationToken", &model.guid()));
    let _ = writeln!(x, r#"  variableNamingConvention="flat">"#);

    let _ = writeln!(x, "  <CoSimulation");
    let _ = writeln!(x, r#"    modelIdentifier="{identifier}""#);
    for (attribute, value) in [
        ("needsExecutionTool", false),
        ("canBeInstantiatedOnlyOncePerProcess", false),
        ("canGetAndSetFMUState", true),
        ("canSerializeFMUState", true),
        ("providesDirectionalDerivatives", false),
        ("providesAdjointDerivatives", false),
        ("providesPerElementDependencies", true),
        ("canHandleVariableCommunicationStepSize", true),
    ] {
        let _ = writeln!(x, r#"    {attribute}="{value}""#);
    }
    let _ = writeln!(x, r#"    maxOutputDerivativeOrder="0""#);
    for attribute in [
        "providesIntermediateUpdate",
        "mightReturnEarlyFromDoStep",
        "canReturnEarlyAfterIntermediateUpdate",
        "hasEventMode",
    ] {
        let _ = writeln!(x, r#"    {attribute}="false""#);
    }
    let _ = writeln!(x, r#"    providesEvaluateDiscreteStates="false"/>"#);

    write_units(&mut x, model.units());
    write_log_categories(&mut x, log_category_description);
    write_default_experiment(&mut x, &model.default_experiment());

    let _ = writeln!(x, "  <ModelVariables>");
    let _ = writeln!(
        x,
        r#"    <Float64 name="{TIME_NAME}" valueReference="{}" description="Simulation time (the independent variable)" causality="independent" variability="continuous" unit="s"/>"#,
        M::TIME_VALUE_REFERENCE
    );
    for v in table {
        write_variable(&mut x, model, v);
    }
    let _ = writeln!(x, "  </ModelVariables>");

    // Each output lists its direct dependencies within a step. Initial values depend on all
    // knowns (inputs and parameters): no `dependencies` list, which FMI 3.0 §2.4.8 reads as
    // "depends on all knowns".
    let outputs = table.iter().filter(|v| v.causality == Causality::Output);
    let _ = writeln!(x, "  <ModelStructure>");
    for v in outputs.clone() {
        let inputs = output_dependencies(model, v);
        let (dependencies, kinds) = dependency_lists(&inputs);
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
