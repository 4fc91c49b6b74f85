//! How `fopid plot` writes its pictures ([`PlotOptions`]) and the PNG rendering: the SVG is
//! rasterised in Rust by resvg (tiny-skia), 1 px per SVG unit, with no system library.
//!
//! resvg draws the text with fonts it finds by scanning the usual font directories (its
//! `fontdb`, pure Rust; a fontconfig file is only read, never the library). The generic
//! `sans-serif` of the plots is mapped to the first installed family whose name has "Sans"
//! in it (DejaVu Sans on Debian). On a machine with no font at all the PNG has every line,
//! marker and area but no text.
use std::path::PathBuf;
use std::sync::{Arc, OnceLock};

use resvg::tiny_skia::{Pixmap, Transform};
use resvg::usvg::{self, FontdbResolver, fontdb};

use super::{PlotError, SIZE};

/// The picture format of `fopid plot`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ImageFormat {
    /// SVG text (the default).
    #[default]
    Svg,
    /// PNG, rasterised from the SVG.
    Png,
}

impl ImageFormat {
    /// The file extension, without the dot.
    pub const fn extension(self) -> &'static str {
        match self {
            ImageFormat::Svg => "svg",
            ImageFormat::Png => "png",
        }
    }
}

/// Where, how and how large [`super::plot_run_with`] writes the plots.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PlotOptions {
    /// The directory to write into; `None`: the results directory itself.
    pub out: Option<PathBuf>,
    /// SVG or PNG.
    pub format: ImageFormat,
    /// Width and height, px (SVG user units).
    pub size: (u32, u32),
}

impl Default for PlotOptions {
    fn default() -> Self {
        PlotOptions {
            out: None,
            format: ImageFormat::Svg,
            size: SIZE,
        }
    }
}

/// Smallest picture side `fopid plot` draws, px: below it the axes' labels do not fit.
pub const MIN_SIDE: u32 = 200;
/// Largest picture side, px.
pub const MAX_SIDE: u32 = 10_000;

/// `WIDTHxHEIGHT` in pixels (e.g. `1280x960`), each side from [`MIN_SIDE`] to [`MAX_SIDE`];
/// the error says what is wrong with the text.
pub fn parse_size(text: &str) -> Result<(u32, u32), String> {
    let (w, h) = text
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("{text:?} is not WIDTHxHEIGHT in pixels (e.g. 1280x960)"))?;
    let side = |s: &str, name: &str| -> Result<u32, String> {
        let v: u32 = s
            .trim()
            .parse()
            .map_err(|_| format!("{name} {s:?} in {text:?} is not a whole number of pixels"))?;
        if !(MIN_SIDE..=MAX_SIDE).contains(&v) {
            return Err(format!(
                "{name} {v} px in {text:?} is outside {MIN_SIDE}..={MAX_SIDE} px"
            ));
        }
        Ok(v)
    };
    Ok((side(w, "width")?, side(h, "height")?))
}

/// The fonts for the PNG text, loaded once (see the module docs).
fn fonts() -> &'static FontdbResolver {
    static FONTS: OnceLock<FontdbResolver> = OnceLock::new();
    FONTS.get_or_init(|| {
        FontdbResolver::new(|| {
            let mut db = fontdb::Database::new();
            db.load_system_fonts();
            let sans = db
                .faces()
                .flat_map(|f| f.families.iter().map(|(name, _)| name.clone()))
                .filter(|name| name.contains("Sans") && !name.contains("Mono"))
                .min_by_key(|name| (name.len(), name.clone()));
            if let Some(sans) = sans {
                db.set_sans_serif_family(sans);
            }
            Arc::new(db)
        })
    })
}

/// The PNG of `svg` at its own size (`plot` names it in errors).
pub(super) fn svg_to_png(svg: &str, plot: &str) -> Result<Vec<u8>, PlotError> {
    let err = |message: String| PlotError::Raster {
        plot: plot.to_owned(),
        message,
    };
    let resolvers = usvg::Resolvers {
        font: fonts(),
        ..usvg::Resolvers::default()
    };
    // plotters writes a shape cut away by the plotting area as a zero-size <rect> (one element
    // a line); it draws nothing, and usvg would warn about each.
    let svg: String = svg
        .lines()
        .filter(|l| {
            !(l.trim_start().starts_with("<rect")
                && (l.contains(" width=\"0\" ") || l.contains(" height=\"0\" ")))
        })
        .flat_map(|l| [l, "\n"])
        .collect();
    let tree = usvg::Tree::from_str(&svg, &usvg::Options::default(), &resolvers)
        .map_err(|e| err(format!("not a readable SVG: {e}")))?;
    let size = tree.size().to_int_size();
    let mut pixmap = Pixmap::new(size.width(), size.height())
        .ok_or_else(|| err(format!("cannot allocate {size:?} px")))?;
    resvg::render(&tree, Transform::default(), &mut pixmap.as_mut());
    pixmap
        .encode_png()
        .map_err(|e| err(format!("PNG encoding: {e}")))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_are_parsed_and_bad_ones_named() {
        assert_eq!(parse_size("1280x960"), Ok((1280, 960)));
        assert_eq!(parse_size("640X480"), Ok((640, 480)));
        let e = parse_size("1280").unwrap_err();
        assert!(e.contains("WIDTHxHEIGHT"), "{e}");
        let e = parse_size("wide x 480").unwrap_err();
        assert!(e.contains("width") && e.contains("whole number"), "{e}");
        let e = parse_size("640x0").unwrap_err();
        assert!(
            e.contains("height 0 px") && e.contains("200..=10000"),
            "{e}"
        );
    }
}
