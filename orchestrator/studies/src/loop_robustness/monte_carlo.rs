//! Monte-Carlo robustness in the rapier world: the robot's mass M, yaw inertia I_v, wheel
//! inertia I_w, viscous friction c, ground friction μ and, with `[robot.motor]`, the motor's
//! resistance R and torque constant k_t, each scaled by an independent factor drawn uniformly
//! from [1 − spread, 1 + spread]; N draws of one gain set.
//!
//! Draw i uses a ChaCha8 stream seeded with (`seed`, i), so the table is the same whatever the
//! thread count and draw i is the same whatever N. Each draw runs the scenario's whole closed
//! loop (reference layer, avoidance, navigation) with the in-process controllers and reports
//! ISE_v + ISE_θ (eq. 27–28) and its outcome. A draw *fails* when the run diverges, the robot
//! touches an obstacle, the goal is found unreachable or is missed at the time limit; the
//! failures are counted in two classes, because only one of them says something about the
//! gains:
//! - a **control failure**: the run diverged, or the robot touched an obstacle (the loops did
//!   not keep it on its collision-free reference), or it missed a goal that its reference
//!   could reach in time;
//! - a **navigation failure**: the navigator proved the goal unreachable (the run stops
//!   there, or the map proved it by the end), or the goal is missed and even the first plan
//!   is longer than the run's duration allows at the cruise speed (a task the reference
//!   itself cannot finish, whatever the controller does).
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::Serialize;

use fopid_cosim::master::{Controllers, RunSummary, Stop, from_scenario};
use fopid_robot::reference::ReferenceSpec;
use fopid_robot::scenario::{PlantKind, ResolvedScenario};
use rapier_world::RobotParameters;

/// The parameters a draw varies, in table order: `[robot]` keys ([`RobotParameters::field`]),
/// the ground's `mu` and `[robot.motor]` constants.
pub const VARIED: [&str; 7] = [
    "M",
    "Iv",
    "Iw",
    "c",
    "mu",
    "motor.resistance",
    "motor.torque_constant",
];

/// A Monte-Carlo study of one resolved scenario (its gains included).
#[derive(Debug, Clone)]
pub struct MonteCarlo {
    /// The scenario with the gains under test.
    pub resolved: ResolvedScenario,
    /// Number of draws N.
    pub draws: usize,
    /// Relative half-width of each factor's range (0.2: ±20 %).
    pub spread: f64,
    /// Seed of the draws.
    pub seed: u64,
}

/// How a draw's run ended (module docs).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "snake_case", tag = "kind", content = "reason")]
pub enum Outcome {
    /// Completed without touching anything and (if there is a goal) reached it.
    Passed,
    /// Diverged, collided, or missed a goal its reference could reach: why.
    ControlFailure(String),
    /// The goal unreachable, or missed on a reference that cannot reach it in time: why.
    NavigationFailure(String),
}

impl Outcome {
    /// The `outcome` column of `draws.csv`: `passed`, `control failure: …` or `navigation
    /// failure: …` (quoted when it has a reason).
    pub fn csv_field(&self) -> String {
        let quoted = |class: &str, why: &str| format!("\"{class}: {}\"", why.replace('"', "'"));
        match self {
            Outcome::Passed => "passed".to_owned(),
            Outcome::ControlFailure(why) => quoted("control failure", why),
            Outcome::NavigationFailure(why) => quoted("navigation failure", why),
        }
    }
}

/// One draw: its factors, ISE and outcome.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Draw {
    /// Draw index i.
    pub index: usize,
    /// The factor applied to each of [`VARIED`] (1 for motor constants without a motor).
    pub factors: [f64; 7],
    /// ISE_v + ISE_θ of the run (eq. 27–28; of the steps done when it stopped early).
    pub ise: f64,
    /// Collision-start events.
    pub collisions: u64,
    /// How it ended.
    pub outcome: Outcome,
}

