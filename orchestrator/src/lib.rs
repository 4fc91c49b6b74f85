//! Co-simulation master for the FOPID FMU: importer, plants, references, CLI commands.
pub mod avoidance;
pub mod cli;
pub mod gains;
pub mod importer;
pub mod master;
pub mod output;
pub mod package;
pub mod plant;
pub mod plot;
pub mod pso;
pub mod reference;
pub mod scenario;
pub mod toml_input;
pub mod trajectory;
