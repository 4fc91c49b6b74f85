//! `RobotWorld.fmu`: the rapier world of a scenario (the `rapier-world` crate: robot with
//! motor-driven wheels, eq. 9–11, arena, obstacles, range sensors) as an FMI 2.0
//! Co-Simulation model of the generic shell.
//!
//! - **Inputs**: the two loop outputs `u_v`, `u_phi`, mixed inside by eq. 16–17
//!   (u_r = u_v + u_φ, u_l = u_v − u_φ), or, with the parameter `wheel_inputs = true`, the raw
//!   wheel inputs `u_r`, `u_l`. The other pair is ignored.
//! - **Outputs** (states: no direct feedthrough; they change only in `fmi2DoStep`): the pose
//!   `x`, `y`, `theta` (continuous, not wrapped), forward speed `v`, yaw rate `omega` (eq. 5,
//!   14); one output `range_i` per ray of the scenario's sensors (the last scan, held between
//!   scans) with the pose it was cast from (`scan_x`, `scan_y`, `scan_theta`) and its index
//!   `scan_index`; the number of collisions begun so far, the smallest clearance so far and
//!   the distance from the goal.
//! - **Parameters**: the robot of `[robot]` (`M`, `Iv`, `Iw`, `l`, `r`, `c`, `k`), the start
//!   pose `x0`, `y0`, `theta0` (`[initial]`), the goal `goal_x`, `goal_y`, `wheel_inputs`, and
//!   the String `scenario`: the scenario file whose `[world]` (arena, obstacles, sensors,
//!   ground contact) is simulated, by default `scenario.toml` in the FMU's `resources/`
//!   (chosen when the FMU is packaged). Every parameter's start value is the loaded
//!   scenario's; a parameter set explicitly keeps its value when another scenario is loaded.
//!
//! The number of range outputs is fixed by the packaged scenario (the modelDescription lists
//! them); a scenario with another ray count is refused with a message saying how to package
//! one for it. The GUID is derived from the variable table ([`table_guid`]).
//!
//! One `fmi2DoStep(t, h)` is one world step of h with the inputs held: the same call the
//! co-simulation master's rapier plant ([`RapierRobot`]) makes, so a loop of FMUs reproduces
//! the native run.
use std::path::PathBuf;
use std::sync::{Arc, OnceLock};

use fopid_fmu::fmi2::description::{
    Causality, DefaultExperiment, OutputDependencies, Unit, Value, VarType, Variability, Variable,
    table_guid,
};
use fopid_fmu::fmi2::shell::{self, Fmi2Model, ShellError};
use fopid_fmu::fmi2::state::ModelState;
use serde::{Deserialize, Serialize};

use super::resources::{SCENARIO_FILE, load_scenario, resource_dir};
use crate::plant::{Plant, RapierRobot, wheel_inputs};
use crate::scenario::Scenario;

/// The model identifier (binary `binaries/linux64/RobotWorld.so`).
pub const MODEL_IDENTIFIER: &str = "RobotWorld";

/// The most range outputs a RobotWorld FMU can have (one per ray).
pub const MAX_RANGE_OUTPUTS: usize = 1024;

/// Value reference of `range_0`; ray i is `RANGE_VR_BASE + i`.
pub const RANGE_VR_BASE: u32 = 1000;

