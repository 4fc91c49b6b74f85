//! `Navigator.fmu`: the reference layer of a scenario ([`ReferenceLayer`]: the reference of
//! eq. 20–21 or 29–30, then the navigator or the paper's §3C avoidance) as an FMI 2.0
//! Co-Simulation model of the generic shell. With it the whole closed loop is made of FMUs:
//! `RobotWorld.fmu` → `Navigator.fmu` → two `FopidController.fmu` (velocity: setpoint `v_d`,
//! measurement `v`; azimuth: setpoint `theta_d`, measurement `theta`) → `RobotWorld.fmu`
//! (`u_v`, `u_phi`).
//!
//! - **Inputs**: the plant outputs `x`, `y`, `theta`, `v`, `omega` (value references 10–14),
//!   the pose of the last scan `scan_x`, `scan_y`, `scan_theta` (15–17), its index
//!   `scan_index` (Integer, 18) and one `range_i` per ray of the scenario's sensors (1000 + i):
//!   the names and value references of `RobotWorld.fmu`'s outputs, so the connections are
//!   name to name.
//! - **Outputs** (direct feedthrough: at a communication point t they depend on the inputs
//!   set at t): the setpoints `v_d` (200) and `theta_d` (201); `arrived` (Boolean, 202): the
//!   position is within the tolerance of the scenario's goal ([`goal_reached`], the master's
//!   rule); `steering` (Boolean, 203): the navigator or the avoidance layer changed the
//!   reference; `unreachable` (Boolean, 204): the navigator's map proves the goal unreachable
//!   (the reason is logged once under `logEvents`, and the native master would stop there).
//! - **Parameters** (fixed): the String `scenario` (130), by default `scenario.toml` in the
//!   FMU's `resources/` (chosen when the FMU is packaged), and `navigation` (Boolean, 131):
//!   navigate or not (default: what the scenario says for the rapier world,
//!   [`Scenario::navigation_spec`]; off leaves the `[avoidance]` layer, if any).
//!
//! The layer is built as the native master builds it for the rapier plant
//! ([`ReferenceLayer::from_scenario`] with `plant = "rapier"`: this FMU is fed by
//! `RobotWorld.fmu`), from the plant outputs at the first communication point (the robot's
//! start). The sensing the navigator sees ([`Sensing`]) takes the ray angles, max range and
//! body radius from the scenario's world description (as [`crate::plant::RapierRobot`]
//! does) and the ranges, scan pose and scan index from the inputs. The ray count fixes the
//! variable table: a `scenario` with another ray count is refused.
//!
//! # Once per communication point
//! [`ReferenceLayer::step`] mutates the layer (waypoint index, maps, plans, timers), and the
//! native master calls it exactly once per step. So the outputs at a communication point are
//! computed at the first read of an output after an input was set at that point (or in
//! `fmi2DoStep` when none was read), cached, and committed by `fmi2DoStep(t, h)`. The time
//! handed to the layer is the communication point: start time + n·h while every step had the
//! same h (the master's t_n = n·h, bit for bit), else the end of the previous step.
//!
//! Changing an input after the outputs were read at the same point is an error (the
//! navigator decides once per communication point); setting it again to the same value is
//! accepted. A read *before* any input was set at the point (a Jacobi master such as
//! libcosim, or fmpy's `simulate_fmu`, which record the outputs right after `fmi2DoStep` and
//! set the inputs later) and every read in initialisation mode is a *preview*: the outputs
//! for the inputs held from the previous point, computed on a copy of the layer (one clone
//! of the maps per such point), committing nothing; the inputs may still change afterwards.
//! Inputs set in initialisation mode count as set at the start time.
//!
//! # FMU state
//! In memory (`fmi2GetFMUstate`) the model is cloned. Serialised (`fmi2SerializeFMUstate`)
//! the layer is stored by *replay*: the scenario, the parameters and the log of the inputs
//! of every committed communication point (a scan only when it differs from the previous
//! one), and the layer is rebuilt by running [`ReferenceLayer::step`] over the log again,
//! which is deterministic. Cost: the log grows by about 50 bytes per step serialised (about
//! 110 in memory, where every fmi2GetFMUstate copies it) plus the ranges of each new scan
//! (20 Hz by default), and deserialising re-runs the layer over the whole run so far (the
//! navigator's share of the run's time: for 4000 steps of `square_obstacles`, well under a
//! second).
use std::path::PathBuf;
use std::sync::Arc;

