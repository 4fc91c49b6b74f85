//! Plots of a run (plotters, SVG): the XY path, errors, wheel inputs, range readings and the
//! PSO convergence.
//!
//! plotters is built without any font feature (no `ttf`/font-kit, no `ab_glyph`), so nothing
//! looks up system fonts: the SVG backend writes `<text>` elements (font-family `sans-serif`)
//! and lays them out with plotters' built-in size estimate (0.7 em per character). The files
//! therefore render on a machine with no fonts at all; the viewer picks the font.
//!
//! | file | what |
//! |---|---|
//! | `xy.svg` | reference path, actual path, obstacles and walls, contact points, start, goal |
//! | `errors.svg` | e_v (eq. 18) and e_θ (eq. 19) over time |
//! | `torques.svg` | wheel inputs u_r, u_l (eq. 16–17) over time |
//! | `ranges.svg` | range readings over time (nearest of all rays, front, left, right) |
//! | `convergence.svg` | PSO best and mean cost (ISE, eq. 27–28) per iteration, log scale |
//!
//! A loop's frequency-domain pictures (Bode diagram, Nyquist plot) are drawn by [`bode_svg`]
//! and [`nyquist_svg`] from numbers the robustness study computes.
mod cost_charts;
mod curves;
mod data;
mod frequency;
mod scene;

use std::ops::Range;
use std::path::{Path, PathBuf};

use plotters::coord::ranged1d::ValueFormatter;
use plotters::coord::{CoordTranslate, Shift};
use plotters::prelude::*;

pub use cost_charts::{best_cost_comparison_svg, convergence_svg, robustness_svg};
pub use curves::{ReIm, clip_polyline, unwrapped_phase_deg};
use data::data_error;
pub use data::{ConvergenceRow, Trajectory, convergence_from_csv, numeric_columns, numeric_rows};
pub use frequency::{LoopResponse, MarginMarks, Mark, bode_svg, nyquist_svg};
pub use scene::{Scene, arena_walls, box_corners, obstacle_distance, outline};

/// Why a plot could not be made; the message names the file or the data at fault.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// A CSV could not be used.
    #[error("{origin}: {message}")]
    Data {
        /// The file (or label) the data came from.
        origin: String,
        /// What is wrong.
        message: String,
    },
    /// plotters failed while drawing.
    #[error("drawing {plot}: {message}")]
    Draw {
        /// The plot being drawn.
        plot: &'static str,
        /// plotters' error.
        message: String,
    },
    /// Reading or writing a file failed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
}

/// Plot size in pixels (SVG user units).
const SIZE: (u32, u32) = (960, 720);
/// At most this many points per series (longer series are decimated evenly).
const MAX_POINTS: usize = 4000;
/// Touch tolerance of the contact points, m (the world's `TOUCH_TOLERANCE`).
const TOUCH: f64 = rapier_world::TOUCH_TOLERANCE;

const REFERENCE: RGBColor = RGBColor(90, 90, 90);
const ACTUAL: RGBColor = RGBColor(31, 119, 180);
const SECOND: RGBColor = RGBColor(214, 39, 40);
const THIRD: RGBColor = RGBColor(44, 160, 44);
const FOURTH: RGBColor = RGBColor(148, 103, 189);
/// Fill colour of obstacles, in these plots and in the navbench contact sheet.
pub const OBSTACLE_COLOR: RGBColor = RGBColor(160, 110, 60);
/// Fill colour of arena walls, in these plots and in the navbench contact sheet.
pub const WALL_COLOR: RGBColor = RGBColor(70, 70, 70);
const MAP: RGBColor = RGBColor(120, 120, 120);

fn draw_err<E: std::fmt::Debug>(plot: &'static str) -> impl Fn(E) -> PlotError {
    move |e| PlotError::Draw {
        plot,
        message: format!("{e:?}"),
    }
}

/// Every k-th of the indices 0..n so that at most `max` remain (the last one always kept):
/// how the plots thin a long series (with `max` = 4000).
pub fn decimated_indices(n: usize, max: usize) -> impl Iterator<Item = usize> {
    let k = n.div_ceil(max).max(1);
    (0..n)
        .step_by(k)
        .chain((n > 0 && !(n - 1).is_multiple_of(k)).then_some(n - 1))
}

