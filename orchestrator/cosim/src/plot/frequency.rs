//! Frequency-domain pictures of one control loop: the Bode diagram (|L|, arg L, |S|, |T|) and
//! the Nyquist plot of the loop response L around the critical point −1.
//!
//! The study ([`fopid_studies::loop_robustness`]) computes the numbers; these functions take
//! them as plain data: the frequencies ω, the loop response L (the sampled one, L(e^{jωTs}),
//! and optionally the continuous-time L(jω) on the same frequencies), the Nyquist limit π/Ts
//! and where the margins lie. S = 1/(1 + L) and T = L/(1 + L) are formed here.
//!
//! Legends sit in a strip to the right of the plotting areas, so they never cover a curve.
//! plotters draws points outside a chart's ranges outside its plotting area (it does not
//! clip), so every curve is clipped to the chart's window first ([`clip_polyline`]).
use std::f64::consts::PI;
use std::ops::Range;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::curves::{ReIm, at_frequency, clip_polyline, unwrapped_phase_deg};
use super::legend::{Entry, LineStyle, Swatch, side_legend};
use super::ticks::LogAxis;
use super::{
    ACTUAL, FOURTH, Frame, PlotError, REFERENCE, SECOND, THIRD, draw_err, equal_aspect, mesh,
    svg_sized,
};

/// The sampled loop response L(e^{jωTs}).
const SAMPLED: LineStyle = LineStyle::solid(ACTUAL, 2);
/// The continuous-time L(jω).
const CONTINUOUS: LineStyle = LineStyle::dashed(REFERENCE, 2, 7, 4);
/// |S|.
const SENSITIVITY: LineStyle = LineStyle::solid(SECOND, 2);
/// |T|.
const COMPLEMENTARY: LineStyle = LineStyle::solid(THIRD, 2);
/// The Nyquist limit π/Ts.
const NYQUIST_LIMIT: LineStyle = LineStyle::dashed(FOURTH, 1, 6, 4);
/// The reference levels 0 dB and −180° (+ k·360°).
const LEVEL: LineStyle = LineStyle::dashed(BLACK, 1, 6, 4);
/// The Ms circle.
const MS_CIRCLE: LineStyle = LineStyle::dashed(SECOND, 2, 7, 4);
/// The unit circle.
const UNIT_CIRCLE: LineStyle = LineStyle::solid(REFERENCE, 1);
/// The mirror image of L (ω < 0).
const MIRROR: LineStyle = LineStyle::solid(ACTUAL, 1).faint(0.35);

/// A margin's position: the frequency ω (rad/s) and the margin's value there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mark {
    /// Frequency, rad/s.
    pub omega: f64,
    /// The margin: a gain factor (GM, lower GM, Ms) or degrees (PM).
    pub value: f64,
}

/// The margins of a loop to mark on its pictures (None: that margin does not exist).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct MarginMarks {
    /// Gain margin GM (factor ≥ 1) at the phase crossover ω_p.
    pub gain_margin: Option<Mark>,
    /// Lower gain margin (factor < 1) of a conditionally stable loop, at its phase crossover.
    pub lower_gain_margin: Option<Mark>,
    /// Phase margin PM (degrees) at the gain crossover ω_c.
    pub phase_margin: Option<Mark>,
    /// Sensitivity peak Ms = max |S| at its frequency.
    pub sensitivity_peak: Option<Mark>,
}

/// One loop's frequency response, as the pictures take it.
#[derive(Debug, Clone, Copy)]
pub struct LoopResponse<'a> {
    /// The caption's subject, e.g. "velocity loop - square".
    pub name: &'a str,
    /// Frequencies, rad/s, increasing.
    pub omega: &'a [f64],
    /// The sampled loop response L(e^{jωTs}) at `omega` (the primary curve; S and T from it).
    pub sampled: &'a [ReIm],
    /// The continuous-time L(jω) at `omega` (drawn dashed for comparison), if any.
    pub continuous: Option<&'a [ReIm]>,
    /// The Nyquist limit π/Ts, rad/s.
    pub nyquist_limit: f64,
    /// The sampled loop's margins.
    pub marks: MarginMarks,
}

