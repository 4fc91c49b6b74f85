//! The checks every FMU binary's tests make: where cargo put the cdylib, which symbols it
//! exports (`nm -D --defined-only`), which libraries it links (`ldd`), and whether a checked-in
//! file equals what the code generates (golden files such as `modelDescription/*.xml`).

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::Command;

use crate::workspace_root;

/// The cdylib `lib<stem>.so` that cargo built for this test run: the newer of
/// `target/<profile>/deps/` (where cargo writes it, and leaves it when the crate is built only
/// for its tests) and the uplifted `target/<profile>/`. `crate_name` names the package in the
/// panic message that says how to build it.
pub fn cdylib_path(stem: &str, crate_name: &str) -> PathBuf {
    let exe = std::env::current_exe().expect("test executable path");
    // target/<profile>/deps/<test binary>
    let deps = exe.parent().expect("target/<profile>/deps");
    let profile = deps.parent().expect("target/<profile>");
    let file = format!("lib{stem}.so");
    let candidates = [deps.join(&file), profile.join(&file)];
    candidates
        .iter()
        .filter_map(|path| Some((std::fs::metadata(path).ok()?.modified().ok()?, path)))
        .max_by_key(|(modified, _)| *modified)
        .map(|(_, path)| path.clone())
        .unwrap_or_else(|| {
            panic!(
                "{} is missing: `cargo test -p {crate_name}` builds it (crate-type cdylib)",
                candidates[0].display()
            )
        })
}

/// The standard output of `tool ARGS library`, panicking with a hint when the tool is missing
/// or fails.
pub fn tool_output(tool: &str, args: &[&str], library: &Path) -> String {
    let what = format!("`{tool} {} {}`", args.join(" "), library.display());
    let output = crate::run_ok(
        Command::new(tool).args(args).arg(library),
        &what,
        "it is needed for this test; install it (Debian/Ubuntu: apt-get install binutils libc-bin)",
    );
    String::from_utf8(output.stdout).expect("utf-8 tool output")
}

/// Asserts that `library` exports exactly the functions `expected` (no more, none missing),
/// each a function in the text section, as `nm -D --defined-only` lists them.
pub fn assert_exports_exactly(library: &Path, expected: &[&str]) {
    let listing = tool_output("nm", &["-D", "--defined-only"], library);
    // Lines: "<address> <type> <name>"; absolute version nodes have no address column.
    let exported: BTreeSet<&str> = listing
        .lines()
        .filter_map(|line| line.split_whitespace().last())
        .collect();
    let expected_set: BTreeSet<&str> = expected.iter().copied().collect();
    assert_eq!(expected_set.len(), expected.len(), "duplicate names");
    let extra: Vec<_> = exported.difference(&expected_set).collect();
    let missing: Vec<_> = expected_set.difference(&exported).collect();
    assert!(
        extra.is_empty() && missing.is_empty(),
        "extra exports {extra:?}, missing {missing:?}\n{listing}"
    );
    for line in listing.lines() {
        let fields: Vec<_> = line.split_whitespace().collect();
        assert_eq!(fields.get(1), Some(&"T"), "not a text symbol: {line}");
    }
}

/// Asserts that `library` links only the C runtime (`ldd`: libc, libm, libgcc_s, the loader),
/// so any master on Linux can load it without further libraries.
pub fn assert_links_only_the_c_runtime(library: &Path) {
    let listing = tool_output("ldd", &[], library);
    let allowed = ["linux-vdso.so.1", "libc.so.6", "libm.so.6", "libgcc_s.so.1"];
    let mut libraries = Vec::new();
    for line in listing.lines().map(str::trim).filter(|l| !l.is_empty()) {
        let name = line.split_whitespace().next().unwrap_or_default();
        let base = name.rsplit('/').next().unwrap_or_default();
        assert!(
            allowed.contains(&base) || base.starts_with("ld-linux"),
            "unexpected dependency {name}:\n{listing}"
        );
        assert!(!line.contains("not found"), "{line}");
        libraries.push(base.to_string());
    }
    assert!(libraries.iter().any(|l| l == "libc.so.6"), "{listing}");
}

