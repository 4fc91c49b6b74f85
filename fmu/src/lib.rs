//! FOPID controller (paper eq. 22–23) and its FMI 2.0 Co-Simulation shell.
//!
//! - [`core`]: the controller maths, no FFI.
//! - [`variables`]: the table of FMU variables, the single source of truth for the shell and
//!   for `modelDescription.xml`.
//! - [`model_description`]: generates `modelDescription.xml` from that table.
//! - [`fmi2`]: the generic FMI 2.0 shell (`fmi2*` C ABI, exported per model by
//!   [`export_fmi2!`]) and the controller's model. The binary `FopidController.so` is built by
//!   the `fopid-controller-fmu` crate (`fmu/controller`).
#![deny(unsafe_code)] // only the FMI shell's `exports` and `instance` modules allow it
pub mod core;
pub mod fmi2;
pub mod fmi3;
pub mod model_description;
pub mod variables;