use fopid_fmu::fmi2::description::{
    Causality, DefaultExperiment, OutputDependencies, Unit, Value, VarType, Variability, Variable,
    format_real, table_guid,
};
use fopid_fmu::fmi2::shell::{self, Fmi2Model, ShellError};
use fopid_fmu::fmi2::state::ModelState;
use rapier_world::Pose;
use serde::{Deserialize, Serialize};

use super::resources::{SCENARIO_FILE, load_scenario, resource_dir};
use super::robot_world::{MAX_RANGE_OUTPUTS, RANGE_VR_BASE, range_name};
use crate::plant::{PlantOutputs, Sensing};
use crate::reference_layer::{ReferenceLayer, goal_reached};
use crate::scenario::{PlantKind, Scenario};

/// The model identifier (binary `binaries/linux64/Navigator.so`).
pub const MODEL_IDENTIFIER: &str = "Navigator";

/// Which quantity a Navigator variable is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NavVar {
    /// Input x, m.
    X,
    /// Input y, m.
    Y,
    /// Input θ, rad (continuous).
    Theta,
    /// Input v, m/s.
    V,
    /// Input ω, rad/s.
    Omega,
    /// Input: x of the pose the last scan was cast from, m.
    ScanX,
    /// Input: y of that pose, m.
    ScanY,
    /// Input: θ of that pose, rad.
    ScanTheta,
    /// Input: index of the last scan (Integer).
    ScanIndex,
    /// Input: range reading of ray i, m.
    Range(u16),
    /// Output v_d, m/s (setpoint of the velocity loop, eq. 18).
    VD,
    /// Output θ_d, rad (setpoint of the azimuth loop, eq. 19).
    ThetaD,
    /// Output: the goal is reached.
    Arrived,
    /// Output: the navigator or the avoidance layer changed the reference.
    Steering,
    /// Output: the goal is proved unreachable.
    Unreachable,
    /// Parameter navigation (Boolean).
    Navigation,
    /// Parameter scenario (String).
    ScenarioFile,
}

/// The `<UnitDefinitions>`.
pub const UNITS: [Unit; 4] = [
    Unit {
        m: 1,
        ..Unit::named("m")
    },
    Unit {
        rad: 1,
        ..Unit::named("rad")
    },
    Unit {
        m: 1,
        s: -1,
        ..Unit::named("m/s")
    },
    Unit {
        rad: 1,
        s: -1,
        ..Unit::named("rad/s")
    },
];

use Causality::{Input, Output, Parameter};
use VarType::{Boolean, Integer, Real};
use Variability::{Continuous, Discrete, Fixed};

/// The inputs before the range inputs, in `<ModelVariables>` order.
const INPUT_ROWS: [Variable<NavVar>; 9] = [
    Variable::new(
        NavVar::X,
        "x",
        10,
        Input,
        Continuous,
        Real,
        Some("m"),
        "x of the chassis centre (eq. 5), from RobotWorld",
    ),
    Variable::new(
        NavVar::Y,
        "y",
        11,
        Input,
        Continuous,
        Real,
        Some("m"),
        "y of the chassis centre (eq. 5), from RobotWorld",
    ),
    Variable::new(
        NavVar::Theta,
        "theta",
        12,
        Input,
        Continuous,
        Real,
        Some("rad"),
        "Heading (azimuth) theta, continuous, from RobotWorld",
    ),
    Variable::new(
        NavVar::V,
        "v",
        13,
        Input,
        Continuous,
        Real,
        Some("m/s"),
        "Forward speed (eq. 14), from RobotWorld",
    ),
    Variable::new(
        NavVar::Omega,
        "omega",
        14,
        Input,
        Continuous,
        Real,
        Some("rad/s"),
        "Yaw rate (eq. 14), from RobotWorld",
    ),
    Variable::new(
        NavVar::ScanX,
        "scan_x",
        15,
        Input,
        Discrete,
        Real,
        Some("m"),
        "x of the pose the last scan was cast from",
    ),
    Variable::new(
        NavVar::ScanY,
        "scan_y",
        16,
        Input,
        Discrete,
        Real,
        Some("m"),
        "y of the pose the last scan was cast from",
    ),
    Variable::new(
        NavVar::ScanTheta,
        "scan_theta",
        17,
        Input,
        Discrete,
        Real,
        Some("rad"),
        "Heading of the pose the last scan was cast from",
    ),
    Variable {
        min: Some(0),
        ..Variable::new(
            NavVar::ScanIndex,
            "scan_index",
            18,
            Input,
            Discrete,
            Integer,
            None,
            "Index of the last scan: a new scan is integrated into the map when it changes",
        )
    },
];

