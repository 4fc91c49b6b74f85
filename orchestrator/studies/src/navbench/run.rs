//! Running the benchmark: each (world, map mode) as an in-process co-simulation in parallel,
//! with its score ([`RunRecord`]), progress reports and the whole benchmark's result
//! ([`NavbenchReport`]).
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use std::collections::HashMap;

use rayon::prelude::*;
use serde::Serialize;

use super::difficulty::{Difficulty, DifficultyBin, bin, difficulty_rank};
use super::{
    GeneratedWorld, NavbenchError, NavbenchRequest, RECORD_INTERVAL, RobotClass, TOP_SPEED, Tier,
    cruise_speed, generate, scenario_for, template_for,
};
use fopid_cosim::master::{self, Controllers, RunOptions, Stop};
use fopid_navigation::MapSource;
use fopid_robot::scenario::Scenario;

/// How long a run holds the goal within its tolerance before it ends, s.
pub const GOAL_HOLD: f64 = 1.0;

/// BARN's navigation score of a run (Perille et al. 2020; the BARN Challenge's metric):
/// success · OT / clip(T, 2·OT, 8·OT), T the time to goal and OT the optimal traversal time,
/// the optimal length at the top speed ([`TOP_SPEED`]). It is 0 for a failed run and at most
/// 1/2, reached by arriving within 2·OT. At a cruise speed c ≤ TOP_SPEED/2 it is at most
/// c/TOP_SPEED: the optimal path at c takes OT·TOP_SPEED/c.
pub fn navigation_score(success: bool, time_to_goal: f64, optimal_time: f64) -> f64 {
    if !success {
        return 0.0;
    }
    optimal_time / time_to_goal.clamp(2.0 * optimal_time, 8.0 * optimal_time)
}

/// One run of the benchmark.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunRecord {
    /// The world's id.
    pub world: String,
    /// The robot class.
    pub class: RobotClass,
    /// The tier.
    pub tier: Tier,
    /// The map mode.
    pub mode: MapSource,
    /// The world's label.
    pub solvable: bool,
    /// The world's optimal length, m (solvable worlds).
    pub optimal_length: Option<f64>,
    /// The run's time limit, s.
    pub time_limit: f64,
    /// The verdict (see the module doc): a robot-caused collision fails a run, a passive one
    /// does not.
    pub success: bool,
    /// The goal was reached (within the tolerance at the time limit).
    pub reached: bool,
    /// Time to goal: from when the robot stayed within the tolerance, s.
    pub reached_at: Option<f64>,
    /// Final distance to the goal, m.
    pub final_distance: Option<f64>,
    /// The navigator reported the goal unreachable.
    pub unreachable_reported: bool,
    /// Its reason.
    pub unreachable_reason: Option<String>,
    /// How the run ended: `goal held` (for [`GOAL_HOLD`]), `completed` (at the time limit),
    /// `unreachable`, `diverged`, `cost bound` or `error`.
    pub stop: &'static str,
    /// Collision-start events (robot-caused and passive).
    pub collisions: u64,
    /// Of them, passive: a mover touching the robot while it stood still (only in a world with
    /// movers; `rapier_world::PASSIVE_SPEED`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub passive_collisions: Option<u64>,
    /// Smallest chassis–obstacle distance, m.
    pub min_clearance: Option<f64>,
    /// Length travelled, m: the navigator's figure, else summed over the recorded positions.
    pub travelled_length: f64,
    /// Travelled length / optimal length (runs that reached the goal of a solvable world).
    pub path_length_ratio: Option<f64>,
    /// Time to goal / (optimal length / cruise speed) (same runs).
    pub time_ratio: Option<f64>,
    /// BARN's navigation score ([`navigation_score`]; solvable worlds).
    pub navigation_score: Option<f64>,
    /// The world's difficulty tercile among the class's solvable worlds of the benchmark
    /// ([`difficulty_bins`]).
    pub difficulty: Option<DifficultyBin>,
    /// Plans after the first (navigated runs).
    pub replans: Option<u64>,
    /// Recoveries started (navigated runs).
    pub recoveries: Option<u64>,
    /// Wall-clock time of the run, s.
    pub wall_seconds: f64,
    /// Why the run could not go on (a master error), if it failed so.
    pub error: Option<String>,
    /// The recorded positions, every [`RECORD_INTERVAL`] (not in the JSON).
    #[serde(skip)]
    pub path: Vec<[f64; 2]>,
}

