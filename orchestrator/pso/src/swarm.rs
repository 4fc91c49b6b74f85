//! The swarm state and the solver loop (eq. 24–25).

use std::collections::BTreeMap;
use std::panic::{AssertUnwindSafe, catch_unwind};

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::config::{PsoConfig, SearchSpace, VelocityInit, confine};
use super::rng::ParticleRng;
use super::{Evaluation, Objective, Observer, Progress, PsoError, Status};

/// Cumulative counts over a run.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Counters {
    /// Objective evaluations made.
    pub evaluations: u64,
    /// Evaluations that completed with a finite cost.
    pub completed: u64,
    /// Evaluations the objective pruned.
    pub pruned: u64,
    /// Evaluations that failed (cost +∞).
    pub failed: u64,
    /// Sum of `steps_saved` over pruned evaluations.
    pub steps_saved: u64,
    /// Failure reasons and how often each occurred.
    pub failures: BTreeMap<String, u64>,
}

/// One line of the convergence history.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct IterationRecord {
    /// 1-based iteration number.
    pub iteration: usize,
    /// Global-best cost after this iteration (+∞ while nothing succeeded).
    #[serde(with = "cost")]
    pub best_cost: f64,
    /// Mean of this iteration's completed (finite) costs; `None` if there were none. Pruned
    /// evaluations are excluded (their partial cost is never used), so the mean depends on
    /// whether pruning is on.
    pub mean_cost: Option<f64>,
    /// Evaluations of this iteration that completed with a finite cost.
    pub completed: usize,
    /// Evaluations of this iteration that were pruned.
    pub pruned: usize,
    /// Evaluations of this iteration that failed.
    pub failed: usize,
    /// Steps saved by pruning in this iteration.
    pub steps_saved: u64,
    /// Cumulative evaluations after this iteration.
    pub evaluations: u64,
}

/// The complete state of a run between two iterations: what a checkpoint stores.
///
/// `positions` are the positions to evaluate next; after the last iteration they are the last
/// evaluated ones (the swarm is not moved after its final evaluation).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SwarmState {
    /// Iterations completed.
    pub iteration: usize,
    /// Current positions, one per particle.
    pub positions: Vec<Vec<f64>>,
    /// Current velocities.
    pub velocities: Vec<Vec<f64>>,
    /// Personal-best positions.
    pub pbest_positions: Vec<Vec<f64>>,
    /// Personal-best costs (+∞ until the particle's first success).
    #[serde(with = "cost_vec")]
    pub pbest_costs: Vec<f64>,
    /// Infeasibility of each personal best: 0 once it is feasible, else the least
    /// infeasibility the particle has met (+∞ before its first evaluation; Deb's rule).
    #[serde(with = "cost_vec")]
    pub pbest_infeasibility: Vec<f64>,
    /// Global-best position.
    pub gbest_position: Vec<f64>,
    /// Global-best cost.
    #[serde(with = "cost")]
    pub gbest_cost: f64,
    /// Global-best infeasibility (0 once anything succeeded; Deb's rule).
    #[serde(with = "cost")]
    pub gbest_infeasibility: f64,
    /// Index of the particle whose pbest is the gbest (0 while nothing was ranked).
    pub gbest_particle: usize,
    /// Position of each particle's random stream, in 32-bit words (decimal strings in JSON).
    #[serde(with = "u128_vec")]
    pub rng_word_pos: Vec<u128>,
    /// Cumulative counters.
    pub counters: Counters,
    /// One record per completed iteration.
    pub history: Vec<IterationRecord>,
}

/// The outcome of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct PsoResult {
    /// The best position found (fixed coordinates included).
    pub best_position: Vec<f64>,
    /// Its cost (+∞ if every evaluation failed).
    pub best_cost: f64,
    /// Per-iteration records.
    pub history: Vec<IterationRecord>,
    /// Cumulative counters.
    pub counters: Counters,
    /// The final swarm state.
    pub state: SwarmState,
}

/// The particle swarm optimiser: a validated configuration over a search space.
#[derive(Debug, Clone, PartialEq)]
pub struct Pso {
    config: PsoConfig,
    space: SearchSpace,
}

impl Pso {
    /// Checks the configuration.
    pub fn new(config: PsoConfig, space: SearchSpace) -> Result<Self, PsoError> {
        config.validate()?;
        Ok(Pso { config, space })
    }

