//! Declarative 2-D line/marker plots rendered to PNG or SVG with `plotters`.
//!
//! Describe a figure with [`Plot`] and [`Series`], then call [`render`]; the
//! file format follows the extension (`.png` → 24-bit PNG bitmap, `.svg` →
//! SVG). Both formats come from the same drawing code, so they look alike.
//!
//! # Conventions
//! * Axes are linear. Plot spectra in dB (or another log-normalised quantity)
//!   if a logarithmic look is wanted.
//! * Non-finite points (`NaN`, `±inf`, e.g. `-inf` dB at a spectral zero) are
//!   skipped: lines are broken there rather than joined across the gap.
//! * Without an explicit range an axis spans the finite data (and, for x, the
//!   vertical markers); y gets a 5 % margin. A zero-width range (a single
//!   point, a constant signal) is widened by ±10 % of its value, or ±1 at 0;
//!   with no finite data at all the range is `0..1`. Explicit ranges may be
//!   given in either order; data outside them is clipped.
//! * Colours come from a fixed palette (series `i` gets colour `i mod 10`),
//!   and text uses an embedded DejaVu Sans, so output depends only on the
//!   [`Plot`]: rendering the same plot twice gives identical files.
//! * Series with an empty label are drawn but left out of the legend; the
//!   legend is omitted when no series has a label, and otherwise placed in
//!   the corner (or edge midpoint) where it hides the fewest data.
//! * Vertical-marker labels sit at the top of their dashed line, on the side
//!   with more room, staggered so neighbours do not collide.
//! * Files are written atomically (see [`super::atomic`]): PNGs are rendered
//!   into a temporary `.{stem}.tmp-{pid}-{n}.png` next to the target and
//!   renamed over it; SVGs are rendered in memory.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::Path;
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::{FontStyle, register_font};

use super::atomic::{Staged, stage, stage_by_path};
use super::record::FileRecord;
use super::error::OutputError;

/// How a [`Series`] is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SeriesStyle {
    /// A solid line through consecutive points.
    #[default]
    Line,
    /// A filled circle at every point.
    Markers,
    /// Both.
    LineMarkers,
}

/// One data series: `(x, y)` points in the axes' units.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Series {
    /// Legend text; empty to leave the series out of the legend.
    pub label: String,
    /// The points, drawn in order (lines join consecutive finite points).
    pub points: Vec<(f64, f64)>,
    /// Line, markers or both.
    pub style: SeriesStyle,
}

impl Series {
    /// A series with the given style.
    pub fn new(label: impl Into<String>, points: Vec<(f64, f64)>, style: SeriesStyle) -> Self {
        Series {
            label: label.into(),
            points,
            style,
        }
    }

    /// A line series.
    pub fn line(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self::new(label, points, SeriesStyle::Line)
    }

    /// A marker-only series.
    pub fn markers(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self::new(label, points, SeriesStyle::Markers)
    }

    /// A line with markers.
    pub fn line_markers(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self::new(label, points, SeriesStyle::LineMarkers)
    }

    /// A series from separate x and y slices (pairs up to the shorter one).
    pub fn from_xy(label: impl Into<String>, x: &[f64], y: &[f64], style: SeriesStyle) -> Self {
        Self::new(
            label,
            x.iter().copied().zip(y.iter().copied()).collect(),
            style,
        )
    }
}

/// A figure: title, axis labels, series, optional ranges and markers.
#[derive(Debug, Clone, PartialEq)]
pub struct Plot {
    /// Title above the chart; empty for none.
    pub title: String,
    /// x-axis label, conventionally with the unit: `"f [Hz]"`.
    pub x_label: String,
    /// y-axis label, conventionally with the unit: `"|Z| [dB]"`.
    pub y_label: String,
    /// The data, drawn in order (later series on top).
    pub series: Vec<Series>,
    /// Fixed x range `(min, max)`; `None` to fit the data.
    pub x_range: Option<(f64, f64)>,
    /// Fixed y range `(min, max)`; `None` to fit the data.
    pub y_range: Option<(f64, f64)>,
    /// Dashed vertical lines with a label, at x positions in x-axis units
    /// (e.g. the Nyquist frequency). Markers outside the x range are skipped.
    pub vertical_markers: Vec<(f64, String)>,
    /// Shaded vertical bands `(from, to)` in x-axis units, drawn under the series
    /// (e.g. unstable ranges); clipped to the x range.
    pub bands: Vec<(f64, f64)>,
    /// Image size in pixels `(width, height)`, used for both formats;
    /// clamped to `320..=8192` × `240..=8192`. Default 1200 × 800.
    pub size: (u32, u32),
}

