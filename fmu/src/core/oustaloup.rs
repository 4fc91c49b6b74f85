//! Oustaloup recursive approximation of s^α (FMU `method` = 2) and Xue's refined variant
//! (`method` = 3), realised as a cascade of Tustin-discretised sections.
//!
//! **Oustaloup** (FOMCON `oustapp`): over the band [ωb, ωh], with N the order (2N+1 zero/pole
//! pairs), k = −N..N,
//!
//!   s^α ≈ K Π_k (s + ω'_k)/(s + ω_k),  ω'_k = ωb (ωh/ωb)^((k+N+½(1−α))/(2N+1)),
//!   ω_k = ωb (ωh/ωb)^((k+N+½(1+α))/(2N+1)),  K = ωh^α.
//!
//! **Refined Oustaloup** (Xue's `new_fod`, b = 10, d = 9): Oustaloup's zeros and poles over the
//! widened band [d ωb/b, b ωh/d] times the correction (d s² + b ωh s)/(d(1−α) s² + b ωh s + d α);
//! see [`continuous_design`] for the gain, which we correct.
//!
//! Both are meant for α ∈ (−1, 1); the controller only uses them for the fractional remainder
//! in [0, 1) (see the split in the parent module).
//!
//! **Realisation.** A rational filter with 11 poles spread over six decades is badly
//! conditioned as a single polynomial or companion form, so each zero/pole pair (s + ω')/(s + ω)
//! is its own first-order section (the refined correction is factored into first-order
//! sections when its poles are real, else kept as one second-order section). Every section is
//! discretised with the **bilinear (Tustin) transform** s = (2/T)(1 − z⁻¹)/(1 + z⁻¹). Why Tustin
//! and not the exact zero-order-hold equivalent: a ZOH equivalent of a filter with direct
//! feedthrough acts on the input held over the *next* interval, i.e. it adds half a sample of
//! delay (phase error −ωT/2, 2.9° at 100 rad/s with T = 1 ms), whereas Tustin has no phase
//! delay, maps the stable half-plane onto the unit disc (every section stays stable, poles at
//! ≥ 0 for ω ≤ 2/T) and only warps frequency by tan(ωT/2)/(ωT/2) − 1 (< 0.1 % below 100 rad/s at
//! T = 1 ms). The band's upper edge is clipped to 2/T (as FOMCON does), where that warping
//! becomes large; for the refined filter the widened edge b ωh/d is clipped to 2/T. Since Tustin is a substitution of s, discretising the sections one by one is
//! exactly the Tustin image of the whole product. Per sample: O(2N+1).

use nalgebra::Complex;
#[cfg(test)]
use nalgebra::{DMatrix, DVector, RowDVector};

/// Xue's refined Oustaloup parameter b.
pub const REFINED_B: f64 = 10.0;
/// Xue's refined Oustaloup parameter d.
pub const REFINED_D: f64 = 9.0;

/// Zeros ω'_k and poles ω_k (as positive numbers: the roots are −ω) and gain K of Oustaloup's
/// approximation of s^α of order `n` over [wb, wh] (FOMCON `oustapp`).
pub fn oustaloup_zpk(alpha: f64, n: u32, wb: f64, wh: f64) -> (Vec<f64>, Vec<f64>, f64) {
    let n = n as i64;
    let ratio = wh / wb;
    let m = (2 * n + 1) as f64;
    let ks = -n..=n;
    let zeros = ks
        .clone()
        .map(|k| wb * ratio.powf((k as f64 + n as f64 + 0.5 * (1.0 - alpha)) / m))
        .collect();
    let poles = ks
        .map(|k| wb * ratio.powf((k as f64 + n as f64 + 0.5 * (1.0 + alpha)) / m))
        .collect();
    (zeros, poles, wh.powf(alpha))
}

/// A continuous-time section (n2 s² + n1 s + n0)/(d2 s² + d1 s + d0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContinuousSection {
    /// Numerator coefficients [n2, n1, n0].
    pub num: [f64; 3],
    /// Denominator coefficients [d2, d1, d0].
    pub den: [f64; 3],
}

