//! The figure of one trial (`comanip plot-trial`): per partner, the handle
//! force, the handle velocity, the raw power and the power projected on each
//! goal direction against time, with the true intent shaded and the true
//! phase drawn as a band (when the recording carries ground truth) and the
//! beep dashed; under them a top view of the trial and the tray's yaw.
//!
//! The powers are the recognizer's own ([`recognizer::power::PowerSignals`]:
//! horizontal force and velocity, paper Eq. 1 and 2), so the figure shows
//! the signals the recognizer sees, not a second version of them.
//!
//! The top view is drawn in the world frame as seen from above, x (forward,
//! the direction of the middle goal of the default study) to the right and
//! y (left) up, with one metre the same length on both axes: the paths of
//! both handles and of the tray centre, the handle line (handle 1 to
//! handle 2, which turns with the tray) every [`SNAPSHOT_PERIOD`] seconds,
//! darker as time goes on, the goals with their names and the start. Beside
//! it, the tray's yaw relative to its start against time (from the tray
//! orientation when the rig logs it, else from the handle line).
//!
//! Drawing is plotters (PNG or SVG from the same code) with the palette and
//! font of [`crate::plot`].

use std::ops::Range;
use std::path::Path;

use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use recognizer::power::PowerSignals;
use recording::{GroundTruth, Importance, Label, Phase, Recording, TrialMeta};

use crate::plot::{ensure_font, PALETTE};
use crate::{io, Error, Result};

/// Seconds between two handle lines of the top view.
pub const SNAPSHOT_PERIOD: f64 = 0.5;

/// The output formats, chosen by the file extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ImageFormat {
    /// `.png`
    Png,
    /// `.svg`
    Svg,
}

impl ImageFormat {
    /// The format of `path` by its extension (case-insensitive), if known.
    #[must_use]
    pub fn of(path: &Path) -> Option<ImageFormat> {
        match path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase)
            .as_deref()
        {
            Some("png") => Some(ImageFormat::Png),
            Some("svg") => Some(ImageFormat::Svg),
            _ => None,
        }
    }
}

const FONT: &str = "sans-serif";

/// Shading of the idle intent (goals take the palette colour of their index).
const IDLE_INTENT_COLOR: RGBColor = RGBColor(150, 150, 150);
/// Force and velocity components x, y, z.
const AXIS_COLORS: [RGBColor; 3] = [
    RGBColor(200, 30, 30),
    RGBColor(20, 140, 40),
    RGBColor(30, 50, 210),
];
/// Handle 1 and handle 2 in the top view (apart from the goal colours).
const HANDLE_COLORS: [RGBColor; 2] = [RGBColor(170, 20, 120), RGBColor(0, 120, 120)];

fn goal_color(i: usize) -> RGBColor {
    PALETTE[(i.max(1) - 1) % PALETTE.len()]
}

fn label_color(l: Label) -> RGBColor {
    match l.goal_index() {
        None => IDLE_INTENT_COLOR,
        Some(i) => goal_color(i),
    }
}

fn phase_color(p: Phase) -> RGBColor {
    match p {
        Phase::Rest => RGBColor(170, 170, 170),
        Phase::Lift => RGBColor(240, 190, 0),
        Phase::Hold => RGBColor(200, 160, 90),
        Phase::Negotiate => RGBColor(220, 60, 50),
        Phase::Navigate => RGBColor(40, 130, 220),
        Phase::Release => RGBColor(90, 180, 90),
    }
}

/// The curves of one partner.
struct PartnerCurves {
    force: [Vec<f64>; 3],
    velocity: [Vec<f64>; 3],
    power: Vec<f64>,
    projected: Vec<Vec<f64>>,
}

fn curves(rec: &Recording) -> [PartnerCurves; 2] {
    let PowerSignals { raw, projected } = PowerSignals::compute(rec);
    let [r0, r1] = raw;
    let [p0, p1] = projected;
    let comp = |v: &[[f64; 3]], i: usize| v.iter().map(|a| a[i]).collect::<Vec<_>>();
    let of = |k: usize, power: Vec<f64>, projected: Vec<Vec<f64>>| {
        let h = &rec.handles[k];
        PartnerCurves {
            force: [comp(&h.force, 0), comp(&h.force, 1), comp(&h.force, 2)],
            velocity: [
                comp(&h.velocity, 0),
                comp(&h.velocity, 1),
                comp(&h.velocity, 2),
            ],
            power,
            projected,
        }
    };
    [of(0, r0, p0), of(1, r1, p1)]
}

