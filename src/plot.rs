//! What every picture the commands draw shares (`learn --png`, `simulate --png`): the
//! bundled font, an RGB drawing area of the `plotters` crate over an in-memory buffer,
//! PNG encoding with fixed settings, object colours and the units of the axes.
//!
//! Text is drawn with DejaVu Sans (`assets/fonts/DejaVuSans.ttf`, licence beside it),
//! compiled into the binary and registered with `plotters` as `sans-serif` the first
//! time a picture is drawn; no system font is looked up, so the same input gives the
//! same pixels, and with the fixed encoder settings the same bytes, on every machine.

use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::{register_font, FontStyle};
use std::sync::OnceLock;

/// DejaVu Sans 2.37 (Bitstream Vera licence, `assets/fonts/LICENSE-DejaVu.txt`).
pub const FONT_TTF: &[u8] = include_bytes!("../assets/fonts/DejaVuSans.ttf");

/// The family name the bundled font is registered under (plotters' default family).
pub const FAMILY: &str = "sans-serif";

/// The drawing area of a picture: the whole RGB buffer, origin top left.
pub type Area<'a> = DrawingArea<BitMapBackend<'a>, Shift>;

/// Why a picture could not be drawn.
#[derive(Debug, thiserror::Error, PartialEq, Eq)]
pub enum PictureError {
    /// The bundled font does not parse (a broken build, never a user's input).
    #[error("the bundled font could not be loaded")]
    Font,
    /// A picture of no pixels, or too many for a PNG.
    #[error("a picture of {width} x {height} pixels cannot be drawn")]
    Size {
        /// Width asked for.
        width: usize,
        /// Height asked for.
        height: usize,
    },
    /// Drawing failed inside `plotters` (for example a text the font cannot lay out).
    #[error("drawing failed: {0}")]
    Draw(String),
    /// The PNG encoder failed.
    #[error("encoding the PNG failed: {0}")]
    Encode(String),
}

impl<E: std::error::Error + Send + Sync> From<DrawingAreaErrorKind<E>> for PictureError {
    fn from(e: DrawingAreaErrorKind<E>) -> PictureError {
        PictureError::Draw(e.to_string())
    }
}

/// Registers the bundled font once per process; later calls return the first outcome.
pub fn load_font() -> Result<(), PictureError> {
    static LOADED: OnceLock<bool> = OnceLock::new();
    let ok = *LOADED.get_or_init(|| register_font(FAMILY, FontStyle::Normal, FONT_TTF).is_ok());
    if ok {
        Ok(())
    } else {
        Err(PictureError::Font)
    }
}

/// Draws a `width × height` picture on white with `paint` and returns it as PNG bytes.
pub fn render(
    width: usize,
    height: usize,
    paint: impl FnOnce(&Area) -> Result<(), PictureError>,
) -> Result<Vec<u8>, PictureError> {
    load_font()?;
    let size = PictureError::Size { width, height };
    let (w, h) = match (u32::try_from(width), u32::try_from(height)) {
        (Ok(w), Ok(h)) if w > 0 && h > 0 && width.saturating_mul(height) <= 1 << 26 => (w, h),
        _ => return Err(size),
    };
    let mut buf = vec![255u8; width * height * 3];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        paint(&root)?;
        root.present()?;
    }
    encode_rgb(w, h, &buf)
}

/// 8-bit RGB pixels as PNG bytes, with fixed filter and compression so that the same
/// pixels give the same bytes.
fn encode_rgb(w: u32, h: u32, rgb: &[u8]) -> Result<Vec<u8>, PictureError> {
    let mut out = Vec::with_capacity(rgb.len() / 8 + 256);
    {
        let mut enc = png::Encoder::new(&mut out, w, h);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_filter(png::Filter::Sub);
        enc.set_deflate_compression(png::DeflateCompression::Level(6));
        let err = |e: png::EncodingError| PictureError::Encode(e.to_string());
        let mut writer = enc.write_header().map_err(err)?;
        writer.write_image_data(rgb).map_err(err)?;
        writer.finish().map_err(err)?;
    }
    Ok(out)
}