/// The outputs and parameters, in `<ModelVariables>` order (after the range inputs).
const OTHER_ROWS: [Variable<NavVar>; 7] = [
    Variable::new(
        NavVar::VD,
        "v_d",
        200,
        Output,
        Continuous,
        Real,
        Some("m/s"),
        "Setpoint v_d of the velocity loop (eq. 18)",
    ),
    Variable::new(
        NavVar::ThetaD,
        "theta_d",
        201,
        Output,
        Continuous,
        Real,
        Some("rad"),
        "Setpoint theta_d of the azimuth loop (eq. 19; eq. 20-21 towards a waypoint)",
    ),
    Variable::new(
        NavVar::Arrived,
        "arrived",
        202,
        Output,
        Discrete,
        Boolean,
        None,
        "The position is within the tolerance of the scenario's goal",
    ),
    Variable::new(
        NavVar::Steering,
        "steering",
        203,
        Output,
        Discrete,
        Boolean,
        None,
        "The navigator or the avoidance layer changed the reference",
    ),
    Variable::new(
        NavVar::Unreachable,
        "unreachable",
        204,
        Output,
        Discrete,
        Boolean,
        None,
        "The navigator's map proves the goal unreachable for the robot's footprint (reason logged)",
    ),
    Variable::new(
        NavVar::ScenarioFile,
        "scenario",
        130,
        Parameter,
        Fixed,
        VarType::String,
        None,
        "Scenario file whose reference, [avoidance], [navigation] and [world] are used: a path relative to resources/, an absolute path or a built-in name",
    ),
    Variable::new(
        NavVar::Navigation,
        "navigation",
        131,
        Parameter,
        Fixed,
        Boolean,
        None,
        "Navigate (map, planner, path follower, safety check); false: the [avoidance] layer only (default: the scenario's choice)",
    ),
];

/// The variable table of a Navigator with `rays` range inputs.
pub fn variable_table(rays: usize) -> Result<Vec<Variable<NavVar>>, ShellError> {
    if rays > MAX_RANGE_OUTPUTS {
        return Err(ShellError::Model(format!(
            "the scenario has {rays} range rays; Navigator.fmu provides at most \
             {MAX_RANGE_OUTPUTS} range inputs"
        )));
    }
    let mut table = INPUT_ROWS.to_vec();
    table.extend((0..rays).map(|i| {
        Variable::new(
            NavVar::Range(i as u16),
            range_name(i),
            RANGE_VR_BASE + i as u32,
            Input,
            Discrete,
            Real,
            Some("m"),
            "Range reading of one ray of the last scan, from RobotWorld",
        )
    }));
    table.extend_from_slice(&OTHER_ROWS);
    Ok(table)
}

/// The scan inputs: pose, index and ranges of the last scan.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct ScanInputs {
    pose: [f64; 3],
    index: i32,
    ranges: Vec<f64>,
}

/// One committed communication point (the replay log of a serialised state).
#[derive(Debug, Clone, Serialize, Deserialize)]
struct LogEntry {
    time: f64,
    /// x, y, θ, v, ω.
    plant: [f64; 5],
    /// The scan inputs when they differ from the previous entry's.
    scan: Option<ScanInputs>,
}

/// The outputs at one communication point.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Decision {
    v_d: f64,
    theta_d: f64,
    arrived: bool,
    steering: bool,
    unreachable: bool,
}

/// What stays fixed after the scenario is loaded.
#[derive(Debug)]
struct Setup {
    table: Vec<Variable<NavVar>>,
    ray_angles: Vec<f64>,
    max_range: f64,
    body_radius: f64,
}

/// The Navigator model behind the shell (see the module docs).
#[derive(Debug, Clone)]
pub struct NavigatorModel {
    setup: Arc<Setup>,
    resources: Option<PathBuf>,
    scenario_file: String,
    scenario: Scenario,
    /// The `navigation` parameter when set explicitly.
    navigation: Option<bool>,
    /// x, y, θ, v, ω.
    plant: [f64; 5],
    scan: ScanInputs,
    start_time: f64,
    stop_time: Option<f64>,
    /// The current communication point.
    time: f64,
    /// (h, n): every step so far had the size h, n steps done.
    grid: Option<(f64, u64)>,
    initialized: bool,
    /// Built at the first communication point.
    layer: Option<ReferenceLayer>,
    /// The outputs computed (and committed to the layer) at the current point.
    decision: Option<Decision>,
    /// A preview of the outputs (nothing committed; see the module docs).
    preview: Option<Decision>,
    /// An input was set at the current point (or in initialisation mode for the first).
    inputs_set: bool,
    log: Vec<LogEntry>,
    /// The scan of the last log entry.
    logged_scan: Option<ScanInputs>,
    unreachable_logged: bool,
    events: Vec<String>,
}

