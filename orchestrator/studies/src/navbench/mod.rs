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
//!    (within the tolerance at the time limit) without a robot-caused collision; on an
//!    unsolvable world when the navigator reports the goal unreachable (the run stops as
//!    unreachable, or its navigation summary gives a reason) without one. A *passive* contact
//!    (a mover of the `dynamic` tier touching the robot while it stood still) does not fail a
//!    run; the report counts those apart ([`RunRecord::passive_collisions`]).
//! 4. [`report`]: `navbench.json`, `navbench.md`, `contact_sheet.svg` and `worlds/*.toml`.
//!
//! The classes ([`RobotClass`]): `disc`, the paper's robot (`RobotParameters::default()`, a
//! 0.42 m disc chassis, 4 m sensor range, safety margin 0.1 m); `box`, a 0.51 × 0.43 m box
//! robot (17 kg, wheel radius 0.098 m, track 0.37 m, 3.5 m sensor range, margin 0.05 m), read
//! from the built-in scenario [`BOX_TEMPLATE`]. Both have 72 rays all round.
//!
//! The sensors are exact by default; with [`NavbenchRequest::noise`] (`fopid navbench
//! --noise`: [`SensorNoise::NOISY`], σ = [`NOISE_STD`], [`NOISE_DROPOUT`] dropouts and
//! [`NOISE_SPURIOUS`] spurious returns per ray and scan) every run's sensors carry that noise,
//! seeded per world ([`noise_seed`]), so a noisy benchmark is as reproducible as an exact one.
pub mod difficulty;
pub mod generate;
pub mod report;
mod run;

use serde::Serialize;

pub use generate::{GenerateError, GeneratedWorld, Label};
pub use run::{
    GOAL_HOLD, NavbenchReport, Progress, ProgressFn, RunRecord, difficulty_bins, generate_worlds,
    navigation_score, run, run_one, run_worlds, scenarios,
};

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

/// The top speed of both classes in the benchmark, m/s: the fastest cruise speed it offers,
/// and the speed of the optimal traversal time OT in BARN's navigation score. Both robots
/// reach it in the open with their tables (a test drives them there).
pub const TOP_SPEED: f64 = 1.0;

/// Goal tolerance of every run, m.
pub const GOAL_TOLERANCE: f64 = 0.15;

/// Interval between recorded positions, s.
pub const RECORD_INTERVAL: f64 = 0.1;

/// Range rays of both classes: 72, every 5° (field of view 2π·71/72, as the built-ins' 36 rays
/// over 2π·35/36: the first and last ray 5° apart, not on top of each other).
pub const RAYS: usize = 72;

/// σ of the noisy variant's Gaussian range noise, m (`fopid navbench --noise`).
pub const NOISE_STD: f64 = 0.03;

/// Probability per ray and scan of a dropout (no return) in the noisy variant.
pub const NOISE_DROPOUT: f64 = 0.02;

/// Probability per ray and scan of a spurious return in the noisy variant.
pub const NOISE_SPURIOUS: f64 = 0.01;

/// Range sensor noise of every run (the model of `[world.sensors]`: Gaussian σ, dropouts,
/// spurious returns; `rapier-world`'s sensors module).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SensorNoise {
    /// σ of the Gaussian noise of a true reading, m (`noise_std`).
    pub std: f64,
    /// Probability per ray and scan of no return (`dropout`).
    pub dropout: f64,
    /// Probability per ray and scan of a spurious return (`spurious`).
    pub spurious: f64,
}

impl SensorNoise {
    /// The noisy variant: [`NOISE_STD`], [`NOISE_DROPOUT`], [`NOISE_SPURIOUS`].
    pub const NOISY: SensorNoise = SensorNoise {
        std: NOISE_STD,
        dropout: NOISE_DROPOUT,
        spurious: NOISE_SPURIOUS,
    };

    /// The noise of `sensors`, if any is on.
    pub fn of(sensors: &SensorParams) -> Option<SensorNoise> {
        let noise = SensorNoise {
            std: sensors.noise_std,
            dropout: sensors.dropout,
            spurious: sensors.spurious,
        };
        (noise.std > 0.0 || noise.dropout > 0.0 || noise.spurious > 0.0).then_some(noise)
    }

    /// `sensors` with this noise.
    pub fn apply(self, sensors: SensorParams) -> SensorParams {
        SensorParams {
            noise_std: self.std,
            dropout: self.dropout,
            spurious: self.spurious,
            ..sensors
        }
    }
}

impl std::fmt::Display for SensorNoise {
    /// E.g. `σ = 0.03 m, 2 % dropouts, 1 % spurious returns per ray and scan`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "σ = {} m, {} % dropouts, {} % spurious returns per ray and scan",
            self.std,
            100.0 * self.dropout,
            100.0 * self.spurious
        )
    }
}

