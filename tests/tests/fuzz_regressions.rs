//! Fuzz regression inputs (docs/robustness.md "Fuzzing"), replayed in the normal test
//! suite: every file under `fuzz/regressions/<target>/` goes through the same entry point as
//! the cargo-fuzz target `<target>` (see `fuzz/fuzz_targets/`), with the target's assertions:
//!
//! * `fmu_state`: `deserialize_state` returns the documented `ShellError::BadFmuState`
//!   ("FMU state rejected: …", what fmi2DeSerializeFMUstate logs with fmi2Error), or a state
//!   that serialises back to bytes that parse to the same state (round trip) and can be
//!   stepped;
//! * `model_description`: `ModelDescription::parse` returns a description or one of its two
//!   documented errors, `ImportError::Xml` (file, line and column inside the text) or
//!   `ImportError::InvalidModelDescription` (file and element), never panics;
//! * `scenario_toml`: `Scenario::from_toml` + `resolve` return a scenario or an error naming
//!   the origin;
//! * `fmu_archive`: `Fmu::open_with` returns an FMU or an `ImportError` of the kind the input
//!   calls for (not a zip, unsafe entry, too large, malformed or incomplete FMU), naming the
//!   archive or the file inside it that is at fault, and nothing is written outside its
//!   private unpack directory.
//!
//! The targets of the FMU models' states, the SSP reader and the gains file are replayed in
//! `fuzz_regressions/new_surfaces.rs` through the targets' own property checks.
//!
//! The files are inputs the fuzzers found interesting (crashes they found, once fixed, and
//! minimised corpus entries), so the properties stay checked without nightly or libFuzzer.

use std::path::{Path, PathBuf};

use fopid_fmu::controller::model::{ShellError, deserialize_state, serialize_state};
use fopid_fmu::fmi2::state::ModelState;
use fopid_importer::{Fmu, ImportError, ModelDescription, OpenOptions};
use fopid_robot::scenario::Scenario;

#[path = "fuzz_regressions/new_surfaces.rs"]
mod new_surfaces;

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
    let (mut rejected, mut accepted) = (0, 0);
    for (path, bytes) in inputs("fmu_state") {
        // The fuzz target's first byte selects how the rest is used; the plain mode (even
        // first byte) hands the rest to the parser as is. Replay both the raw file and that.
        for data in [&bytes[..], bytes.get(1..).unwrap_or(&[])] {
            match deserialize_state(data) {
                Err(e @ ShellError::BadFmuState(_)) => {
                    rejected += 1;
                    let text = e.to_string();
                    assert!(
                        text.starts_with("FMU state rejected: ") && text.len() > 20,
                        "{}: {text}",
                        path.display()
                    );
                }
                Err(e) => panic!(
                    "{}: not the documented BadFmuState error: {e:?}",
                    path.display()
                ),
                Ok((state, mut model)) => {
                    accepted += 1;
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
                        // A step from the restored time either runs or is refused for its
                        // arguments (e.g. past a stop time the state carries).
                        let t = model.time();
                        match model.do_step(t, 0.003) {
                            Ok(()) | Err(ShellError::BadArgument(_)) => {}
                            Err(e) => panic!("{}: do_step: {e:?}", path.display()),
                        }
                    }
                }
            }
        }
    }
    // Every stored input is refused today (the corpus picks are cut or corrupted states); the
    // accepted branch is exercised by the bit-flip test of fopid_fmu::controller::model.
    println!("{rejected} rejected, {accepted} accepted");
    assert!(rejected > 0, "no input exercised the error checks");
}

#[test]
fn model_description_inputs() {
    let mut errors = 0;
    for (path, bytes) in inputs("model_description") {
        let text = String::from_utf8_lossy(&bytes);
        let file = Path::new("regression.xml");
        let Err(e) = ModelDescription::parse(&text, file) else {
            continue;
        };
        match &e {
            ImportError::Xml {
                path: p,
                line,
                column,
                offset,
                message,
            } => {
                // The position is inside the text (or just past its end, for a truncated
                // document), counted from 1.
                let lines = text.matches('\n').count() + 1;
                assert!(
                    p == file
                        && (1..=lines).contains(line)
                        && *column >= 1
                        && *offset as usize <= text.len()
                        && !message.is_empty(),
                    "{}: {e}",
                    path.display()
                );
            }
            ImportError::InvalidModelDescription {
                path: p,
                context,
                message,
            } => assert!(
                p == file && !context.is_empty() && !message.is_empty(),
                "{}: {e}",
                path.display()
            ),
            other => panic!(
                "{}: not a documented model-description error: {other:?}",
                path.display()
            ),
        }
        assert!(e.to_string().starts_with("regression.xml"), "{e}");
        errors += 1;
    }
    assert!(errors > 0, "no input exercised the error checks");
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
    let mut seen = std::collections::BTreeSet::new();
    for (path, file) in inputs("fmu_archive") {
        // Raw file, and the rest after the fuzz target's mode byte (its plain-archive mode).
        for bytes in [&file[..], file.get(1..).unwrap_or(&[])] {
            seen.insert(open_archive(&path, bytes));
        }
    }
    // The hand-made seeds reach the three stages of refusal, so the checks above are exercised:
    // not a zip (seed-truncated.fmu), an entry escaping the directory (seed-zip-slip.fmu,
    // seed-absolute.fmu) and a well-formed FMU whose binary is not an ELF file
    // (seed-garbage-md.fmu, refused by dlopen).
    println!("outcomes: {seen:?}");
    for kind in ["Zip", "UnsafeEntry", "Load"] {
        assert!(seen.contains(kind), "no input ended in {kind}: {seen:?}");
    }
}

