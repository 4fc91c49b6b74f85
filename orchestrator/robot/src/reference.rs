//! The paper's five references (§3, §7): what the two loops are asked to follow.
//!
//! Each step the master asks the [`Reference`] for the desired velocity v_d and azimuth θ_d
//! (eq. 18–19) at t_n, given the plant's outputs (path planning needs the robot's position).
//!
//! # Path tracking (open-loop references, §7A)
//! - **circular** (eq. 29): θ_d = 2π t / m, m = −60, v_d = 0.25 m/s. The paper writes
//!   2·3.14·t/m; we use π, because m is meant as the period of one revolution (|m| = 60 s is
//!   the simulated time and the paper's figure closes the circle). The difference is
//!   0.0016/3.14 = 0.05 %: 3.2 mrad after 60 s. A negative m turns clockwise; radius
//!   v_d·|m|/(2π) ≈ 2.39 m.
//! - **linear** (eq. 30): θ_d = π·f(t)/m with f(t) = 1 and m = 6, i.e. 30°. The paper's
//!   text also states θ_d = 45°, which contradicts the formula; we follow the equation
//!   (π/6) and keep m a parameter: m = 4 gives the text's 45°. v_d = 0.25 m/s.
//! - **sinusoidal** (eq. 31): θ_d = A sin(ω t) with A = 1 rad, ω = 1 rad/s, v_d = 1 m/s.
//!
//! For these the reference position (x_ref, y_ref) is the *ideal* robot that follows v_d and
//! θ_d exactly from the initial pose (ẋ = v_d cos θ_d, ẏ = v_d sin θ_d, eq. 5): closed form
//! for circular and linear, 5-point Gauss–Legendre per sample interval for sinusoidal
//! (spectrally accurate, as in the plant).
//!
//! # Path planning (§3B, §7B): waypoints
//! Each target by eq. 20 (distance d) and eq. 21 (bearing, computed with `atan2` so every
//! quadrant is right). The bearing is expressed next to the current heading,
//! θ_d = θ + wrap(atan2(Δy, Δx) − θ) with wrap to (−π, π], so θ_d never jumps by 2π and the
//! azimuth loop (with `wrap_error`) always turns the short way. A waypoint counts as passed
//! when d < `switch_radius`; the robot then heads for the next one. On the last segment the
//! speed follows a constant-deceleration profile v_d = v_cruise·min(1, √(d/slow_radius))
//! (v_d² = 2 a d: the target is reached in finite time, unlike a linear ramp), and when
//! d < `stop_radius` the reference latches "arrived": v_d = 0 and θ_d held, so the robot
//! stops there. The reference position is the current target waypoint.
use std::f64::consts::PI;

use serde::{Deserialize, Serialize};

pub use fopid_navigation::signals::{PlantOutputs, ReferenceSample, wrap_angle};

