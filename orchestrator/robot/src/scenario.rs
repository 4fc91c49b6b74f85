//! Scenarios: everything one closed-loop run needs, as a TOML file, plus the five built-in
//! scenarios of the paper (§7), embedded from `orchestrator/scenarios/*.toml`.
//!
//! ```toml
//! name = "circular"
//! description = "one line for `fopid scenarios`"
//! duration = 60.0             # s
//! communication_step = 0.001  # s, the master's h (default 1e-3)
//! plant = "paper"             # the plant (default "paper": eq. 14 + eq. 5)
//!
//! [reference.circular]        # one sub-table named by the kind, see crate::reference
//! v_d = 0.25
//! m = -60.0
//!
//! [robot]                     # optional: M, Iv, Iw, l, r, c, k (paper §7 by default)
//! [robot.motor]               # optional DC motor per wheel (rapier_world::DcMotor)
//! [initial]                   # optional: x, y, theta, v, omega (all 0 by default)
//! [limits]                    # optional divergence bounds (see DivergenceLimits)
//! [velocity]                  # controller parameters by FMU variable name (crate::gains)
//! Kp = 2.0
//! [azimuth]
//! Kp = 1.0
//! [pso]                       # optional, read by the tuner (its cost: crate::cost)
//!
//! [world]                     # optional: the rapier world (plant = "rapier"), rapier_world::Environment
//! mu = 0.8                    #   ground friction; also g, chassis
//! [world.arena]               #   x_min, y_min, x_max, y_max, wall_thickness
//! [[world.obstacles]]         #   shape = "box" | "circle" | "polygon"
//! [world.sensors]             #   count, fov, max_range, noise_std, dropout, spurious, seed,
//!                             #   rate (Hz, 20)
//! [avoidance]                 # optional: obstacle avoidance (paper §3C), fopid_navigation::avoidance
//! safety_margin = 0.1
//! [goal]                      # optional: position = [x, y] (default: last waypoint), tolerance
//! [navigation]                # optional: map = "sensed" | "known", resolution, lookahead, ...
//! ```
//!
//! The time limit of a run is its `duration`. Besides the paper's five scenarios there are
//! built-in obstacle scenarios ([`OBSTACLE_BUILTINS`], rapier plant, avoidance on).
//!
//! Every table rejects unknown keys; the error names the key with its line and column.
mod checks;

use std::path::Path;

use fopid_fmu::core::{MAX_FULL_MEMORY_SAMPLES, Method, Parameters};
use serde::{Deserialize, Serialize};

use crate::gains::{ControllerVariables, GainsError, GainsFile};
use crate::plant::{InitialState, RobotParameters};
use crate::reference::{ReferenceError, ReferenceSpec};
use fopid_navigation::avoidance::AvoidanceParams;
use fopid_navigation::{MapSource, NavigationSpec};
use rapier_world::{Environment, Pose, WorldDescription};

pub use checks::{PLAUSIBLE_MASS, PLAUSIBLE_WHEEL_RADIUS};

/// Which plant closes the loop (scenario key `plant`, and `--plant` of the commands).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PlantKind {
    /// The paper's analytic model (eq. 14 + eq. 5).
    #[default]
    Paper,
    /// The rapier2d world (`rapier-world`): the same robot with a no-slip traction solve capped
    /// by friction, obstacles, range sensors and collision events (scenario table `[world]`).
    Rapier,
}

/// Where a run should end, table `[goal]`: judged at the time limit (`duration`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GoalSpec {
    /// The goal [x, y], m; default: the last waypoint of a waypoint reference (a tracking
    /// reference without a position has no goal).
    pub position: Option<[f64; 2]>,
    /// The goal counts as reached when the final position is within this distance, m
    /// (default 0.1).
    pub tolerance: f64,
}

impl Default for GoalSpec {
    fn default() -> Self {
        GoalSpec {
            position: None,
            tolerance: 0.1,
        }
    }
}

