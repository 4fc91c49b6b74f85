//! What a tuning will do, told before it starts: the cost it minimises, its budget and an
//! estimate of its run time from one timed evaluation ([`Plan`]). Nothing here changes the
//! tuning: the timed run is a separate simulation of the scenario's own gains.
use std::time::Instant;

use super::TuneSetup;
use fopid_robot::cost::{ConstraintHandling, CostFunction, Criterion};
use fopid_robot::gains::{ControlLoop, FopidGains, GAIN_LAYOUT};

/// The cost function in words: the criterion over both loops' errors (eq. 27–28 for the ISE)
/// and every weight and constraint that is set.
pub fn cost_description(cost: &CostFunction) -> String {
    let criterion = match cost.criterion {
        Criterion::Ise => "ISE = ∫(e_v² + e_θ²) dt (eq. 27–28)",
        Criterion::Iae => "IAE = ∫(|e_v| + |e_θ|) dt",
        Criterion::Itae => "ITAE = ∫t (|e_v| + |e_θ|) dt",
        Criterion::Itse => "ITSE = ∫t (e_v² + e_θ²) dt",
    };
    let mut parts = vec![criterion.to_string()];
    if cost.effort_weight > 0.0 {
        parts.push(format!("{}·∫(u_r² + u_l²) dt", cost.effort_weight));
    }
    if cost.rate_weight > 0.0 {
        parts.push(format!("{}·∫(u̇_r² + u̇_l²) dt", cost.rate_weight));
    }
    let mut text = format!(
        "{} (effort_weight = {}, rate_weight = {})",
        parts.join(" + "),
        cost.effort_weight,
        cost.rate_weight
    );
    let c = &cost.constraints;
    let mut limits = Vec::new();
    if let Some(u) = c.max_abs_u {
        limits.push(format!("max |u| ≤ {u}"));
    }
    if let Some(o) = c.max_overshoot {
        limits.push(format!("overshoot ≤ {o}"));
    }
    if let Some(t) = c.max_settling_time {
        limits.push(format!("settling time ≤ {t} s"));
    }
    if !limits.is_empty() {
        let handling = match c.handling {
            ConstraintHandling::Penalty => format!("penalty_weight = {}", c.penalty_weight),
            ConstraintHandling::Reject => "rejected".to_string(),
        };
        text += &format!(", constraints {} ({handling})", limits.join(", "));
    }
    text
}

/// A tuning's plan, for the lines a command prints before it starts.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// [`cost_description`] of the setup's cost.
    pub cost: String,
    /// Swarm size.
    pub particles: usize,
    /// PSO iterations.
    pub iterations: usize,
    /// particles × iterations.
    pub evaluations: u64,
    /// Worker threads the evaluations share.
    pub threads: usize,
    /// Wall time of one full closed-loop run of the scenario's own gains, s.
    pub one_evaluation_seconds: f64,
}

impl Plan {
    /// The plan of `setup` on `threads` workers, timing one full run of the scenario's own
    /// gains (with the tuning's method; an error of that run is returned as text).
    pub fn new(setup: &TuneSetup, threads: usize) -> Result<Plan, String> {
        let r = &setup.resolved;
        let gains = |l: ControlLoop| match l {
            ControlLoop::Velocity => FopidGains::of(&r.velocity),
            ControlLoop::Azimuth => FopidGains::of(&r.azimuth),
        };
        let x: Vec<f64> = GAIN_LAYOUT
            .iter()
            .map(|c| gains(c.control_loop).get(c.gain))
            .collect();
        let started = Instant::now();
        setup.objective().simulate(&x, None)?;
        let c = &setup.config;
        Ok(Plan {
            cost: cost_description(&setup.cost),
            particles: c.particles,
            iterations: c.iterations,
            evaluations: (c.particles * c.iterations) as u64,
            threads: threads.max(1),
            one_evaluation_seconds: started.elapsed().as_secs_f64(),
        })
    }

    /// Every evaluation run to the end, shared by the threads: an upper bound of the run time
    /// (exact pruning and diverging runs stop evaluations early), s.
    pub fn estimated_seconds(&self) -> f64 {
        self.evaluations as f64 * self.one_evaluation_seconds / self.threads as f64
    }
}

/// A duration for people: `42 s`, `3 min 20 s`, `1 h 05 min`.
pub fn human_duration(seconds: f64) -> String {
    if !seconds.is_finite() {
        return "unknown".into();
    }
    let s = seconds.max(0.0).round() as u64;
    match s {
        _ if seconds < 1.0 => format!("{:.2} s", seconds.max(0.0)),
        0..60 if seconds < 10.0 => format!("{seconds:.1} s"),
        0..60 => format!("{s} s"),
        60..3600 => format!("{} min {:02} s", s / 60, s % 60),
        _ => format!("{} h {:02} min", s / 3600, (s % 3600) / 60),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn durations_read_as_people_write_them() {
        assert_eq!(human_duration(0.04), "0.04 s");
        assert_eq!(human_duration(4.26), "4.3 s");
        assert_eq!(human_duration(42.4), "42 s");
        assert_eq!(human_duration(200.0), "3 min 20 s");
        assert_eq!(human_duration(3900.0), "1 h 05 min");
        assert_eq!(human_duration(f64::NAN), "unknown");
    }

    #[test]
    fn the_paper_cost_is_named_with_its_equation() {
        assert_eq!(
            cost_description(&CostFunction::default()),
            "ISE = ∫(e_v² + e_θ²) dt (eq. 27–28) (effort_weight = 0, rate_weight = 0)"
        );
    }
}