fn series(t: &[f64], y: &[f64]) -> Vec<(f64, f64)> {
    decimated_indices(t.len().min(y.len()), MAX_POINTS)
        .map(|i| (t[i], y[i]))
        .filter(|(a, b)| a.is_finite() && b.is_finite())
        .collect()
}

/// [min, max] of the finite values, padded by 5 % (a degenerate range is widened by ±1).
fn padded_range<'a>(values: impl IntoIterator<Item = &'a f64>) -> Range<f64> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for &v in values {
        if v.is_finite() {
            lo = lo.min(v);
            hi = hi.max(v);
        }
    }
    if !lo.is_finite() {
        return -1.0..1.0;
    }
    let pad = if hi > lo { 0.05 * (hi - lo) } else { 1.0 };
    (lo - pad)..(hi + pad)
}

/// The ranges `x`, `y` with the narrower one widened about its centre so that
/// width / height = `ratio` (the plotting area's, in pixels): equal scales on both axes.
fn equal_aspect(mut x: Range<f64>, mut y: Range<f64>, ratio: f64) -> (Range<f64>, Range<f64>) {
    let (w, h) = (x.end - x.start, y.end - y.start);
    if w / h < ratio {
        let grow = 0.5 * (h * ratio - w);
        x = (x.start - grow)..(x.end + grow);
    } else {
        let grow = 0.5 * (w / ratio - h);
        y = (y.start - grow)..(y.end + grow);
    }
    (x, y)
}

fn title(scene: &Scene, what: &str) -> String {
    format!("{what} - {} ({:?} plant)", scene.name, scene.plant)
        .replace("Paper plant", "paper plant")
}

/// The caption's font size and the chart's margin and label areas, px.
#[derive(Debug, Clone, Copy)]
struct Frame {
    caption_size: u32,
    margin: u32,
    x_labels: u32,
    y_labels: u32,
}

impl Frame {
    /// The frame of a whole-page chart with a y label area of `y_labels` px (to fit the
    /// chart's tick labels).
    const fn page(y_labels: u32) -> Frame {
        Frame {
            caption_size: 24,
            margin: 12,
            x_labels: 45,
            y_labels,
        }
    }

    /// A chart builder on `area` with this frame and `caption`.
    fn builder<'a, 'b>(
        self,
        area: &'a DrawingArea<SVGBackend<'b>, Shift>,
        caption: &str,
    ) -> ChartBuilder<'a, 'static, SVGBackend<'b>> {
        let mut builder = ChartBuilder::on(area);
        builder
            .caption(caption, ("sans-serif", self.caption_size))
            .margin(self.margin)
            .x_label_area_size(self.x_labels)
            .y_label_area_size(self.y_labels);
        builder
    }
}

/// The mesh of `chart` with the house label and axis-description fonts and these axis
/// descriptions; the caller adds its own settings and draws it.
fn mesh<'a, 'c, 'b, X, Y, XT, YT>(
    chart: &'c mut ChartContext<'a, SVGBackend<'b>, Cartesian2d<X, Y>>,
    x_desc: &str,
    y_desc: &str,
) -> plotters::chart::MeshStyle<'a, 'c, X, Y, SVGBackend<'b>>
where
    X: Ranged<ValueType = XT> + ValueFormatter<XT>,
    Y: Ranged<ValueType = YT> + ValueFormatter<YT>,
{
    let mut mesh = chart.configure_mesh();
    mesh.label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 17))
        .x_desc(x_desc)
        .y_desc(y_desc);
    mesh
}

fn legend_line(color: RGBColor) -> impl Fn((i32, i32)) -> PathElement<(i32, i32)> {
    move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
}