    /// The configuration.
    pub fn config(&self) -> &PsoConfig {
        &self.config
    }

    /// The search space.
    pub fn space(&self) -> &SearchSpace {
        &self.space
    }

    /// The state before the first iteration: positions uniform in the bounds, velocities per
    /// [`VelocityInit`], pbest = start with cost +∞, gbest = particle 0's start.
    ///
    /// Particle i draws, from its own stream, first its position (each free coordinate in order),
    /// then its velocity (same order).
    pub fn initial_state(&self) -> SwarmState {
        let n = self.config.particles;
        let coords = self.space.coordinates();
        let mut positions = Vec::with_capacity(n);
        let mut velocities = Vec::with_capacity(n);
        let mut rng_word_pos = Vec::with_capacity(n);
        for i in 0..n {
            let mut rng = ParticleRng::new(self.config.seed, i);
            let x: Vec<f64> = coords
                .iter()
                .map(|c| match c.fixed {
                    Some(v) => v,
                    None => {
                        let x = c.lower + rng.uniform() * (c.upper - c.lower);
                        // lower + u·range with u < 1 can round up to `upper`; keep it inside.
                        x.min(c.upper)
                    }
                })
                .collect();
            let v: Vec<f64> = coords
                .iter()
                .map(|c| {
                    if c.fixed.is_some() {
                        return 0.0;
                    }
                    match self.config.velocity_init {
                        VelocityInit::Zero => 0.0,
                        VelocityInit::Range { fraction } => {
                            let span = fraction * (c.upper - c.lower);
                            -span + 2.0 * span * rng.uniform()
                        }
                        VelocityInit::Pyswarms => rng.uniform(),
                    }
                })
                .collect();
            positions.push(x);
            velocities.push(v);
            rng_word_pos.push(rng.word_pos());
        }
        SwarmState {
            iteration: 0,
            pbest_positions: positions.clone(),
            pbest_costs: vec![f64::INFINITY; n],
            pbest_infeasibility: vec![f64::INFINITY; n],
            gbest_position: positions[0].clone(),
            gbest_cost: f64::INFINITY,
            gbest_infeasibility: f64::INFINITY,
            gbest_particle: 0,
            positions,
            velocities,
            rng_word_pos,
            counters: Counters::default(),
            history: Vec::new(),
        }
    }

    /// Runs all iterations from the initial state.
    pub fn run<O: Objective + ?Sized>(
        &self,
        objective: &O,
        observer: &mut dyn Observer,
    ) -> Result<PsoResult, PsoError> {
        self.run_from(self.initial_state(), objective, observer)
    }

    /// Continues a run from `state` (e.g. a checkpoint's) to the last iteration. The result is
    /// bit-identical to that of an uninterrupted run.
    pub fn run_from<O: Objective + ?Sized>(
        &self,
        mut state: SwarmState,
        objective: &O,
        observer: &mut dyn Observer,
    ) -> Result<PsoResult, PsoError> {
        if objective.dimension() != self.space.dimension() {
            return Err(PsoError::DimensionMismatch {
                what: "objective dimension vs search space",
                expected: self.space.dimension(),
                found: objective.dimension(),
            });
        }
        self.check_state(&state)
            .map_err(|message| PsoError::CheckpointInvalid {
                path: Default::default(),
                message,
            })?;
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(self.config.threads)
            .thread_name(|i| format!("pso-worker-{i}"))
            .build()
            .map_err(|e| PsoError::ThreadPool {
                threads: self.config.threads,
                message: e.to_string(),
            })?;
        while state.iteration < self.config.iterations {
            self.iterate(&mut state, objective, &pool)?;
            let record = state.history.last().expect("iterate pushes a record");
            let progress = Progress {
                record,
                iterations: self.config.iterations,
                state: &state,
                config: &self.config,
                space: &self.space,
            };
            observer
                .on_iteration(&progress)
                .map_err(|source| PsoError::Observer {
                    iteration: state.iteration,
                    source,
                })?;
        }
        Ok(PsoResult {
            best_position: state.gbest_position.clone(),
            best_cost: state.gbest_cost,
            history: state.history.clone(),
            counters: state.counters.clone(),
            state,
        })
    }

