//! The loops as they are really sampled: the controller's discrete operators on the
//! zero-order-hold plant, evaluated on the unit circle z = e^{jωTs}, 0 < ω ≤ π/Ts.
//!
//! # The sampled loop
//! The master (fopid_cosim::master) samples the plant outputs at t_k, the controller returns
//! u_k for them at once (direct feedthrough) and the plant integrates [t_k, t_k+1] with u_k held
//! (zero-order hold). With the plant of eq. 14 (or eq. 14 with the motor) split into the loops
//! of eq. 16–17 ([`LinearPlant`]: output row e, input direction d) this is
//!
//! ```text
//! G_zoh(z) = e (zI − Ad)⁻¹ Bd d,   Ad = e^{A Ts},   Bd = ∫₀^Ts e^{Aτ} dτ B,
//! ```
//!
//! Ad and Bd from one matrix exponential of the augmented [[A, B], [0, 0]]·Ts. The controller
//! of eq. 23 as the core implements it (fopid_fmu::core) with `method` 1 (full-memory GL) is
//!
//! ```text
//! C(z) = Kp + Ki ((1 − z⁻¹)/Ts)^(−λ) + Kd ((1 − z⁻¹)/Ts)^μ F(z),   F(z) = (1 − a)/(1 − a z⁻¹),
//! ```
//!
//! a = e^{−Ts/τ} with a derivative filter τ > 0, F = 1 without. On the unit circle
//! 1 − e^{−jθ} = 2 sin(θ/2) e^{j(π − θ)/2}, so the GL operator of order α has the exact phase
//! α(π/2 − θ/2). `method` 4 (fast GL) is the same operator within its `fast_tolerance`
//! (docs/fast-gl.md) and is evaluated as full-memory GL. Methods 2 and 3 (Oustaloup, refined
//! Oustaloup, Tustin-discretised) and short-memory GL use the core's own discrete responses
//! of the coefficients in use ([`fopid_fmu::core::Controller::integral_response`]). Saturation
//! and anti-windup are not part of a linear analysis. L(z) = C(z) G_zoh(z), S = 1/(1 + L),
//! T = L/(1 + L). The controller's Ts is taken as the master's step.
//!
//! # Stability (Nyquist on |z| ≥ 1)
//! With P open-loop poles outside the unit circle (eigenvalues λ of A with Re λ > 0: e^{λTs}
//! outside), ν the order of L's singularity at z = 1 (the plant's integrators plus λ when
//! Ki ≠ 0, fewer when the controller vanishes there; 0 when L is finite at 1), and Δ the
//! continuous change of arg(1 + L(e^{jθ})) as θ goes from θ₀ → 0⁺ to π, the argument principle
//! on the exterior of the unit circle (indented around z = 1, L analytic for |z| > 1, the GL
//! series converging there) with conjugate symmetry gives the closed-loop roots outside the unit
//! circle as
//!
//! ```text
//! Z = P + ν/2 − Δ/π.
//! ```
//!
//! Check on L = K/(z − 1): Re L = −K/2 on the whole circle, so for K < 2 arg(1 + L) rises from
//! −π/2 to 0 (Δ = π/2, Z = 0) and for K > 2 falls from −π/2 to −π (Δ = −π/2, Z = 1): stable iff
//! 0 < K < 2, as the root 1 − K says. Δ is unwrapped on a logarithmic grid subdivided wherever
//! the phase moves more than [`MAX_PHASE_STEP`] between neighbours; a Z farther than 0.05 from
//! an integer (a closed-loop root on the circle, or θ₀ not yet in the asymptote) first lowers
//! θ₀, then is reported as a warning.
//!
//! # Margins
//! As in [`super::margins`] (the gain margins at the phase crossovers, the phase margin at the
//! gain crossovers, the peaks refined by golden-section search), on ω ∈ [ω_low, π/Ts]; at
//! ω = π/Ts (z = −1) L is real, so it is a phase crossover whenever L(−1) < 0. Also the peak
//! Mt = max |T|, and the phase slope dφ/d ln ω at the gain crossover: FOMCON's flat-phase
//! (iso-damping) condition dφ/dω = 0 there, robustness of the overshoot to gain changes.
//! A peak at the grid's low edge widens the grid down to [`OMEGA_LOWEST`]; still at the edge,
//! it is the limit for ω → 0 and says so.
/// The complex numbers of the responses (nalgebra's).
pub use nalgebra::Complex;
use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use fopid_fmu::core::{Controller, Method, Parameters};