/// Which quantity a RobotWorld variable is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RobotVar {
    /// Input u_v, the velocity loop's output (eq. 16–17).
    UV,
    /// Input u_φ, the azimuth loop's output (eq. 16–17).
    UPhi,
    /// Input u_r, the right wheel's input (with `wheel_inputs`).
    UR,
    /// Input u_l, the left wheel's input (with `wheel_inputs`).
    UL,
    /// Output x, m.
    X,
    /// Output y, m.
    Y,
    /// Output θ, rad (continuous).
    Theta,
    /// Output v, m/s.
    V,
    /// Output ω, rad/s.
    Omega,
    /// Output: x of the pose the last scan was cast from, m.
    ScanX,
    /// Output: y of that pose, m.
    ScanY,
    /// Output: θ of that pose, rad.
    ScanTheta,
    /// Output: index of the last scan (0 = the scan cast when the world was built).
    ScanIndex,
    /// Output: collisions begun so far.
    Collisions,
    /// Output: the smallest chassis–obstacle clearance so far, m.
    MinClearance,
    /// Output: distance from the goal (goal_x, goal_y), m.
    GoalDistance,
    /// Output: range reading of ray i, m.
    Range(u16),
    /// A robot parameter of `[robot]` (eq. 9–11).
    Robot(RobotParameter),
    /// Parameter x0, m.
    X0,
    /// Parameter y0, m.
    Y0,
    /// Parameter θ0, rad.
    Theta0,
    /// Parameter goal_x, m.
    GoalX,
    /// Parameter goal_y, m.
    GoalY,
    /// Parameter wheel_inputs.
    WheelInputs,
    /// Parameter scenario (String).
    ScenarioFile,
}

/// The seven robot parameters of eq. 9–11, by their `[robot]` names.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RobotParameter {
    /// M, kg.
    Mass,
    /// Iv, kg m².
    InertiaV,
    /// Iw, kg m².
    InertiaW,
    /// l (half-track), m.
    L,
    /// r (wheel radius), m.
    R,
    /// c (viscous friction), kg m²/s.
    C,
    /// k (torque per unit input), N m.
    K,
}

impl RobotParameter {
    const ALL: [RobotParameter; 7] = [
        RobotParameter::Mass,
        RobotParameter::InertiaV,
        RobotParameter::InertiaW,
        RobotParameter::L,
        RobotParameter::R,
        RobotParameter::C,
        RobotParameter::K,
    ];

    fn slot(self, robot: &mut rapier_world::RobotParameters) -> &mut f64 {
        match self {
            RobotParameter::Mass => &mut robot.mass,
            RobotParameter::InertiaV => &mut robot.inertia_v,
            RobotParameter::InertiaW => &mut robot.inertia_w,
            RobotParameter::L => &mut robot.l,
            RobotParameter::R => &mut robot.r,
            RobotParameter::C => &mut robot.c,
            RobotParameter::K => &mut robot.k,
        }
    }

    fn index(self) -> usize {
        Self::ALL.iter().position(|p| *p == self).unwrap_or(0)
    }
}

/// The `<UnitDefinitions>`.
pub const UNITS: [Unit; 9] = [
    Unit::named("1"),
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
    Unit {
        kg: 1,
        ..Unit::named("kg")
    },
    Unit {
        kg: 1,
        m: 2,
        ..Unit::named("kg.m2")
    },
    Unit {
        kg: 1,
        m: 2,
        s: -1,
        ..Unit::named("kg.m2/s")
    },
    Unit {
        kg: 1,
        m: 2,
        s: -2,
        ..Unit::named("N.m")
    },
];

use Causality::{Input, Output, Parameter};
use VarType::{Boolean, Integer, Real};
use Variability::{Continuous, Discrete, Fixed};

