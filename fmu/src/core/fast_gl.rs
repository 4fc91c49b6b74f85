//! Fast full-memory Grünwald–Letnikov operator by kernel compression (FMU `method` = 4).
//!
//! Full-memory GL, y_k = T^-α Σ_{j=0..k} w_j x_{k−j}, costs O(k) per sample. Here the newest
//! [`FAST_WINDOW`] weights are applied exactly and the history part j ≥ W is replaced by a sum
//! of K decaying geometric sequences, w_j ≈ Σ_i c_i ρ_i^j, each carried by one recursive state
//! s_i(k) = ρ_i s_i(k−1) + x_{k−W}: O(W + K) per sample whatever k is. The full derivation and
//! the measured K and error are in `docs/fast-gl.md`; in short:
//!
//! 1. **Only kernels of order γ ∈ (−1, 0) are compressed.** For those the weights
//!    w_j(γ) = Γ(j+a)/(Γ(a)Γ(j+1)), a = −γ ∈ (0, 1), are positive and completely monotone, and
//!    the Beta integral B(j+a, 1−a) gives
//!    w_j = (sin πa/π) ∫₀¹ τ^(j+a−1)(1−τ)^(−a) dτ = (sin πa/π) ∫_ℝ e^(−(j+a)e^u) (1−e^(−e^u))^(−a) e^u du
//!    (τ = e^(−s), s = e^u). Every other order is reduced to this range exactly, because the GL
//!    weights are the coefficients of (1 − z⁻¹)^α and (1 − z⁻¹)^α = (1 − z⁻¹)^m (1 − z⁻¹)^(α−m):
//!    a derivative s^μ is m = ceil(μ) backward differences followed by the kernel of order μ − m,
//!    an integral s^-λ is ceil(λ) − 1 backward-rectangle integrators followed by the kernel of
//!    order −(λ − ceil(λ) + 1). That is the same split as the other methods (n = ceil(λ)
//!    integrators, then GL of order n − λ, itself one difference and a kernel of order n − λ − 1;
//!    the difference undoes one integrator). Positive weights matter: the tail of a positive
//!    order's weights sums to nearly −1 against w_0 = 1, so a relative weight error ε would be
//!    multiplied by the size of the input (a ramp, an integrated step) instead of the output.
//! 2. **Quadrature.** The trapezoidal rule in u with step h converges like e^(−π²/h) (the
//!    integrand is analytic in the strip |Im u| < π/2) and gives positive c_i, ρ_i = e^(−s_i).
//!    Nodes run from s = δ/N (N = horizon in samples, δ = (0.3 ε)^(1/(3−a))) up to where
//!    c_i ρ_i^W falls below 10⁻³ ε w_W. The infinitely many nodes below δ/N are lumped into one
//!    term with their exact total mass and first moment (a geometric series): for j ≤ N its
//!    relative error is O((j s)^2) ≤ δ^(3−a)-ish.
//! 3. **Verification.** Starting from h = π²/(ln(1/ε) + 2), the compressed weights are compared
//!    with the exact ones at every j in [W, 8W] and on a log grid of 100 points per e-fold up to
//!    N; h shrinks by 10 % until the largest relative error is ≤ ε. The exact weights come from
//!    the recurrence up to j = 1024 and, beyond, from the asymptotic series of
//!    ln Γ(j+a) − ln Γ(j+1) in Bernoulli polynomials (relative error ~1e-14).

use super::ParameterError;
use super::gl::{dot, gl_weights, load_mirrored};
use nalgebra::Complex;

/// Number of newest weights w_0..w_{W−1} applied exactly (the rest is compressed). Measured
/// (docs/fast-gl.md): K grows by about one term per halving of W, so a short window is cheapest.
pub const FAST_WINDOW: usize = 16;

/// Horizon in seconds used when `fast_horizon` = 0 and the experiment gives no stop time.
pub const DEFAULT_FAST_HORIZON: f64 = 3600.0;

/// Smallest accepted `fast_tolerance`.
pub const MIN_FAST_TOLERANCE: f64 = 1e-10;

/// Largest accepted `fast_tolerance`.
pub const MAX_FAST_TOLERANCE: f64 = 1e-2;

/// Largest accepted horizon in samples (`fast_horizon`/Ts): about 32 years at Ts = 1 ms.
pub const MAX_FAST_HORIZON_SAMPLES: f64 = 1e12;

