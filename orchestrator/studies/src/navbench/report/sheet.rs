//! `contact_sheet.svg`: one panel per world, its obstacles (movers at their start, with their
//! velocity or path), start, goal, optimal path and every run's travelled path.
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use super::super::{GeneratedWorld, NavbenchError, NavbenchReport, RunRecord};
use fopid_cosim::plot::{OBSTACLE_COLOR, WALL_COLOR, decimated_indices};
use fopid_navigation::MapSource;

const PANEL: (u32, u32) = (260, 230);
const COLUMNS: u32 = 8;
const HEADER: u32 = 48;
const OK: RGBColor = RGBColor(30, 150, 60);
const FAIL: RGBColor = RGBColor(210, 40, 40);
const OPTIMAL: RGBColor = RGBColor(70, 70, 70);
const START: RGBColor = RGBColor(40, 90, 200);
const MOVER: RGBColor = RGBColor(150, 60, 190);

fn draw_err<E: std::fmt::Debug>(e: E) -> NavbenchError {
    NavbenchError::Draw(format!("{e:?}"))
}

/// Every k-th point so that at most `max` remain (the last one kept), as the plots thin.
fn thinned(points: &[[f64; 2]], max: usize) -> Vec<(f64, f64)> {
    decimated_indices(points.len(), max)
        .map(|i| (points[i][0], points[i][1]))
        .collect()
}

/// The movers of `world` at their start, each with its waypoint path or 1 s of its velocity.
fn movers(
    chart: &mut ChartContext<'_, SVGBackend<'_>, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    world: &GeneratedWorld,
    px_per_m: f64,
) -> Result<(), NavbenchError> {
    use rapier_world::{Motion, Obstacle};
    for o in &world.movers {
        let c = o.center();
        let line: Vec<(f64, f64)> = match o.motion() {
            Some(Motion::Waypoints { points, .. }) => std::iter::once(c)
                .chain(points.iter().copied())
                .map(|p| (p[0], p[1]))
                .collect(),
            Some(Motion::ConstantVelocity { velocity: v }) => {
                vec![(c[0], c[1]), (c[0] + v[0], c[1] + v[1])]
            }
            _ => Vec::new(),
        };
        if line.len() > 1 {
            chart
                .draw_series(LineSeries::new(line, MOVER.stroke_width(1)))
                .map_err(draw_err)?;
        }
        if let Obstacle::Circle { radius, .. } = o {
            chart
                .draw_series(std::iter::once(Circle::new(
                    (c[0], c[1]),
                    (radius * px_per_m).max(1.0),
                    MOVER.filled(),
                )))
                .map_err(draw_err)?;
        }
    }
    Ok(())
}

