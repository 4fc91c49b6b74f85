//! The `fopid` command line over the library crates: [`cli`] only parses arguments, calls the
//! libraries (`fopid-cosim` for a run, `fopid-studies` for tuning and studies, `fopid-ssp` for
//! FMU and SSP archives) and prints.
#![deny(unsafe_code)]
pub mod cli;