impl ContinuousSection {
    /// (s + zero)/(s + pole).
    fn zero_pole(zero: f64, pole: f64) -> Self {
        ContinuousSection {
            num: [0.0, 1.0, zero],
            den: [0.0, 1.0, pole],
        }
    }

    /// The response at s.
    pub fn response(&self, s: Complex<f64>) -> Complex<f64> {
        let [n2, n1, n0] = self.num;
        let [d2, d1, d0] = self.den;
        (s * s * n2 + s * n1 + n0) / (s * s * d2 + s * d1 + d0)
    }
}

/// The continuous sections and gain of the (refined or plain) Oustaloup approximation of s^α
/// over [wb, wh].
///
/// Refined (Xue): s^α ≈ K · (d s² + b ωh s)/(d(1−α) s² + b ωh s + d α) · Π_k (s + ω'_k)/(s + ω_k)
/// where, in Xue's formulas, ω_k = (b ωh/d)^((α+2k)/(2N+1)) and ω'_k = (d ωb/b)^((α−2k)/(2N+1)).
/// Those are Oustaloup's zeros and poles over the widened band [d ωb/b, b ωh/d] written for
/// ωb·ωh = 1; we use the general-band form (Oustaloup over the widened band), identical to
/// Xue's when ωb·ωh = 1. The gain printed with the method, K = (d ωh/b)^α, leaves a constant
/// magnitude error of (d/b)^(2α) (−0.9 dB at α = 0.5; FOMCON's `new_fod`, which keeps the
/// unwidened band, has (d/b)^α): the product of Oustaloup's pairs over the widened band needs
/// that band's own gain (b ωh/d)^α to equal s^α at the band centre, and the correction factor
/// is ≈ 1 there. With K = (b ωh/d)^α the refined filter is accurate to 0.013 dB and 0.11° over
/// [1e-2, 1e2] rad/s for the default band (plain Oustaloup: 0.024 dB, 2.7°).
pub fn continuous_design(
    alpha: f64,
    n: u32,
    wb: f64,
    wh: f64,
    refined: bool,
) -> (Vec<ContinuousSection>, f64) {
    let (b, d) = (REFINED_B, REFINED_D);
    let (band_low, band_high) = if refined {
        (d * wb / b, b * wh / d)
    } else {
        (wb, wh)
    };
    let (zeros, poles, gain) = oustaloup_zpk(alpha, n, band_low, band_high);
    let mut sections: Vec<ContinuousSection> = zeros
        .iter()
        .zip(&poles)
        .map(|(&z, &p)| ContinuousSection::zero_pole(z, p))
        .collect();
    if !refined || alpha == 0.0 {
        // For α = 0 the correction is s(d s + b ωh)/(s(d s + b ωh)) = 1.
        return (sections, gain);
    }
    // (d s² + b ωh s)/(d(1−α) s² + b ωh s + d α) = 1/(1−α) · s (s + bωh/d) / ((s+p1)(s+p2)).
    let (qa, qb, qc) = (d * (1.0 - alpha), b * wh, d * alpha);
    let disc = qb * qb - 4.0 * qa * qc;
    if disc >= 0.0 {
        // Stable root formulas: the large root without cancellation, the small one from p1·p2.
        let p_big = (qb + disc.sqrt()) / (2.0 * qa);
        let p_small = qc / (qa * p_big);
        sections.push(ContinuousSection {
            num: [0.0, 1.0 / (1.0 - alpha), 0.0],
            den: [0.0, 1.0, p_small],
        });
        sections.push(ContinuousSection::zero_pole(b * wh / d, p_big));
    } else {
        sections.push(ContinuousSection {
            num: [d, b * wh, 0.0],
            den: [qa, qb, qc],
        });
    }
    (sections, gain)
}

