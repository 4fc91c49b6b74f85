//! The costs engineers tune for: the paper's ISE (eq. 27–28) and FOMCON's other integral
//! criteria, optional weights on control effort and input rate, and hard constraints.
//!
//! With e_v, e_θ the two loops' errors and u_r, u_l the wheel inputs (eq. 16–17), sampled at
//! the communication points t_n = n h like eq. 27's ISE (a left Riemann sum):
//!
//! ```text
//! J = Σ_n [g(e_v,n, t_n) + g(e_θ,n, t_n)] h                 tracking, g by `cost`:
//!       ise: e²   iae: |e|   itae: t |e|   itse: t e²
//!   + w_u  Σ_n (u_r,n² + u_l,n²) h                          effort ∫u² dt (`effort_weight`)
//!   + w_du Σ_n [((u_r,n − u_r,n−1)/h)² + (…l…)²] h, n ≥ 1   input rate ∫u̇² dt (`rate_weight`)
//!   + ρ Σ_k max(0, (m_k − limit_k)/limit_k)                 constraints as penalties
//! ```
//!
//! The constraints m_k are the peak wheel input max |u_r,l| (`max_abs_u`), the overshoot of
//! either loop (`max_overshoot`) and the settling time of either loop (`max_settling_time`).
//! A loop's overshoot and settling time are those of its initial transient, relative to its
//! initial error e(0): overshoot = max(0, max_t −e(t) sign e(0)) / |e(0)| (the output passing
//! the setpoint), settling time = the first t_n after which |e| ≤ `settling_band` · |e(0)| at
//! every later sample; a loop starting on its setpoint (e(0) = 0) has neither. With
//! `constraints = "reject"` a violated constraint fails the evaluation instead (the peak input
//! as soon as it happens, so a pruned run stops there).
//!
//! Every term is a sum of non-negative parts, so the partial cost only grows with time and
//! stopping a run once it passes a particle's best stays exact (as for the ISE).
use serde::{Deserialize, Serialize};

/// The tracking criterion: the integrand g of the module docs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Criterion {
    /// ∫e² dt, eq. 27 (the paper's).
    #[default]
    Ise,
    /// ∫|e| dt.
    Iae,
    /// ∫t |e| dt.
    Itae,
    /// ∫t e² dt.
    Itse,
}

impl Criterion {
    /// g(e, t) of the module docs.
    pub fn integrand(self, e: f64, t: f64) -> f64 {
        match self {
            Criterion::Ise => e * e,
            Criterion::Iae => e.abs(),
            Criterion::Itae => t * e.abs(),
            Criterion::Itse => t * e * e,
        }
    }
}

/// What a violated constraint does.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ConstraintHandling {
    /// Add ρ · relative violation to the cost (module docs).
    #[default]
    Penalty,
    /// Fail the evaluation.
    Reject,
}

/// Hard limits on a run (module docs); `None` = not constrained.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Constraints {
    /// Largest allowed max |u_r|, |u_l|.
    pub max_abs_u: Option<f64>,
    /// Largest allowed overshoot of either loop, as a fraction of its initial error.
    pub max_overshoot: Option<f64>,
    /// Largest allowed settling time of either loop, s.
    pub max_settling_time: Option<f64>,
    /// Settling band as a fraction of the initial error (0.02: the 2 % band).
    pub settling_band: f64,
    /// Penalty or rejection.
    pub handling: ConstraintHandling,
    /// ρ, the penalty per unit of relative violation, in cost units.
    pub penalty_weight: f64,
}

/// Default settling band: 2 % of the initial error.
pub const DEFAULT_SETTLING_BAND: f64 = 0.02;

/// Default penalty weight ρ per unit of relative violation.
pub const DEFAULT_PENALTY_WEIGHT: f64 = 100.0;

/// A cost function J of a closed-loop run (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct CostFunction {
    /// The tracking criterion.
    pub criterion: Criterion,
    /// w_u, weight of ∫(u_r² + u_l²) dt.
    pub effort_weight: f64,
    /// w_du, weight of ∫(u̇_r² + u̇_l²) dt.
    pub rate_weight: f64,
    /// Hard limits.
    pub constraints: Constraints,
}

