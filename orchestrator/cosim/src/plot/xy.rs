//! The XY plot of a run: the paths, the scene and the contacts, with the legend in a strip to
//! the right of the plotting area so that it never covers the robot's path.
use plotters::prelude::*;

use super::legend::{Entry, LineStyle, Swatch, side_legend};
use super::{
    ACTUAL, FOURTH, Frame, MAP, MAX_POINTS, OBSTACLE_COLOR, PlotError, REFERENCE, SECOND, Scene,
    THIRD, TOUCH, Trajectory, WALL_COLOR, decimated_indices, draw_err, equal_aspect, mesh, outline,
    padded_range, scene, series, svg_sized, title,
};

/// The legend strip's width in a picture `width` px wide.
fn legend_width(width: u32) -> u32 {
    (width * 3 / 10).clamp(160, 320).min(width / 2)
}

/// The contact entry's label: for a disc chassis the contacts themselves; for a box the count
/// of times its enclosing disc came within touching distance, which the box itself may not
/// have done.
pub(super) fn contact_label(scene: &Scene, n: usize) -> String {
    if scene.chassis_is_disc {
        format!("contact points ({n})")
    } else {
        format!(
            "{n} times the box's enclosing disc came within touching distance of an obstacle \
             or wall (the box itself may not have touched)"
        )
    }
}