/// Size of the frequency pictures, px: the charts take [`CHART_WIDTH`], the legend the rest.
const FREQUENCY_SIZE: (u32, u32) = (1260, 900);
/// Width of the charts' part of a frequency picture, px.
const CHART_WIDTH: u32 = 930;
/// |L|, |S|, |T| are drawn within ±this many dB.
const DB_LIMIT: f64 = 120.0;

/// 20 log10 |z|.
fn db(z: ReIm) -> f64 {
    20.0 * z.0.hypot(z.1).log10()
}

/// 1/(1 + L) and L/(1 + L).
fn sensitivities(l: ReIm) -> (ReIm, ReIm) {
    let d = (1.0 + l.0).powi(2) + l.1 * l.1;
    let s = ((1.0 + l.0) / d, -l.1 / d);
    (s, (1.0 - s.0, -s.1))
}

/// A polyline with its style.
type StyledLine = (Vec<(f64, f64)>, LineStyle);

/// `x` with four significant digits.
fn num(x: f64) -> String {
    let a = x.abs();
    if a == 0.0 || !(1e-2..1e5).contains(&a) {
        return format!("{x:.3e}");
    }
    let decimals = (3 - a.log10().floor() as i32).max(0) as usize;
    format!("{x:.decimals$}")
}

/// The legend rows of the margins (those that exist).
fn margin_entries(m: &MarginMarks) -> Vec<Entry> {
    // (mark, swatch, name, where, in degrees)
    #[rustfmt::skip]
    let rows = [
        (m.gain_margin, Swatch::Dot(BLACK, 5), "gain margin GM", "at ω_p =", false),
        (m.lower_gain_margin, Swatch::Ring(BLACK), "lower gain margin", "at", false),
        (m.phase_margin, Swatch::Dot(FOURTH, 5), "phase margin PM", "at ω_c =", true),
        (m.sensitivity_peak, Swatch::Ring(SECOND), "sensitivity peak Ms", "at", false),
    ];
    rows.into_iter()
        .filter_map(|(mark, swatch, name, at, degrees)| {
            let Mark { omega, value } = mark?;
            let value = if degrees {
                format!("{}°", num(value))
            } else {
                format!("{} ({} dB)", num(value), num(20.0 * value.log10()))
            };
            Some((
                swatch,
                format!("{name} = {value} {at} {} rad/s", num(omega)),
            ))
        })
        .collect()
}

/// [min, max] of the finite values padded by 5 %, within ±`limit`.
fn value_range(values: impl IntoIterator<Item = f64>, limit: f64) -> Range<f64> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.into_iter().filter(|v| v.is_finite()) {
        lo = lo.min(v.max(-limit));
        hi = hi.max(v.min(limit));
    }
    if lo >= hi {
        return (lo.min(0.0) - 1.0)..(hi.max(0.0) + 1.0);
    }
    let pad = 0.05 * (hi - lo);
    (lo - pad)..(hi + pad)
}

/// The Bode diagram's name in errors.
const BODE: &str = "Bode diagram";

/// What one Bode panel draws: dashed reference levels, and lines (curves and margin bars,
/// each clipped to the window) and dots (margins) over them.
struct Panel {
    caption: String,
    y_desc: &'static str,
    y: Range<f64>,
    levels: Vec<f64>,
    lines: Vec<StyledLine>,
    dots: Vec<((f64, f64), u32, ShapeStyle)>,
}

