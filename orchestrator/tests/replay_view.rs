//! `replay.html` from the CLI: `fopid simulate` writes it beside the trajectory (not with
//! `--no-replay`), `fopid view DIR` writes it again, the same bytes; bad input names the
//! directory or the file. The truth is the results directory: the page embeds the CSV's pose
//! rows (every bit) and every plan of `navigation.json`. The page in a browser:
//! `tests/python/test_replay.py`.
use crate::common::{
    dir_with_files, fails_naming, fails_without_a_run, fopid_ok, json, simulate_ok, write_file,
};

/// The JSON the page embeds (between `id="replay-data">` and `</script>`).
fn embedded(page: &str) -> serde_json::Value {
    let text = page
        .split("id=\"replay-data\">")
        .nth(1)
        .and_then(|rest| rest.split("</script>").next())
        .expect("the page embeds its data");
    serde_json::from_str(text).expect("the embedded data is JSON")
}

/// box_on_path (navigated, range rays): the page is self-contained (no external script,
/// style or URL), embeds the CSV's rows (one in `stride`, the last and the plans' rows) with
/// their exact pose and every plan at its time; `fopid view` rewrites the same bytes.
#[test]
fn simulate_writes_the_page_and_view_rewrites_it() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    simulate_ok("box_on_path", &["--in-process"], &dir);
    let page = std::fs::read_to_string(dir.join("replay.html")).unwrap();
    for external in [
        "<script src",
        "<link rel=\"stylesheet\"",
        "http://",
        "https://",
    ] {
        assert!(!page.contains(external), "{external} in the page");
    }
    let data = embedded(&page);
    let (header, rows) = fopid_cosim::plot::numeric_rows(
        &std::fs::read_to_string(dir.join("trajectory.csv")).unwrap(),
        "trajectory.csv",
    )
    .unwrap();
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let (t, x, theta) = (col("time"), col("x"), col("theta"));
    let shown = data["rows"]["time"].as_array().unwrap();
    assert_eq!(data["source_rows"], rows.len());
    assert_eq!(data["stride"], rows.len().div_ceil(12_000));
    for (k, time) in shown.iter().enumerate() {
        let row = rows
            .iter()
            .find(|r| r[t] == time.as_f64().unwrap())
            .expect("an embedded row is a CSV row");
        assert_eq!(data["rows"]["x"][k].as_f64(), Some(row[x]));
        assert_eq!(data["rows"]["theta"][k].as_f64(), Some(row[theta]));
    }
    let nav = json(&dir.join("navigation.json"));
    assert_eq!(
        data["plans"], nav["plans"],
        "every plan at its recorded time"
    );
    let before = std::fs::read(dir.join("replay.html")).unwrap();
    let out = fopid_ok(&["view", dir.to_str().unwrap()]);
    assert!(String::from_utf8_lossy(&out.stdout).contains("replay.html"));
    assert_eq!(std::fs::read(dir.join("replay.html")).unwrap(), before);

    let quiet = tmp.path().join("quiet");
    simulate_ok("circular", &["--in-process", "--no-replay"], &quiet);
    assert!(
        !quiet.join("replay.html").exists(),
        "--no-replay writes no page"
    );
}

/// A missing directory, one without a trajectory and a malformed navigation.json each fail
/// naming the directory or the file; nothing is left behind.
#[test]
fn bad_input_names_the_directory_or_the_file() {
    let tmp = tempfile::tempdir().unwrap();
    fails_without_a_run(tmp.path(), &["view"], &[], &["--scenario", "circular"]);
    let files = [
        ("trajectory.csv", "time,x,y,theta\n0,0,0,0\n0.01,0.1,0,0\n"),
        ("navigation.json", "{\"plans\": 3}"),
    ];
    let bad = dir_with_files(tmp.path(), "bad", &files);
    fails_naming(
        &["view", bad.to_str().unwrap(), "--scenario", "circular"],
        &["bad/navigation.json: not a navigation record"],
    );
    write_file(
        &bad,
        "navigation.json",
        "{\"map\": \"known\", \"plans\": [], \"final_map\": {\"resolution\": 0.1, \"occupied\": []}}",
    );
    write_file(
        &bad,
        "trajectory.csv",
        "time,x,y,theta\n0,0,0,0\n0,0.1,0,0\n",
    );
    fails_naming(
        &["view", bad.to_str().unwrap(), "--scenario", "circular"],
        &["bad/trajectory.csv: row 2: time 0 s is not after the row before"],
    );
    assert!(!bad.join("replay.html").exists());
}
