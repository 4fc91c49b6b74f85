//! One co-simulation run: the [`master`] (fixed communication step; controllers through the
//! FMU importer or the FMU's own model in-process, paper eq. 16–17 between loops and plant),
//! the results directory of a run ([`simulation`]), its [`trajectory`] rows and the SVG
//! [`plot`]s of a run and of the studies; [`run_record`] reads a results directory back for
//! the exporters: [`mcap_export`] writes it as `run.mcap` for Foxglove Studio, [`replay`] as
//! `replay.html`, a self-contained page that plays the run.
#![deny(unsafe_code)]
pub mod master;
pub mod mcap_export;
pub mod plot;
pub mod replay;
pub mod run_record;
pub mod simulation;
pub mod trajectory;