/// Runs of equal values: `(start, end_exclusive, value)`.
fn runs<T: Copy + PartialEq>(v: &[T]) -> Vec<(usize, usize, T)> {
    let mut out: Vec<(usize, usize, T)> = Vec::new();
    for (i, &x) in v.iter().enumerate() {
        match out.last_mut() {
            Some(r) if r.2 == x => r.1 = i + 1,
            _ => out.push((i, i + 1, x)),
        }
    }
    out
}

/// Min/max over several series, padded, never empty; `top` extra room
/// (in multiples of the padding) at the top for the phase band.
fn y_range<'a>(series: impl IntoIterator<Item = &'a [f64]>, top: f64) -> Range<f64> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for s in series {
        for &x in s {
            if x.is_finite() {
                lo = lo.min(x);
                hi = hi.max(x);
            }
        }
    }
    if !lo.is_finite() || !hi.is_finite() {
        return -1.0..1.0;
    }
    if hi - lo < 1e-6 {
        lo -= 0.5;
        hi += 0.5;
    }
    let pad = 0.06 * (hi - lo);
    (lo - pad)..(hi + top * pad)
}

fn describe(meta: &TrialMeta, rec: &Recording) -> String {
    let who = |k: usize| {
        let p = meta.partners[k];
        let imp = match p.importance {
            Importance::Hard => "hard",
            Importance::Soft => "soft",
            Importance::Follower => "follower",
        };
        match p.goal {
            Some(g) => format!("P{}: {imp} g{g}", k + 1),
            None => format!("P{}: {imp}", k + 1),
        }
    };
    let mut s = format!(
        "trial {} (dyad {}), {} goals — {}, {}",
        meta.id,
        meta.dyad,
        rec.n_goals(),
        who(0),
        who(1)
    );
    match meta.outcome.reached_goal {
        Some(g) => s.push_str(&format!(" — reached g{g}")),
        None => s.push_str(" — no goal reached"),
    }
    if meta.outcome.timed_out {
        s.push_str(" (timed out)");
    }
    for (k, c) in meta.outcome.conceded_at.iter().enumerate() {
        if let Some(t) = c {
            s.push_str(&format!(", P{} conceded at {t:.2} s", k + 1));
        }
    }
    s
}

struct Panel<'a> {
    title: String,
    unit: &'a str,
    series: Vec<(String, RGBColor, &'a [f64])>,
    y: Range<f64>,
}

type DrawResult<T> = std::result::Result<T, String>;

fn err<E: std::fmt::Debug>(e: E) -> String {
    format!("{e:?}")
}

/// The beep as a dashed vertical line over `y`.
fn beep_dashes(beep: f64, y: &Range<f64>) -> impl Iterator<Item = PathElement<(f64, f64)>> {
    let n = 24;
    let (ylo, seg) = (y.start, (y.end - y.start) / f64::from(n));
    (0..n).step_by(2).map(move |i| {
        let y = ylo + seg * f64::from(i);
        PathElement::new([(beep, y), (beep, y + seg)], BLACK.stroke_width(2))
    })
}

/// Draws the axes of a panel in the one style of these figures: labels in
/// [`FONT`], no light grid lines, faint bold ones.
fn draw_mesh<DB: DrawingBackend>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    x_desc: &str,
    y_desc: &str,
) -> DrawResult<()> {
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .label_style((FONT, 15))
        .axis_desc_style((FONT, 16))
        .light_line_style(WHITE.mix(0.0))
        .bold_line_style(BLACK.mix(0.08))
        .draw()
        .map_err(err)
}

