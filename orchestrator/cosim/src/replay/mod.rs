//! `replay.html`: a results directory of `fopid simulate --out DIR` as one self-contained web
//! page that plays the run (docs/replay.md). Every script and style is inlined (`page.html`,
//! `replay.css`, `replay.js` beside this file), the run is embedded as JSON, and the page
//! loads nothing: it opens from disk (`file://`) in any browser.
//!
//! What the page draws, at the time of a slider with play/pause and speed: the arena, the
//! obstacles (the moving ones at their centres, [`movers`]), the goal, the robot's true
//! footprint (the scenario's disc or box) and its trail, the latest scan's rays from the pose
//! it was cast from, the sensed map as the scans reveal it, the plan in force and a mark at
//! each replan, the first contact; below, linked time plots of the trajectory's columns
//! (tracking errors, v, θ, ω, both wheel inputs, the nearest range reading) with a cursor at
//! the slider's time; a click on a plot seeks there.
//!
//! The rows are decimated for display ([`data::MAX_DISPLAY_ROWS`]; the pose keeps every bit,
//! the plotted signals 4 significant digits); every event is kept at its recorded time: the
//! plans of `navigation.json`, the scans (cast on `[world.sensors] rate`'s schedule), the
//! first contact of `summary.json`.
//!
//! For tests, the page exposes `window.replay`: `seek(t)`, `state()` (`{t, x, y, theta,
//! row_time, plan_index, plan_time, plan_reason, replans, scan_index, scan_time, map_cells,
//! movers, contact}`), `play()`, `pause()`, `speed(s)`, `data` (the embedded JSON) and `timing`
//! (`{script_start, ready}`, ms since the navigation began).
mod data;
mod movers;

use std::path::{Path, PathBuf};

use serde_json::Value;

use crate::run_record::read_file;
pub use crate::run_record::{RunRecord, RunRecordError};
pub use data::{MAX_DISPLAY_ROWS, PLOTS, scan_times};
use fopid_output::{WriteError, write_atomic};
use fopid_robot::scenario::Scenario;
pub use movers::{MoverTrack, mover_tracks};

/// The file written into the results directory.
pub const REPLAY_FILE: &str = "replay.html";

/// The page's template: `/*STYLE*/`, `/*SCRIPT*/`, `/*DATA*/` and `TITLE` are filled in.
const PAGE: &str = include_str!("page.html");
const STYLE: &str = include_str!("replay.css");
const SCRIPT: &str = include_str!("replay.js");

/// Why a replay page cannot be written; each names the directory or file at fault.
#[derive(Debug, thiserror::Error)]
pub enum ReplayError {
    /// The results directory cannot be read ([`RunRecord::read`]), or a file's contents
    /// cannot be used ([`RunRecordError::Data`]).
    #[error(transparent)]
    Record(#[from] RunRecordError),
    /// The scenario's world cannot be rebuilt for the movers' poses.
    #[error("rebuilding the world of scenario {scenario} for its moving obstacles: {source}")]
    World {
        /// The scenario.
        scenario: String,
        /// The world's error.
        #[source]
        source: rapier_world::WorldError,
    },
    /// The page cannot be written or moved into place.
    #[error(transparent)]
    Write(#[from] WriteError),
}

/// What [`write_replay`] wrote.
#[derive(Debug, Clone)]
pub struct ReplaySummary {
    /// The page.
    pub path: PathBuf,
    /// Its size, bytes.
    pub bytes: usize,
    /// Trajectory rows in the results directory.
    pub source_rows: usize,
    /// Rows embedded (every `stride`-th and the rows at the events).
    pub rows: usize,
    /// The decimation stride.
    pub stride: usize,
}

/// The page of `run` (of `scenario`; `summary` the directory's `summary.json` if any) as HTML
/// text, with the count of rows embedded and the stride.
pub fn replay_html(
    run: &RunRecord,
    scenario: &Scenario,
    summary: Option<&Value>,
) -> Result<(String, usize, usize), ReplayError> {
    let time = run.column("time").expect("RunRecord::read checks time");
    if let Some(row) = time
        .windows(2)
        .position(|w| w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater))
    {
        return Err(RunRecordError::Data {
            path: run.trajectory.clone(),
            message: format!(
                "row {}: time {} s is not after the row before ({} s)",
                row + 2,
                time[row + 1],
                time[row]
            ),
        }
        .into());
    }
    let mut events: Vec<f64> = run
        .navigation
        .as_ref()
        .map(|n| n.plans.iter().map(|p| p.time).collect())
        .unwrap_or_default();
    if let Some(t) = summary.and_then(|s| s["first_collision"]["time"].as_f64()) {
        events.push(t);
    }
    let (rows, stride) = data::display_rows(time, &events);
    let times: Vec<f64> = rows.iter().map(|&i| time[i]).collect();
    let tracks = mover_tracks(scenario, &times).map_err(|source| ReplayError::World {
        scenario: scenario.name.clone(),
        source,
    })?;
    let json = data::replay_data(run, scenario, summary, &tracks, &rows, stride);
    // Inside <script>, "</" would end the element: JSON allows "<\/" for it.
    let text = serde_json::to_string(&json)
        .expect("the data serialises")
        .replace("</", "<\\/");
    let title = format!("{} — fopid replay", scenario.name)
        .replace('&', "&amp;")
        .replace('<', "&lt;");
    let html = PAGE
        .replace("TITLE", &title)
        .replace("/*STYLE*/", STYLE)
        .replace("/*SCRIPT*/", SCRIPT)
        .replacen("/*DATA*/", &text, 1);
    Ok((html, rows.len(), stride))
}

/// Read `dir` ([`RunRecord::read`] and `summary.json` if present) and write `dir/replay.html`
/// for the run of `scenario`, atomically.
pub fn write_replay(dir: &Path, scenario: &Scenario) -> Result<ReplaySummary, ReplayError> {
    let run = RunRecord::read(dir)?;
    let summary_path = dir.join("summary.json");
    let summary: Option<Value> = if summary_path.is_file() {
        let bytes = read_file(&summary_path)?;
        Some(
            serde_json::from_slice(&bytes).map_err(|e| RunRecordError::Data {
                path: summary_path.clone(),
                message: format!("not JSON: {e}"),
            })?,
        )
    } else {
        None
    };
    let (html, rows, stride) = replay_html(&run, scenario, summary.as_ref())?;
    let path = dir.join(REPLAY_FILE);
    let bytes = html.len();
    write_atomic(&path, html).map_err(WriteError::at(&path))?;
    Ok(ReplaySummary {
        path,
        bytes,
        source_rows: run.columns[0].1.len(),
        rows,
        stride,
    })
}
