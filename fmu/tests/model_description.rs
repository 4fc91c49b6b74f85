//! The checked-in `modelDescription/FopidController.xml` is exactly what the variable table
//! generates (one source of truth). A difference fails; regenerate the file with
//! `cargo run --release -p fopid-orchestrator --example write_model_descriptions`.

use fopid_fmu::model_description::model_description;
use fopid_test_support::fmu::{REGENERATE_MODEL_DESCRIPTIONS, assert_equals_checked_in};

#[test]
fn checked_in_model_description_equals_the_generated_one() {
    assert_equals_checked_in(
        "modelDescription/FopidController.xml",
        &model_description(),
        REGENERATE_MODEL_DESCRIPTIONS,
    );
}

/// Independent structural check of the XML text (not of the generator's own code paths): the
/// FMI 2.0 rules fmpy and the standard check, re-derived from the text itself.
#[test]
fn generated_xml_follows_the_fmi2_rules_for_each_variable() {
    let xml = model_description();
    // Each ScalarVariable opening tag with its attributes, in order.
    let variables: Vec<&str> = xml
        .match_indices("<ScalarVariable ")
        .map(|(i, _)| {
            let end = xml[i..].find("</ScalarVariable>").unwrap() + i;
            &xml[i..end]
        })
        .collect();
    assert_eq!(variables.len(), fopid_fmu::variables::VARIABLES.len());
    let attribute = |text: &str, name: &str| -> Option<String> {
        let key = format!(" {name}=\"");
        text.find(&key).map(|i| {
            let rest = &text[i + key.len()..];
            rest[..rest.find('"').unwrap()].to_string()
        })
    };
    let mut outputs = Vec::new();
    for (i, v) in variables.iter().enumerate() {
        let name = attribute(v, "name").unwrap();
        let causality = attribute(v, "causality").unwrap();
        let initial = attribute(v, "initial");
        let has_start = v.contains(" start=\"");
        match causality.as_str() {
            // FMI 2.0 §2.2.7: inputs and exact parameters need a start value ...
            "input" => assert!(has_start && initial.is_none(), "{name}"),
            "parameter" => assert!(has_start && initial.as_deref() == Some("exact"), "{name}"),
            // ... calculated outputs must not have one.
            "output" => {
                assert!(
                    !has_start && initial.as_deref() == Some("calculated"),
                    "{name}"
                );
                outputs.push(i + 1);
            }
            other => panic!("{name}: unexpected causality {other}"),
        }
        if !v.contains("<Real") {
            assert_ne!(
                attribute(v, "variability").as_deref(),
                Some("continuous"),
                "{name}"
            );
        }
    }
    // ModelStructure: every output once in Outputs and once in InitialUnknowns.
    for index in outputs {
        let needle = format!("<Unknown index=\"{index}\"");
        assert_eq!(xml.matches(&needle).count(), 2, "output index {index}");
    }
}