/// Exact weights up to this index come from the recurrence, beyond from the asymptotic series.
const RECURRENCE_LIMIT: usize = 1024;

/// Largest number of exponential terms the design may use.
const MAX_TERMS: usize = 400;

/// A compressed GL kernel of order γ ∈ (−1, 0): w_j exact for j < W, Σ_i c_i ρ_i^j for j ≥ W.
#[derive(Debug, Clone, PartialEq)]
pub struct FastKernel {
    /// Order γ of the GL weights.
    order: f64,
    /// Exact weights w_0..w_{W−1}.
    head: Vec<f64>,
    /// Decay rates s_i > 0: ρ_i = e^(−s_i).
    rate: Vec<f64>,
    /// σ_i = 1 − ρ_i, to full relative precision (ρ_i itself rounds to 1 for s_i < 1e-16).
    sigma: Vec<f64>,
    /// c_i ρ_i^W: the weight of state s_i in the output.
    coeff_w: Vec<f64>,
    /// c_i.
    coeff: Vec<f64>,
    /// Horizon N in samples over which the relative error was verified.
    horizon: u64,
    /// Largest relative weight error found by the verification over [W, N].
    verified_error: f64,
}

/// Exact GL weights of order γ = −a ∈ (−1, 0) at any index (see module docs, step 3).
#[derive(Debug, Clone)]
pub struct ExactWeights {
    a: f64,
    table: Vec<f64>,
    /// ln Γ(J+a) − ln Γ(J+1) by the series at J = RECURRENCE_LIMIT.
    log_ratio_at_limit: f64,
}

/// Bernoulli polynomials B_2..B_8 at x.
fn bernoulli(x: f64) -> [f64; 7] {
    let x2 = x * x;
    let x3 = x2 * x;
    let x4 = x3 * x;
    let x5 = x4 * x;
    let x6 = x5 * x;
    [
        x2 - x + 1.0 / 6.0,
        x3 - 1.5 * x2 + 0.5 * x,
        x4 - 2.0 * x3 + x2 - 1.0 / 30.0,
        x5 - 2.5 * x4 + 5.0 / 3.0 * x3 - x / 6.0,
        x6 - 3.0 * x5 + 2.5 * x4 - 0.5 * x2 + 1.0 / 42.0,
        x6 * x - 3.5 * x6 + 3.5 * x5 - 7.0 / 6.0 * x3 + x / 6.0,
        x6 * x2 - 4.0 * x6 * x + 14.0 / 3.0 * x6 - 7.0 / 3.0 * x4 + 2.0 / 3.0 * x2 - 1.0 / 30.0,
    ]
}

impl ExactWeights {
    /// Exact weights of GL order `order` ∈ (−1, 0).
    pub fn new(order: f64) -> Self {
        let a = -order;
        let table = gl_weights(order, RECURRENCE_LIMIT + 1);
        let mut w = ExactWeights {
            a,
            table,
            log_ratio_at_limit: 0.0,
        };
        w.log_ratio_at_limit = w.series(RECURRENCE_LIMIT as f64);
        w
    }

    /// ln Γ(z+a) − ln Γ(z+1) ~ (a−1) ln z + Σ_{n=1..7} (−1)^(n+1) (B_{n+1}(a) − B_{n+1}(1))/(n(n+1) z^n).
    fn series(&self, z: f64) -> f64 {
        let (ba, b1) = (bernoulli(self.a), bernoulli(1.0));
        let mut sum = 0.0;
        let mut zn = 1.0;
        for n in 1..=7 {
            zn *= z;
            let sign = if n % 2 == 1 { 1.0 } else { -1.0 };
            sum += sign * (ba[n - 1] - b1[n - 1]) / ((n * (n + 1)) as f64 * zn);
        }
        (self.a - 1.0) * z.ln() + sum
    }

    /// w_j = Γ(j+a)/(Γ(a)Γ(j+1)).
    pub fn weight(&self, j: u64) -> f64 {
        if j as usize <= RECURRENCE_LIMIT {
            self.table[j as usize]
        } else {
            self.table[RECURRENCE_LIMIT] * (self.series(j as f64) - self.log_ratio_at_limit).exp()
        }
    }
}

