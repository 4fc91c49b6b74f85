//! Starting a tuning from given gains (`fopid tune --gains FILE`): the swarm's first particle
//! starts at the file's ten gains instead of its random draw; every other particle, every
//! velocity and every random stream is as without it, so a run is as reproducible as before.
//!
//! The file is laid over the scenario's controller tables (as `fopid simulate --gains`), and
//! only its ten gains enter the position (the method and the other parameters are the
//! tuning's). A gain outside the search box is clamped onto the box, with a warning; with
//! `--pid` the orders are the fixed 1. The clamped start is part of the tuning context, so a
//! resume must be given the same start.
use fopid_pso::{SearchSpace, SwarmState};
use fopid_robot::gains::{ControlLoop, FopidGains, GAIN_LAYOUT, GainsFile};
use fopid_robot::scenario::Scenario;

use super::TuneError;

/// The start position of the first particle and what clamping changed.
#[derive(Debug, Clone, PartialEq)]
pub struct StartPosition {
    /// The position, inside the search box, fixed coordinates at their values.
    pub position: Vec<f64>,
    /// One line per coordinate moved onto the box (or onto its fixed value).
    pub warnings: Vec<String>,
}

/// The start position of `gains` laid over `scenario` in `space` (module docs).
pub fn start_position(
    scenario: &Scenario,
    origin: &str,
    gains: &GainsFile,
    space: &SearchSpace,
) -> Result<StartPosition, TuneError> {
    let resolved = scenario.clone().with_gains(gains).resolve(origin)?;
    let (velocity, azimuth) = (
        FopidGains::of(&resolved.velocity),
        FopidGains::of(&resolved.azimuth),
    );
    let mut warnings = Vec::new();
    let position = GAIN_LAYOUT
        .iter()
        .zip(space.coordinates())
        .map(|(g, c)| {
            let given = match g.control_loop {
                ControlLoop::Velocity => velocity.get(g.gain),
                ControlLoop::Azimuth => azimuth.get(g.gain),
            };
            let x = c.fixed.unwrap_or_else(|| given.clamp(c.lower, c.upper));
            if x != given {
                warnings.push(format!(
                    "start gain {} = {given} lies outside the search box [{}, {}]{}: starting at {x}",
                    c.name,
                    c.lower,
                    c.upper,
                    if c.fixed.is_some() { " (fixed)" } else { "" }
                ));
            }
            x
        })
        .collect();
    Ok(StartPosition { position, warnings })
}

/// Puts particle 0 of a fresh `state` at `x`: its position, its personal best (cost still
/// +∞) and the global best it starts as.
pub fn seed_first_particle(state: &mut SwarmState, x: &[f64]) {
    state.positions[0] = x.to_vec();
    state.pbest_positions[0] = x.to_vec();
    state.gbest_position = x.to_vec();
}