/// The seed of `world`'s sensor noise: the benchmark seed XOR the world's generator stream
/// (class, tier and index), so every world has its own reproducible noise.
pub fn noise_seed(world: &GeneratedWorld) -> u64 {
    world.seed ^ generate::stream(world.class, world.tier, world.index)
}

/// A tier of worlds (see [`generate`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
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
    /// BARN-density pillar fields at full scale, starting along the course (declared after
    /// the older tiers: a tier's discriminant seeds its worlds' random streams).
    Barn,
    /// A few fixed mixed obstacles and 1–8 moving discs (declared last, as `Barn`).
    Dynamic,
}

impl Tier {
    /// Every tier, in the report's order.
    pub const ALL: [Tier; 8] = [
        Tier::Pillars,
        Tier::Corridor,
        Tier::Doorway,
        Tier::Trap,
        Tier::Mixed,
        Tier::Barn,
        Tier::Dynamic,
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
            Tier::Barn => "barn",
            Tier::Dynamic => "dynamic",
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
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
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
    /// Cruise speed of every run, m/s, in (0, [`TOP_SPEED`]] (`None`: the template's).
    pub cruise_speed: Option<f64>,
    /// Range sensor noise of every run (`None`: exact sensors; left out of the JSON then).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub noise: Option<SensorNoise>,
}

impl Default for NavbenchRequest {
    /// 35 worlds per tier (210 per class), both classes, both modes, every tier, seed 0,
    /// exact sensors.
    fn default() -> Self {
        NavbenchRequest {
            worlds_per_tier: 35,
            classes: RobotClass::ALL.to_vec(),
            modes: vec![MapSource::Sensed, MapSource::Known],
            seed: 0,
            tiers: Tier::ALL.to_vec(),
            threads: 0,
            cruise_speed: None,
            noise: None,
        }
    }
}

impl NavbenchRequest {
    /// Check the request: at least one world, class, mode and tier, none given twice; a
    /// cruise speed in (0, [`TOP_SPEED`]]; noise the sensors accept (σ ≥ 0, rates in [0, 1)).
    pub fn validate(&self) -> Result<(), NavbenchError> {
        let bad = |m: String| Err(NavbenchError::Request(m));
        if let Some(noise) = self.noise
            && let Err(e) = noise.apply(SensorParams::default()).validate()
        {
            return bad(format!("sensor noise: {e}"));
        }
        if let Some(v) = self.cruise_speed
            && !(v > 0.0 && v <= TOP_SPEED)
        {
            return bad(format!(
                "cruise speed {v} m/s is outside (0, {TOP_SPEED}] m/s (the robots' top speed)"
            ));
        }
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

/// The template with the request's cruise speed, if it sets one, and its sensor noise, if
/// any, in the template's `[world.sensors]` (where [`scenario_for`] takes it from).
pub fn template_for(request: &NavbenchRequest) -> Result<Scenario, NavbenchError> {
    let mut t = template()?;
    if let (Some(v), ReferenceSpec::Waypoints { cruise_speed, .. }) =
        (request.cruise_speed, &mut t.reference)
    {
        *cruise_speed = v;
    }
    if let Some(noise) = request.noise {
        let world = t
            .world
            .as_mut()
            .ok_or_else(|| NavbenchError::Template("has no [world] table".into()))?;
        world.sensors = noise.apply(world.sensors);
    }
    Ok(t)
}

/// The sensors of a run of `world`: its class's, with the noise of the template's
/// `[world.sensors]` and [`noise_seed`] when any is on (else the class's sensors unchanged).
pub fn sensors_for(world: &GeneratedWorld, template: &Scenario) -> SensorParams {
    let sensors = world.class.sensors();
    match template
        .world
        .as_ref()
        .and_then(|w| SensorNoise::of(&w.sensors))
    {
        Some(noise) => SensorParams {
            seed: noise_seed(world),
            ..noise.apply(sensors)
        },
        None => sensors,
    }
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
        obstacles: world.all_obstacles(),
        sensors: sensors_for(world, template),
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn navigation_score_is_barns_clipped_ratio() {
        // OT = 20 s: arriving within 2·OT scores OT/(2·OT) = 0.5; at 4·OT, 1/4; beyond 8·OT
        // the clip holds it at 1/8; a failure scores 0 whatever its time.
        assert_eq!(navigation_score(true, 15.0, 20.0), 0.5);
        assert_eq!(navigation_score(true, 80.0, 20.0), 0.25);
        assert_eq!(navigation_score(true, 1000.0, 20.0), 0.125);
        assert_eq!(navigation_score(false, 15.0, 20.0), 0.0);
    }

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
