//! One closed-loop run as a library call: [`simulate`] runs a resolved scenario with the given
//! controllers and writes into a results directory
//!
//! - `trajectory.csv` or `trajectory.arrow` ([`crate::trajectory`]: a row every `record_every`
//!   steps, by default every [`DEFAULT_OUTPUT_INTERVAL`], with range columns for a plant with
//!   range sensors; the summary's ISE is summed over every step whatever the interval);
//! - `summary.json`: the [`SimulationSummary`] (ISE_v, ISE_θ of eq. 27–28, the final state,
//!   collisions, clearance, the goal verdict, every controller parameter);
//! - `scenario.toml` ([`SCENARIO_FILE`], unless the request says otherwise): the scenario as
//!   run, so `fopid plot --dir` and a rerun need nothing else;
//! - `navigation.json` ([`NAVIGATION_FILE`], navigated runs only): every plan and the final
//!   map, drawn by the XY plot;
//!
//! each atomically (temp file + rename, so an error leaves nothing half-written). The same
//! [`SimulationSummary`] is returned typed: no caller reads the JSON back.
use std::path::Path;
use std::time::Instant;

use serde::Serialize;
use serde_json::Value;

use crate::master::{
    self, Controllers, GoalOutcome, Ise, MasterError, RunOptions, RunSummary, Stop,
};
use crate::trajectory::{TrajectoryFormat, TrajectorySink};
use fopid_output::{AtomicFile, WriteError, write_atomic};
use fopid_robot::gains::parameters_json;
use fopid_robot::plant::ContactSummary;
use fopid_robot::scenario::{PlantKind, ResolvedScenario, ScenarioError, whole_steps};

/// The default time between trajectory rows, s: 10 ms resolves every plot of a run (the
/// loops' transients last tenths of a second) at a tenth of the rows of a 1 ms step. Every
/// step is recorded only when asked (an output interval equal to the communication step).
pub const DEFAULT_OUTPUT_INTERVAL: f64 = 0.01;

/// Steps between trajectory rows for an output interval of `interval` s with communication
/// step `h`. `None`: [`DEFAULT_OUTPUT_INTERVAL`], rounded down to a whole number of steps
/// (every step when h is longer). A given interval must be a whole number of steps
/// ([`whole_steps`]).
pub fn record_every(interval: Option<f64>, h: f64) -> Result<u64, SimulationError> {
    let Some(s) = interval else {
        return Ok(((DEFAULT_OUTPUT_INTERVAL / h) * (1.0 + 1e-9))
            .floor()
            .max(1.0) as u64);
    };
    whole_steps(s, h).ok_or(SimulationError::OutputInterval {
        interval: s,
        communication_step: h,
    })
}

/// The file of a navigated run's plans and final map ([`fopid_navigation::NavigationRecord`]),
/// which the XY plot draws.
pub const NAVIGATION_FILE: &str = "navigation.json";

/// The scenario a results directory was made from, as run: `fopid plot --dir DIR` reads it
/// back.
pub const SCENARIO_FILE: &str = "scenario.toml";

/// What stops a simulation.
#[derive(Debug, thiserror::Error)]
pub enum SimulationError {
    /// The closed loop cannot be built or a step failed.
    #[error("simulating scenario {scenario}: {source}")]
    Master {
        /// Scenario name.
        scenario: String,
        /// The master's error.
        #[source]
        source: MasterError,
    },
    /// The scenario cannot be written back as TOML.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// An output file or directory cannot be written.
    #[error(transparent)]
    Io(#[from] WriteError),
    /// The output interval is not a positive multiple of the communication step.
    #[error(
        "output interval {interval} s must be a positive multiple of the communication step \
         {communication_step} s"
    )]
    OutputInterval {
        /// The interval asked for, s.
        interval: f64,
        /// h, s.
        communication_step: f64,
    },
}

/// One run to do.
#[derive(Debug)]
pub struct SimulationRequest<'a> {
    /// The scenario, resolved (gains laid over, plant chosen).
    pub resolved: &'a ResolvedScenario,
    /// The controllers: in-process or an FMU.
    pub controllers: &'a Controllers,
    /// How the controllers are named in the summary (`in-process`, `fmu:PATH`).
    pub controllers_label: String,
    /// A trajectory row every this many steps (≥ 1, see [`record_every`]), plus the final
    /// time.
    pub record_every: u64,
    /// The trajectory's file format.
    pub format: TrajectoryFormat,
    /// Write the scenario as run into [`SCENARIO_FILE`] (a caller that keeps its own input
    /// scenario there, with the gains in a file beside it, says no).
    pub write_scenario: bool,
}

