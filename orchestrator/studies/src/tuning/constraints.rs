//! Robustness specs as tuning constraints (`[pso.robustness]`,
//! [`fopid_robot::pso_settings::RobustnessSpecs`]): a candidate's sampled loops
//! ([`crate::loop_robustness::sampled`], the analysis `fopid robustness` reports) are checked
//! before its run, so an infeasible candidate costs no simulation.
//!
//! Each spec's violation is relative, like the time-domain constraints of [`fopid_robot::cost`]:
//! (limit − value)/|limit| for a lower limit (gm_min in dB, pm_min, crossover_min), (value −
//! limit)/|limit| for an upper one (ms_max, mt_max, flat_phase_tolerance, crossover_max), 1 for
//! a conditionally stable loop under `no_conditional_stability`, for a missing figure (no gain
//! crossover, no phase margin) and for each closed-loop root outside the unit circle (an
//! unstable sampled loop always violates a spec table). The violation amount is their sum over
//! the specs and loops; `constraints = "reject"` fails the candidate (its infeasibility
//! r/(1 + r) of the amount r, like a broken time-domain limit), `"penalty"` adds
//! `penalty_weight` × the amount to its cost.
use fopid_fmu::core::Parameters;
use fopid_robot::cost::{ConstraintHandling, DEFAULT_PENALTY_WEIGHT};
use fopid_robot::pso_settings::{RobustnessSpecs, SpecLoop};
use fopid_robot::scenario::ResolvedScenario;

use crate::loop_robustness::margins::{LinearPlant, Loop};
use crate::loop_robustness::sampled::{SampledMargins, sampled_margins};

/// One violated spec of one loop.
#[derive(Debug, Clone, PartialEq)]
pub struct SpecViolation {
    /// The loop.
    pub which: Loop,
    /// The spec's key (`pm_min`, …; `stable` for an unstable loop).
    pub spec: &'static str,
    /// What is violated, with the numbers.
    pub what: String,
    /// Relative violation (module docs), > 0.
    pub amount: f64,
}

/// The robustness specs of a tuning with their handling (module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct RobustnessCheck {
    /// The specs.
    pub specs: RobustnessSpecs,
    /// Reject or penalise a violation (`[pso] constraints`).
    pub handling: ConstraintHandling,
    /// Penalty per unit of relative violation (`[pso] penalty_weight`).
    pub penalty_weight: f64,
}

/// What the check says about a candidate.
#[derive(Debug, Clone, PartialEq)]
pub enum Verdict {
    /// Every spec holds.
    Meets,
    /// Specs violated, handled by penalty: add this to the cost.
    Penalty(f64),
    /// Specs violated, handled by rejection: the reason and the graded infeasibility r/(1 + r)
    /// of the violation amount r (the band of a broken limit, [`super::infeasibility`]).
    Rejected(String, f64),
}

impl RobustnessCheck {
    /// The check of a scenario's `[pso.robustness]` table, if it has one.
    pub fn from_scenario(resolved: &ResolvedScenario) -> Option<Self> {
        let table = resolved.scenario.pso.as_ref()?;
        Some(RobustnessCheck {
            specs: table.robustness.clone()?,
            handling: table.constraints.unwrap_or_default(),
            penalty_weight: table.penalty_weight.unwrap_or(DEFAULT_PENALTY_WEIGHT),
        })
    }

    /// The specs and their handling as JSON, for the tuning context (a resume with other specs
    /// is refused).
    pub fn context(&self) -> serde_json::Value {
        serde_json::json!({
            "specs": self.specs,
            "handling": self.handling,
            "penalty_weight": self.penalty_weight,
        })
    }

    /// The loops the specs apply to.
    fn loops(&self) -> Vec<Loop> {
        match &self.specs.loops {
            None => vec![Loop::Velocity, Loop::Azimuth],
            Some(names) => names
                .iter()
                .map(|l| match l {
                    SpecLoop::Velocity => Loop::Velocity,
                    SpecLoop::Azimuth => Loop::Azimuth,
                })
                .collect(),
        }
    }

