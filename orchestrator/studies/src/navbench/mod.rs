//! `fopid navbench`: a navigation benchmark on generated worlds.
//!
//! 1. [`generate`]: seeded worlds in tiers ([`Tier`]) for each robot class ([`RobotClass`]),
//!    each labelled solvable or not, with its optimal path, by the planner on the true map.
//! 2. [`scenario_for`]: one scenario per (world, map mode), built from the built-in
//!    `square_obstacles` scenario as the template (its controller gains, waypoint reference
//!    settings, ground contact and avoidance settings): the rapier plant, the generated world,
//!    the class's robot, sensors and safety margin, the start pose, the goal with a 0.15 m
//!    tolerance, and `[navigation]` with the mode's map. Its time limit (the scenario's
//!    `duration`) is [`time_limit`]: 3 × the optimal length at the cruise speed plus 30 s,
//!    rounded up to whole seconds (for an unsolvable world the arena's perimeter stands in for
//!    the optimal length: proving it on a sensed map can take a tour of the arena).
//! 3. [`run_worlds`]: every (world, mode) in parallel (rayon), controllers in-process, the
//!    position recorded every [`RECORD_INTERVAL`]. A run succeeds when the goal is reached
//!    (within the tolerance at the time limit) without a collision; on an unsolvable world
//!    when the navigator reports the goal unreachable (the run stops as unreachable, or its
//!    navigation summary gives a reason) without a collision.
//! 4. [`report`]: `navbench.json`, `navbench.md`, `contact_sheet.svg` and `worlds/*.toml`.
//!
//! The classes ([`RobotClass`]): `disc`, the paper's robot (`RobotParameters::default()`, a
//! 0.42 m disc chassis, 4 m sensor range, safety margin 0.1 m); `box`, a 0.51 × 0.43 m box
//! robot (17 kg, wheel radius 0.098 m, track 0.37 m, 3.5 m sensor range, margin 0.05 m), read
//! from the built-in scenario [`BOX_TEMPLATE`]. Both have 72 rays all round.
pub mod generate;
pub mod report;

use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use rayon::prelude::*;
use serde::Serialize;

pub use generate::{GenerateError, GeneratedWorld, Label};

use fopid_cosim::master::{self, Controllers, RunOptions, Stop};
use fopid_navigation::avoidance::AvoidanceParams;
use fopid_navigation::{MapSource, NavigationSpec};
use fopid_robot::plant::{InitialState, RobotParameters};
use fopid_robot::reference::ReferenceSpec;
use fopid_robot::scenario::{GoalSpec, PlantKind, Scenario, ScenarioError};
use rapier_world::{Chassis, Environment, SensorParams};

/// The built-in scenario every benchmark scenario is made from.
pub const TEMPLATE: &str = "square_obstacles";

/// The built-in scenario that defines the box class: its robot, chassis, range sensors and
/// safety margin, and its controller tables (the template's gains with the azimuth output
/// limited to what the small robot's wheels can transmit without slipping; the derivation is
/// in that scenario's file).
pub const BOX_TEMPLATE: &str = "pillar_field_box";

/// Goal tolerance of every run, m.
pub const GOAL_TOLERANCE: f64 = 0.15;

/// Interval between recorded positions, s.
pub const RECORD_INTERVAL: f64 = 0.1;

/// Range rays of both classes: 72, every 5° (field of view 2π·71/72, as the built-ins' 36 rays
/// over 2π·35/36: the first and last ray 5° apart, not on top of each other).
pub const RAYS: usize = 72;

/// A tier of worlds (see [`generate`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Tier {
    /// Pillar fields grown by cellular automata.
    Pillars,
    /// Corridors with bends.
    Corridor,
    /// A wall across with a doorway off the straight line.
    Doorway,
    /// A U-shaped trap across the straight line.
    Trap,
    /// Circles, rotated boxes and convex polygons.
    Mixed,
    /// No path exists.
    Unsolvable,
}

impl Tier {
    /// Every tier, in the report's order.
    pub const ALL: [Tier; 6] = [
        Tier::Pillars,
        Tier::Corridor,
        Tier::Doorway,
        Tier::Trap,
        Tier::Mixed,
        Tier::Unsolvable,
    ];

