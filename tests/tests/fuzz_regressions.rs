//! Fuzz regression inputs (issue 7, docs/robustness.md "Fuzzing"), replayed in the normal test
//! suite: every file under `fuzz/regressions/<target>/` goes through the same entry point as
//! the cargo-fuzz target `<target>` (see `fuzz/fuzz_targets/`), with the target's assertions:
//!
//! * `fmu_state`: `deserialize_state` returns an error with a message, or a state that
//!   serialises back to bytes that parse to the same state (round trip) and can be stepped;
//! * `model_description`: `ModelDescription::parse` returns a description or an error with a
//!   message, never panics;
//! * `scenario_toml`: `Scenario::from_toml` + `resolve` return a scenario or an error naming
//!   the origin;
//! * `fmu_archive`: `Fmu::open_with` returns an error or an FMU, and nothing is written outside
//!   its private unpack directory.
//!
//! The files are inputs the fuzzers found interesting (crashes they found, once fixed, and
//! minimised corpus entries), so the properties stay checked without nightly or libFuzzer.

use std::path::{Path, PathBuf};

use fopid_fmu::fmi2::model::{deserialize_state, serialize_state};
use fopid_fmu::fmi2::state::ModelState;
use fopid_orchestrator::importer::{Fmu, ModelDescription, OpenOptions};
use fopid_orchestrator::scenario::Scenario;

fn inputs(target: &str) -> Vec<(PathBuf, Vec<u8>)> {
    let dir = fopid_tests::workspace_root()
        .join("fuzz/regressions")
        .join(target);
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file())
        .collect();
    files.sort();
    assert!(
        !files.is_empty(),
        "no regression inputs in {}",
        dir.display()
    );
    files
        .into_iter()
        .map(|p| {
            let bytes = std::fs::read(&p).unwrap();
            (p, bytes)
        })
        .collect()
}

#[test]
fn fmu_state_inputs() {
    for (path, bytes) in inputs("fmu_state") {
        // The fuzz target's first byte selects how the rest is used; the plain mode (even
        // first byte) hands the rest to the parser as is. Replay both the raw file and that.
        for data in [&bytes[..], bytes.get(1..).unwrap_or(&[])] {
            match deserialize_state(data) {
                Err(e) => assert!(!e.to_string().is_empty(), "{}", path.display()),
                Ok((state, mut model)) => {
                    let again = serialize_state(state, &model).expect("serialises again");
                    let (state2, model2) = deserialize_state(&again).expect("round trip parses");
                    assert_eq!(state2, state, "{}", path.display());
                    assert_eq!(
                        serialize_state(state2, &model2).unwrap(),
                        again,
                        "{}: round trip not stable",
                        path.display()
                    );
                    if state == ModelState::StepComplete {
                        let t = model.time();
                        let _ = model.do_step(t, 0.003);
                    }
                }
            }
        }
    }
}

#[test]
fn model_description_inputs() {
    for (path, bytes) in inputs("model_description") {
        let text = String::from_utf8_lossy(&bytes);
        if let Err(e) = ModelDescription::parse(&text, Path::new("regression.xml")) {
            assert!(!e.to_string().is_empty(), "{}", path.display());
        }
    }
}

#[test]
fn scenario_toml_inputs() {
    for (path, bytes) in inputs("scenario_toml") {
        let text = String::from_utf8_lossy(&bytes);
        match Scenario::from_toml(&text, "regression.toml") {
            Ok(s) => {
                if let Err(e) = s.resolve("regression.toml") {
                    assert!(
                        e.to_string().contains("regression.toml"),
                        "{}: {e}",
                        path.display()
                    );
                }
            }
            Err(e) => assert!(
                e.to_string().contains("regression.toml"),
                "{}: {e}",
                path.display()
            ),
        }
    }
}

#[test]
fn fmu_archive_inputs() {
    for (path, file) in inputs("fmu_archive") {
        // Raw file, and the rest after the fuzz target's mode byte (its plain-archive mode).
        for bytes in [&file[..], file.get(1..).unwrap_or(&[])] {
            open_archive(&path, bytes);
        }
    }
}

fn open_archive(path: &Path, bytes: &[u8]) {
    {
        let work = tempfile::tempdir().unwrap();
        let archive = work.path().join("fuzz.fmu");
        std::fs::write(&archive, bytes).unwrap();
        let unpack = work.path().join("unpack");
        std::fs::create_dir(&unpack).unwrap();
        let options = OpenOptions {
            unpack_parent: Some(unpack),
            max_unpacked_size: 1 << 20,
            max_entries: 64,
        };
        if let Err(e) = Fmu::open_with(&archive, &options) {
            assert!(!e.to_string().is_empty(), "{}", path.display());
        }
        let mut names: Vec<_> = std::fs::read_dir(work.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        names.sort();
        assert_eq!(
            names,
            ["fuzz.fmu", "unpack"],
            "{}: an entry escaped",
            path.display()
        );
    }
}