/// A reference as written in a scenario: one sub-table named by its kind,
/// `[reference.circular]`, `[reference.linear]`, `[reference.sinusoidal]` or
/// `[reference.waypoints]`, holding that kind's parameters. (An externally tagged enum: toml
/// then reports an unknown key with its own line, which an internally tagged `kind = ...`
/// cannot.)
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase", deny_unknown_fields)]
pub enum ReferenceSpec {
    /// eq. 29: θ_d = 2π t/m, constant v_d.
    Circular {
        /// Desired velocity v_d, m/s (paper: 0.25).
        v_d: f64,
        /// Slope m of eq. 29, s per revolution; negative = clockwise (paper: −60).
        m: f64,
    },
    /// eq. 30: θ_d = π/m constant, constant v_d.
    Linear {
        /// Desired velocity v_d, m/s (paper: 0.25).
        v_d: f64,
        /// Slope m of eq. 30: heading π/m (paper formula: 6 → 30°; m = 4 → the text's 45°).
        m: f64,
    },
    /// eq. 31: θ_d = amplitude · sin(angular_frequency · t), constant v_d.
    Sinusoidal {
        /// Desired velocity v_d, m/s (paper: 1).
        v_d: f64,
        /// Amplitude, rad (paper: 1).
        #[serde(default = "one")]
        amplitude: f64,
        /// Angular frequency, rad/s (paper: 1).
        #[serde(default = "one")]
        angular_frequency: f64,
    },
    /// Path planning through waypoints by eq. 20–21.
    Waypoints {
        /// The targets [x, y] in m, visited in order; the last one is where the robot stops.
        waypoints: Vec<[f64; 2]>,
        /// Speed on the way, m/s (default [`DEFAULT_CRUISE_SPEED`]).
        #[serde(default = "default_cruise_speed")]
        cruise_speed: f64,
        /// A waypoint (not the last) is passed when the robot is closer than this, m
        /// (default [`DEFAULT_SWITCH_RADIUS`]).
        #[serde(default = "default_switch_radius")]
        switch_radius: f64,
        /// Distance to the last waypoint below which the robot slows down, m (default
        /// [`DEFAULT_SLOW_RADIUS`]).
        #[serde(default = "default_slow_radius")]
        slow_radius: f64,
        /// Distance to the last waypoint below which the robot stops, m (default
        /// [`DEFAULT_STOP_RADIUS`]).
        #[serde(default = "default_stop_radius")]
        stop_radius: f64,
    },
}