/// One Bode panel on `area`: ω on a log scale over `x`, the Nyquist limit as a dashed line.
fn bode_panel(
    area: &DrawingArea<SVGBackend<'_>, Shift>,
    x: &Range<f64>,
    nyquist: f64,
    panel: &Panel,
) -> Result<(), PlotError> {
    let e = draw_err(BODE);
    let frame = Frame {
        caption_size: 20,
        ..Frame::page(70)
    };
    let mut chart = frame
        .builder(area, &panel.caption)
        .build_cartesian_2d(LogAxis::new(x.clone()), panel.y.clone())
        .map_err(&e)?;
    mesh(&mut chart, "ω, rad/s (log scale)", panel.y_desc)
        .draw()
        .map_err(&e)?;
    for &level in &panel.levels {
        LEVEL.draw(&mut chart, vec![(x.start, level), (x.end, level)], BODE)?;
    }
    let (y0, y1) = (panel.y.start, panel.y.end);
    NYQUIST_LIMIT.draw(&mut chart, vec![(nyquist, y0), (nyquist, y1)], BODE)?;
    // Clip in (log ω, y), where the chart's segments are straight.
    let window = x.start.ln()..x.end.ln();
    for (pts, style) in &panel.lines {
        let logged: Vec<(f64, f64)> = pts.iter().map(|p| (p.0.ln(), p.1)).collect();
        for part in clip_polyline(&logged, &window, &panel.y) {
            let part = part.into_iter().map(|p| (p.0.exp(), p.1)).collect();
            style.draw(&mut chart, part, BODE)?;
        }
    }
    chart
        .draw_series(
            panel
                .dots
                .iter()
                .map(|&(p, size, style)| Circle::new(p, size, style)),
        )
        .map_err(&e)?;
    Ok(())
}

