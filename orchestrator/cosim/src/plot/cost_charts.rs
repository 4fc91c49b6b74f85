//! Charts of costs (ISE, eq. 27–28) on a log scale: the PSO convergence of a run, the best
//! cost of several runs, and the Monte-Carlo draws' distribution.
use plotters::coord::types::RangedCoordu32;
use plotters::prelude::*;

use super::legend::{LineStyle, draw_legend};
use super::ticks::LogAxis;
use super::{
    ACTUAL, ConvergenceRow, Frame, PlotError, REFERENCE, SECOND, SIZE, draw_err, mesh, svg_of,
    svg_sized,
};

/// A chart of cost per PSO iteration: iterations 0 to `last` + 1, cost on a log scale.
type LogCostChart<'a, 'b> = ChartContext<'a, SVGBackend<'b>, Cartesian2d<RangedCoordu32, LogAxis>>;

/// The points `(iteration, cost(row))` of the rows whose cost is finite and positive (a log
/// scale shows no other).
fn cost_points(rows: &[ConvergenceRow], cost: impl Fn(&ConvergenceRow) -> f64) -> Vec<(u32, f64)> {
    rows.iter()
        .map(|r| (r.iteration.round() as u32, cost(r)))
        .filter(|&(_, v)| v.is_finite() && v > 0.0)
        .collect()
}

/// An SVG of one [`LogCostChart`] of `size` px with its mesh drawn: the y axis spans the
/// costs `lo`..`hi` with a margin (a factor 1.5 each way; up to 10 `lo` when all costs are
/// equal), its label area as wide as its tick labels need; `draw` adds the series, then the
/// legend is drawn.
#[allow(clippy::too_many_arguments)]
fn log_cost_svg(
    plot: &'static str,
    size: (u32, u32),
    caption: &str,
    y_desc: &str,
    last: u32,
    lo: f64,
    hi: f64,
    draw: impl FnOnce(&mut LogCostChart<'_, '_>) -> Result<(), PlotError>,
) -> Result<String, PlotError> {
    let e = draw_err(plot);
    let (lo, hi) = (lo / 1.5, if hi > lo { hi * 1.5 } else { lo * 10.0 });
    let y = LogAxis::new(lo..hi);
    svg_sized(plot, size, |root| {
        let mut chart = Frame::page(y.label_room(15))
            .builder(root, caption)
            .build_cartesian_2d(0u32..last + 1, y)
            .map_err(&e)?;
        mesh(&mut chart, "iteration", y_desc).draw().map_err(&e)?;
        draw(&mut chart)?;
        draw_legend(&mut chart, plot)?;
        Ok(())
    })
}

/// PSO convergence: best and mean cost (ISE, eq. 27–28) per iteration on a log scale, `size`
/// px; rows without a finite positive value are skipped.
pub fn convergence_svg(
    rows: &[ConvergenceRow],
    caption: &str,
    size: (u32, u32),
) -> Result<String, PlotError> {
    const P: &str = "convergence.svg";
    let e = draw_err(P);
    let best = cost_points(rows, |r| r.best);
    let mean = cost_points(rows, |r| r.mean);
    if best.is_empty() && mean.is_empty() {
        return Err(PlotError::Data {
            origin: "convergence.csv".into(),
            message: "no iteration has a finite cost to plot".into(),
        });
    }
    let (mut lo, mut hi) = (f64::INFINITY, 0.0_f64);
    for p in best.iter().chain(&mean) {
        lo = lo.min(p.1);
        hi = hi.max(p.1);
    }
    let last = rows.iter().map(|r| r.iteration).fold(1.0, f64::max).round() as u32;
    let y_desc = "cost ISE_v + ISE_θ (log scale)";
    log_cost_svg(P, size, caption, y_desc, last, lo, hi, |chart| {
        for (points, color, width, label) in [
            (&mean, SECOND, 2, "iteration mean (completed runs)"),
            (&best, ACTUAL, 3, "global best"),
        ] {
            LineStyle::solid(color, width)
                .draw(chart, points.clone(), P)?
                .label(label);
        }
        chart
            .draw_series(best.iter().map(|p| Circle::new(*p, 3, ACTUAL.filled())))
            .map_err(&e)?;
        Ok(())
    })
}

