//! What the tuning benchmarks share: the circular scenario's tune request and one timed tune.
use std::time::Instant;

use fopid_pso::{NoObserver, Pso, PsoResult};
use fopid_robot::scenario::{PlantKind, Scenario};
use fopid_studies::tuning::objective::RobotObjective;
use fopid_studies::tuning::{TuneRequest, setup};

/// Tuning the circular scenario on `plant` with `threads` threads (0: all), pruning or not, in
/// Table 1's swarm (40 × 60); everything else (method, bounds, seed) the scenario's defaults.
pub fn circular(plant: PlantKind, threads: usize, prune: bool) -> anyhow::Result<TuneRequest> {
    // Table 1's swarm, written out: the benchmarks' figures are the paper-scale run's, whatever
    // `fopid tune`'s default swarm is.
    Ok(TuneRequest {
        plant: Some(plant),
        threads,
        prune,
        particles: Some(40),
        iterations: Some(60),
        ..TuneRequest::new(Scenario::load("circular")?, "circular")
    })
}

/// One tune and what it took.
pub struct TimedTune {
    pub result: PsoResult,
    /// Wall-clock seconds of the swarm's run alone.
    pub wall: f64,
    /// Closed-loop steps the objective actually simulated.
    pub simulated_steps: u64,
    /// Steps of one full evaluation.
    pub steps: u64,
}

/// One tune as `request` says, timed (the objective and swarm built before the clock starts).
pub fn timed_tune(request: &TuneRequest) -> anyhow::Result<TimedTune> {
    let s = setup(request)?;
    let steps = s.resolved.steps;
    let pso = Pso::new(s.config, s.space)?;
    let objective = RobotObjective::new(s.resolved);
    let start = Instant::now();
    let result = pso.run(&objective, &mut NoObserver)?;
    let wall = start.elapsed().as_secs_f64();
    Ok(TimedTune {
        result,
        wall,
        simulated_steps: objective.simulated_steps(),
        steps,
    })
}