    /// The name on the command line and in reports.
    pub fn name(self) -> &'static str {
        match self {
            Tier::Pillars => "pillars",
            Tier::Corridor => "corridor",
            Tier::Doorway => "doorway",
            Tier::Trap => "trap",
            Tier::Mixed => "mixed",
            Tier::Unsolvable => "unsolvable",
        }
    }

    /// Whether the tier's worlds have a path (all but `unsolvable`).
    pub fn solvable(self) -> bool {
        self != Tier::Unsolvable
    }
}

impl std::fmt::Display for Tier {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// A robot class of the benchmark.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum RobotClass {
    /// The paper's robot: a 0.42 m disc chassis.
    Disc,
    /// A 0.51 × 0.43 m box robot.
    Box,
}

impl RobotClass {
    /// Both classes.
    pub const ALL: [RobotClass; 2] = [RobotClass::Disc, RobotClass::Box];

    /// The name on the command line and in reports.
    pub fn name(self) -> &'static str {
        match self {
            RobotClass::Disc => "disc",
            RobotClass::Box => "box",
        }
    }

    /// The robot's parameters of eq. 9–11: the paper's (disc), or the `[robot]` table of
    /// [`BOX_TEMPLATE`] (box: M = 17 kg, r = 0.098 m, l = 0.185 m, the half of a 0.37 m track,
    /// Iv of a uniform 0.51 × 0.43 m plate; the derivation is in that file).
    pub fn robot(self) -> RobotParameters {
        match self {
            RobotClass::Disc => RobotParameters::default(),
            RobotClass::Box => box_template().robot,
        }
    }

    /// The chassis collider: a 0.42 m disc, or the `[world] chassis` of [`BOX_TEMPLATE`].
    pub fn chassis(self) -> Chassis {
        match self {
            RobotClass::Disc => Chassis::Disc { radius: 0.42 },
            RobotClass::Box => box_environment().chassis,
        }
    }

    /// The range sensors: [`RAYS`] rays all round with a 4 m range (disc), or the
    /// `[world.sensors]` of [`BOX_TEMPLATE`] (the same rays, 3.5 m range).
    pub fn sensors(self) -> SensorParams {
        match self {
            RobotClass::Disc => SensorParams {
                count: RAYS,
                fov: std::f64::consts::TAU * (RAYS - 1) as f64 / RAYS as f64,
                max_range: 4.0,
                // No noise, and the world's other sensor defaults.
                ..SensorParams::default()
            },
            RobotClass::Box => box_environment().sensors,
        }
    }

    /// The `[avoidance] safety_margin`, also the planner footprint's margin, m: 0.1 (disc), or
    /// that of [`BOX_TEMPLATE`].
    pub fn safety_margin(self) -> f64 {
        match self {
            RobotClass::Disc => 0.1,
            RobotClass::Box => {
                box_template()
                    .avoidance
                    .expect("the box template has an [avoidance] table")
                    .safety_margin
            }
        }
    }

    /// The planner footprint: the chassis grown by the safety margin.
    pub fn footprint(self) -> Chassis {
        self.chassis().grown(self.safety_margin())
    }
}

/// The built-in scenario [`BOX_TEMPLATE`], parsed once: the box class's robot, chassis,
/// sensors, safety margin and controller tables.
pub fn box_template() -> &'static Scenario {
    static BOX: std::sync::LazyLock<Scenario> = std::sync::LazyLock::new(|| {
        Scenario::load(BOX_TEMPLATE).expect("every built-in scenario loads")
    });
    &BOX
}

/// The `[world]` table of [`BOX_TEMPLATE`].
fn box_environment() -> &'static Environment {
    box_template()
        .world
        .as_ref()
        .expect("the box template has a [world] table")
}

impl std::fmt::Display for RobotClass {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// What to benchmark.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct NavbenchRequest {
    /// Worlds per tier and class.
    pub worlds_per_tier: usize,
    /// Robot classes.
    pub classes: Vec<RobotClass>,
    /// Map modes of the navigator.
    pub modes: Vec<MapSource>,
    /// Seed of the world generator.
    pub seed: u64,
    /// Tiers.
    pub tiers: Vec<Tier>,
    /// Worker threads (0 = one per core).
    pub threads: usize,
}

