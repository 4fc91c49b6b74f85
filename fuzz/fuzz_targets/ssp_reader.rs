//! Fuzz target: the SSD reader and the SSP archive reader of `fopid-ssp` (SSD text, and zip
//! archives built from fuzzed entries). The inputs and the property: `common/ssp_reader.rs`
//! (shared with the regression replay in `tests/tests/fuzz_regressions/`).
#![no_main]

use libfuzzer_sys::fuzz_target;

#[path = "common/ssp_reader.rs"]
mod ssp_reader;

fuzz_target!(|data: &[u8]| {
    ssp_reader::check(data);
});