/// The serialised form of a [`NavigatorModel`] (inside the shell's FMU-state framing): the
/// scenario, the parameters, the inputs and the replay log (see the module docs).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct NavigatorSnapshot {
    resources: Option<PathBuf>,
    scenario_file: String,
    /// The loaded scenario as TOML.
    scenario: String,
    navigation: Option<bool>,
    plant: [f64; 5],
    scan: ScanInputs,
    start_time: f64,
    stop_time: Option<f64>,
    time: f64,
    grid: Option<(f64, u64)>,
    /// Whether the outputs had been computed at the current point.
    decided: bool,
    /// Whether an input was set at the current point.
    inputs_set: bool,
    log: Vec<LogEntry>,
    unreachable_logged: bool,
}

fn plant_outputs(p: &[f64; 5]) -> PlantOutputs {
    PlantOutputs {
        x: p[0],
        y: p[1],
        theta: p[2],
        v: p[3],
        omega: p[4],
    }
}

impl NavigatorModel {
    /// A model of `scenario`, loaded from `scenario_file` in `resources` (both as the
    /// `scenario` parameter and the FMU's resources directory will report them). The error
    /// names what is wrong with the scenario's reference layer.
    pub fn from_scenario(
        scenario: Scenario,
        scenario_file: &str,
        resources: Option<PathBuf>,
    ) -> Result<Self, ShellError> {
        let desc = scenario.world_description();
        let setup = Setup {
            table: variable_table(desc.sensors.count)?,
            ray_angles: desc.sensors.ray_angles(),
            max_range: desc.sensors.max_range,
            body_radius: desc.chassis.bounding_radius(),
        };
        let start = desc.start;
        let model = NavigatorModel {
            plant: [start.x, start.y, start.theta, 0.0, 0.0],
            scan: ScanInputs {
                pose: [start.x, start.y, start.theta],
                index: 0,
                ranges: vec![setup.max_range; setup.ray_angles.len()],
            },
            setup: Arc::new(setup),
            resources,
            scenario_file: scenario_file.to_string(),
            scenario,
            navigation: None,
            start_time: 0.0,
            stop_time: None,
            time: 0.0,
            grid: None,
            initialized: false,
            layer: None,
            decision: None,
            preview: None,
            inputs_set: false,
            log: Vec::new(),
            logged_scan: None,
            unreachable_logged: false,
            events: Vec::new(),
        };
        model.check_layer()?;
        Ok(model)
    }

    /// The number of range inputs.
    pub fn rays(&self) -> usize {
        self.setup.ray_angles.len()
    }

    /// The scenario the layer is built from: the loaded one on the rapier plant, with the
    /// `navigation` parameter applied.
    fn run_scenario(&self) -> Scenario {
        let mut s = self.scenario.clone();
        s.plant = PlantKind::Rapier;
        if let Some(on) = self.navigation {
            let mut spec = s.navigation.unwrap_or_default();
            spec.enabled = on;
            s.navigation = Some(spec);
        }
        s
    }

    fn navigating(&self) -> bool {
        self.run_scenario().navigation_spec().is_some()
    }

    /// Build the layer once from the scenario's start, for its error.
    fn check_layer(&self) -> Result<(), ShellError> {
        let s = self.run_scenario();
        if self.navigation == Some(true)
            && !matches!(
                s.reference,
                crate::reference::ReferenceSpec::Waypoints { .. }
            )
        {
            return Err(ShellError::Model(format!(
                "navigation = true needs a waypoint reference; scenario \"{}\" has a {} reference",
                self.scenario_file,
                s.reference.kind()
            )));
        }
        ReferenceLayer::from_scenario(&s, &plant_outputs(&self.plant))
            .map(drop)
            .map_err(|e| {
                ShellError::Model(format!(
                    "scenario \"{}\": the reference layer cannot be built: {e}",
                    self.scenario_file
                ))
            })
    }