use super::margins::{
    Crossings, LinearPlant, Loop, Margins, OMEGA_HIGH, OMEGA_LOW, POINTS_PER_DECADE, both_loops,
    crossings, log_grid, refined_peak, sensitivity_of,
};

type C64 = Complex<f64>;

/// Largest phase change of 1 + L between neighbouring points of the unwrapping grid, rad.
pub const MAX_PHASE_STEP: f64 = 0.2;
/// Lowest frequency the sampled grid is widened to, rad/s.
pub const OMEGA_LOWEST: f64 = 1e-8;
/// Step in ln ω of the central difference of the phase slope.
const SLOPE_STEP: f64 = 1e-4;
/// How far from an integer the encirclement count may be before it is flagged.
const INTEGER_TOLERANCE: f64 = 0.05;

/// The zero-order-hold plant Ad, Bd of [`LinearPlant`] at sample period Ts (module docs).
#[derive(Debug, Clone)]
pub struct ZohPlant {
    a: DMatrix<f64>,
    b: DMatrix<f64>,
    ad: DMatrix<f64>,
    bd: DMatrix<f64>,
    ts: f64,
}

impl ZohPlant {
    /// Ad = e^{A Ts}, Bd = ∫₀^Ts e^{Aτ} dτ B from the exponential of [[A, B], [0, 0]]·Ts.
    pub fn new(plant: &LinearPlant, ts: f64) -> Self {
        let (a, b) = plant.state_space();
        let n = a.nrows();
        let mut m = DMatrix::<f64>::zeros(n + 2, n + 2);
        m.view_mut((0, 0), (n, n)).copy_from(&(&a * ts));
        m.view_mut((0, n), (n, 2)).copy_from(&(&b * ts));
        let e = m.exp();
        ZohPlant {
            ad: e.view((0, 0), (n, n)).into_owned(),
            bd: e.view((0, n), (n, 2)).into_owned(),
            a,
            b,
            ts,
        }
    }

    /// The poles of `which` loop's transfer function outside the unit circle (eigenvalues λ of
    /// A with Re λ > 0) and at z = 1 (λ = 0, integrators): the modes both controllable from the
    /// loop's input direction and observable in its output (Popov–Belevitch–Hautus: λI − A
    /// keeps full rank with the input column appended, and with the output row appended).
    pub fn loop_poles(&self, which: Loop) -> (usize, usize) {
        let (row, dir) = which.output_and_direction();
        let n = self.a.nrows();
        let scale = self.a.iter().fold(0.0_f64, |s, x| s.max(x.abs())).max(1.0);
        let column = self.b.column(0) * dir[0] + self.b.column(1) * dir[1];
        let full_rank = |m: DMatrix<C64>| {
            let sv = m.singular_values();
            let max = sv.max();
            sv.iter().filter(|&&x| x > 1e-9 * max).count() == n
        };
        let in_loop = |lambda: C64| {
            let shifted = DMatrix::<C64>::from_fn(n, n, |i, j| {
                let d = if i == j { lambda } else { C64::new(0.0, 0.0) };
                d - self.a[(i, j)]
            });
            let controllable = DMatrix::<C64>::from_fn(n, n + 1, |i, j| {
                if j < n {
                    shifted[(i, j)]
                } else {
                    C64::new(column[i], 0.0)
                }
            });
            let observable = DMatrix::<C64>::from_fn(n + 1, n, |i, j| {
                if i < n {
                    shifted[(i, j)]
                } else {
                    C64::new(if j == row { 1.0 } else { 0.0 }, 0.0)
                }
            });
            full_rank(controllable) && full_rank(observable)
        };
        let eigen = self.a.complex_eigenvalues();
        let unstable = eigen
            .iter()
            .filter(|l| l.re > 1e-9 * scale && in_loop(**l))
            .count();
        let integrators = eigen
            .iter()
            .filter(|l| l.norm() <= 1e-9 * scale && in_loop(C64::new(0.0, 0.0)))
            .count();
        (unstable, integrators)
    }

