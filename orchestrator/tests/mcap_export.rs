//! `fopid export --mcap DIR` end to end: `run.mcap` read back with the `mcap` crate's own
//! reader (the linear message stream and the summary section). The truth is the results
//! directory it was made from: one pose, signal and scan message per trajectory row, one
//! plan message per plan of `navigation.json`, the chassis and obstacles of the scenario file.
use std::collections::BTreeMap;
use std::path::Path;

use crate::common::{
    dir_with_files, fails_naming, fails_without_a_run, fopid_ok, simulate_ok, write_file,
};

/// One message read back: topic, schema name, log time, the JSON body.
struct Read {
    topic: String,
    schema: String,
    log_time: u64,
    json: serde_json::Value,
}

/// Every message of `path` in file order, each channel's encodings checked (JSON messages,
/// JSON Schema schemas), and the summary's per-channel counts, by topic.
fn read_mcap(path: &Path) -> (Vec<Read>, BTreeMap<String, u64>) {
    let bytes = std::fs::read(path).unwrap();
    let mut messages = Vec::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let schema = m
            .channel
            .schema
            .as_ref()
            .expect("every channel has a schema");
        assert_eq!(m.channel.message_encoding, "json", "{}", m.channel.topic);
        assert_eq!(schema.encoding, "jsonschema", "{}", m.channel.topic);
        let schema_json: serde_json::Value = serde_json::from_slice(&schema.data).unwrap();
        assert_eq!(schema_json["title"], schema.name.as_str());
        assert_eq!(m.log_time, m.publish_time);
        messages.push(Read {
            topic: m.channel.topic.clone(),
            schema: schema.name.clone(),
            log_time: m.log_time,
            json: serde_json::from_slice(&m.data).unwrap(),
        });
    }
    let summary = mcap::Summary::read(&bytes)
        .unwrap()
        .expect("a summary section");
    let stats = summary.stats.expect("statistics");
    let counts = stats
        .channel_message_counts
        .iter()
        .map(|(id, n)| (summary.channels[id].topic.clone(), *n))
        .collect();
    assert_eq!(stats.message_count, messages.len() as u64);
    (messages, counts)
}

/// The messages of `topic`.
fn on<'a>(messages: &'a [Read], topic: &'a str) -> impl Iterator<Item = &'a Read> + 'a {
    messages.iter().filter(move |m| m.topic == topic)
}

/// The CSV's rows, by the library's reader.
fn csv_rows(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    fopid_cosim::plot::numeric_rows(&text, "trajectory.csv").unwrap()
}

/// box_on_path (navigated, 36 rays, a disc chassis): a pose, a scan and a signals message per
/// trajectory row at the row's time, a plan message per plan, one world and one map message;
/// the summary's counts equal the messages read; the last pose is summary.json's final state.
#[test]
fn a_navigated_run_has_a_message_per_row_and_per_plan() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    simulate_ok("box_on_path", &["--in-process"], &dir);
    let out = fopid_ok(&["export", "--mcap", dir.to_str().unwrap()]);
    let printed = String::from_utf8(out.stdout).unwrap();
    assert!(printed.contains("run.mcap"), "{printed}");
    let (messages, counts) = read_mcap(&dir.join("run.mcap"));
    let (header, rows) = csv_rows(&dir.join("trajectory.csv"));
    let nav = crate::common::json(&dir.join("navigation.json"));
    let plans = nav["plans"].as_array().unwrap();
    assert!(plans.len() > 1, "box_on_path replans around the box");
    let expected: BTreeMap<String, u64> = [
        ("/robot/pose", rows.len()),
        ("/scan", rows.len()),
        ("/signals", rows.len()),
        ("/plan", plans.len()),
        ("/world", 1),
        ("/map", 1),
    ]
    .into_iter()
    .map(|(t, n)| (t.to_string(), n as u64))
    .collect();
    assert_eq!(counts, expected);
    let mut by_topic: BTreeMap<&str, u64> = BTreeMap::new();
    for m in &messages {
        *by_topic.entry(&m.topic).or_default() += 1;
    }
    assert_eq!(
        by_topic,
        expected.iter().map(|(t, n)| (t.as_str(), *n)).collect()
    );
    for (topic, schema) in fopid_cosim::mcap_export::TOPICS {
        assert!(on(&messages, topic).all(|m| m.schema == schema), "{topic}");
    }
    assert!(
        messages.windows(2).all(|w| w[0].log_time <= w[1].log_time),
        "messages in time order"
    );
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    for (pose, row) in on(&messages, "/robot/pose").zip(&rows) {
        assert_eq!(pose.log_time, (row[col("time")] * 1e9).round() as u64);
        assert_eq!(pose.json["translation"]["x"].as_f64(), Some(row[col("x")]));
        assert_eq!(pose.json["translation"]["y"].as_f64(), Some(row[col("y")]));
        assert_eq!(pose.json["child_frame_id"], "base_link");
    }
    for (scan, row) in on(&messages, "/scan").zip(&rows) {
        let ranges: Vec<f64> = scan.json["ranges"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        assert_eq!(ranges, row[col("range_0")..col("range_35") + 1]);
    }
    for (m, p) in on(&messages, "/plan").zip(plans) {
        assert_eq!(
            m.log_time,
            (p["time"].as_f64().unwrap() * 1e9).round() as u64
        );
        let line = &m.json["entities"][0]["lines"][0]["points"];
        assert_eq!(
            line.as_array().unwrap().len(),
            p["points"].as_array().unwrap().len()
        );
    }
    let summary = crate::common::json(&dir.join("summary.json"));
    let last = on(&messages, "/robot/pose").last().unwrap();
    assert_eq!(last.json["translation"]["x"], summary["final"]["x"]);
    assert_eq!(last.json["translation"]["y"], summary["final"]["y"]);
}