/// Order statistics of the passing draws' ISE.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Spread {
    /// Smallest.
    pub min: f64,
    /// Median.
    pub median: f64,
    /// 90th percentile (nearest rank).
    pub p90: f64,
    /// Largest.
    pub max: f64,
    /// Largest over the nominal ISE.
    pub max_over_nominal: f64,
}

/// The study's result.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MonteCarloReport {
    /// ISE of the nominal parameters (all factors 1).
    pub nominal_ise: f64,
    /// The nominal run's outcome.
    pub nominal: Outcome,
    /// Spread of the passing draws' ISE (None when none passed).
    pub spread: Option<Spread>,
    /// Draws that failed (control and navigation failures).
    pub failures: usize,
    /// Draws that failed for the controller: diverged, collided, goal missed on a reachable
    /// reference.
    pub control_failures: usize,
    /// Draws that failed for navigation: goal unreachable, or a reference too long for the
    /// run's duration.
    pub navigation_failures: usize,
    /// Every draw, by index.
    pub draws: Vec<Draw>,
    /// The relative half-width used.
    pub relative_spread: f64,
    /// The seed used.
    pub seed: u64,
}

/// Why a study cannot run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MonteCarloError {
    /// The settings are out of range.
    #[error("{0}")]
    Settings(String),
    /// A draw's loop could not be built (the message names the draw and the cause).
    #[error("draw {index}: {message}")]
    Draw {
        /// The draw.
        index: usize,
        /// What failed.
        message: String,
    },
}

impl MonteCarlo {
    /// The factors of draw `index` (module docs).
    pub fn factors(&self, index: usize) -> [f64; 7] {
        let mut seed = [0u8; 32];
        seed[..8].copy_from_slice(&self.seed.to_le_bytes());
        seed[8..16].copy_from_slice(&(index as u64).to_le_bytes());
        let mut rng = ChaCha8Rng::from_seed(seed);
        let has_motor = self.resolved.scenario.robot.motor.is_some();
        std::array::from_fn(|k| {
            let f = 1.0 + self.spread * (2.0 * rng.random::<f64>() - 1.0);
            if VARIED[k].starts_with("motor.") && !has_motor {
                1.0
            } else {
                f
            }
        })
    }

    /// The scenario of one set of factors, on the rapier plant.
    fn scenario_with(&self, f: &[f64; 7]) -> ResolvedScenario {
        let mut r = self.resolved.clone();
        let s = &mut r.scenario;
        s.plant = PlantKind::Rapier;
        let world = s
            .world
            .get_or_insert_with(rapier_world::Environment::open_plane);
        for (name, factor) in VARIED.into_iter().zip(f) {
            let value = match (name, &mut s.robot.motor) {
                ("mu", _) => &mut world.mu,
                ("motor.resistance", Some(m)) => &mut m.resistance,
                ("motor.torque_constant", Some(m)) => &mut m.torque_constant,
                (_, None) if name.starts_with("motor.") => continue,
                _ => (RobotParameters::field(name)
                    .expect("VARIED names robot parameters, mu and motor constants")
                    .slot)(&mut s.robot),
            };
            *value *= factor;
        }
        r
    }

    fn run(&self, index: usize, f: [f64; 7]) -> Result<Draw, MonteCarloError> {
        let resolved = self.scenario_with(&f);
        let error = |message: String| MonteCarloError::Draw { index, message };
        let mut master =
            from_scenario(&resolved, &Controllers::InProcess).map_err(|e| error(e.to_string()))?;
        let s = master
            .run_unrecorded(None)
            .map_err(|e| error(e.to_string()))?;
        let collisions = s.contacts.as_ref().map_or(0, |c| c.collisions);
        let outcome = classify(&s, collisions, self.reachable_in_time(&s));
        Ok(Draw {
            index,
            factors: f,
            ise: s.ise,
            collisions,
            outcome,
        })
    }

