//! The built `libfopid_controller_fmu.so` exports exactly the 34 FMI 2.0 common + Co-Simulation
//! functions and links only the C runtime, so any FMI 2.0 master on Linux can load it without
//! further libraries. Checked with the system tools a user would use: `nm -D --defined-only`
//! and `ldd`.

mod common;

use fopid_fmu::fmi2::types::FMI2_CS_FUNCTIONS;
use fopid_test_support::fmu::assert_loadable_by_any_master;

#[test]
fn exports_exactly_the_34_fmi2_functions_and_links_only_the_c_runtime() {
    assert_loadable_by_any_master(&common::library_path(), &FMI2_CS_FUNCTIONS);
}

#[test]
fn types_platform_and_version_are_the_standards_strings() {
    let api = common::api();
    // SAFETY: both return static NUL-terminated strings.
    unsafe {
        assert_eq!(
            std::ffi::CStr::from_ptr((api.get_types_platform)()),
            c"default"
        );
        assert_eq!(std::ffi::CStr::from_ptr((api.get_version)()), c"2.0");
    }
}