/// The bundled font at `size` pixels in `colour`.
pub fn font(size: f64, colour: RGBColor) -> TextStyle<'static> {
    TextStyle {
        font: (FAMILY, size).into_font(),
        color: colour.to_backend_color(),
        pos: Pos::new(HPos::Left, VPos::Top),
    }
}

/// Near-black, for text and frames.
pub const INK: RGBColor = RGBColor(30, 30, 30);

/// A dark grey for secondary text (notes, units).
pub const GREY: RGBColor = RGBColor(100, 100, 100);

/// A colour for an object named like a colour, else the `i`-th of a small palette.
pub fn colour(name: &str, i: usize) -> RGBColor {
    match name {
        "red" => RGBColor(200, 40, 40),
        "blue" => RGBColor(40, 70, 200),
        "green" => RGBColor(20, 140, 50),
        "yellow" => RGBColor(180, 130, 0),
        _ => [
            RGBColor(120, 60, 160),
            RGBColor(0, 130, 140),
            RGBColor(160, 100, 40),
        ][i % 3],
    }
}

/// `c` mixed with white: `amount` 0 is `c`, 1 is white.
pub fn lighter(c: RGBColor, amount: f64) -> RGBColor {
    let a = amount.clamp(0.0, 1.0);
    let mix = |v: u8| (f64::from(v) + (255.0 - f64::from(v)) * a).round() as u8;
    RGBColor(mix(c.0), mix(c.1), mix(c.2))
}

/// The objects of a state vector named `<object>_x`, `<object>_y`, ...: (name, index of
/// x, index of y).
pub fn objects(vars: &[String]) -> Vec<(String, usize, usize)> {
    let mut out = Vec::new();
    for (i, v) in vars.iter().enumerate() {
        if let Some(o) = v.strip_suffix("_x") {
            if let Some(j) = vars.iter().position(|w| *w == format!("{o}_y")) {
                out.push((o.to_string(), i, j));
            }
        }
    }
    out
}

/// What the position coordinates measure, and so how a map of them is oriented.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Units {
    /// A table in metres, seen from the robot: x away from it (down the picture), y to
    /// its left (to the left of the picture).
    Metres,
    /// A camera image in pixels: x to the right, y down, as the image shows it.
    Pixels,
}

impl Units {
    /// Pixels when some coordinate is beyond 10 in magnitude (no table of the domains
    /// is 10 m across, no image is 10 px), else metres.
    pub fn guess(coords: impl IntoIterator<Item = f64>) -> Units {
        if coords.into_iter().any(|v| v.is_finite() && v.abs() > 10.0) {
            Units::Pixels
        } else {
            Units::Metres
        }
    }

    /// The unit's symbol for axis descriptions.
    pub fn symbol(self) -> &'static str {
        match self {
            Units::Metres => "m",
            Units::Pixels => "px",
        }
    }

    /// The horizontal and vertical axis descriptions of a map.
    pub fn map_axes(self) -> (String, String) {
        match self {
            Units::Metres => (
                "y (m), growing to the robot's left".into(),
                "x (m), growing away from the robot".into(),
            ),
            Units::Pixels => ("x (px)".into(), "y (px), down the image".into()),
        }
    }

    /// A point (x, y) in map coordinates: the picture's horizontal axis grows to the
    /// right and its vertical axis upwards, so the axes that run the other way are
    /// negated (and their tick labels negated back by [`Units::tick`]).
    pub fn to_map(self, x: f64, y: f64) -> (f64, f64) {
        match self {
            Units::Metres => (-y, -x),
            Units::Pixels => (x, -y),
        }
    }

    /// Tick label of a map coordinate on the horizontal (`horizontal`) or vertical axis.
    pub fn tick(self, v: f64, horizontal: bool) -> String {
        let shown = match (self, horizontal) {
            (Units::Pixels, true) => v,
            _ => -v,
        };
        match self {
            Units::Metres => format!("{:.2}", shown + 0.0),
            Units::Pixels => format!("{:.0}", shown + 0.0),
        }
    }
}

/// `name` without the prefix `prefix_` (a symbol's factor or object), else `name`.
pub fn strip_prefix<'a>(name: &'a str, prefix: &str) -> &'a str {
    name.strip_prefix(prefix)
        .and_then(|r| r.strip_prefix('_'))
        .filter(|r| !r.is_empty())
        .unwrap_or(name)
}

