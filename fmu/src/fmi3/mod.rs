//! The FMI 3.0 Co-Simulation side of `FopidController.fmu`: everything except the exported C
//! functions, which live in the `fopid-controller-fmi3` crate (a separate cdylib, so this rlib
//! stays free of `unsafe` and of `#[no_mangle]` symbols).
//!
//! - [`types`]: the FMI 3.0 C types, written from the standard (no bindgen).
//! - [`state`]: the Co-Simulation calling-sequence table.
//! - [`description`]: the FMI 3.0 `modelDescription.xml`, generated from
//!   [`crate::controller::variables::VARIABLES`] like the FMI 2.0 one ([`model_description`]).
//! - [`instance`]: one instance over the FMI 2.0 FMU's [`crate::controller::model::Model`], so the
//!   two FMUs compute identical results.
pub mod description;
pub mod instance;
pub mod state;
pub mod types;

pub use description::{TIME_NAME, TIME_VALUE_REFERENCE, model_description};
pub use instance::{CoSimulationArgs, Fmi3Error, Instance, LogSink};
pub use state::{Fmi3State, Function};

/// The FMI 3.0 platform tuple of the binary (FMI 3.0 §2.5.1.1): `binaries/x86_64-linux/`.
pub const PLATFORM_TUPLE: &str = "x86_64-linux";

/// Path of the binary inside the FMI 3.0 archive: `binaries/x86_64-linux/FopidController.so`.
pub fn binary_entry() -> String {
    format!(
        "binaries/{PLATFORM_TUPLE}/{}.so",
        crate::controller::variables::MODEL_IDENTIFIER
    )
}
