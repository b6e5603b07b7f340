//! Figures on plain data, drawn with plotters to PNG and SVG from the same
//! drawing code: grids of line panels (with shaded spans, vertical markers
//! and categorical y axes for predicted labels) and grids of normalised
//! confusion matrices.
//!
//! The font is the repository's DejaVu Sans, embedded with `include_bytes!`
//! and registered once as `sans-serif` (plotters' `ab_glyph` backend has no
//! system fonts).

use crate::{io, Error, Result};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;
use std::sync::Once;

static FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// Registers the embedded font as `sans-serif` (idempotent).
pub fn ensure_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The font is part of the repository; failure would be a broken build.
        plotters::style::register_font("sans-serif", FontStyle::Normal, FONT)
            .unwrap_or_else(|_| panic!("embedded DejaVuSans.ttf is not a valid font"));
    });
}

/// The series colours (matplotlib's tab10), cycled by index.
pub const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// One line of a panel.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend name.
    pub name: String,
    /// `(x, y)` points, drawn in order; a non-finite point breaks the line
    /// (a gap in the data is drawn as one).
    pub points: Vec<(f64, f64)>,
    /// Index into [`PALETTE`].
    pub color: usize,
    /// Draw a marker at each point (for sparse data such as sweeps).
    pub markers: bool,
}

impl Series {
    /// A line series with colour index `color`.
    #[must_use]
    pub fn new(name: impl Into<String>, points: Vec<(f64, f64)>, color: usize) -> Self {
        Series {
            name: name.into(),
            points,
            color,
            markers: false,
        }
    }

    /// Draws markers at the points.
    #[must_use]
    pub fn with_markers(mut self) -> Self {
        self.markers = true;
        self
    }
}

/// A shaded interval of x.
#[derive(Debug, Clone, PartialEq)]
pub struct Span {
    /// Start (x units).
    pub start: f64,
    /// End (x units).
    pub end: f64,
    /// Legend name (one legend entry per distinct name).
    pub name: String,
    /// Fill colour (drawn at 25 % opacity).
    pub color: RGBColor,
}

/// Yellow, for the idle phase (as in the paper's figure 5).
pub const IDLE_COLOR: RGBColor = RGBColor(240, 200, 40);
/// Blue, for the action phase (as in the paper's figure 5).
pub const ACTION_COLOR: RGBColor = RGBColor(70, 130, 220);

/// Where a panel's legend goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Legend {
    /// No legend.
    None,
    /// Upper right corner.
    UpperRight,
    /// Lower right corner.
    LowerRight,
    /// Upper left corner.
    UpperLeft,
    /// Lower left corner.
    LowerLeft,
}

/// One chart of a figure.
#[derive(Debug, Clone, PartialEq)]
pub struct Panel {
    /// Caption above the chart.
    pub title: String,
    /// X axis description.
    pub x_label: String,
    /// Y axis description.
    pub y_label: String,
    /// The lines.
    pub series: Vec<Series>,
    /// Shaded intervals, drawn under the lines.
    pub spans: Vec<Span>,
    /// Vertical markers `(x, name)`, drawn as thin grey lines.
    pub vlines: Vec<(f64, String)>,
    /// Fixed x range (else the data's).
    pub x_range: Option<(f64, f64)>,
    /// Fixed y range (else the data's, padded).
    pub y_range: Option<(f64, f64)>,
    /// Categorical y axis: tick `i` is labelled `y_ticks[i]` (for predicted labels).
    pub y_ticks: Option<Vec<String>>,
    /// Categorical x axis: tick `i` is labelled `x_ticks[i]` (for classes).
    pub x_ticks: Option<Vec<String>>,
    /// Legend position.
    pub legend: Legend,
}

impl Panel {
    /// An empty panel.
    #[must_use]
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> Self {
        Panel {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            series: Vec::new(),
            spans: Vec::new(),
            vlines: Vec::new(),
            x_range: None,
            y_range: None,
            y_ticks: None,
            x_ticks: None,
            legend: Legend::UpperRight,
        }
    }