/// Bounds beyond which a run is declared diverged (plus any non-finite value).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DivergenceLimits {
    /// Largest |v|, m/s.
    pub max_speed: f64,
    /// Largest |ω|, rad/s.
    pub max_rate: f64,
    /// Largest |x|, |y|, m.
    pub max_distance: f64,
    /// Largest |u_v|, |u_φ| (controller outputs).
    pub max_control: f64,
}

impl Default for DivergenceLimits {
    /// 100 m/s, 1000 rad/s, 1 km, |u| 1e9: far outside anything this robot does when stable.
    fn default() -> Self {
        DivergenceLimits {
            max_speed: 100.0,
            max_rate: 1000.0,
            max_distance: 1000.0,
            max_control: 1e9,
        }
    }
}

/// The most communication steps one run may have: N = duration / h ≤ 10⁹ (11.6 days of
/// simulated time at the default h = 1 ms). A longer run is refused when the scenario is
/// resolved, before anything is allocated: at the measured 3–30 µs per step it would take hours
/// to days, and a full-memory Grünwald–Letnikov controller keeps every sample (8 bytes × N per
/// loop).
pub const MAX_STEPS: u64 = 1_000_000_000;

/// The number of communication steps of `h` s in `span` s, when it is a whole number:
/// n = round(span / h) ≥ 1 with |n·h − span| ≤ 1e-9·span; `None` otherwise, and for a span or
/// step that is not a positive finite number. The one rule for a scenario's duration, a
/// trajectory's output interval and an SSP experiment's length.
///
/// The tolerance, 10⁻⁹ relative to the span, is the one the scenario and output-interval
/// checks always used: it is millions of times the rounding error of n·h (about n·2⁻⁵³·h, so
/// 10⁻¹⁶·span) and so accepts every span that is meant as whole steps (60 s of 1 ms, 0.01 s of
/// 1 ms), yet refuses a step that does not divide the span by even a nanosecond in a second.
/// (The SSP master used 10⁻⁹·max(|stop|, 1 s); no shipped or tested experiment lies between
/// the two bounds, so every output stays the same.)
pub fn whole_steps(span: f64, h: f64) -> Option<u64> {
    if !(span.is_finite() && span > 0.0 && h.is_finite() && h > 0.0) {
        return None;
    }
    let n = (span / h).round();
    (n >= 1.0 && (n * h - span).abs() <= 1e-9 * span).then_some(n as u64)
}

/// A closed-loop scenario (see the module docs for the TOML layout).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Short name.
    pub name: String,
    /// One line shown by `fopid scenarios`.
    #[serde(default)]
    pub description: String,
    /// Simulated time T, s; the run has N = T/h steps.
    pub duration: f64,
    /// Communication step h, s.
    #[serde(default = "default_step")]
    pub communication_step: f64,
    /// The plant.
    #[serde(default)]
    pub plant: PlantKind,
    /// What the loops follow.
    pub reference: ReferenceSpec,
    /// Robot parameters (paper §7 by default).
    #[serde(default)]
    pub robot: RobotParameters,
    /// Initial state (at rest at the origin by default).
    #[serde(default)]
    pub initial: InitialState,
    /// Divergence bounds.
    #[serde(default)]
    pub limits: DivergenceLimits,
    /// The velocity loop's FMU parameters (setpoint v_d, measurement v).
    #[serde(default)]
    pub velocity: ControllerVariables,
    /// The azimuth loop's FMU parameters (setpoint θ_d, measurement θ; wrap_error on by default).
    #[serde(default)]
    pub azimuth: ControllerVariables,
    /// PSO settings of the tuner ([`crate::pso_settings`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pso: Option<crate::pso_settings::PsoSettings>,
    /// The rapier world (arena, obstacles, sensors, ground contact); used by the rapier plant.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub world: Option<Environment>,
    /// Obstacle avoidance (paper §3C) on the reference; off when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub avoidance: Option<AvoidanceParams>,
    /// The goal judged at the time limit; absent: the last waypoint (waypoint references) with
    /// a 0.1 m tolerance, or no goal (tracking references).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub goal: Option<GoalSpec>,
    /// Map, planner, path follower and recovery ([`fopid_navigation::NavigationSpec`]); see
    /// [`Scenario::navigation_spec`] for when navigation is on.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub navigation: Option<NavigationSpec>,
}

