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
fn robot_world_state_inputs() {
    let seen = replay("robot_world_state", world_state::check);
    // The seeds hold whole real states (decoded and stepped) and cut ones (refused), so both
    // branches of the property are exercised.
    for kind in [
        world_state::Outcome::Refused,
        world_state::Outcome::Accepted,
    ] {
        assert!(
            seen.contains_key(&kind),
            "no input ended {kind:?}: {seen:?}"
        );
    }
}

#[test]
fn navigator_state_inputs() {
    let seen = replay("navigator_state", navigator_state::check);
    for kind in [
        world_state::Outcome::Refused,
        world_state::Outcome::Accepted,
    ] {
        assert!(
            seen.contains_key(&kind),
            "no input ended {kind:?}: {seen:?}"
        );
    }
}

#[test]
fn ssp_reader_inputs() {
    let seen = replay("ssp_reader", ssp_reader::check);
    use ssp_reader::Outcome::*;
    for kind in [BadSsd, Ssd, BadArchive] {
        assert!(
            seen.contains_key(&kind),
            "no input ended {kind:?}: {seen:?}"
        );
    }
}

#[test]
fn gains_file_inputs() {
    let seen = replay("gains_file", gains_file::check);
    use gains_file::Outcome::*;
    for kind in [Refused, Accepted] {
        assert!(
            seen.contains_key(&kind),
            "no input ended {kind:?}: {seen:?}"
        );
    }
}
