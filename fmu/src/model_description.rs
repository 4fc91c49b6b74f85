//! Generation of the FMU's `modelDescription.xml` (FMI 2.0 Co-Simulation) from the variable
//! table in [`crate::variables`], the single source of truth.
//!
//! The checked-in `modelDescription/FopidController.xml` must equal [`model_description`]
//! (test `fmu/tests/model_description.rs`; `UPDATE_MODEL_DESCRIPTION=1` rewrites it).

use std::fmt::Write as _;

use crate::core::Parameters;
use crate::variables::{
    self, Causality, GUID, Initial, LOG_CATEGORIES, MODEL_IDENTIFIER, UNITS, VARIABLES, Value,
};

/// Escape a string for an XML attribute value (`& < > " '` and control characters).
fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c if (c as u32) < 0x20 => {
                let _ = write!(out, "&#{};", c as u32);
            }
            c => out.push(c),
        }
    }
    out
}

/// An `xs:double` literal that reads back to exactly `x` (shortest round-trip form; exponent
/// notation for very large or small magnitudes).
pub fn format_real(x: f64) -> String {
    let a = x.abs();
    if a != 0.0 && !(1e-5..1e15).contains(&a) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

fn format_value(value: Value) -> String {
    match value {
        Value::Real(x) => format_real(x),
        Value::Integer(n) => n.to_string(),
        Value::Boolean(b) => b.to_string(),
    }
}

/// The complete `modelDescription.xml` of `FopidController.fmu` (FMI 2.0, Co-Simulation).
///
/// Deterministic (no generation date), so the checked-in copy can be compared byte for byte.
pub fn model_description() -> String {
    let defaults = Parameters::default();
    let mut x = String::new();
    // `write!` into a String cannot fail; the results are ignored on purpose.
    let _ = writeln!(x, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(x, "<fmiModelDescription");
    let _ = writeln!(x, r#"  fmiVersion="2.0""#);
    let _ = writeln!(x, r#"  modelName="{MODEL_IDENTIFIER}""#);
    let _ = writeln!(x, r#"  guid="{GUID}""#);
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
    let _ = writeln!(x, r#"  variableNamingConvention="flat""#);
    let _ = writeln!(x, r#"  numberOfEventIndicators="0">"#);

    let _ = writeln!(x, "  <CoSimulation");
    let _ = writeln!(x, r#"    modelIdentifier="{MODEL_IDENTIFIER}""#);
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
            escape(description)
        );
    }
    let _ = writeln!(x, "  </LogCategories>");

    let _ = writeln!(
        x,
        r#"  <DefaultExperiment startTime="0" stepSize="{}"/>"#,
        format_real(defaults.ts)
    );

    let _ = writeln!(x, "  <ModelVariables>");
    for (i, v) in VARIABLES.iter().enumerate() {
        let _ = writeln!(x, "    <!-- index {} -->", i + 1);
        let _ = write!(
            x,
            r#"    <ScalarVariable name="{}" valueReference="{}" description="{}" causality="{}" variability="{}""#,
            escape(v.name),
            v.value_reference,
            escape(v.description),
            v.causality.as_str(),
            v.variability.as_str()
        );
        if let Some(initial) = v.initial {
            let _ = write!(x, r#" initial="{}""#, initial.as_str());
        }
        let _ = writeln!(x, ">");
        let _ = write!(x, "      <{}", v.var_type.as_str());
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
        let _ = writeln!(x, "    </ScalarVariable>");
    }
    let _ = writeln!(x, "  </ModelVariables>");

    // Outputs depend directly on both inputs at the current sample (feedthrough). Their
    // initial values depend on all knowns (inputs and parameters): no `dependencies` list.
    let inputs: Vec<usize> = VARIABLES
        .iter()
        .filter(|v| v.causality == Causality::Input)
        .map(|v| variables::index_of(v.id))
        .collect();
    let dependencies = inputs
        .iter()
        .map(usize::to_string)
        .collect::<Vec<_>>()
        .join(" ");
    let kinds = vec!["dependent"; inputs.len()].join(" ");
    let outputs = VARIABLES
        .iter()
        .filter(|v| v.causality == Causality::Output)
        .map(|v| (variables::index_of(v.id), v));
    let _ = writeln!(x, "  <ModelStructure>");
    let _ = writeln!(x, "    <Outputs>");
    for (index, v) in outputs.clone() {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reals_round_trip_through_their_text() {
        for x in [0.0, 1e-3, -1e12, 1e12, 2.5, 1e-300, 123456.789, -0.0] {
            let text = format_real(x);
            assert_eq!(text.parse::<f64>().unwrap(), x, "{text}");
        }
    }

    #[test]
    fn escaping_covers_markup_characters() {
        assert_eq!(
            escape(r#"a<b & "c">'"#),
            "a&lt;b &amp; &quot;c&quot;&gt;&apos;"
        );
    }

    #[test]
    fn every_variable_appears_once_with_its_value_reference() {
        let xml = model_description();
        for v in &VARIABLES {
            let needle = format!(
                r#"name="{}" valueReference="{}""#,
                v.name, v.value_reference
            );
            assert_eq!(xml.matches(&needle).count(), 1, "{}", v.name);
        }
        assert!(xml.contains(r#"stepSize="0.001""#));
        assert!(xml.contains(GUID));
    }
}