    /// Adds a series.
    #[must_use]
    pub fn series(mut self, s: Series) -> Self {
        self.series.push(s);
        self
    }

    /// Adds a shaded span.
    #[must_use]
    pub fn span(mut self, s: Span) -> Self {
        self.spans.push(s);
        self
    }

    /// Adds a vertical marker.
    #[must_use]
    pub fn vline(mut self, x: f64, name: impl Into<String>) -> Self {
        self.vlines.push((x, name.into()));
        self
    }

    /// Fixes the y range.
    #[must_use]
    pub fn y_range(mut self, lo: f64, hi: f64) -> Self {
        self.y_range = Some((lo, hi));
        self
    }

    /// Fixes the x range.
    #[must_use]
    pub fn x_range(mut self, lo: f64, hi: f64) -> Self {
        self.x_range = Some((lo, hi));
        self
    }

    /// Makes the y axis categorical with these tick labels (y = 0, 1, ...).
    #[must_use]
    pub fn y_ticks(mut self, ticks: Vec<String>) -> Self {
        let n = ticks.len() as f64;
        self.y_ticks = Some(ticks);
        self.y_range = Some((-0.5, n - 0.5));
        self
    }

    /// A categorical x axis: value `i` is labelled `ticks[i]`.
    #[must_use]
    pub fn x_ticks(mut self, ticks: Vec<String>) -> Self {
        self.x_ticks = Some(ticks);
        self
    }

    /// Sets the legend position.
    #[must_use]
    pub fn legend(mut self, l: Legend) -> Self {
        self.legend = l;
        self
    }

    fn data_ranges(&self) -> ((f64, f64), (f64, f64)) {
        let mut xr = (f64::INFINITY, f64::NEG_INFINITY);
        let mut yr = (f64::INFINITY, f64::NEG_INFINITY);
        for s in &self.series {
            for &(x, y) in &s.points {
                if x.is_finite() && y.is_finite() {
                    xr = (xr.0.min(x), xr.1.max(x));
                    yr = (yr.0.min(y), yr.1.max(y));
                }
            }
        }
        for s in &self.spans {
            xr = (xr.0.min(s.start), xr.1.max(s.end));
        }
        let fix = |r: (f64, f64)| {
            if !r.0.is_finite() {
                (0.0, 1.0)
            } else if r.1 - r.0 < 1e-12 {
                (r.0 - 0.5, r.1 + 0.5)
            } else {
                r
            }
        };
        let xr = self.x_range.unwrap_or_else(|| fix(xr));
        let yr = self.y_range.unwrap_or_else(|| {
            let (a, b) = fix(yr);
            let pad = 0.06 * (b - a);
            (a - pad, b + pad)
        });
        (xr, yr)
    }
}

/// A figure: a title and a grid of panels (row-major).
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// Title across the top.
    pub title: String,
    /// Grid rows.
    pub rows: usize,
    /// Grid columns.
    pub cols: usize,
    /// The panels, row-major, at most `rows * cols`.
    pub panels: Vec<Panel>,
    /// Pixel size `(width, height)`.
    pub size: (u32, u32),
}

impl Figure {
    /// A figure with a grid of `rows × cols` panels, sized 560 × 380 px per panel.
    #[must_use]
    pub fn grid(title: impl Into<String>, rows: usize, cols: usize, panels: Vec<Panel>) -> Self {
        Figure {
            title: title.into(),
            rows,
            cols,
            panels,
            size: (560 * cols as u32, 380 * rows as u32 + 50),
        }
    }

    /// Sets the pixel size.
    #[must_use]
    pub fn size(mut self, w: u32, h: u32) -> Self {
        self.size = (w, h);
        self
    }
}

type DrawResult<DB> =
    std::result::Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

