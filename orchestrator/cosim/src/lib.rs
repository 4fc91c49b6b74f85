//! One co-simulation run: the [`master`] (fixed communication step; controllers through the
//! FMU importer or the FMU's own model in-process, paper eq. 16–17 between loops and plant),
//! the results directory of a run ([`simulation`]), its [`trajectory`] rows and the SVG
//! [`plot`]s of a run and of the studies; [`mcap_export`] writes a results directory as
//! `run.mcap` for Foxglove Studio.
#![deny(unsafe_code)]
pub mod master;
pub mod mcap_export;
pub mod plot;
pub mod simulation;
pub mod trajectory;