    /// Load another scenario for the `scenario` parameter (same number of rays).
    fn load(&mut self, name: &str) -> Result<(), ShellError> {
        let scenario = load_scenario(self.resources.as_deref(), name)?;
        let rays = scenario.world_description().sensors.count;
        if rays != self.rays() {
            return Err(ShellError::Model(format!(
                "scenario \"{name}\" has {rays} range rays, but this Navigator.fmu was packaged \
                 with {} (its modelDescription lists one input per ray); package one for it \
                 with `fopid fmu --model navigator --scenario {name}`",
                self.rays()
            )));
        }
        let mut model = NavigatorModel::from_scenario(scenario, name, self.resources.clone())?;
        model.navigation = self.navigation;
        model.check_layer()?;
        *self = model;
        Ok(())
    }

    /// The layer's outputs for the given inputs at `time` (the layer built from these inputs
    /// if it does not exist yet); logs the unreachable verdict once when `log` is set.
    fn evaluate(
        &mut self,
        layer: &mut Option<ReferenceLayer>,
        plant: &[f64; 5],
        scan: &ScanInputs,
        time: f64,
        log: bool,
    ) -> Result<Decision, ShellError> {
        let o = plant_outputs(plant);
        if layer.is_none() {
            let built = ReferenceLayer::from_scenario(&self.run_scenario(), &o).map_err(|e| {
                ShellError::Model(format!("the reference layer cannot be built: {e}"))
            })?;
            *layer = Some(built);
        }
        let layer = layer.as_mut().expect("layer was just built");
        let index = u64::try_from(scan.index)
            .map_err(|_| ShellError::Model(format!("scan_index = {} is negative", scan.index)))?;
        let sensing = (!scan.ranges.is_empty()).then(|| Sensing {
            ranges: &scan.ranges,
            ray_angles: &self.setup.ray_angles,
            scan_pose: Pose {
                x: scan.pose[0],
                y: scan.pose[1],
                theta: scan.pose[2],
            },
            scan_index: index,
            max_range: self.setup.max_range,
            body_radius: self.setup.body_radius,
        });
        let out = layer.step(time, &o, sensing.as_ref());
        let unreachable = layer.unreachable();
        if let Some(reason) = unreachable
            && log
            && !self.unreachable_logged
        {
            self.unreachable_logged = true;
            self.events.push(format!(
                "at t = {} s the goal is unreachable: {reason}",
                format_real(time)
            ));
        }
        Ok(Decision {
            v_d: out.sample.v_d,
            theta_d: out.sample.theta_d,
            arrived: self
                .scenario
                .goal_point()
                .is_some_and(|goal| goal_reached(goal, &o)),
            steering: out.steering,
            unreachable: unreachable.is_some(),
        })
    }

    /// The outputs read at the current communication point: committed once an input was
    /// set at the point, else a preview (see the module docs).
    fn read_outputs(&mut self) -> Result<Decision, ShellError> {
        if self.initialized && self.inputs_set {
            return self.decide();
        }
        if let Some(d) = self.decision {
            return Ok(d);
        }
        if let Some(d) = self.preview {
            return Ok(d);
        }
        let (plant, scan, time) = (self.plant, self.scan.clone(), self.time);
        let mut layer = self.layer.clone();
        let d = self.evaluate(&mut layer, &plant, &scan, time, false)?;
        self.preview = Some(d);
        Ok(d)
    }

    /// The outputs at the current communication point, computed and committed to the layer
    /// if not yet (see the module docs).
    fn decide(&mut self) -> Result<Decision, ShellError> {
        if let Some(d) = self.decision {
            return Ok(d);
        }
        let (plant, scan, time) = (self.plant, self.scan.clone(), self.time);
        let mut layer = self.layer.take();
        let d = self.evaluate(&mut layer, &plant, &scan, time, true);
        self.layer = layer;
        let d = d?;
        self.decision = Some(d);
        Ok(d)
    }

    /// Append the current point's inputs to the replay log.
    fn log_point(&mut self) {
        let scan = (self.logged_scan.as_ref() != Some(&self.scan)).then(|| self.scan.clone());
        if scan.is_some() {
            self.logged_scan = Some(self.scan.clone());
        }
        self.log.push(LogEntry {
            time: self.time,
            plant: self.plant,
            scan,
        });
    }

    /// Rebuild the layer by running it over `log` (a restored state).
    fn replay(&mut self, log: Vec<LogEntry>) -> Result<(), ShellError> {
        let mut layer = None;
        let mut scan: Option<ScanInputs> = None;
        for entry in &log {
            if let Some(s) = &entry.scan {
                scan = Some(s.clone());
            }
            let s = scan.as_ref().ok_or_else(|| {
                ShellError::BadFmuState("the replay log starts without a scan".into())
            })?;
            self.evaluate(&mut layer, &entry.plant, s, entry.time, false)?;
        }
        self.layer = layer;
        self.logged_scan = scan;
        self.log = log;
        Ok(())
    }

