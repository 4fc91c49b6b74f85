//! The parts of one closed robot loop, below any master: the [`scenario`] (TOML, read by
//! [`toml_input`]; its defaults and resolved form: [`scenario_defaults`]) with its
//! [`pso_settings`], the [`reference`] (paper eq. 18–21, 29–30), the
//! [`reference_layer`] (reference → navigator or avoidance), the controller tables of
//! [`gains`] and the heading loop's default limit from the wheels' [`grip`], the [`cost`] of a
//! run (eq. 27–28 and the engineers' costs), the [`plant`]s (the paper's model, eq. 5 and 14;
//! the rapier world) and the models of `RobotWorld.fmu` and `Navigator.fmu` on the FMU crate's
//! generic FMI 2.0 shell ([`fmu_models`]).
//!
//! An FMU model links this crate and nothing above it: no importer, no master, no plots.
#![deny(unsafe_code)]
pub mod cost;
pub mod fmu_models;
pub mod gains;
pub mod grip;
pub mod plant;
pub mod pso_settings;
pub mod reference;
pub mod reference_layer;
pub mod scenario;
pub mod scenario_defaults;
pub mod toml_input;