/// The XY plot, `size` px: reference path (dashed), actual path, obstacles and walls, contact
/// points, start and goal, with equal scales on both axes; the legend beside the chart.
pub fn xy_svg(
    traj: &Trajectory,
    scene: &Scene,
    navigation: Option<&fopid_navigation::NavigationRecord>,
    size: (u32, u32),
) -> Result<String, PlotError> {
    const P: &str = "xy.svg";
    let e = draw_err(P);
    // The reference path: start → waypoints for path planning, else the ideal robot's path.
    let reference: Vec<(f64, f64)> = match &scene.waypoints {
        Some(w) => std::iter::once(scene.start)
            .chain(w.iter().copied())
            .map(|p| (p[0], p[1]))
            .collect(),
        None => decimated_indices(traj.len(), MAX_POINTS)
            .map(|i| (traj.x_ref[i], traj.y_ref[i]))
            .filter(|(a, b)| a.is_finite() && b.is_finite())
            .collect(),
    };
    let actual = series(&traj.x, &traj.y);
    let contacts = scene.contact_points(&traj.x, &traj.y, TOUCH);
    let outlines: Vec<Vec<[f64; 2]>> = scene.obstacles.iter().map(outline).collect();

    // Data bounds: paths, obstacles, goal; the arena only if the robot got near its walls.
    let mut xs: Vec<f64> = reference.iter().chain(&actual).map(|p| p.0).collect();
    let mut ys: Vec<f64> = reference.iter().chain(&actual).map(|p| p.1).collect();
    for p in outlines.iter().flatten() {
        xs.push(p[0]);
        ys.push(p[1]);
    }
    xs.push(scene.start[0]);
    ys.push(scene.start[1]);
    if let Some((g, _)) = scene.goal {
        xs.push(g[0]);
        ys.push(g[1]);
    }
    let (mut xr, mut yr) = (padded_range(&xs), padded_range(&ys));
    let frame = Frame::page(60);
    let chart_width = size.0 - legend_width(size.0);
    // Equal aspect: widen the narrower range to the plotting area's ratio.
    let plot_w = chart_width
        .saturating_sub(2 * frame.margin + frame.y_labels)
        .max(1);
    let plot_h = size
        .1
        .saturating_sub(2 * frame.margin + frame.x_labels + 2 * frame.caption_size)
        .max(1);
    (xr, yr) = equal_aspect(xr, yr, f64::from(plot_w) / f64::from(plot_h));

    let reference_style = LineStyle::dashed(REFERENCE, 2, 8, 5);
    let replan_style = LineStyle::solid(FOURTH, 1).faint(0.35);
    let plan_style = LineStyle::solid(FOURTH, 2);
    let actual_style = LineStyle::solid(ACTUAL, 2);
    let mut entries: Vec<Entry> = Vec::new();
    svg_sized(P, size, |root| {
        let (area, legend) = root.split_horizontally(chart_width);
        let mut chart = frame
            .builder(&area, &title(scene, "Path"))
            .build_cartesian_2d(xr.clone(), yr.clone())
            .map_err(&e)?;
        mesh(&mut chart, "x, m", "y, m")
            .light_line_style(WHITE.mix(0.0))
            .draw()
            .map_err(&e)?;

        if let Some(a) = &scene.arena {
            let walls = scene::arena_walls(a);
            chart
                .draw_series(
                    walls
                        .iter()
                        .map(|w| Rectangle::new(*w, WALL_COLOR.filled())),
                )
                .map_err(&e)?;
            entries.push((Swatch::Area(WALL_COLOR.to_rgba()), "arena walls".into()));
        }
        if let Some(nav) = navigation {
            let h = 0.5 * nav.final_map.resolution;
            chart
                .draw_series(nav.final_map.occupied.iter().map(|c| {
                    Rectangle::new(
                        [(c[0] - h, c[1] - h), (c[0] + h, c[1] + h)],
                        MAP.mix(0.5).filled(),
                    )
                }))
                .map_err(&e)?;
            entries.push((
                Swatch::Area(MAP.mix(0.5)),
                format!("final {} map (occupied cells)", nav.map),
            ));
        }
        if !outlines.is_empty() {
            chart
                .draw_series(outlines.iter().map(|o| {
                    Polygon::new(
                        o.iter().map(|p| (p[0], p[1])).collect::<Vec<_>>(),
                        OBSTACLE_COLOR.mix(0.6).filled(),
                    )
                }))
                .map_err(&e)?;
            entries.push((Swatch::Area(OBSTACLE_COLOR.mix(0.6)), "obstacles".into()));
        }
        reference_style.draw(&mut chart, reference.clone(), P)?;
        entries.push((
            Swatch::Line(reference_style),
            if scene.waypoints.is_some() {
                "reference path (waypoints)"
            } else {
                "reference path (ideal robot)"
            }
            .into(),
        ));
        if let Some(nav) = navigation {
            let line = |p: &fopid_navigation::PlanRecord| -> Vec<(f64, f64)> {
                p.points.iter().map(|q| (q[0], q[1])).collect()
            };
            if nav.plans.len() > 1 {
                for p in &nav.plans[1..] {
                    replan_style.draw(&mut chart, line(p), P)?;
                }
                entries.push((
                    Swatch::Line(replan_style),
                    format!("replans ({})", nav.plans.len() - 1),
                ));
            }
            if let Some(first) = nav.plans.first() {
                plan_style.draw(&mut chart, line(first), P)?;
                entries.push((
                    Swatch::Line(plan_style),
                    format!("first plan ({:.2} m)", first.length),
                ));
            }
        }
        actual_style.draw(&mut chart, actual.clone(), P)?;
        entries.push((Swatch::Line(actual_style), "actual path".into()));
        if let Some((g, tol)) = scene.goal {
            let ring: Vec<(f64, f64)> = (0..=48)
                .map(|i| {
                    let a = std::f64::consts::TAU * i as f64 / 48.0;
                    (g[0] + tol * a.cos(), g[1] + tol * a.sin())
                })
                .collect();
            chart
                .draw_series(LineSeries::new(ring, BLACK.stroke_width(1)))
                .map_err(&e)?;
            chart
                .draw_series(std::iter::once(Cross::new(
                    (g[0], g[1]),
                    8,
                    BLACK.stroke_width(3),
                )))
                .map_err(&e)?;
            entries.push((Swatch::Cross(BLACK), format!("goal (within {tol} m)")));
        }
        chart
            .draw_series(std::iter::once(TriangleMarker::new(
                (scene.start[0], scene.start[1]),
                9,
                THIRD.filled(),
            )))
            .map_err(&e)?;
        entries.push((Swatch::Triangle(THIRD), "start".into()));
        chart
            .draw_series(
                contacts
                    .iter()
                    .map(|p| Circle::new((p[0], p[1]), 6, SECOND.filled())),
            )
            .map_err(&e)?;
        entries.push((Swatch::Dot(SECOND, 6), contact_label(scene, contacts.len())));
        side_legend(&legend, P, "Legend", &entries)
    })
}