    /// Sample period Ts, s.
    pub fn ts(&self) -> f64 {
        self.ts
    }

    /// G_zoh(e^{jωTs}) of `which` loop (module docs).
    pub fn response(&self, which: Loop, omega: f64) -> C64 {
        let (row, dir) = which.output_and_direction();
        let n = self.ad.nrows();
        let z = C64::from_polar(1.0, omega * self.ts);
        let m = DMatrix::<C64>::from_fn(n, n, |i, j| {
            let d = if i == j { z } else { C64::new(0.0, 0.0) };
            d - self.ad[(i, j)]
        });
        let rhs = DVector::<C64>::from_fn(n, |i, _| {
            C64::new(self.bd[(i, 0)] * dir[0] + self.bd[(i, 1)] * dir[1], 0.0)
        });
        match m.lu().solve(&rhs) {
            Some(x) => x[row],
            // z is an eigenvalue of Ad: the integrator's pole at z = 1 (ω = 0) only.
            None => C64::new(f64::INFINITY, 0.0),
        }
    }
}

/// ((1 − e^{−jθ})/Ts)^α, the full-memory GL operator of order α on the unit circle (module
/// docs): magnitude (2 sin(θ/2)/Ts)^α, phase α(π − θ)/2.
pub fn gl_operator(alpha: f64, theta: f64, ts: f64) -> C64 {
    let magnitude = (2.0 * (0.5 * theta).sin() / ts).powf(alpha);
    C64::from_polar(magnitude, alpha * 0.5 * (std::f64::consts::PI - theta))
}

/// How the controller's discrete response is computed.
#[derive(Debug, Clone)]
enum Operators {
    /// Full-memory GL (methods 1 and 4) in closed form.
    Gl,
    /// The core's own discrete operators (Oustaloup, short-memory GL).
    Core(Box<Controller>),
}

/// C(e^{jωTs}) of one loop's controller as the core implements it (module docs).
#[derive(Debug, Clone)]
pub struct SampledController {
    params: Parameters,
    operators: Operators,
    /// Why the response is an approximation of the implementation, if it is.
    note: Option<String>,
}

impl SampledController {
    /// The discrete response of controller `c` (module docs for which method gives which form).
    pub fn new(c: &Parameters) -> Self {
        let exact_gl = match c.method {
            Method::GrunwaldLetnikov => c.memory_length == 0,
            Method::FastGrunwaldLetnikov => true,
            Method::Oustaloup | Method::RefinedOustaloup => false,
        };
        let (operators, note) = if exact_gl {
            let note = (c.method == Method::FastGrunwaldLetnikov).then(|| {
                format!(
                    "fast GL taken as full-memory GL (weights within {:e})",
                    c.fast_tolerance
                )
            });
            (Operators::Gl, note)
        } else {
            match Controller::new(c.clone()) {
                Ok(core) => (Operators::Core(Box::new(core)), None),
                Err(e) => (
                    Operators::Gl,
                    Some(format!(
                        "the controller's parameters are invalid ({e}): full-memory GL used"
                    )),
                ),
            }
        };
        SampledController {
            params: c.clone(),
            operators,
            note,
        }
    }