impl RunRecord {
    /// The record of a run of `world` in `mode` with the time limit `time_limit`, s, before
    /// anything is measured or scored: not a success, goal not reached, stop `error`, no
    /// collisions, nothing travelled, no path; [`run_one`] fills in what the run gave.
    pub fn unscored(world: &GeneratedWorld, mode: MapSource, time_limit: f64) -> RunRecord {
        RunRecord {
            world: world.id.clone(),
            class: world.class,
            tier: world.tier,
            mode,
            solvable: world.label.solvable,
            optimal_length: world.label.optimal_length,
            time_limit,
            success: false,
            reached: false,
            reached_at: None,
            final_distance: None,
            unreachable_reported: false,
            unreachable_reason: None,
            stop: "error",
            collisions: 0,
            passive_collisions: None,
            min_clearance: None,
            travelled_length: 0.0,
            path_length_ratio: None,
            time_ratio: None,
            navigation_score: None,
            difficulty: None,
            replans: None,
            recoveries: None,
            wall_seconds: 0.0,
            error: None,
            path: Vec::new(),
        }
    }

    /// The collisions the robot caused: all collision starts but the passive ones.
    pub fn robot_collisions(&self) -> u64 {
        self.collisions - self.passive_collisions.unwrap_or(0)
    }

    /// Whether the run's only contacts were passive (at least one, none robot-caused).
    pub fn passive_only(&self) -> bool {
        self.collisions > 0 && self.robot_collisions() == 0
    }
}

/// What [`run_worlds`] and [`generate_worlds`] report as they go.
#[derive(Debug, Clone, Copy)]
pub enum Progress<'a> {
    /// A world was generated (`done` of `total`).
    World {
        /// Worlds done.
        done: usize,
        /// Worlds to do.
        total: usize,
        /// The world.
        world: &'a GeneratedWorld,
    },
    /// A run finished (`done` of `total`).
    Run {
        /// Runs done.
        done: usize,
        /// Runs to do.
        total: usize,
        /// The run.
        run: &'a RunRecord,
    },
}

/// A progress callback (called from the worker threads).
pub type ProgressFn<'a> = &'a (dyn Fn(Progress<'_>) + Sync);

fn pool(threads: usize) -> Result<rayon::ThreadPool, NavbenchError> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| NavbenchError::ThreadPool(e.to_string()))
}

/// `work` on every job on a pool of `threads` threads, the results in the jobs' order; after
/// each job that succeeded, `report(done, total, &result)` with the count of jobs succeeded so
/// far (called from the worker threads). The first error in the jobs' order is returned.
fn in_parallel<J: Sync, R: Send>(
    threads: usize,
    jobs: &[J],
    work: impl Fn(&J) -> Result<R, NavbenchError> + Sync,
    report: impl Fn(usize, usize, &R) + Sync,
) -> Result<Vec<R>, NavbenchError> {
    let done = AtomicUsize::new(0);
    let total = jobs.len();
    pool(threads)?.install(|| {
        jobs.par_iter()
            .map(|job| {
                let result = work(job)?;
                let n = done.fetch_add(1, Ordering::Relaxed) + 1;
                report(n, total, &result);
                Ok(result)
            })
            .collect()
    })
}