impl Default for NavbenchRequest {
    /// 35 worlds per tier (210 per class), both classes, both modes, every tier, seed 0.
    fn default() -> Self {
        NavbenchRequest {
            worlds_per_tier: 35,
            classes: RobotClass::ALL.to_vec(),
            modes: vec![MapSource::Sensed, MapSource::Known],
            seed: 0,
            tiers: Tier::ALL.to_vec(),
            threads: 0,
        }
    }
}

impl NavbenchRequest {
    /// Check the request: at least one world, class, mode and tier, none given twice.
    pub fn validate(&self) -> Result<(), NavbenchError> {
        let bad = |m: String| Err(NavbenchError::Request(m));
        if self.worlds_per_tier == 0 {
            return bad("worlds per tier must be at least 1".into());
        }
        if self.worlds_per_tier > 10_000 {
            return bad(format!(
                "{} worlds per tier is more than the generator's limit of 10000",
                self.worlds_per_tier
            ));
        }
        fn unique(what: &str, names: &[&str]) -> Result<(), String> {
            if names.is_empty() {
                return Err(format!("no {what} given"));
            }
            for (k, x) in names.iter().enumerate() {
                if names[..k].contains(x) {
                    return Err(format!("{what} {x} is given twice"));
                }
            }
            Ok(())
        }
        let classes: Vec<&str> = self.classes.iter().map(|c| c.name()).collect();
        let modes: Vec<&str> = self.modes.iter().map(|m| m.name()).collect();
        let tiers: Vec<&str> = self.tiers.iter().map(|t| t.name()).collect();
        unique("class", &classes)
            .and_then(|()| unique("mode", &modes))
            .and_then(|()| unique("tier", &tiers))
            .or_else(bad)
    }
}