/// Every variable except the range outputs, in `<ModelVariables>` order.
const FIXED_ROWS: [Variable<RobotVar>; 30] = [
    Variable::new(
        RobotVar::UV,
        "u_v",
        0,
        Input,
        Continuous,
        Real,
        Some("1"),
        "Velocity loop output u_v: u_r = u_v + u_phi, u_l = u_v - u_phi (eq. 16-17)",
    ),
    Variable::new(
        RobotVar::UPhi,
        "u_phi",
        1,
        Input,
        Continuous,
        Real,
        Some("1"),
        "Azimuth loop output u_phi (eq. 16-17)",
    ),
    Variable::new(
        RobotVar::UR,
        "u_r",
        2,
        Input,
        Continuous,
        Real,
        Some("1"),
        "Right wheel input u_r (used when wheel_inputs = true)",
    ),
    Variable::new(
        RobotVar::UL,
        "u_l",
        3,
        Input,
        Continuous,
        Real,
        Some("1"),
        "Left wheel input u_l (used when wheel_inputs = true)",
    ),
    Variable::new(
        RobotVar::X,
        "x",
        10,
        Output,
        Continuous,
        Real,
        Some("m"),
        "x of the chassis centre (eq. 5)",
    ),
    Variable::new(
        RobotVar::Y,
        "y",
        11,
        Output,
        Continuous,
        Real,
        Some("m"),
        "y of the chassis centre (eq. 5)",
    ),
    Variable::new(
        RobotVar::Theta,
        "theta",
        12,
        Output,
        Continuous,
        Real,
        Some("rad"),
        "Heading (azimuth) theta, continuous (not wrapped)",
    ),
    Variable::new(
        RobotVar::V,
        "v",
        13,
        Output,
        Continuous,
        Real,
        Some("m/s"),
        "Forward speed along the heading (eq. 14)",
    ),
    Variable::new(
        RobotVar::Omega,
        "omega",
        14,
        Output,
        Continuous,
        Real,
        Some("rad/s"),
        "Yaw rate (eq. 14)",
    ),
    Variable::new(
        RobotVar::ScanX,
        "scan_x",
        15,
        Output,
        Discrete,
        Real,
        Some("m"),
        "x of the pose the last scan was cast from",
    ),
    Variable::new(
        RobotVar::ScanY,
        "scan_y",
        16,
        Output,
        Discrete,
        Real,
        Some("m"),
        "y of the pose the last scan was cast from",
    ),
    Variable::new(
        RobotVar::ScanTheta,
        "scan_theta",
        17,
        Output,
        Discrete,
        Real,
        Some("rad"),
        "Heading of the pose the last scan was cast from",
    ),
    Variable::new(
        RobotVar::ScanIndex,
        "scan_index",
        18,
        Output,
        Discrete,
        Integer,
        None,
        "Index of the last scan (0: cast when the world was built)",
    ),
    Variable::new(
        RobotVar::Collisions,
        "collisions",
        19,
        Output,
        Discrete,
        Integer,
        None,
        "Collisions of the chassis begun so far",
    ),
    Variable::new(
        RobotVar::MinClearance,
        "min_clearance",
        20,
        Output,
        Continuous,
        Real,
        Some("m"),
        "Smallest chassis-obstacle distance so far",
    ),
    Variable::new(
        RobotVar::GoalDistance,
        "goal_distance",
        21,
        Output,
        Continuous,
        Real,
        Some("m"),
        "Distance of the chassis centre from (goal_x, goal_y)",
    ),
    Variable::new(
        RobotVar::Robot(RobotParameter::Mass),
        "M",
        100,
        Parameter,
        Fixed,
        Real,
        Some("kg"),
        "Robot mass M (eq. 10)",
    ),
    Variable::new(
        RobotVar::Robot(RobotParameter::InertiaV),
        "Iv",
        101,
        Parameter,
        Fixed,
        Real,
        Some("kg.m2"),
        "Yaw moment of inertia Iv (eq. 9)",
    ),
    Variable::new(
        RobotVar::Robot(RobotParameter::InertiaW),
        "Iw",
        102,
        Parameter,
        Fixed,
        Real,
        Some("kg.m2"),
        "Wheel moment of inertia Iw (eq. 11)",
    ),
    Variable::new(
        RobotVar::Robot(RobotParameter::L),
        "l",
        103,
        Parameter,
        Fixed,
        Real,
        Some("m"),
        "Half-track l: each wheel at distance l from the centre (eq. 9)",
    ),
    Variable::new(
        RobotVar::Robot(RobotParameter::R),
        "r",
        104,
        Parameter,
        Fixed,
        Real,
        Some("m"),
        "Wheel radius r (eq. 11)",
    ),
    Variable::new(
        RobotVar::Robot(RobotParameter::C),
        "c",
        105,
        Parameter,
        Fixed,
        Real,
        Some("kg.m2/s"),
        "Viscous friction factor c of a wheel (eq. 11)",
    ),
    Variable::new(
        RobotVar::Robot(RobotParameter::K),
        "k",
        106,
        Parameter,
        Fixed,
        Real,
        Some("N.m"),
        "Driving gain k: wheel torque per unit input (eq. 11)",
    ),
    Variable::new(
        RobotVar::X0,
        "x0",
        110,
        Parameter,
        Fixed,
        Real,
        Some("m"),
        "Start x (at rest)",
    ),
    Variable::new(
        RobotVar::Y0,
        "y0",
        111,
        Parameter,
        Fixed,
        Real,
        Some("m"),
        "Start y (at rest)",
    ),
    Variable::new(
        RobotVar::Theta0,
        "theta0",
        112,
        Parameter,
        Fixed,
        Real,
        Some("rad"),
        "Start heading",
    ),
    Variable::new(
        RobotVar::GoalX,
        "goal_x",
        113,
        Parameter,
        Fixed,
        Real,
        Some("m"),
        "Goal x (default: the scenario's goal, else 0)",
    ),
    Variable::new(
        RobotVar::GoalY,
        "goal_y",
        114,
        Parameter,
        Fixed,
        Real,
        Some("m"),
        "Goal y (default: the scenario's goal, else 0)",
    ),
    Variable::new(
        RobotVar::WheelInputs,
        "wheel_inputs",
        120,
        Parameter,
        Fixed,
        Boolean,
        None,
        "false: inputs u_v, u_phi mixed by eq. 16-17; true: raw wheel inputs u_r, u_l",
    ),
    Variable::new(
        RobotVar::ScenarioFile,
        "scenario",
        130,
        Parameter,
        Fixed,
        VarType::String,
        None,
        "Scenario file whose [world] is simulated: a path relative to resources/, an absolute path or a built-in name",
    ),
];