fn time_range(time: &[f64]) -> Range<f64> {
    let t0 = time.first().copied().unwrap_or(0.0);
    let t1 = time.last().copied().unwrap_or(1.0).max(t0 + 1e-3);
    t0..t1
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel<'_>,
    time: &[f64],
    beep: f64,
    truth: Option<(&[Label], &[Phase])>,
    show_x_label: bool,
) -> DrawResult<()> {
    let tr = time_range(time);
    let (t0, t1) = (tr.start, tr.end);
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, (FONT, 20))
        .margin(6)
        .x_label_area_size(if show_x_label { 38 } else { 24 })
        .y_label_area_size(62)
        .build_cartesian_2d(tr, panel.y.clone())
        .map_err(err)?;
    let (ylo, yhi) = (panel.y.start, panel.y.end);
    if let Some((intent, phase)) = truth {
        let at = |i: usize| time.get(i).copied().unwrap_or(t1);
        for (a, b, l) in runs(intent) {
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(at(a), ylo), (at(b), yhi)],
                    label_color(l).mix(0.16).filled(),
                )))
                .map_err(err)?;
        }
        let band = ylo + (yhi - ylo) * 0.95;
        for (a, b, p) in runs(phase) {
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(at(a), band), (at(b), yhi)],
                    phase_color(p).mix(0.85).filled(),
                )))
                .map_err(err)?;
        }
    }
    draw_mesh(
        &mut chart,
        if show_x_label { "t (s)" } else { "" },
        panel.unit,
    )?;
    if ylo < 0.0 && yhi > 0.0 {
        chart
            .draw_series(LineSeries::new([(t0, 0.0), (t1, 0.0)], BLACK.mix(0.35)))
            .map_err(err)?;
    }
    for (name, color, ys) in &panel.series {
        let c = *color;
        chart
            .draw_series(LineSeries::new(
                time.iter().copied().zip(ys.iter().copied()),
                c.stroke_width(2),
            ))
            .map_err(err)?
            .label(name.as_str())
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 18, y)], c.stroke_width(3)));
    }
    chart
        .draw_series(beep_dashes(beep, &panel.y))
        .map_err(err)?;
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .label_font((FONT, 14))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.4))
        .draw()
        .map_err(err)?;
    Ok(())
}

fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    n_goals: usize,
    has_truth: bool,
) -> DrawResult<()> {
    let style = (FONT, 17).into_font().color(&BLACK);
    let mut x = 20i32;
    let y = 14i32;
    let item = |label: String, color: Option<RGBColor>, x: &mut i32| -> DrawResult<()> {
        if let Some(c) = color {
            area.draw(&Rectangle::new([(*x, y), (*x + 22, y + 16)], c.filled()))
                .map_err(err)?;
            *x += 28;
        }
        area.draw(&Text::new(label.clone(), (*x, y - 1), style.clone()))
            .map_err(err)?;
        *x += 11 * label.chars().count() as i32 + 18;
        Ok(())
    };
    if has_truth {
        item("true intent (shading):".into(), None, &mut x)?;
        item(
            "idle".into(),
            Some(on_white(IDLE_INTENT_COLOR, 0.45)),
            &mut x,
        )?;
        for i in 1..=n_goals {
            item(
                format!("g{i}"),
                Some(on_white(label_color(Label::goal(i)), 0.45)),
                &mut x,
            )?;
        }
        x += 20;
        item("true phase (top band):".into(), None, &mut x)?;
        for p in Phase::ALL {
            item(p.name().into(), Some(phase_color(p)), &mut x)?;
        }
        x += 20;
    } else {
        item("no ground truth in this dataset".into(), None, &mut x)?;
    }
    item("- - - beep".into(), None, &mut x)?;
    Ok(())
}

/// `c` at opacity `a` blended onto white, as the shading appears.
fn on_white(c: RGBColor, a: f64) -> RGBColor {
    let mix = |v: u8| (f64::from(v) * a + 255.0 * (1.0 - a)).round() as u8;
    RGBColor(mix(c.0), mix(c.1), mix(c.2))
}

/// The x, y, z series of a 3-vector signal of partner `p`.
fn components<'a>(
    name: &str,
    p: usize,
    v: &'a [Vec<f64>; 3],
) -> Vec<(String, RGBColor, &'a [f64])> {
    ["x", "y", "z"]
        .iter()
        .enumerate()
        .map(|(i, a)| (format!("{name}{p} {a}"), AXIS_COLORS[i], v[i].as_slice()))
        .collect()
}

