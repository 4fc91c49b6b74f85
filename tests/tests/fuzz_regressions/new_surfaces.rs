//! The regression inputs of the fuzz targets of the FMU models, the SSP reader and the gains
//! file, replayed through the targets' own property checks: the files under
//! `fuzz/fuzz_targets/common/` that the targets call are compiled here too, so the replay checks
//! exactly what the fuzzer checked (each module's docs state its property):
//!
//! * `robot_world_state`: the RobotWorld FMU state, plant and rapier-world snapshot decoders;
//! * `navigator_state`: the Navigator FMU state (scenario, inputs, replay log);
//! * `ssp_reader`: SSD text and SSP archives;
//! * `gains_file`: gains files, their controllers and the scenarios they are laid over.
//!
//! The call-sequence targets `robot_world_abi` and `navigator_abi` are not replayed here (their
//! inputs are `arbitrary`-encoded for a binary that exports the model's `fmi2*` symbols); the
//! FMUs' bad-input matrices (docs/robustness.md) cover that surface in the normal suite.
use std::collections::BTreeMap;
use std::fmt::Debug;

use super::inputs;

#[path = "../../../fuzz/fuzz_targets/common/gains_file.rs"]
mod gains_file;
#[path = "../../../fuzz/fuzz_targets/common/navigator_state.rs"]
mod navigator_state;
#[path = "../../../fuzz/fuzz_targets/common/ssp_reader.rs"]
mod ssp_reader;

use navigator_state::world_state;

/// Replays every input of `target` through `check`, and asserts that each outcome of
/// `expected` ended at least one input (so each branch of the property is exercised).
fn replay_expecting<O: Ord + Debug>(
    target: &str,
    check: impl Fn(&[u8]) -> O,
    expected: impl IntoIterator<Item = O>,
) {
    let seen = replay(target, check);
    for kind in expected {
        assert!(
            seen.contains_key(&kind),
            "no input ended {kind:?}: {seen:?}"
        );
    }
}

/// Replays every input of `target` through `check` and counts the outcomes.
fn replay<O: Ord + Debug>(target: &str, check: impl Fn(&[u8]) -> O) -> BTreeMap<O, usize> {
    let mut seen = BTreeMap::new();
    for (path, bytes) in inputs(target) {
        let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| check(&bytes)))
            .unwrap_or_else(|_| panic!("{}: the property failed (message above)", path.display()));
        *seen.entry(outcome).or_insert(0) += 1;
    }
    println!("{target}: {seen:?}");
    seen
}

#[test]
fn fmu_state_inputs() {
    // The seeds hold whole real states (decoded and stepped) and cut ones (refused), so both
    // branches of the property are exercised, for each model.
    type Check = fn(&[u8]) -> world_state::Outcome;
    for (target, check) in [
        ("robot_world_state", world_state::check as Check),
        ("navigator_state", navigator_state::check),
    ] {
        replay_expecting(
            target,
            check,
            [
                world_state::Outcome::Refused,
                world_state::Outcome::Accepted,
            ],
        );
    }
}

#[test]
fn ssp_reader_inputs() {
    use ssp_reader::Outcome::*;
    replay_expecting("ssp_reader", ssp_reader::check, [BadSsd, Ssd, BadArchive]);
}

#[test]
fn gains_file_inputs() {
    use gains_file::Outcome::*;
    replay_expecting("gains_file", gains_file::check, [Refused, Accepted]);
}
