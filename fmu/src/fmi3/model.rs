//! The contract between the generic FMI 3.0 Co-Simulation shell and one model.
//!
//! A model of the FMI 3.0 shell is a model of the FMI 2.0 shell ([`Fmi2Model`]): its variable
//! table, its computation and its FMU-state body are shared, so an FMU built for both standards
//! computes the same numbers to the bit. The shell maps FMI 3.0's differences onto it:
//! the instantiation token is the model's GUID, `<Float64>`/`<Int32>`/`<Boolean>` are the
//! table's Real/Integer/Boolean rows, the Co-Simulation states map onto the FMI 2.0 ones
//! ([`super::state::Fmi3State::to_payload`]), and the independent variable `time`, which the
//! FMI 2.0 table does not have, gets the value reference the model names here.

use crate::fmi2::shell::{Fmi2Model, file_uri};

/// One model behind the generic FMI 3.0 Co-Simulation shell ([`crate::export_fmi3!`]).
pub trait Fmi3Model: Fmi2Model {
    /// Value reference of the independent variable [`super::TIME_NAME`] (FMI 3.0 §2.4.7.4
    /// requires exactly one `causality="independent"` variable). It must be outside the
    /// model's table (checked by [`check_time_value_reference`]).
    const TIME_VALUE_REFERENCE: u32;
}

/// Whether [`Fmi3Model::TIME_VALUE_REFERENCE`] and the name [`super::TIME_NAME`] are free in the
/// model's table: the error names the row that takes them.
pub fn check_time_value_reference<M: Fmi3Model>(model: &M) -> Result<(), String> {
    match model
        .variables()
        .iter()
        .find(|v| v.value_reference == M::TIME_VALUE_REFERENCE || v.name == super::TIME_NAME)
    {
        Some(v) => Err(format!(
            "{} has variable {} with value reference {}, which the independent variable {} \
             (value reference {}) needs",
            M::MODEL_IDENTIFIER,
            v.name,
            v.value_reference,
            super::TIME_NAME,
            M::TIME_VALUE_REFERENCE
        )),
        None => Ok(()),
    }
}

/// The `file://` URI of an FMI 3.0 `resourcePath` (an absolute directory path), as the FMI 2.0
/// model's [`Fmi2Model::instantiate`] takes it: every byte outside RFC 3986's unreserved set
/// and `/` is percent-encoded.
pub fn resource_uri(resource_path: &str) -> String {
    file_uri(resource_path.as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// RFC 8089 §2 / RFC 3986 §2.1: a space is `%20`, a percent sign `%25`, UTF-8 bytes are
    /// encoded one by one (`é` = C3 A9).
    #[test]
    fn resource_paths_become_percent_encoded_file_uris() {
        assert_eq!(
            resource_uri("/tmp/a b/%/é/"),
            "file:///tmp/a%20b/%25/%C3%A9/"
        );
        assert_eq!(resource_uri("/x-y_z.~/"), "file:///x-y_z.~/");
    }
}
