//! Fuzz target: the gains-file reader (`GainsFile::from_toml`), the controller parameters of
//! its tables and the scenario it is laid over. The inputs and the property:
//! `common/gains_file.rs` (shared with the regression replay in `tests/tests/fuzz_regressions/`).
#![no_main]

use libfuzzer_sys::fuzz_target;

#[path = "common/gains_file.rs"]
mod gains_file;

fuzz_target!(|data: &[u8]| {
    gains_file::check(data);
});