    /// One iteration: evaluate (parallel), update pbest and gbest (sequential, particle order),
    /// move (unless it was the last iteration).
    fn iterate<O: Objective + ?Sized>(
        &self,
        state: &mut SwarmState,
        objective: &O,
        pool: &rayon::ThreadPool,
    ) -> Result<(), PsoError> {
        let prune = self.config.prune;
        let prune_above = |pbest: f64| if prune { pbest } else { f64::INFINITY };
        let points: Vec<(&[f64], f64)> = state
            .positions
            .iter()
            .zip(&state.pbest_costs)
            .map(|(x, &pbest)| (x.as_slice(), prune_above(pbest)))
            .collect();
        let evaluations: Vec<Evaluation> = match objective.evaluate_iteration(&points) {
            Some(result) => {
                let evaluations = result.map_err(|message| PsoError::Evaluator {
                    iteration: state.iteration + 1,
                    message,
                })?;
                if evaluations.len() != points.len() {
                    return Err(PsoError::Evaluator {
                        iteration: state.iteration + 1,
                        message: format!(
                            "{} evaluations returned for {} particles",
                            evaluations.len(),
                            points.len()
                        ),
                    });
                }
                evaluations
            }
            None => pool.install(|| {
                points
                    .par_iter()
                    .map(|&(x, bound)| guarded_evaluate(objective, x, bound))
                    .collect()
            }),
        };
        drop(points);

        let mut record = IterationRecord {
            iteration: state.iteration + 1,
            best_cost: f64::INFINITY,
            mean_cost: None,
            completed: 0,
            pruned: 0,
            failed: 0,
            steps_saved: 0,
            evaluations: 0,
        };
        let mut sum = 0.0;
        let counters = &mut state.counters;
        for (i, eval) in evaluations.into_iter().enumerate() {
            counters.evaluations += 1;
            match eval.status {
                Status::Pruned { steps_saved } => {
                    record.pruned += 1;
                    record.steps_saved += steps_saved;
                    counters.pruned += 1;
                    counters.steps_saved += steps_saved;
                }
                Status::Failed { reason } => {
                    record.failed += 1;
                    counters.failed += 1;
                    *counters.failures.entry(reason).or_insert(0) += 1;
                    // A failure ranks only by a positive infeasibility; anything else
                    // (0, negative, NaN) is an objective's mistake and ranks last.
                    let infeasibility = if eval.infeasibility > 0.0 {
                        eval.infeasibility
                    } else {
                        f64::INFINITY
                    };
                    if infeasibility < state.pbest_infeasibility[i] {
                        state.pbest_infeasibility[i] = infeasibility;
                        state.pbest_positions[i].clone_from(&state.positions[i]);
                    }
                }
                Status::Completed if !eval.cost.is_finite() => {
                    record.failed += 1;
                    counters.failed += 1;
                    let reason = format!("objective returned cost = {}", eval.cost);
                    *counters.failures.entry(reason).or_insert(0) += 1;
                }
                Status::Completed => {
                    record.completed += 1;
                    counters.completed += 1;
                    sum += eval.cost;
                    if eval.cost < state.pbest_costs[i] {
                        state.pbest_costs[i] = eval.cost;
                        state.pbest_infeasibility[i] = 0.0;
                        state.pbest_positions[i].clone_from(&state.positions[i]);
                    }
                }
            }
        }
        for i in 0..self.config.particles {
            let candidate = (state.pbest_infeasibility[i], state.pbest_costs[i]);
            if deb_better(candidate, (state.gbest_infeasibility, state.gbest_cost)) {
                state.gbest_infeasibility = state.pbest_infeasibility[i];
                state.gbest_cost = state.pbest_costs[i];
                state.gbest_particle = i;
                state.gbest_position.clone_from(&state.pbest_positions[i]);
            }
        }
        if record.completed > 0 {
            record.mean_cost = Some(sum / record.completed as f64);
        }
        record.best_cost = state.gbest_cost;
        record.evaluations = state.counters.evaluations;
        state.history.push(record);

        let moved = state.iteration; // 0-based index of this move
        state.iteration += 1;
        if state.iteration < self.config.iterations {
            self.move_particles(state, moved);
        }
        Ok(())
    }