/// Opens the bytes as an `.fmu` and returns the outcome's kind (the error variant, or "FMU").
fn open_archive(path: &Path, bytes: &[u8]) -> &'static str {
    {
        let work = tempfile::tempdir().unwrap();
        let archive = work.path().join("fuzz.fmu");
        std::fs::write(&archive, bytes).unwrap();
        let unpack = work.path().join("unpack");
        std::fs::create_dir(&unpack).unwrap();
        let options = OpenOptions {
            unpack_parent: Some(unpack.clone()),
            max_unpacked_size: 1 << 20,
            max_entries: 64,
            max_ratio: 100,
        };
        let kind = match Fmu::open_with(&archive, &options) {
            Ok(_) => "FMU",
            Err(e) => names_its_cause(&e, &archive, &unpack)
                .unwrap_or_else(|why| panic!("{}: {why}: {e:?}", path.display())),
        };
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
        kind
    }
}

/// Whether `e` is one of the documented outcomes of opening a bad `.fmu` (docs/robustness.md,
/// "Bad-input matrix", importer rows) and names what is at fault: the archive itself for the
/// archive-level refusals, a file under the private unpack directory for everything found
/// after unpacking. Returns the kind of error, or why it is not acceptable.
fn names_its_cause(e: &ImportError, archive: &Path, unpack: &Path) -> Result<&'static str, String> {
    let unpack = unpack.canonicalize().unwrap();
    let inside = |kind: &'static str, p: &Path| {
        if p.starts_with(&unpack) {
            Ok(kind)
        } else {
            Err(format!("{} is not under the unpack directory", p.display()))
        }
    };
    let of_archive = |kind: &'static str, p: &Path, ok: bool, detail: String| {
        if p != archive {
            Err(format!("names {} instead of the archive", p.display()))
        } else if !ok {
            Err(detail)
        } else {
            Ok(kind)
        }
    };
    match e {
        ImportError::Zip { path, .. } => of_archive("Zip", path, true, String::new()),
        ImportError::UnsafeEntry {
            archive: a, entry, ..
        } => of_archive("UnsafeEntry", a, !entry.is_empty(), "no entry named".into()),
        ImportError::TooLarge {
            archive: a,
            total,
            limit,
            ..
        } => of_archive(
            "TooLarge",
            a,
            *limit == 1 << 20 && total >= limit,
            format!("{total} bytes against the limit {limit}"),
        ),
        ImportError::CompressionRatio {
            archive: a,
            entry,
            limit,
            ..
        } => of_archive(
            "CompressionRatio",
            a,
            *limit == 100 && !entry.is_empty(),
            format!("entry {entry:?} against the ratio {limit}"),
        ),
        ImportError::TooManyEntries {
            archive: a,
            count,
            limit,
        } => of_archive(
            "TooManyEntries",
            a,
            *limit == 64 && count > limit,
            format!("{count} entries against the limit {limit}"),
        ),
        // Writing an entry into the fresh unpack directory failed.
        ImportError::Io { path, .. } => inside("Io", path),
        // The archive unpacked but holds no modelDescription.xml.
        ImportError::NotFound { path } if path.ends_with("modelDescription.xml") => {
            inside("NotFound", path)
        }
        ImportError::NotFound { path } => Err(format!("{} not found", path.display())),
        ImportError::Xml {
            path, line, column, ..
        } if *line >= 1 && *column >= 1 => inside("Xml", path),
        ImportError::Xml { line, column, .. } => Err(format!("position {line}:{column}")),
        ImportError::InvalidModelDescription { path, .. } => {
            inside("InvalidModelDescription", path)
        }
        ImportError::UnsupportedFmiVersion { path, .. } => inside("UnsupportedFmiVersion", path),
        ImportError::NoCoSimulation { path, .. } => inside("NoCoSimulation", path),
        ImportError::MissingBinary { expected, .. } if expected.starts_with("binaries/linux64") => {
            Ok("MissingBinary")
        }
        ImportError::MissingBinary { expected, .. } => {
            Err(format!("expected binary {}", expected.display()))
        }
        ImportError::Load { path, .. } => inside("Load", path),
        ImportError::WrongBinary { library, .. } => inside("WrongBinary", library),
        ImportError::MissingSymbol { library, .. } => inside("MissingSymbol", library),
    }
}