fn default_step() -> f64 {
    1e-3
}

/// A scenario that cannot be loaded or used; the message says what and where.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ScenarioError {
    /// Neither a built-in name nor a readable file.
    #[error(
        "no built-in scenario named {name:?} and no such file ({message}); built-ins: {builtins}"
    )]
    NotFound {
        /// What was asked for.
        name: String,
        /// The OS error for the file.
        message: String,
        /// The built-in names.
        builtins: String,
    },
    /// The TOML does not fit the schema (line, column and key path:
    /// [`crate::toml_input::TomlError`]).
    #[error("scenario {origin}: {message}")]
    Parse {
        /// File name or built-in name.
        origin: String,
        /// toml's message.
        message: String,
    },
    /// A value is out of range.
    #[error("scenario {origin}: {message}")]
    Invalid {
        /// File name or built-in name.
        origin: String,
        /// What is wrong.
        message: String,
    },
}

/// A built-in scenario: its name and embedded TOML.
#[derive(Debug, Clone, Copy)]
pub struct Builtin {
    /// Name (`fopid simulate --scenario NAME`).
    pub name: &'static str,
    /// The TOML text.
    pub toml: &'static str,
}

/// Built-ins by name, each embedded from `orchestrator/scenarios/NAME.toml`.
macro_rules! builtins {
    ($($name:literal),* $(,)?) => {
        [$(Builtin { name: $name, toml: include_str!(concat!("../../scenarios/", $name, ".toml")) }),*]
    };
}

/// The five scenarios of the paper's §7, in the paper's order.
pub const BUILTINS: [Builtin; 5] =
    builtins!["circular", "linear", "sinusoidal", "bending", "square"];

/// The built-in obstacle scenarios (rapier plant, range sensors, avoidance on; paper §3C).
pub const OBSTACLE_BUILTINS: [Builtin; 9] = builtins![
    "box_on_path",
    "slalom",
    "corridor",
    "wall_gap",
    "doorway",
    "mixed_field",
    "pillar_field_box",
    "square_obstacles",
    "unreachable",
];

/// Every built-in scenario: the paper's five, then the obstacle scenarios.
pub fn all_builtins() -> impl Iterator<Item = &'static Builtin> {
    BUILTINS.iter().chain(OBSTACLE_BUILTINS.iter())
}

/// The built-in scenario of this name (paper or obstacle scenario).
pub fn builtin(name: &str) -> Option<&'static Builtin> {
    all_builtins().find(|b| b.name == name)
}

/// A scenario with its two controllers resolved to full parameter sets.
#[derive(Debug, Clone, PartialEq)]
pub struct ResolvedScenario {
    /// The scenario (with any gains file laid over its controller tables).
    pub scenario: Scenario,
    /// Velocity loop parameters.
    pub velocity: Parameters,
    /// Azimuth loop parameters.
    pub azimuth: Parameters,
    /// Number of communication steps N = duration / h.
    pub steps: u64,
}

impl ResolvedScenario {
    /// The experiment's stop time N·h, s: the end of the last communication step, which the
    /// master gives its controllers (`fmi2SetupExperiment`), and so the horizon of a fast GL
    /// kernel with `fast_horizon` = 0.
    pub fn stop_time(&self) -> f64 {
        self.steps as f64 * self.scenario.communication_step
    }
}

impl Scenario {
    /// Parse and validate TOML text; `origin` names it in errors.
    pub fn from_toml(text: &str, origin: &str) -> Result<Self, ScenarioError> {
        let s: Scenario = crate::toml_input::parse(text).map_err(|e| ScenarioError::Parse {
            origin: origin.to_string(),
            message: e.to_string(),
        })?;
        s.validate(origin)?;
        Ok(s)
    }