    /// Whether the reference could reach the goal within the run: true without a navigator;
    /// with one, when the first plan is no longer than the cruise speed times the duration.
    fn reachable_in_time(&self, s: &RunSummary) -> bool {
        let sc = &self.resolved.scenario;
        match (&s.navigation, &sc.reference) {
            (Some(n), ReferenceSpec::Waypoints { cruise_speed, .. }) => {
                n.planned_length <= cruise_speed * sc.duration
            }
            _ => true,
        }
    }

    /// Run the nominal case and the N draws (in parallel on rayon's pool).
    pub fn run_all(&self) -> Result<MonteCarloReport, MonteCarloError> {
        if !(self.spread.is_finite() && self.spread >= 0.0 && self.spread < 1.0) {
            return Err(MonteCarloError::Settings(format!(
                "spread = {} must lie in [0, 1) (a relative half-width: 0.2 is ±20 %)",
                self.spread
            )));
        }
        if self.draws == 0 {
            return Err(MonteCarloError::Settings("draws must be at least 1".into()));
        }
        let nominal = self.run(usize::MAX, [1.0; 7])?;
        let draws: Vec<Draw> = (0..self.draws)
            .into_par_iter()
            .map(|i| self.run(i, self.factors(i)))
            .collect::<Result<_, _>>()?;
        let mut passed: Vec<f64> = draws
            .iter()
            .filter(|d| d.outcome == Outcome::Passed)
            .map(|d| d.ise)
            .collect();
        passed.sort_by(f64::total_cmp);
        let rank =
            |q: f64| passed[((q * passed.len() as f64).ceil() as usize).clamp(1, passed.len()) - 1];
        let spread = (!passed.is_empty()).then(|| Spread {
            min: passed[0],
            median: rank(0.5),
            p90: rank(0.9),
            max: passed[passed.len() - 1],
            max_over_nominal: passed[passed.len() - 1] / nominal.ise,
        });
        let count =
            |class: fn(&Outcome) -> bool| draws.iter().filter(|d| class(&d.outcome)).count();
        Ok(MonteCarloReport {
            nominal_ise: nominal.ise,
            nominal: nominal.outcome,
            spread,
            failures: draws
                .iter()
                .filter(|d| d.outcome != Outcome::Passed)
                .count(),
            control_failures: count(|o| matches!(o, Outcome::ControlFailure(_))),
            navigation_failures: count(|o| matches!(o, Outcome::NavigationFailure(_))),
            draws,
            relative_spread: self.spread,
            seed: self.seed,
        })
    }
}

/// The outcome of a finished draw's run (module docs); `reachable_in_time` says whether its
/// reference could reach the goal within the run.
fn classify(s: &RunSummary, collisions: u64, reachable_in_time: bool) -> Outcome {
    let proved_unreachable = s.navigation.as_ref().and_then(|n| n.unreachable.clone());
    match &s.stop {
        Stop::Diverged { time, reason } => {
            Outcome::ControlFailure(format!("diverged at t = {time} s: {reason}"))
        }
        Stop::Unreachable { reason, .. } => {
            Outcome::NavigationFailure(format!("unreachable: {reason}"))
        }
        Stop::CostBound { .. } => Outcome::ControlFailure("stopped at a cost bound".into()),
        Stop::Completed | Stop::GoalHeld { .. } if collisions > 0 => {
            Outcome::ControlFailure(format!("{collisions} collision(s)"))
        }
        Stop::Completed | Stop::GoalHeld { .. } => match s.goal.as_ref() {
            Some(g) if !g.reached => {
                let why = g.reason.clone().unwrap_or_else(|| "goal missed".into());
                match proved_unreachable {
                    Some(reason) => Outcome::NavigationFailure(format!("unreachable: {reason}")),
                    None if !reachable_in_time => Outcome::NavigationFailure(format!(
                        "{why}; the first plan is longer than the cruise speed covers in the run"
                    )),
                    None => Outcome::ControlFailure(why),
                }
            }
            _ => Outcome::Passed,
        },
    }
}