    /// Every violated spec of the loops of `resolved` (its robot and controllers).
    pub fn violations(&self, resolved: &ResolvedScenario) -> Vec<SpecViolation> {
        let plant = LinearPlant::new(&resolved.scenario.robot);
        let mut out = Vec::new();
        for which in self.loops() {
            let c: &Parameters = match which {
                Loop::Velocity => &resolved.velocity,
                Loop::Azimuth => &resolved.azimuth,
            };
            let m = sampled_margins(&plant, which, c);
            out.extend(spec_violations(&self.specs, &m));
        }
        out
    }

    /// The sum of the relative violations of `resolved` (0: every spec holds), the graded
    /// infeasibility of a candidate.
    pub fn violation_amount(&self, resolved: &ResolvedScenario) -> f64 {
        self.violations(resolved).iter().map(|v| v.amount).sum()
    }

    /// The verdict on `resolved` (module docs).
    pub fn check(&self, resolved: &ResolvedScenario) -> Verdict {
        let violations = self.violations(resolved);
        if violations.is_empty() {
            return Verdict::Meets;
        }
        let amount: f64 = violations.iter().map(|v| v.amount).sum();
        match self.handling {
            ConstraintHandling::Penalty => Verdict::Penalty(self.penalty_weight * amount),
            ConstraintHandling::Reject => {
                // The specs' names without numbers, so that equal kinds of failure count
                // together in the tuner's failure tally.
                let mut what: Vec<String> = Vec::new();
                for v in &violations {
                    let name = format!("{} {}", loop_name(v.which), v.spec);
                    if !what.contains(&name) {
                        what.push(name);
                    }
                }
                // The band (0, 1) of a broken limit (super::infeasibility): r/(1 + r).
                let graded = (amount / (1.0 + amount)).clamp(f64::EPSILON, 1.0 - f64::EPSILON);
                Verdict::Rejected(
                    format!("robustness spec violated: {}", what.join(", ")),
                    graded,
                )
            }
        }
    }
}

/// The specs `m` violates (module docs).
pub fn spec_violations(specs: &RobustnessSpecs, m: &SampledMargins) -> Vec<SpecViolation> {
    let mut out = Vec::new();
    let mut push = |spec: &'static str, what: String, amount: f64| {
        if amount > 0.0 {
            out.push(SpecViolation {
                which: m.which,
                spec,
                what,
                amount,
            });
        }
    };
    if !m.stable {
        push(
            "stable",
            format!("unstable sampled loop ({} roots outside)", m.unstable_roots),
            m.unstable_roots.max(1) as f64,
        );
    }
    let below = |value: f64, limit: f64| (limit - value) / limit.abs().max(f64::MIN_POSITIVE);
    let above = |value: f64, limit: f64| (value - limit) / limit.abs().max(f64::MIN_POSITIVE);
    if let Some(limit) = specs.gm_min {
        push(
            "gm_min",
            format!("GM {:.3} dB < {limit} dB", m.crossings.gain_margin_db),
            below(m.crossings.gain_margin_db, limit).min(1e6),
        );
    }
    if let Some(limit) = specs.pm_min {
        match m.crossings.phase_margin_deg {
            Some(pm) => push(
                "pm_min",
                format!("PM {pm:.3}° < {limit}°"),
                below(pm, limit),
            ),
            None => push(
                "pm_min",
                "no phase margin (|L| never crosses 1)".into(),
                1.0,
            ),
        }
    }
    if let Some(limit) = specs.ms_max {
        let ms = m.sensitivity_peak;
        push("ms_max", format!("Ms {ms:.4} > {limit}"), above(ms, limit));
    }
    if let Some(limit) = specs.mt_max {
        let mt = m.complementary_peak;
        push("mt_max", format!("Mt {mt:.4} > {limit}"), above(mt, limit));
    }
    if specs.no_conditional_stability == Some(true)
        && let Some(lower) = m.crossings.lower_gain_margin
    {
        push(
            "no_conditional_stability",
            format!("conditionally stable (lower GM {lower:.4})"),
            1.0,
        );
    }
    if let Some(limit) = specs.flat_phase_tolerance {
        match m.phase_slope {
            Some(slope) => push(
                "flat_phase_tolerance",
                format!("|dφ/d ln ω| {:.4} > {limit} at ω_c", slope.abs()),
                above(slope.abs(), limit),
            ),
            None => push("flat_phase_tolerance", "no gain crossover".into(), 1.0),
        }
    }
    for (spec, limit, lower) in [
        ("crossover_min", specs.crossover_min, true),
        ("crossover_max", specs.crossover_max, false),
    ] {
        let Some(limit) = limit else { continue };
        match m.crossings.gain_crossover {
            Some(w) if lower => push(spec, format!("ω_c {w:.4} < {limit} rad/s"), below(w, limit)),
            Some(w) => push(spec, format!("ω_c {w:.4} > {limit} rad/s"), above(w, limit)),
            None => push(spec, "no gain crossover".into(), 1.0),
        }
    }
    out
}