/// An SVG document of [`SIZE`] on white: `draw` fills the drawing area, then it is presented
/// (errors name `plot`).
fn svg_of(
    plot: &'static str,
    draw: impl FnOnce(&DrawingArea<SVGBackend<'_>, Shift>) -> Result<(), PlotError>,
) -> Result<String, PlotError> {
    svg_sized(plot, SIZE, draw)
}

/// [`svg_of`] with a picture of `size` px.
fn svg_sized(
    plot: &'static str,
    size: (u32, u32),
    draw: impl FnOnce(&DrawingArea<SVGBackend<'_>, Shift>) -> Result<(), PlotError>,
) -> Result<String, PlotError> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err(plot))?;
        draw(&root)?;
        root.present().map_err(draw_err(plot))?;
    }
    Ok(svg)
}

/// The XY plot: reference path (dashed), actual path, obstacles and walls, contact points,
/// start and goal, with equal scales on both axes.
pub fn xy_svg(
    traj: &Trajectory,
    scene: &Scene,
    navigation: Option<&fopid_navigation::NavigationRecord>,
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
    // Headroom at the top for the legend box (upper right).
    yr.end += 0.3 * (yr.end - yr.start);
    // Equal aspect: widen the narrower range to the plotting area's ratio (≈ 860 × 600 px).
    let ratio = (SIZE.0 as f64 - 100.0) / (SIZE.1 as f64 - 120.0);
    (xr, yr) = equal_aspect(xr, yr, ratio);

    svg_of(P, |root| {
        let mut chart = Frame::page(60)
            .builder(root, &title(scene, "Path"))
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
                .map_err(&e)?
                .label("arena walls")
                .legend(|(x, y)| {
                    Rectangle::new([(x, y - 5), (x + 20, y + 5)], WALL_COLOR.filled())
                });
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
                .map_err(&e)?
                .label(format!("final {} map (occupied cells)", nav.map))
                .legend(|(x, y)| {
                    Rectangle::new([(x, y - 5), (x + 20, y + 5)], MAP.mix(0.5).filled())
                });
        }
        if !outlines.is_empty() {
            chart
                .draw_series(outlines.iter().map(|o| {
                    Polygon::new(
                        o.iter().map(|p| (p[0], p[1])).collect::<Vec<_>>(),
                        OBSTACLE_COLOR.mix(0.6).filled(),
                    )
                }))
                .map_err(&e)?
                .label("obstacles")
                .legend(|(x, y)| {
                    Rectangle::new(
                        [(x, y - 5), (x + 20, y + 5)],
                        OBSTACLE_COLOR.mix(0.6).filled(),
                    )
                });
        }
        chart
            .draw_series(DashedLineSeries::new(
                reference,
                8,
                5,
                REFERENCE.stroke_width(2),
            ))
            .map_err(&e)?
            .label(if scene.waypoints.is_some() {
                "reference path (waypoints)"
            } else {
                "reference path (ideal robot)"
            })
            .legend(legend_line(REFERENCE));
        if let Some(nav) = navigation {
            let line = |p: &fopid_navigation::PlanRecord| -> Vec<(f64, f64)> {
                p.points.iter().map(|q| (q[0], q[1])).collect()
            };
            if nav.plans.len() > 1 {
                chart
                    .draw_series(
                        nav.plans[1..]
                            .iter()
                            .map(|p| PathElement::new(line(p), FOURTH.mix(0.35).stroke_width(1))),
                    )
                    .map_err(&e)?
                    .label(format!("replans ({})", nav.plans.len() - 1))
                    .legend(legend_line(FOURTH));
            }
            if let Some(first) = nav.plans.first() {
                chart
                    .draw_series(std::iter::once(PathElement::new(
                        line(first),
                        FOURTH.stroke_width(2),
                    )))
                    .map_err(&e)?
                    .label(format!("first plan ({:.2} m)", first.length))
                    .legend(legend_line(FOURTH));
            }
        }
        chart
            .draw_series(LineSeries::new(actual, ACTUAL.stroke_width(2)))
            .map_err(&e)?
            .label("actual path")
            .legend(legend_line(ACTUAL));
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
                .map_err(&e)?
                .label(format!("goal (within {tol} m)"))
                .legend(|(x, y)| Cross::new((x + 10, y), 6, BLACK.stroke_width(3)));
        }
        chart
            .draw_series(std::iter::once(TriangleMarker::new(
                (scene.start[0], scene.start[1]),
                9,
                THIRD.filled(),
            )))
            .map_err(&e)?
            .label("start")
            .legend(|(x, y)| TriangleMarker::new((x + 10, y), 6, THIRD.filled()));
        chart
            .draw_series(
                contacts
                    .iter()
                    .map(|p| Circle::new((p[0], p[1]), 6, SECOND.filled())),
            )
            .map_err(&e)?
            .label(if scene.chassis_is_disc {
                format!("contact points ({})", contacts.len())
            } else {
                format!(
                    "enclosing disc within touch ({}; the box itself may be clear)",
                    contacts.len()
                )
            })
            .legend(|(x, y)| Circle::new((x + 10, y), 5, SECOND.filled()));
        draw_legend(&mut chart, P)?;
        Ok(())
    })
}

