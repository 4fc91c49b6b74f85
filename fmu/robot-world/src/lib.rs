//! The binary of `RobotWorld.fmu`: the 34 `fmi2*` functions of the generic FMI 2.0 shell
//! ([`fopid_fmu::fmi2::exports`]) exported for the rapier robot world's model
//! ([`fopid_robot::fmu_models::robot_world::RobotWorldModel`]), and nothing else.
//!
//! Nothing may depend on this crate except tests: its `#[no_mangle]` symbols would clash with
//! another FMU's in the same link.
fopid_fmu::export_fmi2!(fopid_robot::fmu_models::robot_world::RobotWorldModel);