/// What went wrong in a benchmark.
#[derive(Debug, thiserror::Error)]
pub enum NavbenchError {
    /// The request is not runnable.
    #[error("navbench: {0}")]
    Request(String),
    /// A world could not be generated.
    #[error(transparent)]
    Generate(#[from] GenerateError),
    /// The template scenario is not what the benchmark needs.
    #[error("the template scenario {TEMPLATE}: {0}")]
    Template(String),
    /// A world's scenario does not validate.
    #[error("the scenario of {id}: {source}")]
    Scenario {
        /// The run's scenario name.
        id: String,
        /// Why.
        #[source]
        source: ScenarioError,
    },
    /// The worker pool could not be built.
    #[error("navbench worker threads: {0}")]
    ThreadPool(String),
    /// An output file could not be written.
    #[error(transparent)]
    Write(#[from] fopid_output::WriteError),
    /// The contact sheet could not be drawn.
    #[error("drawing contact_sheet.svg: {0}")]
    Draw(String),
}

/// The template scenario ([`TEMPLATE`]).
pub fn template() -> Result<Scenario, NavbenchError> {
    Scenario::load(TEMPLATE).map_err(|e| NavbenchError::Template(e.to_string()))
}

/// The cruise speed of the template's waypoint reference, m/s.
pub fn cruise_speed(template: &Scenario) -> Result<f64, NavbenchError> {
    match &template.reference {
        ReferenceSpec::Waypoints { cruise_speed, .. } => Ok(*cruise_speed),
        other => Err(NavbenchError::Template(format!(
            "needs a waypoint reference, has [reference.{}]",
            other.kind()
        ))),
    }
}

/// The time limit of a run over a path of `length` m at `cruise` m/s: 3 length / cruise + 30 s,
/// rounded up to whole seconds.
pub fn time_limit(length: f64, cruise: f64) -> f64 {
    (3.0 * length / cruise + 30.0).ceil()
}

/// The length the time limit of `world` is set from: its optimal length, else (unsolvable)
/// the arena's perimeter, m: on a sensed map the robot proves a goal unreachable only by
/// seeing the walls that close it off, which can take a tour of the arena.
pub fn limit_length(world: &GeneratedWorld) -> f64 {
    let a = &world.arena;
    world
        .label
        .optimal_length
        .unwrap_or(2.0 * ((a.x_max - a.x_min) + (a.y_max - a.y_min)))
}

/// The scenario name of a run: `navbench-ID-MODE`.
pub fn run_name(world: &GeneratedWorld, mode: MapSource) -> String {
    format!("navbench-{}-{}", world.id, mode.name())
}

/// The scenario of `world` navigated with `mode`'s map (see the module doc).
pub fn scenario_for(
    world: &GeneratedWorld,
    mode: MapSource,
    template: &Scenario,
) -> Result<Scenario, NavbenchError> {
    let cruise = cruise_speed(template)?;
    let ReferenceSpec::Waypoints {
        cruise_speed,
        switch_radius,
        slow_radius,
        stop_radius,
        ..
    } = template.reference.clone()
    else {
        unreachable!("cruise_speed checked the reference kind");
    };
    let ground = template
        .world
        .as_ref()
        .ok_or_else(|| NavbenchError::Template("has no [world] table".into()))?;
    let avoidance = template.avoidance.unwrap_or_default();
    let mut s = template.clone();
    s.name = run_name(world, mode);
    s.description = format!(
        "navbench {} world ({}, {}) for the {} robot, {} map; {} m optimal, seed {}",
        world.tier,
        world.variant,
        if world.label.solvable {
            "solvable"
        } else {
            "unsolvable"
        },
        world.class,
        mode.name(),
        world
            .label
            .optimal_length
            .map(|l| format!("{l:.2}"))
            .unwrap_or_else(|| "no path,".into()),
        world.seed
    );
    s.duration = time_limit(limit_length(world), cruise);
    s.plant = PlantKind::Rapier;
    s.reference = ReferenceSpec::Waypoints {
        waypoints: vec![world.goal],
        cruise_speed,
        switch_radius,
        slow_radius,
        stop_radius,
    };
    if world.class == RobotClass::Box {
        let b = box_template();
        s.velocity = b.velocity.clone();
        s.azimuth = b.azimuth.clone();
    }
    s.robot = world.class.robot();
    s.initial = InitialState {
        x: world.start.x,
        y: world.start.y,
        theta: world.start.theta,
        v: 0.0,
        omega: 0.0,
    };
    s.world = Some(Environment {
        arena: Some(world.arena),
        obstacles: world.obstacles.clone(),
        sensors: world.class.sensors(),
        mu: ground.mu,
        g: ground.g,
        chassis: world.class.chassis(),
    });
    s.avoidance = Some(AvoidanceParams {
        safety_margin: world.class.safety_margin(),
        ..avoidance
    });
    s.goal = Some(GoalSpec {
        position: Some(world.goal),
        tolerance: GOAL_TOLERANCE,
    });
    s.navigation = Some(NavigationSpec {
        map: mode,
        ..NavigationSpec::default()
    });
    s.pso = None;
    s.validate(&s.name)
        .map_err(|source| NavbenchError::Scenario {
            id: s.name.clone(),
            source,
        })?;
    Ok(s)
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
    /// The verdict (see the module doc).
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
    /// How the run ended: `completed`, `unreachable`, `diverged`, `cost bound` or `error`.
    pub stop: &'static str,
    /// Collision-start events.
    pub collisions: u64,
    /// Smallest chassis–obstacle distance, m.
    pub min_clearance: Option<f64>,
    /// Length travelled, m: the navigator's figure, else summed over the recorded positions.
    pub travelled_length: f64,
    /// Travelled length / optimal length (runs that reached the goal of a solvable world).
    pub path_length_ratio: Option<f64>,
    /// Time to goal / (optimal length / cruise speed) (same runs).
    pub time_ratio: Option<f64>,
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
    let done = AtomicUsize::new(0);
    let total = jobs.len();
    let worlds = pool(request.threads)?.install(|| {
        jobs.par_iter()
            .map(|&(class, tier, index)| {
                let world = generate::generate(class, tier, request.seed, index)?;
                let n = done.fetch_add(1, Ordering::Relaxed) + 1;
                progress(Progress::World {
                    done: n,
                    total,
                    world: &world,
                });
                Ok(world)
            })
            .collect::<Result<Vec<_>, GenerateError>>()
    })?;
    Ok(worlds)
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
        world: world.id.clone(),
        class: world.class,
        tier: world.tier,
        mode,
        solvable: world.label.solvable,
        optimal_length: world.label.optimal_length,
        time_limit: scenario.duration,
        success: false,
        reached: false,
        reached_at: None,
        final_distance: None,
        unreachable_reported: false,
        unreachable_reason: None,
        stop: "error",
        collisions: 0,
        min_clearance: None,
        travelled_length: recorded_length,
        path_length_ratio: None,
        time_ratio: None,
        replans: None,
        recoveries: None,
        wall_seconds,
        error: None,
        path,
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
        Stop::Unreachable { .. } => "unreachable",
    };
    if let Some(g) = &summary.goal {
        record.reached = g.reached;
        record.reached_at = g.reached_at;
        record.final_distance = g.distance.is_finite().then_some(g.distance);
    }
    if let Some(c) = &summary.contacts {
        record.collisions = c.collisions;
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
    record.success = record.collisions == 0
        && if world.label.solvable {
            record.reached
        } else {
            record.unreachable_reported
        };
    record
}

/// Every (world, mode) of the request: its scenario, built and validated before any run.
pub fn scenarios(
    request: &NavbenchRequest,
    worlds: &[GeneratedWorld],
) -> Result<Vec<(usize, MapSource, Scenario)>, NavbenchError> {
    let template = template()?;
    let mut out = Vec::with_capacity(worlds.len() * request.modes.len());
    for (k, world) in worlds.iter().enumerate() {
        for &mode in &request.modes {
            out.push((k, mode, scenario_for(world, mode, &template)?));
        }
    }
    Ok(out)
}

/// Run every (world, mode) of the request in parallel, the longest time limits first; the
/// records come back world by world, mode by mode (the request's order).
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
    let done = AtomicUsize::new(0);
    let total = jobs.len();
    let mut runs: Vec<(usize, RunRecord)> = pool(request.threads)?.install(|| {
        jobs.par_iter()
            .map(|(order, (k, mode, scenario))| {
                let run = run_one(&worlds[*k], *mode, scenario);
                let n = done.fetch_add(1, Ordering::Relaxed) + 1;
                progress(Progress::Run {
                    done: n,
                    total,
                    run: &run,
                });
                (*order, run)
            })
            .collect()
    });
    runs.sort_by_key(|r| r.0);
    Ok(runs.into_iter().map(|r| r.1).collect())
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

/// Generate the worlds and run them all (no files written; see [`report::write_report`]).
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
        cruise_speed: cruise_speed(&template()?)?,
        worlds,
        runs,
        generation_seconds,
        run_seconds: t1.elapsed().as_secs_f64(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn time_limit_rounds_up_to_whole_seconds() {
        // 3 · 10 / 0.25 + 30 = 150 exactly; 10.01 m gives 150.12 → 151.
        assert_eq!(time_limit(10.0, 0.25), 150.0);
        assert_eq!(time_limit(10.01, 0.25), 151.0);
        assert_eq!(time_limit(0.0, 0.25), 30.0);
    }

    #[test]
    fn box_robot_parameters_are_the_documented_ones() {
        let p = RobotClass::Box.robot();
        assert_eq!((p.mass, p.l, p.r), (17.0, 0.185, 0.098));
        assert!((p.inertia_v - 17.0 * (0.51 * 0.51 + 0.43 * 0.43) / 12.0).abs() < 1e-15);
        assert!((p.inertia_v - 0.630_416_666).abs() < 1e-8);
        let d = RobotParameters::default();
        assert_eq!((p.inertia_w, p.c, p.k), (d.inertia_w, d.c, d.k));
        assert_eq!(RobotClass::Disc.robot(), d);
        // The fov leaves one ray spacing between the last ray and the first.
        let s = RobotClass::Box.sensors();
        let a = s.ray_angles();
        let spacing = a[1] - a[0];
        assert!((spacing - std::f64::consts::TAU / 72.0).abs() < 1e-12);
        assert!((a[0] + std::f64::consts::TAU - a[71] - spacing).abs() < 1e-12);
    }

    #[test]
    fn bad_requests_are_refused_with_the_reason() {
        let ok = NavbenchRequest::default();
        assert!(ok.validate().is_ok());
        let e = NavbenchRequest {
            worlds_per_tier: 0,
            ..ok.clone()
        }
        .validate()
        .unwrap_err();
        assert!(e.to_string().contains("at least 1"), "{e}");
        let e = NavbenchRequest {
            tiers: vec![Tier::Trap, Tier::Trap],
            ..ok.clone()
        }
        .validate()
        .unwrap_err();
        assert!(e.to_string().contains("tier trap is given twice"), "{e}");
        let e = NavbenchRequest {
            modes: vec![],
            ..ok
        }
        .validate()
        .unwrap_err();
        assert!(e.to_string().contains("no mode"), "{e}");
    }
}
