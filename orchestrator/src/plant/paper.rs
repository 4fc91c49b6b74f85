//! The paper's robot: the linear dynamics of eq. 14 plus the kinematics of eq. 5.
//!
//! # Model
//! State x = [v, φ, φ̇] (eq. 14; the paper labels the state `[φ, v, θ]`, but its A and B
//! matrices make row 1 the velocity v and rows 2–3 the azimuth φ and its rate), inputs
//! u = [u_r, u_l]:
//!
//! ```text
//!     | a1 0  0 |       | b1  b1 |
//! A = | 0  0  1 |,  B = | 0   0  |,   a1 = −2c/(Mr²+2Iw),   b1 = kr/(Mr²+2Iw),
//!     | 0  0  a2|       | b2 −b2 |    a2 = −2cl²/(Iv r²+2Iw l²), b2 = +krl/(Iv r²+2Iw l²).
//! ```
//!
//! **Sign of b2.** The paper prints b2 = −krl/(Iv r²+2Iw l²). That contradicts its own eq. 9,
//! Iv φ̈ = (D_r − D_l)·l: the right wheel pushing harder must turn the robot counter-clockwise
//! (φ̈ > 0 for u_r > u_l, φ measured counter-clockwise from the x axis as in eq. 5). We take
//! b2 > 0, so φ̈ = a2 φ̇ + b2 (u_r − u_l) = a2 φ̇ + 2 b2 u_φ with eq. 16–17.
//!
//! With the paper's numbers (§7: M = 24 kg, Iv = 0.4732 kg m², Iw = 0.0198 kg m², l = 0.36 m,
//! r = 0.057 m, c = 0.15833 kg m²/s, k = 1.7): a1 ≈ −2.693, a2 ≈ −6.153, b1 ≈ 0.824, b2 ≈ 5.230.
//!
//! # Discretisation
//! The linear part is discretised **exactly** for inputs held over the step (zero-order
//! hold): with the augmented matrix M = [[A, B], [0, 0]] (5×5), exp(M τ) = [[Φ(τ), Γ(τ)],
//! [0, I]] and x(t+τ) = Φ(τ) x(t) + Γ(τ) u for every τ ∈ [0, h]. The matrix exponentials
//! (nalgebra's Padé scaling-and-squaring) are computed once per step size h and cached.
//!
//! # Kinematics (eq. 5)
//! Within a step v(τ) and φ(τ) are not constant (first-order responses), so the exact
//! unicycle arc for a mean v, ω is *not* exact. Instead x(t+h) − x(t) = ∫₀ʰ v(τ) cos φ(τ) dτ
//! (and sin for y) is computed by 5-point Gauss–Legendre quadrature, evaluating v and φ at
//! the interior nodes with the exact ZOH solution Φ(τ_j), Γ(τ_j) (precomputed with h).
//! The integrand is analytic, so the quadrature is spectrally accurate: its error is
//! ≈ 3.9e-13 · h¹¹ · |f⁽¹⁰⁾| with |f⁽¹⁰⁾| ≲ |v| ρ¹⁰ (ρ the largest of |a1|, |a2|, |ω|), i.e.
//! far below 1e-15 m per step at h = 1 ms and still ≈ 1e-13 m for h = 0.1 s, ρ = 10 s⁻¹.
//! The result is exact for constant v, ω (circle) and for the transients alike.
use nalgebra::{Matrix2x3, Matrix3, Matrix3x2, SMatrix, Vector2, Vector3};
use serde::{Deserialize, Serialize};

use super::{Plant, PlantError, PlantOutputs, check_step};
use rapier_world::RobotParameters;

/// The matrices A (3×3) and B (3×2) of eq. 14 for the state [v, φ, φ̇].
fn state_space(p: &RobotParameters) -> (Matrix3<f64>, Matrix3x2<f64>) {
    let (a1, a2, b1, b2) = (p.a1(), p.a2(), p.b1(), p.b2());
    let a = Matrix3::new(a1, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, a2);
    let b = Matrix3x2::new(b1, b1, 0.0, 0.0, b2, -b2);
    (a, b)
}

/// Initial state of the robot; scenario table `[initial]` (all default to 0: at rest at
/// the origin facing +x).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct InitialState {
    /// x, m.
    pub x: f64,
    /// y, m.
    pub y: f64,
    /// Azimuth θ, rad.
    pub theta: f64,
    /// Linear velocity v, m/s.
    pub v: f64,
    /// Azimuth rate ω, rad/s.
    pub omega: f64,
}

impl InitialState {
    fn validate(&self) -> Result<(), PlantError> {
        for (name, value) in [
            ("x", self.x),
            ("y", self.y),
            ("theta", self.theta),
            ("v", self.v),
            ("omega", self.omega),
        ] {
            if !value.is_finite() {
                return Err(PlantError::Initial { name, value });
            }
        }
        Ok(())
    }
}