fn draw_time_series<DB: DrawingBackend>(
    body: &DrawingArea<DB, Shift>,
    rec: &Recording,
    truth: Option<&GroundTruth>,
) -> DrawResult<()> {
    let c = curves(rec);
    let both = |f: &dyn Fn(&PartnerCurves) -> Vec<&[f64]>| -> Range<f64> {
        y_range(c.iter().flat_map(f), 2.5)
    };
    let fr = both(&|pc| pc.force.iter().map(Vec::as_slice).collect());
    let vr = both(&|pc| pc.velocity.iter().map(Vec::as_slice).collect());
    let pr = both(&|pc| vec![pc.power.as_slice()]);
    let ppr = both(&|pc| pc.projected.iter().map(Vec::as_slice).collect());
    let cells = body.split_evenly((4, 2));
    for (k, pc) in c.iter().enumerate() {
        let p = k + 1;
        let panels = [
            Panel {
                title: format!("partner {p}: handle force F{p}"),
                unit: "N",
                series: components("F", p, &pc.force),
                y: fr.clone(),
            },
            Panel {
                title: format!("partner {p}: handle velocity v{p}"),
                unit: "m/s",
                series: components("v", p, &pc.velocity),
                y: vr.clone(),
            },
            Panel {
                title: format!("partner {p}: raw power P{p} = F{p} · v{p} (horizontal)"),
                unit: "W",
                series: vec![(format!("P{p}"), BLACK, pc.power.as_slice())],
                y: pr.clone(),
            },
            Panel {
                title: format!("partner {p}: power projected on each goal direction"),
                unit: "W",
                series: pc
                    .projected
                    .iter()
                    .enumerate()
                    .map(|(i, s)| (format!("P{p}^g{}", i + 1), goal_color(i + 1), s.as_slice()))
                    .collect(),
                y: ppr.clone(),
            },
        ];
        for (row, panel) in panels.iter().enumerate() {
            let t = truth.map(|t| (t.intent[k].as_slice(), t.phase[k].as_slice()));
            draw_panel(
                &cells[row * 2 + k],
                panel,
                &rec.time,
                rec.beep_time,
                t,
                row == 3,
            )?;
        }
    }
    Ok(())
}

/// The tray centre at every sample: the tray's own position when the rig
/// logs it, else the midpoint of the handles.
fn tray_centre(rec: &Recording) -> Vec<[f64; 2]> {
    match &rec.tray {
        Some(t) if t.position.len() == rec.len() => {
            t.position.iter().map(|p| [p[0], p[1]]).collect()
        }
        _ => rec.handles[0]
            .position
            .iter()
            .zip(&rec.handles[1].position)
            .map(|(a, b)| [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])])
            .collect(),
    }
}

/// Unwraps a sequence of angles (radians) into a continuous one.
fn unwrap(angles: impl IntoIterator<Item = f64>) -> Vec<f64> {
    let mut out: Vec<f64> = Vec::new();
    for a in angles {
        let v = match out.last() {
            Some(&prev) => {
                let mut d = a - prev;
                d -= (d / std::f64::consts::TAU).round() * std::f64::consts::TAU;
                prev + d
            }
            None => a,
        };
        out.push(v);
    }
    out
}

/// The tray's yaw relative to its first sample, degrees, and where it comes
/// from: the tray orientation (z rotation of the body-to-world quaternion)
/// when logged, else the direction of the handle line.
fn yaw_from_start(rec: &Recording) -> (Vec<f64>, &'static str) {
    let (raw, source): (Vec<f64>, _) =
        match &rec.tray {
            Some(t) if t.orientation.len() == rec.len() => (
                unwrap(t.orientation.iter().map(|&[w, x, y, z]| {
                    (2.0 * (w * z + x * y)).atan2(1.0 - 2.0 * (y * y + z * z))
                })),
                "from the tray orientation",
            ),
            _ => (
                unwrap(
                    rec.handles[0]
                        .position
                        .iter()
                        .zip(&rec.handles[1].position)
                        .map(|(a, b)| (b[1] - a[1]).atan2(b[0] - a[0])),
                ),
                "from the handle line",
            ),
        };
    let y0 = raw.first().copied().unwrap_or(0.0);
    (raw.iter().map(|y| (y - y0).to_degrees()).collect(), source)
}

/// Widens `x` or `y` (about their centres) so that one metre has the same
/// length in pixels on both axes of a `w × h` pixel plot.
fn equal_aspect(x: Range<f64>, y: Range<f64>, w: f64, h: f64) -> (Range<f64>, Range<f64>) {
    let scale = ((x.end - x.start) / w.max(1.0)).max((y.end - y.start) / h.max(1.0));
    let around = |r: Range<f64>, px: f64| {
        let c = 0.5 * (r.start + r.end);
        let half = 0.5 * scale * px.max(1.0);
        (c - half)..(c + half)
    };
    (around(x, w), around(y, h))
}