/// The final plant state in a summary.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct FinalState {
    /// x, m.
    pub x: f64,
    /// y, m.
    pub y: f64,
    /// Heading θ, rad.
    pub theta: f64,
    /// Speed v, m/s.
    pub v: f64,
    /// Yaw rate ω, rad/s.
    pub omega: f64,
}

/// The first collision of a run.
#[derive(Debug, Clone, Serialize)]
pub struct FirstCollision {
    /// When, s.
    pub time: f64,
    /// With which obstacle.
    pub obstacle: String,
}

/// What a run did: `summary.json` (written with sorted keys).
#[derive(Debug, Clone, Serialize)]
pub struct SimulationSummary {
    /// Scenario name.
    pub scenario: String,
    /// The plant.
    pub plant: PlantKind,
    /// `in-process` or `fmu:PATH`.
    pub controllers: String,
    /// Simulated time T, s.
    pub duration: f64,
    /// h, s.
    pub communication_step: f64,
    /// Steps done.
    pub steps: u64,
    /// ISE_v and ISE_θ (eq. 27).
    #[serde(flatten)]
    pub ise_terms: Ise,
    /// ISE_v + ISE_θ.
    pub ise: f64,
    /// Distance of the final position from the reference's final point, m.
    pub final_position_error: Option<f64>,
    /// Largest |u_r|, |u_l|.
    pub max_abs_u: f64,
    /// The run diverged.
    pub diverged: bool,
    /// Why the run stopped early, or why the goal was missed.
    pub reason: Option<String>,
    /// When the run stopped early, s.
    pub stop_time: Option<f64>,
    /// The final plant state.
    #[serde(rename = "final")]
    pub final_state: FinalState,
    /// Collision-start events (plants with obstacles only).
    pub collisions: Option<u64>,
    /// How many of `collisions` were passive: a moving obstacle touched the robot standing
    /// still (`rapier_world::PASSIVE_SPEED`). Only in a world with moving obstacles: the key is
    /// absent otherwise, so that static runs' summaries keep their keys.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub passive_collisions: Option<u64>,
    /// The first of them.
    pub first_collision: Option<FirstCollision>,
    /// Minimum clearance between chassis and obstacles, m (plants with obstacles only).
    pub min_clearance: Option<f64>,
    /// The avoidance layer's safety margin, m (when on).
    pub safety_margin: Option<f64>,
    /// The goal reached (scenarios with a goal only).
    pub goal_reached: Option<bool>,
    /// The goal verdict.
    pub goal: Option<GoalOutcome>,
    /// What the navigator did (navigated runs only): planned and travelled length, replans,
    /// recoveries, explored area, the plans.
    pub navigation: Option<fopid_navigation::NavigationSummary>,
    /// Wall time of the step loop (CSV writing included), s.
    pub wall_seconds: f64,
    /// Its rate, 1/s.
    pub steps_per_second: f64,
    /// Every FMU parameter of the velocity loop.
    pub velocity: Value,
    /// Every FMU parameter of the azimuth loop.
    pub azimuth: Value,
}

impl SimulationSummary {
    /// The summary of a finished run.
    pub fn new(
        resolved: &ResolvedScenario,
        controllers: &str,
        s: &RunSummary,
        wall_seconds: f64,
    ) -> SimulationSummary {
        let (diverged, reason, stop_time) = match &s.stop {
            Stop::Completed => (false, None, None),
            Stop::Diverged { time, reason } => (true, Some(reason.clone()), Some(*time)),
            Stop::CostBound { time } => (false, Some("cost bound exceeded".into()), Some(*time)),
            Stop::GoalHeld { time } => (false, Some("goal held".into()), Some(*time)),
            Stop::Unreachable { time, reason } => (
                false,
                Some(format!("goal unreachable: {reason}")),
                Some(*time),
            ),
        };
        let o = &s.final_outputs;
        let sc = &resolved.scenario;
        let contacts: Option<&ContactSummary> = s.contacts.as_ref();
        SimulationSummary {
            scenario: sc.name.clone(),
            plant: sc.plant,
            controllers: controllers.to_string(),
            duration: sc.duration,
            communication_step: sc.communication_step,
            steps: s.steps,
            ise_terms: Ise::from(s),
            ise: s.ise,
            final_position_error: s.final_position_error,
            max_abs_u: s.max_abs_u,
            diverged,
            reason: reason.or_else(|| s.goal.as_ref().and_then(|g| g.reason.clone())),
            stop_time,
            final_state: FinalState {
                x: o.x,
                y: o.y,
                theta: o.theta,
                v: o.v,
                omega: o.omega,
            },
            collisions: contacts.map(|c| c.collisions),
            passive_collisions: contacts.and_then(|c| c.passive_collisions),
            first_collision: contacts.and_then(|c| c.first_collision.as_ref()).map(
                |(time, name)| FirstCollision {
                    time: *time,
                    obstacle: name.clone(),
                },
            ),
            min_clearance: contacts.map(|c| c.min_clearance).filter(|c| c.is_finite()),
            safety_margin: sc.avoidance.map(|a| a.safety_margin),
            goal_reached: s.goal.as_ref().map(|g| g.reached),
            goal: s.goal.clone(),
            navigation: s.navigation.clone(),
            wall_seconds,
            steps_per_second: s.steps as f64 / wall_seconds,
            velocity: parameters_json(&resolved.velocity),
            azimuth: parameters_json(&resolved.azimuth),
        }
    }
}