fn panel(
    area: &DrawingArea<SVGBackend<'_>, Shift>,
    world: &GeneratedWorld,
    runs: &[&RunRecord],
) -> Result<(), NavbenchError> {
    let verdicts: Vec<String> = runs
        .iter()
        .map(|r| {
            format!(
                "{}:{}",
                &r.mode.name()[..1].to_uppercase(),
                if r.success { "ok" } else { "fail" }
            )
        })
        .collect();
    let caption = format!("{} {}", world.id, verdicts.join(" "));
    let a = world.arena;
    let t = a.wall_thickness;
    let (mut xr, mut yr) = ((a.x_min - t)..(a.x_max + t), (a.y_min - t)..(a.y_max + t));
    // Equal scales: widen the narrower range to the plotting area's ratio.
    let (pw, ph) = (PANEL.0 as f64 - 8.0, PANEL.1 as f64 - 26.0);
    let (w, h) = (xr.end - xr.start, yr.end - yr.start);
    if w / h < pw / ph {
        let grow = 0.5 * (h * pw / ph - w);
        xr = (xr.start - grow)..(xr.end + grow);
    } else {
        let grow = 0.5 * (w * ph / pw - h);
        yr = (yr.start - grow)..(yr.end + grow);
    }
    let px_per_m = pw / (xr.end - xr.start);
    let mut chart = ChartBuilder::on(area)
        .caption(caption, ("sans-serif", 12))
        .margin(4)
        .build_cartesian_2d(xr, yr)
        .map_err(draw_err)?;
    let walls = fopid_cosim::plot::arena_walls(&a);
    chart
        .draw_series(
            walls
                .iter()
                .map(|w| Rectangle::new(*w, WALL_COLOR.filled())),
        )
        .map_err(draw_err)?;
    // Circles as SVG circles (pillar fields have hundreds), the rest as polygons.
    chart
        .draw_series(world.obstacles.iter().filter_map(|o| match o {
            rapier_world::Obstacle::Circle { center, radius, .. } => Some(Circle::new(
                (center[0], center[1]),
                (radius * px_per_m).max(1.0),
                OBSTACLE_COLOR.filled(),
            )),
            _ => None,
        }))
        .map_err(draw_err)?;
    chart
        .draw_series(world.obstacles.iter().filter_map(|o| {
            match o {
                rapier_world::Obstacle::Circle { .. } => None,
                other => Some(Polygon::new(
                    fopid_cosim::plot::outline(other)
                        .into_iter()
                        .map(|p| (p[0], p[1]))
                        .collect::<Vec<_>>(),
                    OBSTACLE_COLOR.filled(),
                )),
            }
        }))
        .map_err(draw_err)?;
    if !world.movers.is_empty() {
        movers(&mut chart, world, px_per_m)?;
    }
    if world.label.optimal_path.len() > 1 {
        chart
            .draw_series(DashedLineSeries::new(
                world.label.optimal_path.iter().map(|p| (p[0], p[1])),
                5,
                3,
                OPTIMAL.stroke_width(1),
            ))
            .map_err(draw_err)?;
    }
    for r in runs {
        let color = if r.success { OK } else { FAIL };
        // Sensed thick, known thin.
        let width = if r.mode == MapSource::Sensed { 2 } else { 1 };
        chart
            .draw_series(LineSeries::new(
                thinned(&r.path, 400),
                color.stroke_width(width),
            ))
            .map_err(draw_err)?;
    }
    chart
        .draw_series(std::iter::once(TriangleMarker::new(
            (world.start.x, world.start.y),
            4,
            START.filled(),
        )))
        .map_err(draw_err)?;
    chart
        .draw_series(std::iter::once(Cross::new(
            (world.goal[0], world.goal[1]),
            4,
            BLACK.stroke_width(2),
        )))
        .map_err(draw_err)?;
    Ok(())
}

/// The text of `contact_sheet.svg`: a header line, then one panel per world (left to right,
/// [`COLUMNS`] per row) with every run of the world drawn over it.
pub fn contact_sheet(report: &NavbenchReport) -> Result<String, NavbenchError> {
    let n = report.worlds.len().max(1) as u32;
    let rows = n.div_ceil(COLUMNS);
    let size = (PANEL.0 * COLUMNS, HEADER + PANEL.1 * rows);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let (head, body) = root.split_vertically(HEADER);
        let style = ("sans-serif", 15).into_font().color(&BLACK);
        head.draw_text(
            &format!(
                "navbench seed {}: {} worlds. Travelled path green = success, red = failure \
                 (sensed map thick, known map thin; caption S/K = sensed/known);",
                report.request.seed,
                report.worlds.len()
            ),
            &style,
            (8, 6),
        )
        .map_err(draw_err)?;
        let legend = "dashed grey = optimal path on the true map; blue triangle = start, black \
                      cross = goal; brown = obstacles.";
        let movers = "; purple = movers at their start (line: waypoint path or 1 s of velocity).";
        let legend = if report.worlds.iter().any(|w| !w.movers.is_empty()) {
            format!("{}{movers}", legend.trim_end_matches('.'))
        } else {
            legend.to_owned()
        };
        head.draw_text(&legend, &style, (8, 26)).map_err(draw_err)?;
        let panels = body.split_evenly((rows as usize, COLUMNS as usize));
        for (world, area) in report.worlds.iter().zip(&panels) {
            let runs: Vec<&RunRecord> =
                report.runs.iter().filter(|r| r.world == world.id).collect();
            panel(area, world, &runs)?;
        }
        root.present().map_err(draw_err)?;
    }
    Ok(svg)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thinning_keeps_the_ends() {
        let pts: Vec<[f64; 2]> = (0..10).map(|i| [i as f64, 0.0]).collect();
        let t = thinned(&pts, 4);
        assert_eq!(t.first(), Some(&(0.0, 0.0)));
        assert_eq!(t.last(), Some(&(9.0, 0.0)));
        assert!(t.len() <= 5);
        assert_eq!(thinned(&pts, 100).len(), 10);
    }
}