    /// C(e^{jωTs}).
    pub fn response(&self, omega: f64) -> C64 {
        let p = &self.params;
        let theta = omega * p.ts;
        let (integral, derivative) = match &self.operators {
            Operators::Gl => (
                gl_operator(-p.lambda, theta, p.ts),
                gl_operator(p.mu, theta, p.ts),
            ),
            Operators::Core(core) => (
                core.integral_response(omega),
                core.derivative_response(omega),
            ),
        };
        let filter = if p.derivative_filter > 0.0 {
            let a = (-p.ts / p.derivative_filter).exp();
            C64::new(1.0 - a, 0.0) / (C64::new(1.0, 0.0) - C64::from_polar(a, -theta))
        } else {
            C64::new(1.0, 0.0)
        };
        C64::new(p.kp, 0.0) + integral * p.ki + derivative * filter * p.kd
    }

    /// Order of the controller's singularity at z = 1: λ (GL) or ceil(λ) (the other forms'
    /// exact integrators) with Ki ≠ 0, 0 with Kp ≠ 0, −μ (a zero) with only Kd.
    fn order_at_one(&self) -> f64 {
        let p = &self.params;
        if p.ki != 0.0 {
            match self.operators {
                Operators::Gl => p.lambda,
                Operators::Core(_) => p.lambda.ceil(),
            }
        } else if p.kp != 0.0 {
            0.0
        } else if p.kd != 0.0 {
            -p.mu
        } else {
            f64::NEG_INFINITY
        }
    }
}

/// One sampled loop L(z) = C(z) G_zoh(z) (module docs).
#[derive(Debug, Clone)]
pub struct SampledLoop {
    plant: ZohPlant,
    which: Loop,
    controller: SampledController,
    /// P and the plant's integrators of this loop ([`ZohPlant::loop_poles`]).
    poles: (usize, usize),
}

impl SampledLoop {
    /// `which` loop of `plant` with controller `c`, sampled at the controller's Ts.
    pub fn new(plant: &LinearPlant, which: Loop, c: &Parameters) -> Self {
        let plant = ZohPlant::new(plant, c.ts);
        SampledLoop {
            poles: plant.loop_poles(which),
            plant,
            which,
            controller: SampledController::new(c),
        }
    }

    /// L(e^{jωTs}).
    pub fn response(&self, omega: f64) -> C64 {
        self.controller.response(omega) * self.plant.response(self.which, omega)
    }

    /// S = 1/(1 + L) at ω.
    pub fn sensitivity(&self, omega: f64) -> C64 {
        (C64::new(1.0, 0.0) + self.response(omega)).inv()
    }

    /// T = L/(1 + L) at ω.
    pub fn complementary_sensitivity(&self, omega: f64) -> C64 {
        let l = self.response(omega);
        l / (C64::new(1.0, 0.0) + l)
    }

    /// The Nyquist limit π/Ts, rad/s.
    pub fn nyquist_frequency(&self) -> f64 {
        std::f64::consts::PI / self.plant.ts
    }

    /// ν of the module docs: the order of L's singularity at z = 1, 0 when L is finite there.
    pub fn singularity_order(&self) -> f64 {
        (self.poles.1 as f64 + self.controller.order_at_one()).max(0.0)
    }

    /// P of the module docs: open-loop poles outside the unit circle.
    pub fn unstable_open_loop_poles(&self) -> usize {
        self.poles.0
    }

    /// Z = P + ν/2 − Δ/π unrounded, with arg(1 + L) unwrapped from `omega_low` to π/Ts.
    pub fn encirclement_count(&self, omega_low: f64) -> f64 {
        let f = |w: f64| C64::new(1.0, 0.0) + self.response(w);
        let grid = frequency_grid(omega_low, self.nyquist_frequency(), POINTS_PER_DECADE);
        let mut delta = 0.0;
        let mut previous = f(grid[0]);
        for pair in grid.windows(2) {
            delta += unwrapped_change(&f, pair[0], pair[1], previous, 0);
            previous = f(pair[1]);
        }
        self.poles.0 as f64 + 0.5 * self.singularity_order() - delta / std::f64::consts::PI
    }
}

