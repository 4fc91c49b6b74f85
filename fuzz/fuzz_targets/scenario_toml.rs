//! Fuzz target: scenario TOML (`Scenario::from_toml`, then `resolve`, which builds the two
//! controllers and the step count). Arbitrary text: a scenario or a `ScenarioError` naming
//! the origin — never a panic. Half of the inputs append the fuzz text to a built-in scenario,
//! so valid tables with odd values get exercised.
#![no_main]

use fopid_robot::scenario::{Scenario, all_builtins};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Some((&mode, rest)) = data.split_first() else { return };
    let fuzz = String::from_utf8_lossy(rest);
    let text = if mode & 1 == 1 {
        let builtins: Vec<_> = all_builtins().collect();
        let b = builtins[(mode as usize >> 1) % builtins.len()];
        format!("{}\n{}", b.toml, fuzz)
    } else {
        fuzz.into_owned()
    };
    match Scenario::from_toml(&text, "fuzz.toml") {
        Ok(s) => {
            if let Err(e) = s.resolve("fuzz.toml") {
                assert!(e.to_string().contains("fuzz.toml"), "{e}");
            }
        }
        Err(e) => assert!(e.to_string().contains("fuzz.toml"), "{e}"),
    }
});
