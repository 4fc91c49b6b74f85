//! The robot-tuning objective: ISE (eq. 27–28), or another [`fopid_robot::cost`] function, of a
//! closed-loop run of a scenario with the in-process controller core, as an [`Objective`]
//! over the 10 FOPID gains (paper Table 1).
//!
//! Position layout: [`GAIN_LAYOUT`], `[Kp, Ki, λ, Kd, μ]` of the velocity loop, then of the
//! azimuth loop. Every other controller parameter (method, memory, Ts, limits, filter, wrap)
//! comes from the scenario.
//!
//! Pruning: the master's cost bound stops a run once its partial ISE exceeds the bound. The
//! master compares `(Σe_v² + Σe_θ²)·h` while the final cost is `Σe_v²·h + Σe_θ²·h`; the two
//! roundings can differ by a few ulps, so the bound handed to the master is
//! `prune_above·(1 + 1e-12)`: a run stopped by it has a final cost strictly above
//! `prune_above` whatever the rounding, which keeps pruning exact.

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

use fopid_cosim::master::{Controllers, RunSummary, Stop, from_scenario};
use fopid_robot::cost::CostFunction;
use fopid_robot::gains::{GAIN_LAYOUT, TwoLoopGains};
use fopid_robot::scenario::ResolvedScenario;

use fopid_pso::{Coordinate, Evaluation, Objective, PsoError, SearchSpace};

use super::constraints::{RobustnessCheck, Verdict};
use super::infeasibility;
use super::rules::RunRules;

/// Relative safety margin on the bound handed to the master (see the module docs).
const BOUND_MARGIN: f64 = 1e-12;

/// The 10-D search space over the gains; with `integer_pid` the orders λ and μ of both loops
/// are fixed at 1 (6 free coordinates; each bound must then contain 1).
pub fn gain_space(
    lower: [f64; 10],
    upper: [f64; 10],
    integer_pid: bool,
) -> Result<SearchSpace, PsoError> {
    let coordinates = GAIN_LAYOUT
        .iter()
        .enumerate()
        .map(|(i, c)| Coordinate {
            name: c.name.to_owned(),
            lower: lower[i],
            upper: upper[i],
            fixed: (integer_pid && c.gain.is_order()).then_some(1.0),
        })
        .collect();
    SearchSpace::from_coordinates(coordinates)
}

/// ISE of one closed-loop run per evaluation (in-process controllers, the scenario's plant).
#[derive(Debug, Clone)]
pub struct RobotObjective {
    resolved: ResolvedScenario,
    /// The cost when it is not the plain ISE ([`RobotObjective::with_cost`]).
    cost: Option<CostFunction>,
    /// Which completed runs still fail ([`RobotObjective::with_rules`]; none by default).
    rules: RunRules,
    /// Communication steps simulated by [`Objective::evaluate`] so far (shared by clones).
    simulated_steps: Arc<AtomicU64>,
    /// The scenario's `[pso.robustness]` specs, checked before each run ([`super::constraints`]).
    robustness: Option<Arc<RobustnessCheck>>,
}

impl RobotObjective {
    /// The objective for a resolved scenario (its gains are replaced by each position's).
    pub fn new(resolved: ResolvedScenario) -> Self {
        RobotObjective {
            cost: None,
            rules: RunRules::PERMISSIVE,
            simulated_steps: Arc::default(),
            robustness: RobustnessCheck::from_scenario(&resolved).map(Arc::new),
            resolved,
        }
    }

    /// Minimise `cost` ([`fopid_robot::cost`]) instead of the ISE; the plain ISE keeps the master's
    /// own ISE (eq. 27–28) to the bit.
    pub fn with_cost(mut self, cost: CostFunction) -> Self {
        self.cost = (!cost.is_plain_ise()).then_some(cost);
        self
    }

    /// Fail a completed run that breaks `rules` (missed goal, touched obstacle:
    /// [`super::rules`]) instead of scoring it.
    pub fn with_rules(mut self, rules: RunRules) -> Self {
        self.rules = rules;
        self
    }

    /// The rules a completed run must pass.
    pub fn rules(&self) -> RunRules {
        self.rules
    }

    /// The cost of a run: its ISE, or the cost function's total.
    pub fn cost_of(&self, run: &RunSummary) -> f64 {
        match &run.cost {
            Some(c) if self.cost.is_some() => c.total,
            _ => run.ise,
        }
    }

    /// Communication steps actually simulated by all [`Objective::evaluate`] calls so far
    /// (completed, pruned and diverged runs alike): the work pruning and early divergence
    /// stops leave. Statistics only; it does not influence any result.
    pub fn simulated_steps(&self) -> u64 {
        self.simulated_steps.load(Ordering::Relaxed)
    }

    /// The duration T of a full run, s: N steps of h.
    fn duration(&self) -> f64 {
        self.resolved.steps as f64 * self.resolved.scenario.communication_step
    }