/// Extent of the top view: handles, tray, goals, padded by 0.25 m.
fn top_view_extent(rec: &Recording, tray: &[[f64; 2]]) -> (Range<f64>, Range<f64>) {
    let (mut x, mut y) = (
        (f64::INFINITY, f64::NEG_INFINITY),
        (f64::INFINITY, f64::NEG_INFINITY),
    );
    let mut add = |p: [f64; 2]| {
        if p[0].is_finite() && p[1].is_finite() {
            x = (x.0.min(p[0]), x.1.max(p[0]));
            y = (y.0.min(p[1]), y.1.max(p[1]));
        }
    };
    for h in &rec.handles {
        h.position.iter().for_each(|p| add([p[0], p[1]]));
    }
    tray.iter().copied().for_each(&mut add);
    rec.goals.iter().for_each(|g| add(g.position));
    if !x.0.is_finite() {
        return (-1.0..1.0, -1.0..1.0);
    }
    let pad = 0.25;
    ((x.0 - pad)..(x.1 + pad), (y.0 - pad)..(y.1 + pad))
}

const TOP_MARGIN: u32 = 8;
const TOP_X_LABELS: u32 = 40;
const TOP_Y_LABELS: u32 = 58;

/// Legend items `(swatch colour, text)` drawn as short lines, in rows as
/// wide as the area; returns the height used.
fn line_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    items: &[(RGBColor, String)],
    draw: bool,
) -> DrawResult<u32> {
    let style = (FONT, 15).into_font().color(&BLACK);
    let width = area.dim_in_pixel().0 as i32;
    let (left, row_height) = (TOP_Y_LABELS as i32, 22);
    let (mut x, mut y) = (left, 0);
    for (c, text) in items {
        let (tw, _) = area.estimate_text_size(text, &style).map_err(err)?;
        let item_width = 28 + tw as i32 + 22;
        if x > left && x + item_width > width {
            x = left;
            y += row_height;
        }
        if draw {
            area.draw(&PathElement::new(
                [(x, y + 10), (x + 22, y + 10)],
                c.stroke_width(3),
            ))
            .map_err(err)?;
            area.draw(&Text::new(text.clone(), (x + 28, y + 2), style.clone()))
                .map_err(err)?;
        }
        x += item_width;
    }
    Ok((y + row_height) as u32)
}

fn draw_top_view<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    rec: &Recording,
) -> DrawResult<()> {
    let area = area
        .titled("top view (seen from above, to scale)", (FONT, 20))
        .map_err(err)?;
    let items = [
        (HANDLE_COLORS[0], "handle 1".to_string()),
        (HANDLE_COLORS[1], "handle 2".into()),
        (BLACK, "tray centre".into()),
        (
            RGBColor(120, 120, 120),
            format!("handle line every {SNAPSHOT_PERIOD} s, light → dark"),
        ),
    ];
    let rows = line_legend(&area, &items, false)?;
    let (legend, area) = area.split_vertically(rows);
    line_legend(&legend, &items, true)?;
    let tray = tray_centre(rec);
    let (w, h) = area.dim_in_pixel();
    let pw = f64::from(w.saturating_sub(2 * TOP_MARGIN + TOP_Y_LABELS));
    let ph = f64::from(h.saturating_sub(2 * TOP_MARGIN + TOP_X_LABELS));
    let (xr, yr) = top_view_extent(rec, &tray);
    let (xr, yr) = equal_aspect(xr, yr, pw, ph);
    let mut chart = ChartBuilder::on(&area)
        .margin(TOP_MARGIN)
        .x_label_area_size(TOP_X_LABELS)
        .y_label_area_size(TOP_Y_LABELS)
        .build_cartesian_2d(xr, yr)
        .map_err(err)?;
    draw_mesh(&mut chart, "x (m), forward →", "y (m), left →")?;
    let n = rec.len();
    let step = ((SNAPSHOT_PERIOD * rec.sample_rate_hz).round() as usize).max(1);
    let mut snapshots: Vec<usize> = (0..n).step_by(step).collect();
    if snapshots.last() != Some(&(n - 1)) {
        snapshots.push(n - 1);
    }
    let xy = |p: &[f64; 3]| (p[0], p[1]);
    let last = snapshots.len().saturating_sub(1).max(1) as f64;
    chart
        .draw_series(snapshots.iter().enumerate().map(|(j, &i)| {
            // Light grey at the start to black at the end.
            let shade = (200.0 * (1.0 - j as f64 / last)).round() as u8;
            PathElement::new(
                [
                    xy(&rec.handles[0].position[i]),
                    xy(&rec.handles[1].position[i]),
                ],
                RGBColor(shade, shade, shade).stroke_width(2),
            )
        }))
        .map_err(err)?;
    for (k, c) in HANDLE_COLORS.iter().enumerate() {
        chart
            .draw_series(LineSeries::new(
                rec.handles[k].position.iter().map(xy),
                c.stroke_width(2),
            ))
            .map_err(err)?;
    }
    chart
        .draw_series(LineSeries::new(
            tray.iter().map(|p| (p[0], p[1])),
            BLACK.stroke_width(2),
        ))
        .map_err(err)?;
    // Goal names above right of their mark, start and end below right, so
    // that a trial ending on a goal keeps both readable.
    let label_at =
        |s: String, dy: i32| Text::new(s, (11, dy), (FONT, 17).into_font().color(&BLACK));
    for (i, g) in rec.goals.iter().enumerate() {
        let c = goal_color(i + 1);
        chart
            .draw_series(std::iter::once(
                EmptyElement::at((g.position[0], g.position[1]))
                    + Circle::new((0, 0), 9, c.filled())
                    + label_at(g.name.clone(), -24),
            ))
            .map_err(err)?;
    }
    if let (Some(s), Some(e)) = (tray.first(), tray.last()) {
        chart
            .draw_series(std::iter::once(
                EmptyElement::at((s[0], s[1]))
                    + Rectangle::new([(-7, -7), (7, 7)], BLACK.filled())
                    + label_at("start".into(), 5),
            ))
            .map_err(err)?;
        chart
            .draw_series(std::iter::once(
                EmptyElement::at((e[0], e[1]))
                    + Circle::new((0, 0), 7, BLACK.stroke_width(2))
                    + label_at("end".into(), 5),
            ))
            .map_err(err)?;
    }
    Ok(())
}

