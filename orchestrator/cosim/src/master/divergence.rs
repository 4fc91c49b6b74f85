//! When a diverging run crossed its limit: the master detects a divergence at a sample t_n,
//! but the quantity crossed its limit somewhere in (t_{n−1}, t_n]. Interpolating that
//! crossing gives a time that varies continuously with the gains, which the tuner turns into
//! a graded infeasibility (how early a run diverged).

use fopid_robot::plant::PlantOutputs;
use fopid_robot::scenario::DivergenceLimits;

/// The largest ratio of a checked plant output to its limit (|v|/max_speed, |ω|/max_rate,
/// max(|x|, |y|)/max_distance); +∞ when an output is not finite. The outputs pass
/// `check_outputs` exactly when this is ≤ 1.
pub(super) fn output_ratio(o: &PlantOutputs, l: &DivergenceLimits) -> f64 {
    if !o.is_finite() {
        return f64::INFINITY;
    }
    let d = o.x.abs().max(o.y.abs());
    (o.v.abs() / l.max_speed)
        .max(o.omega.abs() / l.max_rate)
        .max(d / l.max_distance)
}

/// The largest ratio |u|/max_control of the two loop outputs (+∞ when one is not finite).
pub(super) fn control_ratio(u_v: f64, u_phi: f64, l: &DivergenceLimits) -> f64 {
    if !(u_v.is_finite() && u_phi.is_finite()) {
        return f64::INFINITY;
    }
    u_v.abs().max(u_phi.abs()) / l.max_control
}

/// The time in [t − h, t] at which the ratio crossed 1, interpolating ln(ratio) linearly
/// between the previous sample (ratio `before` ≤ 1 at t − h) and this one (`after` > 1 at
/// t): a diverging loop grows geometrically, so its logarithm is close to linear over a
/// step. `before = None` (the first sample): t. A previous ratio of 0 puts the crossing at t
/// (the limit of the formula), an infinite or NaN ratio now at t − h.
pub(super) fn crossing_time(before: Option<f64>, after: f64, time: f64, h: f64) -> f64 {
    let Some(before) = before else {
        return time;
    };
    let fraction = if before <= 0.0 {
        1.0
    } else if !after.is_finite() {
        0.0
    } else {
        // ln(before) ≤ 0 < ln(after): the fraction of the step at which ln(ratio) = 0.
        let (a, b) = (before.ln(), after.ln());
        (-a / (b - a)).clamp(0.0, 1.0)
    };
    (time - h) + fraction * h
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_geometric_growth_crosses_where_its_logarithm_says() {
        // r(t) = 0.5·4^(t/h) from t − h to t: 0.5 before, 2 after, so ln r is linear and
        // crosses 0 at exactly half the step (0.5·4^(1/2) = 1).
        let t = crossing_time(Some(0.5), 2.0, 1.0, 0.001);
        assert!((t - 0.9995).abs() < 1e-15, "{t}");
        // r = 0.1 then 10: ln r from −ln 10 to ln 10, crossing at half the step too; r = 1
        // then 10: the crossing is the previous sample.
        assert!((crossing_time(Some(0.1), 10.0, 1.0, 0.001) - 0.9995).abs() < 1e-15);
        assert_eq!(crossing_time(Some(1.0), 10.0, 1.0, 0.5), 0.5);
        assert_eq!(crossing_time(None, 10.0, 0.0, 0.001), 0.0);
        assert_eq!(crossing_time(Some(0.0), 10.0, 1.0, 0.5), 1.0);
        assert_eq!(crossing_time(Some(0.5), f64::INFINITY, 1.0, 0.5), 0.5);
    }
}
