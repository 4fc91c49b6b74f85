//! The checked-in `modelDescription/FopidController.xml` is exactly what the variable table
//! generates (one source of truth). Regenerate with
//! `UPDATE_MODEL_DESCRIPTION=1 cargo test -p fopid-fmu --test model_description`.

use std::path::PathBuf;

use fopid_fmu::model_description::model_description;

fn checked_in_path() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join("modelDescription")
        .join("FopidController.xml")
}

#[test]
fn checked_in_model_description_equals_the_generated_one() {
    let generated = model_description();
    let path = checked_in_path();
    if std::env::var_os("UPDATE_MODEL_DESCRIPTION").is_some_and(|v| v == "1") {
        std::fs::write(&path, &generated).expect("write modelDescription/FopidController.xml");
    }
    let checked_in = std::fs::read_to_string(&path).unwrap_or_else(|e| {
        panic!(
            "cannot read {}: {e}\nregenerate it with: UPDATE_MODEL_DESCRIPTION=1 cargo test -p \
             fopid-fmu --test model_description",
            path.display()
        )
    });
    if checked_in != generated {
        let first_difference = checked_in
            .lines()
            .zip(generated.lines())
            .enumerate()
            .find(|(_, (a, b))| a != b)
            .map(|(i, (a, b))| format!("line {}:\n  checked in: {a}\n  generated:  {b}", i + 1))
            .unwrap_or_else(|| {
                format!(
                    "one is a prefix of the other ({} vs {} lines)",
                    checked_in.lines().count(),
                    generated.lines().count()
                )
            });
        panic!(
            "{} differs from the generated model description; first difference at {first_difference}\n\
             regenerate it with: UPDATE_MODEL_DESCRIPTION=1 cargo test -p fopid-fmu --test \
             model_description",
            path.display()
        );
    }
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