fn draw_yaw<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, rec: &Recording) -> DrawResult<()> {
    let (yaw, source) = yaw_from_start(rec);
    let y = y_range([yaw.as_slice()], 1.0);
    let y = y.start.min(-10.0)..y.end.max(10.0);
    let mut chart = ChartBuilder::on(area)
        .caption(
            format!("tray yaw since the start ({source}); + = turned left"),
            (FONT, 20),
        )
        .margin(8)
        .x_label_area_size(40)
        .y_label_area_size(62)
        .build_cartesian_2d(time_range(&rec.time), y.clone())
        .map_err(err)?;
    draw_mesh(&mut chart, "t (s)", "degrees")?;
    let tr = time_range(&rec.time);
    chart
        .draw_series(LineSeries::new(
            [(tr.start, 0.0), (tr.end, 0.0)],
            BLACK.mix(0.35),
        ))
        .map_err(err)?;
    chart
        .draw_series(LineSeries::new(
            rec.time.iter().copied().zip(yaw.iter().copied()),
            BLACK.stroke_width(2),
        ))
        .map_err(err)?;
    chart
        .draw_series(beep_dashes(rec.beep_time, &y))
        .map_err(err)?;
    Ok(())
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    meta: &TrialMeta,
    rec: &Recording,
    truth: Option<&GroundTruth>,
) -> DrawResult<()> {
    root.fill(&WHITE).map_err(err)?;
    let (top, rest) = root.split_vertically(44);
    top.draw(&Text::new(
        describe(meta, rec),
        (16, 10),
        (FONT, 24).into_font().color(&BLACK),
    ))
    .map_err(err)?;
    let h = rest.dim_in_pixel().1;
    let (series, rest) = rest.split_vertically((h as f64 * 0.64).round() as u32);
    let h = rest.dim_in_pixel().1;
    let (legend, below) = rest.split_vertically(44.min(h));
    draw_legend(&legend, rec.n_goals(), truth.is_some())?;
    draw_time_series(&series, rec, truth)?;
    let (w, h) = below.dim_in_pixel();
    // The top view is about square; the yaw takes the rest of the width.
    let (view, yaw) = below.split_horizontally(h.min(w * 3 / 5));
    draw_top_view(&view, rec)?;
    draw_yaw(&yaw, rec)?;
    root.present().map_err(err)?;
    Ok(())
}

