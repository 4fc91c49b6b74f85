//! A discrete s^α operator, α ∈ (−2, 2), as a chain of stages: an exact integer part (running
//! integrators or backward differences) followed by a fractional remainder of order in [0, 1).
//!
//! - Integral s^-λ = s^(n−λ)/s^n with n = ceil(λ): n running integrators, then the fractional
//!   derivative of order n − λ (0 = identity). This keeps true integral action in every method
//!   (a short-memory GL integral or a band-limited Oustaloup integral alone plateaus).
//! - Derivative, Grünwald–Letnikov: GL of order μ directly (its weights decay as j^(−1−μ), so a
//!   short memory is accurate); Oustaloup: s^μ = s^m·s^(μ−m), m = floor(μ), with m backward
//!   differences, because Oustaloup's filter is meant for orders in (−1, 1).
//!
//! Integrators: GL uses backward rectangles z_k = z_{k−1} + T x_k (GL of order −1, so the
//! full-memory split equals direct full-memory GL of order −λ exactly: the GL weights are the
//! coefficients of (1−z⁻¹)^α and (1−z⁻¹)^(n−λ)·(1−z⁻¹)^(−n) = (1−z⁻¹)^(−λ)). The Oustaloup
//! methods use trapezoidal integrators z_k = z_{k−1} + T(x_k + x_{k−1})/2, the Tustin image of
//! 1/s, so the whole operator is the Tustin image of the continuous rational approximation
//! (no half-sample phase lead of ωT/2 from a rectangle rule).
//!
//! Every stage is affine in its current input (output = g·x + h, h fixed by the past), which is
//! what makes [`Operator::affine`] O(1): the offsets are precomputed at commit time.

use super::ParameterError;
use super::fast_gl::{FastGl, FastKernel};
use super::gl::Gl;
use super::oustaloup::Cascade;
use nalgebra::Complex;
use serde::{Deserialize, Serialize};

/// Which discretisation the fractional remainder uses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Kind {
    /// Grünwald–Letnikov with this memory length (0 = full).
    Gl { memory: usize },
    /// (Refined) Oustaloup with order N over [wb, wh] (wh already clipped to 2/T).
    Oustaloup {
        n: u32,
        wb: f64,
        wh: f64,
        refined: bool,
    },
    /// Fast full-memory GL: compressed kernels with this relative tolerance, verified over
    /// `horizon` samples (see [`super::fast_gl`]).
    FastGl { tolerance: f64, horizon: u64 },
}

/// One stage of the chain.
#[derive(Debug, Clone)]
pub(crate) enum Stage {
    /// Running integrator; `trapezoid` selects T(x + x_prev)/2 instead of T·x.
    Integrator {
        ts: f64,
        trapezoid: bool,
        z: f64,
        x_prev: f64,
    },
    /// Backward difference (x − x_prev)/T.
    Difference { ts: f64, x_prev: f64 },
    /// GL fractional operator.
    Gl(Gl),
    /// Tustin-discretised Oustaloup cascade.
    Filter(Cascade),
    /// Fast GL kernel of order in (−1, 0).
    FastGl(FastGl),
}

/// The serialisable state of one stage.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum StageState {
    /// A running integrator: its value z_{k−1} and previous input x_{k−1}.
    Integrator {
        /// Integrator value after the last committed sample.
        z: f64,
        /// Last committed input (used by the trapezoidal rule).
        x_prev: f64,
    },
    /// A backward difference: the last committed input.
    Difference {
        /// Last committed input.
        x_prev: f64,
    },
    /// A GL operator: its history, newest first.
    Gl {
        /// Committed inputs, newest first (at most memory_length of them for short memory).
        history: Vec<f64>,
    },
    /// An Oustaloup cascade: its section states in signal order.
    Filter {
        /// Section states (transposed direct form II), concatenated.
        states: Vec<f64>,
    },
    /// A fast GL kernel: its exact window and its K recursive states.
    FastGl {
        /// The newest committed inputs, newest first (at most the window length W).
        window: Vec<f64>,
        /// The states s_i of the K geometric sequences.
        modes: Vec<f64>,
    },
}

impl StageState {
    /// The stage kind's name, for messages.
    fn name(&self) -> &'static str {
        match self {
            StageState::Integrator { .. } => "integrator",
            StageState::Difference { .. } => "difference",
            StageState::Gl { .. } => "GL",
            StageState::Filter { .. } => "Oustaloup filter",
            StageState::FastGl { .. } => "fast GL",
        }
    }
}