/// A named, coloured series of (time, value) points.
type Line<'a> = (&'a str, RGBColor, Vec<(f64, f64)>);

/// One time-series panel: several named series against time with a y label.
fn time_panel(
    area: &DrawingArea<SVGBackend<'_>, Shift>,
    plot: &'static str,
    caption: &str,
    y_desc: &str,
    lines: &[Line<'_>],
    hline: Option<(&str, f64)>,
) -> Result<(), PlotError> {
    let e = draw_err(plot);
    let xr = padded_range(lines.iter().flat_map(|l| l.2.iter().map(|p| &p.0)));
    let mut yvals: Vec<f64> = lines.iter().flat_map(|l| l.2.iter().map(|p| p.1)).collect();
    if let Some((_, v)) = hline {
        yvals.push(v);
    }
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
    for (name, color, pts) in lines {
        chart
            .draw_series(LineSeries::new(pts.iter().copied(), color.stroke_width(2)))
            .map_err(&e)?
            .label(*name)
            .legend(legend_line(*color));
    }
    if let Some((name, v)) = hline {
        let (x0, x1) = (xr.start.max(0.0), xr.end);
        chart
            .draw_series(DashedLineSeries::new(
                [(x0, v), (x1, v)],
                8,
                5,
                BLACK.stroke_width(1),
            ))
            .map_err(&e)?
            .label(name)
            .legend(legend_line(BLACK));
    }
    draw_legend(&mut chart, plot)?;
    Ok(())
}

/// The errors e_v (eq. 18, m/s) and e_θ (eq. 19, rad) over time, two panels.
pub fn errors_svg(traj: &Trajectory, scene: &Scene) -> Result<String, PlotError> {
    const P: &str = "errors.svg";
    svg_of(P, |root| {
        let panels = root.split_evenly((2, 1));
        time_panel(
            &panels[0],
            P,
            &title(scene, "Velocity error e_v = v_d - v"),
            "e_v, m/s",
            &[("e_v", ACTUAL, series(&traj.time, &traj.e_v))],
            None,
        )?;
        time_panel(
            &panels[1],
            P,
            "Azimuth error e_θ = θ_d - θ",
            "e_θ, rad",
            &[("e_θ", SECOND, series(&traj.time, &traj.e_theta))],
            None,
        )?;
        Ok(())
    })
}

/// The wheel inputs u_r = u_v + u_φ and u_l = u_v − u_φ (eq. 16–17) over time.
pub fn torques_svg(traj: &Trajectory, scene: &Scene) -> Result<String, PlotError> {
    const P: &str = "torques.svg";
    svg_of(P, |root| {
        time_panel(
            root,
            P,
            &title(scene, "Wheel torques"),
            "wheel input u, N·m",
            &[
                ("u_r (right)", ACTUAL, series(&traj.time, &traj.u_r)),
                ("u_l (left)", SECOND, series(&traj.time, &traj.u_l)),
            ],
            None,
        )?;
        Ok(())
    })
}

/// The range readings over time: the nearest reading of all rays and the rays closest to
/// front (0), left (+90°) and right (−90°); `None` when the trajectory has no range columns.
pub fn ranges_svg(traj: &Trajectory, scene: &Scene) -> Result<Option<String>, PlotError> {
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
    let mut lines = vec![("nearest (all rays)", ACTUAL, series(&traj.time, &nearest))];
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
                lines.push((name, color, series(&traj.time, &traj.ranges[i])));
            }
        }
    }
    let hline = scene
        .safety_margin
        .map(|m| ("chassis radius + safety margin", scene.chassis_radius + m));
    svg_of(P, |root| {
        time_panel(
            root,
            P,
            &title(scene, "Range readings (from the robot centre)"),
            "range, m",
            &lines,
            hline,
        )?;
        Ok(())
    })
    .map(Some)
}