/// A chart over two `f64` axes.
pub type Chart<'a, 'b> =
    ChartContext<'a, BitMapBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Pixels reserved left of a map for its tick labels and axis description.
const MAP_Y_LABELS: u32 = 64;
/// Pixels reserved under a map for its tick labels and axis description.
const MAP_X_LABELS: u32 = 44;
/// Margin around a map's plotting area, in pixels.
const MAP_MARGIN: u32 = 12;

/// A map of object positions: a chart whose coordinates are [`Units::to_map`] of state
/// coordinates, at the same scale on both axes.
pub struct Map<'a, 'b> {
    /// The chart; draw in map coordinates.
    pub chart: Chart<'a, 'b>,
    /// How state coordinates become map coordinates.
    pub units: Units,
    /// Map units per pixel (the same on both axes).
    pub per_pixel: f64,
}

impl Map<'_, '_> {
    /// Map coordinates of the state coordinates (x, y).
    pub fn at(&self, x: f64, y: f64) -> (f64, f64) {
        self.units.to_map(x, y)
    }
}

/// A map on `area` showing at least state coordinates `lo..hi` (x, y) with a margin of
/// `pad` of the span around them, axes described and ticked in `units`.
pub fn map<'a, 'b>(
    area: &'a Area<'b>,
    units: Units,
    lo: [f64; 2],
    hi: [f64; 2],
    pad: f64,
) -> Result<Map<'a, 'b>, PictureError> {
    let (a, b) = (units.to_map(lo[0], lo[1]), units.to_map(hi[0], hi[1]));
    let (w, h) = area.dim_in_pixel();
    let pw = f64::from(w.saturating_sub(MAP_Y_LABELS + 2 * MAP_MARGIN).max(10));
    let ph = f64::from(h.saturating_sub(MAP_X_LABELS + 2 * MAP_MARGIN).max(10));
    let min_span = match units {
        Units::Metres => 0.05,
        Units::Pixels => 5.0,
    };
    let span = |p: f64, q: f64| (p - q).abs().max(min_span) * (1.0 + 2.0 * pad);
    let per_pixel = (span(a.0, b.0) / pw).max(span(a.1, b.1) / ph);
    let (ch, cv) = ((a.0 + b.0) / 2.0, (a.1 + b.1) / 2.0);
    let (hw, hh) = (per_pixel * pw / 2.0, per_pixel * ph / 2.0);
    let mut chart = ChartBuilder::on(area)
        .margin(MAP_MARGIN)
        .x_label_area_size(MAP_X_LABELS)
        .y_label_area_size(MAP_Y_LABELS)
        .build_cartesian_2d(ch - hw..ch + hw, cv - hh..cv + hh)?;
    let (hdesc, vdesc) = units.map_axes();
    let hfmt = move |v: &f64| units.tick(*v, true);
    let vfmt = move |v: &f64| units.tick(*v, false);
    chart
        .configure_mesh()
        .x_desc(hdesc)
        .y_desc(vdesc)
        .x_label_formatter(&hfmt)
        .y_label_formatter(&vfmt)
        .label_style(font(12.0, INK))
        .axis_desc_style(font(13.0, INK))
        .bold_line_style(RGBColor(225, 225, 225))
        .light_line_style(RGBColor(245, 245, 245))
        .draw()?;
    Ok(Map {
        chart,
        units,
        per_pixel,
    })
}

/// A title line in large text and an optional note under it, left-aligned at the top of
/// `area`; returns the height they take.
pub fn title(area: &Area, text: &str, note: &str) -> Result<i32, PictureError> {
    area.draw(&Text::new(text.to_string(), (14, 10), font(20.0, INK)))?;
    if note.is_empty() {
        return Ok(40);
    }
    area.draw(&Text::new(note.to_string(), (14, 38), font(13.0, GREY)))?;
    Ok(60)
}

