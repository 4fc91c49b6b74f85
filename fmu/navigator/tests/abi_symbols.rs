//! The built `libfopid_navigator_fmu.so` exports exactly the 34 FMI 2.0 common +
//! Co-Simulation functions and nothing else (checked with `nm -D --defined-only`, the tool a
//! user would use). Being an integration test of this crate also makes `cargo test` build the
//! cdylib.

use fopid_fmu::fmi2::types::FMI2_CS_FUNCTIONS;
use fopid_test_support::fmu::{assert_exports_exactly, cdylib_path};

#[test]
fn exports_exactly_the_34_fmi2_functions() {
    let library = cdylib_path("fopid_navigator_fmu", "fopid-navigator-fmu");
    assert_exports_exactly(&library, &FMI2_CS_FUNCTIONS);
}
