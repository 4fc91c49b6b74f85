//! Line styles and legends: one [`LineStyle`] draws both a series and its legend swatch, so
//! the swatch has the series' colour, opacity, width and dash pattern by construction.
//!
//! Two kinds of legend: plotters' own box in a chart's upper right ([`draw_legend`]), and a
//! strip beside the charts ([`side_legend`]) that never covers a curve.
use plotters::coord::{CoordTranslate, Shift};
use plotters::element::{DashedPathElement, DynElement, IntoDynElement};
use plotters::prelude::*;

use super::{PlotError, draw_err};

/// Length of a line swatch, px.
const SWATCH: i32 = 26;

/// How a line is drawn: colour, opacity, width (px) and dash pattern (dash, gap; px).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct LineStyle {
    pub color: RGBColor,
    pub opacity: f64,
    pub width: u32,
    pub dash: Option<(u32, u32)>,
}

impl LineStyle {
    /// A solid, opaque line.
    pub const fn solid(color: RGBColor, width: u32) -> Self {
        LineStyle {
            color,
            opacity: 1.0,
            width,
            dash: None,
        }
    }

    /// A dashed, opaque line.
    pub const fn dashed(color: RGBColor, width: u32, dash: u32, gap: u32) -> Self {
        LineStyle {
            color,
            opacity: 1.0,
            width,
            dash: Some((dash, gap)),
        }
    }

    /// This style at `opacity`.
    pub const fn faint(self, opacity: f64) -> Self {
        LineStyle { opacity, ..self }
    }

    /// plotters' shape style of the line.
    pub fn shape(&self) -> ShapeStyle {
        self.color.mix(self.opacity).stroke_width(self.width)
    }

    /// The polyline `points` (pixel or chart coordinates) in this style.
    pub fn element<DB: DrawingBackend, C: Clone + 'static>(
        &self,
        points: Vec<C>,
    ) -> DynElement<'static, DB, C> {
        match self.dash {
            Some((dash, gap)) => DashedPathElement::new(points, dash, gap, self.shape()).into_dyn(),
            None => PathElement::new(points, self.shape()).into_dyn(),
        }
    }

    /// The legend swatch of this style: a horizontal line from `(x, y)`, px. Always a dashed
    /// path element (one concrete type for plotters' legend); a solid style's dash is longer
    /// than the swatch, so it is drawn as one unbroken line.
    pub fn swatch(
        &self,
        (x, y): (i32, i32),
    ) -> DashedPathElement<std::vec::IntoIter<(i32, i32)>, u32> {
        let (dash, gap) = self.dash.unwrap_or((1000, 1));
        DashedPathElement::new(vec![(x, y), (x + SWATCH, y)], dash, gap, self.shape())
    }

    /// Draws `points` on `chart` in this style; the returned annotation takes a label and
    /// this style's swatch.
    pub fn draw<'a, 'c, 'b, CT: CoordTranslate>(
        &self,
        chart: &'c mut ChartContext<'a, SVGBackend<'b>, CT>,
        points: Vec<CT::From>,
        plot: &'static str,
    ) -> Result<&'c mut plotters::chart::SeriesAnno<'a, SVGBackend<'b>>, PlotError>
    where
        CT::From: Clone + 'static,
    {
        let style = *self;
        let anno = chart
            .draw_series(std::iter::once(style.element(points)))
            .map_err(draw_err(plot))?;
        anno.legend(move |(x, y)| style.swatch((x, y)));
        Ok(anno)
    }
}

/// How a side-legend entry's swatch looks.
#[derive(Debug, Clone, Copy)]
pub(super) enum Swatch {
    /// A line in its series' style.
    Line(LineStyle),
    /// A filled dot of this radius.
    Dot(RGBColor, u32),
    /// A cross.
    Cross(RGBColor),
    /// A ring.
    Ring(RGBColor),
    /// A filled rectangle (areas: obstacles, walls, map cells).
    Area(RGBAColor),
    /// A filled triangle (the start).
    Triangle(RGBColor),
    /// No swatch (a note).
    Note,
}

/// One legend row.
pub(super) type Entry = (Swatch, String);

/// Words of `label` in lines of at most `width` characters.
fn wrapped(label: &str, width: usize) -> Vec<String> {
    let mut lines: Vec<String> = vec![String::new()];
    for word in label.split(' ') {
        let line = lines.last_mut().expect("one line at least");
        if !line.is_empty() && line.chars().count() + 1 + word.chars().count() > width {
            lines.push(word.to_owned());
        } else {
            if !line.is_empty() {
                line.push(' ');
            }
            line.push_str(word);
        }
    }
    lines
}

/// The legend in its own strip `area` (beside the charts): a swatch and a wrapped label a row.
pub(super) fn side_legend(
    area: &DrawingArea<SVGBackend<'_>, Shift>,
    plot: &'static str,
    heading: &str,
    entries: &[Entry],
) -> Result<(), PlotError> {
    let e = draw_err(plot);
    let font = ("sans-serif", 15).into_font();
    // Characters a line: the strip's width less the swatch, at about 8 px a character.
    let width = ((area.dim_in_pixel().0 as usize).saturating_sub(60) / 8).max(12);
    let mut y = 60;
    area.draw(&Text::new(
        heading.to_owned(),
        (10, y - 28),
        ("sans-serif", 17),
    ))
    .map_err(&e)?;
    for (swatch, label) in entries {
        let (x, cy) = (14, y + 8);
        match *swatch {
            Swatch::Line(s) => area.draw(&s.swatch((x, cy))),
            Swatch::Dot(c, r) => area.draw(&Circle::new((x + 13, cy), r, c.filled())),
            Swatch::Cross(c) => area.draw(&Cross::new((x + 13, cy), 6, c.stroke_width(3))),
            Swatch::Ring(c) => area.draw(&Circle::new((x + 13, cy), 6, c.stroke_width(2))),
            Swatch::Area(c) => area.draw(&Rectangle::new(
                [(x, cy - 6), (x + SWATCH, cy + 6)],
                c.filled(),
            )),
            Swatch::Triangle(c) => area.draw(&TriangleMarker::new((x + 13, cy), 7, c.filled())),
            Swatch::Note => Ok(()),
        }
        .map_err(&e)?;
        for line in wrapped(label, width) {
            area.draw(&Text::new(line, (x + 36, y), font.clone()))
                .map_err(&e)?;
            y += 19;
        }
        y += 9;
    }
    Ok(())
}

/// The legend box of a chart: upper right, on a translucent white background.
pub(super) fn draw_legend<'a, 'b: 'a, CT: CoordTranslate>(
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
