//! How infeasible a failed evaluation is ([`fopid_pso::Evaluation::infeasibility`]: > 0,
//! larger = worse), so that the PSO (Deb's rule) and rank-based samplers can tell a nearly
//! acceptable point from a hopeless one instead of seeing one flat +∞.
//!
//! Two bands, so that a run that reaches the time limit always ranks above one that stops
//! early (a stable loop that misses its goal is closer to an answer than a diverging one):
//! - (0, 1): a run that completed but broke a limit. With r its relative violation,
//!   s = r/(1 + r): a rejected constraint, r = Σ (value − limit)/limit
//!   ([`fopid_robot::cost::CostBreakdown::relative_violation`]); a missed goal,
//!   r = (distance − tolerance)/tolerance; a touched obstacle, r = 1.
//! - [1, 2]: a run that stopped early at t of T: s = 2 − t/T. For a divergence t is the time
//!   at which the diverging quantity crossed its limit, interpolated in log scale between
//!   the last two samples ([`fopid_cosim::master::RunSummary::divergence_crossing`]), so s
//!   varies continuously with the gains (a step count would be a staircase): 2 for a start
//!   out of bounds, towards 1 for a run that diverges at the very end. Likewise for a goal
//!   found unreachable at t.
//! - +∞: a run that could not be simulated at all (invalid gains, an FMU error).
use fopid_cosim::master::RunSummary;

/// The smallest infeasibility a failure gets: a failure is never ranked as feasible.
const LEAST: f64 = f64::EPSILON;

/// r/(1 + r) for a relative violation r > 0: the band (0, 1); at least [`LEAST`].
fn completed_band(r: f64) -> f64 {
    if r.is_infinite() {
        return 1.0 - f64::EPSILON;
    }
    (r / (1.0 + r)).clamp(LEAST, 1.0 - f64::EPSILON)
}

/// 2 − t/T for a run that stopped at `time` of `duration`: the band [1, 2].
pub fn early_stop(time: f64, duration: f64) -> f64 {
    2.0 - (time / duration).clamp(0.0, 1.0)
}

/// A diverged run's infeasibility: [`early_stop`] at its interpolated crossing time (the
/// detection time `detected` if the master did not interpolate).
pub fn divergence(run: &RunSummary, detected: f64, duration: f64) -> f64 {
    early_stop(run.divergence_crossing.unwrap_or(detected), duration)
}

/// A rejected run's infeasibility from its relative constraint violation.
pub fn constraint(run: &RunSummary) -> f64 {
    match &run.cost {
        Some(c) if c.relative_violation > 0.0 => completed_band(c.relative_violation),
        _ => completed_band(f64::INFINITY),
    }
}

/// The infeasibility of a completed run that broke a navigation rule
/// ([`super::rules::RunRules`]): from the relative distance beyond the goal's tolerance when
/// it missed the goal, else r = 1 (a touch).
pub fn rule(run: &RunSummary) -> f64 {
    match &run.goal {
        Some(g) if !g.reached && g.distance.is_finite() && g.tolerance > 0.0 => {
            completed_band((g.distance - g.tolerance) / g.tolerance)
        }
        Some(g) if !g.reached => completed_band(f64::INFINITY),
        _ => completed_band(1.0),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn earlier_failures_are_more_infeasible_and_every_early_stop_is_worse_than_a_completed_run() {
        // A 60 s run: stopping at 0 is the worst early stop, at 45 s 1.25, at the end 1.
        assert_eq!(early_stop(0.0, 60.0), 2.0);
        assert_eq!(early_stop(45.0, 60.0), 1.25);
        assert_eq!(early_stop(60.0, 60.0), 1.0);
        assert!(early_stop(0.001, 60.0) > early_stop(0.002, 60.0));
        // r/(1 + r): r = 1 is 1/2; any violation, however large, stays below an early stop.
        assert_eq!(completed_band(1.0), 0.5);
        assert!(completed_band(1e300) < early_stop(60.0, 60.0));
        assert!(completed_band(f64::INFINITY) < 1.0);
        assert!(completed_band(1e-300) > 0.0);
    }
}