/// The Bode diagram: |L|, |S|, |T| in dB (upper panel) and the unwrapped arg L in degrees
/// (lower panel) against log ω up to beyond the Nyquist limit (a vertical line); GM marked
/// at the phase crossover (a bar from |L| up to 0 dB), PM at the gain crossover (a bar from
/// −180° to arg L), Ms at its peak on |S|.
pub fn bode_svg(r: &LoopResponse<'_>) -> Result<String, PlotError> {
    const P: &str = BODE;
    let n = r.omega.len().min(r.sampled.len());
    if n < 2 {
        return Err(PlotError::Data {
            origin: r.name.to_owned(),
            message: "fewer than two frequencies to plot".into(),
        });
    }
    let omega = &r.omega[..n];
    let (s, t): (Vec<ReIm>, Vec<ReIm>) = r.sampled[..n].iter().map(|&l| sensitivities(l)).unzip();
    let curve = |v: &[ReIm]| -> Vec<(f64, f64)> {
        omega.iter().zip(v).map(|(w, z)| (*w, db(*z))).collect()
    };
    let mag_l = curve(&r.sampled[..n]);
    let mag_s = curve(&s);
    let mag_t = curve(&t);
    let phase = unwrapped_phase_deg(&r.sampled[..n]);
    let cont: Option<&[ReIm]> = r.continuous.map(|c| &c[..n.min(c.len())]);
    let mag_c = cont.map(curve);
    let phase_c = cont.map(unwrapped_phase_deg);

    let xr = omega[0]..r.nyquist_limit.max(omega[n - 1]) * 1.3;
    let mag_values = mag_l
        .iter()
        .chain(&mag_s)
        .chain(&mag_t)
        .chain(mag_c.iter().flatten());
    let yr_mag = value_range(mag_values.map(|p| p.1).chain([0.0]), DB_LIMIT);
    let yr_phase = value_range(
        phase
            .iter()
            .chain(phase_c.iter().flatten())
            .copied()
            .chain([-180.0]),
        f64::INFINITY,
    );
    let m = r.marks;
    let solid = LineStyle::solid;
    let dashed = CONTINUOUS;
    let with = |pts: &[(f64, f64)], style: LineStyle| (pts.to_vec(), style);

    // Upper panel: magnitudes, GM as a bar from |L| up to 0 dB, PM at 0 dB, Ms on |S|.
    let inside = |y: f64| y.clamp(yr_mag.start, yr_mag.end);
    let mut lines: Vec<StyledLine> = mag_c.iter().map(|c| with(c, dashed)).collect();
    lines.push(with(&mag_t, COMPLEMENTARY));
    lines.push(with(&mag_s, SENSITIVITY));
    lines.push(with(&mag_l, SAMPLED));
    let mut dots = Vec::new();
    for (g, width, dot) in [
        (m.gain_margin, 3, BLACK.filled()),
        (m.lower_gain_margin, 1, BLACK.stroke_width(2)),
    ] {
        if let Some(g) = g {
            let y = inside(-20.0 * g.value.log10());
            lines.push(with(&[(g.omega, y), (g.omega, 0.0)], solid(BLACK, width)));
            dots.push(((g.omega, y), 5, dot));
        }
    }
    if let Some(p) = m.phase_margin {
        dots.push(((p.omega, 0.0), 5, FOURTH.filled()));
    }
    if let Some(s) = m.sensitivity_peak {
        dots.push((
            (s.omega, inside(20.0 * s.value.log10())),
            7,
            SECOND.stroke_width(2),
        ));
    }
    let magnitude = Panel {
        caption: format!("Bode diagram, {}", r.name),
        y_desc: "magnitude, dB",
        y: yr_mag.clone(),
        levels: vec![0.0],
        lines,
        dots,
    };

    // Lower panel: phase, PM as a bar from −180° (on the branch drawn) up to arg L, GM dots.
    let pair =
        |p: &[f64]| -> Vec<(f64, f64)> { omega.iter().copied().zip(p.iter().copied()).collect() };
    let mut lines: Vec<StyledLine> = phase_c.iter().map(|c| with(&pair(c), dashed)).collect();
    lines.push(with(&pair(&phase), SAMPLED));
    let mut dots = Vec::new();
    let here = |w: f64| at_frequency(omega, &phase, w);
    if let Some(p) = m.phase_margin {
        let on_curve = here(p.omega);
        let critical = -180.0 + 360.0 * ((on_curve - p.value + 180.0) / 360.0).round();
        lines.push(with(
            &[(p.omega, critical), (p.omega, on_curve)],
            solid(FOURTH, 3),
        ));
        dots.push(((p.omega, on_curve), 5, FOURTH.filled()));
    }
    for (g, dot) in [
        (m.gain_margin, BLACK.filled()),
        (m.lower_gain_margin, BLACK.stroke_width(2)),
    ] {
        if let Some(g) = g {
            dots.push(((g.omega, here(g.omega)), 5, dot));
        }
    }
    let odd = ((yr_phase.start / 180.0).ceil() as i64..=(yr_phase.end / 180.0).floor() as i64)
        .filter(|k| k % 2 != 0);
    let phase_panel = Panel {
        caption: "phase of L (unwrapped)".into(),
        y_desc: "phase, degrees",
        levels: odd.map(|k| 180.0 * k as f64).collect(),
        y: yr_phase,
        lines,
        dots,
    };

    svg_sized(P, FREQUENCY_SIZE, |root| {
        let (charts, legend) = root.split_horizontally(CHART_WIDTH);
        let areas = charts.split_evenly((2, 1));
        for (area, panel) in areas.iter().zip([&magnitude, &phase_panel]) {
            bode_panel(area, &xr, r.nyquist_limit, panel)?;
        }
        let mut entries: Vec<Entry> = vec![(
            Swatch::Line(SAMPLED),
            "L(e^(jωTs)), sampled (discrete controller, ZOH plant)".into(),
        )];
        if cont.is_some() {
            entries.push((
                Swatch::Line(CONTINUOUS),
                "L, continuous time (no sampling)".into(),
            ));
        }
        entries.push((
            Swatch::Line(SENSITIVITY),
            "|S| = |1/(1 + L)|, sampled".into(),
        ));
        entries.push((
            Swatch::Line(COMPLEMENTARY),
            "|T| = |L/(1 + L)|, sampled".into(),
        ));
        entries.push((
            Swatch::Line(NYQUIST_LIMIT),
            format!("Nyquist limit π/Ts = {} rad/s", num(r.nyquist_limit)),
        ));
        entries.push((Swatch::Line(LEVEL), "0 dB, −180° (+ k·360°)".into()));
        entries.extend(margin_entries(&m));
        side_legend(&legend, P, "Legend", &entries)
    })
}