/// Draws the figure of one trial into `out` (`.png` or `.svg`), `size`
/// pixels, through a temporary sibling file and a rename: nothing is left
/// at `out` or beside it when drawing fails.
pub fn write_trial_plot(
    out: &Path,
    size: (u32, u32),
    meta: &TrialMeta,
    rec: &Recording,
    truth: Option<&GroundTruth>,
) -> Result<()> {
    let format = ImageFormat::of(out).ok_or_else(|| {
        Error::Invalid(format!(
            "{}: expected a file name ending in .png or .svg",
            out.display()
        ))
    })?;
    if rec.is_empty() {
        return Err(Error::Invalid(format!(
            "trial `{}` has no samples",
            meta.id
        )));
    }
    ensure_font();
    let plot_err = |message: String| Error::Plot {
        path: out.to_path_buf(),
        message,
    };
    match format {
        ImageFormat::Png => {
            let tmp = io::temp_sibling(out);
            let drawn = draw(
                BitMapBackend::new(&tmp, size).into_drawing_area(),
                meta,
                rec,
                truth,
            );
            if let Err(e) = drawn {
                let _ = std::fs::remove_file(&tmp);
                return Err(plot_err(e));
            }
            io::finish_atomic(&tmp, out)
        }
        ImageFormat::Svg => {
            let mut text = String::new();
            draw(
                SVGBackend::with_string(&mut text, size).into_drawing_area(),
                meta,
                rec,
                truth,
            )
            .map_err(plot_err)?;
            io::write_atomic(out, text.as_bytes())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equal_aspect_gives_one_scale_on_both_axes() {
        let (x, y) = equal_aspect(0.0..3.0, -2.0..2.0, 600.0, 300.0);
        let sx = (x.end - x.start) / 600.0;
        let sy = (y.end - y.start) / 300.0;
        assert!((sx - sy).abs() < 1e-12, "{sx} {sy}");
        // Both data ranges are still inside.
        assert!(x.start <= 0.0 && x.end >= 3.0 && y.start <= -2.0 && y.end >= 2.0);
        // Centred.
        assert!((x.start + x.end - 3.0).abs() < 1e-12);
    }

    /// The chart of the top view really has one scale: one metre along x
    /// spans as many pixels as one metre along y, and +y is up, +x right.
    #[test]
    fn top_view_chart_is_to_scale_and_not_mirrored() {
        let mut svg = String::new();
        let root = SVGBackend::with_string(&mut svg, (700, 500)).into_drawing_area();
        let (w, h) = root.dim_in_pixel();
        let pw = f64::from(w - 2 * TOP_MARGIN - TOP_Y_LABELS);
        let ph = f64::from(h - 2 * TOP_MARGIN - TOP_X_LABELS);
        let (xr, yr) = equal_aspect(-0.3..2.7, -1.8..1.8, pw, ph);
        let chart = ChartBuilder::on(&root)
            .margin(TOP_MARGIN)
            .x_label_area_size(TOP_X_LABELS)
            .y_label_area_size(TOP_Y_LABELS)
            .build_cartesian_2d(xr, yr)
            .unwrap();
        let o = chart.backend_coord(&(0.0, 0.0));
        let ex = chart.backend_coord(&(1.0, 0.0));
        let ey = chart.backend_coord(&(0.0, 1.0));
        let dx = ex.0 - o.0;
        let dy = o.1 - ey.1;
        assert!(dx > 0, "+x to the right");
        assert!(dy > 0, "+y up (pixel rows grow downwards)");
        assert!(
            (dx - dy).abs() <= 1,
            "1 m: {dx} px along x, {dy} px along y"
        );
    }

    #[test]
    fn yaw_unwraps_through_pi() {
        let u = unwrap([3.0, -3.0, -2.5]);
        assert!((u[1] - (std::f64::consts::TAU - 3.0)).abs() < 1e-12);
        assert!(u[2] > u[1]);
    }

    /// A 2 s recording at 100 Hz: the handles 0.6 m apart along y, the
    /// dyad walking along +x at 0.5 m/s while turning left at `rate` rad/s
    /// about the tray centre, pushing forward (x) and up (z).
    fn recording(rate: f64, with_tray: bool) -> Recording {
        use recording::{Goal, HandleSignals, TraySignals};
        let n = 200;
        let time: Vec<f64> = (0..n).map(|i| f64::from(i) / 100.0).collect();
        let centre = |t: f64| [0.5 * t, 0.0];
        let yaw = |t: f64| rate * t;
        let handle = |k: usize| {
            let side = if k == 0 { -0.3 } else { 0.3 };
            let mut h = HandleSignals::default();
            for &t in &time {
                let (c, a) = (centre(t), yaw(t));
                h.position
                    .push([c[0] - side * a.sin(), c[1] + side * a.cos(), 0.8]);
                h.velocity.push([0.5, 0.0, 0.2]);
                h.force.push([2.0, 0.0, 10.3]);
            }
            h
        };
        let tray = with_tray.then(|| TraySignals {
            position: time.iter().map(|&t| [centre(t)[0], 0.0, 0.8]).collect(),
            orientation: time
                .iter()
                .map(|&t| [(0.5 * yaw(t)).cos(), 0.0, 0.0, (0.5 * yaw(t)).sin()])
                .collect(),
            imu_accel: vec![[0.0, 0.0, 9.81]; n as usize],
            imu_gyro: vec![[0.0, 0.0, rate]; n as usize],
        });
        let handles = [handle(0), handle(1)];
        Recording {
            trial_id: "t".into(),
            sample_rate_hz: 100.0,
            time,
            beep_time: 0.5,
            goals: vec![
                Goal {
                    name: "g1".into(),
                    position: [2.0, -1.0],
                },
                Goal {
                    name: "g2".into(),
                    position: [2.0, 1.0],
                },
            ],
            handles,
            tray,
        }
    }

    /// The raw power drawn is the recognizer's (horizontal: 2 N x 0.5 m/s),
    /// not F · v in 3-D (which would add 10.3 N x 0.2 m/s of lift).
    #[test]
    fn power_is_the_recognizers_horizontal_power() {
        let rec = recording(0.0, true);
        let c = curves(&rec);
        let expect = PowerSignals::compute(&rec);
        for (k, pc) in c.iter().enumerate() {
            assert!(pc.power.iter().all(|&p| (p - 1.0).abs() < 1e-12));
            assert_eq!(pc.power, expect.raw[k]);
            assert_eq!(pc.projected, expect.projected[k]);
        }
    }

    /// The yaw read from the tray orientation and from the handle line agree,
    /// and turning left (counter-clockwise seen from above) is positive.
    #[test]
    fn yaw_from_the_tray_and_from_the_handles_agree() {
        let (from_tray, source) = yaw_from_start(&recording(0.5, true));
        assert_eq!(source, "from the tray orientation");
        let (from_handles, source) = yaw_from_start(&recording(0.5, false));
        assert_eq!(source, "from the handle line");
        for (a, b) in from_tray.iter().zip(&from_handles) {
            assert!((a - b).abs() < 1e-9, "{a} {b}");
        }
        let end = 0.5 * 1.99_f64;
        assert!((from_tray[199] - end.to_degrees()).abs() < 1e-9);
        // The tray centre falls back to the handles' midpoint.
        let mid = tray_centre(&recording(0.5, false));
        let own = tray_centre(&recording(0.5, true));
        for (a, b) in mid.iter().zip(&own) {
            assert!((a[0] - b[0]).abs() < 1e-12 && (a[1] - b[1]).abs() < 1e-12);
        }
    }

    #[test]
    fn writes_png_and_svg_and_leaves_no_temporary_file() {
        use recording::GoalConfig;
        let rec = recording(0.3, true);
        let partners = [GoalConfig::hard(1), GoalConfig::follower()];
        let meta = TrialMeta::for_recording(&rec, 0, "d00", partners);
        let d = tempfile::tempdir().unwrap();
        for name in ["p.png", "p.svg"] {
            write_trial_plot(&d.path().join(name), (1200, 1500), &meta, &rec, None).unwrap();
        }
        let svg = std::fs::read_to_string(d.path().join("p.svg")).unwrap();
        for text in ["top view", "start", "g2", "tray yaw", "no ground truth"] {
            assert!(svg.contains(text), "{text}");
        }
        let e = write_trial_plot(&d.path().join("p.jpg"), (1200, 1500), &meta, &rec, None)
            .unwrap_err()
            .to_string();
        assert!(e.contains(".png or .svg"), "{e}");
        let mut left: Vec<_> = std::fs::read_dir(d.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        left.sort();
        assert_eq!(left, ["p.png", "p.svg"]);
    }

    #[test]
    fn formats_by_extension() {
        assert_eq!(ImageFormat::of(Path::new("a.PNG")), Some(ImageFormat::Png));
        assert_eq!(ImageFormat::of(Path::new("a.svg")), Some(ImageFormat::Svg));
        assert_eq!(ImageFormat::of(Path::new("a.jpg")), None);
    }
}