/// Asserts what any FMI master on Linux relies on in the FMU binary `library`: it exports
/// exactly the functions `expected` ([`assert_exports_exactly`]) and links only the C runtime
/// ([`assert_links_only_the_c_runtime`]).
pub fn assert_loadable_by_any_master(library: &Path, expected: &[&str]) {
    assert_exports_exactly(library, expected);
    assert_links_only_the_c_runtime(library);
}

/// The command that rewrites every checked-in model description from the code.
pub const REGENERATE_MODEL_DESCRIPTIONS: &str =
    "cargo run --release -p fopid-orchestrator --example write_model_descriptions";

/// Asserts that the checked-in file `relative` (from the workspace root) equals `generated`,
/// naming the first differing line and the command `regenerate` that rewrites it. Never writes
/// the file: a difference always fails.
pub fn assert_equals_checked_in(relative: &str, generated: &str, regenerate: &str) {
    let path = workspace_root().join(relative);
    let checked_in = std::fs::read_to_string(&path).unwrap_or_else(|e| {
        panic!(
            "cannot read {}: {e}\nregenerate it with: {regenerate}",
            path.display()
        )
    });
    if let Some(difference) = first_difference(&checked_in, generated) {
        panic!(
            "{} differs from the generated text; first difference at {difference}\n\
             regenerate it with: {regenerate}",
            path.display()
        );
    }
}

/// Where `checked_in` and `generated` first differ (None when they are equal).
fn first_difference(checked_in: &str, generated: &str) -> Option<String> {
    if checked_in == generated {
        return None;
    }
    Some(
        checked_in
            .lines()
            .zip(generated.lines())
            .enumerate()
            .find(|(_, (a, b))| a != b)
            .map(|(i, (a, b))| format!("line {}:\n  checked in: {a}\n  generated:  {b}", i + 1))
            .unwrap_or_else(|| {
                format!(
                    "the end: one is a prefix of the other ({} vs {} lines)",
                    checked_in.lines().count(),
                    generated.lines().count()
                )
            }),
    )
}

/// Defines the `Api` of an FMU test harness, the C functions its tests call, each resolved by
/// its C name from the FMU library under test, and `api()`, which loads the library at `load`
/// once per test binary and panics naming a function the library does not export. The
/// invoking crate depends on `libloading`; each `$ty` must be the standard's prototype of the
/// function `$name` (the loader's SAFETY argument).
#[macro_export]
macro_rules! fmu_api {
    (
        $(#[$doc:meta])*
        load: $path:expr;
        $($field:ident: $name:literal => $ty:ty,)*
    ) => {
        $(#[$doc])*
        pub struct Api {
            _library: ::libloading::Library,
            $(
                #[doc = $name]
                pub $field: $ty,
            )*
        }

        /// The loaded FMU library (once per test binary).
        pub fn api() -> &'static Api {
            static API: ::std::sync::OnceLock<Api> = ::std::sync::OnceLock::new();
            API.get_or_init(|| {
                let path: ::std::path::PathBuf = $path;
                // SAFETY: the library is the FMU under test; loading it runs no initialisers
                // that could conflict with the test process.
                let library = unsafe { ::libloading::Library::new(&path) }
                    .unwrap_or_else(|e| panic!("load {}: {e}", path.display()));
                // SAFETY: each symbol type is the standard's prototype of the function of that
                // name (the invocation's contract), which the library exports.
                unsafe {
                    Api {
                        $($field: *library
                            .get::<$ty>(concat!($name, "\0").as_bytes())
                            .unwrap_or_else(|e| panic!("{} not exported: {e}", $name)),)*
                        _library: library,
                    }
                }
            })
        }
    };
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_difference_is_found_and_located() {
        assert_eq!(first_difference("a\nb\n", "a\nb\n"), None);
        let d = first_difference("a\nb\n", "a\nc\n").unwrap();
        assert!(
            d.starts_with("line 2:") && d.contains("checked in: b"),
            "{d}"
        );
        let d = first_difference("a\n", "a\nb\n").unwrap();
        assert!(d.contains("prefix") && d.contains("1 vs 2"), "{d}");
        // A trailing newline alone is a difference too.
        assert!(first_difference("a", "a\n").is_some());
    }

    #[test]
    #[should_panic(expected = "differs from the generated text")]
    fn a_changed_checked_in_file_fails() {
        assert_equals_checked_in("Cargo.toml", "not the manifest", "nothing");
    }
}