    /// This scenario as TOML text that [`Scenario::from_toml`] reads back to an equal scenario.
    pub fn to_toml(&self) -> Result<String, ScenarioError> {
        toml::to_string(self).map_err(|e| ScenarioError::Invalid {
            origin: self.name.clone(),
            message: format!("cannot be written as TOML: {e}"),
        })
    }

    /// A built-in name or a TOML file path.
    pub fn load(name_or_path: &str) -> Result<Self, ScenarioError> {
        if let Some(b) = builtin(name_or_path) {
            return Self::from_toml(b.toml, b.name);
        }
        let path = Path::new(name_or_path);
        if let Ok(meta) = std::fs::metadata(path) {
            crate::toml_input::check_size(meta.len()).map_err(|e| ScenarioError::Parse {
                origin: name_or_path.to_string(),
                message: e.to_string(),
            })?;
        }
        match std::fs::read_to_string(path) {
            Ok(text) => Self::from_toml(&text, name_or_path),
            Err(e) => Err(ScenarioError::NotFound {
                name: name_or_path.to_string(),
                message: e.to_string(),
                builtins: all_builtins()
                    .map(|b| b.name)
                    .collect::<Vec<_>>()
                    .join(", "),
            }),
        }
    }

    /// Check the values serde cannot (ranges, step count, robot, reference, controllers).
    pub fn validate(&self, origin: &str) -> Result<(), ScenarioError> {
        let invalid = |message: String| ScenarioError::Invalid {
            origin: origin.to_string(),
            message,
        };
        self.steps().map_err(invalid)?;
        self.robot.validate().map_err(|e| invalid(e.to_string()))?;
        if let Some(pso) = &self.pso {
            pso.cost_function().validate().map_err(invalid)?;
        }
        crate::plant::PaperRobot::new(self.robot, self.initial)
            .map_err(|e| invalid(e.to_string()))?;
        self.reference
            .validate()
            .map_err(|e: ReferenceError| invalid(format!("[reference] {e}")))?;
        let l = &self.limits;
        for (name, v) in [
            ("max_speed", l.max_speed),
            ("max_rate", l.max_rate),
            ("max_distance", l.max_distance),
            ("max_control", l.max_control),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(invalid(format!("[limits] {name} = {v} must be > 0")));
            }
        }
        // The world's numbers before the controllers: the heading loop's default limit on the
        // rapier plant is a share of the world's grip (crate::grip), which needs g, mu > 0.
        if self.world.is_some() || self.plant == PlantKind::Rapier {
            self.world_description()
                .validate_numbers()
                .map_err(|e| invalid(format!("[world] {e}")))?;
        }
        let (velocity, azimuth) = self.controllers().map_err(|e| invalid(e.to_string()))?;
        for (table, p) in [("velocity", velocity), ("azimuth", azimuth)] {
            let samples = self.duration / p.ts;
            let full_memory = p.method == Method::GrunwaldLetnikov && p.memory_length == 0;
            if full_memory && samples > MAX_FULL_MEMORY_SAMPLES as f64 {
                return Err(invalid(format!(
                    "[{table}] method = 1 with memory_length = 0 keeps all {samples:e} samples of \
                     the run, more than the limit of {MAX_FULL_MEMORY_SAMPLES:e} for exact \
                     full-memory Grünwald–Letnikov (16 bytes and one multiply-add per sample \
                     and step); use method = 4, set memory_length, or shorten the duration"
                )));
            }
        }
        if let Some(a) = &self.avoidance {
            a.validate().map_err(|e| invalid(e.to_string()))?;
        }
        if let Some(g) = &self.goal {
            let bad_position = g
                .position
                .is_some_and(|p| !(p[0].is_finite() && p[1].is_finite()));
            if bad_position {
                return Err(invalid(format!(
                    "[goal] position = {:?} must be finite",
                    g.position.unwrap_or_default()
                )));
            }
            if !(g.tolerance.is_finite() && g.tolerance > 0.0) {
                return Err(invalid(format!(
                    "[goal] tolerance = {} must be a distance > 0 m",
                    g.tolerance
                )));
            }
        }
        if let Some(n) = &self.navigation {
            n.validate().map_err(|e| invalid(e.to_string()))?;
            if n.enabled && !matches!(self.reference, ReferenceSpec::Waypoints { .. }) {
                return Err(invalid(format!(
                    "[navigation] needs a waypoint reference ([reference.waypoints]), not \
                     [reference.{}]; set enabled = false or remove the table",
                    self.reference.kind()
                )));
            }
        }
        if let Some(n) = self.navigation_spec() {
            if self.plant != PlantKind::Rapier {
                return Err(invalid(
                    "[navigation] drives the rapier world: set plant = \"rapier\" (or \
                     [navigation] enabled = false)"
                        .into(),
                ));
            }
            if let ReferenceSpec::Waypoints { waypoints, .. } = &self.reference {
                let rect = fopid_navigation::map_rect(&self.world_description(), waypoints);
                fopid_navigation::GridGeometry::new(rect, n.resolution)
                    .map_err(|e| invalid(format!("[navigation] map grid: {e}")))?;
            }
            if n.map == MapSource::Sensed && self.world_description().sensors.count == 0 {
                return Err(invalid(
                    "[navigation] map = \"sensed\" needs range sensors: [world.sensors] \
                     count is 0 (use map = \"known\")"
                        .into(),
                ));
            }
        }
        if self.world.is_some() || self.plant == PlantKind::Rapier {
            self.check_track_fits_chassis().map_err(invalid)?;
            self.check_moving_obstacles().map_err(invalid)?;
            self.check_targets_in_free_space().map_err(invalid)?;
        }
        if self.plant == PlantKind::Rapier {
            crate::plant::RapierRobot::new(&self.world_description())
                .map_err(|e| invalid(e.to_string()))?;
            crate::plant::RapierRobot::check_at_rest(&self.initial)
                .map_err(|e| invalid(e.to_string()))?;
        }
        Ok(())
    }

    /// The rapier world of this scenario: `[world]` (arena, obstacles, sensors, contact) with
    /// the robot of `[robot]` at the start pose of `[initial]`. Without a `[world]` table: an
    /// open plane and no range sensors.
    pub fn world_description(&self) -> WorldDescription {
        let environment = self.world.clone().unwrap_or_else(Environment::open_plane);
        environment.with_robot(
            self.robot,
            Pose {
                x: self.initial.x,
                y: self.initial.y,
                theta: self.initial.theta,
            },
        )
    }

    /// The navigation of this scenario, `None` when it is off: on with a waypoint reference,
    /// an `[avoidance]` table and the rapier plant (defaults), or with a `[navigation]` table,
    /// unless that table says `enabled = false`. The paper's model has no world to map: an
    /// obstacle scenario run with `--plant paper` runs without navigation, as before.
    pub fn navigation_spec(&self) -> Option<NavigationSpec> {
        let waypoints = matches!(self.reference, ReferenceSpec::Waypoints { .. });
        match self.navigation {
            Some(n) => n.enabled.then_some(n),
            None => (waypoints && self.avoidance.is_some() && self.plant == PlantKind::Rapier)
                .then(NavigationSpec::default),
        }
    }

    /// The goal judged at the end of a run: `[goal]`, else the last waypoint of a waypoint
    /// reference (tolerance 0.1 m); `None` for a tracking reference without `[goal] position`.
    pub fn goal_point(&self) -> Option<([f64; 2], f64)> {
        let spec = self.goal.unwrap_or_default();
        let position = spec.position.or(match &self.reference {
            ReferenceSpec::Waypoints { waypoints, .. } => waypoints.last().copied(),
            _ => None,
        })?;
        Some((position, spec.tolerance))
    }

    /// N = duration / h, which must be a whole number ([`whole_steps`]) and at most
    /// [`MAX_STEPS`].
    pub fn steps(&self) -> Result<u64, String> {
        let (t, h) = (self.duration, self.communication_step);
        if !(h.is_finite() && h > 0.0) {
            return Err(format!(
                "communication_step = {h} must be a positive number of seconds"
            ));
        }
        if !(t.is_finite() && t > 0.0) {
            return Err(format!(
                "duration = {t} must be a positive number of seconds"
            ));
        }
        let n = (t / h).round();
        if n > MAX_STEPS as f64 {
            return Err(format!(
                "duration = {t} s is {n:e} communication steps of {h} s, past the limit of \
                 {MAX_STEPS:e} steps per run"
            ));
        }
        whole_steps(t, h).ok_or_else(|| {
            format!("duration = {t} s is not a whole number of communication steps of {h} s")
        })
    }

    /// The two loops' full parameters (velocity: wrap off by default; azimuth: on). With
    /// `[robot.motor]` the loop outputs are voltages: `u_min`/`u_max` default to ∓V_max, so
    /// the controllers' anti-windup acts on the motor's real limit, and a table may set them
    /// tighter but not wider.
    /// On the rapier plant without `[robot.motor]` an `[azimuth]` table that sets no
    /// `u_min`/`u_max` gets the heading loop's share of the wheels' grip instead
    /// ([`crate::grip`]), so a turn in place cannot slide the wheels and spin the robot; in a
    /// world with moving obstacles a `[velocity]` table that sets neither gets the rest of the
    /// grip, so a push cannot wind the velocity loop up.
    pub fn controllers(&self) -> Result<(Parameters, Parameters), GainsError> {
        let limited = |table: &'static str, t: &ControllerVariables| {
            let Some(motor) = &self.robot.motor else {
                return Ok(t.clone());
            };
            let v_max = motor.v_max;
            for (name, value) in [("u_min", t.u_min.map(|u| -u)), ("u_max", t.u_max)] {
                if let Some(value) = value.filter(|&u| u > v_max) {
                    return Err(GainsError::BeyondSupply {
                        table,
                        name,
                        value: if name == "u_min" { -value } else { value },
                        v_max,
                    });
                }
            }
            Ok(ControllerVariables {
                u_min: t.u_min.or(Some(-v_max)),
                u_max: t.u_max.or(Some(v_max)),
                ..t.clone()
            })
        };
        // In a static world only the heading loop is limited by default: a saturated velocity
        // loop slides both wheels alike, which does not turn the robot (crate::grip).
        let share = self.grip_share();
        let azimuth = match &share {
            Some(share) if self.azimuth.u_min.is_none() && self.azimuth.u_max.is_none() => {
                ControllerVariables {
                    u_min: Some(-share.azimuth),
                    u_max: Some(share.azimuth),
                    ..self.azimuth.clone()
                }
            }
            _ => self.azimuth.clone(),
        };
        // In a world with moving obstacles the velocity loop is bounded too: a push winds an
        // unlimited loop up (crate::grip).
        let velocity = match share.and_then(|share| share.velocity) {
            Some(a_v) if self.world_description().has_movers() => ControllerVariables {
                u_min: Some(-a_v),
                u_max: Some(a_v),
                ..self.velocity.clone()
            },
            _ => self.velocity.clone(),
        };
        let v = limited("velocity", &velocity)?.to_parameters("velocity", false)?;
        let a = limited("azimuth", &azimuth)?.to_parameters("azimuth", true)?;
        Ok((v, a))
    }

    /// The heading loop's share of the grip ([`crate::grip`]): `None` on the paper's plant (no
    /// friction limit) and with `[robot.motor]` (the outputs are voltages).
    pub fn grip_share(&self) -> Option<crate::grip::GripShare> {
        if self.plant != PlantKind::Rapier || self.robot.motor.is_some() {
            return None;
        }
        let w = self.world_description();
        let grip = crate::grip::Grip::new(&w);
        let derivation = format!(
            "μ M g r / (2 k) = {}·{}·{}·{}/(2·{})",
            w.mu, w.robot.mass, w.g, w.robot.r, w.robot.k
        );
        Some(crate::grip::share(
            grip,
            (self.velocity.u_min, self.velocity.u_max),
            (self.azimuth.u_min, self.azimuth.u_max),
            &derivation,
        ))
    }

    /// What the scenario's limits ask beyond the wheels' grip on the rapier plant, naming the
    /// keys ([`crate::grip`]); empty on the paper's plant and when everything fits.
    pub fn grip_warnings(&self) -> Vec<String> {
        if self.plant != PlantKind::Rapier {
            return Vec::new();
        }
        match self.grip_share() {
            Some(share) => share.warnings,
            None => crate::grip::motor_warning(&self.world_description())
                .into_iter()
                .collect(),
        }
    }

    /// Lay a gains file over the controller tables (only the keys it sets change).
    pub fn with_gains(mut self, gains: &GainsFile) -> Self {
        self.velocity = self.velocity.overlay(&gains.velocity);
        self.azimuth = self.azimuth.overlay(&gains.azimuth);
        self
    }

    /// Validate and resolve the controllers.
    pub fn resolve(self, origin: &str) -> Result<ResolvedScenario, ScenarioError> {
        self.validate(origin)?;
        let (velocity, azimuth) = self.controllers().map_err(|e| ScenarioError::Invalid {
            origin: origin.to_string(),
            message: e.to_string(),
        })?;
        let steps = self.steps().map_err(|message| ScenarioError::Invalid {
            origin: origin.to_string(),
            message,
        })?;
        Ok(ResolvedScenario {
            scenario: self,
            velocity,
            azimuth,
            steps,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// What `fopid simulate` writes as `DIR/scenario.toml` reads back to the same scenario, for
    /// every built-in (all reference kinds, both plants, worlds, avoidance, goals).
    #[test]
    fn every_builtin_round_trips_through_to_toml() {
        for b in all_builtins() {
            let s = Scenario::from_toml(b.toml, b.name).unwrap();
            let text = s.to_toml().unwrap();
            let back =
                Scenario::from_toml(&text, "written").unwrap_or_else(|e| panic!("{e}\n{text}"));
            assert_eq!(back, s, "{}", b.name);
        }
    }

    #[test]
    fn step_count_limit_is_explained() {
        let mut s = Scenario::load("circular").unwrap();
        s.duration = MAX_STEPS as f64 * s.communication_step;
        assert_eq!(s.steps(), Ok(MAX_STEPS));
        s.duration *= 2.0;
        let e = s.steps().unwrap_err();
        assert!(e.contains("past the limit of 1e9 steps"), "{e}");
    }

    /// `[robot]` keeps its keys, rejects an unknown one with its line, and one rule validates
    /// the robot for both plants (a wheel needs inertia or friction).
    #[test]
    fn robot_table_keys_and_validation_are_shared_by_both_plants() {
        let base = builtin("circular").unwrap().toml;
        let e = Scenario::from_toml(&format!("{base}\n[robot]\nmu = 0.8\n"), "t").unwrap_err();
        let line = base.lines().count() + 3;
        assert!(e.to_string().contains(&format!("line {line}")), "{e}");
        assert!(e.to_string().contains("mu"), "{e}");
        for plant in ["paper", "rapier"] {
            let base = base.replace("plant = \"paper\"", &format!("plant = \"{plant}\""));
            let text = format!("{base}\n[robot]\nIw = 0.0\nc = 0.2\n");
            let s = Scenario::from_toml(&text, "t").unwrap();
            assert_eq!((s.robot.inertia_w, s.robot.c), (0.0, 0.2));
            assert_eq!(s.world_description().robot, s.robot);
            let text = format!("{base}\n[robot]\nIw = 0.0\nc = 0.0\n");
            let e = Scenario::from_toml(&text, "t").unwrap_err();
            assert!(e.to_string().contains("robot parameter c = 0"), "{e}");
        }
    }
}