/// Every world of the request, class by class, tier by tier, index by index (generated in
/// parallel; the result does not depend on the thread count).
pub fn generate_worlds(
    request: &NavbenchRequest,
    progress: ProgressFn<'_>,
) -> Result<Vec<GeneratedWorld>, NavbenchError> {
    request.validate()?;
    let jobs: Vec<(RobotClass, Tier, usize)> = request
        .classes
        .iter()
        .flat_map(|&c| {
            request
                .tiers
                .iter()
                .flat_map(move |&t| (0..request.worlds_per_tier).map(move |i| (c, t, i)))
        })
        .collect();
    in_parallel(
        request.threads,
        &jobs,
        |&(class, tier, index)| Ok(generate::generate(class, tier, request.seed, index)?),
        |done, total, world| {
            progress(Progress::World { done, total, world });
        },
    )
}

/// Run one world with one map mode (the scenario from [`scenario_for`]).
pub fn run_one(world: &GeneratedWorld, mode: MapSource, scenario: &Scenario) -> RunRecord {
    let cruise = cruise_speed(scenario).unwrap_or(f64::NAN);
    let started = Instant::now();
    let mut path = Vec::new();
    let outcome = scenario
        .clone()
        .resolve(&scenario.name)
        .map_err(|e| e.to_string())
        .and_then(|resolved| {
            let mut m = master::from_scenario(&resolved, &Controllers::InProcess)
                .map_err(|e| e.to_string())?;
            let every = (RECORD_INTERVAL / scenario.communication_step)
                .round()
                .max(1.0) as u64;
            m.run(
                RunOptions {
                    record_every: every,
                    cost_bound: None,
                    goal_hold: Some(GOAL_HOLD),
                },
                &mut |rec| {
                    path.push([rec.plant.x, rec.plant.y]);
                    Ok(())
                },
            )
            .map_err(|e| e.to_string())
        });
    let wall_seconds = started.elapsed().as_secs_f64();
    let recorded_length: f64 = path
        .windows(2)
        .map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]))
        .sum();
    let mut record = RunRecord {
        travelled_length: recorded_length,
        wall_seconds,
        path,
        ..RunRecord::unscored(world, mode, scenario.duration)
    };
    let summary = match outcome {
        Ok(s) => s,
        Err(e) => {
            record.error = Some(e);
            return record;
        }
    };
    record.stop = match &summary.stop {
        Stop::Completed => "completed",
        Stop::Diverged { .. } => "diverged",
        Stop::CostBound { .. } => "cost bound",
        Stop::GoalHeld { .. } => "goal held",
        Stop::Unreachable { .. } => "unreachable",
    };
    if let Some(g) = &summary.goal {
        record.reached = g.reached;
        record.reached_at = g.reached_at;
        record.final_distance = g.distance.is_finite().then_some(g.distance);
    }
    if let Some(c) = &summary.contacts {
        record.collisions = c.collisions;
        record.passive_collisions = c.passive_collisions;
        record.min_clearance = c.min_clearance.is_finite().then_some(c.min_clearance);
    }
    let stop_reason = match &summary.stop {
        Stop::Unreachable { reason, .. } => Some(reason.clone()),
        _ => None,
    };
    if let Some(n) = &summary.navigation {
        record.travelled_length = n.travelled_length;
        record.replans = Some(n.replans);
        record.recoveries = Some(n.recoveries);
        record.unreachable_reason = n.unreachable.clone();
    }
    record.unreachable_reason = record.unreachable_reason.take().or(stop_reason);
    record.unreachable_reported = record.unreachable_reason.is_some();
    if let (true, Some(optimal)) = (record.reached, world.label.optimal_length) {
        record.path_length_ratio = Some(record.travelled_length / optimal);
        record.time_ratio = record.reached_at.map(|t| t / (optimal / cruise));
    }
    record.success = record.robot_collisions() == 0
        && if world.label.solvable {
            record.reached
        } else {
            record.unreachable_reported
        };
    record.navigation_score = world.label.optimal_length.map(|optimal| {
        navigation_score(
            record.success,
            record.reached_at.unwrap_or(f64::INFINITY),
            optimal / TOP_SPEED,
        )
    });
    record
}