/// `range_0`, `range_1`, …: the names of the range outputs, made once per process (an
/// immutable table, like a constant); `i` < [`MAX_RANGE_OUTPUTS`] (also the names of
/// `Navigator.fmu`'s range inputs).
pub fn range_name(i: usize) -> &'static str {
    static NAMES: OnceLock<Vec<String>> = OnceLock::new();
    NAMES.get_or_init(|| {
        (0..MAX_RANGE_OUTPUTS)
            .map(|i| format!("range_{i}"))
            .collect()
    })[i]
        .as_str()
}

/// The variable table of a RobotWorld with `rays` range rays: [`FIXED_ROWS`] with the range
/// outputs after the other outputs.
pub fn variable_table(rays: usize) -> Result<Vec<Variable<RobotVar>>, ShellError> {
    if rays > MAX_RANGE_OUTPUTS {
        return Err(ShellError::Model(format!(
            "the scenario has {rays} range rays; RobotWorld.fmu provides at most \
             {MAX_RANGE_OUTPUTS} range outputs"
        )));
    }
    let outputs_end = FIXED_ROWS
        .iter()
        .rposition(|v| v.causality == Output)
        .map_or(0, |i| i + 1);
    let mut table = FIXED_ROWS[..outputs_end].to_vec();
    table.extend((0..rays).map(|i| {
        Variable::new(
            RobotVar::Range(i as u16),
            range_name(i),
            RANGE_VR_BASE + i as u32,
            Output,
            Discrete,
            Real,
            Some("m"),
            "Range reading of one ray of the last scan (held between scans), clamped to the sensors' max_range",
        )
    }));
    table.extend_from_slice(&FIXED_ROWS[outputs_end..]);
    Ok(table)
}

/// Parameter values set explicitly (they survive loading another scenario).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
struct Overrides {
    robot: [Option<f64>; 7],
    x0: Option<f64>,
    y0: Option<f64>,
    theta0: Option<f64>,
    goal_x: Option<f64>,
    goal_y: Option<f64>,
    wheel_inputs: Option<bool>,
}

/// The RobotWorld model behind the shell.
#[derive(Debug, Clone)]
pub struct RobotWorldModel {
    table: Arc<Vec<Variable<RobotVar>>>,
    resources: Option<PathBuf>,
    scenario_file: String,
    scenario: Scenario,
    overrides: Overrides,
    /// u_v, u_phi, u_r, u_l.
    inputs: [f64; 4],
    start_time: f64,
    stop_time: Option<f64>,
    time: f64,
    /// Built from the parameters when first needed; dropped when one changes before
    /// initialisation.
    plant: Option<RapierRobot>,
}

