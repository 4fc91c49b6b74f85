//! The generic FMI 3.0 Co-Simulation shell: one model ([`Fmi3Model`], an FMI 2.0 model of
//! [`crate::fmi2`] with the value reference of `time`) becomes an FMU binary with
//! [`crate::export_fmi3!`]. Its one model today is the controller of `FopidController.fmu`
//! (FMI 3.0), exported by the `fopid-controller-fmi3` crate; the shell knows nothing of it.
//!
//! - [`types`]: the FMI 3.0 C types, written from the standard (no bindgen).
//! - [`model`]: the contract of a model with the shell.
//! - [`state`]: the Co-Simulation calling-sequence table.
//! - [`description`]: the FMI 3.0 `modelDescription.xml`, generated from the model's table
//!   like the FMI 2.0 one.
//! - [`instance`]: one instance of a model, without FFI; [`error`]: the errors of its calls.
//! - [`exports`]: the 75 `fmi3*` functions of `fmi3FunctionTypes.h` as the macro
//!   [`crate::export_fmi3!`], and the checked C arguments and logger they use.
pub mod description;
pub mod error;
#[allow(unsafe_code)] // the 75 C functions, the C logger callback
pub mod exports;
pub mod instance;
pub mod model;
pub mod state;
pub mod types;

pub use description::write_model_description;
pub use instance::{CoSimulationArgs, Fmi3Error, Instance, LogSink};
pub use model::Fmi3Model;
pub use state::{Fmi3State, Function};

/// Name of the independent variable (simulation time) every FMI 3.0 FMU has.
pub const TIME_NAME: &str = "time";

/// The FMI 3.0 platform tuple of the binary (FMI 3.0 §2.5.1.1): `binaries/x86_64-linux/`.
pub const PLATFORM_TUPLE: &str = "x86_64-linux";

/// Path of the binary of the model `model_identifier` inside an FMI 3.0 archive:
/// `binaries/x86_64-linux/<modelIdentifier>.so`.
pub fn binary_entry(model_identifier: &str) -> String {
    format!("binaries/{PLATFORM_TUPLE}/{model_identifier}.so")
}