/// One Tustin-discretised section in transposed direct form II (normalised, a0 = 1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Section {
    /// y = b0 x + s; s' = b1 x − a1 y.
    First { b0: f64, b1: f64, a1: f64 },
    /// y = b0 x + s1; s1' = b1 x − a1 y + s2; s2' = b2 x − a2 y.
    Second {
        b0: f64,
        b1: f64,
        b2: f64,
        a1: f64,
        a2: f64,
    },
}

impl Section {
    /// Tustin image of a continuous section with c = 2/T.
    fn tustin(cs: &ContinuousSection, c: f64) -> Self {
        let [n2, n1, n0] = cs.num;
        let [d2, d1, d0] = cs.den;
        if n2 == 0.0 && d2 == 0.0 {
            // (n1 s + n0)/(d1 s + d0), multiply through by (1 + z⁻¹).
            let a0 = d1 * c + d0;
            Section::First {
                b0: (n1 * c + n0) / a0,
                b1: (n0 - n1 * c) / a0,
                a1: (d0 - d1 * c) / a0,
            }
        } else {
            let c2 = c * c;
            let a0 = d2 * c2 + d1 * c + d0;
            Section::Second {
                b0: (n2 * c2 + n1 * c + n0) / a0,
                b1: (2.0 * n0 - 2.0 * n2 * c2) / a0,
                b2: (n2 * c2 - n1 * c + n0) / a0,
                a1: (2.0 * d0 - 2.0 * d2 * c2) / a0,
                a2: (d2 * c2 - d1 * c + d0) / a0,
            }
        }
    }

    /// Number of states.
    fn order(&self) -> usize {
        match self {
            Section::First { .. } => 1,
            Section::Second { .. } => 2,
        }
    }

    /// The response at z.
    fn response(&self, z: Complex<f64>) -> Complex<f64> {
        let zi = z.inv();
        match *self {
            Section::First { b0, b1, a1 } => (zi * b1 + b0) / (zi * a1 + 1.0),
            Section::Second { b0, b1, b2, a1, a2 } => {
                (zi * zi * b2 + zi * b1 + b0) / (zi * zi * a2 + zi * a1 + 1.0)
            }
        }
    }
}

/// The Tustin-discretised cascade K·Π sections, one sample at a time.
#[derive(Debug, Clone)]
pub(crate) struct Cascade {
    /// Gain K.
    gain: f64,
    /// The sections, in signal order.
    sections: Vec<Section>,
    /// All section states, concatenated.
    states: Vec<f64>,
    /// Output = g·x + h at the current sample.
    g: f64,
    /// See `g`.
    h: f64,
}

impl Cascade {
    /// The discretised (refined) Oustaloup approximation of s^alpha with sample period `ts`.
    /// `wh` must already be clipped to 2/ts.
    pub(crate) fn new(alpha: f64, n: u32, wb: f64, wh: f64, ts: f64, refined: bool) -> Self {
        let (cont, gain) = continuous_design(alpha, n, wb, wh, refined);
        let c = 2.0 / ts;
        let sections: Vec<Section> = cont.iter().map(|cs| Section::tustin(cs, c)).collect();
        let order = sections.iter().map(Section::order).sum();
        let g = gain
            * sections
                .iter()
                .map(|s| match s {
                    Section::First { b0, .. } | Section::Second { b0, .. } => *b0,
                })
                .product::<f64>();
        let mut cascade = Cascade {
            gain,
            sections,
            states: vec![0.0; order],
            g,
            h: 0.0,
        };
        cascade.update_h();
        cascade
    }

    /// Output = gain·x + offset at the current sample.
    pub(crate) fn affine(&self) -> (f64, f64) {
        (self.g, self.h)
    }