impl Stage {
    /// Output = g·x + h for input x at the current sample.
    fn affine(&self) -> (f64, f64) {
        match self {
            Stage::Integrator {
                ts,
                trapezoid: false,
                z,
                ..
            } => (*ts, *z),
            Stage::Integrator {
                ts,
                trapezoid: true,
                z,
                x_prev,
            } => (0.5 * ts, z + 0.5 * ts * x_prev),
            Stage::Difference { ts, x_prev } => (1.0 / ts, -x_prev / ts),
            Stage::Gl(gl) => gl.affine(),
            Stage::Filter(f) => f.affine(),
            Stage::FastGl(f) => f.affine(),
        }
    }

    /// Commit input x, return the output for it.
    fn commit(&mut self, x: f64) -> f64 {
        match self {
            Stage::Integrator {
                ts,
                trapezoid,
                z,
                x_prev,
            } => {
                *z = if *trapezoid {
                    *z + 0.5 * *ts * (x + *x_prev)
                } else {
                    *z + *ts * x
                };
                *x_prev = x;
                *z
            }
            Stage::Difference { ts, x_prev } => {
                let y = (x - *x_prev) / *ts;
                *x_prev = x;
                y
            }
            Stage::Gl(gl) => gl.commit(x),
            Stage::Filter(f) => f.commit(x),
            Stage::FastGl(f) => f.commit(x),
        }
    }

    fn reset(&mut self) {
        match self {
            Stage::Integrator { z, x_prev, .. } => {
                *z = 0.0;
                *x_prev = 0.0;
            }
            Stage::Difference { x_prev, .. } => *x_prev = 0.0,
            Stage::Gl(gl) => gl.reset(),
            Stage::Filter(f) => f.reset(),
            Stage::FastGl(f) => f.reset(),
        }
    }

    fn state(&self) -> StageState {
        match self {
            Stage::Integrator { z, x_prev, .. } => StageState::Integrator {
                z: *z,
                x_prev: *x_prev,
            },
            Stage::Difference { x_prev, .. } => StageState::Difference { x_prev: *x_prev },
            Stage::Gl(gl) => StageState::Gl {
                history: gl.history(),
            },
            Stage::Filter(f) => StageState::Filter {
                states: f.states().to_vec(),
            },
            Stage::FastGl(f) => {
                let (window, modes) = f.state();
                StageState::FastGl { window, modes }
            }
        }
    }

    fn name(&self) -> &'static str {
        match self {
            Stage::Integrator { .. } => "integrator",
            Stage::Difference { .. } => "difference",
            Stage::Gl(_) => "GL",
            Stage::Filter(_) => "Oustaloup filter",
            Stage::FastGl(_) => "fast GL",
        }
    }

    /// Restore from `st`; a GL history may hold at most `max_history` samples, exactly
    /// min(max_history, memory) of them when `exact`.
    fn restore(&mut self, st: &StageState, max_history: u64, exact: bool) -> Result<(), String> {
        let finite = |name: &str, v: f64| {
            if v.is_finite() {
                Ok(())
            } else {
                Err(format!("{name} = {v} is not finite"))
            }
        };
        match (self, st) {
            (Stage::Integrator { z, x_prev, .. }, StageState::Integrator { z: sz, x_prev: sx }) => {
                finite("integrator value", *sz)?;
                finite("integrator input", *sx)?;
                *z = *sz;
                *x_prev = *sx;
                Ok(())
            }
            (Stage::Difference { x_prev, .. }, StageState::Difference { x_prev: sx }) => {
                finite("difference input", *sx)?;
                *x_prev = *sx;
                Ok(())
            }
            (Stage::Gl(gl), StageState::Gl { history }) => {
                if history.len() as u64 > max_history {
                    return Err(format!(
                        "GL history has {} samples but only {max_history} were committed",
                        history.len()
                    ));
                }
                if exact {
                    let want = gl
                        .window()
                        .map_or(max_history, |l| max_history.min(l as u64));
                    if history.len() as u64 != want {
                        return Err(format!(
                            "GL history has {} samples, expected {want}",
                            history.len()
                        ));
                    }
                }
                gl.restore(history)
            }
            (Stage::Filter(f), StageState::Filter { states }) => f.restore(states),
            (Stage::FastGl(f), StageState::FastGl { window, modes }) => {
                f.restore(window, modes, max_history, exact)
            }
            (stage, _) => Err(format!(
                "expected a {} stage state, found a {} stage state",
                stage.name(),
                st.name()
            )),
        }
    }

    /// Discrete frequency response at z = e^{jωT}.
    fn response(&self, omega: f64, ts: f64) -> Complex<f64> {
        let theta = omega * ts;
        let zi = Complex::from_polar(1.0, -theta);
        let one = Complex::new(1.0, 0.0);
        match self {
            Stage::Integrator {
                ts,
                trapezoid: false,
                ..
            } => Complex::new(*ts, 0.0) / (one - zi),
            Stage::Integrator {
                ts,
                trapezoid: true,
                ..
            } => (one + zi) * (0.5 * ts) / (one - zi),
            Stage::Difference { ts, .. } => (one - zi) / *ts,
            Stage::Gl(gl) => gl_response(gl, theta, ts),
            Stage::Filter(f) => f.response(zi.inv()),
            Stage::FastGl(f) => f.response(theta),
        }
    }
}