fn draw_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, p: &Panel) -> DrawResult<DB> {
    let ((x0, x1), (y0, y1)) = p.data_ranges();
    let mut chart = ChartBuilder::on(area)
        .caption(&p.title, ("sans-serif", 19))
        .margin(10)
        .x_label_area_size(42)
        .y_label_area_size(if p.y_ticks.is_some() { 58 } else { 66 })
        .build_cartesian_2d(x0..x1, y0..y1)?;
    let (xt, yt) = (p.x_ticks.clone(), p.y_ticks.clone());
    let x_fmt = move |v: &f64| axis_label(xt.as_deref(), *v);
    let cat_fmt = move |v: &f64| axis_label(yt.as_deref(), *v);
    {
        let mut mesh = chart.configure_mesh();
        mesh.x_desc(&p.x_label)
            .y_desc(&p.y_label)
            .label_style(("sans-serif", 14))
            .axis_desc_style(("sans-serif", 15))
            .light_line_style(RGBColor(235, 235, 235))
            .y_label_formatter(&cat_fmt);
        if let Some(t) = &p.y_ticks {
            mesh.y_labels(t.len());
        }
        if let Some(t) = &p.x_ticks {
            mesh.x_label_formatter(&x_fmt).x_labels(t.len());
        }
        mesh.draw()?;
    }
    let mut seen = Vec::<String>::new();
    for s in &p.spans {
        let c = s.color;
        let anno = chart.draw_series(std::iter::once(Rectangle::new(
            [(s.start, y0), (s.end, y1)],
            c.mix(0.25).filled(),
        )))?;
        if p.legend != Legend::None && !seen.contains(&s.name) && !s.name.is_empty() {
            seen.push(s.name.clone());
            anno.label(s.name.clone()).legend(move |(x, y)| {
                Rectangle::new([(x, y - 6), (x + 20, y + 6)], c.mix(0.35).filled())
            });
        }
    }
    for (x, name) in &p.vlines {
        let anno = chart.draw_series(LineSeries::new(
            vec![(*x, y0), (*x, y1)],
            BLACK.mix(0.55).stroke_width(1),
        ))?;
        if p.legend != Legend::None && !name.is_empty() && !seen.contains(name) {
            seen.push(name.clone());
            anno.label(name.clone())
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.mix(0.55)));
        }
    }
    for s in &p.series {
        let c = PALETTE[s.color % PALETTE.len()];
        let finite = |&(x, y): &(f64, f64)| x.is_finite() && y.is_finite();
        let pts: Vec<(f64, f64)> = s.points.iter().copied().filter(finite).collect();
        // A non-finite point breaks the line: each run of finite points is
        // drawn on its own, so a missing value is a gap, not a bridge.
        let runs: Vec<&[(f64, f64)]> = s
            .points
            .split(|q| !finite(q))
            .filter(|r| !r.is_empty())
            .collect();
        for r in runs.iter().skip(1) {
            chart.draw_series(LineSeries::new(r.to_vec(), c.stroke_width(2)))?;
        }
        // The first run carries the legend entry (drawn last: the label
        // borrows the chart).
        let first = runs.first().map_or_else(Vec::new, |r| r.to_vec());
        let anno = chart.draw_series(LineSeries::new(first, c.stroke_width(2)))?;
        if p.legend != Legend::None && !s.name.is_empty() {
            anno.label(s.name.clone()).legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
            });
        }
        if s.markers {
            chart.draw_series(pts.iter().map(|&(x, y)| Circle::new((x, y), 4, c.filled())))?;
        }
    }
    let pos = match p.legend {
        Legend::None => return Ok(()),
        Legend::UpperRight => SeriesLabelPosition::UpperRight,
        Legend::LowerRight => SeriesLabelPosition::LowerRight,
        Legend::UpperLeft => SeriesLabelPosition::UpperLeft,
        Legend::LowerLeft => SeriesLabelPosition::LowerLeft,
    };
    if !seen.is_empty() || p.series.iter().any(|s| !s.name.is_empty()) {
        chart
            .configure_series_labels()
            .position(pos)
            .label_font(("sans-serif", 13))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.4))
            .draw()?;
    }
    Ok(())
}

