//! The scenario table `[navigation]` and what a navigated run reports.
//!
//! Navigation is **on** for a scenario with a waypoint reference, an `[avoidance]` table and
//! the rapier plant (an obstacle scenario written before this table existed navigates without
//! edits), or with a `[navigation]` table; `enabled = false` turns it off. The paper's five experiments and
//! obstacle-free scenarios have neither, so they run exactly as before.
use serde::{Deserialize, Serialize};

use super::grid::DEFAULT_RESOLUTION;
use crate::range_check::{OutOfRange, check_range};

/// Where the navigator's map comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum MapSource {
    /// Built online from the range scans (log-odds, unknown cells free): a real robot's case.
    #[default]
    Sensed,
    /// Rasterised from the scenario's world at the start.
    Known,
}

impl MapSource {
    /// The name as written in TOML.
    pub fn name(self) -> &'static str {
        match self {
            MapSource::Sensed => "sensed",
            MapSource::Known => "known",
        }
    }
}

/// Scenario table `[navigation]`: map, planner, path follower and recovery. The defaults work
/// for the paper's 0.84 m disc robot and for a 0.51 × 0.43 m box robot.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NavigationSpec {
    /// Navigate (default true when the table or `[avoidance]` is present).
    pub enabled: bool,
    /// `"sensed"` (default) or `"known"`.
    pub map: MapSource,
    /// Cell size of the map, m (default 0.05).
    pub resolution: f64,
    /// Extra clearance the planner prefers beyond the footprint and its margin, m: closer than
    /// this a cell costs more (the inflation cost; default 0.3).
    pub inflation: f64,
    /// Weight of the inflation cost, 1/m (default 2).
    pub inflation_weight: f64,
    /// Distance of the pure-pursuit point ahead on the path, m (default 0.5).
    pub lookahead: f64,
    /// A path vertex turning by more than this is taken by stopping and turning in place,
    /// degrees (default 30).
    pub turn_in_place_deg: f64,
    /// Largest number of replans per second (default 2).
    pub replan_rate: f64,
    /// Time without progress after which the robot recovers, s (default 8).
    pub stall_time: f64,
    /// Progress that counts, m: the remaining path must shrink by this within `stall_time`
    /// (default 0.15).
    pub progress_distance: f64,
    /// How far a recovery backs off along the travelled path, m (default 0.3).
    pub backoff_distance: f64,
    /// Heading bins of the box robot's planner, a multiple of 8 (default 8).
    pub heading_bins: usize,
    /// The safety checks against the newest scan and the map: the last check's slow-down and
    /// stop, the box's predicted motion, the check behind a back-off, and the admissibility
    /// check on every command (default true; `false` only to see what they prevent).
    pub safety_check: bool,
    /// Predict the tracked moving obstacles at constant velocity: in the admissibility check
    /// (their discs at the same time along the swept motion) and in giving way to them
    /// (waiting, yielding, replanning around their swept region) (default true; `false` only
    /// to see what the prediction prevents). Tracking and keeping movers out of the map stay.
    pub predict_motion: bool,
}

impl Default for NavigationSpec {
    fn default() -> Self {
        NavigationSpec {
            enabled: true,
            map: MapSource::Sensed,
            resolution: DEFAULT_RESOLUTION,
            inflation: 0.3,
            inflation_weight: 2.0,
            lookahead: 0.5,
            turn_in_place_deg: 30.0,
            replan_rate: 2.0,
            stall_time: 8.0,
            progress_distance: 0.15,
            backoff_distance: 0.3,
            heading_bins: 8,
            safety_check: true,
            predict_motion: true,
        }
    }
}

/// A bad `[navigation]` value (section `navigation`); the message names the key.
pub type NavigationError = OutOfRange;