/// The serialised form of a [`RobotWorldModel`] (inside the shell's FMU-state framing).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RobotWorldSnapshot {
    resources: Option<PathBuf>,
    scenario_file: String,
    /// The loaded scenario as TOML.
    scenario: String,
    overrides: Overrides,
    inputs: [f64; 4],
    start_time: f64,
    stop_time: Option<f64>,
    time: f64,
    /// [`RapierRobot::snapshot`].
    plant: Option<Vec<u8>>,
}

impl RobotWorldModel {
    /// A model of `scenario`, loaded from `scenario_file` in `resources` (both as the
    /// `scenario` parameter and the FMU's resources directory will report them).
    pub fn from_scenario(
        scenario: Scenario,
        scenario_file: &str,
        resources: Option<PathBuf>,
    ) -> Result<Self, ShellError> {
        let rays = scenario.world_description().sensors.count;
        Ok(RobotWorldModel {
            table: Arc::new(variable_table(rays)?),
            resources,
            scenario_file: scenario_file.to_string(),
            scenario,
            overrides: Overrides::default(),
            inputs: [0.0; 4],
            start_time: 0.0,
            stop_time: None,
            time: 0.0,
            plant: None,
        })
    }

    /// The number of range outputs.
    pub fn rays(&self) -> usize {
        self.table
            .iter()
            .filter(|v| matches!(v.id, RobotVar::Range(_)))
            .count()
    }

    fn robot(&self) -> rapier_world::RobotParameters {
        let mut robot = self.scenario.robot;
        for p in RobotParameter::ALL {
            if let Some(x) = self.overrides.robot[p.index()] {
                *p.slot(&mut robot) = x;
            }
        }
        robot
    }

    fn goal(&self) -> [f64; 2] {
        let default = self.scenario.goal_point().map_or([0.0, 0.0], |(p, _)| p);
        [
            self.overrides.goal_x.unwrap_or(default[0]),
            self.overrides.goal_y.unwrap_or(default[1]),
        ]
    }

    fn wheel_inputs(&self) -> bool {
        self.overrides.wheel_inputs.unwrap_or(false)
    }

    fn parameter(&self, id: RobotVar) -> Option<Value> {
        let initial = &self.scenario.initial;
        Some(match id {
            RobotVar::Robot(p) => {
                let mut robot = self.robot();
                Value::Real(*p.slot(&mut robot))
            }
            RobotVar::X0 => Value::Real(self.overrides.x0.unwrap_or(initial.x)),
            RobotVar::Y0 => Value::Real(self.overrides.y0.unwrap_or(initial.y)),
            RobotVar::Theta0 => Value::Real(self.overrides.theta0.unwrap_or(initial.theta)),
            RobotVar::GoalX => Value::Real(self.goal()[0]),
            RobotVar::GoalY => Value::Real(self.goal()[1]),
            RobotVar::WheelInputs => Value::Boolean(self.wheel_inputs()),
            _ => return None,
        })
    }

    /// The world of the loaded scenario with the parameters' robot and start pose.
    fn world_description(&self) -> rapier_world::WorldDescription {
        let mut desc = self.scenario.world_description();
        desc.robot = self.robot();
        let real = |id| match self.parameter(id) {
            Some(Value::Real(x)) => x,
            _ => 0.0,
        };
        desc.start.x = real(RobotVar::X0);
        desc.start.y = real(RobotVar::Y0);
        desc.start.theta = real(RobotVar::Theta0);
        desc
    }

    /// The plant, built from the parameters if needed (its error names the bad value).
    fn plant(&mut self) -> Result<&mut RapierRobot, ShellError> {
        if self.plant.is_none() {
            let plant = RapierRobot::new(&self.world_description())
                .map_err(|e| ShellError::Model(format!("the world cannot be built: {e}")))?;
            self.plant = Some(plant);
        }
        Ok(self.plant.as_mut().expect("plant was just built"))
    }

