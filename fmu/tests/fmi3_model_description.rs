//! The checked-in `modelDescription/FopidController.fmi3.xml` is exactly what the variable
//! table generates for FMI 3.0 (one source of truth with the FMI 2.0 description). A
//! difference fails; regenerate the file with
//! `cargo run --release -p fopid-orchestrator --example write_model_descriptions`.

use fopid_fmu::controller::model::FMI3_TIME_VALUE_REFERENCE as TIME_VALUE_REFERENCE;
use fopid_fmu::model_description::fmi3_model_description as model_description;
use fopid_fmu::variables::{Causality, VARIABLES, VarType};
use fopid_test_support::fmu::{REGENERATE_MODEL_DESCRIPTIONS, assert_equals_checked_in};

#[test]
fn checked_in_fmi3_model_description_equals_the_generated_one() {
    assert_equals_checked_in(
        "modelDescription/FopidController.fmi3.xml",
        &model_description(),
        REGENERATE_MODEL_DESCRIPTIONS,
    );
}

/// The attribute `name` of an XML element's text, if present.
fn attribute(element: &str, name: &str) -> Option<String> {
    let key = format!(" {name}=\"");
    element.find(&key).map(|i| {
        let rest = &element[i + key.len()..];
        rest[..rest.find('"').unwrap()].to_string()
    })
}

/// Independent structural check of the XML text against the FMI 3.0 rules (§2.4.7, §2.4.8),
/// re-derived from the text itself and compared with the table row by row.
#[test]
fn generated_xml_follows_the_fmi3_rules_for_each_variable() {
    let xml = model_description();
    let body = &xml[xml.find("<ModelVariables>").unwrap()..xml.find("</ModelVariables>").unwrap()];
    let elements: Vec<&str> = body
        .lines()
        .map(str::trim)
        .filter(|l| l.starts_with('<') && !l.starts_with("<ModelVariables"))
        .collect();
    // The independent variable first, then the table in order.
    assert_eq!(elements.len(), VARIABLES.len() + 1);
    assert!(elements[0].starts_with("<Float64 name=\"time\""));
    assert_eq!(
        attribute(elements[0], "valueReference").unwrap(),
        TIME_VALUE_REFERENCE.to_string()
    );
    assert_eq!(
        attribute(elements[0], "causality").as_deref(),
        Some("independent")
    );
    // §2.4.7.4: the independent variable has no start value and no initial attribute.
    assert!(
        attribute(elements[0], "start").is_none() && attribute(elements[0], "initial").is_none()
    );
    for (element, v) in elements[1..].iter().zip(VARIABLES.iter()) {
        let expected_tag = match v.var_type {
            VarType::Real => "<Float64 ",
            VarType::Integer => "<Int32 ",
            VarType::Boolean => "<Boolean ",
            VarType::String => "<String ",
        };
        assert!(element.starts_with(expected_tag), "{element}");
        assert_eq!(attribute(element, "name").as_deref(), Some(v.name));
        assert_eq!(
            attribute(element, "valueReference").unwrap(),
            v.value_reference.to_string()
        );
        let has_start = attribute(element, "start").is_some();
        match v.causality {
            Causality::Input => assert!(has_start, "{element}"),
            Causality::Parameter => {
                assert!(has_start && attribute(element, "initial").as_deref() == Some("exact"))
            }
            Causality::Output => {
                assert!(
                    !has_start && attribute(element, "initial").as_deref() == Some("calculated")
                )
            }
        }
        if v.var_type == VarType::Integer {
            assert_eq!(
                attribute(element, "min").unwrap(),
                v.min.unwrap().to_string()
            );
        }
    }
    // <ModelStructure>: one <Output> and one <InitialUnknown> per output, by value reference;
    // the outputs depend on exactly the two inputs.
    let setpoint = VARIABLES.iter().find(|v| v.name == "setpoint").unwrap();
    let measurement = VARIABLES.iter().find(|v| v.name == "measurement").unwrap();
    let dependencies = format!(
        "dependencies=\"{} {}\" dependenciesKind=\"dependent dependent\"",
        setpoint.value_reference, measurement.value_reference
    );
    for v in VARIABLES
        .iter()
        .filter(|v| v.causality == Causality::Output)
    {
        let output = format!(
            "<Output valueReference=\"{}\" {dependencies}/>",
            v.value_reference
        );
        assert_eq!(xml.matches(&output).count(), 1, "{output}");
        let unknown = format!("<InitialUnknown valueReference=\"{}\"/>", v.value_reference);
        assert_eq!(xml.matches(&unknown).count(), 1, "{unknown}");
    }
}
