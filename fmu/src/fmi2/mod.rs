//! The FMI 2.0 Co-Simulation shell of `FopidController.fmu`: the exported `fmi2*` C ABI
//! around the controller core ([`crate::core`], paper eq. 22–23).
//!
//! - [`types`]: the FMI 2.0 C types, written from the standard (no bindgen).
//! - [`state`]: the calling-sequence table (which call is legal in which state).
//! - [`model`]: parameters, inputs, controller, sample timing and FMU-state serialisation,
//!   without FFI.
//! - [`instance`]: one instance (name, logger, state, model, FMU states).
//! - [`exports`]: the 34 `#[no_mangle]` functions, and nothing else is exported.
//!
//! The shell knows nothing of fractional calculus: it maps variables
//! ([`crate::variables`]) onto [`crate::core::Parameters`] and calls
//! [`crate::core::Controller::evaluate`] (feedthrough) and
//! [`crate::core::Controller::commit`] (fmi2DoStep). There is no global mutable state: each
//! instance owns everything it uses, so instances may run in different threads.
#[allow(unsafe_code)] // the 34 exported C functions
pub mod exports;
#[allow(unsafe_code)] // the master's logger callback, called through its C pointer
pub mod instance;
pub mod model;
pub mod state;
pub mod types;
