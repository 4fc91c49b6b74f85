//! The binary of `FopidController.fmu` (FMI 3.0): the 75 `fmi3*` functions of the generic
//! FMI 3.0 shell ([`fopid_fmu::fmi3::exports`]) exported for the FOPID controller's model
//! ([`fopid_fmu::controller::model::Model`], paper eq. 22–23), and nothing else. Both FMUs of
//! the controller run the same model, so they compute the same numbers to the bit.
//!
//! Nothing may depend on this crate except tests and fuzzers: its `#[no_mangle]` symbols would
//! clash with another FMU's in the same link.
fopid_fmu::export_fmi3!(fopid_fmu::controller::model::Model);
