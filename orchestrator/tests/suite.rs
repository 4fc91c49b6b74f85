//! The orchestrator's integration tests in one test binary, a module per file: one link instead
//! of one per file, and the test threads are shared by every file's tests. Run one file's tests
//! with `cargo test --release -p fopid-orchestrator --test suite <file>::`.
//!
//! Two files are test binaries of their own, because each sets process-wide state that other
//! tests must not share: `importer.rs` installs the `log` logger whose records it checks, and
//! `master.rs` a counting global allocator. Every other file in this folder is a module here;
//! the test below fails when one is neither, so that no test file is
//! silently left out of the build.
mod common;
mod cost;
mod grip;
mod loop_robustness;
mod main_job;
mod margins;
mod model_descriptions;
mod motor;
mod navbench;
mod navigation;
mod navigator_fmu;
mod obstacles;
mod plant;
mod plots;
mod pso;
mod rapier_plant;
mod reproduce;
mod robustness_cli;
mod robustness_specs;
mod safety_guarantee;
mod sampled_margins;
mod simulate_cli;
mod ssp;
mod tune_cli;
mod tune_outcome;

/// Every `tests/*.rs` file is compiled: a module of this binary or a `[[test]]` target of its
/// own in `Cargo.toml` (with `autotests = false`, cargo builds nothing else).
#[test]
fn every_test_file_is_a_module_here_or_a_test_target() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let suite = std::fs::read_to_string(dir.join("tests/suite.rs")).unwrap();
    let manifest = std::fs::read_to_string(dir.join("Cargo.toml")).unwrap();
    let mut left_out = Vec::new();
    for entry in std::fs::read_dir(dir.join("tests")).unwrap() {
        let path = entry.unwrap().path();
        let (Some(stem), Some("rs")) = (
            path.file_stem().and_then(|s| s.to_str()),
            path.extension().and_then(|s| s.to_str()),
        ) else {
            continue;
        };
        let module = suite.lines().any(|l| l == format!("mod {stem};"));
        let target = manifest.contains(&format!("path = \"tests/{stem}.rs\""));
        if module == target {
            left_out.push(format!(
                "{stem}.rs (module here: {module}, test target: {target})"
            ));
        }
    }
    assert!(
        left_out.is_empty(),
        "each file must be exactly one of the two: {left_out:?}"
    );
}