/// The result of [`simulate`].
#[derive(Debug, Clone)]
pub struct SimulationOutcome {
    /// The summary (also in `summary.json`).
    pub summary: SimulationSummary,
    /// The master's own summary of the run.
    pub run: RunSummary,
}

/// Run `request` and write its results into `out` (which must exist); see the module docs.
pub fn simulate(
    request: &SimulationRequest<'_>,
    out: &Path,
) -> Result<SimulationOutcome, SimulationError> {
    let resolved = request.resolved;
    let master_error = |source| SimulationError::Master {
        scenario: resolved.scenario.name.clone(),
        source,
    };
    let mut master = master::from_scenario(resolved, request.controllers).map_err(master_error)?;

    let csv_path = out.join(request.format.file_name());
    let file = AtomicFile::create(&csv_path).map_err(WriteError::at(&csv_path))?;
    let rays = master.plant().sensing().map_or(0, |s| s.ranges.len());
    let mut csv =
        TrajectorySink::new(request.format, file, rays).map_err(WriteError::at(&csv_path))?;
    let start = Instant::now();
    let run = master
        .run_observed(
            RunOptions {
                record_every: request.record_every,
                cost_bound: None,
                goal_hold: None,
            },
            // The error names the file being written (not only its temporary sibling).
            &mut |r, plant| {
                csv.write(r, plant).map_err(|source| {
                    let kind = source.kind();
                    let path = csv_path.clone();
                    std::io::Error::new(kind, WriteError { path, source })
                })
            },
        )
        .map_err(master_error)?;
    let wall_seconds = start.elapsed().as_secs_f64();

    let summary = SimulationSummary::new(resolved, &request.controllers_label, &run, wall_seconds);
    // Through a JSON value: keys sorted, as every summary of this program.
    let value = serde_json::to_value(&summary).expect("a summary serialises to JSON");
    let json_text = serde_json::to_string_pretty(&value).expect("JSON values print") + "\n";
    let scenario_text = if request.write_scenario {
        Some(resolved.scenario.to_toml()?)
    } else {
        None
    };
    csv.into_inner()
        .and_then(AtomicFile::commit)
        .map_err(WriteError::at(&csv_path))?;
    // A trajectory of the other format from an earlier run would be read as this one's.
    for other in [TrajectoryFormat::Csv, TrajectoryFormat::Arrow] {
        let stale = out.join(other.file_name());
        if other != request.format && stale.exists() {
            std::fs::remove_file(&stale).map_err(WriteError::at(&stale))?;
        }
    }
    let json_path = out.join("summary.json");
    write_atomic(&json_path, json_text).map_err(WriteError::at(&json_path))?;
    if let Some(nav) = &run.navigation {
        let record = fopid_navigation::NavigationRecord::from(nav);
        let text = serde_json::to_string(&record).expect("the record serialises") + "\n";
        let path = out.join(NAVIGATION_FILE);
        write_atomic(&path, text).map_err(WriteError::at(&path))?;
    }
    if let Some(text) = scenario_text {
        let scenario_path = out.join(SCENARIO_FILE);
        write_atomic(&scenario_path, text).map_err(WriteError::at(&scenario_path))?;
    }
    Ok(SimulationOutcome { summary, run })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The default is 10 ms in whole steps (rounded down, at least one step); a given interval
    /// must be a positive whole number of steps.
    #[test]
    fn output_intervals_are_whole_numbers_of_steps() {
        assert_eq!(record_every(None, 0.001).unwrap(), 10);
        assert_eq!(record_every(None, 0.003).unwrap(), 3);
        assert_eq!(record_every(None, 0.0025).unwrap(), 4);
        assert_eq!(record_every(None, 0.05).unwrap(), 1);
        assert_eq!(record_every(Some(0.001), 0.001).unwrap(), 1);
        assert_eq!(record_every(Some(60.0), 0.001).unwrap(), 60_000);
        for bad in [0.0015, 0.0, -0.01, f64::NAN, 0.0004] {
            let e = record_every(Some(bad), 0.001).unwrap_err().to_string();
            assert!(
                e.contains("positive multiple of the communication step 0.001"),
                "{e}"
            );
        }
    }
}