impl Default for Plot {
    fn default() -> Self {
        Plot {
            title: String::new(),
            x_label: String::new(),
            y_label: String::new(),
            series: Vec::new(),
            x_range: None,
            y_range: None,
            vertical_markers: Vec::new(),
            bands: Vec::new(),
            size: DEFAULT_SIZE,
        }
    }
}

impl Plot {
    /// An empty plot with a title and axis labels.
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> Self {
        Plot {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            ..Plot::default()
        }
    }

    /// Add a series (builder style).
    #[must_use]
    pub fn with_series(mut self, series: Series) -> Self {
        self.series.push(series);
        self
    }

    /// Add a shaded vertical band from `from` to `to` (builder style).
    #[must_use]
    pub fn with_band(mut self, from: f64, to: f64) -> Self {
        self.bands.push((from, to));
        self
    }

    /// Add a labelled vertical marker (builder style).
    #[must_use]
    pub fn with_vertical_marker(mut self, x: f64, label: impl Into<String>) -> Self {
        self.vertical_markers.push((x, label.into()));
        self
    }

    /// Fix the x range (builder style).
    #[must_use]
    pub fn with_x_range(mut self, min: f64, max: f64) -> Self {
        self.x_range = Some((min, max));
        self
    }

    /// Fix the y range (builder style).
    #[must_use]
    pub fn with_y_range(mut self, min: f64, max: f64) -> Self {
        self.y_range = Some((min, max));
        self
    }
}

/// Output format of [`render`] (serialised as its extension, `"png"`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PlotFormat {
    /// PNG bitmap.
    Png,
    /// SVG vector image.
    Svg,
}

impl PlotFormat {
    /// Every format.
    pub const ALL: [PlotFormat; 2] = [PlotFormat::Png, PlotFormat::Svg];

    /// The file extension (`png`, `svg`).
    pub fn extension(self) -> &'static str {
        match self {
            PlotFormat::Png => "png",
            PlotFormat::Svg => "svg",
        }
    }

    /// Parses `png` or `svg` (any case).
    pub fn parse(s: &str) -> Option<Self> {
        PlotFormat::ALL.into_iter().find(|f| s.eq_ignore_ascii_case(f.extension()))
    }

    /// The format for a path's extension (`png` or `svg`, any case).
    pub fn from_path(path: &Path) -> Option<Self> {
        let ext = path.extension()?.to_str()?;
        if ext.eq_ignore_ascii_case("png") {
            Some(PlotFormat::Png)
        } else if ext.eq_ignore_ascii_case("svg") {
            Some(PlotFormat::Svg)
        } else {
            None
        }
    }
}

/// Render `plot` to `path`, as PNG or SVG according to its extension, and
/// replace the file atomically. The parent directory must exist.
///
/// Bad data never panics: non-finite points are skipped, empty series and
/// degenerate ranges are handled as described in the [module docs](self).
///
/// # Errors
/// [`OutputError::UnsupportedPlotFormat`] for another extension;
/// [`OutputError::Plot`] if drawing or encoding fails;
/// [`OutputError::Io`] if the file cannot be written.
pub fn render(plot: &Plot, path: &Path) -> Result<FileRecord, OutputError> {
    stage_plot(plot, path)?.commit()
}