/// The legend box every chart draws: upper right, on a translucent white background.
fn draw_legend<'a, 'b: 'a, CT: CoordTranslate>(
    chart: &mut ChartContext<'a, SVGBackend<'b>, CT>,
    plot: &'static str,
) -> Result<(), PlotError> {
    chart
        .configure_series_labels()
        .label_font(("sans-serif", 16))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(draw_err(plot))
}

fn write(path: &Path, text: &str) -> Result<(), PlotError> {
    fopid_output::write_atomic(path, text.as_bytes()).map_err(|source| PlotError::Io {
        path: path.to_owned(),
        source,
    })
}

fn read(path: &Path) -> Result<String, PlotError> {
    std::fs::read_to_string(path).map_err(|source| PlotError::Io {
        path: path.to_owned(),
        source,
    })
}

/// Renders every plot the files in `dir` allow: `trajectory.csv` (or `trajectory.arrow` when
/// there is no CSV; with `navigation.json` when
/// present: the plans and the final map) → `xy.svg`, `errors.svg`,
/// `torques.svg` (and `ranges.svg` with range columns); `convergence` (a `convergence.csv`,
/// if given and present) → `convergence.svg`. Returns the files written, in that order.
pub fn plot_run(
    dir: &Path,
    scene: &Scene,
    convergence: Option<&Path>,
) -> Result<Vec<PathBuf>, PlotError> {
    let csv = dir.join(crate::trajectory::TrajectoryFormat::Csv.file_name());
    let arrow = dir.join(crate::trajectory::TrajectoryFormat::Arrow.file_name());
    let traj = if !csv.exists() && arrow.exists() {
        let origin = arrow.display().to_string();
        let bytes = std::fs::read(&arrow).map_err(|source| PlotError::Io {
            path: arrow.clone(),
            source,
        })?;
        let columns = crate::trajectory::arrow_columns(&bytes)
            .map_err(|message| data::data_error(&origin, message))?;
        Trajectory::from_columns(columns, &origin)?
    } else {
        Trajectory::from_csv(&read(&csv)?, &csv.display().to_string())?
    };
    let mut written = Vec::new();
    let mut put = |name: &str, svg: String| -> Result<(), PlotError> {
        let p = dir.join(name);
        write(&p, &svg)?;
        written.push(p);
        Ok(())
    };
    let nav_path = dir.join(crate::simulation::NAVIGATION_FILE);
    let navigation: Option<fopid_navigation::NavigationRecord> = if nav_path.exists() {
        Some(serde_json::from_str(&read(&nav_path)?).map_err(|e| {
            data_error(
                &nav_path.display().to_string(),
                format!("not a navigation record: {e}"),
            )
        })?)
    } else {
        None
    };
    put("xy.svg", xy_svg(&traj, scene, navigation.as_ref())?)?;
    put("errors.svg", errors_svg(&traj, scene)?)?;
    put("torques.svg", torques_svg(&traj, scene)?)?;
    if let Some(svg) = ranges_svg(&traj, scene)? {
        put("ranges.svg", svg)?;
    }
    if let Some(c) = convergence.filter(|c| c.exists()) {
        let rows = convergence_from_csv(&read(c)?, &c.display().to_string())?;
        let caption = format!("PSO convergence - {}", scene.name);
        put("convergence.svg", convergence_svg(&rows, &caption)?)?;
    }
    Ok(written)
}