/// A legend row: for each entry a swatch in its colour and its text, left to right from
/// (`x`, `y`) on `area`; returns the x after the last entry.
pub fn legend(
    area: &Area,
    entries: &[(String, RGBColor)],
    (x, y): (i32, i32),
) -> Result<i32, PictureError> {
    let style = font(13.0, INK);
    let mut x = x;
    for (text, c) in entries {
        area.draw(&Rectangle::new([(x, y + 2), (x + 14, y + 14)], c.filled()))?;
        area.draw(&Rectangle::new([(x, y + 2), (x + 14, y + 14)], GREY))?;
        area.draw(&Text::new(text.clone(), (x + 20, y), style.clone()))?;
        let (w, _) = area.estimate_text_size(text, &style)?;
        x += 20 + w as i32 + 18;
    }
    Ok(x)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// Decodes PNG bytes to (width, height, RGB pixels).
    pub(crate) fn decode(bytes: &[u8]) -> (u32, u32, Vec<u8>) {
        let dec = png::Decoder::new(std::io::Cursor::new(bytes));
        let mut r = dec.read_info().expect("a PNG header");
        let mut buf = vec![0; r.output_buffer_size().expect("a size")];
        let info = r.next_frame(&mut buf).expect("a frame");
        assert_eq!(info.color_type, png::ColorType::Rgb);
        buf.truncate(info.buffer_size());
        (info.width, info.height, buf)
    }

    /// How many dark pixels (text, frames) the rectangle of the picture holds.
    pub(crate) fn dark_in(png: &[u8], (x0, y0): (usize, usize), (x1, y1): (usize, usize)) -> usize {
        let (w, _, px) = decode(png);
        let w = w as usize;
        (y0..y1)
            .flat_map(|y| (x0..x1).map(move |x| (y * w + x) * 3))
            .filter(|&i| px[i..i + 3].iter().all(|&v| v < 90))
            .count()
    }

    #[test]
    fn the_bundled_font_loads_and_draws_dark_text() {
        assert_eq!(load_font(), Ok(()));
        let png = render(200, 40, |a| {
            a.fill(&WHITE)?;
            a.draw(&Text::new("Symbols", (10, 10), font(20.0, INK)))?;
            Ok(())
        })
        .expect("draws");
        let (w, h, px) = decode(&png);
        assert_eq!((w, h), (200, 40));
        let dark = px.chunks(3).filter(|p| p.iter().all(|&v| v < 100)).count();
        assert!(dark > 50, "only {dark} dark pixels: no text drawn");
        // Nothing is drawn right of the text's end (a 7-letter word at 20 px).
        let right = (0..h as usize).any(|y| (150..200).any(|x| px[(y * 200 + x) * 3] < 200));
        assert!(!right, "ink beyond the text");
    }

    #[test]
    fn the_same_drawing_gives_the_same_bytes() {
        let draw = || {
            render(120, 60, |a| {
                a.fill(&WHITE)?;
                a.draw(&Circle::new((60, 30), 20, colour("red", 0).filled()))?;
                a.draw(&Text::new("A_AT", (5, 5), font(14.0, INK)))?;
                Ok(())
            })
        };
        assert_eq!(draw().expect("draws"), draw().expect("draws"));
    }

    #[test]
    fn empty_pictures_are_refused() {
        let r = render(0, 10, |_| Ok(()));
        assert_eq!(
            r,
            Err(PictureError::Size {
                width: 0,
                height: 10
            })
        );
    }

    #[test]
    fn map_coordinates_and_ticks_round_trip() {
        // Each axis shows the coordinate it stands for, whichever way it runs.
        let (h, v) = Units::Metres.to_map(0.65, -0.1);
        assert_eq!(
            (Units::Metres.tick(h, true), Units::Metres.tick(v, false)),
            ("-0.10".into(), "0.65".into())
        );
        let (h, v) = Units::Pixels.to_map(78.0, 17.0);
        assert_eq!(
            (Units::Pixels.tick(h, true), Units::Pixels.tick(v, false)),
            ("78".into(), "17".into())
        );
        assert_eq!(Units::guess([0.65, -0.3]), Units::Metres);
        assert_eq!(Units::guess([78.0, 17.0]), Units::Pixels);
        assert_eq!(strip_prefix("red_xy_A_AT", "red_xy"), "A_AT");
        assert_eq!(strip_prefix("red_xy", "red_xy"), "red_xy");
    }
}
