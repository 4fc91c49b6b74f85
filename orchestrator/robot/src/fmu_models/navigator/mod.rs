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
use std::sync::Arc;

use fopid_fmu::fmi2::description::Causality::{self, Input, Output, Parameter};
use fopid_fmu::fmi2::description::{
    OutputDependencies, Unit, Value, Variable, format_real, table_guid,
};
use fopid_fmu::fmi2::shell::{Fmi2Model, ShellError};
use fopid_fmu::fmi2::state::ModelState;
use rapier_world::Pose;
use serde::{Deserialize, Serialize};

use super::experiment::{
    Experiment, check_fixed_parameter, finite_input, initialized, output_not_settable,
};
use super::scenario_parameter::{
    ScenarioModel, ScenarioParameter, ScenarioSnapshot, scenario_parameter_functions,
};
use super::signals::{WorldSignal, find_variable};
use crate::plant::{PlantOutputs, Sensing};
use crate::reference_layer::{ReferenceLayer, goal_reached};
use crate::scenario::{PlantKind, Scenario};

mod variables;

use variables::INPUT_ROWS;
pub use variables::{NavVar, UNITS, variable_table};

/// The model identifier (binary `binaries/linux64/Navigator.so`).
pub const MODEL_IDENTIFIER: &str = "Navigator";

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
    scenario_parameter: ScenarioParameter,
    /// The `navigation` parameter when set explicitly.
    navigation: Option<bool>,
    /// x, y, θ, v, ω.
    plant: [f64; 5],
    scan: ScanInputs,
    experiment: Experiment,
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
    scenario: ScenarioSnapshot,
    navigation: Option<bool>,
    plant: [f64; 5],
    scan: ScanInputs,
    experiment: Experiment,
    grid: Option<(f64, u64)>,
    /// Whether the outputs had been computed at the current point.
    decided: bool,
    /// Whether an input was set at the current point.
    inputs_set: bool,
    log: Vec<LogEntry>,
    unreachable_logged: bool,
}