impl CostFunction {
    /// True for the paper's plain ISE: no weights and no constraints (then the master's own
    /// ISE, eq. 27–28, is the cost, to the bit).
    pub fn is_plain_ise(&self) -> bool {
        let c = &self.constraints;
        self.criterion == Criterion::Ise
            && self.effort_weight == 0.0
            && self.rate_weight == 0.0
            && c.max_abs_u.is_none()
            && c.max_overshoot.is_none()
            && c.max_settling_time.is_none()
    }

    /// Check every weight and limit; the message names the `[pso]` key.
    pub fn validate(&self) -> Result<(), String> {
        let c = &self.constraints;
        for (name, value) in [
            ("effort_weight", self.effort_weight),
            ("rate_weight", self.rate_weight),
            ("penalty_weight", c.penalty_weight),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(format!(
                    "[pso] {name} = {value} must be a finite number >= 0"
                ));
            }
        }
        for (name, value) in [
            ("max_abs_u", c.max_abs_u),
            ("max_overshoot", c.max_overshoot),
            ("max_settling_time", c.max_settling_time),
        ] {
            if let Some(value) = value
                && !(value.is_finite() && value > 0.0)
            {
                return Err(format!(
                    "[pso] {name} = {value} must be a finite number > 0"
                ));
            }
        }
        if !(c.settling_band > 0.0 && c.settling_band < 1.0) {
            return Err(format!(
                "[pso] settling_band = {} must lie in (0, 1) (a fraction of the initial error)",
                c.settling_band
            ));
        }
        Ok(())
    }
}

/// The parts of a run's cost (module docs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CostBreakdown {
    /// The criterion's value over both loops.
    pub tracking: f64,
    /// ∫(u_r² + u_l²) dt (unweighted).
    pub effort: f64,
    /// ∫(u̇_r² + u̇_l²) dt (unweighted).
    pub input_rate: f64,
    /// max |u_r|, |u_l|.
    pub max_abs_u: f64,
    /// Overshoot of each loop [velocity, azimuth], fraction of the initial error.
    pub overshoot: [f64; 2],
    /// Settling time of each loop [velocity, azimuth], s.
    pub settling_time: [f64; 2],
    /// ρ Σ relative violations (0 in reject mode).
    pub penalty: f64,
    /// The violated constraints, e.g. `max |u| = 30.2 > 24`.
    pub violations: Vec<String>,
    /// Σ relative violations (value − limit)/limit over the violated constraints (0 when
    /// none): the penalty's factor, and the infeasibility of a rejected run. Not written to
    /// summaries (the penalty and the violations are).
    #[serde(skip)]
    pub relative_violation: f64,
    /// J: tracking + weighted effort and rate + penalty (∞ when rejected).
    pub total: f64,
}

/// Sums a [`CostFunction`] over the samples of a run.
#[derive(Debug, Clone)]
pub struct CostAccumulator {
    f: CostFunction,
    h: f64,
    tracking: f64,
    effort: f64,
    rate: f64,
    previous_u: Option<[f64; 2]>,
    max_abs_u: f64,
    initial_error: Option<[f64; 2]>,
    /// Largest −e sign e(0) per loop.
    opposite_peak: [f64; 2],
    /// The sample time after the last sample outside the band, per loop.
    settled_from: [f64; 2],
}

impl CostAccumulator {
    /// An empty sum for samples `h` s apart.
    pub fn new(f: CostFunction, h: f64) -> Self {
        CostAccumulator {
            f,
            h,
            tracking: 0.0,
            effort: 0.0,
            rate: 0.0,
            previous_u: None,
            max_abs_u: 0.0,
            initial_error: None,
            opposite_peak: [0.0; 2],
            settled_from: [0.0; 2],
        }
    }