/// Renders `plot` into a temporary sibling of `path` ([`Staged`]), as
/// [`render`] does before its rename.
///
/// # Errors
/// As [`render`].
pub fn stage_plot(plot: &Plot, path: &Path) -> Result<Staged, OutputError> {
    let format = PlotFormat::from_path(path).ok_or_else(|| OutputError::UnsupportedPlotFormat {
        path: path.to_path_buf(),
    })?;
    ensure_font().map_err(|message| OutputError::Plot {
        path: path.to_path_buf(),
        message,
    })?;
    let size = clamp_size(plot.size);
    let plot_err = |message: String| OutputError::Plot {
        path: path.to_path_buf(),
        message,
    };
    match format {
        PlotFormat::Svg => {
            let mut svg = String::new();
            {
                let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
                draw_guarded(&root, plot).map_err(plot_err)?;
            }
            stage(path, svg.as_bytes())
        }
        PlotFormat::Png => stage_by_path(path, |temp| {
            let root = BitMapBackend::new(temp, size).into_drawing_area();
            draw_guarded(&root, plot).map_err(plot_err)
        }),
    }
}

const DEFAULT_SIZE: (u32, u32) = (1200, 800);
const FONT: &str = "sans-serif";
/// DejaVu Sans 2.37 (Bitstream Vera licence, see `assets/fonts/`).
const FONT_BYTES: &[u8] = include_bytes!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/assets/fonts/DejaVuSans.ttf"
));

/// Tableau 10 (matplotlib's default cycle): distinguishable, fixed.
const PALETTE: [RGBColor; 10] = [
    RGBColor(0x1f, 0x77, 0xb4),
    RGBColor(0xff, 0x7f, 0x0e),
    RGBColor(0x2c, 0xa0, 0x2c),
    RGBColor(0xd6, 0x27, 0x28),
    RGBColor(0x94, 0x67, 0xbd),
    RGBColor(0x8c, 0x56, 0x4b),
    RGBColor(0xe3, 0x77, 0xc2),
    RGBColor(0x7f, 0x7f, 0x7f),
    RGBColor(0xbc, 0xbd, 0x22),
    RGBColor(0x17, 0xbe, 0xcf),
];
const MARKER_FONT_SIZE: u32 = 17;
const LEGEND_FONT_SIZE: u32 = 18;
const LEGEND_MARGIN: u32 = 12;
const LEGEND_GLYPH_AREA: u32 = 34;
const MARKER_COLOR: RGBColor = RGBColor(0x44, 0x44, 0x44);
/// Fill of shaded bands (unstable ranges): a light red.
const BAND_COLOR: RGBColor = RGBColor(0xF6, 0xD5, 0xD5);
const LIGHT_GRID: RGBColor = RGBColor(0xee, 0xee, 0xee);
const BOLD_GRID: RGBColor = RGBColor(0xcc, 0xcc, 0xcc);

/// Register the embedded font with plotters once per process.
fn ensure_font() -> Result<(), String> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| register_font(FONT, FontStyle::Normal, FONT_BYTES).is_ok());
    if ok {
        Ok(())
    } else {
        Err("the embedded font could not be loaded".to_string())
    }
}

fn clamp_size((w, h): (u32, u32)) -> (u32, u32) {
    (w.clamp(320, 8192), h.clamp(240, 8192))
}

/// Draw, turning both errors and (defensively) panics inside the plotting
/// library into an error message.
fn draw_guarded<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    plot: &Plot,
) -> Result<(), String> {
    match catch_unwind(AssertUnwindSafe(|| draw(root, plot))) {
        Ok(Ok(())) => Ok(()),
        Ok(Err(e)) => Err(e.to_string()),
        Err(_) => Err("the plotting library panicked".to_string()),
    }
}

type DrawResult<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