/// The Real inputs are held in [`WorldSignal::ALL`] order: the first five (x, y, θ, v, ω) in
/// `plant`, the next three (the scan's x, y, θ) in `scan.pose`.
const PLANT_SIGNALS: usize = 5;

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
    /// The number of range inputs.
    pub fn rays(&self) -> usize {
        self.setup.ray_angles.len()
    }

    /// The scenario the layer is built from: the loaded one on the rapier plant, with the
    /// `navigation` parameter applied.
    fn run_scenario(&self) -> Scenario {
        let mut s = self.scenario().clone();
        s.plant = PlantKind::Rapier;
        if let Some(on) = self.navigation {
            let mut spec = s.navigation.unwrap_or_default();
            spec.enabled = on;
            s.navigation = Some(spec);
        }
        s
    }

    /// The loaded scenario.
    fn scenario(&self) -> &Scenario {
        self.scenario_parameter.scenario()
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
                self.scenario_parameter.file(),
                s.reference.kind()
            )));
        }
        ReferenceLayer::from_scenario(&s, &plant_outputs(&self.plant))
            .map(drop)
            .map_err(|e| {
                ShellError::Model(format!(
                    "scenario \"{}\": the reference layer cannot be built: {e}",
                    self.scenario_parameter.file()
                ))
            })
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
                .scenario()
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
        let (plant, scan, time) = (self.plant, self.scan.clone(), self.experiment.time);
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
        let (plant, scan, time) = (self.plant, self.scan.clone(), self.experiment.time);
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
            time: self.experiment.time,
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
        if let Value::Real(x) = value {
            finite_input(var, x)?;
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
                    format_real(self.experiment.time)
                ),
            });
        }
        self.preview = None;
        match (var.id, value) {
            (NavVar::Signal(WorldSignal::ScanIndex), Value::Integer(n)) => self.scan.index = n,
            (NavVar::Signal(s), Value::Real(x)) => match s as usize {
                i if i < PLANT_SIGNALS => self.plant[i] = x,
                i => self.scan.pose[i - PLANT_SIGNALS] = x,
            },
            (NavVar::Range(i), Value::Real(x)) => self.scan.ranges[usize::from(i)] = x,
            (id, value) => unreachable!("{id:?} = {value:?}: the shell checked the type"),
        }
        Ok(())
    }

    fn input(&self, id: NavVar) -> Value {
        match id {
            NavVar::Signal(WorldSignal::ScanIndex) => Value::Integer(self.scan.index),
            NavVar::Signal(s) => Value::Real(match s as usize {
                i if i < PLANT_SIGNALS => self.plant[i],
                i => self.scan.pose[i - PLANT_SIGNALS],
            }),
            NavVar::Range(i) => Value::Real(self.scan.ranges[usize::from(i)]),
            other => unreachable!("{other:?} is not an input"),
        }
    }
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
        find_variable(&self.setup.table, INPUT_ROWS.len(), vr)
    }

    fn units(&self) -> &[Unit] {
        &UNITS
    }

    scenario_parameter_functions!();

    /// Inputs start at the scenario's start pose, at rest, with every ray reading max_range.
    fn start(&self, var: &Variable<NavVar>) -> Option<Value> {
        match var.causality {
            Input => {
                let s = self.scenario().world_description().start;
                Some(match var.id {
                    NavVar::Signal(WorldSignal::X | WorldSignal::ScanX) => Value::Real(s.x),
                    NavVar::Signal(WorldSignal::Y | WorldSignal::ScanY) => Value::Real(s.y),
                    NavVar::Signal(WorldSignal::Theta | WorldSignal::ScanTheta) => {
                        Value::Real(s.theta)
                    }
                    NavVar::Signal(WorldSignal::ScanIndex) => Value::Integer(0),
                    NavVar::Range(_) => Value::Real(self.setup.max_range),
                    _ => Value::Real(0.0),
                })
            }
            Output => None,
            Parameter => (var.id == NavVar::Navigation).then(|| Value::Boolean(self.navigating())),
        }
    }

    /// Direct feedthrough: every output depends on every input at the same point.
    fn output_dependencies(&self, _: &Variable<NavVar>) -> OutputDependencies {
        OutputDependencies::AllInputs
    }

    fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> Result<(), ShellError> {
        self.experiment.setup(start, stop)?;
        self.preview = None;
        Ok(())
    }

    fn exit_initialization(&mut self) -> Result<(), ShellError> {
        self.check_layer()?;
        self.experiment.restart();
        self.grid = None;
        self.initialized = true;
        self.preview = None;
        Ok(())
    }

    fn initialization_summary(&self) -> String {
        let s = self.run_scenario();
        format!(
            "scenario {} ({} reference, {} range rays), {} at t = {} s",
            self.scenario_parameter.file(),
            s.reference.kind(),
            self.rays(),
            if self.navigating() {
                "navigating"
            } else if s.avoidance.is_some() {
                "obstacle avoidance (section 3C)"
            } else {
                "reference passed through"
            },
            self.experiment.time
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
            Output => Err(output_not_settable(var)),
            Input => self.set_input(var, value),
            Parameter => {
                check_fixed_parameter(var, state)?;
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

    fn do_step(&mut self, t: f64, h: f64) -> Result<(), ShellError> {
        let end = self.experiment.check_step(t, h)?;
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
        self.experiment.time = match self.grid {
            Some((step, n)) => self.experiment.start_time + n as f64 * step,
            None => end,
        };
        Ok(())
    }

    fn time(&self) -> f64 {
        self.experiment.time
    }

    fn take_events(&mut self) -> Vec<String> {
        std::mem::take(&mut self.events)
    }

    fn snapshot(&self) -> NavigatorSnapshot {
        NavigatorSnapshot {
            scenario: self.scenario_parameter.snapshot(),
            navigation: self.navigation,
            plant: self.plant,
            scan: self.scan.clone(),
            experiment: self.experiment,
            grid: self.grid,
            decided: self.decision.is_some(),
            inputs_set: self.inputs_set,
            log: self.log.clone(),
            unreachable_logged: self.unreachable_logged,
        }
    }

    fn from_snapshot(s: NavigatorSnapshot, state: ModelState) -> Result<Self, ShellError> {
        let bad = |m: String| ShellError::BadFmuState(m);
        let mut model = Self::from_scenario_snapshot(s.scenario)?;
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
        // The logged inputs obey the rules of fmi2SetReal/fmi2SetInteger as the current ones.
        let logged = s.log.iter().flat_map(|e| {
            let scan = e.scan.iter().flat_map(|c| c.pose.iter().chain(&c.ranges));
            e.plant.iter().chain([&e.time]).chain(scan)
        });
        if let Some(x) = finite
            .chain([&s.experiment.start_time, &s.experiment.time])
            .chain(logged)
            .find(|x| !x.is_finite())
        {
            return Err(bad(format!("an input or time = {x} is not finite")));
        }
        let mut scans =
            std::iter::once(&s.scan).chain(s.log.iter().filter_map(|e| e.scan.as_ref()));
        if let Some(scan) = scans.find(|c| c.index < 0) {
            return Err(bad(format!("scan_index = {} is negative", scan.index)));
        }
        let initialized = initialized(state);
        if !initialized && (!s.log.is_empty() || s.decided) {
            return Err(bad(format!(
                "a state in mode {state} cannot have committed communication points"
            )));
        }
        model.navigation = s.navigation;
        model.plant = s.plant;
        model.scan = s.scan;
        model.experiment = s.experiment;
        model.grid = s.grid;
        model.initialized = initialized;
        model.inputs_set = s.inputs_set;
        // The replayed layer refuses what the live one would: the state is what is wrong.
        let replayed = |e: ShellError| match e {
            ShellError::BadFmuState(m) => ShellError::BadFmuState(m),
            other => bad(format!("the replay of its inputs fails: {other}")),
        };
        model.replay(s.log).map_err(replayed)?;
        if s.decided {
            model.decide().map_err(replayed)?;
        }
        model.unreachable_logged = s.unreachable_logged;
        model.events.clear();
        Ok(model)
    }
}

impl ScenarioModel for NavigatorModel {
    const READS: &'static str = "its scenario";
    const CLI_MODEL: &'static str = "navigator";
    const RANGE_CAUSALITY: Causality = Causality::Input;

    /// The error names what is wrong with the scenario's reference layer.
    fn from_parameter(scenario_parameter: ScenarioParameter) -> Result<Self, ShellError> {
        let desc = scenario_parameter.scenario().world_description();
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
            scenario_parameter,
            navigation: None,
            experiment: Experiment::default(),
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

    fn scenario_parameter(&self) -> &ScenarioParameter {
        &self.scenario_parameter
    }

    /// Another scenario with the same number of rays, keeping the `navigation` parameter, the
    /// inputs and the experiment set so far.
    fn load_scenario(&mut self, name: &str) -> Result<(), ShellError> {
        let scenario = self.scenario_parameter.load::<Self>(name, self.rays())?;
        let mut model = NavigatorModel::from_parameter(scenario)?;
        model.navigation = self.navigation;
        model.check_layer()?;
        model.plant = self.plant;
        model.scan = self.scan.clone();
        model.inputs_set = self.inputs_set;
        model.experiment = self.experiment;
        model.experiment.restart();
        *self = model;
        Ok(())
    }
}