    /// Load another scenario for the `scenario` parameter (same number of rays).
    fn load(&mut self, name: &str) -> Result<(), ShellError> {
        let scenario = load_scenario(self.resources.as_deref(), name)?;
        let rays = scenario.world_description().sensors.count;
        if rays != self.rays() {
            return Err(ShellError::Model(format!(
                "scenario \"{name}\" has {rays} range rays, but this RobotWorld.fmu was \
                 packaged with {} (its modelDescription lists one output per ray); package one \
                 for it with `fopid fmu --model robot-world --scenario {name}`",
                self.rays()
            )));
        }
        self.scenario = scenario;
        self.scenario_file = name.to_string();
        self.plant = None;
        Ok(())
    }

    fn check_initial_values(&self) -> Result<(), ShellError> {
        let initial = &self.scenario.initial;
        for (name, value) in [("v", initial.v), ("omega", initial.omega)] {
            if value != 0.0 {
                return Err(ShellError::Model(format!(
                    "scenario \"{}\": initial {name} = {value}: the robot world starts at \
                     rest (use 0)",
                    self.scenario_file
                )));
            }
        }
        Ok(())
    }
}

impl Fmi2Model for RobotWorldModel {
    type Id = RobotVar;
    type Snapshot = RobotWorldSnapshot;
    const MODEL_IDENTIFIER: &'static str = MODEL_IDENTIFIER;
    const DESCRIPTION: &'static str = "Physics world of a wheeled mobile robot (rapier2d): \
        differential drive with motor-driven wheels (eq. 9-11), arena, obstacles and range \
        sensors, driven by the two FOPID loop outputs (eq. 16-17)";
    const STATE_MAGIC: [u8; 8] = *b"RWORLDFM";
    const STATE_FORMAT_VERSION: u32 = 1;

    fn guid(&self) -> String {
        table_guid("52b0e1d0", &self.table)
    }

    fn variables(&self) -> &[Variable<RobotVar>] {
        &self.table
    }

