//! The FOPID controller as an FMU (`FopidController.fmu`): its variable table, its model behind
//! the generic FMI 2.0 shell ([`crate::fmi2`]) and its `modelDescription.xml`. The controller
//! maths is [`crate::core`] (paper eq. 22–23); the shells know nothing of it.
//!
//! - [`variables`]: the table of FMU variables, the single source of truth for the shells and
//!   for `modelDescription.xml`.
//! - [`model`]: the controller's model (parameters, inputs, controller, sample timing, its
//!   FMU-state snapshot), without FFI.
//! - [`model_description`]: the FMI 2.0 and 3.0 `modelDescription.xml` generated from that
//!   table.
//! - [`start_values`]: other start values for one packaged FMU (`resources/start_values.txt`).
pub mod model;
pub mod model_description;
pub mod start_values;
pub mod variables;

#[cfg(test)]
mod fmi3_tests;
#[cfg(test)]
mod tests;