fn draw<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, plot: &Plot) -> DrawResult<DB> {
    let (x0, x1) = x_range(plot);
    let (y0, y1) = y_range(plot);

    root.fill(&WHITE)?;
    let mut builder = ChartBuilder::on(root);
    builder
        .margin(20)
        .x_label_area_size(70)
        .y_label_area_size(110);
    if !plot.title.is_empty() {
        builder.caption(&plot.title, (FONT, 30));
    }
    let mut chart = builder.build_cartesian_2d(x0..x1, y0..y1)?;

    let fmt_x = |v: &f64| format_tick(*v, x1 - x0);
    let fmt_y = |v: &f64| format_tick(*v, y1 - y0);
    chart
        .configure_mesh()
        .x_desc(plot.x_label.as_str())
        .y_desc(plot.y_label.as_str())
        .axis_desc_style((FONT, 22))
        .label_style((FONT, 17))
        .x_label_formatter(&fmt_x)
        .y_label_formatter(&fmt_y)
        .light_line_style(LIGHT_GRID)
        .bold_line_style(BOLD_GRID)
        .draw()?;

    let bounds = Bounds { x0, x1, y0, y1 };
    for &(a, b) in &plot.bands {
        if a.is_finite() && b.is_finite() {
            let (a, b) = (a.min(b).max(x0), a.max(b).min(x1));
            if a < b {
                chart.draw_series(std::iter::once(Rectangle::new([(a, y0), (b, y1)], BAND_COLOR.filled())))?;
            }
        }
    }
    let mut any_label = false;
    for (i, series) in plot.series.iter().enumerate() {
        let color = PALETTE[i % PALETTE.len()];
        let (line, markers) = match series.style {
            SeriesStyle::Line => (true, false),
            SeriesStyle::Markers => (false, true),
            SeriesStyle::LineMarkers => (true, true),
        };
        if line {
            for polyline in clip_polylines(&series.points, &bounds) {
                chart.draw_series(LineSeries::new(polyline, color.stroke_width(2)))?;
            }
        }
        if markers {
            let inside = series
                .points
                .iter()
                .copied()
                .filter(|&p| bounds.contains(p))
                .map(|p| Circle::new(p, 3, color.filled()));
            chart.draw_series(inside)?;
        }
        if !series.label.is_empty() {
            any_label = true;
            chart
                .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())?
                .label(series.label.as_str())
                .legend(move |(x, y)| {
                    // One element type for all styles: absent parts are
                    // fully transparent, which both backends skip.
                    let line_color = if line {
                        color.to_rgba()
                    } else {
                        color.mix(0.0)
                    };
                    let dot_color = if markers {
                        color.to_rgba()
                    } else {
                        color.mix(0.0)
                    };
                    EmptyElement::at((x, y))
                        + PathElement::new(vec![(0, 0), (24, 0)], line_color.stroke_width(2))
                        + Circle::new((12, 0), 3, dot_color.filled())
                });
        }
    }

    // Dashed marker lines go under the legend, their labels on top of it.
    let markers: Vec<(f64, &str)> = plot
        .vertical_markers
        .iter()
        .filter(|(x, _)| x.is_finite() && *x >= x0 && *x <= x1)
        .map(|(x, label)| (*x, label.as_str()))
        .collect();
    for &(x, _) in &markers {
        chart.draw_series(DashedLineSeries::new(
            vec![(x, y0), (x, y1)],
            10,
            6,
            MARKER_COLOR.stroke_width(2),
        ))?;
    }

    let area = chart.plotting_area().dim_in_pixel();
    let marker_font = (FONT, MARKER_FONT_SIZE).into_font();
    let marker_labels = layout_marker_labels(&markers, &bounds, area, &marker_font);

    if any_label {
        let position = best_legend_position(plot, &bounds, area, &marker_labels);
        chart
            .configure_series_labels()
            .position(position)
            .margin(LEGEND_MARGIN)
            .legend_area_size(LEGEND_GLYPH_AREA)
            .label_font((FONT, LEGEND_FONT_SIZE))
            .background_style(WHITE.mix(0.85))
            .border_style(BOLD_GRID)
            .draw()?;
    }

    let marker_style = marker_font.color(&MARKER_COLOR);
    let pixel_area = chart.plotting_area().strip_coord_spec();
    for label in &marker_labels {
        let style = marker_style.pos(Pos::new(label.hpos, VPos::Top));
        pixel_area.draw(&Text::new(label.text, label.anchor, style))?;
    }
    root.present()?;
    Ok(())
}

/// A vertical marker's label, in plotting-area pixels.
struct MarkerLabel<'a> {
    text: &'a str,
    /// The text's anchor point (top-left or top-right corner).
    anchor: (i32, i32),
    hpos: HPos,
    /// Occupied rectangle `(left, top, right, bottom)`.
    rect: (f64, f64, f64, f64),
}

