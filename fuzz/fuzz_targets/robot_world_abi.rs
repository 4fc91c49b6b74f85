//! Fuzz target: arbitrary FMI 2.0 call sequences through the exported C functions of
//! `RobotWorld.so` (the shell's 34 `fmi2*` functions, exported here for the model by
//! `fopid_fmu::export_fmi2!` in `abi_target!`, as `fmu/robot-world` does), over up to three
//! instances alive at once. The harness and the property: `common/abi.rs`.
#![no_main]
#![feature(c_variadic)]

#[macro_use]
#[path = "common/abi.rs"]
mod abi;

abi_target!(fopid_robot::fmu_models::robot_world::RobotWorldModel);
