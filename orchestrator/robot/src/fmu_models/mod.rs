//! The models of the FMUs beyond the controller, on the generic FMI 2.0 shell of
//! [`fopid_fmu::fmi2`] ([`fopid_fmu::fmi2::shell::Fmi2Model`]); no FFI here. Each is exported
//! as a binary by its own cdylib crate under `fmu/` and packaged by `fopid_ssp::package`.
//!
//! - [`robot_world`]: `RobotWorld.fmu`, the rapier world (robot, obstacles, range sensors) of
//!   a scenario, driven by the two loop outputs (eq. 16–17) or the wheel inputs.
//! - [`navigator`]: `Navigator.fmu`, the reference layer of a scenario (reference, navigator
//!   or avoidance) from the plant's pose and scans to the two loops' setpoints.
//! - [`signals`]: what flows from the world to the navigator (names, value references, types).
//! - [`scenario_parameter`]: the `scenario` String parameter of both, loaded from the FMU's
//!   `resources/` directory.
//! - [`experiment`]: the experiment and current communication point of both, and the rule
//!   for their fixed parameters.
//! - [`units`]: the units of both.
pub mod experiment;
pub mod navigator;
pub mod robot_world;
pub mod scenario_parameter;
pub mod signals;
pub mod units;