/// Place marker labels at the top of their lines, on the side with more
/// room, staggered downwards so that neighbours do not overlap.
fn layout_marker_labels<'a>(
    markers: &[(f64, &'a str)],
    bounds: &Bounds,
    area: (u32, u32),
    font: &FontDesc<'_>,
) -> Vec<MarkerLabel<'a>> {
    let line_height = f64::from(MARKER_FONT_SIZE) * 1.3;
    markers
        .iter()
        .filter(|(_, text)| !text.is_empty())
        .enumerate()
        .map(|(k, &(x, text))| {
            let (px, _) = bounds.to_pixel((x, bounds.y1), area);
            let width = font
                .box_size(text)
                .map_or(f64::from(MARKER_FONT_SIZE) * text.len() as f64, |(w, _)| {
                    f64::from(w)
                });
            let top = 6.0 + line_height * (k % 8) as f64;
            let right_half = px > 0.5 * f64::from(area.0);
            let (left, hpos, ax) = if right_half {
                (px - 6.0 - width, HPos::Right, px - 6.0)
            } else {
                (px + 6.0, HPos::Left, px + 6.0)
            };
            MarkerLabel {
                text,
                // Pixel coordinates are small; the casts cannot overflow.
                anchor: (ax.round() as i32, top.round() as i32),
                hpos,
                rect: (left, top, left + width, top + line_height),
            }
        })
        .collect()
}