    /// Add the sample at `t`: the loop errors `e` = [e_v, e_θ] and wheel inputs `u` = [u_r, u_l].
    pub fn sample(&mut self, t: f64, e: [f64; 2], u: [f64; 2]) {
        let h = self.h;
        let g = self.f.criterion;
        self.tracking += (g.integrand(e[0], t) + g.integrand(e[1], t)) * h;
        if self.f.effort_weight > 0.0 {
            self.effort += (u[0] * u[0] + u[1] * u[1]) * h;
        }
        if self.f.rate_weight > 0.0
            && let Some(p) = self.previous_u
        {
            let (dr, dl) = ((u[0] - p[0]) / h, (u[1] - p[1]) / h);
            self.rate += (dr * dr + dl * dl) * h;
        }
        self.previous_u = Some(u);
        self.max_abs_u = self.max_abs_u.max(u[0].abs()).max(u[1].abs());
        let e0 = *self.initial_error.get_or_insert(e);
        let band = self.f.constraints.settling_band;
        for i in 0..2 {
            if e0[i] != 0.0 {
                self.opposite_peak[i] = self.opposite_peak[i].max(-e[i] * e0[i].signum());
                if e[i].abs() > band * e0[i].abs() {
                    self.settled_from[i] = t + h;
                }
            }
        }
    }

    /// Tracking plus the weighted effort and input rate so far (no penalty).
    fn weighted(&self) -> f64 {
        self.tracking + self.f.effort_weight * self.effort + self.f.rate_weight * self.rate
    }

    /// True once a constraint that can be judged during the run (the peak input) is violated
    /// in reject mode.
    pub fn rejected_early(&self) -> bool {
        let c = &self.f.constraints;
        c.handling == ConstraintHandling::Reject
            && c.max_abs_u.is_some_and(|limit| self.max_abs_u > limit)
    }

    /// The cost so far without the end-of-run constraints (∞ once rejected early); it never
    /// decreases.
    pub fn partial(&self) -> f64 {
        if self.rejected_early() {
            return f64::INFINITY;
        }
        let mut j = self.weighted();
        let c = &self.f.constraints;
        if c.handling == ConstraintHandling::Penalty
            && let Some(limit) = c.max_abs_u
        {
            j += c.penalty_weight * ((self.max_abs_u - limit) / limit).max(0.0);
        }
        j
    }