/// The loop's name in messages.
fn loop_name(which: Loop) -> &'static str {
    match which {
        Loop::Velocity => "velocity",
        Loop::Azimuth => "azimuth",
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::loop_robustness::margins::Crossings;

    /// A stable sampled loop with these figures (the rest irrelevant to the specs).
    fn margins(pm: f64, ms: f64, lower: Option<f64>) -> SampledMargins {
        SampledMargins {
            which: Loop::Azimuth,
            stable: true,
            unstable_roots: 0,
            encirclement_count: 0.0,
            crossings: Crossings {
                gain_margin: 10.0,
                gain_margin_db: 20.0,
                phase_crossover: Some(100.0),
                lower_gain_margin: lower,
                lower_phase_crossover: lower.map(|_| 1.0),
                phase_margin_deg: Some(pm),
                gain_crossover: Some(10.0),
            },
            phase_slope: Some(-0.2),
            sensitivity_peak: ms,
            sensitivity_peak_frequency: 20.0,
            complementary_peak: 1.1,
            complementary_peak_frequency: 5.0,
            nyquist_frequency: std::f64::consts::PI * 1e3,
            omega_low: 1e-4,
            approximation: None,
            warnings: Vec::new(),
        }
    }

    #[test]
    fn violations_are_relative_and_sum() {
        let specs = RobustnessSpecs {
            pm_min: Some(45.0),
            ms_max: Some(1.4),
            no_conditional_stability: Some(true),
            gm_min: Some(6.0),
            flat_phase_tolerance: Some(0.1),
            ..RobustnessSpecs::default()
        };
        // Meets PM, Ms, GM (20 dB) and conditional stability; |slope| 0.2 is twice 0.1.
        let v = spec_violations(&specs, &margins(50.0, 1.3, None));
        assert_eq!(v.len(), 1, "{v:?}");
        assert_eq!(v[0].spec, "flat_phase_tolerance");
        assert!((v[0].amount - 1.0).abs() < 1e-12);
        // PM 36° is (45 − 36)/45 = 0.2 short, Ms 2.1 is (2.1 − 1.4)/1.4 = 0.5 over, a lower GM 1.
        let v = spec_violations(&specs, &margins(36.0, 2.1, Some(0.5)));
        let total: f64 = v.iter().map(|v| v.amount).sum();
        assert!((total - (0.2 + 0.5 + 1.0 + 1.0)).abs() < 1e-12, "{v:?}");
        // An unstable loop always violates, even with no spec key.
        let unstable = SampledMargins {
            stable: false,
            unstable_roots: 2,
            ..margins(50.0, 1.3, None)
        };
        let v = spec_violations(&RobustnessSpecs::default(), &unstable);
        assert_eq!(v.len(), 1);
        assert_eq!((v[0].spec, v[0].amount), ("stable", 2.0));
    }
}