    fn by_value_reference(&self, vr: u32) -> Option<&Variable<RobotVar>> {
        if vr >= RANGE_VR_BASE {
            let i = (vr - RANGE_VR_BASE) as usize;
            let first = self.table.iter().position(|v| v.id == RobotVar::Range(0))?;
            return self
                .table
                .get(first + i)
                .filter(|v| v.value_reference == vr);
        }
        self.table.iter().find(|v| v.value_reference == vr)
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

    fn start(&self, var: &Variable<RobotVar>) -> Option<Value> {
        match var.causality {
            Input => Some(Value::Real(0.0)),
            Output => None,
            Parameter => self.parameter(var.id),
        }
    }

    fn string_start(&self, var: &Variable<RobotVar>) -> Option<String> {
        (var.id == RobotVar::ScenarioFile).then(|| self.scenario_file.clone())
    }

    /// The outputs are states of the world: no direct feedthrough.
    fn output_dependencies(&self, _: &Variable<RobotVar>) -> OutputDependencies {
        OutputDependencies::NoInputs
    }

    fn instantiate(resources: Option<&str>) -> Result<Self, ShellError> {
        let uri = resources.ok_or_else(|| {
            ShellError::Model(format!(
                "fmuResourceLocation is NULL: RobotWorld reads its world from \
                 resources/{SCENARIO_FILE}"
            ))
        })?;
        let dir = resource_dir(uri)?;
        let scenario = load_scenario(Some(&dir), SCENARIO_FILE)?;
        RobotWorldModel::from_scenario(scenario, SCENARIO_FILE, Some(dir))
    }

    fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> Result<(), ShellError> {
        shell::check_experiment(start, stop)?;
        self.start_time = start;
        self.stop_time = stop;
        self.time = start;
        Ok(())
    }

    fn exit_initialization(&mut self) -> Result<(), ShellError> {
        self.check_initial_values()?;
        self.plant()?;
        self.time = self.start_time;
        Ok(())
    }

    fn initialization_summary(&self) -> String {
        let desc = self.world_description();
        format!(
            "scenario {} ({} obstacles, {} range rays), start ({}, {}, {}) at t = {} s, {}",
            self.scenario_file,
            desc.obstacles.len(),
            self.rays(),
            desc.start.x,
            desc.start.y,
            desc.start.theta,
            self.time,
            if self.wheel_inputs() {
                "wheel inputs u_r, u_l"
            } else {
                "inputs u_v, u_phi (eq. 16-17)"
            }
        )
    }

    fn get(&mut self, var: &Variable<RobotVar>) -> Result<Value, ShellError> {
        if let Some(value) = self.parameter(var.id) {
            return Ok(value);
        }
        let input = |i: usize| Value::Real(self.inputs[i]);
        match var.id {
            RobotVar::UV => return Ok(input(0)),
            RobotVar::UPhi => return Ok(input(1)),
            RobotVar::UR => return Ok(input(2)),
            RobotVar::UL => return Ok(input(3)),
            _ => {}
        }
        let goal = self.goal();
        let plant = self.plant()?;
        let o = plant.outputs();
        let world = plant.world();
        let integer = |n: u64| Value::Integer(i32::try_from(n).unwrap_or(i32::MAX));
        Ok(match var.id {
            RobotVar::X => Value::Real(o.x),
            RobotVar::Y => Value::Real(o.y),
            RobotVar::Theta => Value::Real(o.theta),
            RobotVar::V => Value::Real(o.v),
            RobotVar::Omega => Value::Real(o.omega),
            RobotVar::ScanX => Value::Real(world.scan_pose().x),
            RobotVar::ScanY => Value::Real(world.scan_pose().y),
            RobotVar::ScanTheta => Value::Real(world.scan_pose().theta),
            RobotVar::ScanIndex => integer(world.scan_index()),
            RobotVar::Collisions => integer(plant.contacts().map_or(0, |c| c.collisions)),
            RobotVar::MinClearance => Value::Real(world.min_clearance()),
            RobotVar::GoalDistance => Value::Real((o.x - goal[0]).hypot(o.y - goal[1])),
            RobotVar::Range(i) => Value::Real(world.ranges()[usize::from(i)]),
            other => unreachable!("{other:?} is an input or a parameter"),
        })
    }

    fn set(
        &mut self,
        var: &Variable<RobotVar>,
        value: Value,
        state: ModelState,
    ) -> Result<(), ShellError> {
        let not_settable = |reason: String| ShellError::NotSettable {
            name: var.name,
            vr: var.value_reference,
            reason,
        };
        let initialized = !matches!(
            state,
            ModelState::Instantiated | ModelState::InitializationMode
        );
        match var.causality {
            Output => Err(not_settable("it is an output, computed by the FMU".into())),
            Input => {
                let Value::Real(x) = value else {
                    unreachable!("inputs are Real; the shell checked the type")
                };
                if !x.is_finite() {
                    return Err(ShellError::NotFiniteInput {
                        name: var.name,
                        value: x,
                    });
                }
                let i = match var.id {
                    RobotVar::UV => 0,
                    RobotVar::UPhi => 1,
                    RobotVar::UR => 2,
                    _ => 3,
                };
                self.inputs[i] = x;
                Ok(())
            }
            Parameter => {
                if initialized {
                    return Err(not_settable(format!(
                        "it is a fixed parameter, settable only before \
                         fmi2ExitInitializationMode (state is {state})"
                    )));
                }
                let o = &mut self.overrides;
                match (var.id, value) {
                    (RobotVar::WheelInputs, Value::Boolean(b)) => o.wheel_inputs = Some(b),
                    (id, Value::Real(x)) => {
                        if !x.is_finite() {
                            return Err(ShellError::Model(format!(
                                "{} = {x} is not a finite number",
                                var.name
                            )));
                        }
                        let slot = match id {
                            RobotVar::Robot(p) => &mut o.robot[p.index()],
                            RobotVar::X0 => &mut o.x0,
                            RobotVar::Y0 => &mut o.y0,
                            RobotVar::Theta0 => &mut o.theta0,
                            RobotVar::GoalX => &mut o.goal_x,
                            _ => &mut o.goal_y,
                        };
                        *slot = Some(x);
                    }
                    _ => unreachable!("the shell checked the type"),
                }
                self.robot()
                    .validate()
                    .map_err(|e| ShellError::Model(e.to_string()))
                    .inspect_err(|_| {
                        if let RobotVar::Robot(p) = var.id {
                            self.overrides.robot[p.index()] = None;
                        }
                    })?;
                self.plant = None;
                Ok(())
            }
        }
    }

    fn get_string(&self, var: &Variable<RobotVar>) -> Result<String, ShellError> {
        debug_assert_eq!(var.id, RobotVar::ScenarioFile);
        Ok(self.scenario_file.clone())
    }

    fn set_string(
        &mut self,
        var: &Variable<RobotVar>,
        value: &str,
        state: ModelState,
    ) -> Result<(), ShellError> {
        if !matches!(
            state,
            ModelState::Instantiated | ModelState::InitializationMode
        ) {
            return Err(ShellError::NotSettable {
                name: var.name,
                vr: var.value_reference,
                reason: format!(
                    "it is a fixed parameter, settable only before fmi2ExitInitializationMode \
                     (state is {state})"
                ),
            });
        }
        self.load(value)
    }

    fn do_step(&mut self, t: f64, h: f64) -> Result<(), ShellError> {
        let end = shell::check_step(self.time, self.stop_time, t, h)?;
        let [u_v, u_phi, u_r, u_l] = self.inputs;
        let (u_r, u_l) = if self.wheel_inputs() {
            (u_r, u_l)
        } else {
            wheel_inputs(u_v, u_phi)
        };
        self.plant()?
            .advance(u_r, u_l, h)
            .map_err(|e| ShellError::Model(format!("the world step failed at t = {t}: {e}")))?;
        self.time = end;
        Ok(())
    }

    fn time(&self) -> f64 {
        self.time
    }

    fn snapshot(&self) -> RobotWorldSnapshot {
        RobotWorldSnapshot {
            resources: self.resources.clone(),
            scenario_file: self.scenario_file.clone(),
            scenario: self.scenario.to_toml().unwrap_or_default(),
            overrides: self.overrides.clone(),
            inputs: self.inputs,
            start_time: self.start_time,
            stop_time: self.stop_time,
            time: self.time,
            plant: self.plant.as_ref().and_then(|p| p.snapshot().ok()),
        }
    }

    fn from_snapshot(s: RobotWorldSnapshot, state: ModelState) -> Result<Self, ShellError> {
        let bad = |m: String| ShellError::BadFmuState(m);
        let scenario = Scenario::from_toml(&s.scenario, &s.scenario_file)
            .map_err(|e| bad(format!("the scenario in the state is invalid: {e}")))?;
        let mut model = RobotWorldModel::from_scenario(scenario, &s.scenario_file, s.resources)
            .map_err(|e| bad(e.to_string()))?;
        for (name, value) in [
            ("start time", s.start_time),
            ("time", s.time),
            ("u_v", s.inputs[0]),
            ("u_phi", s.inputs[1]),
            ("u_r", s.inputs[2]),
            ("u_l", s.inputs[3]),
        ] {
            if !value.is_finite() {
                return Err(bad(format!("{name} = {value} is not finite")));
            }
        }
        model.overrides = s.overrides;
        model.inputs = s.inputs;
        model.start_time = s.start_time;
        model.stop_time = s.stop_time;
        model.time = s.time;
        model.plant = match s.plant {
            None => None,
            Some(bytes) => Some(
                RapierRobot::restore(&bytes)
                    .map_err(|e| bad(format!("the world cannot be restored: {e}")))?,
            ),
        };
        let initialized = !matches!(
            state,
            ModelState::Instantiated | ModelState::InitializationMode
        );
        if initialized && model.plant.is_none() {
            return Err(bad(format!("a state in mode {state} must carry the world")));
        }
        if let Some(p) = &model.plant
            && p.world().ranges().len() != model.rays()
        {
            return Err(bad("the world's rays do not match the scenario".into()));
        }
        Ok(model)
    }
}