/// Indices j at which a design is verified: every j in [W, 8W], then 100 per e-fold up to N.
fn verification_points(window: usize, horizon: u64) -> Vec<u64> {
    let w = window as u64;
    let dense_end = (8 * w).min(horizon);
    let mut js: Vec<u64> = (w..=dense_end).collect();
    if horizon > dense_end {
        let (l0, l1) = ((dense_end as f64).ln(), (horizon as f64).ln());
        let n = ((l1 - l0) * 100.0).ceil() as usize;
        for i in 1..=n {
            let j = (l0 + (l1 - l0) * i as f64 / n as f64).exp().round() as u64;
            if j > *js.last().unwrap_or(&0) && j <= horizon {
                js.push(j);
            }
        }
        if *js.last().unwrap_or(&0) != horizon {
            js.push(horizon);
        }
    }
    js
}

impl FastKernel {
    /// Design the compressed kernel of GL order `order` ∈ (−1, 0) whose relative weight error is
    /// at most `tolerance` for every j in [W, `horizon`] (samples); see the module docs.
    pub fn design(order: f64, horizon: u64, tolerance: f64) -> Result<Self, ParameterError> {
        if !(order > -1.0 && order < 0.0) {
            return Err(ParameterError::OutOfRange {
                name: "order",
                value: order,
                expected: "a compressed GL kernel order in (-1, 0)",
            });
        }
        if !(MIN_FAST_TOLERANCE..=MAX_FAST_TOLERANCE).contains(&tolerance) {
            return Err(ParameterError::OutOfRange {
                name: "fast_tolerance",
                value: tolerance,
                expected: "a relative tolerance in [1e-10, 1e-2]",
            });
        }
        let window = FAST_WINDOW;
        let horizon = horizon.max(8 * window as u64);
        let exact = ExactWeights::new(order);
        let points = verification_points(window, horizon);
        let truth: Vec<f64> = points.iter().map(|&j| exact.weight(j)).collect();
        let mut h = std::f64::consts::PI.powi(2) / ((1.0 / tolerance).ln() + 2.0);
        loop {
            let (rate, coeff) = nodes(-order, window, horizon, tolerance, h, &exact);
            if rate.len() > MAX_TERMS {
                return Err(ParameterError::OutOfRange {
                    name: "fast_tolerance",
                    value: tolerance,
                    expected: "a tolerance reachable with at most 400 exponential terms",
                });
            }
            // The largest relative error over the points, stopping at the first point past
            // the tolerance: a failing candidate is rejected as soon as that is known (most of
            // the candidates fail, and the verification is the bulk of a design's cost), a
            // passing one has every point checked. NaN is skipped like f64::max does.
            let mut err = 0.0_f64;
            for (&j, &w) in points.iter().zip(&truth) {
                err = err.max((compressed(&coeff, &rate, j) / w - 1.0).abs());
                if err > tolerance {
                    break;
                }
            }
            if err <= tolerance {
                let head: Vec<f64> = (0..window as u64).map(|j| exact.weight(j)).collect();
                let coeff_w = coeff
                    .iter()
                    .zip(&rate)
                    .map(|(c, s)| c * (-(window as f64) * s).exp())
                    .collect();
                return Ok(FastKernel {
                    order,
                    head,
                    sigma: rate.iter().map(|s| -(-s).exp_m1()).collect(),
                    rate,
                    coeff_w,
                    coeff,
                    horizon,
                    verified_error: err,
                });
            }
            h *= 0.9;
        }
    }

    /// The order γ of the kernel.
    pub fn order(&self) -> f64 {
        self.order
    }

    /// Number K of exponential terms.
    pub fn terms(&self) -> usize {
        self.rate.len()
    }

    /// Length W of the exact window.
    pub fn window(&self) -> usize {
        self.head.len()
    }

    /// Horizon N (samples) over which the error was verified (at least 8W).
    pub fn horizon(&self) -> u64 {
        self.horizon
    }

    /// Largest relative weight error the design's verification found over [W, N].
    pub fn verified_error(&self) -> f64 {
        self.verified_error
    }

    /// The weight the operator applies to x_{k−j}: exact for j < W, Σ c_i ρ_i^j beyond.
    pub fn weight(&self, j: u64) -> f64 {
        match self.head.get(j as usize) {
            Some(w) => *w,
            None => compressed(&self.coeff, &self.rate, j),
        }
    }
}

