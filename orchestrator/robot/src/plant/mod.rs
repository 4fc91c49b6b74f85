//! Plants the co-simulation master closes the loop around.
//!
//! A plant takes the two wheel driving inputs `u_r`, `u_l` (paper eq. 11, 16–17), holds them
//! over one communication step and reports the robot's outputs at the current time. The
//! paper's analytic model is [`PaperRobot`] (eq. 5 and 14); the rapier2d world is
//! [`RapierRobot`] (the same eq. 9–11 with a no-slip traction solve, obstacles, range
//! sensors and collision events).
mod paper;
mod rapier;

pub use fopid_navigation::signals::{ContactSummary, PlantOutputs, Sensing};
pub use paper::{InitialState, PaperRobot};
pub use paper::{state_space, state_space_with_currents};
pub use rapier::RapierRobot;
pub use rapier_world::{ParameterError, RobotParameters};

/// A plant driven by the right and left wheel inputs (object-safe: the master holds a
/// `Box<dyn Plant>`).
pub trait Plant: Send {
    /// The outputs at the current time.
    fn outputs(&self) -> PlantOutputs;

    /// Advance the plant by `h` seconds with `u_r`, `u_l` held constant over the step
    /// (zero-order hold, as a co-simulation master hands them over).
    fn advance(&mut self, u_r: f64, u_l: f64, h: f64) -> Result<(), PlantError>;

    /// The range sensors' last scan; `None` for a plant without sensors (the paper's
    /// model).
    fn sensing(&self) -> Option<Sensing<'_>> {
        None
    }

    /// Collisions and clearance so far; `None` for a plant without obstacles (the paper's
    /// model).
    fn contacts(&self) -> Option<ContactSummary> {
        None
    }

    /// The largest |u_r|, |u_l| the plant's drivers apply: the motor supply V_max with
    /// `[robot.motor]`, `None` for the paper's ideal torque inputs (eq. 11).
    fn input_limit(&self) -> Option<f64> {
        None
    }
}

/// The wheel inputs of the two loop outputs, eq. 16–17: u_r = u_v + u_φ, u_l = u_v − u_φ.
pub fn wheel_inputs(u_v: f64, u_phi: f64) -> (f64, f64) {
    (u_v + u_phi, u_v - u_phi)
}

/// The checks every plant makes before a step: h a positive finite number of seconds, both
/// wheel inputs (eq. 16–17) finite.
fn check_inputs_and_step_size(u_r: f64, u_l: f64, h: f64) -> Result<(), PlantError> {
    if !(h.is_finite() && h > 0.0) {
        return Err(PlantError::Step(h));
    }
    for (name, value) in [("u_r", u_r), ("u_l", u_l)] {
        if !value.is_finite() {
            return Err(PlantError::Input { name, value });
        }
    }
    Ok(())
}

/// Why a plant could not be built or advanced; the message names the offending value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlantError {
    /// A robot parameter is out of range or not finite (the error names it as in the
    /// scenario's `[robot]` table).
    #[error(transparent)]
    Parameter(#[from] rapier_world::ParameterError),
    /// The step size is not a positive finite number.
    #[error("plant step h = {0} must be a positive finite number of seconds")]
    Step(f64),
    /// An input is NaN or infinite.
    #[error("plant input {name} = {value} is not finite")]
    Input {
        /// `u_r` or `u_l`.
        name: &'static str,
        /// The rejected value.
        value: f64,
    },
    /// The rapier world rejected its description or a step (the message names the field,
    /// obstacle or input).
    #[error("rapier world: {0}")]
    World(#[from] rapier_world::WorldError),
    /// The rapier world starts at rest: a non-zero initial velocity cannot be honoured.
    #[error("initial state {name} = {value}: the rapier plant starts at rest (use 0)")]
    NotAtRest {
        /// `v` or `omega`.
        name: &'static str,
        /// The rejected value.
        value: f64,
    },
    /// A plant snapshot that cannot be written or read back.
    #[error("{0}")]
    Snapshot(String),
    /// An initial state value is NaN or infinite.
    #[error("initial state {name} = {value} is not finite")]
    Initial {
        /// Field of the scenario's `[initial]` table.
        name: &'static str,
        /// The rejected value.
        value: f64,
    },
}