fn draw_figure<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, fig: &Figure) -> DrawResult<DB> {
    root.fill(&WHITE)?;
    let body = if fig.title.is_empty() {
        root.clone()
    } else {
        root.titled(&fig.title, ("sans-serif", 24))?
    };
    let cells = body.split_evenly((fig.rows.max(1), fig.cols.max(1)));
    for (area, panel) in cells.iter().zip(&fig.panels) {
        draw_panel(area, panel)?;
    }
    root.present()
}

/// One confusion matrix: class labels and counts `counts[true][predicted]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Confusion {
    /// Caption (the model).
    pub title: String,
    /// Class labels, in matrix order.
    pub labels: Vec<String>,
    /// Counts, rows = true class, columns = predicted class.
    pub counts: Vec<Vec<f64>>,
}

impl Confusion {
    /// Row-normalised matrix (each true class sums to 1; an empty row stays 0).
    #[must_use]
    pub fn normalised(&self) -> Vec<Vec<f64>> {
        self.counts
            .iter()
            .map(|r| {
                let s: f64 = r.iter().sum();
                r.iter()
                    .map(|&v| if s > 0.0 { v / s } else { 0.0 })
                    .collect()
            })
            .collect()
    }
}

fn heat(v: f64) -> RGBColor {
    let v = v.clamp(0.0, 1.0);
    let lerp = |a: f64, b: f64| (a + (b - a) * v).round() as u8;
    RGBColor(lerp(247.0, 8.0), lerp(251.0, 48.0), lerp(255.0, 107.0))
}

fn draw_confusion<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    c: &Confusion,
) -> DrawResult<DB> {
    let (w, h) = area.dim_in_pixel();
    let (w, h) = (w as i32, h as i32);
    let n = c.labels.len().max(1) as i32;
    let top = 40;
    let left = 70;
    let bottom = 50;
    let side = ((w - left - 20).min(h - top - bottom)).max(10);
    let cell = side / n;
    let center = Pos::new(HPos::Center, VPos::Center);
    let title = TextStyle::from(("sans-serif", 19).into_font()).pos(center);
    area.draw(&Text::new(
        c.title.clone(),
        (left + cell * n / 2, top / 2),
        title,
    ))?;
    let m = c.normalised();
    for (i, row) in m.iter().enumerate() {
        for (j, &v) in row.iter().enumerate() {
            let (x, y) = (left + j as i32 * cell, top + i as i32 * cell);
            area.draw(&Rectangle::new(
                [(x, y), (x + cell, y + cell)],
                heat(v).filled(),
            ))?;
            area.draw(&Rectangle::new(
                [(x, y), (x + cell, y + cell)],
                BLACK.mix(0.3),
            ))?;
            // The paper's figure 4 leaves 0 % cells blank.
            if v > 0.0 {
                let txt_color = if v > 0.5 { WHITE } else { BLACK };
                let style = TextStyle::from(("sans-serif", 15).into_font())
                    .color(&txt_color)
                    .pos(center);
                area.draw(&Text::new(
                    format!("{:.1}%", 100.0 * v),
                    (x + cell / 2, y + cell / 2),
                    style,
                ))?;
            }
        }
    }
    let lab = TextStyle::from(("sans-serif", 15).into_font()).pos(center);
    for (k, l) in c.labels.iter().enumerate() {
        let k = k as i32;
        area.draw(&Text::new(
            l.clone(),
            (left + k * cell + cell / 2, top + n * cell + 14),
            lab.clone(),
        ))?;
        area.draw(&Text::new(
            l.clone(),
            (left - 22, top + k * cell + cell / 2),
            lab.clone(),
        ))?;
    }
    area.draw(&Text::new(
        "predicted class".to_owned(),
        (left + n * cell / 2, top + n * cell + 36),
        lab.clone(),
    ))?;
    let vert = TextStyle::from(
        ("sans-serif", 15)
            .into_font()
            .transform(FontTransform::Rotate270),
    )
    .pos(center);
    area.draw(&Text::new(
        "true class".to_owned(),
        (14, top + n * cell / 2),
        vert,
    ))?;
    Ok(())
}

