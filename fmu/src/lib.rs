//! FOPID controller (paper eq. 22–23) and its FMI 2.0 Co-Simulation shell.
//!
//! - [`core`]: the controller maths, no FFI.
//! - `fmi2` (private): the exported `fmi2*` C ABI of `FopidController.fmu`.
pub mod core;
