//! The binary of `FopidController.fmu`: the 34 `fmi2*` functions of the generic FMI 2.0 shell
//! ([`fopid_fmu::fmi2::exports`]) exported for the FOPID controller's model
//! ([`fopid_fmu::controller::model::Model`], paper eq. 22–23), and nothing else.
//!
//! Nothing may depend on this crate except tests and fuzzers: its `#[no_mangle]` symbols would
//! clash with another FMU's in the same link.
fopid_fmu::export_fmi2!(fopid_fmu::controller::model::Model);
