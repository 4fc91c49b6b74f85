//! Co-simulation master for the FOPID FMU: importer, plants, references, CLI commands.
pub mod cli;
pub mod plant;
