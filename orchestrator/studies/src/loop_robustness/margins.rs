//! Stability margins of the two loops on the paper's linear plant, from the fractional-order
//! frequency response, as FOMCON reports them for a FOPID loop.
//!
//! # Loops
//! The paper's plant (eq. 14) splits into two single-input loops through eq. 16–17: the sum
//! input u_v drives v (both wheels), the difference input u_φ drives φ. With the state-space
//! (A, B) of eq. 14 (or of eq. 14 with the motor: [`fopid_robot::plant::PaperRobot`]) the plant
//! responses are
//!
//! ```text
//! G_v(jω) = e_v (jωI − A)⁻¹ B [1, 1]ᵀ,   G_φ(jω) = e_φ (jωI − A)⁻¹ B [1, −1]ᵀ,
//! ```
//!
//! e_v, e_φ the rows of v and φ; without a motor G_v = 2b1/(s − a1), G_φ = 2b2/(s(s − a2)).
//! The controller is eq. 23, C(jω) = Kp + Ki (jω)^(−λ) + Kd (jω)^μ / (τ_f jω + 1), τ_f the
//! derivative filter (1 without one), in continuous time like FOMCON's margins: the
//! implementation (Grünwald–Letnikov, Oustaloup, sampling at Ts) is not part of it.
//!
//! # Margins
//! With the loop response L = C G on a logarithmic grid (200 points per decade over
//! [10⁻⁴, 10⁵] rad/s), each crossing refined by bisection in log ω:
//! - gain margin GM = 1/|L(jω_p)| at the phase crossovers ω_p (Im L = 0, Re L < 0): the smallest
//!   of those ≥ 1, the factor by which the loop gain may grow (∞ when the phase never reaches
//!   −180° where |L| < 1); a crossover where |L| > 1 (GM < 1, a negative dB margin) belongs to a
//!   conditionally stable loop and bounds how far the gain may *shrink*: the largest such is the
//!   lower gain margin (e.g. an integral order λ > 1 puts the phase below −180° at low
//!   frequency, where |L| is large);
//! - phase margin PM = 180° + arg L(jω_c) at the gain crossovers ω_c (|L| = 1), the smallest;
//!   undefined (None) when |L| never crosses 1;
//! - sensitivity peak Ms = max_ω |1/(1 + L(jω))|, refined by golden-section search around the
//!   grid's maximum.
use nalgebra::{Complex, DMatrix, SMatrix};
use serde::Serialize;

use fopid_fmu::core::Parameters;
use rapier_world::RobotParameters;

type C64 = Complex<f64>;

/// Lowest frequency of the search grid, rad/s.
pub const OMEGA_LOW: f64 = 1e-4;
/// Highest frequency of the search grid, rad/s.
pub const OMEGA_HIGH: f64 = 1e5;
/// Grid points per decade.
pub const POINTS_PER_DECADE: usize = 200;

/// Which loop of eq. 16–17.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Loop {
    /// u_v → v.
    Velocity,
    /// u_φ → φ.
    Azimuth,
}

/// The paper plant's linear model as a state space with its two loop directions (module docs).
#[derive(Debug, Clone)]
pub struct LinearPlant {
    a: SMatrix<f64, 5, 5>,
    b: SMatrix<f64, 5, 2>,
    /// States in use (3 without a motor inductance, 5 with).
    n: usize,
}

impl LinearPlant {
    /// The plant of eq. 14 for these parameters, with the motor of `[robot.motor]` if any
    /// (with L = 0 folded into k and c; with L > 0 the armature currents are states 4–5).
    pub fn new(p: &RobotParameters) -> Self {
        let mut a = SMatrix::<f64, 5, 5>::zeros();
        let mut b = SMatrix::<f64, 5, 2>::zeros();
        match &p.motor {
            Some(m) if m.inductance > 0.0 => {
                let (a5, b5) = fopid_robot::plant::state_space_with_currents(p, m);
                a.copy_from(&a5);
                b.copy_from(&b5);
                LinearPlant { a, b, n: 5 }
            }
            motor => {
                let q = motor.as_ref().map_or(*p, |m| m.driven(p));
                let (a3, b3) = fopid_robot::plant::state_space(&q);
                a.fixed_view_mut::<3, 3>(0, 0).copy_from(&a3);
                b.fixed_view_mut::<3, 2>(0, 0).copy_from(&b3);
                LinearPlant { a, b, n: 3 }
            }
        }
    }

    /// G(jω) of `which` loop (module docs).
    pub fn response(&self, which: Loop, omega: f64) -> C64 {
        let (row, dir) = which.output_and_direction();
        let n = self.n;
        let s = C64::new(0.0, omega);
        let mut m = nalgebra::DMatrix::<C64>::zeros(n, n);
        let mut rhs = nalgebra::DVector::<C64>::zeros(n);
        for i in 0..n {
            for j in 0..n {
                m[(i, j)] = C64::new(-self.a[(i, j)], 0.0);
            }
            m[(i, i)] += s;
            rhs[i] = C64::new(self.b[(i, 0)] * dir[0] + self.b[(i, 1)] * dir[1], 0.0);
        }
        let x = m.lu().solve(&rhs).unwrap_or_else(|| {
            // jω is an eigenvalue of A (the azimuth's integrator at ω = 0 only).
            nalgebra::DVector::from_element(n, C64::new(f64::INFINITY, 0.0))
        });
        x[row]
    }

