//! A logarithmic axis with readable tick labels.
//!
//! plotters' own log axis puts ticks only from the first power of ten inside the range on
//! (so 3..40 gets one label, "10", and nothing below it) and the house formatters wrote
//! labels like "4.00e1". [`LogAxis`] ticks the powers of ten, and when fewer than four of
//! them fall in the range also 2 and 5 times them, then every multiple 1..9 of them, as many
//! as fit; [`log_tick`] writes "40", "0.5", "1e-3".
use std::ops::Range;

use plotters::coord::ranged1d::{KeyPointHint, NoDefaultFormatting, Ranged, ValueFormatter};

/// A log-scale axis over a positive range (see the module docs).
#[derive(Debug, Clone)]
pub struct LogAxis {
    lo: f64,
    hi: f64,
}

impl LogAxis {
    /// The axis over `range` (both ends positive; an empty or reversed range is widened to a
    /// decade above its start).
    pub fn new(range: Range<f64>) -> Self {
        let lo = if range.start > 0.0 && range.start.is_finite() {
            range.start
        } else {
            1e-3
        };
        let hi = if range.end > lo && range.end.is_finite() {
            range.end
        } else {
            10.0 * lo
        };
        LogAxis { lo, hi }
    }

    /// The ticks: at most `max` of the values m·10^k (m from the richest of {1}, {1, 2, 5},
    /// {1..9} that has no more than `max` in the range, stopping once four are reached).
    pub fn ticks(&self, max: usize) -> Vec<f64> {
        let max = max.max(2);
        let (k0, k1) = (
            self.lo.log10().floor() as i32,
            self.hi.log10().ceil() as i32,
        );
        let candidates = |mults: &[f64]| -> Vec<f64> {
            (k0..=k1)
                .flat_map(|k| mults.iter().map(move |m| m * 10f64.powi(k)))
                .filter(|v| *v >= self.lo * (1.0 - 1e-12) && *v <= self.hi * (1.0 + 1e-12))
                .collect()
        };
        let decades = candidates(&[1.0]);
        let step = decades.len().div_ceil(max).max(1);
        let mut best: Vec<f64> = decades.into_iter().step_by(step).collect();
        let all: Vec<f64> = (1..=9).map(f64::from).collect();
        for mults in [&[1.0, 2.0, 5.0][..], &all[..]] {
            if best.len() >= 4 {
                break;
            }
            let c = candidates(mults);
            if c.len() > max {
                break;
            }
            best = c;
        }
        best
    }

    /// Room for the tick labels and an axis description beside them, px, at a label font of
    /// `font_px` (plotters estimates 0.7 em a character).
    pub fn label_room(&self, font_px: u32) -> u32 {
        let chars = self
            .ticks(10)
            .iter()
            .map(|v| log_tick(*v).chars().count())
            .max()
            .unwrap_or(1) as f64;
        (0.7 * f64::from(font_px) * chars).ceil() as u32 + 45
    }
}

impl Ranged for LogAxis {
    type FormatOption = NoDefaultFormatting;
    type ValueType = f64;

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        let f = (value.ln() - self.lo.ln()) / (self.hi.ln() - self.lo.ln());
        let length = f64::from(limit.1 - limit.0);
        if !f.is_finite() {
            return if f > 0.0 { limit.1 } else { limit.0 };
        }
        limit.0 + (length * f + 1e-3).floor() as i32
    }

    fn key_points<Hint: KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        self.ticks(hint.max_num_points())
    }

    fn range(&self) -> Range<f64> {
        self.lo..self.hi
    }
}

impl ValueFormatter<f64> for LogAxis {
    fn format(value: &f64) -> String {
        log_tick(*value)
    }
}

/// A log-axis tick label: plain decimals from 0.01 to below 10⁵ ("0.5", "40", "2000"), else
/// mantissa and exponent ("1e-3", "5e6"); two significant digits at most.
pub fn log_tick(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let e = (v.abs().log10() + 1e-9).floor() as i32;
    let mantissa = v / 10f64.powi(e);
    let m = if (mantissa - mantissa.round()).abs() < 1e-6 {
        format!("{}", mantissa.round())
    } else {
        format!("{mantissa:.1}")
    };
    if (-2..5).contains(&e) {
        // m has at most one decimal: e − 1 decimals below 1.
        let decimals = if m.contains('.') { 1 - e } else { -e }.max(0) as usize;
        format!("{v:.decimals$}")
    } else {
        format!("{m}e{e}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_are_plain_numbers() {
        for (v, s) in [
            (40.0, "40"),
            (0.5, "0.5"),
            (1e-3, "1e-3"),
            (0.3 * 1.0, "0.3"),
            (3.0 * 0.1, "0.3"),
            (1.0, "1"),
            (0.01, "0.01"),
            (2000.0, "2000"),
            (1e5, "1e5"),
            (2.5e-4, "2.5e-4"),
        ] {
            assert_eq!(log_tick(v), s, "{v}");
        }
    }

    #[test]
    fn narrow_ranges_get_ticks_below_their_first_decade() {
        // 3..40: decades {10} only; with 2 and 5: {5, 10, 20}; 1..9 times: 3..9, 10, 20, 30,
        // 40 (11 ticks).
        let a = LogAxis::new(3.0..40.0);
        assert_eq!(
            a.ticks(20),
            vec![3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0, 20.0, 30.0, 40.0]
        );
        assert_eq!(a.ticks(5), vec![5.0, 10.0, 20.0]);
        // Five decades: the decades alone.
        let b = LogAxis::new(0.1..1e4);
        assert_eq!(b.ticks(10), vec![0.1, 1.0, 10.0, 100.0, 1000.0, 1e4]);
        // The ends map to the axis' ends, a decade halfway up a two-decade axis to its middle.
        let c = LogAxis::new(1.0..100.0);
        assert_eq!(c.map(&1.0, (0, 200)), 0);
        assert_eq!(c.map(&10.0, (0, 200)), 100);
        assert_eq!(c.map(&100.0, (0, 200)), 200);
    }
}
