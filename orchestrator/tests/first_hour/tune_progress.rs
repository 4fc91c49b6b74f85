//! `fopid tune` says what it does before it starts (cost, budget, estimated time) and how far
//! it is while it runs, also when stderr is a file (where a progress bar draws nothing).
use std::process::Stdio;

use crate::common::{builtin_gain_tables, fopid_command, fopid_ok, write_file};

/// The seconds of a printed duration (`0.03 s`, `42 s`, `3 min 20 s`).
fn seconds(text: &str) -> f64 {
    let words: Vec<&str> = text.split_whitespace().collect();
    match words.as_slice() {
        [s, "s", ..] => s.parse().unwrap(),
        [m, "min", s, "s", ..] => m.parse::<f64>().unwrap() * 60.0 + s.parse::<f64>().unwrap(),
        [h, "h", m, "min", ..] => {
            h.parse::<f64>().unwrap() * 3600.0 + m.parse::<f64>().unwrap() * 60.0
        }
        _ => panic!("not a duration: {text:?}"),
    }
}

/// A tune of 3 particles × 4 iterations of the circular scenario cut to 30 s, stderr into a
/// file: the cost line names the ISE of eq. 27–28 and its weights, the budget is 3 × 4 = 12
/// evaluations, one evaluation was timed, and there is a progress line for each of the 4
/// iterations (a line every tenth of the run: every iteration here) with an ETA that is a
/// positive time before the last; `--help` names the cost.
#[test]
fn a_tune_with_stderr_in_a_file_prints_its_plan_and_progress_lines() {
    let tmp = tempfile::tempdir().unwrap();
    let circular = fopid_robot::scenario::builtin("circular").unwrap().toml;
    assert!(circular.contains("duration = 60.0\n"));
    let file = write_file(
        tmp.path(),
        "short.toml",
        circular.replace("duration = 60.0\n", "duration = 30.0\n"),
    );
    // The swarm's first particle starts at the built-in gains, so that some evaluation succeeds.
    let gains = write_file(tmp.path(), "gains.toml", builtin_gain_tables());
    let log = tmp.path().join("stderr.txt");
    let out = tmp.path().join("tune");
    let status = fopid_command(&[
        "tune",
        "--scenario",
        &file,
        "--particles",
        "3",
        "--iterations",
        "4",
        "--threads",
        "1",
        "--gains",
        &gains,
        "--out",
        out.to_str().unwrap(),
    ])
    .stdout(Stdio::null())
    .stderr(std::fs::File::create(&log).unwrap())
    .status()
    .unwrap();
    let text = std::fs::read_to_string(&log).unwrap();
    assert!(status.success(), "{text}");
    let lines: Vec<&str> = text.lines().collect();
    let has = |needle: &str| lines.iter().any(|l| l.contains(needle));
    assert!(
        has(
            "tune circular: cost ISE = ∫(e_v² + e_θ²) dt (eq. 27–28) (effort_weight = 0, \
             rate_weight = 0)"
        ),
        "{text}"
    );
    assert!(
        has("tune circular: budget 3 particles × 4 iterations = 12 evaluations on 1 thread(s)"),
        "{text}"
    );
    assert!(has("tune circular: one full evaluation"), "{text}");
    let progress: Vec<&str> = lines
        .iter()
        .copied()
        .filter(|l| l.starts_with("tune circular: iteration "))
        .collect();
    assert_eq!(progress.len(), 4, "{text}");
    for (k, line) in progress.iter().enumerate() {
        let it = k + 1;
        assert!(
            line.starts_with(&format!(
                "tune circular: iteration {it}/4 ({:.0} %), {} of 12 evaluations",
                25.0 * it as f64,
                3 * it
            )),
            "{line}"
        );
        let eta = seconds(line.rsplit("ETA ").next().unwrap());
        // 4 − it iterations left, each taking as long as those done: positive before the end.
        assert!(eta.is_finite() && (eta > 0.0) == (it < 4), "{line}");
    }
    // No escape codes of a bar in the file.
    assert!(!text.contains('\u{1b}'), "{text}");
    let help = String::from_utf8(fopid_ok(&["tune", "--help"]).stdout).unwrap();
    assert!(help.contains("ISE = ISE_v + ISE_θ, eq. 27–28"), "{help}");
}
