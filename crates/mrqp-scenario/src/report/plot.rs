//! Time-series figures and top views, each written as a PNG and an SVG of the same stem.
//!
//! Drawing goes through `plotters` (ADR 0008). Text in the PNG is rasterised from DejaVu Sans, embedded
//! in the binary, so the images look the same on a machine without any system font; the SVG keeps text
//! as `<text>` elements in the `sans-serif` family. No `plotters` type appears in this module's API.
//!
//! Sizes, in pixels: a [`Figure`] is [`FIGURE_WIDTH`] wide, [`PANEL_HEIGHT`] per panel plus a
//! [`TITLE_HEIGHT`] title band; a [`TopView`] has square panels of [`TOP_PANEL_SIZE`] side by side below
//! its title band. Non-finite samples are not drawn: a NaN or an infinity breaks a line into two. Axes
//! span at most `±f64::MAX / 4`; larger samples are drawn clipped at the border.

use std::fmt::Display;
use std::fs;
use std::path::Path;
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::{FontStyle, register_font};

use super::ReportError;

/// Width of a [`Figure`] (px).
pub const FIGURE_WIDTH: u32 = 1000;
/// Height of one panel of a [`Figure`] (px).
pub const PANEL_HEIGHT: u32 = 330;
/// Height of the title band of a figure or top view (px).
pub const TITLE_HEIGHT: u32 = 44;
/// Side of one square panel of a [`TopView`] (px).
pub const TOP_PANEL_SIZE: u32 = 540;

/// Font family name under which the embedded font is registered with plotters, and the SVG family.
const FAMILY: &str = "sans-serif";

/// Line colours, in order of the series (Tableau 10).
const LINE_COLORS: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];

/// Colours of shaded intervals and filled polygons, in order of their distinct labels.
const FILL_COLORS: [RGBColor; 5] = [
    RGBColor(255, 160, 60),
    RGBColor(120, 160, 230),
    RGBColor(110, 200, 100),
    RGBColor(160, 160, 160),
    RGBColor(200, 120, 200),
];

/// One curve of a [`LinePlot`]: `y[i]` against `x[i]`, in the plot's axis units.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Series {
    /// Legend label.
    pub label: String,
    /// Abscissae (e.g. time, s); same length as `y`.
    pub x: Vec<f64>,
    /// Ordinates (e.g. an error, m).
    pub y: Vec<f64>,
}

impl Series {
    /// A series from its label and samples.
    pub fn new(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Self {
        Self {
            label: label.into(),
            x,
            y,
        }
    }
}

/// A 2-D line plot: curves over shaded x-intervals.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LinePlot {
    /// Title above the panel.
    pub title: String,
    /// Label of the x axis, with its unit (e.g. `"time (s)"`).
    pub x_label: String,
    /// Label of the y axis, with its unit (e.g. `"hand error (m)"`).
    pub y_label: String,
    /// The curves, drawn in order over the shaded intervals.
    pub series: Vec<Series>,
    /// Highlighted x-intervals `(x_start, x_end, legend label)`, e.g. the times when the human's CoM is
    /// outside its support polygon; intervals with the same label share a colour and one legend entry.
    pub shaded: Vec<(f64, f64, String)>,
}

impl LinePlot {
    /// An empty plot with its title and axis labels.
    pub fn new(title: impl Into<String>, x_label: impl Into<String>, y_label: impl Into<String>) -> Self {
        Self {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            series: Vec::new(),
            shaded: Vec::new(),
        }
    }

    /// Adds a curve.
    pub fn with_series(mut self, label: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Self {
        self.series.push(Series::new(label, x, y));
        self
    }

    /// Adds a shaded x-interval.
    pub fn with_shade(mut self, x_start: f64, x_end: f64, label: impl Into<String>) -> Self {
        self.shaded.push((x_start, x_end, label.into()));
        self
    }
}

/// Line plots stacked vertically under a common title (e.g. the paper's Fig. 4: hand tracking error on
/// top, CoM tracking error below, one series per method).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Figure {
    /// Title of the figure.
    pub title: String,
    /// Panels from top to bottom; at least one.
    pub panels: Vec<LinePlot>,
}