    /// Number of states in use: 3 (eq. 14), or 5 with a motor's armature currents.
    pub fn states(&self) -> usize {
        self.n
    }

    /// The state space (A, B) of the states in use (n × n and n × 2).
    pub fn state_space(&self) -> (DMatrix<f64>, DMatrix<f64>) {
        let n = self.n;
        (
            DMatrix::from_fn(n, n, |i, j| self.a[(i, j)]),
            DMatrix::from_fn(n, 2, |i, j| self.b[(i, j)]),
        )
    }
}

impl Loop {
    /// The loop's output row e and input direction (eq. 16–17): v with [1, 1] (u_r = u_l = u_v),
    /// φ with [1, −1] (u_r = −u_l = u_φ).
    pub fn output_and_direction(self) -> (usize, [f64; 2]) {
        match self {
            Loop::Velocity => (0, [1.0, 1.0]),
            Loop::Azimuth => (1, [1.0, -1.0]),
        }
    }
}

/// C(jω) of eq. 23 with the derivative filter, continuous time (module docs).
pub fn controller_response(p: &Parameters, omega: f64) -> C64 {
    let s = C64::new(0.0, omega);
    let integral = s.powf(-p.lambda);
    let mut derivative = s.powf(p.mu);
    if p.derivative_filter > 0.0 {
        derivative /= C64::new(1.0, 0.0) + s * p.derivative_filter;
    }
    C64::new(p.kp, 0.0) + integral * p.ki + derivative * p.kd
}

/// The margins of one loop (module docs).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Margins {
    /// Which loop.
    #[serde(rename = "loop")]
    pub which: Loop,
    /// Gain and phase margins and their crossovers.
    #[serde(flatten)]
    pub crossings: Crossings,
    /// Sensitivity peak Ms = max |1/(1 + L)|.
    pub sensitivity_peak: f64,
    /// Frequency of the peak, rad/s.
    pub sensitivity_peak_frequency: f64,
}

/// The margins of `which` loop with controller `c` on `plant`.
pub fn margins(plant: &LinearPlant, which: Loop, c: &Parameters) -> Margins {
    let l = |w: f64| controller_response(c, w) * plant.response(which, w);
    let grid = log_grid(OMEGA_LOW, OMEGA_HIGH, POINTS_PER_DECADE);
    let values: Vec<C64> = grid.iter().map(|&w| l(w)).collect();
    let sensitivity = |w: f64| sensitivity_of(&l(w));
    let peak = refined_peak(&sensitivity, &grid, &values, sensitivity_of);
    Margins {
        which,
        crossings: crossings(&l, &grid, &values),
        sensitivity_peak: peak.value,
        sensitivity_peak_frequency: peak.frequency,
    }
}

/// `count` points, logarithmically spaced from `low` to `high` inclusive, with
/// `points_per_decade` per decade (rounded to whole points).
pub fn log_grid(low: f64, high: f64, points_per_decade: usize) -> Vec<f64> {
    let decades = (high / low).log10();
    let count = ((decades * points_per_decade as f64).round() as usize + 1).max(2);
    (0..count)
        .map(|i| low * 10f64.powf(decades * i as f64 / (count - 1) as f64))
        .collect()
}

/// |S| = |1/(1 + L)| of a loop value L.
pub(crate) fn sensitivity_of(l: &C64) -> f64 {
    1.0 / (C64::new(1.0, 0.0) + l).norm()
}

/// The crossings of a loop response on a grid (module docs): gain margins at the phase
/// crossovers, the phase margin at the gain crossovers.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Crossings {
    /// Gain margin, as a factor ≥ 1 by which the loop gain may grow (∞: no phase crossover
    /// with |L| < 1; serialised as null).
    pub gain_margin: f64,
    /// Gain margin, dB.
    pub gain_margin_db: f64,
    /// Phase crossover ω_p of the gain margin, rad/s (None with GM = ∞).
    pub phase_crossover: Option<f64>,
    /// Lower gain margin, a factor < 1 to which the loop gain may shrink, for a conditionally
    /// stable loop (a phase crossover with |L| > 1); None without one.
    pub lower_gain_margin: Option<f64>,
    /// Phase crossover of the lower gain margin, rad/s.
    pub lower_phase_crossover: Option<f64>,
    /// Phase margin, degrees (None: |L| never crosses 1).
    pub phase_margin_deg: Option<f64>,
    /// Gain crossover ω_c of the phase margin, rad/s.
    pub gain_crossover: Option<f64>,
}

