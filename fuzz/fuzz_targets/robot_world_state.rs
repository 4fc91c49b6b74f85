//! Fuzz target: the RobotWorld FMU's state deserialisation (what fmi2DeSerializeFMUstate
//! reads), at the FMU-state, plant and rapier-world layers, from arbitrary bytes and from
//! truncations and bit flips of real states. The inputs and the property: `common/world_state.rs`
//! (shared with the regression replay in `tests/tests/fuzz_regressions/`).
#![no_main]

use libfuzzer_sys::fuzz_target;

#[path = "common/world_state.rs"]
mod world_state;

fuzz_target!(|data: &[u8]| {
    world_state::check(data);
});