/// A closed polygon in the ground plane (e.g. a support polygon); the last vertex joins the first.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct GroundPolygon {
    /// Legend label.
    pub label: String,
    /// Vertices `[x, y]` (m), in order.
    pub points: Vec<[f64; 2]>,
}

/// An open path in the ground plane (e.g. a CoM ground projection over time), with a hollow marker at
/// its start and a filled one at its end.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct GroundPath {
    /// Legend label.
    pub label: String,
    /// Points `[x, y]` (m), in time order.
    pub points: Vec<[f64; 2]>,
}

/// One panel of a [`TopView`]: polygons and paths in the x-y plane, axes in metres at equal scale.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TopPanel {
    /// Title above the panel (e.g. `"robot"`).
    pub title: String,
    /// Filled polygons, drawn first.
    pub polygons: Vec<GroundPolygon>,
    /// Paths, drawn over the polygons.
    pub paths: Vec<GroundPath>,
}

/// Panels of the ground plane side by side (e.g. robot on the left, human on the right).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TopView {
    /// Title of the view.
    pub title: String,
    /// Panels from left to right; at least one.
    pub panels: Vec<TopPanel>,
}

/// Writes `dir/stem.png` and `dir/stem.svg` (creating `dir` if needed) and returns their names relative
/// to `dir`: `["stem.png", "stem.svg"]`.
///
/// `stem` must be a plain file name without extension (no path separator). Fails on a figure without
/// panels or a series whose `x` and `y` lengths differ.
pub fn write_figure(dir: impl AsRef<Path>, stem: &str, figure: &Figure) -> Result<Vec<String>, ReportError> {
    if figure.panels.is_empty() {
        return Err(ReportError::invalid(
            format!("figure {stem:?} has no panel"),
            "add at least one LinePlot to Figure::panels",
        ));
    }
    for panel in &figure.panels {
        for s in &panel.series {
            if s.x.len() != s.y.len() {
                return Err(ReportError::invalid(
                    format!(
                        "series {:?} of panel {:?} has {} x and {} y values",
                        s.label,
                        panel.title,
                        s.x.len(),
                        s.y.len()
                    ),
                    "give one x per y",
                ));
            }
        }
    }
    let rows = u32::try_from(figure.panels.len()).unwrap_or(u32::MAX);
    let size = (
        FIGURE_WIDTH,
        TITLE_HEIGHT.saturating_add(PANEL_HEIGHT.saturating_mul(rows)),
    );
    write_both(dir.as_ref(), stem, size, figure)
}

/// Writes `dir/stem.png` and `dir/stem.svg` of a top view (creating `dir` if needed) and returns their
/// names relative to `dir`. Same rules for `stem` as [`write_figure`]; fails on a view without panels.
pub fn write_top_view(dir: impl AsRef<Path>, stem: &str, view: &TopView) -> Result<Vec<String>, ReportError> {
    if view.panels.is_empty() {
        return Err(ReportError::invalid(
            format!("top view {stem:?} has no panel"),
            "add at least one TopPanel to TopView::panels",
        ));
    }
    let cols = u32::try_from(view.panels.len()).unwrap_or(u32::MAX);
    let size = (
        TOP_PANEL_SIZE.saturating_mul(cols),
        TITLE_HEIGHT.saturating_add(TOP_PANEL_SIZE),
    );
    write_both(dir.as_ref(), stem, size, view)
}

/// Something drawn the same way on every plotters backend.
trait Drawing {
    fn draw<DB: DrawingBackend>(&self, root: DrawingArea<DB, Shift>) -> Result<(), String>;
}

impl Drawing for Figure {
    fn draw<DB: DrawingBackend>(&self, root: DrawingArea<DB, Shift>) -> Result<(), String> {
        draw_figure(root, self)
    }
}