/// Frequency response of a GL stage: full memory is by definition T^-α (1 − e^{−jθ})^α
/// (binomial series of the weights), short memory the FIR T^-α Σ_{j=0..L} w_j e^{−jθj}.
fn gl_response(gl: &Gl, theta: f64, ts: f64) -> Complex<f64> {
    let alpha = gl.alpha();
    let scale = ts.powf(-alpha);
    match gl.window() {
        None => {
            // 1 − e^{−jθ} = 2 sin(θ/2) e^{j(π−θ)/2} for θ ∈ (0, 2π).
            let mag = (2.0 * (0.5 * theta).sin()).powf(alpha);
            Complex::from_polar(scale * mag, alpha * 0.5 * (std::f64::consts::PI - theta))
        }
        Some(l) => {
            let w = gl.weights();
            let mut acc = Complex::new(0.0, 0.0);
            for (j, wj) in w.iter().enumerate().take(l + 1) {
                acc += Complex::from_polar(*wj, -theta * j as f64);
            }
            acc * scale
        }
    }
}

/// A discrete s^α operator (see module docs).
#[derive(Debug, Clone)]
pub(crate) struct Operator {
    stages: Vec<Stage>,
    ts: f64,
    /// Composite output = g·x + h at the current sample.
    g: f64,
    h: f64,
}

impl Operator {
    /// The fractional integral s^-lambda, lambda ∈ (0, 2).
    pub(crate) fn integral(lambda: f64, ts: f64, kind: Kind) -> Result<Self, ParameterError> {
        if let Kind::FastGl { tolerance, horizon } = kind {
            // (1 − z⁻¹)^(n−λ)(1 − z⁻¹)^(−n) with one difference cancelling one integrator:
            // ceil(λ) − 1 integrators, then the kernel of order −(λ − ceil(λ) + 1) ∈ [−1, 0).
            let p = lambda.ceil() - 1.0;
            let a = lambda - p;
            let mut stages: Vec<Stage> = (0..p as usize)
                .map(|_| Stage::Integrator {
                    ts,
                    trapezoid: false,
                    z: 0.0,
                    x_prev: 0.0,
                })
                .collect();
            stages.push(if a == 1.0 {
                Stage::Integrator {
                    ts,
                    trapezoid: false,
                    z: 0.0,
                    x_prev: 0.0,
                }
            } else {
                Stage::FastGl(FastGl::new(FastKernel::design(-a, horizon, tolerance)?, ts))
            });
            return Ok(Self::from_stages(stages, ts));
        }
        let n = lambda.ceil();
        let mut stages = Vec::new();
        for _ in 0..n as usize {
            stages.push(Stage::Integrator {
                ts,
                trapezoid: matches!(kind, Kind::Oustaloup { .. }),
                z: 0.0,
                x_prev: 0.0,
            });
        }
        let beta = n - lambda;
        if let Some(s) = fractional(beta, ts, kind) {
            stages.push(s);
        }
        Ok(Self::from_stages(stages, ts))
    }

