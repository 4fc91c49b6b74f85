//! Fuzz target: the importer's lenient modelDescription.xml parser
//! (`ModelDescription::parse`). Arbitrary text: a parsed description or an `ImportError`
//! whose message is non-empty — never a panic. Half of the inputs splice the fuzz text into
//! the real FopidController description so attribute values and nesting get exercised.
#![no_main]

use std::path::Path;

use fopid_importer::ModelDescription;
use libfuzzer_sys::fuzz_target;

const REAL: &str = include_str!("../../modelDescription/FopidController.xml");

fuzz_target!(|data: &[u8]| {
    let Some((&mode, rest)) = data.split_first() else { return };
    let fuzz = String::from_utf8_lossy(rest);
    let text = if mode & 1 == 1 {
        let at = (mode as usize >> 1) * REAL.len() / 128;
        let at = (0..=at.min(REAL.len())).rev().find(|&i| REAL.is_char_boundary(i)).unwrap_or(0);
        format!("{}{}{}", &REAL[..at], fuzz, &REAL[at..])
    } else {
        fuzz.into_owned()
    };
    match ModelDescription::parse(&text, Path::new("fuzz/modelDescription.xml")) {
        Ok(md) => {
            for v in &md.model_variables {
                let _ = md.variable(&v.name);
            }
        }
        Err(e) => assert!(!e.to_string().is_empty()),
    }
});