impl Drawing for TopView {
    fn draw<DB: DrawingBackend>(&self, root: DrawingArea<DB, Shift>) -> Result<(), String> {
        draw_top_view(root, self)
    }
}

/// Draws `item` on an SVG and a bitmap backend of `size` and writes both files.
fn write_both<D: Drawing>(
    dir: &Path,
    stem: &str,
    size: (u32, u32),
    item: &D,
) -> Result<Vec<String>, ReportError> {
    check_stem(stem)?;
    register_fonts()?;
    fs::create_dir_all(dir).map_err(|e| ReportError::io("cannot create directory", dir, e))?;
    let (png_name, svg_name) = (format!("{stem}.png"), format!("{stem}.svg"));
    let (png_path, svg_path) = (dir.join(&png_name), dir.join(&svg_name));

    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        item.draw(root).map_err(|message| ReportError::Render {
            path: svg_path.clone(),
            message,
        })?;
    }

    let bytes = usize::try_from(u64::from(size.0) * u64::from(size.1) * 3).map_err(|_| ReportError::Png {
        path: png_path.clone(),
        message: format!("{}×{} pixels do not fit in memory", size.0, size.1),
    })?;
    let mut rgb = vec![0u8; bytes];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, size).into_drawing_area();
        item.draw(root).map_err(|message| ReportError::Render {
            path: png_path.clone(),
            message,
        })?;
    }
    // Both drawn before either is written: a drawing error leaves neither file.
    let png = encode_png(&png_path, size, &rgb)?;
    super::write_atomic(&svg_path, svg.as_bytes())?;
    super::write_atomic(&png_path, &png)?;
    Ok(vec![png_name, svg_name])
}

fn check_stem(stem: &str) -> Result<(), ReportError> {
    let bad = stem.is_empty()
        || stem == "."
        || stem == ".."
        || stem.contains(['/', '\\'])
        || Path::new(stem).components().count() != 1;
    if bad {
        return Err(ReportError::invalid(
            format!("{stem:?} is not a plain file stem"),
            "give a file name without directory and extension, e.g. \"fig4_tracking\"",
        ));
    }
    Ok(())
}

/// Registers the embedded DejaVu Sans (regular and bold) with plotters, once per process.
fn register_fonts() -> Result<(), ReportError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        register_font(FAMILY, FontStyle::Normal, dejavu::sans::regular()).is_ok()
            && register_font(FAMILY, FontStyle::Bold, dejavu::sans::bold()).is_ok()
    });
    if ok {
        Ok(())
    } else {
        Err(ReportError::invalid(
            "the embedded DejaVu Sans font could not be parsed",
            "this is a build problem: check the version of the dejavu crate",
        ))
    }
}

/// The PNG file of an RGB image (errors name `path`).
fn encode_png(path: &Path, (w, h): (u32, u32), rgb: &[u8]) -> Result<Vec<u8>, ReportError> {
    let png_err = |e: png::EncodingError| match e {
        png::EncodingError::IoError(io) => ReportError::io("cannot write", path, io),
        other => ReportError::Png {
            path: path.to_path_buf(),
            message: other.to_string(),
        },
    };
    let mut bytes = Vec::new();
    let mut encoder = png::Encoder::new(&mut bytes, w, h);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    let mut writer = encoder.write_header().map_err(png_err)?;
    writer.write_image_data(rgb).map_err(png_err)?;
    writer.finish().map_err(png_err)?;
    Ok(bytes)
}

fn msg<E: Display>(e: E) -> String {
    e.to_string()
}

fn title_style(size: u32) -> TextStyle<'static> {
    TextStyle::from((FAMILY, f64::from(size), FontStyle::Bold))
}

fn text_style(size: u32) -> TextStyle<'static> {
    TextStyle::from((FAMILY, f64::from(size)))
}