/// The Nyquist plot: L(e^{jωTs}) for ω > 0 (and its mirror image for ω < 0, faint) in the
/// complex plane with equal scales, zoomed around −1 (the window holds the unit circle, the
/// Ms circle and the part of L within 2.5 of −1; the far branches are clipped), with the
/// critical point, the unit circle, the Ms circle (centre −1, radius 1/Ms) and the margins:
/// −1/GM on the real axis, the unit-circle point of the PM, the point of L nearest −1.
pub fn nyquist_svg(r: &LoopResponse<'_>) -> Result<String, PlotError> {
    const P: &str = "Nyquist plot";
    let e = draw_err(P);
    let n = r.omega.len().min(r.sampled.len());
    let m = r.marks;
    let ms = m
        .sensitivity_peak
        .map(|s| s.value)
        .filter(|v| v.is_finite() && *v > 0.0);
    // The window: unit circle, Ms circle, −1/GM and the curve near −1.
    let (mut x0, mut x1, mut y0, mut y1) = (-1.0_f64, 1.0_f64, -1.0_f64, 1.0_f64);
    let mut grow = |p: ReIm| {
        x0 = x0.min(p.0);
        x1 = x1.max(p.0);
        y0 = y0.min(p.1);
        y1 = y1.max(p.1);
    };
    if let Some(ms) = ms {
        grow((-1.0 - 1.0 / ms, -1.0 / ms));
        grow((-1.0 + 1.0 / ms, 1.0 / ms));
    }
    for l in &r.sampled[..n] {
        if l.0.is_finite() && l.1.is_finite() && (l.0 + 1.0).hypot(l.1) < 2.5 {
            grow(*l);
            grow((l.0, -l.1));
        }
    }
    let pad = 0.08 * (x1 - x0).max(y1 - y0);
    let (mut xr, mut yr) = ((x0 - pad)..(x1 + pad), (y0 - pad)..(y1 + pad));
    // Equal scales: widen the narrower range to the plotting area's ratio.
    let frame = Frame {
        caption_size: 20,
        ..Frame::page(60)
    };
    let ratio = f64::from(CHART_WIDTH - 2 * frame.margin - frame.y_labels)
        / f64::from(FREQUENCY_SIZE.1 - 2 * frame.margin - frame.x_labels - 2 * frame.caption_size);
    (xr, yr) = equal_aspect(xr, yr, ratio);
    let circle = |c: ReIm, radius: f64| -> Vec<(f64, f64)> {
        (0..=180)
            .map(|i| {
                let a = 2.0 * PI * f64::from(i) / 180.0;
                (c.0 + radius * a.cos(), c.1 + radius * a.sin())
            })
            .collect()
    };
    let positive: Vec<(f64, f64)> = r.sampled[..n].to_vec();
    let negative: Vec<(f64, f64)> = positive.iter().map(|p| (p.0, -p.1)).collect();
    let continuous: Option<Vec<(f64, f64)>> = r.continuous.map(|c| c.to_vec());
    let (re, im): (Vec<f64>, Vec<f64>) = positive.iter().copied().unzip();

    svg_sized(P, FREQUENCY_SIZE, |root| {
        let (area, legend) = root.split_horizontally(CHART_WIDTH);
        let mut chart = frame
            .builder(&area, &format!("Nyquist plot, {}", r.name))
            .build_cartesian_2d(xr.clone(), yr.clone())
            .map_err(&e)?;
        mesh(&mut chart, "Re L", "Im L").draw().map_err(&e)?;
        // (points, style, dashed), each clipped to the window.
        let mut lines: Vec<StyledLine> = Vec::new();
        let mut add = |pts: &[(f64, f64)], style: LineStyle| {
            for part in clip_polyline(pts, &xr, &yr) {
                lines.push((part, style));
            }
        };
        let axis = LineStyle::solid(BLACK, 1).faint(0.4);
        add(&[(xr.start, 0.0), (xr.end, 0.0)], axis);
        add(&[(0.0, yr.start), (0.0, yr.end)], axis);
        add(&circle((0.0, 0.0), 1.0), UNIT_CIRCLE);
        if let Some(ms) = ms {
            add(&circle((-1.0, 0.0), 1.0 / ms), MS_CIRCLE);
        }
        if let Some(c) = &continuous {
            add(c, CONTINUOUS);
        }
        add(&negative, MIRROR);
        add(&positive, SAMPLED);
        let nearest = m.sensitivity_peak.filter(|_| n > 0).map(|s| {
            let at = |v: &[f64]| at_frequency(&r.omega[..n], v, s.omega);
            (at(&re), at(&im))
        });
        if let Some(l) = nearest {
            add(&[(-1.0, 0.0), l], LineStyle::solid(SECOND, 1));
        }
        for (part, style) in lines {
            style.draw(&mut chart, part, P)?;
        }
        // Direction of increasing ω: an arrowhead half-way along each visible part, pointing
        // from 8 px before to 8 px after (in pixels on the root area, which starts at the
        // picture's origin).
        for part in clip_polyline(&positive, &xr, &yr) {
            let px: Vec<(f64, f64)> = part
                .iter()
                .map(|p| {
                    let q = chart.plotting_area().map_coordinate(p);
                    (f64::from(q.0), f64::from(q.1))
                })
                .collect();
            let mut along = vec![0.0];
            for w in px.windows(2) {
                let last = along[along.len() - 1];
                along.push(last + (w[1].0 - w[0].0).hypot(w[1].1 - w[0].1));
            }
            let half = along[along.len() - 1] / 2.0;
            if half < 20.0 {
                continue;
            }
            let at = |d: f64| px[along.partition_point(|&a| a < d).min(px.len() - 1)];
            let (a, tip) = (at(half - 8.0), at(half + 8.0));
            let len = (tip.0 - a.0).hypot(tip.1 - a.1);
            if len > 0.0 {
                let (ux, uy) = ((tip.0 - a.0) / len, (tip.1 - a.1) / len);
                let corner = |s: f64, t: f64| {
                    (
                        (tip.0 + s * ux - t * uy).round() as i32,
                        (tip.1 + s * uy + t * ux).round() as i32,
                    )
                };
                let head = vec![corner(0.0, 0.0), corner(-14.0, 6.0), corner(-14.0, -6.0)];
                root.draw(&Polygon::new(head, ACTUAL.filled()))
                    .map_err(&e)?;
            }
        }
        chart
            .draw_series([Cross::new((-1.0, 0.0), 8, SECOND.stroke_width(3))])
            .map_err(&e)?;
        if let Some(g) = m.gain_margin {
            chart
                .draw_series([Circle::new((-1.0 / g.value, 0.0), 5, BLACK.filled())])
                .map_err(&e)?;
        }
        if let Some(g) = m.lower_gain_margin {
            let x = -1.0 / g.value;
            if xr.contains(&x) {
                chart
                    .draw_series([Circle::new((x, 0.0), 6, BLACK.stroke_width(2))])
                    .map_err(&e)?;
            }
        }
        if let Some(p) = m.phase_margin {
            let a = (p.value - 180.0).to_radians();
            chart
                .draw_series([Circle::new((a.cos(), a.sin()), 5, FOURTH.filled())])
                .map_err(&e)?;
        }
        if let Some(l) = nearest {
            chart
                .draw_series([Circle::new(l, 7, SECOND.stroke_width(2))])
                .map_err(&e)?;
        }

        let mut entries: Vec<Entry> = vec![
            (
                Swatch::Line(SAMPLED),
                "L(e^(jωTs)), sampled, ω from the lowest frequency to π/Ts (arrows: ω increasing)"
                    .into(),
            ),
            (Swatch::Line(MIRROR), "its mirror image (ω < 0)".into()),
        ];
        if continuous.is_some() {
            entries.push((
                Swatch::Line(CONTINUOUS),
                "L(jω), continuous time (no sampling)".into(),
            ));
        }
        entries.push((Swatch::Cross(SECOND), "critical point −1".into()));
        entries.push((Swatch::Line(UNIT_CIRCLE), "unit circle |L| = 1".into()));
        if let Some(ms) = ms {
            entries.push((
                Swatch::Line(MS_CIRCLE),
                format!("Ms circle: centre −1, radius 1/Ms = {}", num(1.0 / ms)),
            ));
        }
        entries.extend(margin_entries(&m));
        entries.push((
            Swatch::Note,
            "window zoomed around −1; L beyond it is clipped".into(),
        ));
        side_legend(&legend, P, "Legend", &entries)
    })
}