/// Every (world, mode) of the request: its scenario, built and validated before any run.
pub fn scenarios(
    request: &NavbenchRequest,
    worlds: &[GeneratedWorld],
) -> Result<Vec<(usize, MapSource, Scenario)>, NavbenchError> {
    let template = template_for(request)?;
    let mut out = Vec::with_capacity(worlds.len() * request.modes.len());
    for (k, world) in worlds.iter().enumerate() {
        for &mode in &request.modes {
            out.push((k, mode, scenario_for(world, mode, &template)?));
        }
    }
    Ok(out)
}

/// Run every (world, mode) of the request in parallel, the longest time limits first; the
/// records come back world by world, mode by mode (the request's order), each with its world's
/// difficulty tercile among `worlds` ([`difficulty_bins`]).
pub fn run_worlds(
    request: &NavbenchRequest,
    worlds: &[GeneratedWorld],
    progress: ProgressFn<'_>,
) -> Result<Vec<RunRecord>, NavbenchError> {
    request.validate()?;
    let mut jobs: Vec<(usize, (usize, MapSource, Scenario))> = scenarios(request, worlds)?
        .into_iter()
        .enumerate()
        .collect();
    jobs.sort_by(|a, b| {
        b.1.2
            .duration
            .total_cmp(&a.1.2.duration)
            .then(a.0.cmp(&b.0))
    });
    let mut runs: Vec<(usize, RunRecord)> = in_parallel(
        request.threads,
        &jobs,
        |(order, (k, mode, scenario))| Ok((*order, run_one(&worlds[*k], *mode, scenario))),
        |done, total, (_, run)| {
            progress(Progress::Run { done, total, run });
        },
    )?;
    runs.sort_by_key(|r| r.0);
    let bins = difficulty_bins(worlds);
    Ok(runs
        .into_iter()
        .map(|(_, mut r)| {
            r.difficulty = bins.get(&r.world).copied();
            r
        })
        .collect())
}

/// Each solvable world's difficulty tercile among its class's solvable worlds: the bin of
/// its [`difficulty_rank`] (BARN's five metrics, see [`super::difficulty`]), by world id.
pub fn difficulty_bins(worlds: &[GeneratedWorld]) -> HashMap<String, DifficultyBin> {
    let mut bins = HashMap::new();
    for class in RobotClass::ALL {
        let rated: Vec<(&GeneratedWorld, Difficulty)> = worlds
            .iter()
            .filter(|w| w.class == class)
            .filter_map(|w| w.difficulty.map(|d| (w, d)))
            .collect();
        let metrics: Vec<Difficulty> = rated.iter().map(|r| r.1).collect();
        for ((w, _), rank) in rated.iter().zip(difficulty_rank(&metrics)) {
            bins.insert(w.id.clone(), bin(rank));
        }
    }
    bins
}

/// A finished benchmark.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct NavbenchReport {
    /// What was asked.
    pub request: NavbenchRequest,
    /// The cruise speed of every run, m/s.
    pub cruise_speed: f64,
    /// Every world.
    pub worlds: Vec<GeneratedWorld>,
    /// Every run, world by world, mode by mode.
    pub runs: Vec<RunRecord>,
    /// Wall-clock time of the generation, s.
    pub generation_seconds: f64,
    /// Wall-clock time of the runs, s.
    pub run_seconds: f64,
}

/// Generate the worlds and run them all (no files written; see
/// [`super::report::write_report`]).
pub fn run(
    request: &NavbenchRequest,
    progress: ProgressFn<'_>,
) -> Result<NavbenchReport, NavbenchError> {
    let t0 = Instant::now();
    let worlds = generate_worlds(request, progress)?;
    let generation_seconds = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let runs = run_worlds(request, &worlds, progress)?;
    Ok(NavbenchReport {
        request: request.clone(),
        cruise_speed: cruise_speed(&template_for(request)?)?,
        worlds,
        runs,
        generation_seconds,
        run_seconds: t1.elapsed().as_secs_f64(),
    })
}