    /// Eq. 24 (+ optional clamp) and eq. 25 (+ boundary rule) for every particle.
    fn move_particles(&self, state: &mut SwarmState, move_index: usize) {
        let cfg = &self.config;
        let w = cfg.inertia.weight(move_index, cfg.iterations);
        let coords = self.space.coordinates();
        for i in 0..cfg.particles {
            let mut rng = ParticleRng::at(cfg.seed, i, state.rng_word_pos[i]);
            let x = &mut state.positions[i];
            let v = &mut state.velocities[i];
            let p = &state.pbest_positions[i];
            let g = &state.gbest_position;
            for (d, c) in coords.iter().enumerate() {
                if c.fixed.is_some() {
                    continue;
                }
                let r1 = rng.uniform();
                let r2 = rng.uniform();
                let mut vd = w * v[d] + cfg.c1 * r1 * (p[d] - x[d]) + cfg.c2 * r2 * (g[d] - x[d]);
                if let Some(f) = cfg.velocity_clamp {
                    let vmax = f * (c.upper - c.lower);
                    vd = vd.clamp(-vmax, vmax);
                }
                v[d] = vd;
                x[d] = confine(x[d] + vd, c.lower, c.upper, cfg.boundary);
            }
            state.rng_word_pos[i] = rng.word_pos();
        }
    }

    /// Checks that `state` can belong to this configuration (sizes, bounds, fixed values,
    /// finiteness); the message says what is wrong.
    pub fn check_state(&self, state: &SwarmState) -> Result<(), String> {
        let n = self.config.particles;
        let dim = self.space.dimension();
        if state.iteration > self.config.iterations {
            return Err(format!(
                "iteration {} is beyond the run's {} iterations",
                state.iteration, self.config.iterations
            ));
        }
        if state.history.len() != state.iteration {
            return Err(format!(
                "history has {} records but iteration is {}",
                state.history.len(),
                state.iteration
            ));
        }
        for (name, len) in [
            ("positions", state.positions.len()),
            ("velocities", state.velocities.len()),
            ("pbest_positions", state.pbest_positions.len()),
            ("pbest_costs", state.pbest_costs.len()),
            ("pbest_infeasibility", state.pbest_infeasibility.len()),
            ("rng_word_pos", state.rng_word_pos.len()),
        ] {
            if len != n {
                return Err(format!("{name} has {len} entries, expected {n} particles"));
            }
        }
        if state.gbest_particle >= n {
            return Err(format!("gbest_particle {} ≥ {n}", state.gbest_particle));
        }
        let coords = self.space.coordinates();
        let check_vec = |name: &str, i: usize, v: &[f64], in_bounds: bool| {
            if v.len() != dim {
                return Err(format!(
                    "{name}[{i}] has {} coordinates, expected {dim}",
                    v.len()
                ));
            }
            for (d, (&x, c)) in v.iter().zip(coords).enumerate() {
                if !x.is_finite() {
                    return Err(format!("{name}[{i}][{d}] = {x} is not finite"));
                }
                if in_bounds {
                    if !(c.lower..=c.upper).contains(&x) {
                        return Err(format!(
                            "{name}[{i}][{d}] = {x} is outside [{}, {}]",
                            c.lower, c.upper
                        ));
                    }
                    if let Some(f) = c.fixed
                        && x != f
                    {
                        return Err(format!(
                            "{name}[{i}][{d}] = {x} but coordinate {} is fixed at {f}",
                            c.name
                        ));
                    }
                }
            }
            Ok(())
        };
        for i in 0..n {
            check_vec("positions", i, &state.positions[i], true)?;
            check_vec("velocities", i, &state.velocities[i], false)?;
            check_vec("pbest_positions", i, &state.pbest_positions[i], true)?;
            let c = state.pbest_costs[i];
            if c.is_nan() || c == f64::NEG_INFINITY {
                return Err(format!("pbest_costs[{i}] = {c}"));
            }
            // A feasible pbest has infeasibility 0, an infeasible one a positive value.
            let f = state.pbest_infeasibility[i];
            if c.is_finite() != (f == 0.0) || f.is_nan() || f < 0.0 {
                return Err(format!(
                    "pbest_infeasibility[{i}] = {f} does not fit pbest_costs[{i}] = {c}"
                ));
            }
        }
        // Invariant kept by `iterate`: gbest is a copy of the best pbest by Deb's rule.
        let g = state.gbest_particle;
        let gbest = (state.gbest_infeasibility, state.gbest_cost);
        if state.gbest_cost.to_bits() != state.pbest_costs[g].to_bits()
            || state.gbest_infeasibility.to_bits() != state.pbest_infeasibility[g].to_bits()
            || state.gbest_position != state.pbest_positions[g]
            || (0..n)
                .any(|i| deb_better((state.pbest_infeasibility[i], state.pbest_costs[i]), gbest))
        {
            return Err(format!(
                "gbest (cost {}, particle {g}) is not the lowest personal best",
                state.gbest_cost
            ));
        }
        Ok(())
    }
}