    /// The full breakdown at the end of the run.
    pub fn finish(&self) -> CostBreakdown {
        let c = &self.f.constraints;
        let e0 = self.initial_error.unwrap_or([0.0; 2]);
        let overshoot = [0, 1].map(|i| {
            if e0[i] == 0.0 {
                0.0
            } else {
                self.opposite_peak[i].max(0.0) / e0[i].abs()
            }
        });
        let settling_time = self.settled_from;
        let mut violations = Vec::new();
        let mut relative = 0.0;
        let mut judge = |what: &str, value: f64, limit: Option<f64>| {
            if let Some(limit) = limit
                && value > limit
            {
                violations.push(format!("{what} = {value} > {limit}"));
                relative += (value - limit) / limit;
            }
        };
        judge("max |u|", self.max_abs_u, c.max_abs_u);
        judge("overshoot", overshoot[0].max(overshoot[1]), c.max_overshoot);
        judge(
            "settling time",
            settling_time[0].max(settling_time[1]),
            c.max_settling_time,
        );
        let base = self.weighted();
        let (penalty, total) = match c.handling {
            ConstraintHandling::Penalty => {
                let p = c.penalty_weight * relative;
                (p, base + p)
            }
            ConstraintHandling::Reject if violations.is_empty() => (0.0, base),
            ConstraintHandling::Reject => (0.0, f64::INFINITY),
        };
        CostBreakdown {
            tracking: self.tracking,
            effort: self.effort,
            input_rate: self.rate,
            max_abs_u: self.max_abs_u,
            overshoot,
            settling_time,
            penalty,
            violations,
            relative_violation: relative,
            total,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Sum `f` over [0, T) at step h with e_θ = 0 and the inputs `u(t)` on both wheels.
    fn integrate(
        f: CostFunction,
        h: f64,
        t_end: f64,
        e: impl Fn(f64) -> f64,
        u: impl Fn(f64) -> f64,
    ) -> CostBreakdown {
        let mut acc = CostAccumulator::new(f, h);
        let n = (t_end / h).round() as u64;
        for k in 0..n {
            let t = k as f64 * h;
            acc.sample(t, [e(t), 0.0], [u(t), -u(t)]);
        }
        acc.finish()
    }

    fn criterion(c: Criterion) -> CostFunction {
        CostFunction {
            criterion: c,
            constraints: Constraints {
                settling_band: DEFAULT_SETTLING_BAND,
                penalty_weight: DEFAULT_PENALTY_WEIGHT,
                ..Constraints::default()
            },
            ..CostFunction::default()
        }
    }

    #[test]
    fn criteria_match_their_closed_forms_for_a_decaying_error() {
        // e(t) = e^(−t) over [0, T], T = 3:
        //   ISE = (1 − e^(−2T))/2, IAE = 1 − e^(−T), ITAE = 1 − (1 + T) e^(−T),
        //   ITSE = 1/4 − (T/2 + 1/4) e^(−2T).
        // The left Riemann sum at step h is ∫ + h (f(0) − f(T))/2 + O(h²) (Euler–Maclaurin).
        let (h, t) = (1e-4, 3.0_f64);
        let x = (-t).exp();
        let cases = [
            (Criterion::Ise, (1.0 - x * x) / 2.0, 1.0, x * x),
            (Criterion::Iae, 1.0 - x, 1.0, x),
            (Criterion::Itae, 1.0 - (1.0 + t) * x, 0.0, t * x),
            (
                Criterion::Itse,
                0.25 - (t / 2.0 + 0.25) * x * x,
                0.0,
                t * x * x,
            ),
        ];
        for (c, exact, f0, f_end) in cases {
            let got = integrate(criterion(c), h, t, |t| (-t).exp(), |_| 0.0).tracking;
            let expected = exact + h * (f0 - f_end) / 2.0;
            assert!((got - expected).abs() < 1e-8, "{c:?}: {got} vs {expected}");
        }
        // A negative error counts the same in IAE: ∫|−e^(−t)| = 1 − e^(−T).
        let got = integrate(criterion(Criterion::Iae), h, t, |t| -(-t).exp(), |_| 0.0).tracking;
        assert!((got - (1.0 - x)).abs() < 1e-4);
    }

    #[test]
    fn effort_and_rate_of_a_sine_are_pi_per_wheel() {
        // u = sin t on both wheels over one period: ∫sin² = π and ∫cos² = π per wheel.
        let f = CostFunction {
            effort_weight: 2.0,
            rate_weight: 3.0,
            ..criterion(Criterion::Ise)
        };
        let b = integrate(f, 1e-4, 2.0 * std::f64::consts::PI, |_| 0.0, f64::sin);
        assert!(
            (b.effort - 2.0 * std::f64::consts::PI).abs() < 1e-6,
            "{}",
            b.effort
        );
        assert!(
            (b.input_rate - 2.0 * std::f64::consts::PI).abs() < 1e-3,
            "{}",
            b.input_rate
        );
        assert!((b.total - (2.0 * b.effort + 3.0 * b.input_rate)).abs() < 1e-12);
        assert!((b.max_abs_u - 1.0).abs() < 1e-8);
    }

    #[test]
    fn overshoot_and_settling_of_a_damped_oscillation() {
        // e(t) = e^(−ζt) cos t: the output first passes the setpoint at t = π/2 and peaks at
        // tan t = −ζ, t* = π − atan ζ, overshoot −e(t*) = e^(−ζ t*) cos(atan ζ).
        let zeta = 0.3_f64;
        let t_star = std::f64::consts::PI - zeta.atan();
        let overshoot = (-zeta * t_star).exp() * zeta.atan().cos();
        let f = criterion(Criterion::Ise);
        let b = integrate(f, 1e-4, 30.0, |t| (-zeta * t).exp() * t.cos(), |_| 0.0);
        assert!(
            (b.overshoot[0] - overshoot).abs() < 1e-7,
            "{:?} vs {overshoot}",
            b.overshoot
        );
        assert_eq!(b.overshoot[1], 0.0, "e_θ(0) = 0: no transient");
        // A pure decay e^(−t) settles into the 2 % band at t = ln 50 (within one step).
        let b = integrate(f, 1e-4, 10.0, |t| (-t).exp(), |_| 0.0);
        assert!(
            (b.settling_time[0] - 50f64.ln()).abs() <= 1e-4,
            "{:?}",
            b.settling_time
        );
        assert_eq!(b.overshoot[0], 0.0);
    }

    #[test]
    fn constraints_penalise_or_reject() {
        let limited = |handling| CostFunction {
            constraints: Constraints {
                max_abs_u: Some(0.5),
                max_settling_time: Some(2.0),
                handling,
                ..criterion(Criterion::Ise).constraints
            },
            ..criterion(Criterion::Ise)
        };
        // 5 s at h = 1 ms with the error e(t) and the input u(t) (u_r = u, u_l = −u).
        let run = |handling, e: fn(f64) -> f64, u: fn(f64) -> f64| {
            integrate(limited(handling), 1e-3, 5.0, e, u)
        };
        // u = 1 (twice the limit: relative violation 1); e = e^(−t) settles at ln 50 = 3.91 s
        // (relative violation 0.956).
        let b = run(ConstraintHandling::Penalty, |t| (-t).exp(), |_| 1.0);
        let relative = 1.0 + (b.settling_time[0] - 2.0) / 2.0;
        assert!((b.penalty - 100.0 * relative).abs() < 1e-9, "{b:?}");
        assert!((b.total - (b.tracking + b.penalty)).abs() < 1e-12);
        assert_eq!(b.violations.len(), 2, "{:?}", b.violations);
        let b = run(ConstraintHandling::Reject, |t| (-t).exp(), |_| 1.0);
        assert_eq!((b.total, b.penalty), (f64::INFINITY, 0.0));
        // Reject judges the peak input at once: the partial cost turns infinite.
        let mut acc = CostAccumulator::new(limited(ConstraintHandling::Reject), 1e-3);
        acc.sample(0.0, [0.1, 0.0], [0.4, 0.0]);
        assert!(acc.partial().is_finite());
        acc.sample(1e-3, [0.1, 0.0], [0.6, 0.0]);
        assert!(acc.rejected_early() && acc.partial() == f64::INFINITY);
        // Within every limit nothing is added.
        let b = run(ConstraintHandling::Penalty, |_| 0.0, |_| 0.1);
        assert_eq!((b.penalty, b.total), (0.0, 0.0));
    }

    #[test]
    fn the_partial_cost_never_decreases() {
        let f = CostFunction {
            criterion: Criterion::Itae,
            effort_weight: 0.1,
            rate_weight: 0.01,
            constraints: Constraints {
                max_abs_u: Some(0.8),
                ..criterion(Criterion::Ise).constraints
            },
        };
        let mut acc = CostAccumulator::new(f, 1e-3);
        let mut last = 0.0;
        for k in 0..5000 {
            let t = k as f64 * 1e-3;
            acc.sample(t, [(3.0 * t).sin(), (-t).exp()], [(7.0 * t).cos(), t.sin()]);
            assert!(acc.partial() >= last);
            last = acc.partial();
        }
    }

    #[test]
    fn bad_settings_are_named() {
        let mut f = criterion(Criterion::Iae);
        f.effort_weight = -1.0;
        assert!(f.validate().unwrap_err().contains("effort_weight"));
        let mut f = criterion(Criterion::Iae);
        f.constraints.max_overshoot = Some(0.0);
        assert!(f.validate().unwrap_err().contains("max_overshoot"));
        let mut f = criterion(Criterion::Iae);
        f.constraints.settling_band = 1.5;
        assert!(f.validate().unwrap_err().contains("settling_band"));
        assert!(criterion(Criterion::Ise).is_plain_ise());
        assert!(!criterion(Criterion::Itse).is_plain_ise());
    }
}
