//! The `--help` of every `fopid` subcommand tells a new user the truth in one vocabulary: an
//! option that several subcommands share has the same help line and the same value
//! placeholder in each, placeholders follow one scheme, and no option that clap requires is
//! shown as optional. The subcommands are read from `fopid --help` itself, so a new one is
//! checked too.

use std::collections::BTreeMap;
use std::process::{Command, Output};

/// `fopid ARGS` run in a fresh temporary directory (a subcommand that needs nothing must not
/// write into the source tree).
fn fopid(args: &[&str]) -> Output {
    let cwd = tempfile::tempdir().unwrap();
    Command::new(env!("CARGO_BIN_EXE_fopid"))
        .args(args)
        .current_dir(cwd.path())
        .output()
        .unwrap()
}

/// The stderr of `fopid ARGS`, which must fail.
fn failure(args: &[&str]) -> String {
    let out = fopid(args);
    assert!(!out.status.success(), "fopid {args:?} should fail");
    String::from_utf8(out.stderr).unwrap()
}

fn stdout(args: &[&str]) -> String {
    let out = fopid(args);
    assert!(out.status.success(), "fopid {args:?} failed");
    String::from_utf8(out.stdout).unwrap()
}

/// The subcommands listed under `Commands:` in `fopid --help` (without `help`).
fn subcommands() -> Vec<String> {
    let help = stdout(&["--help"]);
    let commands = help.split("Commands:\n").nth(1).unwrap();
    commands
        .lines()
        .take_while(|line| !line.trim().is_empty())
        .filter_map(|line| line.split_whitespace().next())
        .filter(|name| *name != "help")
        .map(str::to_string)
        .collect()
}

/// One option as `-h` shows it: its placeholder (if it takes a value) and its help line,
/// the first sentence of its help (clap drops the final period; `[default: …]` and
/// `[possible values: …]` are not part of it).
#[derive(Debug, Clone, PartialEq)]
struct Shown {
    placeholder: Option<String>,
    line: String,
}

/// The options of `fopid SUB -h`: `--long` name → what is shown. In the short help each
/// option is one line: `  [-x, ]--name[ <PLACEHOLDER>][...]  help`.
fn options(sub: &str) -> BTreeMap<String, Shown> {
    let help = stdout(&[sub, "-h"]);
    let mut found = BTreeMap::new();
    for line in help.lines() {
        let line = line.trim_start();
        let line = line
            .strip_prefix("-")
            .filter(|_| !line.starts_with("--"))
            .map_or(line, |l| l.split_once(", ").map_or(l, |(_, rest)| rest));
        let Some(rest) = line.strip_prefix("--") else {
            continue;
        };
        let (name, rest) = rest.split_once(' ').unwrap_or((rest, ""));
        let name = name.trim_end_matches("...").to_string();
        let rest = rest.trim_start();
        let (placeholder, rest) = match rest.strip_prefix('<') {
            Some(r) => {
                let (p, r) = r.split_once('>').unwrap();
                (
                    Some(p.to_string()),
                    r.trim_start_matches("...").trim_start(),
                )
            }
            None => (None, rest),
        };
        let help = rest.split(" [default:").next().unwrap();
        let help = help.split(" [possible values:").next().unwrap();
        let first = help
            .split(". ")
            .next()
            .unwrap()
            .trim()
            .trim_end_matches('.');
        found.insert(
            name,
            Shown {
                placeholder,
                line: first.to_string(),
            },
        );
    }
    found
}

/// The placeholder scheme: a word in capitals naming what the value is. Counts are `N`
/// (every `--particles`, `--iterations`, `--threads`, `--draws`, `--seeds`, `--worlds`),
/// seeds `SEED`, directories `DIR`, files `FILE`, times `SECONDS`, fractions `FRACTION`,
/// speeds `M_PER_S`; a value from a fixed set is named by its kind (`PLANT`, `TIER,...`)
/// or spelled out (`2|3`); `NAME|FILE` is a built-in name or a file.
fn placeholder_follows_scheme(option: &str, placeholder: &str) -> bool {
    const COUNTS: [&str; 6] = [
        "particles",
        "iterations",
        "threads",
        "draws",
        "seeds",
        "worlds",
    ];
    if COUNTS.contains(&option) {
        return placeholder == "N";
    }
    if option == "seed" {
        return placeholder == "SEED";
    }
    let word = |w: &str| !w.is_empty() && w.chars().all(|c| c.is_ascii_uppercase() || c == '_');
    let set = |w: &str| {
        w.split('|')
            .all(|v| v.chars().all(|c| c.is_ascii_digit()) && !v.is_empty())
    };
    let list = placeholder.strip_suffix(",...").unwrap_or(placeholder);
    placeholder.split('|').all(word) && (word(list) || placeholder.contains('|'))
        || set(placeholder)
        || word(list)
}

/// What clap requires of `fopid SUB`, from its error when run with no argument (empty when
/// the subcommand runs without any): the lines under "required arguments were not provided".
fn required(sub: &str) -> Vec<String> {
    let out = fopid(&[sub]);
    let err = String::from_utf8(out.stderr).unwrap();
    let Some(list) = err.split("were not provided:\n").nth(1) else {
        return Vec::new();
    };
    list.lines()
        .take_while(|line| !line.trim().is_empty())
        .map(|line| line.trim().to_string())
        .collect()
}