/// A public default of a `[reference.waypoints]` key and the private function that its
/// field's `#[serde(default = "…")]` names.
macro_rules! waypoint_defaults {
    ($($(#[$doc:meta])* $name:ident = $value:expr, $function:ident;)*) => {$(
        $(#[$doc])*
        pub const $name: f64 = $value;
        fn $function() -> f64 {
            $name
        }
    )*};
}

waypoint_defaults! {
    /// `cruise_speed` of `[reference.waypoints]` when the table leaves it out, m/s: the speed
    /// every built-in waypoint scenario uses (and the paper's v_d of eq. 29–30). A run reaches
    /// its goal only if `duration` leaves time for the path at this speed (and at the speed the
    /// loop actually holds: with the P-only start gains, Kp = 1, the paper's robot cruises at
    /// 2b₁/(2b₁ − a₁) ≈ 38 % of it; docs/scenarios.md).
    DEFAULT_CRUISE_SPEED = 0.25, default_cruise_speed;
    /// `switch_radius` of `[reference.waypoints]` when the table leaves it out, m: the radius
    /// every built-in waypoint scenario uses.
    DEFAULT_SWITCH_RADIUS = 0.2, default_switch_radius;
    /// `slow_radius` of `[reference.waypoints]` when the table leaves it out, m: the built-ins'
    /// (v_cruise = 0.25 m/s then decelerates at v²/(2·slow_radius) = 0.0625 m/s²).
    DEFAULT_SLOW_RADIUS = 0.5, default_slow_radius;
    /// `stop_radius` of `[reference.waypoints]` when the table leaves it out, m: the built-ins'.
    DEFAULT_STOP_RADIUS = 0.01, default_stop_radius;
}

fn one() -> f64 {
    1.0
}

/// A reference parameter that cannot be used; the message names it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("reference parameter {name} = {value} is out of range: {expected}")]
pub struct ReferenceError {
    /// The parameter's key in the `[reference]` table.
    pub name: String,
    /// The rejected value, as text.
    pub value: String,
    /// What is accepted.
    pub expected: &'static str,
}

fn check(name: &str, value: f64, ok: bool, expected: &'static str) -> Result<(), ReferenceError> {
    if value.is_finite() && ok {
        Ok(())
    } else {
        Err(ReferenceError {
            name: name.to_string(),
            value: value.to_string(),
            expected,
        })
    }
}

impl ReferenceSpec {
    /// Check every parameter.
    pub fn validate(&self) -> Result<(), ReferenceError> {
        match self {
            ReferenceSpec::Circular { v_d, m } | ReferenceSpec::Linear { v_d, m } => {
                check("v_d", *v_d, true, "a finite speed in m/s")?;
                check("m", *m, *m != 0.0, "a finite non-zero number")
            }
            ReferenceSpec::Sinusoidal {
                v_d,
                amplitude,
                angular_frequency,
            } => {
                check("v_d", *v_d, true, "a finite speed in m/s")?;
                check("amplitude", *amplitude, true, "a finite angle in rad")?;
                check(
                    "angular_frequency",
                    *angular_frequency,
                    true,
                    "a finite rate in rad/s",
                )
            }
            ReferenceSpec::Waypoints {
                waypoints,
                cruise_speed,
                switch_radius,
                slow_radius,
                stop_radius,
            } => {
                if waypoints.is_empty() {
                    return Err(ReferenceError {
                        name: "waypoints".into(),
                        value: "[]".into(),
                        expected: "at least one [x, y] point",
                    });
                }
                for (i, p) in waypoints.iter().enumerate() {
                    for (c, v) in ["x", "y"].iter().zip(p) {
                        check(
                            &format!("waypoints[{i}].{c}"),
                            *v,
                            true,
                            "a finite position in m",
                        )?;
                    }
                }
                check(
                    "cruise_speed",
                    *cruise_speed,
                    *cruise_speed > 0.0,
                    "a speed > 0 m/s",
                )?;
                check(
                    "switch_radius",
                    *switch_radius,
                    *switch_radius > 0.0,
                    "a distance > 0 m",
                )?;
                check(
                    "slow_radius",
                    *slow_radius,
                    *slow_radius > 0.0,
                    "a distance > 0 m",
                )?;
                check(
                    "stop_radius",
                    *stop_radius,
                    *stop_radius > 0.0 && *stop_radius < *slow_radius,
                    "a distance > 0 m and below slow_radius",
                )
            }
        }
    }

    /// The reference's kind as written in TOML.
    pub fn kind(&self) -> &'static str {
        match self {
            ReferenceSpec::Circular { .. } => "circular",
            ReferenceSpec::Linear { .. } => "linear",
            ReferenceSpec::Sinusoidal { .. } => "sinusoidal",
            ReferenceSpec::Waypoints { .. } => "waypoints",
        }
    }
}

/// 5-point Gauss–Legendre nodes and weights on [−1, 1].
const GL: [(f64, f64); 5] = [
    (-0.906_179_845_938_664, 0.236_926_885_056_189_1),
    (-0.538_469_310_105_683_1, 0.478_628_670_499_366_5),
    (0.0, 0.568_888_888_888_888_9),
    (0.538_469_310_105_683_1, 0.478_628_670_499_366_5),
    (0.906_179_845_938_664, 0.236_926_885_056_189_1),
];

#[derive(Debug, Clone)]
enum State {
    /// Ideal pose for the sinusoidal reference, integrated up to `t`.
    Ideal { t: f64, x: f64, y: f64 },
    /// Waypoint follower: index of the current target; `arrived` holds θ_d.
    Waypoints {
        target: usize,
        arrived: Option<f64>,
        last_theta_d: f64,
    },
    /// Closed-form references need no state.
    None,
}

/// A reference in use: the spec plus what it remembers between samples (the waypoint index,
/// the ideal pose).
#[derive(Debug, Clone)]
pub struct Reference {
    spec: ReferenceSpec,
    x0: f64,
    y0: f64,
    state: State,
}

impl Reference {
    /// A reference starting at time 0 with the robot's initial position (x0, y0) and heading.
    pub fn new(spec: ReferenceSpec, start: &PlantOutputs) -> Result<Self, ReferenceError> {
        spec.validate()?;
        let state = match spec {
            ReferenceSpec::Sinusoidal { .. } => State::Ideal {
                t: 0.0,
                x: start.x,
                y: start.y,
            },
            ReferenceSpec::Waypoints { .. } => State::Waypoints {
                target: 0,
                arrived: None,
                last_theta_d: start.theta,
            },
            _ => State::None,
        };
        Ok(Reference {
            spec,
            x0: start.x,
            y0: start.y,
            state,
        })
    }

    /// The spec this reference follows.
    pub fn spec(&self) -> &ReferenceSpec {
        &self.spec
    }

    /// The reference at time `t` for a robot with outputs `out`. Times must not decrease
    /// between calls (the master samples t_n = n·h in order).
    pub fn sample(&mut self, t: f64, out: &PlantOutputs) -> ReferenceSample {
        match (&self.spec, &mut self.state) {
            (ReferenceSpec::Circular { v_d, m }, _) => {
                let w = 2.0 * PI / m;
                let theta_d = w * t;
                // ∫ v_d cos(wτ) dτ = v_d sin(wt)/w; ∫ v_d sin(wτ) dτ = v_d (1 − cos wt)/w.
                ReferenceSample {
                    v_d: *v_d,
                    theta_d,
                    x_ref: self.x0 + v_d * theta_d.sin() / w,
                    y_ref: self.y0 + v_d * (1.0 - theta_d.cos()) / w,
                }
            }
            (ReferenceSpec::Linear { v_d, m }, _) => {
                let theta_d = PI / m;
                ReferenceSample {
                    v_d: *v_d,
                    theta_d,
                    x_ref: self.x0 + v_d * t * theta_d.cos(),
                    y_ref: self.y0 + v_d * t * theta_d.sin(),
                }
            }
            (
                ReferenceSpec::Sinusoidal {
                    v_d,
                    amplitude,
                    angular_frequency,
                },
                State::Ideal { t: t_int, x, y },
            ) => {
                let heading = |s: f64| amplitude * (angular_frequency * s).sin();
                if t < *t_int {
                    (*t_int, *x, *y) = (0.0, self.x0, self.y0);
                }
                // Integrate the ideal pose over [t_int, t] in panels of at most 10 ms.
                let span = t - *t_int;
                if span > 0.0 {
                    let panels = (span / 0.01).ceil().max(1.0) as usize;
                    let hp = span / panels as f64;
                    for k in 0..panels {
                        let a = *t_int + k as f64 * hp;
                        for (xi, w) in GL {
                            let (s, c) = heading(a + 0.5 * hp * (1.0 + xi)).sin_cos();
                            *x += 0.5 * hp * w * v_d * c;
                            *y += 0.5 * hp * w * v_d * s;
                        }
                    }
                    *t_int = t;
                }
                ReferenceSample {
                    v_d: *v_d,
                    theta_d: heading(t),
                    x_ref: *x,
                    y_ref: *y,
                }
            }
            (
                ReferenceSpec::Waypoints {
                    waypoints,
                    cruise_speed,
                    switch_radius,
                    slow_radius,
                    stop_radius,
                },
                State::Waypoints {
                    target,
                    arrived,
                    last_theta_d,
                },
            ) => {
                let last = waypoints.len() - 1;
                if let Some(hold) = arrived {
                    let [x, y] = waypoints[last];
                    return ReferenceSample {
                        v_d: 0.0,
                        theta_d: *hold,
                        x_ref: x,
                        y_ref: y,
                    };
                }
                // eq. 20: distance to the target; pass waypoints within the switch radius.
                let (mut dx, mut dy);
                loop {
                    let [x, y] = waypoints[*target];
                    (dx, dy) = (x - out.x, y - out.y);
                    if *target < last && dx.hypot(dy) < *switch_radius {
                        *target += 1;
                    } else {
                        break;
                    }
                }
                let d = dx.hypot(dy);
                let [xt, yt] = waypoints[*target];
                if *target == last && d < *stop_radius {
                    *arrived = Some(*last_theta_d);
                    return ReferenceSample {
                        v_d: 0.0,
                        theta_d: *last_theta_d,
                        x_ref: xt,
                        y_ref: yt,
                    };
                }
                // eq. 21 with atan2, placed next to the current heading.
                let theta_d = out.theta + wrap_angle(dy.atan2(dx) - out.theta);
                let v_d = if *target == last {
                    cruise_speed * (d / slow_radius).sqrt().min(1.0)
                } else {
                    *cruise_speed
                };
                *last_theta_d = theta_d;
                ReferenceSample {
                    v_d,
                    theta_d,
                    x_ref: xt,
                    y_ref: yt,
                }
            }
            _ => unreachable!("the state is built from the spec in Reference::new"),
        }
    }

    /// The point the final position is judged against at the end time `t_end`: the ideal
    /// robot's position for tracking references, the last waypoint for path planning.
    pub fn final_target(&mut self, t_end: f64, out: &PlantOutputs) -> (f64, f64) {
        if let ReferenceSpec::Waypoints { waypoints, .. } = &self.spec {
            let [x, y] = waypoints[waypoints.len() - 1];
            return (x, y);
        }
        let s = self.sample(t_end, out);
        (s.x_ref, s.y_ref)
    }

    /// True once a waypoint reference has reached its last point and stopped.
    pub fn arrived(&self) -> bool {
        matches!(
            self.state,
            State::Waypoints {
                arrived: Some(_),
                ..
            }
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(x: f64, y: f64, theta: f64) -> PlantOutputs {
        PlantOutputs {
            x,
            y,
            theta,
            ..PlantOutputs::default()
        }
    }

    #[test]
    fn circular_reference_is_a_circle_of_radius_v_over_omega() {
        let mut r = Reference::new(
            ReferenceSpec::Circular {
                v_d: 0.25,
                m: -60.0,
            },
            &at(1.0, 2.0, 0.0),
        )
        .unwrap();
        let w = 2.0 * PI / -60.0;
        let radius = 0.25 / w.abs();
        // Clockwise from heading 0 at (1, 2): the centre is to the right, at (1, 2 − R).
        for k in 0..=600 {
            let t = k as f64 * 0.1;
            let s = r.sample(t, &PlantOutputs::default());
            assert_eq!(s.theta_d, w * t);
            let d = (s.x_ref - 1.0).hypot(s.y_ref - (2.0 - radius));
            assert!((d - radius).abs() < 1e-12, "t = {t}: {d}");
        }
        // One revolution in |m| = 60 s.
        let s = r.sample(60.0, &PlantOutputs::default());
        assert!((s.theta_d + 2.0 * PI).abs() < 1e-15);
        assert!((s.x_ref - 1.0).hypot(s.y_ref - 2.0) < 1e-12);
    }

    #[test]
    fn linear_reference_uses_pi_over_m() {
        let mut r = Reference::new(
            ReferenceSpec::Linear { v_d: 0.25, m: 6.0 },
            &at(0.0, 0.0, 0.0),
        )
        .unwrap();
        let s = r.sample(40.0, &PlantOutputs::default());
        assert_eq!(s.theta_d, PI / 6.0);
        assert!((s.x_ref - 10.0 * (3f64.sqrt() / 2.0)).abs() < 1e-12);
        assert!((s.y_ref - 5.0).abs() < 1e-12);
    }

    /// Bessel J_n(1) by its power series Σ (−1)^m / (m! (m+n)!) (1/2)^{2m+n}.
    fn bessel_j1(n: u32) -> f64 {
        let mut sum = 0.0;
        for m in 0..30u32 {
            let mut term = 0.5f64.powi((2 * m + n) as i32);
            for i in 1..=m {
                term /= i as f64;
            }
            for i in 1..=(m + n) {
                term /= i as f64;
            }
            sum += if m % 2 == 0 { term } else { -term };
        }
        sum
    }

    #[test]
    fn sinusoidal_ideal_path_matches_the_bessel_series() {
        // cos(sin s) = J0(1) + 2 Σ J_2k(1) cos(2ks), sin(sin s) = 2 Σ J_{2k+1}(1) sin((2k+1)s):
        // x(t) = J0 t + 2 Σ J_2k sin(2kt)/(2k), y(t) = 2 Σ J_{2k+1} (1 − cos((2k+1)t))/(2k+1).
        let spec = ReferenceSpec::Sinusoidal {
            v_d: 1.0,
            amplitude: 1.0,
            angular_frequency: 1.0,
        };
        let mut r = Reference::new(spec, &at(0.0, 0.0, 0.0)).unwrap();
        let mut s = ReferenceSample::default();
        for n in 1..=30_000 {
            s = r.sample(n as f64 * 1e-3, &PlantOutputs::default());
        }
        let t: f64 = 30.0;
        let mut x = bessel_j1(0) * t;
        let mut y = 0.0;
        for k in 1..12u32 {
            let (e, o) = (2 * k, 2 * k - 1);
            x += 2.0 * bessel_j1(e) * (e as f64 * t).sin() / e as f64;
            y += 2.0 * bessel_j1(o) * (1.0 - (o as f64 * t).cos()) / o as f64;
        }
        assert!(
            (s.x_ref - x).abs() < 1e-10 && (s.y_ref - y).abs() < 1e-10,
            "{s:?} vs ({x}, {y})"
        );
        assert_eq!(s.theta_d, t.sin());
    }

    fn waypoints(points: Vec<[f64; 2]>) -> ReferenceSpec {
        ReferenceSpec::Waypoints {
            waypoints: points,
            cruise_speed: 0.25,
            switch_radius: 0.2,
            slow_radius: 0.5,
            stop_radius: 0.01,
        }
    }

    #[test]
    fn bearing_uses_atan2_next_to_the_current_heading() {
        let mut r = Reference::new(waypoints(vec![[-1.0, -1.0]]), &at(0.0, 0.0, 0.0)).unwrap();
        let s = r.sample(0.0, &at(0.0, 0.0, 0.0));
        assert!(
            (s.theta_d + 3.0 * PI / 4.0).abs() < 1e-15,
            "third quadrant: {s:?}"
        );
        // A robot that has turned three times: the target straight "up" is at 6π + π/2.
        let s = r.sample(0.0, &at(-1.0, -2.0, 6.0 * PI + 0.1));
        assert!((s.theta_d - (6.0 * PI + PI / 2.0)).abs() < 1e-12, "{s:?}");
    }

    #[test]
    fn waypoints_switch_slow_down_and_stop() {
        let mut r =
            Reference::new(waypoints(vec![[1.0, 0.0], [1.0, 1.0]]), &at(0.0, 0.0, 0.0)).unwrap();
        let s = r.sample(0.0, &at(0.0, 0.0, 0.0));
        assert_eq!((s.v_d, s.theta_d, s.x_ref, s.y_ref), (0.25, 0.0, 1.0, 0.0));
        // Within the switch radius of the first point: head for the second (eq. 21).
        let s = r.sample(1.0, &at(0.85, 0.0, 0.0));
        assert_eq!((s.x_ref, s.y_ref), (1.0, 1.0));
        assert!((s.theta_d - (1.0f64).atan2(0.15)).abs() < 1e-15);
        assert_eq!(s.v_d, 0.25, "d > slow_radius: cruise");
        // On the last segment within slow_radius: v_d = v_cruise √(d / slow_radius).
        let s = r.sample(2.0, &at(1.0, 0.8, PI / 2.0));
        assert!(
            (s.v_d - 0.25 * (0.2f64 / 0.5).sqrt()).abs() < 1e-15,
            "{s:?}"
        );
        assert!(!r.arrived());
        // Inside stop_radius: arrived, and it stays so (v_d = 0, heading held) even if the
        // robot is pushed away.
        let s = r.sample(3.0, &at(1.0, 0.995, PI / 2.0));
        assert_eq!(s.v_d, 0.0);
        assert!(r.arrived());
        let s2 = r.sample(4.0, &at(0.0, 0.0, 1.0));
        assert_eq!((s2.v_d, s2.theta_d), (0.0, s.theta_d));
    }

    #[test]
    fn bad_parameters_are_named() {
        let e = ReferenceSpec::Circular { v_d: 0.25, m: 0.0 }
            .validate()
            .unwrap_err();
        assert_eq!(e.name, "m");
        let e = waypoints(vec![]).validate().unwrap_err();
        assert_eq!(e.name, "waypoints");
        let e = waypoints(vec![[0.0, f64::NAN]]).validate().unwrap_err();
        assert_eq!(e.name, "waypoints[0].y");
    }
}