/// Splits `points` into runs of finite points (a non-finite point ends a run).
fn finite_runs(points: impl Iterator<Item = (f64, f64)>) -> Vec<Vec<(f64, f64)>> {
    let mut runs = Vec::new();
    let mut run = Vec::new();
    for (x, y) in points {
        if x.is_finite() && y.is_finite() {
            run.push((x, y));
        } else if !run.is_empty() {
            runs.push(std::mem::take(&mut run));
        }
    }
    if !run.is_empty() {
        runs.push(run);
    }
    runs
}

/// Smallest and largest finite value, if any.
fn finite_bounds(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    values.filter(|v| v.is_finite()).fold(None, |acc, v| match acc {
        None => Some((v, v)),
        Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
    })
}

/// Largest axis bound: keeps the axis span finite (plotters does not terminate on an infinite span).
const AXIS_LIMIT: f64 = f64::MAX / 4.0;

/// `v` clamped to `±AXIS_LIMIT`.
fn axis(v: f64) -> f64 {
    v.clamp(-AXIS_LIMIT, AXIS_LIMIT)
}

/// Widens `[lo, hi]` by `frac` of its span on both sides, or to a unit-ish interval when it is a point;
/// the result stays within `±AXIS_LIMIT`.
fn padded((lo, hi): (f64, f64), frac: f64) -> (f64, f64) {
    let (lo, hi) = (
        lo.clamp(-AXIS_LIMIT, AXIS_LIMIT),
        hi.clamp(-AXIS_LIMIT, AXIS_LIMIT),
    );
    let span = hi - lo;
    let pad = if span > 0.0 {
        span * frac
    } else {
        (0.05 * lo.abs().max(hi.abs())).max(0.5)
    };
    ((lo - pad).max(-AXIS_LIMIT), (hi + pad).min(AXIS_LIMIT))
}

/// Tick label of `v` on an axis spanning `span`: fixed-point with as many decimals as the span needs
/// (three significant digits of it) when the span lies in `[1e-4, 1e6)`, scientific otherwise; trailing
/// zeros trimmed, and values within rounding noise of zero written `0`.
fn tick_label(v: f64, span: f64) -> String {
    if !v.is_finite() {
        return v.to_string();
    }
    let span = if span.is_finite() && span > 0.0 { span } else { 1.0 };
    if v.abs() < span * 1e-9 {
        return "0".to_string();
    }
    if (1e-4..1e6).contains(&span) {
        let decimals = (3.0 - span.log10().floor()).clamp(0.0, 15.0) as usize;
        let mut s = format!("{v:.decimals$}");
        if s.contains('.') {
            s.truncate(s.trim_end_matches('0').trim_end_matches('.').len());
        }
        return s;
    }
    // Significant digits: enough to tell ticks apart when the axis is offset from zero.
    let digits = ((v.abs().max(span).log10() - span.log10()).floor() + 2.0).clamp(1.0, 15.0) as usize;
    let s = format!("{v:.digits$e}");
    match s.split_once('e') {
        Some((mantissa, exp)) if mantissa.contains('.') => {
            format!("{}e{exp}", mantissa.trim_end_matches('0').trim_end_matches('.'))
        }
        _ => s,
    }
}

/// Points of each finite run as a path; a run of one point as a dot (a path of one point is invisible).
fn run_elements<DB: DrawingBackend>(
    runs: Vec<Vec<(f64, f64)>>,
    style: ShapeStyle,
) -> impl Iterator<Item = DynElement<'static, DB, (f64, f64)>> {
    runs.into_iter().map(move |run| match run.as_slice() {
        [p] => Circle::new(*p, 3, style.filled()).into_dyn(),
        _ => PathElement::new(run, style).into_dyn(),
    })
}

