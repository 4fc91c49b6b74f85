//! Grünwald–Letnikov (GL) fractional operator (FMU `method` = 1).
//!
//! D^α x(kT) ≈ T^-α Σ_{j=0..m} w_j x(k−j), with w_0 = 1 and w_j = w_{j−1}(1 − (α+1)/j), the
//! coefficients of the binomial series (1 − z^-1)^α. With `memory_length` L = 0 the sum runs over
//! the whole history (m = k, exact GL, O(k) per sample); with L > 0 over the newest L past samples
//! (m = min(k, L), the classic short-memory principle, O(L) per sample).
//!
//! The history part H_{k+1} = Σ_{j≥1} w_j x(k+1−j) of the next sample's sum is computed when
//! sample k is committed, so that evaluating the current sample costs O(1): y_k = T^-α (x_k + H_k).
//!
//! Storage: the history is kept newest-first in one contiguous slice so that the sum is a plain
//! forward dot product with the weights w_1..w_m. Full memory grows the buffer by doubling towards
//! lower indices (amortised O(1) per sample, no per-sample reallocation); short memory uses a
//! mirrored ring buffer of 2L values (each sample is written at p and p+L, so the newest L samples
//! are always the contiguous window `buf[p..p+L]`). Samples before the start are zero.

/// The first `count` Grünwald–Letnikov weights of order `alpha`: w_0 = 1,
/// w_j = w_{j−1}(1 − (α+1)/j) — the coefficients of (1 − z^-1)^α.
pub fn gl_weights(alpha: f64, count: usize) -> Vec<f64> {
    let mut w = Vec::with_capacity(count);
    extend_weights(&mut w, alpha, count);
    w
}

/// Extend `w` (a prefix of the GL weights of order `alpha`) to `count` entries.
fn extend_weights(w: &mut Vec<f64>, alpha: f64, count: usize) {
    if w.is_empty() && count > 0 {
        w.push(1.0);
    }
    while w.len() < count {
        let j = w.len();
        let prev = w[j - 1];
        w.push(prev * (1.0 - (alpha + 1.0) / j as f64));
    }
}

/// Refills a mirrored ring `buf` (`2 * period` values, each sample stored at p and p + period)
/// with `samples` (at most `period`): written at 0 and at `period`, every other value zero.
/// Returns the ring's new start and length: (0, number of samples).
pub(crate) fn load_mirrored(buf: &mut [f64], period: usize, samples: &[f64]) -> (usize, usize) {
    buf.iter_mut().for_each(|v| *v = 0.0);
    buf[..samples.len()].copy_from_slice(samples);
    buf[period..period + samples.len()].copy_from_slice(samples);
    (0, samples.len())
}

/// Dot product with four independent accumulators, in a fixed order (bit-reproducible).
pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    debug_assert_eq!(a.len(), b.len());
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut acc = [0.0f64; 4];
    let mut ca = a.chunks_exact(4);
    let mut cb = b.chunks_exact(4);
    for (x, y) in (&mut ca).zip(&mut cb) {
        acc[0] += x[0] * y[0];
        acc[1] += x[1] * y[1];
        acc[2] += x[2] * y[2];
        acc[3] += x[3] * y[3];
    }
    let mut rest = 0.0;
    for (x, y) in ca.remainder().iter().zip(cb.remainder()) {
        rest += x * y;
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + rest
}

/// The longest run, in samples, a full-memory Grünwald–Letnikov operator (method 1 with
/// `memory_length` = 0, eq. 16 summed from the first sample) is given by a scenario: 10⁷. It
/// keeps a weight and a sample for every step, 16 bytes each (the history buffer grows by
/// doubling, so up to 32), which is 160–320 MB per operator at the limit, and sample k costs k
/// multiply-adds, 5·10¹³ over such a run. Method 4 (kernel compression) or a `memory_length`
/// runs any length in bounded memory.
pub const MAX_FULL_MEMORY_SAMPLES: u64 = 10_000_000;

/// Smallest capacity of the full-memory history buffer.
const MIN_CAPACITY: usize = 256;

/// A GL operator of order α with full or short memory, one sample at a time.
#[derive(Debug, Clone)]
pub(crate) struct Gl {
    /// Order α.
    alpha: f64,
    /// T^-α.
    scale: f64,
    /// w_0..w_m (full memory: grown on demand).
    weights: Vec<f64>,
    /// `Some(L)`: short memory of L past samples; `None`: full memory.
    window: Option<usize>,
    /// History storage (see module docs).
    buf: Vec<f64>,
    /// Index of the newest sample in `buf`.
    pos: usize,
    /// Number of real samples stored (≤ L for short memory).
    len: usize,
    /// History part H of the current sample's sum.
    h: f64,
}

