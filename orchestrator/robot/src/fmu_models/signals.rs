//! What flows from `RobotWorld.fmu` to `Navigator.fmu`: the plant outputs (eq. 5, 14), the pose
//! and index of the last scan ([`WorldSignal`], value references 10–18) and one range reading
//! per ray (`range_i`, 1000 + i). Both models and the SSP of a scenario's loop
//! (`fopid_ssp::robot_loop`) take the names, value references, types and units from here, so
//! the connections are name to name and cannot disagree.
use std::sync::OnceLock;

use fopid_fmu::fmi2::description::{Causality, VarType, Variability, Variable};
use fopid_fmu::fmi2::shell::ShellError;

use super::units::{METRE, METRE_PER_SECOND, RADIAN, RADIAN_PER_SECOND};

/// One of the signals before the ranges, in `<ModelVariables>` order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WorldSignal {
    /// x of the chassis centre, m (eq. 5).
    X,
    /// y of the chassis centre, m (eq. 5).
    Y,
    /// Heading θ, rad (continuous, not wrapped).
    Theta,
    /// Forward speed v, m/s (eq. 14).
    V,
    /// Yaw rate ω, rad/s (eq. 14).
    Omega,
    /// x of the pose the last scan was cast from, m.
    ScanX,
    /// y of that pose, m.
    ScanY,
    /// θ of that pose, rad.
    ScanTheta,
    /// Index of the last scan (Integer; 0 = the scan cast when the world was built).
    ScanIndex,
}

/// Value reference of [`WorldSignal::X`]; the others follow in [`WorldSignal::ALL`] order.
const FIRST_VALUE_REFERENCE: u32 = 10;

impl WorldSignal {
    /// Every signal, in `<ModelVariables>` order.
    pub const ALL: [WorldSignal; 9] = [
        WorldSignal::X,
        WorldSignal::Y,
        WorldSignal::Theta,
        WorldSignal::V,
        WorldSignal::Omega,
        WorldSignal::ScanX,
        WorldSignal::ScanY,
        WorldSignal::ScanTheta,
        WorldSignal::ScanIndex,
    ];

    /// The variable name in both models.
    pub const fn name(self) -> &'static str {
        match self {
            WorldSignal::X => "x",
            WorldSignal::Y => "y",
            WorldSignal::Theta => "theta",
            WorldSignal::V => "v",
            WorldSignal::Omega => "omega",
            WorldSignal::ScanX => "scan_x",
            WorldSignal::ScanY => "scan_y",
            WorldSignal::ScanTheta => "scan_theta",
            WorldSignal::ScanIndex => "scan_index",
        }
    }

    /// The value reference in both models (10–18).
    pub const fn value_reference(self) -> u32 {
        FIRST_VALUE_REFERENCE + self as u32
    }

    /// The FMI type: Integer for the scan index, else Real.
    pub const fn var_type(self) -> VarType {
        match self {
            WorldSignal::ScanIndex => VarType::Integer,
            _ => VarType::Real,
        }
    }

    /// Continuous for the plant outputs, discrete for the scan (it changes only when a scan
    /// is cast).
    pub const fn variability(self) -> Variability {
        match self {
            WorldSignal::X
            | WorldSignal::Y
            | WorldSignal::Theta
            | WorldSignal::V
            | WorldSignal::Omega => Variability::Continuous,
            _ => Variability::Discrete,
        }
    }

    /// The unit's name (none for the scan index).
    pub const fn unit(self) -> Option<&'static str> {
        match self {
            WorldSignal::X | WorldSignal::Y | WorldSignal::ScanX | WorldSignal::ScanY => {
                Some(METRE.name)
            }
            WorldSignal::Theta | WorldSignal::ScanTheta => Some(RADIAN.name),
            WorldSignal::V => Some(METRE_PER_SECOND.name),
            WorldSignal::Omega => Some(RADIAN_PER_SECOND.name),
            WorldSignal::ScanIndex => None,
        }
    }

    /// The signal's row in a model's table: RobotWorld's output or Navigator's input, with the
    /// model's own `id` and description.
    pub const fn variable<Id: 'static>(
        self,
        id: Id,
        causality: Causality,
        description: &'static str,
    ) -> Variable<Id> {
        Variable::new(
            id,
            self.name(),
            self.value_reference(),
            causality,
            self.variability(),
            self.var_type(),
            self.unit(),
            description,
        )
    }
}

/// The most range signals (rays) a RobotWorld or Navigator FMU can have: the world's own
/// limit on `sensors.count`.
pub use rapier_world::MAX_RAYS;

/// Value reference of `range_0`; ray i is `RANGE_VR_BASE + i`.
pub const RANGE_VR_BASE: u32 = 1000;

/// `range_0`, `range_1`, …: the names of the range signals, made once per process (an
/// immutable table, like a constant); `i` < [`MAX_RAYS`].
pub fn range_name(i: usize) -> &'static str {
    static NAMES: OnceLock<Vec<String>> = OnceLock::new();
    NAMES.get_or_init(|| (0..MAX_RAYS).map(|i| format!("range_{i}")).collect())[i].as_str()
}

/// The rows of `rays` range signals of `model` (RobotWorld's outputs or Navigator's inputs,
/// by `causality`), each with the id `id(i)`, in metres. The error says when there are more
/// than [`MAX_RAYS`].
pub fn range_variables<Id: 'static>(
    model: &str,
    rays: usize,
    causality: Causality,
    id: impl Fn(u16) -> Id,
    description: &'static str,
) -> Result<impl Iterator<Item = Variable<Id>>, ShellError> {
    if rays > MAX_RAYS {
        let kind = if causality == Causality::Input {
            "inputs"
        } else {
            "outputs"
        };
        return Err(ShellError::Model(format!(
            "the scenario has {rays} range rays; {model}.fmu provides at most {MAX_RAYS} range \
             {kind}"
        )));
    }
    Ok((0..rays).map(move |i| {
        Variable::new(
            id(i as u16),
            range_name(i),
            RANGE_VR_BASE + i as u32,
            causality,
            Variability::Discrete,
            VarType::Real,
            Some(METRE.name),
            description,
        )
    }))
}

/// The row of `vr` in a table whose range rows start at `first_range` (a range's value
/// reference gives its position, the others are searched).
pub fn find_variable<Id: 'static>(
    table: &[Variable<Id>],
    first_range: usize,
    vr: u32,
) -> Option<&Variable<Id>> {
    if vr >= RANGE_VR_BASE {
        let i = (vr - RANGE_VR_BASE) as usize;
        return table
            .get(first_range + i)
            .filter(|v| v.value_reference == vr);
    }
    table.iter().find(|v| v.value_reference == vr)
}
