//! The time-series plots of a run: the errors (eq. 18–19), the wheel inputs (eq. 16–17) and
//! the range readings.
use plotters::coord::Shift;
use plotters::prelude::*;

use super::legend::{LineStyle, draw_legend};
use super::scene::WheelInput;
use super::{
    ACTUAL, FOURTH, Frame, PlotError, SECOND, Scene, THIRD, Trajectory, draw_err, mesh,
    padded_range, series, svg_sized, title,
};

/// A named series of (time, value) points in its line style.
type Line<'a> = (&'a str, LineStyle, Vec<(f64, f64)>);

/// A labelled horizontal level drawn across a panel.
type Level = (String, f64, LineStyle);

/// One time-series panel: several named series against time with a y label, and levels.
fn time_panel(
    area: &DrawingArea<SVGBackend<'_>, Shift>,
    plot: &'static str,
    caption: &str,
    y_desc: &str,
    lines: &[Line<'_>],
    levels: &[Level],
) -> Result<(), PlotError> {
    let e = draw_err(plot);
    let xr = padded_range(lines.iter().flat_map(|l| l.2.iter().map(|p| &p.0)));
    let mut yvals: Vec<f64> = lines.iter().flat_map(|l| l.2.iter().map(|p| p.1)).collect();
    yvals.extend(levels.iter().map(|l| l.1));
    let yr = padded_range(&yvals);
    let panel = Frame {
        caption_size: 22,
        margin: 10,
        x_labels: 40,
        y_labels: 75,
    };
    let mut chart = panel
        .builder(area, caption)
        .build_cartesian_2d(xr.start.max(0.0)..xr.end, yr)
        .map_err(&e)?;
    mesh(&mut chart, "time, s", y_desc)
        .light_line_style(WHITE.mix(0.0))
        .draw()
        .map_err(&e)?;
    for (name, style, pts) in lines {
        style.draw(&mut chart, pts.clone(), plot)?.label(*name);
    }
    let (x0, x1) = (xr.start.max(0.0), xr.end);
    for (name, v, style) in levels {
        style
            .draw(&mut chart, vec![(x0, *v), (x1, *v)], plot)?
            .label(name.as_str());
    }
    draw_legend(&mut chart, plot)?;
    Ok(())
}

/// The errors e_v (eq. 18, m/s) and e_θ (eq. 19, rad) over time, two panels, `size` px.
pub fn errors_svg(traj: &Trajectory, scene: &Scene, size: (u32, u32)) -> Result<String, PlotError> {
    const P: &str = "errors.svg";
    svg_sized(P, size, |root| {
        let panels = root.split_evenly((2, 1));
        // (caption, y axis, series name, colour, values) of each panel, top to bottom.
        let errors = [
            (
                title(scene, "Velocity error e_v = v_d - v"),
                "e_v, m/s",
                "e_v",
                ACTUAL,
                &traj.e_v,
            ),
            (
                "Azimuth error e_θ = θ_d - θ".to_owned(),
                "e_θ, rad",
                "e_θ",
                SECOND,
                &traj.e_theta,
            ),
        ];
        for (panel, (caption, y_desc, name, colour, values)) in panels.iter().zip(errors) {
            let line = (
                name,
                LineStyle::solid(colour, 2),
                series(&traj.time, values),
            );
            time_panel(panel, P, &caption, y_desc, &[line], &[])?;
        }
        Ok(())
    })
}

/// The wheel inputs u_r = u_v + u_φ and u_l = u_v − u_φ (eq. 16–17) over time, `size` px:
/// torques in N·m, or voltages in V when the wheels are driven by DC motors
/// ([`Scene::wheel_input`]).
pub fn torques_svg(
    traj: &Trajectory,
    scene: &Scene,
    size: (u32, u32),
) -> Result<String, PlotError> {
    const P: &str = "torques.svg";
    let (what, y_desc) = match scene.wheel_input {
        WheelInput::Torque => ("Wheel torques", "wheel torque u, N·m"),
        WheelInput::Voltage => ("Motor voltages", "motor voltage u, V"),
    };
    svg_sized(P, size, |root| {
        time_panel(
            root,
            P,
            &title(scene, what),
            y_desc,
            &[
                (
                    "u_r (right)",
                    LineStyle::solid(ACTUAL, 2),
                    series(&traj.time, &traj.u_r),
                ),
                (
                    "u_l (left)",
                    LineStyle::solid(SECOND, 2),
                    series(&traj.time, &traj.u_l),
                ),
            ],
            &[],
        )?;
        Ok(())
    })
}

/// The distance levels drawn on the range plot: with a safety margin, for a disc chassis
/// its radius + the margin (a reading below it means the margin is breached); for a box
/// chassis the reading at which the box is within the margin depends on the ray's
/// direction, so both bounds: the inscribed distance (half the shorter side) + margin and
/// the circumscribed one (half the diagonal) + margin.
pub(super) fn range_levels(scene: &Scene) -> Vec<Level> {
    let Some(m) = scene.safety_margin else {
        return Vec::new();
    };
    let style = LineStyle::dashed(BLACK, 1, 8, 5);
    if scene.chassis_is_disc {
        vec![(
            "chassis radius + safety margin".into(),
            scene.chassis_radius + m,
            style,
        )]
    } else {
        vec![
            (
                format!(
                    "box inscribed distance {:.3} m (half its shorter side) + safety margin",
                    scene.chassis_inscribed_radius
                ),
                scene.chassis_inscribed_radius + m,
                style,
            ),
            (
                format!(
                    "box circumscribed distance {:.3} m (half its diagonal) + safety margin",
                    scene.chassis_radius
                ),
                scene.chassis_radius + m,
                LineStyle::dashed(BLACK, 2, 3, 3),
            ),
        ]
    }
}

/// The range readings over time, `size` px: the nearest reading of all rays and the rays
/// closest to front (0), left (+90°) and right (−90°), with [`range_levels`]; `None` when the
/// trajectory has no range columns.
pub fn ranges_svg(
    traj: &Trajectory,
    scene: &Scene,
    size: (u32, u32),
) -> Result<Option<String>, PlotError> {
    const P: &str = "ranges.svg";
    if traj.ranges.is_empty() {
        return Ok(None);
    }
    let nearest: Vec<f64> = (0..traj.len())
        .map(|n| {
            traj.ranges
                .iter()
                .map(|r| r[n])
                .fold(f64::INFINITY, f64::min)
        })
        .collect();
    let mut lines = vec![(
        "nearest (all rays)",
        LineStyle::solid(ACTUAL, 2),
        series(&traj.time, &nearest),
    )];
    // The ray angles come from the scenario; without them (or a count mismatch) only the
    // nearest reading is drawn.
    if scene.ray_angles.len() == traj.ranges.len() {
        let closest = |target: f64| {
            let (i, a) = scene
                .ray_angles
                .iter()
                .enumerate()
                .min_by(|a, b| (a.1 - target).abs().total_cmp(&(b.1 - target).abs()))
                .expect("at least one ray");
            ((a - target).abs() < 0.2).then_some(i)
        };
        use std::f64::consts::FRAC_PI_2;
        for (name, color, target) in [
            ("front", SECOND, 0.0),
            ("left (+90°)", THIRD, FRAC_PI_2),
            ("right (-90°)", FOURTH, -FRAC_PI_2),
        ] {
            if let Some(i) = closest(target) {
                lines.push((
                    name,
                    LineStyle::solid(color, 2),
                    series(&traj.time, &traj.ranges[i]),
                ));
            }
        }
    }
    let levels = range_levels(scene);
    svg_sized(P, size, |root| {
        time_panel(
            root,
            P,
            &title(scene, "Range readings (from the robot centre)"),
            "range, m",
            &lines,
            &levels,
        )?;
        Ok(())
    })
    .map(Some)
}