impl Crossings {
    /// A phase crossover at ω with |L| = `magnitude` (Re L < 0): the gain margin 1/|L| ≥ 1 if
    /// it is the smallest so far, else the lower gain margin if it is the largest below 1.
    pub fn phase_crossing(&mut self, w: f64, magnitude: f64) {
        let gm = 1.0 / magnitude;
        if gm >= 1.0 && gm < self.gain_margin {
            self.gain_margin = gm;
            self.gain_margin_db = 20.0 * gm.log10();
            self.phase_crossover = Some(w);
        } else if gm < 1.0 && self.lower_gain_margin.is_none_or(|best| gm > best) {
            self.lower_gain_margin = Some(gm);
            self.lower_phase_crossover = Some(w);
        }
    }
}

/// Refine a sign change of f between `lo` and `hi` by bisection in log ω.
pub(crate) fn refine(f: &dyn Fn(f64) -> f64, lo: f64, hi: f64) -> f64 {
    let (mut lo, mut hi) = (lo.ln(), hi.ln());
    let f_lo = f(lo.exp());
    for _ in 0..80 {
        let mid = 0.5 * (lo + hi);
        if (f(mid.exp()) > 0.0) == (f_lo > 0.0) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    (0.5 * (lo + hi)).exp()
}

/// The crossings of `l` between the points of `grid` (`values` = l on the grid), each refined
/// by bisection in log ω.
pub(crate) fn crossings(l: &dyn Fn(f64) -> C64, grid: &[f64], values: &[C64]) -> Crossings {
    let mut x = Crossings {
        gain_margin: f64::INFINITY,
        gain_margin_db: f64::INFINITY,
        phase_crossover: None,
        lower_gain_margin: None,
        lower_phase_crossover: None,
        phase_margin_deg: None,
        gain_crossover: None,
    };
    for k in 0..grid.len() - 1 {
        let (v0, v1) = (values[k], values[k + 1]);
        if v0.im.signum() != v1.im.signum() && (v0.re < 0.0 || v1.re < 0.0) {
            let w = refine(&|w| l(w).im, grid[k], grid[k + 1]);
            let lw = l(w);
            if lw.re < 0.0 {
                x.phase_crossing(w, lw.norm());
            }
        }
        if (v0.norm() - 1.0).signum() != (v1.norm() - 1.0).signum() {
            let w = refine(&|w| l(w).norm() - 1.0, grid[k], grid[k + 1]);
            let pm = 180.0 + l(w).arg().to_degrees();
            let pm = if pm > 180.0 { pm - 360.0 } else { pm };
            if x.phase_margin_deg.is_none_or(|best| pm < best) {
                x.phase_margin_deg = Some(pm);
                x.gain_crossover = Some(w);
            }
        }
    }
    x
}

/// A peak of a function of ω and where it is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Peak {
    pub value: f64,
    pub frequency: f64,
    /// Index of the grid maximum.
    pub index: usize,
}

/// The maximum of `f` (`on_grid` = f from the grid's loop values), refined by golden-section
/// search in log ω between the neighbours of the grid maximum.
pub(crate) fn refined_peak(
    f: &dyn Fn(f64) -> f64,
    grid: &[f64],
    values: &[C64],
    on_grid: impl Fn(&C64) -> f64,
) -> Peak {
    let count = grid.len();
    let (mut k_max, mut s_max) = (0, 0.0);
    for (k, v) in values.iter().enumerate() {
        let s = on_grid(v);
        if s > s_max {
            (k_max, s_max) = (k, s);
        }
    }
    let (mut a, mut b) = (
        grid[k_max.saturating_sub(1)].ln(),
        grid[(k_max + 1).min(count - 1)].ln(),
    );
    let phi = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..100 {
        let (x1, x2) = (b - phi * (b - a), a + phi * (b - a));
        if f(x1.exp()) > f(x2.exp()) {
            b = x2;
        } else {
            a = x1;
        }
    }
    let w_peak = (0.5 * (a + b)).exp();
    let (value, frequency) = if f(w_peak) >= s_max {
        (f(w_peak), w_peak)
    } else {
        (s_max, grid[k_max])
    };
    Peak {
        value,
        frequency,
        index: k_max,
    }
}

/// Both loops' margins for a robot and its two controllers.
pub fn loop_margins(
    robot: &RobotParameters,
    velocity: &Parameters,
    azimuth: &Parameters,
) -> [Margins; 2] {
    both_loops(robot, velocity, azimuth, margins)
}

/// `figures` of the velocity loop with `velocity` and of the azimuth loop with `azimuth`, on
/// the robot's linear plant.
pub(crate) fn both_loops<T>(
    robot: &RobotParameters,
    velocity: &Parameters,
    azimuth: &Parameters,
    figures: impl Fn(&LinearPlant, Loop, &Parameters) -> T,
) -> [T; 2] {
    let plant = LinearPlant::new(robot);
    [
        figures(&plant, Loop::Velocity, velocity),
        figures(&plant, Loop::Azimuth, azimuth),
    ]
}