    /// The scenario with the gains of position `x` (`x.len() == 10`).
    pub fn resolved_for(&self, x: &[f64]) -> ResolvedScenario {
        let mut r = self.resolved.clone();
        let g = TwoLoopGains::from_position(x);
        g.velocity.apply_to(&mut r.velocity);
        g.azimuth.apply_to(&mut r.azimuth);
        r
    }

    /// One closed-loop run with the gains of `x`, stopped early once the partial ISE exceeds
    /// `cost_bound` (if given). Errors (invalid gains, controller or plant failures) are returned.
    pub fn simulate(&self, x: &[f64], cost_bound: Option<f64>) -> Result<RunSummary, String> {
        let resolved = self.resolved_for(x);
        let mut master =
            from_scenario(&resolved, &Controllers::InProcess).map_err(|e| e.to_string())?;
        if let Some(cost) = self.cost {
            master = master.with_cost(cost);
        }
        master.run_unrecorded(cost_bound).map_err(|e| e.to_string())
    }
}

/// A failure reason with its numbers replaced by `#`, so that equal kinds of failure are
/// counted together (`|v| = 101.3 m/s exceeds …` and `|v| = 250 m/s exceeds …`).
fn failure_kind(reason: &str) -> String {
    reason
        .split(' ')
        .map(|w| {
            let core = w.trim_matches(|c: char| ",;:()[]".contains(c));
            if !core.is_empty() && core.parse::<f64>().is_ok() {
                w.replace(core, "#")
            } else {
                w.to_owned()
            }
        })
        .collect::<Vec<_>>()
        .join(" ")
}

impl Objective for RobotObjective {
    fn dimension(&self) -> usize {
        GAIN_LAYOUT.len()
    }

    fn evaluate(&self, x: &[f64], prune_above: f64) -> Evaluation {
        let penalty = match self
            .robustness
            .as_ref()
            .map(|c| c.check(&self.resolved_for(x)))
        {
            Some(Verdict::Rejected(reason, amount)) => {
                return Evaluation::infeasible(reason, amount);
            }
            Some(Verdict::Penalty(p)) => p,
            Some(Verdict::Meets) | None => 0.0,
        };
        let prune_above = prune_above - penalty;
        let bound = prune_above
            .is_finite()
            .then(|| prune_above + prune_above.abs() * BOUND_MARGIN);
        let result = self.simulate(x, bound);
        if let Ok(s) = &result {
            self.simulated_steps.fetch_add(s.steps, Ordering::Relaxed);
        }
        match result {
            Err(e) => Evaluation::failed(format!("run failed: {}", failure_kind(&e))),
            Ok(s) if s.cost.as_ref().is_some_and(|c| c.total == f64::INFINITY) => {
                let amount = infeasibility::constraint(&s);
                let violated = s.cost.map(|c| c.violations).unwrap_or_default();
                let what: Vec<String> = violated.iter().map(|v| failure_kind(v)).collect();
                let reason = format!("constraint violated: {}", what.join(", "));
                Evaluation::infeasible(reason, amount)
            }
            Ok(s) => match s.stop {
                // A tuning run asks no goal hold (its cost runs to T), so it never ends held.
                Stop::Completed | Stop::GoalHeld { .. } => match self.rules.violation(&s) {
                    Some(why) => Evaluation::infeasible(why, infeasibility::rule(&s)),
                    None => Evaluation::completed(self.cost_of(&s) + penalty),
                },
                Stop::CostBound { .. } => Evaluation::pruned(
                    self.cost_of(&s) + penalty,
                    self.resolved.steps.saturating_sub(s.steps),
                ),
                Stop::Diverged { time, ref reason } => Evaluation::infeasible(
                    format!("diverged: {}", failure_kind(reason)),
                    infeasibility::divergence(&s, time, self.duration()),
                ),
                // A shorter run has a smaller ISE: an early stop must not look like a good
                // cost.
                Stop::Unreachable { time, .. } => Evaluation::infeasible(
                    "goal unreachable",
                    infeasibility::early_stop(time, self.duration()),
                ),
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn failure_kinds_drop_numbers() {
        assert_eq!(
            failure_kind("|v| = 101.5 m/s exceeds max_speed = 100"),
            "|v| = # m/s exceeds max_speed = #"
        );
        assert_eq!(
            failure_kind("kp = NaN is out of range, (1e9)"),
            "kp = # is out of range, (#)"
        );
    }

    #[test]
    fn integer_pid_space_fixes_the_orders() {
        let s = gain_space([0.0; 10], [2.0; 10], true).unwrap();
        assert_eq!(s.free_dimension(), 6);
        let fixed: Vec<&str> = s
            .coordinates()
            .iter()
            .filter(|c| c.fixed == Some(1.0))
            .map(|c| c.name.as_str())
            .collect();
        assert_eq!(fixed, ["lambda_v", "mu_v", "lambda_theta", "mu_theta"]);
    }
}