/// The change of arg f from `lo` to `hi` (f(lo) = `f_lo`), bisecting in log ω wherever it is
/// above [`MAX_PHASE_STEP`] (to depth 40).
fn unwrapped_change(f: &dyn Fn(f64) -> C64, lo: f64, hi: f64, f_lo: C64, depth: u32) -> f64 {
    let f_hi = f(hi);
    let step = (f_hi / f_lo).arg();
    if step.abs() <= MAX_PHASE_STEP || depth >= 40 {
        return step;
    }
    let mid = (lo * hi).sqrt();
    let f_mid = f(mid);
    unwrapped_change(f, lo, mid, f_lo, depth + 1) + unwrapped_change(f, mid, hi, f_mid, depth + 1)
}

/// L(e^{jωTs}) of `which` loop with controller `c` on the zero-order-hold `plant` sampled at
/// the controller's Ts (module docs). Builds the loop on every call: for many frequencies,
/// build a [`SampledLoop`] once.
pub fn sampled_loop_response(plant: &LinearPlant, which: Loop, c: &Parameters, omega: f64) -> C64 {
    SampledLoop::new(plant, which, c).response(omega)
}

/// Frequencies from `omega_low` to `omega_high` inclusive, logarithmically spaced with
/// `points_per_decade` per decade; for a sampled loop `omega_high` = π/Ts (e.g.
/// [`SampledLoop::nyquist_frequency`]).
pub fn frequency_grid(omega_low: f64, omega_high: f64, points_per_decade: usize) -> Vec<f64> {
    log_grid(omega_low, omega_high, points_per_decade)
}

/// The robustness figures of one sampled loop (module docs).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SampledMargins {
    /// Which loop.
    #[serde(rename = "loop")]
    pub which: Loop,
    /// The sampled closed loop is stable: Z = 0.
    pub stable: bool,
    /// Closed-loop roots outside the unit circle, Z (rounded).
    pub unstable_roots: i64,
    /// Z before rounding (an integer up to the unwrapping's accuracy).
    pub encirclement_count: f64,
    /// Gain and phase margins and their crossovers (a phase crossover at π/Ts included).
    #[serde(flatten)]
    pub crossings: Crossings,
    /// Phase slope dφ/d ln ω at ω_c, rad (0: flat phase, iso-damping).
    pub phase_slope: Option<f64>,
    /// Ms = max |S|.
    pub sensitivity_peak: f64,
    /// Frequency of Ms, rad/s.
    pub sensitivity_peak_frequency: f64,
    /// Mt = max |T|.
    pub complementary_peak: f64,
    /// Frequency of Mt, rad/s.
    pub complementary_peak_frequency: f64,
    /// The Nyquist limit π/Ts, rad/s.
    pub nyquist_frequency: f64,
    /// Lowest frequency of the grid used, rad/s.
    pub omega_low: f64,
    /// Why the response approximates the implementation, if it does.
    pub approximation: Option<String>,
    /// Findings to read the figures with (an edge peak, a non-integer count, continuous
    /// figures beyond the Nyquist limit).
    pub warnings: Vec<String>,
}

impl SampledMargins {
    /// Add the warnings about the continuous-time figures of the same loop: a gain or phase
    /// crossover above π/Ts, a peak at the edge of the continuous grid.
    pub fn warn_about_continuous(&mut self, ct: &Margins) {
        let nyquist = self.nyquist_frequency;
        for (what, w) in [
            ("gain crossover", ct.crossings.gain_crossover),
            ("phase crossover", ct.crossings.phase_crossover),
        ] {
            if let Some(w) = w.filter(|&w| w > nyquist) {
                self.warnings.push(format!(
                    "the continuous-time {what} {w:.4e} rad/s is above the Nyquist limit \
                     π/Ts = {nyquist:.4e} rad/s: the continuous margins do not describe the \
                     sampled loop"
                ));
            }
        }
        let w = ct.sensitivity_peak_frequency;
        if w <= OMEGA_LOW * (1.0 + 1e-9) || w >= OMEGA_HIGH * (1.0 - 1e-9) {
            self.warnings.push(format!(
                "the continuous-time Ms is at the edge of its grid ({w:.4e} rad/s): a limit, not \
                 a peak"
            ));
        }
    }
}

