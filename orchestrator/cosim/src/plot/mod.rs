//! Plots of a run (plotters, SVG; PNG rasterised from it by resvg): the XY path, errors, wheel inputs, range readings and the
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
//! | `torques.svg` | wheel inputs u_r, u_l (eq. 16–17) over time: torques, N·m, or with `[robot.motor]` voltages, V |
//! | `ranges.svg` | range readings over time (nearest of all rays, front, left, right) and the safety levels |
//! | `convergence.svg` | PSO best and mean cost (ISE, eq. 27–28) per iteration, log scale |
//!
//! A loop's frequency-domain pictures (Bode diagram, Nyquist plot) are drawn by [`bode_svg`]
//! and [`nyquist_svg`] from numbers the robustness study computes.
mod cost_charts;
mod curves;
mod data;
mod frequency;
mod legend;
mod raster;
mod run_charts;
mod scene;
mod ticks;
mod xy;

use std::ops::Range;
use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::coord::ranged1d::ValueFormatter;
use plotters::prelude::*;

pub use cost_charts::{best_cost_comparison_svg, convergence_svg, robustness_svg};
pub use curves::{ReIm, clip_polyline, unwrapped_phase_deg};
use data::data_error;
pub use data::{ConvergenceRow, Trajectory, convergence_from_csv, numeric_columns, numeric_rows};
pub use frequency::{LoopResponse, MarginMarks, Mark, bode_svg, nyquist_svg};
pub use raster::{ImageFormat, PlotOptions, parse_size};
pub use run_charts::{errors_svg, ranges_svg, torques_svg};
pub use scene::{Scene, WheelInput, arena_walls, box_corners, obstacle_distance, outline};
pub use ticks::{LogAxis, log_tick};
pub use xy::xy_svg;

/// Why a plot could not be made; the message names the file or the data at fault.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// A file is larger than a run is read back with
    /// ([`crate::trajectory::MAX_TRAJECTORY_BYTES`]).
    #[error(transparent)]
    TooLarge(#[from] crate::trajectory::TooLarge),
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
    /// An SVG could not be rasterised to PNG.
    #[error("rasterising {plot}: {message}")]
    Raster {
        /// The plot being rasterised.
        plot: String,
        /// What went wrong.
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

/// Default plot size in pixels (SVG user units).
pub const SIZE: (u32, u32) = (960, 720);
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

fn write(path: &Path, text: &str) -> Result<(), PlotError> {
    fopid_output::write_atomic(path, text.as_bytes()).map_err(|source| PlotError::Io {
        path: path.to_owned(),
        source,
    })
}

fn read(path: &Path) -> Result<String, PlotError> {
    crate::trajectory::check_size(path)?;
    std::fs::read_to_string(path).map_err(|source| PlotError::Io {
        path: path.to_owned(),
        source,
    })
}

/// Renders every plot the files in `dir` allow into `dir`, as SVG of [`SIZE`]
/// ([`plot_run_with`] with the default [`PlotOptions`]).
pub fn plot_run(
    dir: &Path,
    scene: &Scene,
    convergence: Option<&Path>,
) -> Result<Vec<PathBuf>, PlotError> {
    plot_run_with(dir, scene, convergence, &PlotOptions::default())
}

/// Renders every plot the files in `dir` allow: `trajectory.csv` (or `trajectory.arrow` when
/// there is no CSV; with `navigation.json` when present: the plans and the final map) →
/// `xy`, `errors`, `torques` (and `ranges` with range columns); `convergence` (a
/// `convergence.csv`, if given and present) → `convergence`. Each is written as
/// `NAME.svg` or `NAME.png` ([`PlotOptions::format`]) of [`PlotOptions::size`] into
/// [`PlotOptions::out`] (default `dir`, created if missing). Returns the files written, in
/// that order.
pub fn plot_run_with(
    dir: &Path,
    scene: &Scene,
    convergence: Option<&Path>,
    options: &PlotOptions,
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
    let out = options.out.as_deref().unwrap_or(dir);
    std::fs::create_dir_all(out).map_err(|source| PlotError::Io {
        path: out.to_owned(),
        source,
    })?;
    let mut written = Vec::new();
    let mut put = |name: &str, svg: String| -> Result<(), PlotError> {
        let p = out.join(format!("{name}.{}", options.format.extension()));
        match options.format {
            ImageFormat::Svg => write(&p, &svg)?,
            ImageFormat::Png => {
                let png = raster::svg_to_png(&svg, name)?;
                fopid_output::write_atomic(&p, &png).map_err(|source| PlotError::Io {
                    path: p.clone(),
                    source,
                })?;
            }
        }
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
    let size = options.size;
    put("xy", xy_svg(&traj, scene, navigation.as_ref(), size)?)?;
    put("errors", errors_svg(&traj, scene, size)?)?;
    put("torques", torques_svg(&traj, scene, size)?)?;
    if let Some(svg) = ranges_svg(&traj, scene, size)? {
        put("ranges", svg)?;
    }
    if let Some(c) = convergence.filter(|c| c.exists()) {
        let rows = convergence_from_csv(&read(c)?, &c.display().to_string())?;
        let caption = format!("PSO convergence - {}", scene.name);
        put("convergence", convergence_svg(&rows, &caption, size)?)?;
    }
    Ok(written)
}