    /// The fractional derivative s^mu, mu ∈ (0, 2).
    pub(crate) fn derivative(mu: f64, ts: f64, kind: Kind) -> Result<Self, ParameterError> {
        let stages = match kind {
            Kind::FastGl { tolerance, horizon } => {
                // (1 − z⁻¹)^μ = (1 − z⁻¹)^m (1 − z⁻¹)^(μ−m): m = ceil(μ) differences, then the
                // kernel of order μ − m ∈ (−1, 0] (none for integer μ).
                let m = mu.ceil();
                let mut stages: Vec<Stage> = (0..m as usize)
                    .map(|_| Stage::Difference { ts, x_prev: 0.0 })
                    .collect();
                if mu != m {
                    stages.push(Stage::FastGl(FastGl::new(
                        FastKernel::design(mu - m, horizon, tolerance)?,
                        ts,
                    )));
                }
                stages
            }
            Kind::Gl { memory } => vec![Stage::Gl(Gl::new(mu, ts, memory))],
            Kind::Oustaloup { .. } => {
                let m = mu.floor();
                let mut stages: Vec<Stage> = (0..m as usize)
                    .map(|_| Stage::Difference { ts, x_prev: 0.0 })
                    .collect();
                if let Some(s) = fractional(mu - m, ts, kind) {
                    stages.push(s);
                }
                stages
            }
        };
        Ok(Self::from_stages(stages, ts))
    }

    fn from_stages(stages: Vec<Stage>, ts: f64) -> Self {
        let mut op = Operator {
            stages,
            ts,
            g: 1.0,
            h: 0.0,
        };
        op.update_affine();
        op
    }

    /// Compose the stages' affine maps.
    fn update_affine(&mut self) {
        let (mut g, mut h) = (1.0, 0.0);
        for s in &self.stages {
            let (gs, hs) = s.affine();
            g *= gs;
            h = gs * h + hs;
        }
        self.g = g;
        self.h = h;
    }

    /// The compressed kernel of a fast GL operator (`None` for the other methods and for
    /// integer orders).
    pub(crate) fn fast_kernel(&self) -> Option<&FastKernel> {
        self.stages.iter().find_map(|s| match s {
            Stage::FastGl(f) => Some(f.kernel()),
            _ => None,
        })
    }

    /// Output = g·x + h for input x at the current sample (O(1)).
    pub(crate) fn affine(&self) -> (f64, f64) {
        (self.g, self.h)
    }

    /// The output for input x at the current sample, without committing (O(1)).
    pub(crate) fn eval(&self, x: f64) -> f64 {
        self.g * x + self.h
    }

    /// Commit x as the current sample's input and advance; returns the output for x.
    pub(crate) fn commit(&mut self, x: f64) -> f64 {
        let mut v = x;
        for s in &mut self.stages {
            v = s.commit(v);
        }
        self.update_affine();
        v
    }

    /// Back to zero state.
    pub(crate) fn reset(&mut self) {
        self.stages.iter_mut().for_each(Stage::reset);
        self.update_affine();
    }

    /// The state of every stage.
    pub(crate) fn state(&self) -> Vec<StageState> {
        self.stages.iter().map(Stage::state).collect()
    }

    /// Restore the stages' states; `max_history` bounds a GL history length (which must be
    /// exactly min(max_history, memory) when `exact`).
    pub(crate) fn restore(
        &mut self,
        states: &[StageState],
        max_history: u64,
        exact: bool,
    ) -> Result<(), String> {
        if states.len() != self.stages.len() {
            return Err(format!(
                "expected {} operator stages, found {}",
                self.stages.len(),
                states.len()
            ));
        }
        for (stage, st) in self.stages.iter_mut().zip(states) {
            stage.restore(st, max_history, exact)?;
        }
        self.update_affine();
        Ok(())
    }

    /// Discrete frequency response of the whole chain at ω (rad/s), z = e^{jωT}.
    pub(crate) fn frequency_response(&self, omega: f64) -> Complex<f64> {
        self.stages.iter().fold(Complex::new(1.0, 0.0), |acc, s| {
            acc * s.response(omega, self.ts)
        })
    }
}

/// The fractional remainder stage of order beta ∈ [0, 1); `None` for beta = 0 (identity).
fn fractional(beta: f64, ts: f64, kind: Kind) -> Option<Stage> {
    if beta == 0.0 {
        return None;
    }
    Some(match kind {
        Kind::Gl { memory } => Stage::Gl(Gl::new(beta, ts, memory)),
        Kind::Oustaloup { n, wb, wh, refined } => {
            Stage::Filter(Cascade::new(beta, n, wb, wh, ts, refined))
        }
        // Not reached: fast GL operators are assembled in Operator::integral/derivative. The
        // exact operator (full-memory GL) is the correct meaning should it ever be.
        Kind::FastGl { .. } => Stage::Gl(Gl::new(beta, ts, 0)),
    })
}