/// The sampled margins of `which` loop with controller `c` on `plant` (module docs).
pub fn sampled_margins(plant: &LinearPlant, which: Loop, c: &Parameters) -> SampledMargins {
    let sampled = SampledLoop::new(plant, which, c);
    let nyquist = sampled.nyquist_frequency();
    let mut warnings = Vec::new();

    // Stability: lower θ₀ until Z is near an integer.
    let mut z = f64::NAN;
    let mut low = OMEGA_LOW.min(0.1 * nyquist);
    for attempt in 0.. {
        z = sampled.encirclement_count(low);
        if (z - z.round()).abs() <= INTEGER_TOLERANCE || low / 100.0 < OMEGA_LOWEST || attempt > 3 {
            break;
        }
        low /= 100.0;
    }
    if (z - z.round()).abs() > INTEGER_TOLERANCE {
        warnings.push(format!(
            "the encirclement count Z = {z:.3} is not near an integer: a closed-loop root on or \
             near the unit circle"
        ));
    }
    let unstable_roots = z.round() as i64;

    let l = |w: f64| sampled.response(w);
    let sensitivity = |w: f64| sampled.sensitivity(w).norm();
    let complementary = |w: f64| sampled.complementary_sensitivity(w).norm();
    // Margins and peaks, widening the grid toward ω → 0 while a peak sits at its low edge.
    let mut low = OMEGA_LOW.min(0.1 * nyquist);
    let (grid, values, ms, mt) = loop {
        let grid = frequency_grid(low, nyquist, POINTS_PER_DECADE);
        let values: Vec<C64> = grid.iter().map(|&w| l(w)).collect();
        let ms = refined_peak(&sensitivity, &grid, &values, sensitivity_of);
        let mt = refined_peak(&complementary, &grid, &values, |v| {
            (v / (C64::new(1.0, 0.0) + v)).norm()
        });
        let at_edge = ms.index == 0 || mt.index == 0;
        if !at_edge || low / 100.0 < OMEGA_LOWEST {
            for (name, peak) in [("Ms", &ms), ("Mt", &mt)] {
                if peak.index == 0 {
                    warnings.push(format!(
                        "{name} is the limit for ω → 0 (largest at the grid's low edge \
                         {low:.1e} rad/s)"
                    ));
                }
            }
            break (grid, values, ms, mt);
        }
        low /= 100.0;
    };
    let mut x = crossings(&l, &grid, &values);
    // At z = −1 L is real: a phase crossover when it is negative.
    let at_nyquist = l(nyquist);
    if at_nyquist.re < 0.0 {
        x.phase_crossing(nyquist, at_nyquist.norm());
    }
    let phase_slope = x.gain_crossover.map(|w| phase_slope(&l, w, nyquist));
    SampledMargins {
        which,
        stable: unstable_roots == 0,
        unstable_roots,
        encirclement_count: z,
        crossings: x,
        phase_slope,
        sensitivity_peak: ms.value,
        sensitivity_peak_frequency: ms.frequency,
        complementary_peak: mt.value,
        complementary_peak_frequency: mt.frequency,
        nyquist_frequency: nyquist,
        omega_low: grid[0],
        approximation: sampled.controller.note.clone(),
        warnings,
    }
}

/// dφ/d ln ω of `l` at ω: a central difference of arg l in ln ω (one-sided at the Nyquist
/// limit), from the phase of the ratio so that no wrap enters.
pub fn phase_slope(l: &dyn Fn(f64) -> C64, omega: f64, omega_max: f64) -> f64 {
    let up = (omega * SLOPE_STEP.exp()).min(omega_max);
    let down = omega * (-SLOPE_STEP).exp();
    (l(up) / l(down)).arg() / (up.ln() - down.ln())
}

/// Both loops' sampled margins for a robot and its two controllers.
pub fn loop_sampled_margins(
    robot: &rapier_world::RobotParameters,
    velocity: &Parameters,
    azimuth: &Parameters,
) -> [SampledMargins; 2] {
    both_loops(robot, velocity, azimuth, sampled_margins)
}