fn draw_figure<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, figure: &Figure) -> Result<(), String> {
    root.fill(&WHITE).map_err(msg)?;
    let (_, height) = root.dim_in_pixel();
    let (top, body) = root.split_vertically(TITLE_HEIGHT.min(height));
    top.titled(&figure.title, title_style(22)).map_err(msg)?;
    for (area, plot) in body
        .split_evenly((figure.panels.len(), 1))
        .iter()
        .zip(&figure.panels)
    {
        draw_line_plot(area, plot)?;
    }
    root.present().map_err(msg)
}

fn draw_line_plot<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, plot: &LinePlot) -> Result<(), String> {
    let xs = plot
        .series
        .iter()
        .flat_map(|s| s.x.iter().copied())
        .chain(plot.shaded.iter().flat_map(|&(a, b, _)| [a, b]));
    let x_range = padded(finite_bounds(xs).unwrap_or((0.0, 1.0)), 0.0);
    let ys = plot.series.iter().flat_map(|s| s.y.iter().copied());
    let y_range = padded(finite_bounds(ys).unwrap_or((0.0, 1.0)), 0.05);

    let mut chart = ChartBuilder::on(area)
        .caption(&plot.title, text_style(17))
        .margin(8)
        .margin_right(20)
        .x_label_area_size(42)
        .y_label_area_size(72)
        .build_cartesian_2d(x_range.0..x_range.1, y_range.0..y_range.1)
        .map_err(msg)?;
    chart
        .configure_mesh()
        .x_desc(plot.x_label.as_str())
        .y_desc(plot.y_label.as_str())
        .x_label_formatter(&|v| tick_label(*v, x_range.1 - x_range.0))
        .y_label_formatter(&|v| tick_label(*v, y_range.1 - y_range.0))
        .label_style(text_style(13))
        .axis_desc_style(text_style(14))
        .bold_line_style(BLACK.mix(0.12))
        .light_line_style(BLACK.mix(0.04))
        .draw()
        .map_err(msg)?;

    let mut shade_labels: Vec<&str> = Vec::new();
    for (a, b, label) in &plot.shaded {
        let (a, b) = (a.min(*b).max(x_range.0), a.max(*b).min(x_range.1));
        if !(a.is_finite() && b.is_finite() && a < b) {
            continue;
        }
        let index = shade_labels.iter().position(|l| l == label);
        let color = FILL_COLORS[index.unwrap_or(shade_labels.len()) % FILL_COLORS.len()].mix(0.3);
        let rect = Rectangle::new([(a, y_range.0), (b, y_range.1)], color.filled());
        let anno = chart.draw_series(std::iter::once(rect)).map_err(msg)?;
        if index.is_none() {
            shade_labels.push(label);
            anno.label(label.as_str())
                .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 20, y + 6)], color.filled()));
        }
    }
    for (i, s) in plot.series.iter().enumerate() {
        let color = LINE_COLORS[i % LINE_COLORS.len()];
        let style = color.stroke_width(2);
        let runs = finite_runs(s.x.iter().copied().zip(s.y.iter().copied()));
        chart
            .draw_series(run_elements(runs, style))
            .map_err(msg)?
            .label(s.label.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
    }
    if !plot.series.is_empty() || !shade_labels.is_empty() {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.4))
            .label_font(text_style(13))
            .draw()
            .map_err(msg)?;
    }
    Ok(())
}

fn draw_top_view<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, view: &TopView) -> Result<(), String> {
    root.fill(&WHITE).map_err(msg)?;
    let (_, height) = root.dim_in_pixel();
    let (top, body) = root.split_vertically(TITLE_HEIGHT.min(height));
    top.titled(&view.title, title_style(22)).map_err(msg)?;
    for (area, panel) in body.split_evenly((1, view.panels.len())).iter().zip(&view.panels) {
        draw_top_panel(area, panel)?;
    }
    root.present().map_err(msg)
}

/// Margins and label areas of a top panel (px), used to compute the plotting area for equal scaling.
const TOP_MARGIN: u32 = 10;
const TOP_X_LABELS: u32 = 42;
const TOP_Y_LABELS: u32 = 64;