    fn set_input(&mut self, var: &Variable<NavVar>, value: Value) -> Result<(), ShellError> {
        let changed = |old: Value| match (old, value) {
            (Value::Real(a), Value::Real(b)) => a.to_bits() != b.to_bits(),
            (a, b) => a != b,
        };
        if let Value::Real(x) = value
            && !x.is_finite()
        {
            return Err(ShellError::NotFiniteInput {
                name: var.name,
                value: x,
            });
        }
        if let Value::Integer(n) = value
            && n < 0
        {
            return Err(ShellError::Model(format!(
                "input {} = {n} is negative (a scan index)",
                var.name
            )));
        }
        let old = self.input(var.id);
        self.inputs_set = true;
        if !changed(old) {
            return Ok(());
        }
        if self.decision.is_some() {
            return Err(ShellError::NotSettable {
                name: var.name,
                vr: var.value_reference,
                reason: format!(
                    "the outputs at t = {} were already read: the navigator decides once per \
                     communication point, so set every input before reading v_d, theta_d, \
                     arrived, steering or unreachable",
                    format_real(self.time)
                ),
            });
        }
        self.preview = None;
        match (var.id, value) {
            (NavVar::X, Value::Real(x)) => self.plant[0] = x,
            (NavVar::Y, Value::Real(x)) => self.plant[1] = x,
            (NavVar::Theta, Value::Real(x)) => self.plant[2] = x,
            (NavVar::V, Value::Real(x)) => self.plant[3] = x,
            (NavVar::Omega, Value::Real(x)) => self.plant[4] = x,
            (NavVar::ScanX, Value::Real(x)) => self.scan.pose[0] = x,
            (NavVar::ScanY, Value::Real(x)) => self.scan.pose[1] = x,
            (NavVar::ScanTheta, Value::Real(x)) => self.scan.pose[2] = x,
            (NavVar::ScanIndex, Value::Integer(n)) => self.scan.index = n,
            (NavVar::Range(i), Value::Real(x)) => self.scan.ranges[usize::from(i)] = x,
            (id, value) => unreachable!("{id:?} = {value:?}: the shell checked the type"),
        }
        Ok(())
    }

    fn input(&self, id: NavVar) -> Value {
        match id {
            NavVar::X => Value::Real(self.plant[0]),
            NavVar::Y => Value::Real(self.plant[1]),
            NavVar::Theta => Value::Real(self.plant[2]),
            NavVar::V => Value::Real(self.plant[3]),
            NavVar::Omega => Value::Real(self.plant[4]),
            NavVar::ScanX => Value::Real(self.scan.pose[0]),
            NavVar::ScanY => Value::Real(self.scan.pose[1]),
            NavVar::ScanTheta => Value::Real(self.scan.pose[2]),
            NavVar::ScanIndex => Value::Integer(self.scan.index),
            NavVar::Range(i) => Value::Real(self.scan.ranges[usize::from(i)]),
            other => unreachable!("{other:?} is not an input"),
        }
    }

    fn fixed_parameter_error(var: &Variable<NavVar>, state: ModelState) -> ShellError {
        ShellError::NotSettable {
            name: var.name,
            vr: var.value_reference,
            reason: format!(
                "it is a fixed parameter, settable only before fmi2ExitInitializationMode \
                 (state is {state})"
            ),
        }
    }
}

fn before_initialization(state: ModelState) -> bool {
    matches!(
        state,
        ModelState::Instantiated | ModelState::InitializationMode
    )
}

impl Fmi2Model for NavigatorModel {
    type Id = NavVar;
    type Snapshot = NavigatorSnapshot;
    const MODEL_IDENTIFIER: &'static str = MODEL_IDENTIFIER;
    const DESCRIPTION: &'static str = "Reference layer of a wheeled mobile robot: the \
        scenario's reference (eq. 20-21, 29-30), then the navigator (map, planner, path \
        follower, safety check) or the obstacle avoidance of section 3C, from the plant's pose \
        and range scans to the setpoints v_d and theta_d of the two FOPID loops";
    const STATE_MAGIC: [u8; 8] = *b"NAVIGFMU";
    const STATE_FORMAT_VERSION: u32 = 1;

    fn guid(&self) -> String {
        table_guid("3e7a9c41", &self.setup.table)
    }