    /// Run the sections on input x; with `update` the states advance.
    fn run(&mut self, x: f64, update: bool) -> f64 {
        let mut v = x;
        let mut i = 0;
        for sec in &self.sections {
            match *sec {
                Section::First { b0, b1, a1 } => {
                    let y = b0 * v + self.states[i];
                    if update {
                        self.states[i] = b1 * v - a1 * y;
                    }
                    v = y;
                    i += 1;
                }
                Section::Second { b0, b1, b2, a1, a2 } => {
                    let y = b0 * v + self.states[i];
                    if update {
                        self.states[i] = b1 * v - a1 * y + self.states[i + 1];
                        self.states[i + 1] = b2 * v - a2 * y;
                    }
                    v = y;
                    i += 2;
                }
            }
        }
        self.gain * v
    }

    /// Offset h = response to a zero input from the current states.
    fn update_h(&mut self) {
        self.h = self.run(0.0, false);
    }

    /// Record x as the current sample's input, advance, return the output for x.
    pub(crate) fn commit(&mut self, x: f64) -> f64 {
        let y = self.run(x, true);
        self.update_h();
        y
    }

    /// The states, concatenated in section order.
    pub(crate) fn states(&self) -> &[f64] {
        &self.states
    }

    /// Zero states.
    pub(crate) fn reset(&mut self) {
        self.states.iter_mut().for_each(|v| *v = 0.0);
        self.update_h();
    }

    /// Restore the states (length and finiteness checked).
    pub(crate) fn restore(&mut self, states: &[f64]) -> Result<(), String> {
        if states.len() != self.states.len() {
            return Err(format!(
                "Oustaloup filter has {} states, the saved state has {}",
                self.states.len(),
                states.len()
            ));
        }
        if let Some(bad) = states.iter().position(|v| !v.is_finite()) {
            return Err(format!("Oustaloup filter state {bad} is not finite"));
        }
        self.states.copy_from_slice(states);
        self.update_h();
        Ok(())
    }

    /// Discrete frequency response K·Π H_i(z) of the sections at z.
    pub(crate) fn response(&self, z: Complex<f64>) -> Complex<f64> {
        self.sections
            .iter()
            .fold(Complex::new(self.gain, 0.0), |acc, s| acc * s.response(z))
    }

    /// The cascade as one discrete state-space system x' = A x + B u, y = C x + D u with the
    /// same state vector as the runtime recursion (series connection of the sections).
    #[cfg(test)]
    pub(crate) fn state_space(&self) -> (DMatrix<f64>, DVector<f64>, RowDVector<f64>, f64) {
        let n = self.states.len();
        let mut a = DMatrix::zeros(n, n);
        let mut b = DVector::zeros(n);
        // Running output map of the cascade so far: y = c·x + d·u.
        let mut c = RowDVector::zeros(n);
        let mut d = 1.0;
        let mut i = 0;
        for sec in &self.sections {
            match *sec {
                Section::First { b0, b1, a1 } => {
                    // s' = −a1 s + (b1 − a1 b0) v, y = s + b0 v with v = c x + d u.
                    let bs = b1 - a1 * b0;
                    for j in 0..n {
                        a[(i, j)] = bs * c[j];
                    }
                    a[(i, i)] += -a1;
                    b[i] = bs * d;
                    c *= b0;
                    c[i] += 1.0;
                    d *= b0;
                    i += 1;
                }
                Section::Second { b0, b1, b2, a1, a2 } => {
                    // s1' = −a1 s1 + s2 + (b1 − a1 b0) v, s2' = −a2 s1 + (b2 − a2 b0) v.
                    let (bs1, bs2) = (b1 - a1 * b0, b2 - a2 * b0);
                    for j in 0..n {
                        a[(i, j)] = bs1 * c[j];
                        a[(i + 1, j)] = bs2 * c[j];
                    }
                    a[(i, i)] += -a1;
                    a[(i, i + 1)] += 1.0;
                    a[(i + 1, i)] += -a2;
                    b[i] = bs1 * d;
                    b[i + 1] = bs2 * d;
                    c *= b0;
                    c[i] += 1.0;
                    d *= b0;
                    i += 2;
                }
            }
        }
        (a, b, c * self.gain, d * self.gain)
    }
}