fn draw_top_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, panel: &TopPanel) -> Result<(), String> {
    let area = area.titled(&panel.title, text_style(17)).map_err(msg)?;
    let (w, h) = area.dim_in_pixel();
    let plot_w = f64::from(w.saturating_sub(2 * TOP_MARGIN + TOP_Y_LABELS).max(1));
    let plot_h = f64::from(h.saturating_sub(2 * TOP_MARGIN + TOP_X_LABELS).max(1));

    let all = || {
        panel
            .polygons
            .iter()
            .flat_map(|p| p.points.iter())
            .chain(panel.paths.iter().flat_map(|p| p.points.iter()))
    };
    let bx = padded(finite_bounds(all().map(|p| p[0])).unwrap_or((-0.5, 0.5)), 0.08);
    let by = padded(finite_bounds(all().map(|p| p[1])).unwrap_or((-0.5, 0.5)), 0.08);
    // Equal scale: the same metres per pixel on both axes, the data centred.
    let scale = ((bx.1 - bx.0) / plot_w).max((by.1 - by.0) / plot_h);
    let (cx, cy) = (0.5 * (bx.0 + bx.1), 0.5 * (by.0 + by.1));
    let (hx, hy) = (0.5 * scale * plot_w, 0.5 * scale * plot_h);

    let mut chart = ChartBuilder::on(&area)
        .margin(TOP_MARGIN)
        .x_label_area_size(TOP_X_LABELS)
        .y_label_area_size(TOP_Y_LABELS)
        .build_cartesian_2d(axis(cx - hx)..axis(cx + hx), axis(cy - hy)..axis(cy + hy))
        .map_err(msg)?;
    chart
        .configure_mesh()
        .x_desc("x (m)")
        .y_desc("y (m)")
        .x_label_formatter(&|v| tick_label(*v, 2.0 * hx))
        .y_label_formatter(&|v| tick_label(*v, 2.0 * hy))
        .label_style(text_style(13))
        .axis_desc_style(text_style(14))
        .bold_line_style(BLACK.mix(0.12))
        .light_line_style(BLACK.mix(0.04))
        .draw()
        .map_err(msg)?;

    let mut any = false;
    for (i, poly) in panel.polygons.iter().enumerate() {
        let color = FILL_COLORS[i % FILL_COLORS.len()];
        let pts: Vec<(f64, f64)> = poly
            .points
            .iter()
            .filter(|p| p[0].is_finite() && p[1].is_finite())
            .map(|p| (p[0], p[1]))
            .collect();
        let mut outline = pts.clone();
        if let Some(&first) = pts.first() {
            outline.push(first);
        }
        chart
            .draw_series(std::iter::once(Polygon::new(pts, color.mix(0.18).filled())))
            .map_err(msg)?;
        let line = color.stroke_width(2);
        chart
            .draw_series(std::iter::once(PathElement::new(outline, line)))
            .map_err(msg)?
            .label(poly.label.as_str())
            .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 20, y + 6)], color.mix(0.5).filled()));
        any = true;
    }
    for (i, path) in panel.paths.iter().enumerate() {
        let color = LINE_COLORS[i % LINE_COLORS.len()];
        let style = color.stroke_width(2);
        let runs = finite_runs(path.points.iter().map(|p| (p[0], p[1])));
        let start = runs.first().and_then(|r| r.first()).copied();
        let end = runs.last().and_then(|r| r.last()).copied();
        chart
            .draw_series(run_elements(runs, style))
            .map_err(msg)?
            .label(path.label.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
        let markers = start
            .map(|p| Circle::new(p, 5, color.stroke_width(2)))
            .into_iter()
            .chain(end.map(|p| Circle::new(p, 5, color.filled())));
        chart.draw_series(markers).map_err(msg)?;
        any = true;
    }
    if any {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.4))
            .label_font(text_style(13))
            .draw()
            .map_err(msg)?;
    }
    Ok(())
}
