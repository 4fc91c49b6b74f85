//! Co-simulation master for the FOPID FMU: importer, plants, references, CLI commands.
pub mod avoidance;
pub mod cli;
pub mod importer;
pub mod plant;
pub mod reference;
pub mod gains;
pub mod scenario;
pub mod master;
pub mod package;
pub mod plot;
pub mod pso;
