//! The `fopid` subcommands, one module each.
pub mod fmu;
pub mod main_job;
pub mod plot;
pub mod reproduce;
pub mod scenarios;
pub mod simulate;
pub mod tune;
