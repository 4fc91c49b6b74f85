//! Generation of the FMU's `modelDescription.xml` (FMI 2.0 and FMI 3.0 Co-Simulation) from the
//! variable table in [`crate::controller::variables`], the single source of truth.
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

/// [`model_description`] with the start values `params` instead of the table's (an FMU
/// packaged with them, [`super::start_values`]).
pub fn model_description_with(params: &crate::core::Parameters) -> String {
    write_model_description(&Model::with_start_values(params.clone()))
}

/// [`fmi3_model_description`] with the start values `params` instead of the table's.
pub fn fmi3_model_description_with(params: &crate::core::Parameters) -> String {
    crate::fmi3::write_model_description(&Model::with_start_values(params.clone()))
}

/// The FMI 3.0 `modelDescription.xml` of `FopidController.fmu`, written by the generic
/// [`crate::fmi3::write_model_description`] from the same table.
pub fn fmi3_model_description() -> String {
    crate::fmi3::write_model_description(&Model::new())
}

/// Path of the FMI 3.0 binary inside its archive: `binaries/x86_64-linux/FopidController.so`.
pub fn fmi3_binary_entry() -> String {
    crate::fmi3::binary_entry(super::variables::MODEL_IDENTIFIER)
}

#[cfg(test)]
mod tests {
    use super::super::variables::{GUID, VARIABLES, Variable};
    use super::*;
    use crate::fmi3::description::{log_category_description, type_name};
    use crate::fmi3::model::check_time_value_reference;

    /// Assert that `xml` holds `needle(v)` exactly once for every variable of the table.
    fn assert_each_variable_once(xml: &str, needle: impl Fn(&Variable) -> String) {
        for v in &VARIABLES {
            assert_eq!(xml.matches(&needle(v)).count(), 1, "{}", v.name);
        }
    }

    #[test]
    fn every_variable_appears_once_with_its_value_reference() {
        let xml = model_description();
        assert_each_variable_once(&xml, |v| {
            format!(
                r#"name="{}" valueReference="{}""#,
                v.name, v.value_reference
            )
        });
        assert!(xml.contains(r#"stepSize="0.001""#));
        assert!(xml.contains(GUID));
    }

    #[test]
    fn every_variable_appears_once_with_its_fmi3_type_and_value_reference() {
        let xml = fmi3_model_description();
        assert_each_variable_once(&xml, |v| {
            let ty = type_name(v.var_type);
            format!(
                r#"<{ty} name="{}" valueReference="{}""#,
                v.name, v.value_reference
            )
        });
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
        assert_eq!(check_time_value_reference(&Model::new()), Ok(()));
    }

    #[test]
    fn log_category_descriptions_name_the_fmi3_status() {
        assert_eq!(
            log_category_description("Every call that returns fmi2Error"),
            "Every call that returns fmi3Error"
        );
    }
}