/// Σ_i c_i ρ_i^j with ρ_i^j = e^(−j s_i).
fn compressed(coeff: &[f64], rate: &[f64], j: u64) -> f64 {
    let jf = j as f64;
    coeff
        .iter()
        .zip(rate)
        .map(|(c, s)| c * (-jf * s).exp())
        .sum()
}

/// Trapezoid nodes u_i = i·h of the integral in module docs, plus the lumped term for
/// s < δ/N; returns (s_i, c_i).
fn nodes(
    a: f64,
    window: usize,
    horizon: u64,
    tolerance: f64,
    h: f64,
    exact: &ExactWeights,
) -> (Vec<f64>, Vec<f64>) {
    let c0 = (std::f64::consts::PI * a).sin() / std::f64::consts::PI;
    let delta = (0.3 * tolerance).powf(1.0 / (3.0 - a));
    let u_lo = (delta / horizon as f64).ln();
    let i_lo = (u_lo / h).ceil() as i64;
    let w_window = exact.weight(window as u64);
    let (mut rate, mut coeff) = (Vec::new(), Vec::new());
    // The lumped nodes i < i_lo: c_i ≈ C h s_i^(1−a) (s_i ≤ δ/N ≪ 1), a geometric series in i;
    // one term with their total mass M0 and mean decay rate M1/M0.
    let s_top = ((i_lo - 1) as f64 * h).exp();
    let m0 = c0 * h * s_top.powf(1.0 - a) / -(-(1.0 - a) * h).exp_m1();
    let m1 = c0 * h * s_top.powf(2.0 - a) / -(-(2.0 - a) * h).exp_m1();
    rate.push(m1 / m0);
    coeff.push(m0);
    let mut i = i_lo;
    loop {
        let s = (i as f64 * h).exp();
        let c = c0 * h * s * (-a * s).exp() * (-(-s).exp_m1()).powf(-a);
        let at_window = c * (-(window as f64) * s).exp();
        if s > 1.0 && at_window < 1e-3 * tolerance * w_window {
            break;
        }
        rate.push(s);
        coeff.push(c);
        i += 1;
        if rate.len() > MAX_TERMS {
            break;
        }
    }
    (rate, coeff)
}

/// A GL operator of order γ ∈ (−1, 0) with the compressed kernel, one sample at a time.
///
/// y_k = T^-γ (x_k + H_k), H_k = Σ_{j=1..W−1} w_j x_{k−j} + Σ_i c_i ρ_i^W s_i(k),
/// s_i(k) = Σ_{m≥0} ρ_i^m x_{k−W−m} = ρ_i s_i(k−1) + x_{k−W}. H is computed at commit (O(W+K)),
/// so evaluating the current sample is O(1). The recursion is evaluated as
/// s_i ← s_i − σ_i s_i + x with σ_i = 1 − ρ_i held to full precision: ρ_i in f64 would be off
/// by up to 1.1e-16, a systematic error of j·1.1e-16 in ρ_i^j (1e-4 at j = 1e12), whereas this
/// form's rounding is random (≈ √j·1e-16).
#[derive(Debug, Clone)]
pub(crate) struct FastGl {
    kernel: FastKernel,
    /// T^-γ.
    scale: f64,
    /// Mirrored ring of the newest W samples (written at p and p+W).
    buf: Vec<f64>,
    /// Index of the newest sample in `buf`.
    pos: usize,
    /// Number of real samples in the ring (≤ W).
    len: usize,
    /// States s_i.
    modes: Vec<f64>,
    /// History part H of the current sample's sum.
    h: f64,
}

impl FastGl {
    /// The operator for a designed kernel at sample period `ts`.
    pub(crate) fn new(kernel: FastKernel, ts: f64) -> Self {
        let w = kernel.window();
        let k = kernel.terms();
        FastGl {
            scale: ts.powf(-kernel.order),
            kernel,
            buf: vec![0.0; 2 * w],
            pos: 0,
            len: 0,
            modes: vec![0.0; k],
            h: 0.0,
        }
    }

    /// The kernel in use.
    pub(crate) fn kernel(&self) -> &FastKernel {
        &self.kernel
    }

    /// Output = gain·x + offset for input x at the current sample.
    pub(crate) fn affine(&self) -> (f64, f64) {
        (self.scale, self.scale * self.h)
    }

