//! Fuzz target: the Navigator FMU's state deserialisation (what fmi2DeSerializeFMUstate reads:
//! the scenario, the inputs and the replay log), from arbitrary bytes and from truncations and
//! bit flips of real states. The inputs and the property: `common/navigator_state.rs` (shared
//! with the regression replay in `tests/tests/fuzz_regressions/`).
#![no_main]

use libfuzzer_sys::fuzz_target;

#[path = "common/navigator_state.rs"]
mod navigator_state;

fuzz_target!(|data: &[u8]| {
    navigator_state::check(data);
});