/// Every option shared by several subcommands reads the same in each: a reworded help line or
/// another placeholder for the same flag in one subcommand fails here.
#[test]
fn shared_options_read_the_same_in_every_subcommand() {
    let mut seen: BTreeMap<String, (String, Shown)> = BTreeMap::new();
    let mut differ = Vec::new();
    let subs = subcommands();
    assert!(subs.len() >= 10, "{subs:?}");
    for sub in &subs {
        for (name, shown) in options(sub) {
            if ["help", "version"].contains(&name.as_str()) {
                continue;
            }
            match seen.get(&name) {
                Some((first, before)) if *before != shown => {
                    differ.push(format!("--{name}: {first} {before:?}, {sub} {shown:?}"))
                }
                Some(_) => {}
                None => {
                    seen.insert(name, (sub.clone(), shown));
                }
            }
        }
    }
    assert!(differ.is_empty(), "{differ:#?}");
    // The options this was written for are among the shared ones (the parser found them).
    for name in [
        "out",
        "threads",
        "seed",
        "particles",
        "iterations",
        "scenario",
        "gains",
    ] {
        assert!(seen.contains_key(name), "--{name} not found in any -h");
    }
}

/// Every placeholder of every subcommand follows the scheme of
/// [`placeholder_follows_scheme`].
#[test]
fn placeholders_follow_one_scheme() {
    let mut off = Vec::new();
    for sub in subcommands() {
        for (name, shown) in options(&sub) {
            if let Some(p) = shown
                .placeholder
                .filter(|p| !placeholder_follows_scheme(&name, p))
            {
                off.push(format!("{sub} --{name} <{p}>"));
            }
        }
    }
    assert!(off.is_empty(), "{off:?}");
}

/// What clap reports missing when a subcommand is run bare is in its help's usage line, which
/// shows the optional options as `[OPTIONS]` only: an option that clap requires is never
/// presented as optional. `simulate` needs `--scenario` or `--ssp`; `tune` its `--scenario`.
#[test]
fn required_options_are_shown_as_required() {
    let mut hidden = Vec::new();
    for sub in subcommands() {
        let help = stdout(&[&sub, "-h"]);
        let usage = help
            .lines()
            .find(|l| l.starts_with("Usage:"))
            .unwrap()
            .to_string();
        for arg in required(&sub) {
            if !usage.contains(&arg) {
                hidden.push(format!("{sub}: {arg} not in {usage:?}"));
            }
        }
    }
    assert!(hidden.is_empty(), "{hidden:?}");
    assert!(
        required("simulate")
            .iter()
            .any(|a| a.contains("--scenario") && a.contains("--ssp"))
    );
    assert!(required("tune").iter().any(|a| a.starts_with("--scenario")));
}

/// `fopid simulate --out DIR` without a scenario is refused by clap naming the flag.
#[test]
fn simulate_without_scenario_names_the_flag() {
    let out = fopid(&["simulate", "--out", "x"]);
    assert_eq!(out.status.code(), Some(2), "clap's usage error");
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(err.contains("--scenario <NAME|FILE>"), "{err}");
}

/// `fopid plot --dir MISSING` says the directory does not exist, naming it.
#[test]
fn plot_of_a_missing_directory_names_it() {
    let err = failure(&["plot", "--dir", "no_such_results_dir"]);
    assert!(
        err.contains("--dir no_such_results_dir: no such directory"),
        "{err}"
    );
}

/// `fopid export` requires `--mcap DIR` (shown in its usage line) and names a missing
/// directory.
#[test]
fn export_requires_its_directory_and_names_a_missing_one() {
    assert!(
        required("export").iter().any(|a| a == "--mcap <DIR>"),
        "{:?}",
        required("export")
    );
    let err = failure(&["export", "--mcap", "no_such_results_dir"]);
    assert!(
        err.contains("--mcap no_such_results_dir: no such directory"),
        "{err}"
    );
}

/// The text of `text` after the first `start`, up to the next `end` (or its end).
fn between<'a>(text: &'a str, start: &str, end: &str) -> &'a str {
    let after = text
        .split_once(start)
        .unwrap_or_else(|| panic!("no {start:?} in {text}"))
        .1;
    after.split(end).next().unwrap_or(after)
}

/// `fopid fmu`'s `--scenario` says which FMUs it applies to and shows no default that would
/// seem to apply to the controller; given with the controller it is refused.
#[test]
fn fmu_scenario_names_the_kinds_it_applies_to() {
    let shown = &options("fmu")["scenario"];
    let help = stdout(&["fmu", "--help"]);
    let scenario_help = between(&help, "--scenario <", "\n\n");
    assert!(
        scenario_help.contains("robot-world and navigator only"),
        "{scenario_help}"
    );
    assert!(!scenario_help.contains("[default:"), "{scenario_help}");
    assert_eq!(shown.placeholder.as_deref(), Some("NAME|FILE"));
    let out = fopid(&["fmu", "--out", "x", "--scenario", "circular"]);
    assert!(!out.status.success());
}

/// The world count `navbench --worlds` promises is the generator's: the default 35 worlds in
/// each of the 8 tiers (one of them, `unsolvable`, with no path) is 35 × 8 = 280 worlds per
/// robot class, 35 × 7 = 245 of them solvable.
#[test]
fn navbench_worlds_help_counts_the_worlds() {
    let help = stdout(&["navbench", "--help"]);
    let after_tiers = between(&help, "--tiers", "\u{0}");
    let tiers: Vec<&str> = between(after_tiers, "[default:", "]")
        .split_whitespace()
        .collect();
    assert_eq!(tiers.len(), 8, "{tiers:?}");
    let worlds = between(&help, "--worlds", "\n\n");
    let per_class = 35 * tiers.len();
    let solvable = 35 * tiers.iter().filter(|t| **t != "unsolvable").count();
    let expected = format!("gives {per_class} worlds per class, {solvable} of them solvable");
    assert!(worlds.contains(&expected), "{worlds}");
}