fn draw_confusions<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    title: &str,
    cols: usize,
    mats: &[Confusion],
) -> DrawResult<DB> {
    root.fill(&WHITE)?;
    let body = root.titled(title, ("sans-serif", 22))?;
    let rows = mats.len().div_ceil(cols.max(1)).max(1);
    let cells = body.split_evenly((rows, cols.max(1)));
    for (a, c) in cells.iter().zip(mats) {
        draw_confusion(a, c)?;
    }
    root.present()
}

/// Draws through `draw` into `<dir>/<stem>.png` and `<dir>/<stem>.svg`
/// (each through a temporary file and a rename).
fn write_both<F, G>(dir: &Path, stem: &str, size: (u32, u32), png: F, svg: G) -> Result<()>
where
    F: FnOnce(DrawingArea<BitMapBackend<'_>, Shift>) -> std::result::Result<(), String>,
    G: FnOnce(DrawingArea<SVGBackend<'_>, Shift>) -> std::result::Result<(), String>,
{
    ensure_font();
    let png_path = dir.join(format!("{stem}.png"));
    let tmp = io::temp_sibling(&png_path);
    {
        let root = BitMapBackend::new(&tmp, size).into_drawing_area();
        png(root).map_err(|message| {
            let _ = std::fs::remove_file(&tmp);
            Error::Plot {
                path: png_path.clone(),
                message,
            }
        })?;
    }
    io::finish_atomic(&tmp, &png_path)?;
    let svg_path = dir.join(format!("{stem}.svg"));
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, size).into_drawing_area();
        svg(root).map_err(|message| Error::Plot {
            path: svg_path.clone(),
            message,
        })?;
    }
    io::write_atomic(&svg_path, text.as_bytes())
}

/// An axis label: on a categorical axis (`ticks`) the category at an
/// integer value and nothing between; otherwise the number.
fn axis_label(ticks: Option<&[String]>, v: f64) -> String {
    let Some(t) = ticks else {
        return number_label(v);
    };
    let i = v.round();
    if (v - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < t.len() {
        t[i as usize].clone()
    } else {
        String::new()
    }
}

/// An axis number: 3 decimals without trailing zeros, scientific outside
/// 0.01..10000.
fn number_label(v: f64) -> String {
    let a = v.abs();
    if a != 0.0 && !(0.01..10000.0).contains(&a) {
        format!("{v:.1e}")
    } else {
        let s = format!("{v:.3}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        if s == "-0" {
            "0".into()
        } else {
            s.to_owned()
        }
    }
}

/// Writes a panel figure as `<dir>/<stem>.png` and `.svg`.
pub fn write_figure(dir: &Path, stem: &str, fig: &Figure) -> Result<()> {
    write_both(
        dir,
        stem,
        fig.size,
        |r| draw_figure(r, fig).map_err(|e| e.to_string()),
        |r| draw_figure(r, fig).map_err(|e| e.to_string()),
    )
}

/// Writes a grid of confusion matrices (`cols` per row) as `<dir>/<stem>.png` and `.svg`.
pub fn write_confusions(
    dir: &Path,
    stem: &str,
    title: &str,
    cols: usize,
    mats: &[Confusion],
) -> Result<()> {
    let cols = cols.max(1);
    let rows = mats.len().div_ceil(cols).max(1) as u32;
    let size = (430 * cols as u32, 430 * rows + 40);
    write_both(
        dir,
        stem,
        size,
        |r| draw_confusions(r, title, cols, mats).map_err(|e| e.to_string()),
        |r| draw_confusions(r, title, cols, mats).map_err(|e| e.to_string()),
    )
}

/// Step-plot points of a label sequence: `(t_i, y_i)` held until `t_{i+1}`.
#[must_use]
pub fn step_points(t: &[f64], y: &[f64]) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(2 * t.len());
    for i in 0..t.len().min(y.len()) {
        if i > 0 && y[i] != y[i - 1] {
            out.push((t[i], y[i - 1]));
        }
        out.push((t[i], y[i]));
    }
    out
}