/// Best cost (ISE, eq. 27–28) per iteration of several PSO runs on one log-scale chart:
/// `(label, primary, rows)` per run; primary runs (FOPID) are drawn in blue, the others
/// (integer PID) in red.
pub fn best_cost_comparison_svg(
    runs: &[(String, bool, Vec<ConvergenceRow>)],
    caption: &str,
) -> Result<String, PlotError> {
    const P: &str = "best-cost comparison";
    let curves: Vec<Vec<(u32, f64)>> = runs
        .iter()
        .map(|(_, _, rows)| cost_points(rows, |r| r.best))
        .collect();
    let (mut lo, mut hi, mut last) = (f64::INFINITY, 0.0_f64, 1u32);
    for &(iteration, best) in curves.iter().flatten() {
        lo = lo.min(best);
        hi = hi.max(best);
        last = last.max(iteration);
    }
    if !lo.is_finite() {
        return Err(PlotError::Data {
            origin: caption.to_owned(),
            message: "no run has a finite best cost to plot".into(),
        });
    }
    let y_desc = "best cost ISE_v + ISE_θ (log scale)";
    log_cost_svg(P, SIZE, caption, y_desc, last, lo, hi, |chart| {
        let (mut first_primary, mut first_other) = (true, true);
        for ((label, primary, _), pts) in runs.iter().zip(curves) {
            let color = if *primary { ACTUAL } else { SECOND };
            let s = LineStyle::solid(color, 2).draw(chart, pts, P)?;
            let first = if *primary {
                &mut first_primary
            } else {
                &mut first_other
            };
            if std::mem::take(first) {
                let name = label.split(" seed").next().unwrap_or(label).to_owned();
                s.label(format!("{name} (one line per seed)"));
            }
        }
        Ok(())
    })
}

/// The Monte-Carlo robustness plot ([`fopid_studies::loop_robustness`]): the empirical distribution
/// of the draws' ISE (eq. 27–28; fraction of draws with ISE ≤ x, log x), passing draws as
/// dots, failed draws as crosses, the nominal ISE as a vertical dashed line.
pub fn robustness_svg(
    draws: &[(f64, bool)],
    nominal: f64,
    caption: &str,
) -> Result<String, PlotError> {
    const P: &str = "robustness";
    let e = draw_err(P);
    let mut sorted: Vec<(f64, bool)> = draws
        .iter()
        .copied()
        .filter(|(ise, _)| ise.is_finite() && *ise > 0.0)
        .collect();
    sorted.sort_by(|a, b| a.0.total_cmp(&b.0));
    let values = sorted
        .iter()
        .map(|d| d.0)
        .chain([nominal])
        .filter(|v| v.is_finite() && *v > 0.0);
    let (lo, hi) = values.fold((f64::INFINITY, 0.0_f64), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    if !lo.is_finite() {
        return Err(PlotError::Data {
            origin: caption.to_owned(),
            message: "no draw has a finite positive ISE to plot".into(),
        });
    }
    let (lo, hi) = (lo / 1.2, if hi > lo { hi * 1.2 } else { lo * 10.0 });
    let n = sorted.len().max(1) as f64;
    svg_of(P, |root| {
        let frame = Frame {
            caption_size: 20,
            ..Frame::page(70)
        };
        let mut chart = frame
            .builder(root, caption)
            .build_cartesian_2d(LogAxis::new(lo..hi), 0.0..1.05)
            .map_err(&e)?;
        let x_desc = "ISE_v + ISE_θ of a draw (log scale)";
        mesh(&mut chart, x_desc, "fraction of draws with ISE ≤ x")
            .draw()
            .map_err(&e)?;
        let cdf = |k: usize| (k + 1) as f64 / n;
        chart
            .draw_series(LineSeries::new(
                sorted.iter().enumerate().map(|(k, d)| (d.0, cdf(k))),
                ACTUAL.stroke_width(1),
            ))
            .map_err(&e)?;
        chart
            .draw_series(
                sorted
                    .iter()
                    .enumerate()
                    .filter(|(_, d)| d.1)
                    .map(|(k, d)| Circle::new((d.0, cdf(k)), 4, ACTUAL.filled())),
            )
            .map_err(&e)?
            .label("passed")
            .legend(|(x, y)| Circle::new((x + 10, y), 4, ACTUAL.filled()));
        chart
            .draw_series(
                sorted
                    .iter()
                    .enumerate()
                    .filter(|(_, d)| !d.1)
                    .map(|(k, d)| Cross::new((d.0, cdf(k)), 6, SECOND.stroke_width(2))),
            )
            .map_err(&e)?
            .label("failed (diverged, collided or goal missed)")
            .legend(|(x, y)| Cross::new((x + 10, y), 6, SECOND.stroke_width(2)));
        if nominal.is_finite() && nominal > 0.0 {
            LineStyle::dashed(REFERENCE, 2, 6, 4)
                .draw(&mut chart, vec![(nominal, 0.0), (nominal, 1.05)], P)?
                .label("nominal parameters");
        }
        draw_legend(&mut chart, P)
    })
}