/// Choose the legend position that hides the fewest data points: try the
/// corners and edge midpoints in a fixed order, keep the first best one.
/// Marker labels must never be covered.
fn best_legend_position(
    plot: &Plot,
    bounds: &Bounds,
    area: (u32, u32),
    marker_labels: &[MarkerLabel<'_>],
) -> SeriesLabelPosition {
    use SeriesLabelPosition as P;
    const CANDIDATES: [SeriesLabelPosition; 8] = [
        P::UpperRight,
        P::UpperLeft,
        P::LowerRight,
        P::LowerLeft,
        P::UpperMiddle,
        P::LowerMiddle,
        P::MiddleRight,
        P::MiddleLeft,
    ];
    // The legend's size, computed as plotters does.
    let font = (FONT, LEGEND_FONT_SIZE).into_font();
    let mut text = MultiLineText::<(i32, i32), &str>::new((0, 0), font);
    for s in plot.series.iter().filter(|s| !s.label.is_empty()) {
        text.push_line(s.label.as_str());
    }
    let Ok((tw, th)) = text.estimate_dimension() else {
        return P::UpperRight;
    };
    let margin = f64::from(LEGEND_MARGIN);
    let w = f64::from(tw) + f64::from(LEGEND_GLYPH_AREA) + 2.0 * margin;
    let h = f64::from(th) + 2.0 * margin;
    let (aw, ah) = (f64::from(area.0), f64::from(area.1));
    let rect_of = |pos: &SeriesLabelPosition| {
        let left = match pos {
            P::UpperLeft | P::MiddleLeft | P::LowerLeft => 5.0,
            P::UpperMiddle | P::LowerMiddle => (aw - w) / 2.0,
            _ => aw - w - 5.0,
        };
        let top = match pos {
            P::UpperLeft | P::UpperMiddle | P::UpperRight => 5.0,
            P::MiddleLeft | P::MiddleRight => (ah - h) / 2.0,
            _ => ah - h - 5.0,
        };
        (left, top, left + w, top + h)
    };
    let overlaps = |a: (f64, f64, f64, f64), b: (f64, f64, f64, f64)| {
        a.0 < b.2 && b.0 < a.2 && a.1 < b.3 && b.1 < a.3
    };
    let rects: Vec<_> = CANDIDATES.iter().map(rect_of).collect();
    let mut scores: Vec<u64> = rects
        .iter()
        .map(|&r| {
            if marker_labels.iter().any(|m| overlaps(r, m.rect)) {
                u64::MAX / 2
            } else {
                0
            }
        })
        .collect();
    // Count the points, and the line segments crossing each candidate box.
    let boxes: Vec<Bounds> = rects
        .iter()
        .map(|r| Bounds {
            x0: r.0,
            x1: r.2,
            y0: r.1,
            y1: r.3,
        })
        .collect();
    let finite = |(x, y): (f64, f64)| x.is_finite() && y.is_finite();
    for s in &plot.series {
        let lines = s.style != SeriesStyle::Markers;
        let mut prev: Option<(f64, f64)> = None;
        for &p in &s.points {
            if !finite(p) {
                prev = None;
                continue;
            }
            let px = bounds.to_pixel(p, area);
            for (score, b) in scores.iter_mut().zip(&boxes) {
                let crossed = match prev {
                    Some(q) if lines => b.clip(q, px).is_some(),
                    _ => b.contains(px),
                };
                if crossed {
                    *score = score.saturating_add(1);
                }
            }
            prev = Some(px);
        }
    }
    let mut best = 0;
    for (i, &score) in scores.iter().enumerate() {
        if score < scores[best] {
            best = i;
        }
    }
    CANDIDATES[best].clone()
}

/// The visible rectangle in data coordinates (`x0 < x1`, `y0 < y1`).
struct Bounds {
    x0: f64,
    x1: f64,
    y0: f64,
    y1: f64,
}

impl Bounds {
    /// Pixel position of a data point within a plotting area of size `area`
    /// (origin top-left, y downwards).
    fn to_pixel(&self, (x, y): (f64, f64), (w, h): (u32, u32)) -> (f64, f64) {
        (
            (x - self.x0) / (self.x1 - self.x0) * f64::from(w),
            (self.y1 - y) / (self.y1 - self.y0) * f64::from(h),
        )
    }

    fn contains(&self, (x, y): (f64, f64)) -> bool {
        x >= self.x0 && x <= self.x1 && y >= self.y0 && y <= self.y1
    }

    /// Liang–Barsky clipping of the segment `p`–`q` (both finite); returns
    /// the visible part, with unclipped ends returned exactly.
    fn clip(&self, p: (f64, f64), q: (f64, f64)) -> Option<((f64, f64), (f64, f64))> {
        let dx = q.0 - p.0;
        let dy = q.1 - p.1;
        if !dx.is_finite() || !dy.is_finite() {
            return None;
        }
        let mut t0 = 0.0_f64;
        let mut t1 = 1.0_f64;
        for (den, num) in [
            (-dx, p.0 - self.x0),
            (dx, self.x1 - p.0),
            (-dy, p.1 - self.y0),
            (dy, self.y1 - p.1),
        ] {
            if den == 0.0 {
                if num < 0.0 {
                    return None;
                }
            } else {
                let t = num / den;
                if den < 0.0 {
                    t0 = t0.max(t);
                } else {
                    t1 = t1.min(t);
                }
                if t0 > t1 {
                    return None;
                }
            }
        }
        let at = |t: f64| (p.0 + t * dx, p.1 + t * dy);
        let a = if t0 == 0.0 { p } else { at(t0) };
        let b = if t1 == 1.0 { q } else { at(t1) };
        Some((a, b))
    }
}

/// Split a series into visible polylines: broken at non-finite points and
/// where the line leaves the plotting rectangle.
fn clip_polylines(points: &[(f64, f64)], bounds: &Bounds) -> Vec<Vec<(f64, f64)>> {
    let finite = |(x, y): (f64, f64)| x.is_finite() && y.is_finite();
    let mut lines: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut current: Vec<(f64, f64)> = Vec::new();
    for w in points.windows(2) {
        let (p, q) = (w[0], w[1]);
        let clipped = if finite(p) && finite(q) {
            bounds.clip(p, q)
        } else {
            None
        };
        match clipped {
            Some((a, b)) => {
                if current.last() != Some(&a) {
                    if current.len() >= 2 {
                        lines.push(std::mem::take(&mut current));
                    }
                    current.clear();
                    current.push(a);
                }
                current.push(b);
            }
            None => {
                if current.len() >= 2 {
                    lines.push(std::mem::take(&mut current));
                }
                current.clear();
            }
        }
    }
    if current.len() >= 2 {
        lines.push(current);
    }
    lines
}

fn finite_points(plot: &Plot) -> impl Iterator<Item = (f64, f64)> + '_ {
    plot.series
        .iter()
        .flat_map(|s| s.points.iter().copied())
        .filter(|(x, y)| x.is_finite() && y.is_finite())
}

