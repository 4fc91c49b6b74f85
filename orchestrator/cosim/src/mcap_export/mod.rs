//! `run.mcap`: a results directory of `fopid simulate --out DIR` as one MCAP file, the log
//! format robotics tools read; Foxglove Studio opens it as it is (3D panel, plots).
//!
//! Every channel is JSON (message encoding `json`) with a JSON Schema (schema encoding
//! `jsonschema`) named after Foxglove's well-known type, so the viewer knows how to draw it.
//! Log and publish times are the run's time t in ns (t rounded to the nearest ns):
//!
//! | topic | schema | messages |
//! |---|---|---|
//! | `/robot/pose` | `foxglove.FrameTransform` | `world` → `base_link` (x, y, θ) of every trajectory row |
//! | `/world` | `foxglove.SceneUpdate` | at the first row: arena walls, obstacles (moving ones at their start), the goal and the chassis (disc or box, locked to `base_link`); then every row when the trajectory records moving obstacles' poses (`NAME.x`, `NAME.y` columns) |
//! | `/scan` | `foxglove.LaserScan` | the `range_i` columns of every row (runs with range sensors), rays at the scenario's `[world.sensors]` angles |
//! | `/plan` | `foxglove.SceneUpdate` | each plan of `navigation.json` at its time, a line strip (navigated runs) |
//! | `/map` | `foxglove.Grid` | the navigator's final map at the last row (navigated runs with occupied cells) |
//! | `/signals` | `fopid.Signals` | every trajectory column but the ranges, every row |
//!
//! The file is written atomically ([`fopid_output::AtomicFile`]), streamed: chunked,
//! uncompressed, with the summary (statistics, channel message counts) and indexes at the end.
mod messages;
mod schemas;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde_json::Value;

pub use crate::run_record::{RunRecord, RunRecordError};
use fopid_output::{AtomicFile, WriteError};
use fopid_robot::scenario::{PlantKind, Scenario};

pub use messages::{OCCUPIED, ROBOT_FRAME, WORLD_FRAME};
pub use schemas::SIGNALS_SCHEMA;

/// The file written into the results directory.
pub const MCAP_FILE: &str = "run.mcap";

/// Each topic of `run.mcap` and its schema name (see the module docs for which are present).
pub const TOPICS: [(&str, &str); 6] = [
    ("/robot/pose", "foxglove.FrameTransform"),
    ("/world", "foxglove.SceneUpdate"),
    ("/scan", "foxglove.LaserScan"),
    ("/plan", "foxglove.SceneUpdate"),
    ("/map", "foxglove.Grid"),
    ("/signals", SIGNALS_SCHEMA),
];

