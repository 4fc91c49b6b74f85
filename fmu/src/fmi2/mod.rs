//! The generic FMI 2.0 Co-Simulation shell (the `fmi2*` C ABI) and its first model, the
//! controller of `FopidController.fmu` around the core ([`crate::core`], paper eq. 22–23).
//! The robot world and the navigator are further models of the same shell.
//!
//! - [`types`]: the FMI 2.0 C types, written from the standard (no bindgen).
//! - [`shell`]: the contract of one model with the generic shell ([`shell::Fmi2Model`]),
//!   the shell's errors and the FMU-state framing.
//! - [`description`]: the types of a variable table and the generic `modelDescription.xml`
//!   writer.
//! - [`state`]: the calling-sequence table (which call is legal in which state).
//! - [`model`]: the controller's model (parameters, inputs, controller, sample timing, its
//!   FMU-state snapshot), without FFI.
//! - [`instance`]: one instance of a model (name, logger, state, model, FMU states).
//! - [`exports`]: the 34 `fmi2*` functions generic over the model, and [`crate::export_fmi2!`],
//!   which exports them for one model from a cdylib (the controller's is
//!   `fmu/controller`, whose binary is `FopidController.so`).
//!
//! The shell knows nothing of fractional calculus or robots: the controller's [`model`] maps
//! its variables ([`crate::variables`]) onto [`crate::core::Parameters`] and calls
//! [`crate::core::Controller::evaluate`] (feedthrough) and
//! [`crate::core::Controller::commit`] (fmi2DoStep). There is no global mutable state: each
//! instance owns everything it uses, so instances may run in different threads.
pub mod description;
#[allow(unsafe_code)] // the 34 C functions
pub mod exports;
#[allow(unsafe_code)] // the master's logger callback, called through its C pointer
pub mod instance;
pub mod model;
pub mod shell;
pub mod state;
pub mod types;
