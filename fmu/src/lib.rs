//! FOPID controller (paper eq. 22–23) and its FMI 2.0 and 3.0 Co-Simulation shells.
//!
//! - [`core`]: the controller maths, no FFI.
//! - [`controller`]: the controller as an FMU: its variable table (the single source of truth
//!   for the shells and for `modelDescription.xml`), its model and its description.
//! - [`fmi2`]: the generic FMI 2.0 shell (`fmi2*` C ABI, exported per model by
//!   [`export_fmi2!`]). The binary `FopidController.so` is built by the `fopid-controller-fmu`
//!   crate (`fmu/controller`).
//! - [`fmi3`]: the generic FMI 3.0 shell (`fmi3*` C ABI, exported per model by
//!   [`export_fmi3!`]). The binary of the FMI 3.0 `FopidController.fmu` is built by the
//!   `fopid-controller-fmi3` crate (`fmu/fmi3-controller`).
//! - [`fmu_states`]: the FMU states an instance of either shell hands out.
#![deny(unsafe_code)] // only the FMI shells' `exports`, `instance` and `c_args` modules allow it
pub mod controller;
pub mod core;
pub mod fmi2;
pub mod fmi3;
pub mod fmu_states;

pub use controller::{model_description, variables};