/// Gauss–Legendre nodes on [−1, 1] (5 points) and their weights.
const GL_NODES: [f64; 5] = [
    -0.906_179_845_938_664,
    -0.538_469_310_105_683_1,
    0.0,
    0.538_469_310_105_683_1,
    0.906_179_845_938_664,
];
const GL_WEIGHTS: [f64; 5] = [
    0.236_926_885_056_189_1,
    0.478_628_670_499_366_5,
    0.568_888_888_888_888_9,
    0.478_628_670_499_366_5,
    0.236_926_885_056_189_1,
];

/// The exact ZOH transition over one step h and at the quadrature nodes inside it.
#[derive(Debug, Clone)]
struct Discretisation {
    h: f64,
    phi: Matrix3<f64>,
    gamma: Matrix3x2<f64>,
    /// Rows 1–2 (v, φ) of Φ(τ_j) and Γ(τ_j) at the Gauss–Legendre nodes τ_j.
    node_phi: [Matrix2x3<f64>; 5],
    node_gamma: [nalgebra::Matrix2<f64>; 5],
}

impl Discretisation {
    fn new(a: &Matrix3<f64>, b: &Matrix3x2<f64>, h: f64) -> Self {
        let transition = |tau: f64| -> (Matrix3<f64>, Matrix3x2<f64>) {
            let mut m = SMatrix::<f64, 5, 5>::zeros();
            m.fixed_view_mut::<3, 3>(0, 0).copy_from(&(a * tau));
            m.fixed_view_mut::<3, 2>(0, 3).copy_from(&(b * tau));
            let e = m.exp();
            (
                e.fixed_view::<3, 3>(0, 0).into_owned(),
                e.fixed_view::<3, 2>(0, 3).into_owned(),
            )
        };
        let (phi, gamma) = transition(h);
        let mut node_phi = [Matrix2x3::zeros(); 5];
        let mut node_gamma = [nalgebra::Matrix2::zeros(); 5];
        for (j, xi) in GL_NODES.iter().enumerate() {
            let (p, g) = transition(0.5 * h * (1.0 + xi));
            node_phi[j] = p.fixed_view::<2, 3>(0, 0).into_owned();
            node_gamma[j] = g.fixed_view::<2, 2>(0, 0).into_owned();
        }
        Discretisation {
            h,
            phi,
            gamma,
            node_phi,
            node_gamma,
        }
    }
}

/// The paper's robot model (eq. 14 + eq. 5) as a [`Plant`].
#[derive(Debug, Clone)]
pub struct PaperRobot {
    params: RobotParameters,
    a: Matrix3<f64>,
    b: Matrix3x2<f64>,
    /// [v, φ, φ̇].
    state: Vector3<f64>,
    x: f64,
    y: f64,
    cache: Option<Discretisation>,
}

impl PaperRobot {
    /// A robot with these parameters in this initial state; checks both.
    pub fn new(params: RobotParameters, initial: InitialState) -> Result<Self, PlantError> {
        params.validate()?;
        initial.validate()?;
        let (a, b) = state_space(&params);
        Ok(PaperRobot {
            params,
            a,
            b,
            state: Vector3::new(initial.v, initial.theta, initial.omega),
            x: initial.x,
            y: initial.y,
            cache: None,
        })
    }

    /// The parameters in use.
    pub fn params(&self) -> &RobotParameters {
        &self.params
    }

    fn discretisation(&mut self, h: f64) -> &Discretisation {
        let stale = self
            .cache
            .as_ref()
            .is_none_or(|d| d.h.to_bits() != h.to_bits());
        if stale {
            self.cache = Some(Discretisation::new(&self.a, &self.b, h));
        }
        self.cache.as_ref().expect("cache filled above")
    }
}

impl Plant for PaperRobot {
    fn outputs(&self) -> PlantOutputs {
        PlantOutputs {
            v: self.state[0],
            theta: self.state[1],
            omega: self.state[2],
            x: self.x,
            y: self.y,
        }
    }

    fn advance(&mut self, u_r: f64, u_l: f64, h: f64) -> Result<(), PlantError> {
        check_step(u_r, u_l, h)?;
        let s0 = self.state;
        let u = Vector2::new(u_r, u_l);
        let d = self.discretisation(h);
        let (mut dx, mut dy) = (0.0, 0.0);
        for ((p, g), w) in d.node_phi.iter().zip(&d.node_gamma).zip(GL_WEIGHTS) {
            let vp = p * s0 + g * u;
            let (sin, cos) = vp[1].sin_cos();
            dx += w * vp[0] * cos;
            dy += w * vp[0] * sin;
        }
        let next = d.phi * s0 + d.gamma * u;
        self.x += 0.5 * h * dx;
        self.y += 0.5 * h * dy;
        self.state = next;
        Ok(())
    }
}