fn x_range(plot: &Plot) -> (f64, f64) {
    let data = finite_points(plot).map(|p| p.0).chain(
        plot.vertical_markers
            .iter()
            .map(|m| m.0)
            .filter(|x| x.is_finite()),
    );
    resolve_range(plot.x_range, data, 0.0)
}

fn y_range(plot: &Plot) -> (f64, f64) {
    if let Some((a, b)) = plot.y_range
        && a.is_finite()
        && b.is_finite()
    {
        return resolve_range(Some((a, b)), std::iter::empty(), 0.0);
    }
    // Only what is visible in x counts towards the automatic y range: the
    // points inside it, and where lines cross its ends, the crossing heights.
    let (x0, x1) = x_range(plot);
    let mut ys: Vec<f64> = finite_points(plot)
        .filter(|p| p.0 >= x0 && p.0 <= x1)
        .map(|p| p.1)
        .collect();
    for s in plot
        .series
        .iter()
        .filter(|s| s.style != SeriesStyle::Markers)
    {
        for w in s.points.windows(2) {
            let (p, q) = (w[0], w[1]);
            if !(p.0.is_finite() && p.1.is_finite() && q.0.is_finite() && q.1.is_finite()) {
                continue;
            }
            for edge in [x0, x1] {
                if (p.0 < edge && edge < q.0) || (q.0 < edge && edge < p.0) {
                    let t = (edge - p.0) / (q.0 - p.0);
                    let y = p.1 + t * (q.1 - p.1);
                    if y.is_finite() {
                        ys.push(y);
                    }
                }
            }
        }
    }
    resolve_range(None, ys.into_iter(), 0.05)
}

/// Largest magnitude allowed for a range end, so that widths stay finite.
const RANGE_LIMIT: f64 = f64::MAX / 4.0;

/// An increasing, finite, non-empty range: `given` if usable, else the span
/// of `data` padded by `pad` × width on each side.
fn resolve_range(
    given: Option<(f64, f64)>,
    data: impl Iterator<Item = f64>,
    pad: f64,
) -> (f64, f64) {
    let (lo, hi) = match given {
        Some((a, b)) if a.is_finite() && b.is_finite() => (a.min(b), a.max(b)),
        _ => {
            let span = data.fold(None, |acc: Option<(f64, f64)>, v| match acc {
                None => Some((v, v)),
                Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
            });
            match span {
                None => (0.0, 1.0),
                Some((lo, hi)) => {
                    let lo = lo.clamp(-RANGE_LIMIT, RANGE_LIMIT);
                    let hi = hi.clamp(-RANGE_LIMIT, RANGE_LIMIT);
                    let margin = pad * (hi - lo);
                    (lo - margin, hi + margin)
                }
            }
        }
    };
    let lo = lo.clamp(-RANGE_LIMIT, RANGE_LIMIT);
    let hi = hi.clamp(-RANGE_LIMIT, RANGE_LIMIT);
    // Widen degenerate (or numerically unresolvable) ranges.
    let scale = lo.abs().max(hi.abs());
    if hi - lo <= scale * 1e-12 || hi - lo < 1e-300 {
        let mid = 0.5 * lo + 0.5 * hi;
        let half = if mid.abs() < 1e-300 {
            1.0
        } else {
            0.1 * mid.abs()
        };
        (mid - half, mid + half)
    } else {
        (lo, hi)
    }
}