    fn variables(&self) -> &[Variable<NavVar>] {
        &self.setup.table
    }

    fn by_value_reference(&self, vr: u32) -> Option<&Variable<NavVar>> {
        let table = &self.setup.table;
        if vr >= RANGE_VR_BASE {
            let i = (vr - RANGE_VR_BASE) as usize;
            return table
                .get(INPUT_ROWS.len() + i)
                .filter(|v| v.value_reference == vr && matches!(v.id, NavVar::Range(_)));
        }
        table.iter().find(|v| v.value_reference == vr)
    }

    fn units(&self) -> &[Unit] {
        &UNITS
    }

    /// The scenario's duration and communication step.
    fn default_experiment(&self) -> DefaultExperiment {
        DefaultExperiment {
            start_time: 0.0,
            stop_time: Some(self.scenario.duration),
            step_size: self.scenario.communication_step,
        }
    }

    /// Inputs start at the scenario's start pose, at rest, with every ray reading max_range.
    fn start(&self, var: &Variable<NavVar>) -> Option<Value> {
        match var.causality {
            Input => {
                let s = self.scenario.world_description().start;
                Some(match var.id {
                    NavVar::X | NavVar::ScanX => Value::Real(s.x),
                    NavVar::Y | NavVar::ScanY => Value::Real(s.y),
                    NavVar::Theta | NavVar::ScanTheta => Value::Real(s.theta),
                    NavVar::ScanIndex => Value::Integer(0),
                    NavVar::Range(_) => Value::Real(self.setup.max_range),
                    _ => Value::Real(0.0),
                })
            }
            Output => None,
            Parameter => (var.id == NavVar::Navigation).then(|| Value::Boolean(self.navigating())),
        }
    }

    fn string_start(&self, var: &Variable<NavVar>) -> Option<String> {
        (var.id == NavVar::ScenarioFile).then(|| self.scenario_file.clone())
    }

    /// Direct feedthrough: every output depends on every input at the same point.
    fn output_dependencies(&self, _: &Variable<NavVar>) -> OutputDependencies {
        OutputDependencies::AllInputs
    }

    fn instantiate(resources: Option<&str>) -> Result<Self, ShellError> {
        let uri = resources.ok_or_else(|| {
            ShellError::Model(format!(
                "fmuResourceLocation is NULL: Navigator reads its scenario from \
                 resources/{SCENARIO_FILE}"
            ))
        })?;
        let dir = resource_dir(uri)?;
        let scenario = load_scenario(Some(&dir), SCENARIO_FILE)?;
        NavigatorModel::from_scenario(scenario, SCENARIO_FILE, Some(dir))
    }

    fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> Result<(), ShellError> {
        shell::check_experiment(start, stop)?;
        self.start_time = start;
        self.stop_time = stop;
        self.time = start;
        self.preview = None;
        Ok(())
    }

    fn exit_initialization(&mut self) -> Result<(), ShellError> {
        self.check_layer()?;
        self.time = self.start_time;
        self.grid = None;
        self.initialized = true;
        self.preview = None;
        Ok(())
    }

    fn initialization_summary(&self) -> String {
        let s = self.run_scenario();
        format!(
            "scenario {} ({} reference, {} range rays), {} at t = {} s",
            self.scenario_file,
            s.reference.kind(),
            self.rays(),
            if self.navigating() {
                "navigating"
            } else if s.avoidance.is_some() {
                "obstacle avoidance (section 3C)"
            } else {
                "reference passed through"
            },
            self.time
        )
    }

    fn get(&mut self, var: &Variable<NavVar>) -> Result<Value, ShellError> {
        match var.causality {
            Input => Ok(self.input(var.id)),
            Parameter => Ok(Value::Boolean(self.navigating())),
            Output => {
                let d = self.read_outputs()?;
                Ok(match var.id {
                    NavVar::VD => Value::Real(d.v_d),
                    NavVar::ThetaD => Value::Real(d.theta_d),
                    NavVar::Arrived => Value::Boolean(d.arrived),
                    NavVar::Steering => Value::Boolean(d.steering),
                    _ => Value::Boolean(d.unreachable),
                })
            }
        }
    }