    /// Record x as the current sample and precompute the next sample's history part.
    pub(crate) fn commit(&mut self, x: f64) -> f64 {
        let y = self.scale * (x + self.h);
        let w = self.kernel.window();
        self.pos = (self.pos + w - 1) % w;
        self.buf[self.pos] = x;
        self.buf[self.pos + w] = x;
        self.len = (self.len + 1).min(w);
        // x_{k+1−W}: the oldest of the ring once it is full, else before the start (zero).
        let oldest = if self.len == w {
            self.buf[self.pos + w - 1]
        } else {
            0.0
        };
        for (s, sigma) in self.modes.iter_mut().zip(&self.kernel.sigma) {
            *s += oldest - sigma * *s;
        }
        self.update_h();
        y
    }

    fn update_h(&mut self) {
        let w = self.kernel.window();
        self.h = dot(
            &self.kernel.head[1..],
            &self.buf[self.pos..self.pos + w - 1],
        ) + dot(&self.kernel.coeff_w, &self.modes);
    }

    /// Back to an empty history.
    pub(crate) fn reset(&mut self) {
        self.buf.iter_mut().for_each(|v| *v = 0.0);
        self.modes.iter_mut().for_each(|v| *v = 0.0);
        self.pos = 0;
        self.len = 0;
        self.h = 0.0;
    }

    /// The newest samples (newest first, at most W) and the K states.
    pub(crate) fn state(&self) -> (Vec<f64>, Vec<f64>) {
        (
            self.buf[self.pos..self.pos + self.len].to_vec(),
            self.modes.clone(),
        )
    }

    /// Restore from a window (newest first) and states; `committed` is how many samples were
    /// committed (exactly, when `exact`; at most, otherwise).
    pub(crate) fn restore(
        &mut self,
        window: &[f64],
        modes: &[f64],
        committed: u64,
        exact: bool,
    ) -> Result<(), String> {
        let w = self.kernel.window();
        if let Some(bad) = window.iter().position(|v| !v.is_finite()) {
            return Err(format!("fast GL window value {bad} is not finite"));
        }
        if let Some(bad) = modes.iter().position(|v| !v.is_finite()) {
            return Err(format!("fast GL state {bad} is not finite"));
        }
        if window.len() > w {
            return Err(format!(
                "fast GL window has {} samples, it holds at most {w}",
                window.len()
            ));
        }
        if window.len() as u64 > committed {
            return Err(format!(
                "fast GL window has {} samples but only {committed} were committed",
                window.len()
            ));
        }
        let want = committed.min(w as u64);
        if exact && window.len() as u64 != want {
            return Err(format!(
                "fast GL window has {} samples, expected {want}",
                window.len()
            ));
        }
        if modes.len() != self.kernel.terms() {
            return Err(format!(
                "fast GL has {} states, expected {} (K for these parameters)",
                modes.len(),
                self.kernel.terms()
            ));
        }
        if window.len() < w && modes.iter().any(|v| *v != 0.0) {
            return Err(format!(
                "fast GL states are non-zero but only {} < W = {w} samples were recorded",
                window.len()
            ));
        }
        (self.pos, self.len) = load_mirrored(&mut self.buf, w, window);
        self.modes.copy_from_slice(modes);
        self.update_h();
        Ok(())
    }

    /// Frequency response at θ = ωT:
    /// T^-γ [Σ_{j<W} w_j e^(−jθj) + e^(−jθW) Σ_i c_i ρ_i^W / (1 − ρ_i e^(−jθ))], with
    /// 1 − ρ_i e^(−jθ) = (1 − e^(−jθ)) + σ_i e^(−jθ).
    pub(crate) fn response(&self, theta: f64) -> Complex<f64> {
        let zi = Complex::from_polar(1.0, -theta);
        let one = Complex::new(1.0, 0.0);
        let mut acc = Complex::new(0.0, 0.0);
        for (j, wj) in self.kernel.head.iter().enumerate() {
            acc += Complex::from_polar(*wj, -theta * j as f64);
        }
        let shift = Complex::from_polar(1.0, -theta * self.kernel.window() as f64);
        for (c, sigma) in self.kernel.coeff_w.iter().zip(&self.kernel.sigma) {
            acc += shift * *c / ((one - zi) + zi * *sigma);
        }
        acc * self.scale
    }
}
