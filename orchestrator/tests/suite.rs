//! The orchestrator's integration tests in one test binary, a module per file: one link instead
//! of one per file, and the test threads are shared by every file's tests. Run one file's tests
//! with `cargo test --release -p fopid-orchestrator --test suite <file>::`.
//!
//! Two are test binaries of their own, because each sets process-wide state that other tests
//! must not share: `importer/` installs the `log` logger whose records it checks, and
//! `master.rs` a counting global allocator. Every other file or folder in this folder is a
//! module here, and every file in a folder a module of that folder; the test below fails when
//! one is not, so that no test file is silently left out of the build.
mod common;
mod concurrency;
mod cost;
mod first_hour;
mod grip;
mod help_text;
mod loop_robustness;
mod main_job;
mod margins;
mod mcap_export;
mod model_descriptions;
mod motor;
mod moving_obstacles;
mod navbench;
mod navigation;
mod navigator_fmu;
mod obstacles;
mod plant;
mod plots;
mod pso;
mod rapier_plant;
mod replay_view;
mod reproduce;
mod resource_limits;
mod robustness_cli;
mod robustness_specs;
mod safety_guarantee;
mod sampled_margins;
mod scenario_checks;
mod simulate_cli;
mod ssp;
mod tune_cli;
mod tune_outcome;

use std::path::{Path, PathBuf};

/// Every `.rs` file under `tests/` is compiled (with `autotests = false`, cargo builds nothing
/// else). Each file or folder right in `tests/` is exactly one of two: a module of this binary
/// (`mod NAME;` here, for `NAME.rs` or `NAME/mod.rs`) or a `[[test]]` target of its own in
/// `Cargo.toml` (`path = "tests/NAME.rs"` or `"tests/NAME/main.rs"`). In a folder, every
/// other file and subfolder is a module that the folder's `mod.rs` or `main.rs` declares.
#[test]
fn every_test_file_is_a_module_here_or_a_test_target() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let tests = dir.join("tests");
    let suite = std::fs::read_to_string(tests.join("suite.rs")).unwrap();
    let manifest = std::fs::read_to_string(dir.join("Cargo.toml")).unwrap();
    let mut left_out = Vec::new();
    for (name, path) in modules_in(&tests, None) {
        let folder = path.is_dir();
        let module = declares(&suite, &name) && (!folder || path.join("mod.rs").is_file());
        let root = if folder { "/main.rs" } else { ".rs" };
        let target = manifest.contains(&format!("path = \"tests/{name}{root}\""));
        if module == target {
            left_out.push(format!(
                "{} (module here: {module}, test target: {target})",
                path.display()
            ));
        } else if folder {
            let root = if module { "mod.rs" } else { "main.rs" };
            check_folder(&path, root, &mut left_out);
        }
    }
    assert!(
        left_out.is_empty(),
        "each file must be exactly one of the two, each file in a folder a module of it: \
         {left_out:?}"
    );
}

/// The module candidates in `folder`: each `NAME.rs` file but the folder's own `root` file,
/// and each subfolder that holds a `.rs` file; (NAME, path), sorted.
fn modules_in(folder: &Path, root: Option<&str>) -> Vec<(String, PathBuf)> {
    let is_rust = |path: &Path| path.extension().is_some_and(|e| e == "rs");
    let mut found = Vec::new();
    for entry in std::fs::read_dir(folder).unwrap() {
        let path = entry.unwrap().path();
        let file_name = path.file_name().unwrap().to_str().unwrap().to_string();
        if path.is_dir() {
            let holds_rust = std::fs::read_dir(&path)
                .unwrap()
                .any(|e| is_rust(&e.unwrap().path()));
            if holds_rust {
                found.push((file_name, path));
            }
        } else if is_rust(&path) && Some(file_name.as_str()) != root {
            let stem = path.file_stem().unwrap().to_str().unwrap().to_string();
            found.push((stem, path));
        }
    }
    found.sort();
    found
}

/// Whether the source `text` declares the module `name` (`mod name;`, maybe `pub`).
fn declares(text: &str, name: &str) -> bool {
    let declaration = format!("mod {name};");
    text.lines().any(|line| {
        line.trim()
            .strip_suffix(&declaration)
            .is_some_and(|visibility| visibility.is_empty() || visibility.starts_with("pub"))
    })
}

/// Adds to `left_out` each file and subfolder of `folder` that its `root` file (`mod.rs` or
/// `main.rs`) does not declare, and each declared subfolder without a `mod.rs`; then checks
/// the declared subfolders the same way.
fn check_folder(folder: &Path, root: &str, left_out: &mut Vec<String>) {
    let text = std::fs::read_to_string(folder.join(root)).unwrap();
    for (name, path) in modules_in(folder, Some(root)) {
        let declared = declares(&text, &name);
        let folder_module = path.is_dir() && path.join("mod.rs").is_file();
        if !declared || (path.is_dir() && !folder_module) {
            left_out.push(format!(
                "{} (declared in {root}: {declared})",
                path.display()
            ));
        } else if folder_module {
            check_folder(&path, "mod.rs", left_out);
        }
    }
}
