//! The FMI logger the ABI fuzz targets hand their FMUs (C-variadic, hence `c_variadic` in
//! the targets): checks that every string it gets is readable.
use fopid_fmu::fmi2::types::*;

/// The FMI logger: checks the status and that every string is readable.
pub unsafe extern "C" fn logger(
    _env: fmi2ComponentEnvironment,
    name: fmi2String,
    status: fmi2Status,
    category: fmi2String,
    message: fmi2String,
    _args: ...
) {
    assert!(
        (fmi2OK..=fmi2Fatal).contains(&status),
        "logger status {status}"
    );
    for s in [name, category, message] {
        if !s.is_null() {
            // SAFETY: the FMU passes NUL-terminated strings (checked by reading them here;
            // ASan reports any overrun).
            let _ = unsafe { std::ffi::CStr::from_ptr(s) }.to_bytes().len();
        }
    }
    assert!(!message.is_null(), "NULL log message");
}
