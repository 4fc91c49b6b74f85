//! Curves prepared for a chart: clipped to its window (plotters does not clip: a point outside
//! a chart's ranges is drawn outside its plotting area), a phase unwrapped along the
//! frequencies, a value read off a curve at a frequency.
use std::ops::Range;

/// A complex number as (real part, imaginary part).
pub type ReIm = (f64, f64);

/// arg L in degrees along the frequencies, unwrapped: at the first frequency the value in
/// (−270°, 90°] (a loop's low-frequency phase: down to −270° for an integrating plant under a
/// fractional integral of order up to 2, up to +90° for a derivative), then each step the one
/// within ±180° of the previous value.
pub fn unwrapped_phase_deg(l: &[ReIm]) -> Vec<f64> {
    let mut out: Vec<f64> = Vec::with_capacity(l.len());
    for z in l {
        let p = z.1.atan2(z.0).to_degrees();
        out.push(match out.last() {
            Some(prev) => p + 360.0 * ((prev - p) / 360.0).round(),
            None if p > 90.0 => p - 360.0,
            None => p,
        });
    }
    out
}

/// The parts of the polyline `points` inside the rectangle `x` × `y` (Liang–Barsky clipping
/// of each segment); a polyline leaving and re-entering gives several parts. Non-finite points
/// break the line.
pub fn clip_polyline(
    points: &[(f64, f64)],
    x: &Range<f64>,
    y: &Range<f64>,
) -> Vec<Vec<(f64, f64)>> {
    let mut parts: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut open = false;
    for w in points.windows(2) {
        let (a, b) = (w[0], w[1]);
        let Some((p, q, q_inside)) = clip_segment(a, b, x, y) else {
            open = false;
            continue;
        };
        if !open {
            parts.push(vec![p]);
        }
        let part = parts.last_mut().expect("a part was just opened");
        part.push(q);
        open = q_inside;
    }
    parts.retain(|p| p.len() > 1);
    parts
}

/// The part of a segment inside a rectangle: its start, its end, and whether the end is the
/// segment's own end (not a cut at the border).
type ClippedSegment = ((f64, f64), (f64, f64), bool);

/// The part of segment a→b inside the rectangle ([`ClippedSegment`]).
fn clip_segment(
    a: (f64, f64),
    b: (f64, f64),
    x: &Range<f64>,
    y: &Range<f64>,
) -> Option<ClippedSegment> {
    if ![a.0, a.1, b.0, b.1].iter().all(|v| v.is_finite()) {
        return None;
    }
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let (mut t0, mut t1) = (0.0_f64, 1.0_f64);
    for (p, q) in [
        (-dx, a.0 - x.start),
        (dx, x.end - a.0),
        (-dy, a.1 - y.start),
        (dy, y.end - a.1),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let r = q / p;
            if p < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
        }
    }
    (t0 <= t1).then(|| {
        let at = |t: f64| (a.0 + t * dx, a.1 + t * dy);
        (at(t0), at(t1), t1 == 1.0)
    })
}

/// `values` at `w`, interpolated linearly in log ω (the nearest end outside the grid).
pub(super) fn at_frequency(omega: &[f64], values: &[f64], w: f64) -> f64 {
    let k = omega.partition_point(|&o| o < w);
    if k == 0 {
        return values[0];
    }
    if k >= omega.len() {
        return values[omega.len() - 1];
    }
    let f = (w / omega[k - 1]).ln() / (omega[k] / omega[k - 1]).ln();
    values[k - 1] + f * (values[k] - values[k - 1])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clipping_keeps_the_inside_and_cuts_at_the_border() {
        // A line from (−2, 0) to (2, 0) through the square [−1, 1]²: one part, (−1, 0)–(1, 0).
        let parts = clip_polyline(
            &[(-2.0, 0.0), (0.0, 0.0), (2.0, 0.0)],
            &(-1.0..1.0),
            &(-1.0..1.0),
        );
        assert_eq!(parts, vec![vec![(-1.0, 0.0), (0.0, 0.0), (1.0, 0.0)]]);
        // Out, in, out, in again: two parts; entirely outside: none.
        let parts = clip_polyline(
            &[(0.0, 0.0), (0.0, 3.0), (0.5, 0.5)],
            &(-1.0..1.0),
            &(-1.0..1.0),
        );
        assert_eq!(parts.len(), 2);
        assert_eq!(parts[0], vec![(0.0, 0.0), (0.0, 1.0)]);
        // The segment (0, 3) → (0.5, 0.5) crosses y = 1 at t = 0.8: x = 0.4.
        assert!((parts[1][0].0 - 0.4).abs() < 1e-12 && (parts[1][0].1 - 1.0).abs() < 1e-12);
        assert!(clip_polyline(&[(2.0, 2.0), (3.0, 2.0)], &(-1.0..1.0), &(-1.0..1.0)).is_empty());
    }

    #[test]
    fn phase_is_unwrapped_across_the_negative_real_axis() {
        // e^{jθ} for θ from 0 down to −400°: the unwrapped phase is θ itself; starting at
        // −190° (principal value +170°), the first value is taken in (−270°, 90°].
        let theta: Vec<f64> = (0..=80).map(|k| -5.0 * f64::from(k)).collect();
        let l: Vec<ReIm> = theta
            .iter()
            .map(|t| (t.to_radians().cos(), t.to_radians().sin()))
            .collect();
        for (p, t) in unwrapped_phase_deg(&l).iter().zip(&theta) {
            assert!((p - t).abs() < 1e-9, "{p} vs {t}");
        }
        let (a, b) = ((-190f64).to_radians(), (-200f64).to_radians());
        let from_190 = unwrapped_phase_deg(&[(a.cos(), a.sin()), (b.cos(), b.sin())]);
        assert!((from_190[0] + 190.0).abs() < 1e-9 && (from_190[1] + 200.0).abs() < 1e-9);
    }
}