/// The scene of a hand-made results directory: pillar_field_box's box chassis drawn as a
/// 0.51 m × 0.43 m cube (2 × half_length, 2 × half_width of its scenario file) in base_link,
/// every obstacle of the file, the arena; poses exactly as written; no scan without range
/// columns, no plan or map without navigation.json.
#[test]
fn a_box_chassis_is_drawn_as_its_box() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let scenario = std::fs::read_to_string(root.join("scenarios/pillar_field_box.toml")).unwrap();
    write_file(dir, "scenario.toml", &scenario);
    write_file(
        dir,
        "trajectory.csv",
        "time,x,y,theta,v\n0,0,0,0,0\n0.01,0.001,0.0002,0.5,0.1\n0.02,0.30000000000000004,-1,-3,0.2\n",
    );
    fopid_ok(&["export", "--mcap", dir.to_str().unwrap()]);
    let (messages, counts) = read_mcap(&dir.join("run.mcap"));
    let topics: Vec<&str> = counts.keys().map(String::as_str).collect();
    assert_eq!(topics, ["/robot/pose", "/signals", "/world"]);
    let poses: Vec<[f64; 3]> = on(&messages, "/robot/pose")
        .map(|m| {
            let q = &m.json["rotation"];
            let yaw = 2.0 * q["z"].as_f64().unwrap().atan2(q["w"].as_f64().unwrap());
            let t = &m.json["translation"];
            [t["x"].as_f64().unwrap(), t["y"].as_f64().unwrap(), yaw]
        })
        .collect();
    assert_eq!(poses[2][0], 0.1 + 0.2);
    assert_eq!(poses[2][1], -1.0);
    assert!((poses[1][2] - 0.5).abs() < 1e-15 && (poses[2][2] + 3.0).abs() < 1e-15);
    let world: Vec<&Read> = on(&messages, "/world").collect();
    assert_eq!(world.len(), 1);
    let entities = world[0].json["entities"].as_array().unwrap();
    let robot = entities.iter().find(|e| e["id"] == "robot").unwrap();
    assert_eq!(robot["frame_id"], "base_link");
    assert_eq!(robot["frame_locked"], true);
    let size = &robot["cubes"][0]["size"];
    assert_eq!(
        (size["x"].as_f64(), size["y"].as_f64()),
        (Some(0.51), Some(0.43))
    );
    let obstacles = entities
        .iter()
        .filter(|e| e["id"].as_str().unwrap().starts_with("obstacle/"))
        .count();
    assert_eq!(obstacles, scenario.matches("[[world.obstacles]]").count());
    assert!(entities.iter().any(|e| e["id"] == "arena"));
    let signals: Vec<&Read> = on(&messages, "/signals").collect();
    assert_eq!(signals[1].json["v"].as_f64(), Some(0.1));
    assert_eq!(signals[2].json["timestamp"]["nsec"], 20_000_000);
}

/// A moving obstacle whose centre the trajectory records (`ball.x`, `ball.y`) is redrawn at
/// it every row; one it does not record stays at its start, said so in its metadata.
#[test]
fn a_recorded_mover_is_drawn_at_its_recorded_centre() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let scenario = root.join("scenarios/examples/moving_obstacles.toml");
    write_file(
        dir,
        "trajectory.csv",
        "time,x,y,theta,ball.x,ball.y\n0,0,0,0,2,3\n0.5,0.1,0,0,2.125,2.875\n",
    );
    fopid_ok(&[
        "export",
        "--mcap",
        dir.to_str().unwrap(),
        "--scenario",
        scenario.to_str().unwrap(),
    ]);
    let (messages, _) = read_mcap(&dir.join("run.mcap"));
    let world: Vec<&Read> = on(&messages, "/world").collect();
    assert_eq!(world.len(), 3, "the scene, then the movers of each row");
    let ball = &world[2].json["entities"][0];
    assert_eq!(ball["id"], "obstacle/ball");
    let centre = &ball["cylinders"][0]["pose"]["position"];
    assert_eq!(
        (centre["x"].as_f64(), centre["y"].as_f64()),
        (Some(2.125), Some(2.875))
    );
    assert_eq!(world[2].log_time, 500_000_000);
    assert_eq!(
        world[2].json["entities"].as_array().unwrap().len(),
        1,
        "only the recorded mover is redrawn"
    );
}

/// A directory that does not exist, one without a trajectory, and a trajectory with a bad
/// number each fail naming the directory or the file (and the line and column).
#[test]
fn bad_input_names_the_file() {
    let tmp = tempfile::tempdir().unwrap();
    let scenario = [("scenario.toml", "name = \"x\"\n")];
    let empty = fails_without_a_run(tmp.path(), &["export", "--mcap"], &scenario, &[]);
    assert!(!empty.join("run.mcap").exists());
    let bad_number = "time,x,y,theta\n0,0,0,0\n0.01,far,0,0\n";
    let bad = dir_with_files(tmp.path(), "bad", &[("trajectory.csv", bad_number)]);
    let bad_args = [
        "export",
        "--mcap",
        bad.to_str().unwrap(),
        "--scenario",
        "circular",
    ];
    fails_naming(
        &bad_args,
        &[
            "bad/trajectory.csv",
            "line 3, column \"x\": \"far\" is not a number",
        ],
    );
    write_file(&bad, "trajectory.csv", "time,x,y\n0,0,0\n");
    fails_naming(&bad_args, &["bad/trajectory.csv: no column \"theta\""]);
    let names: Vec<_> = std::fs::read_dir(&bad)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(
        names,
        ["trajectory.csv"],
        "no run.mcap, no temporary file left"
    );
}