    fn set(
        &mut self,
        var: &Variable<NavVar>,
        value: Value,
        state: ModelState,
    ) -> Result<(), ShellError> {
        match var.causality {
            Output => Err(ShellError::NotSettable {
                name: var.name,
                vr: var.value_reference,
                reason: "it is an output, computed by the FMU".into(),
            }),
            Input => self.set_input(var, value),
            Parameter => {
                if !before_initialization(state) {
                    return Err(Self::fixed_parameter_error(var, state));
                }
                let Value::Boolean(on) = value else {
                    unreachable!("navigation is Boolean; the shell checked the type")
                };
                let old = self.navigation.replace(on);
                self.check_layer().inspect_err(|_| self.navigation = old)?;
                self.layer = None;
                self.preview = None;
                Ok(())
            }
        }
    }

    fn get_string(&self, var: &Variable<NavVar>) -> Result<String, ShellError> {
        debug_assert_eq!(var.id, NavVar::ScenarioFile);
        Ok(self.scenario_file.clone())
    }

    fn set_string(
        &mut self,
        var: &Variable<NavVar>,
        value: &str,
        state: ModelState,
    ) -> Result<(), ShellError> {
        if !before_initialization(state) {
            return Err(Self::fixed_parameter_error(var, state));
        }
        let (plant, scan, start, stop, inputs_set) = (
            self.plant,
            self.scan.clone(),
            self.start_time,
            self.stop_time,
            self.inputs_set,
        );
        self.load(value)?;
        // Inputs and the experiment set so far stay.
        self.plant = plant;
        self.scan = scan;
        self.inputs_set = inputs_set;
        self.start_time = start;
        self.stop_time = stop;
        self.time = start;
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64) -> Result<(), ShellError> {
        let end = shell::check_step(self.time, self.stop_time, t, h)?;
        self.decide()?;
        self.log_point();
        self.decision = None;
        self.preview = None;
        self.inputs_set = false;
        self.grid = match self.grid {
            None if self.log.len() == 1 => Some((h, 1)),
            Some((step, n)) if step.to_bits() == h.to_bits() => Some((step, n + 1)),
            _ => None,
        };
        self.time = match self.grid {
            Some((step, n)) => self.start_time + n as f64 * step,
            None => end,
        };
        Ok(())
    }

    fn time(&self) -> f64 {
        self.time
    }

    fn take_events(&mut self) -> Vec<String> {
        std::mem::take(&mut self.events)
    }

    fn snapshot(&self) -> NavigatorSnapshot {
        NavigatorSnapshot {
            resources: self.resources.clone(),
            scenario_file: self.scenario_file.clone(),
            scenario: self.scenario.to_toml().unwrap_or_default(),
            navigation: self.navigation,
            plant: self.plant,
            scan: self.scan.clone(),
            start_time: self.start_time,
            stop_time: self.stop_time,
            time: self.time,
            grid: self.grid,
            decided: self.decision.is_some(),
            inputs_set: self.inputs_set,
            log: self.log.clone(),
            unreachable_logged: self.unreachable_logged,
        }
    }

    fn from_snapshot(s: NavigatorSnapshot, state: ModelState) -> Result<Self, ShellError> {
        let bad = |m: String| ShellError::BadFmuState(m);
        let scenario = Scenario::from_toml(&s.scenario, &s.scenario_file)
            .map_err(|e| bad(format!("the scenario in the state is invalid: {e}")))?;
        let mut model = NavigatorModel::from_scenario(scenario, &s.scenario_file, s.resources)
            .map_err(|e| bad(e.to_string()))?;
        let finite = s.plant.iter().chain(&s.scan.pose).chain(&s.scan.ranges);
        if s.scan.ranges.len() != model.rays()
            || s.log.iter().any(|e| {
                e.scan
                    .as_ref()
                    .is_some_and(|scan| scan.ranges.len() != model.rays())
            })
        {
            return Err(bad("the scans do not match the scenario's rays".into()));
        }
        if let Some(x) = finite
            .chain([&s.start_time, &s.time])
            .find(|x| !x.is_finite())
        {
            return Err(bad(format!("an input or time = {x} is not finite")));
        }
        let initialized = !before_initialization(state);
        if !initialized && (!s.log.is_empty() || s.decided) {
            return Err(bad(format!(
                "a state in mode {state} cannot have committed communication points"
            )));
        }
        model.navigation = s.navigation;
        model.plant = s.plant;
        model.scan = s.scan;
        model.start_time = s.start_time;
        model.stop_time = s.stop_time;
        model.time = s.time;
        model.grid = s.grid;
        model.initialized = initialized;
        model.inputs_set = s.inputs_set;
        model.replay(s.log)?;
        if s.decided {
            model.decide()?;
        }
        model.unreachable_logged = s.unreachable_logged;
        model.events.clear();
        Ok(model)
    }
}
