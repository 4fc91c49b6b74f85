//! Generation of the FMU's `modelDescription.xml` (FMI 2.0 Co-Simulation) from the variable
//! table in [`crate::controller::variables`], the single source of truth.
//!
//! The checked-in `modelDescription/FopidController.xml` must equal [`model_description`]
//! (test `fmu/tests/model_description.rs`; `UPDATE_MODEL_DESCRIPTION=1` rewrites it).

use super::model::Model;
pub use crate::fmi2::description::format_real;
use crate::fmi2::xml::write_model_description;

/// The complete `modelDescription.xml` of `FopidController.fmu` (FMI 2.0, Co-Simulation),
/// written by the generic [`write_model_description`] from the controller's table.
///
/// Deterministic (no generation date), so the checked-in copy can be compared byte for byte.
pub fn model_description() -> String {
    write_model_description(&Model::new())
}

#[cfg(test)]
mod tests {
    use super::super::variables::{GUID, VARIABLES};
    use super::*;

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
