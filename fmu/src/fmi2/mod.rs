//! The generic FMI 2.0 Co-Simulation shell (the `fmi2*` C ABI). Its models are the controller
//! of `FopidController.fmu` ([`crate::controller::model`]), the robot world and the navigator.
//!
//! - [`c_args`]: the checked C arguments (arrays, values, strings, FMU-state handles), shared
//!   with the FMI 3.0 shell.
//! - [`types`]: the FMI 2.0 C types, written from the standard (no bindgen).
//! - [`shell`]: the contract of one model with the generic shell ([`shell::Fmi2Model`]),
//!   the shell's errors and the FMU-state framing.
//! - [`description`]: the types of a variable table.
//! - [`xml`]: the generic `modelDescription.xml` writer.
//! - [`state`]: the calling-sequence table (which call is legal in which state).
//! - [`instance`]: one instance of a model (name, logger, state, model, FMU states).
//! - [`exports`]: the 34 `fmi2*` functions as the macro [`crate::export_fmi2!`], which
//!   exports them for one model from a cdylib (the controller's is `fmu/controller`, whose
//!   binary is `FopidController.so`), and the helpers their bodies call.
//!
//! The shell knows nothing of fractional calculus or robots: a model maps its variables onto
//! its own computation. There is no global mutable state: each instance owns everything it
//! uses, so instances may run in different threads.
#[allow(unsafe_code)] // raw C pointers into slices and strings
pub mod c_args;
pub mod description;
#[allow(unsafe_code)] // the 34 C functions and the instance lookup they share
pub mod exports;
#[allow(unsafe_code)] // the master's logger callback, called through its C pointer
pub mod instance;
pub mod shell;
pub mod state;
pub mod types;
pub mod xml;

pub use xml::write_model_description;