impl Gl {
    /// A GL operator of order `alpha` at sample period `ts`; `memory` = 0 means full memory.
    ///
    /// An integer order m ≥ 0 has w_j = 0 exactly for j > m, so its memory is cut to m samples
    /// (identical results, O(1) cost).
    pub(crate) fn new(alpha: f64, ts: f64, memory: usize) -> Self {
        let mut window = if memory == 0 { None } else { Some(memory) };
        if alpha >= 0.0 && alpha == alpha.round() {
            let m = alpha as usize;
            window = Some(window.map_or(m, |l| l.min(m)));
        }
        let (weights, buf, pos) = match window {
            Some(l) => (gl_weights(alpha, l + 1), vec![0.0; 2 * l], 0),
            None => (
                gl_weights(alpha, MIN_CAPACITY + 1),
                vec![0.0; MIN_CAPACITY],
                MIN_CAPACITY,
            ),
        };
        Gl {
            alpha,
            scale: ts.powf(-alpha),
            weights,
            window,
            buf,
            pos,
            len: 0,
            h: 0.0,
        }
    }

    /// The order α.
    pub(crate) fn alpha(&self) -> f64 {
        self.alpha
    }

    /// `Some(L)` for short memory (after the integer-order cut), `None` for full memory.
    pub(crate) fn window(&self) -> Option<usize> {
        self.window
    }

    /// The weights w_0..w_m in use (full memory: as far as computed).
    pub(crate) fn weights(&self) -> &[f64] {
        &self.weights
    }

    /// Output = gain·x + offset for input x at the current sample.
    pub(crate) fn affine(&self) -> (f64, f64) {
        (self.scale, self.scale * self.h)
    }

    /// The history, newest first (only real samples).
    pub(crate) fn history(&self) -> Vec<f64> {
        self.buf[self.pos..self.pos + self.len].to_vec()
    }

    /// Record x as the current sample and precompute the next sample's history sum.
    pub(crate) fn commit(&mut self, x: f64) -> f64 {
        let y = self.scale * (x + self.h);
        match self.window {
            Some(0) => {}
            Some(l) => {
                self.pos = (self.pos + l - 1) % l;
                self.buf[self.pos] = x;
                self.buf[self.pos + l] = x;
                self.len = (self.len + 1).min(l);
            }
            None => {
                if self.pos == 0 {
                    self.grow();
                }
                self.pos -= 1;
                self.buf[self.pos] = x;
                self.len += 1;
                if self.weights.len() < self.len + 1 {
                    let target = (2 * self.weights.len()).max(self.len + 1);
                    extend_weights(&mut self.weights, self.alpha, target);
                }
            }
        }
        self.update_h();
        y
    }

    /// Double the full-memory buffer, keeping the samples at its end.
    fn grow(&mut self) {
        let cap = (2 * self.buf.len()).max(MIN_CAPACITY);
        let mut buf = vec![0.0; cap];
        buf[cap - self.len..].copy_from_slice(&self.buf[self.pos..self.pos + self.len]);
        self.buf = buf;
        self.pos = cap - self.len;
    }

    /// H = Σ_{j=1..m} w_j x(k+1−j) for the sample after the newest one.
    fn update_h(&mut self) {
        self.h = match self.window {
            Some(0) => 0.0,
            Some(l) => dot(&self.weights[1..=l], &self.buf[self.pos..self.pos + l]),
            None => dot(
                &self.weights[1..=self.len],
                &self.buf[self.pos..self.pos + self.len],
            ),
        };
    }

    /// Back to an empty history.
    pub(crate) fn reset(&mut self) {
        self.buf.iter_mut().for_each(|v| *v = 0.0);
        self.pos = match self.window {
            Some(_) => 0,
            None => self.buf.len(),
        };
        self.len = 0;
        self.h = 0.0;
    }

    /// Restore a history given newest first; fails if it is longer than the memory.
    pub(crate) fn restore(&mut self, history: &[f64]) -> Result<(), String> {
        if let Some(bad) = history.iter().position(|v| !v.is_finite()) {
            return Err(format!("GL history value {bad} is not finite"));
        }
        match self.window {
            Some(l) => {
                if history.len() > l {
                    return Err(format!(
                        "GL history has {} samples, memory holds at most {l}",
                        history.len()
                    ));
                }
                (self.pos, self.len) = load_mirrored(&mut self.buf, l, history);
            }
            None => {
                let cap = (history.len() + 1).next_power_of_two().max(MIN_CAPACITY);
                let mut buf = vec![0.0; cap];
                buf[cap - history.len()..].copy_from_slice(history);
                self.buf = buf;
                self.pos = cap - history.len();
                self.len = history.len();
                if self.weights.len() < self.len + 1 {
                    extend_weights(&mut self.weights, self.alpha, self.len + 1);
                }
            }
        }
        self.update_h();
        Ok(())
    }
}