/// Tick label for value `v` on an axis spanning `width` (> 0): zero is
/// `0` even when rounding left a residue such as `5.6e-17`; decimals follow
/// the width of the axis; very large or small magnitudes use scientific
/// notation; trailing zeros are trimmed.
fn format_tick(v: f64, width: f64) -> String {
    if !v.is_finite() {
        return String::new();
    }
    let a = v.abs();
    if a <= width * 1e-9 || a < 1e-300 {
        return "0".to_string();
    }
    if !(1e-3..1e6).contains(&a) {
        let s = format!("{v:.4e}");
        return match s.split_once('e') {
            Some((mantissa, exp)) => format!("{}e{}", trim_zeros(mantissa), exp),
            None => s,
        };
    }
    let magnitude = if width > 0.0 && width.is_finite() {
        width.log10().floor()
    } else {
        a.log10().floor()
    };
    // Clamped to 0..=9, so the conversion is exact.
    let decimals = (3.0 - magnitude).clamp(0.0, 9.0) as usize;
    let s = format!("{v:.decimals$}");
    let s = trim_zeros(&s);
    if s == "-0" {
        "0".to_string()
    } else {
        s.to_string()
    }
}

fn trim_zeros(s: &str) -> &str {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.')
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_are_valid_for_degenerate_data() {
        assert_eq!(resolve_range(None, std::iter::empty(), 0.05), (0.0, 1.0));
        assert_eq!(resolve_range(None, [0.0].into_iter(), 0.05), (-1.0, 1.0));
        let (lo, hi) = resolve_range(None, [5.0, 5.0].into_iter(), 0.05);
        assert!((lo - 4.5).abs() < 1e-12 && (hi - 5.5).abs() < 1e-12);
        assert_eq!(
            resolve_range(Some((3.0, 1.0)), std::iter::empty(), 0.0),
            (1.0, 3.0)
        );
        let (lo, hi) = resolve_range(Some((2.0, 2.0)), std::iter::empty(), 0.0);
        assert!(lo < 2.0 && hi > 2.0);
        let (lo, hi) = resolve_range(Some((f64::NAN, 1.0)), [0.0, 4.0].into_iter(), 0.0);
        assert_eq!((lo, hi), (0.0, 4.0));
        let (lo, hi) = resolve_range(None, [-f64::MAX, f64::MAX].into_iter(), 0.05);
        assert!(lo < hi && (hi - lo).is_finite());
        let (lo, hi) = resolve_range(None, [1e-310, 1e-310].into_iter(), 0.05);
        assert!(lo < hi);
    }

    #[test]
    fn polylines_break_at_gaps_and_clip() {
        let b = Bounds {
            x0: 0.0,
            x1: 10.0,
            y0: 0.0,
            y1: 1.0,
        };
        let pts = [
            (0.0, 0.5),
            (1.0, 0.5),
            (2.0, f64::NEG_INFINITY),
            (3.0, 0.5),
            (4.0, 0.5),
            (5.0, 2.0),
            (6.0, 0.5),
        ];
        let lines = clip_polylines(&pts, &b);
        assert_eq!(lines.len(), 3);
        assert_eq!(lines[0], vec![(0.0, 0.5), (1.0, 0.5)]);
        assert_eq!(lines[1][0], (3.0, 0.5));
        assert_eq!(lines[1].len(), 3);
        assert!((lines[1][2].1 - 1.0).abs() < 1e-12);
        assert_eq!(lines[2].last(), Some(&(6.0, 0.5)));
        assert!(clip_polylines(&[], &b).is_empty());
        assert!(clip_polylines(&[(1.0, 1.0)], &b).is_empty());
        assert!(clip_polylines(&[(-1.0, 5.0), (-2.0, 6.0)], &b).is_empty());
    }

    #[test]
    fn tick_labels_are_short() {
        assert_eq!(format_tick(0.30000000000000004, 1.0), "0.3");
        assert_eq!(format_tick(-0.0, 1.0), "0");
        assert_eq!(format_tick(5.6e-17, 1.0), "0");
        assert_eq!(format_tick(2e-7, 1e-6), "2e-7");
        assert_eq!(format_tick(250.0, 1000.0), "250");
        assert_eq!(format_tick(1.5e7, 1e8), "1.5e7");
        assert_eq!(format_tick(-12.5, 100.0), "-12.5");
        assert_eq!(format_tick(0.00125, 0.01), "0.00125");
        assert_eq!(format_tick(1.0 / 3.0, 2.0), "0.333");
    }
}