/// Keeps about `max_points` evenly spaced points (plots of 200 Hz signals
/// need no more than a few thousand).
#[must_use]
pub fn thin(points: Vec<(f64, f64)>, max_points: usize) -> Vec<(f64, f64)> {
    if points.len() <= max_points || max_points < 2 {
        return points;
    }
    let step = points.len().div_ceil(max_points);
    let last = *points.last().expect("non-empty");
    let mut v: Vec<_> = points.into_iter().step_by(step).collect();
    if v.last() != Some(&last) {
        v.push(last);
    }
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn step_points_hold_the_previous_value() {
        let p = step_points(&[0.0, 1.0, 2.0], &[0.0, 0.0, 2.0]);
        assert_eq!(p, vec![(0.0, 0.0), (1.0, 0.0), (2.0, 0.0), (2.0, 2.0)]);
    }

    #[test]
    fn thin_keeps_ends() {
        let pts: Vec<_> = (0..1001).map(|i| (i as f64, 0.0)).collect();
        let t = thin(pts, 100);
        assert!(t.len() <= 102);
        assert_eq!(t[0].0, 0.0);
        assert_eq!(t.last().unwrap().0, 1000.0);
    }

    #[test]
    fn confusion_rows_normalise() {
        let c = Confusion {
            title: "m".into(),
            labels: vec!["a".into(), "b".into()],
            counts: vec![vec![3.0, 1.0], vec![0.0, 0.0]],
        };
        assert_eq!(c.normalised(), vec![vec![0.75, 0.25], vec![0.0, 0.0]]);
    }

    #[test]
    fn figures_are_written_as_png_and_svg() {
        let d = tempfile::tempdir().unwrap();
        let panel = Panel::new("p", "t (s)", "P (W)")
            .series(Series::new("a", vec![(0.0, 1.0), (1.0, 2.0)], 0).with_markers())
            .span(Span {
                start: 0.2,
                end: 0.4,
                name: "idle".into(),
                color: IDLE_COLOR,
            })
            .vline(0.5, "beep");
        let cat = Panel::new("labels", "t", "")
            .series(Series::new("", step_points(&[0.0, 1.0], &[0.0, 2.0]), 1))
            .y_ticks(vec!["idle".into(), "g1".into(), "g2".into()])
            .legend(Legend::None);
        write_figure(d.path(), "f", &Figure::grid("F", 1, 2, vec![panel, cat])).unwrap();
        let c = Confusion {
            title: "m".into(),
            labels: vec!["idle".into(), "g1".into()],
            counts: vec![vec![3.0, 1.0], vec![0.0, 2.0]],
        };
        write_confusions(d.path(), "c", "C", 2, &[c.clone(), c]).unwrap();
        for f in ["f.png", "f.svg", "c.png", "c.svg"] {
            let m = std::fs::metadata(d.path().join(f)).unwrap();
            assert!(m.len() > 1000, "{f} too small");
        }
        let png = std::fs::read(d.path().join("f.png")).unwrap();
        assert_eq!(&png[1..4], b"PNG");
        let n = std::fs::read_dir(d.path()).unwrap().count();
        assert_eq!(n, 4, "no temporary files left");
    }
}
