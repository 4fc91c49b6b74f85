//! The writer of a model's FMI 2.0 `modelDescription.xml` from its variable table, units and
//! start values ([`write_model_description`]).

use std::fmt::Write as _;

use super::description::{
    Causality, DefaultExperiment, Initial, LOG_CATEGORIES, OutputDependencies, Unit, VarType,
    escape, format_real, format_value,
};
use super::shell::Fmi2Model;

/// The complete `modelDescription.xml` (FMI 2.0, Co-Simulation) of `model`, from its
/// variable table, units and start values.
///
/// Deterministic (no generation date), so a checked-in copy can be compared byte for byte.
pub fn write_model_description<M: Fmi2Model>(model: &M) -> String {
    let table = model.variables();
    let identifier = M::MODEL_IDENTIFIER;
    let mut x = String::new();
    // `write!` into a String cannot fail; the results are ignored on purpose.
    write_header::<M>(&mut x, "2.0", ("guid", &model.guid()));
    let _ = writeln!(x, r#"  variableNamingConvention="flat""#);
    let _ = writeln!(x, r#"  numberOfEventIndicators="0">"#);

    let _ = writeln!(x, "  <CoSimulation");
    let _ = writeln!(x, r#"    modelIdentifier="{identifier}""#);
    let _ = writeln!(x, r#"    needsExecutionTool="false""#);
    let _ = writeln!(x, r#"    canHandleVariableCommunicationStepSize="true""#);
    let _ = writeln!(x, r#"    canInterpolateInputs="false""#);
    let _ = writeln!(x, r#"    maxOutputDerivativeOrder="0""#);
    let _ = writeln!(x, r#"    canRunAsynchronuously="false""#);
    let _ = writeln!(x, r#"    canBeInstantiatedOnlyOncePerProcess="false""#);
    let _ = writeln!(x, r#"    canNotUseMemoryManagementFunctions="true""#);
    let _ = writeln!(x, r#"    canGetAndSetFMUstate="true""#);
    let _ = writeln!(x, r#"    canSerializeFMUstate="true""#);
    let _ = writeln!(x, r#"    providesDirectionalDerivative="false"/>"#);

    write_units(&mut x, model.units());
    write_log_categories(&mut x, |description| description.to_string());

    write_default_experiment(&mut x, &model.default_experiment());

    let _ = writeln!(x, "  <ModelVariables>");
    for (i, v) in table.iter().enumerate() {
        let _ = writeln!(x, "    <!-- index {} -->", i + 1);
        let _ = write!(x, "    <ScalarVariable");
        write_identity(&mut x, v);
        let _ = writeln!(x, ">");
        let _ = write!(x, "      <{}", v.var_type.as_str());
        write_unit_and_range(&mut x, v);
        if v.var_type == VarType::String {
            if let Some(start) = model.string_start(v) {
                let _ = write!(x, r#" start="{}""#, escape(&start));
            }
        } else if let Some(start) = model.start(v) {
            let _ = write!(x, r#" start="{}""#, format_value(start));
        }
        let _ = writeln!(x, "/>");
        let _ = writeln!(x, "    </ScalarVariable>");
    }
    let _ = writeln!(x, "  </ModelVariables>");

    // Feedthrough outputs depend directly on every input at the current point; state outputs
    // on none. Initial values depend on all knowns (inputs and parameters): no `dependencies`.
    let inputs: Vec<usize> = table
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Input)
        .map(|(i, _)| i + 1)
        .collect();
    let (all_inputs, all_kinds) = dependency_lists(&inputs);
    let outputs = table
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Output)
        .map(|(i, v)| (i + 1, v));
    let _ = writeln!(x, "  <ModelStructure>");
    let _ = writeln!(x, "    <Outputs>");
    for (index, v) in outputs.clone() {
        let (dependencies, kinds) = match model.output_dependencies(v) {
            OutputDependencies::AllInputs => (all_inputs.as_str(), all_kinds.as_str()),
            OutputDependencies::NoInputs => ("", ""),
        };
        let _ = writeln!(
            x,
            r#"      <Unknown index="{index}" dependencies="{dependencies}" dependenciesKind="{kinds}"/> <!-- {} -->"#,
            v.name
        );
    }
    let _ = writeln!(x, "    </Outputs>");
    let _ = writeln!(x, "    <InitialUnknowns>");
    for (index, v) in outputs.filter(|(_, v)| v.initial == Some(Initial::Calculated)) {
        let _ = writeln!(x, r#"      <Unknown index="{index}"/> <!-- {} -->"#, v.name);
    }
    let _ = writeln!(x, "    </InitialUnknowns>");
    let _ = writeln!(x, "  </ModelStructure>");
    let _ = writeln!(x, "</fmiModelDescription>");
    x
}

/// `<UnitDefinitions>`: one `<Unit>` with its `<BaseUnit>` exponents per unit (the same
/// element in FMI 2.0 and 3.0).
/// The `dependencies` and `dependenciesKind` attribute values of an unknown that depends on
/// `inputs` (indices or value references), each of kind `dependent`.
pub(crate) fn dependency_lists<T: std::fmt::Display>(inputs: &[T]) -> (String, String) {
    let dependencies = inputs
        .iter()
        .map(T::to_string)
        .collect::<Vec<_>>()
        .join(" ");
    (dependencies, vec!["dependent"; inputs.len()].join(" "))
}

pub(crate) fn write_units(x: &mut String, units: &[Unit]) {
    let _ = writeln!(x, "  <UnitDefinitions>");
    for unit in units {
        let _ = writeln!(x, r#"    <Unit name="{}">"#, escape(unit.name));
        let mut base = String::new();
        for (attribute, exponent) in [
            ("kg", unit.kg),
            ("m", unit.m),
            ("s", unit.s),
            ("rad", unit.rad),
        ] {
            if exponent != 0 {
                let _ = write!(base, r#" {attribute}="{exponent}""#);
            }
        }
        let _ = writeln!(x, "      <BaseUnit{base}/>");
        let _ = writeln!(x, "    </Unit>");
    }
    let _ = writeln!(x, "  </UnitDefinitions>");
}

/// `<LogCategories>`: the shell's categories ([`LOG_CATEGORIES`]), each description passed
/// through `describe` (FMI 3.0 names its own status there).
pub(crate) fn write_log_categories(x: &mut String, describe: impl Fn(&str) -> String) {
    let _ = writeln!(x, "  <LogCategories>");
    for (name, description) in LOG_CATEGORIES {
        let _ = writeln!(
            x,
            r#"    <Category name="{name}" description="{}"/>"#,
            escape(&describe(description))
        );
    }
    let _ = writeln!(x, "  </LogCategories>");
}

/// `<DefaultExperiment>` with its start time, stop time (if any) and step size.
pub(crate) fn write_default_experiment(x: &mut String, experiment: &DefaultExperiment) {
    let stop = experiment
        .stop_time
        .map(|t| format!(r#" stopTime="{}""#, format_real(t)))
        .unwrap_or_default();
    let _ = writeln!(
        x,
        r#"  <DefaultExperiment startTime="{}"{stop} stepSize="{}"/>"#,
        format_real(experiment.start_time),
        format_real(experiment.step_size)
    );
}

/// The XML declaration and the `<fmiModelDescription` attributes every model shares, up to
/// `generationTool`: `fmiVersion`, `modelName`, the identity attribute `token` (FMI 2.0's
/// `guid`, FMI 3.0's `instantiationToken`: name and value), `description`, `version`,
/// `license` and `generationTool`.
pub(crate) fn write_header<M: Fmi2Model>(x: &mut String, fmi_version: &str, token: (&str, &str)) {
    let _ = writeln!(x, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(x, "<fmiModelDescription");
    let _ = writeln!(x, r#"  fmiVersion="{fmi_version}""#);
    let _ = writeln!(x, r#"  modelName="{}""#, M::MODEL_IDENTIFIER);
    let _ = writeln!(x, r#"  {}="{}""#, token.0, token.1);
    let _ = writeln!(x, r#"  description="{}""#, escape(M::DESCRIPTION));
    let _ = writeln!(x, r#"  version="{}""#, env!("CARGO_PKG_VERSION"));
    let _ = writeln!(x, r#"  license="{}""#, escape(env!("CARGO_PKG_LICENSE")));
    let _ = writeln!(
        x,
        r#"  generationTool="fopid-fmu {}""#,
        env!("CARGO_PKG_VERSION")
    );
}

/// A variable's `unit`, `min` and `max` attributes, those it has (FMI 2.0 writes them on the
/// type element, FMI 3.0 on the variable element).
pub(crate) fn write_unit_and_range<Id>(x: &mut String, v: &super::description::Variable<Id>) {
    if let Some(unit) = v.unit {
        let _ = write!(x, r#" unit="{}""#, escape(unit));
    }
    if let Some(min) = v.min {
        let _ = write!(x, r#" min="{min}""#);
    }
    if let Some(max) = v.max {
        let _ = write!(x, r#" max="{max}""#);
    }
}

/// A variable's `name`, `valueReference`, `description`, `causality`, `variability` and (if
/// it has one) `initial` attributes, the same in FMI 2.0 and 3.0.
pub(crate) fn write_identity<Id>(x: &mut String, v: &super::description::Variable<Id>) {
    let _ = write!(
        x,
        r#" name="{}" valueReference="{}" description="{}" causality="{}" variability="{}""#,
        escape(v.name),
        v.value_reference,
        escape(v.description),
        v.causality.as_str(),
        v.variability.as_str()
    );
    if let Some(initial) = v.initial {
        let _ = write!(x, r#" initial="{}""#, initial.as_str());
    }
}