/// Why a results directory cannot be exported; each names the file at fault.
#[derive(Debug, thiserror::Error)]
pub enum McapExportError {
    /// The results directory cannot be read ([`RunRecord::read`]).
    #[error(transparent)]
    Record(#[from] RunRecordError),
    /// A file's contents cannot be used.
    #[error("{}: {message}", path.display())]
    Data {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// The MCAP writer failed.
    #[error("writing {}: {source}", path.display())]
    Mcap {
        /// `run.mcap`.
        path: PathBuf,
        /// The writer's error.
        #[source]
        source: mcap::McapError,
    },
    /// The file cannot be written or moved into place.
    #[error(transparent)]
    Write(#[from] WriteError),
}

/// What [`write_mcap`] wrote.
#[derive(Debug, Clone)]
pub struct ExportSummary {
    /// The file.
    pub path: PathBuf,
    /// Messages per topic.
    pub messages: BTreeMap<String, u64>,
}

/// A time of the run, s, as ns (rounded to the nearest); `None` when negative or not finite.
fn nanoseconds(t: f64) -> Option<u64> {
    (t.is_finite() && t >= 0.0 && t * 1e9 < u64::MAX as f64).then(|| (t * 1e9).round() as u64)
}

/// Read `dir` ([`RunRecord::read`]) and write `dir/run.mcap` for the run of `scenario`.
pub fn export(dir: &Path, scenario: &Scenario) -> Result<ExportSummary, McapExportError> {
    let run = RunRecord::read(dir)?;
    write_mcap(&run, scenario, &dir.join(MCAP_FILE))
}

/// Write `run` (of `scenario`: obstacles, arena, chassis, sensors) into `path` (see the
/// module docs), atomically.
pub fn write_mcap(
    run: &RunRecord,
    scenario: &Scenario,
    path: &Path,
) -> Result<ExportSummary, McapExportError> {
    let mcap_error = |source| McapExportError::Mcap {
        path: path.into(),
        source,
    };
    let data = |message: String| McapExportError::Data {
        path: run.trajectory.clone(),
        message,
    };
    let desc = scenario.world_description();
    let rapier = scenario.plant == PlantKind::Rapier;
    let time = run.column("time").expect("checked by RunRecord::read");
    let ns: Vec<u64> = time
        .iter()
        .enumerate()
        .map(|(row, &t)| {
            nanoseconds(t)
                .ok_or_else(|| data(format!("row {}: time {t} s is not a time ≥ 0", row + 1)))
        })
        .collect::<Result<_, _>>()?;
    let ranges = run.ranges();
    if !ranges.is_empty() && ranges.len() != desc.sensors.count {
        return Err(data(format!(
            "{} range columns, but the scenario's [world.sensors] count is {}",
            ranges.len(),
            desc.sensors.count
        )));
    }
    let obstacles = if rapier {
        desc.obstacles.clone()
    } else {
        Vec::new()
    };
    // A moving obstacle's recorded centre: columns NAME.x, NAME.y.
    let recorded: Vec<(usize, &[f64], &[f64])> = obstacles
        .iter()
        .enumerate()
        .filter(|(_, o)| o.motion().is_some())
        .filter_map(|(i, o)| {
            let name = o.display_name(i);
            Some((
                i,
                run.column(&format!("{name}.x"))?,
                run.column(&format!("{name}.y"))?,
            ))
        })
        .collect();
    let signal_columns: Vec<&str> = run
        .columns
        .iter()
        .map(|(n, _)| n.as_str())
        .filter(|n| !n.starts_with("range_"))
        .collect();
    let plans = run.navigation.as_ref().map_or(&[][..], |n| &n.plans[..]);
    let last = *ns.last().expect("RunRecord::read checks there are rows");
    let grid = run
        .navigation
        .as_ref()
        .and_then(|n| messages::grid(last, &n.final_map));

    let file = AtomicFile::create(path).map_err(WriteError::at(path))?;
    let options = mcap::WriteOptions::new()
        .compression(None)
        .disable_seeking(true)
        .profile("")
        .library(concat!("fopid ", env!("CARGO_PKG_VERSION")));
    let mut writer = options
        .create(mcap::write::NoSeek::new(file))
        .map_err(mcap_error)?;
    let mut channels: BTreeMap<&str, u16> = BTreeMap::new();
    let present = |topic: &str| match topic {
        "/scan" => !ranges.is_empty(),
        "/plan" => !plans.is_empty(),
        "/map" => grid.is_some(),
        _ => true,
    };
    for (topic, schema) in TOPICS.into_iter().filter(|(t, _)| present(t)) {
        let schema_json = match topic {
            "/robot/pose" => schemas::frame_transform(),
            "/world" | "/plan" => schemas::scene_update(),
            "/scan" => schemas::laser_scan(),
            "/map" => schemas::grid(),
            _ => schemas::signals(&signal_columns),
        };
        let text = serde_json::to_vec(&schema_json).expect("a schema serialises");
        let schema_id = writer
            .add_schema(schema, "jsonschema", &text)
            .map_err(mcap_error)?;
        let id = writer
            .add_channel(schema_id, topic, "json", &BTreeMap::new())
            .map_err(mcap_error)?;
        channels.insert(topic, id);
    }
    let mut counts: BTreeMap<String, u64> = BTreeMap::new();
    let mut put = |topic: &str, at: u64, message: &Value| -> Result<(), McapExportError> {
        let count = counts.entry(topic.to_string()).or_insert(0);
        let header = mcap::records::MessageHeader {
            channel_id: channels[topic],
            sequence: u32::try_from(*count).unwrap_or(u32::MAX),
            log_time: at,
            publish_time: at,
        };
        *count += 1;
        let bytes = serde_json::to_vec(message).expect("a message serialises");
        writer
            .write_to_known_channel(&header, &bytes)
            .map_err(mcap_error)
    };

    // The static scene at the first row.
    let first = ns[0];
    let mover_note = if recorded.is_empty() {
        "drawn at its start: the trajectory records no pose of it"
    } else {
        "at its recorded pose"
    };
    let mut scene = Vec::new();
    if rapier && let Some(a) = &desc.arena {
        scene.push(messages::arena(first, a));
    }
    for (i, o) in obstacles.iter().enumerate() {
        scene.push(messages::obstacle(first, o, i, None, mover_note));
    }
    if let Some((at, tolerance)) = scenario.goal_point() {
        scene.push(messages::goal(first, at, tolerance));
    }
    scene.push(messages::robot(first, &desc.chassis));
    put("/world", first, &messages::scene_update(scene))?;

    let (x, y, theta) = (
        run.column("x").expect("checked"),
        run.column("y").expect("checked"),
        run.column("theta").expect("checked"),
    );
    let mut next_plan = 0;
    for (row, &at) in ns.iter().enumerate() {
        while let Some(p) = plans.get(next_plan) {
            let plan_ns = nanoseconds(p.time).unwrap_or(0);
            if plan_ns > at {
                break;
            }
            put("/plan", plan_ns, &messages::plan(plan_ns, p))?;
            next_plan += 1;
        }
        put(
            "/robot/pose",
            at,
            &messages::frame_transform(at, x[row], y[row], theta[row]),
        )?;
        if !ranges.is_empty() {
            let scan: Vec<f64> = ranges.iter().map(|r| r[row]).collect();
            put(
                "/scan",
                at,
                &messages::laser_scan(at, desc.sensors.fov, &scan),
            )?;
        }
        if !recorded.is_empty() {
            let movers = recorded
                .iter()
                .map(|&(i, mx, my)| {
                    messages::obstacle(at, &obstacles[i], i, Some([mx[row], my[row]]), mover_note)
                })
                .collect();
            put("/world", at, &messages::scene_update(movers))?;
        }
        let mut signals = serde_json::Map::new();
        signals.insert("timestamp".into(), messages::time(at));
        for name in &signal_columns {
            let v = run.column(name).expect("a column of the run")[row];
            signals.insert((*name).into(), serde_json::json!(v));
        }
        put("/signals", at, &Value::Object(signals))?;
    }
    for p in &plans[next_plan..] {
        let plan_ns = nanoseconds(p.time).unwrap_or(last);
        put("/plan", plan_ns, &messages::plan(plan_ns, p))?;
    }
    if let Some(g) = &grid {
        put("/map", last, g)?;
    }
    writer.finish().map_err(mcap_error)?;
    writer
        .into_inner()
        .into_inner()
        .commit()
        .map_err(WriteError::at(path))?;
    Ok(ExportSummary {
        path: path.into(),
        messages: counts,
    })
}