impl NavigationSpec {
    /// Check every value.
    pub fn validate(&self) -> Result<(), NavigationError> {
        let check =
            |name, value, ok, expected| check_range("navigation", name, value, ok, expected);
        let s = self;
        check(
            "resolution",
            s.resolution,
            (0.005..=1.0).contains(&s.resolution),
            "in [0.005, 1] m",
        )?;
        check("inflation", s.inflation, s.inflation >= 0.0, "≥ 0 m")?;
        check(
            "inflation_weight",
            s.inflation_weight,
            s.inflation_weight >= 0.0,
            "≥ 0 per m",
        )?;
        check("lookahead", s.lookahead, s.lookahead > 0.0, "> 0 m")?;
        check(
            "turn_in_place_deg",
            s.turn_in_place_deg,
            s.turn_in_place_deg > 0.0 && s.turn_in_place_deg <= 90.0,
            "in (0, 90] degrees",
        )?;
        check(
            "replan_rate",
            s.replan_rate,
            s.replan_rate > 0.0,
            "> 0 per second",
        )?;
        check("stall_time", s.stall_time, s.stall_time > 0.0, "> 0 s")?;
        check(
            "progress_distance",
            s.progress_distance,
            s.progress_distance > 0.0,
            "> 0 m",
        )?;
        check(
            "backoff_distance",
            s.backoff_distance,
            s.backoff_distance >= 0.0,
            "≥ 0 m",
        )?;
        if !(s.heading_bins >= 8 && s.heading_bins.is_multiple_of(8) && s.heading_bins <= 64) {
            return Err(NavigationError {
                section: "navigation",
                name: "heading_bins",
                value: s.heading_bins.to_string(),
                expected: "a multiple of 8 from 8 to 64",
            });
        }
        Ok(())
    }
}

/// One plan the navigator made: when, why and the smoothed path.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlanRecord {
    /// t_n of the plan, s.
    pub time: f64,
    /// Why it was made: `"start"`, `"blocked"`, `"recovery"`.
    pub reason: String,
    /// The way points [x, y], m (the direct segment to the target when it is clear).
    pub points: Vec<[f64; 2]>,
    /// Its length, m.
    pub length: f64,
}

/// What a navigated run reports (`navigation` of `summary.json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct NavigationSummary {
    /// `"sensed"` or `"known"`.
    pub map: &'static str,
    /// Length of the first plan to the final goal from the start, m (the straight line when it
    /// was clear).
    pub planned_length: f64,
    /// Length of the path the robot travelled, m (sum of the position increments).
    pub travelled_length: f64,
    /// Plans made after the first one.
    pub replans: u64,
    /// Recoveries (rotate, back off, clear, replan) started.
    pub recoveries: u64,
    /// Steps at which the admissibility check vetoed the command (the robot stopped driving,
    /// or stood, instead).
    pub safety_vetoes: u64,
    /// Cells observed (free or occupied) times the cell area, m² (sensed map only).
    pub explored_area: Option<f64>,
    /// Tracks that became moving obstacles (absent from `summary.json` when 0).
    #[serde(skip_serializing_if = "is_zero")]
    pub movers: u64,
    /// Times the robot began to wait for a moving obstacle (absent when 0).
    #[serde(skip_serializing_if = "is_zero")]
    pub mover_waits: u64,
    /// Why the goal cannot be reached, when the map proves it (`None` otherwise).
    pub unreachable: Option<String>,
    /// Every plan, first to last (in `navigation.json`, not in `summary.json`).
    #[serde(skip)]
    pub plans: Vec<PlanRecord>,
    /// The map at the end of the run (in `navigation.json`).
    #[serde(skip)]
    pub final_map: MapCells,
}

fn is_zero(n: &u64) -> bool {
    *n == 0
}

/// The occupied cells of a map, as `navigation.json` stores them for the XY plot.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct MapCells {
    /// Cell size, m.
    pub resolution: f64,
    /// Centres [x, y] of the occupied cells, m.
    pub occupied: Vec<[f64; 2]>,
}

/// `navigation.json` of a navigated run: every plan and the final map, for the XY plot.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct NavigationRecord {
    /// `"sensed"` or `"known"`.
    pub map: String,
    /// Every plan, first to last.
    pub plans: Vec<PlanRecord>,
    /// The final map.
    pub final_map: MapCells,
}

impl From<&NavigationSummary> for NavigationRecord {
    fn from(s: &NavigationSummary) -> Self {
        NavigationRecord {
            map: s.map.to_string(),
            plans: s.plans.clone(),
            final_map: s.final_map.clone(),
        }
    }
}