/// Deb's rule on `(infeasibility, cost)` pairs: whether `a` is strictly better than `b`.
/// Feasible points have infeasibility 0 and beat every infeasible one; feasible points compare
/// by cost, infeasible ones (cost +∞) by infeasibility: the lexicographic order.
fn deb_better(a: (f64, f64), b: (f64, f64)) -> bool {
    a.0 < b.0 || (a.0 == b.0 && a.1 < b.1)
}

/// Calls the objective, turning a panic into a failed evaluation.
fn guarded_evaluate<O: Objective + ?Sized>(
    objective: &O,
    x: &[f64],
    prune_above: f64,
) -> Evaluation {
    match catch_unwind(AssertUnwindSafe(|| objective.evaluate(x, prune_above))) {
        Ok(e) => e,
        Err(payload) => {
            let message = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "non-string panic payload".into());
            Evaluation::failed(format!("objective panicked: {message}"))
        }
    }
}

/// JSON has no ±∞: a cost is a number when finite and the string `"inf"` when +∞.
pub(crate) mod cost {
    use serde::{Deserialize, Deserializer, Serialize, Serializer, de::Error};

    #[derive(Serialize, Deserialize)]
    #[serde(untagged)]
    pub(crate) enum Repr {
        Number(f64),
        Text(String),
    }

    pub(crate) fn to_repr(v: f64) -> Repr {
        if v.is_finite() {
            Repr::Number(v)
        } else {
            Repr::Text(
                if v == f64::INFINITY {
                    "inf"
                } else if v == f64::NEG_INFINITY {
                    "-inf"
                } else {
                    "nan"
                }
                .into(),
            )
        }
    }

    pub(crate) fn from_repr<E: Error>(r: Repr) -> Result<f64, E> {
        match r {
            Repr::Number(v) => Ok(v),
            Repr::Text(s) if s == "inf" => Ok(f64::INFINITY),
            Repr::Text(s) => Err(E::custom(format!(
                "cost {s:?} is neither a number nor \"inf\""
            ))),
        }
    }

    pub(crate) fn serialize<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
        to_repr(*v).serialize(s)
    }

    pub(crate) fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        from_repr(Repr::deserialize(d)?)
    }
}

/// A vector of costs with the encoding of [`cost`].
pub(crate) mod cost_vec {
    use super::cost::{Repr, from_repr, to_repr};
    use serde::{Deserialize, Deserializer, Serializer, ser::SerializeSeq};

    pub(crate) fn serialize<S: Serializer>(v: &[f64], s: S) -> Result<S::Ok, S::Error> {
        let mut seq = s.serialize_seq(Some(v.len()))?;
        for &x in v {
            seq.serialize_element(&to_repr(x))?;
        }
        seq.end()
    }

    pub(crate) fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
        Vec::<Repr>::deserialize(d)?
            .into_iter()
            .map(from_repr)
            .collect()
    }
}

/// `u128` values as decimal strings (JSON readers often cannot hold 128-bit integers).
pub(crate) mod u128_vec {
    use serde::{Deserialize, Deserializer, Serializer, de::Error, ser::SerializeSeq};

    pub(crate) fn serialize<S: Serializer>(v: &[u128], s: S) -> Result<S::Ok, S::Error> {
        let mut seq = s.serialize_seq(Some(v.len()))?;
        for x in v {
            seq.serialize_element(&x.to_string())?;
        }
        seq.end()
    }

    pub(crate) fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<u128>, D::Error> {
        Vec::<String>::deserialize(d)?
            .into_iter()
            .map(|s| {
                s.parse::<u128>()
                    .map_err(|e| D::Error::custom(format!("word position {s:?}: {e}")))
            })
            .collect()
    }
}
