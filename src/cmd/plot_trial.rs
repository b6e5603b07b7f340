//! `comanip plot-trial`: one trial's forces, velocities and powers of both
//! partners against time, with the true intent shaded and the true phase as
//! a band (when the dataset carries ground truth) and the beep marked.
//!
//! The powers are computed here for display only (paper, section 3.2.1):
//! raw power `P_k = F_k · v_k` and the projected powers
//! `P_k^i = (F_k · u_i)(v_k · u_i)`, `u_i` the horizontal unit vector from
//! partner k's grasp point to goal i. Drawing is plotters (PNG or SVG by the
//! file extension), with the bundled DejaVu Sans font.

use std::ops::Range;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;
use recording::dataset::Dataset;
use recording::{GroundTruth, Label, Phase, Recording, TrialMeta};

/// Arguments of `comanip plot-trial`.
#[derive(Debug, clap::Args)]
#[command(
    about = "Plot one trial's forces, velocities and power with its true intent",
    long_about = "Plot one trial of a dataset: per partner, the handle force (x, y, z), the \
                  handle velocity, the raw power P_k = F_k . v_k and the powers projected on \
                  each goal direction, against time. When the dataset has simulator ground \
                  truth, the true intent is shaded behind the curves and the true phase drawn \
                  as a band on top of each panel. The beep is a dashed vertical line. The \
                  output format follows the extension of --out (.png or .svg)."
)]
pub struct Args {
    /// Dataset directory.
    #[arg(long, value_name = "DIR")]
    pub data: PathBuf,
    /// Trial id (as in the manifest, e.g. t0003) or its position in the
    /// dataset as `#N` (from 0).
    #[arg(long, value_name = "ID")]
    pub trial: String,
    /// Output image, `.png` or `.svg`.
    #[arg(long, value_name = "FILE")]
    pub out: PathBuf,
    /// Image width in pixels.
    #[arg(long, default_value_t = 1800)]
    pub width: u32,
    /// Image height in pixels.
    #[arg(long, default_value_t = 1400)]
    pub height: u32,
}

static FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");
const FONT_NAME: &str = "sans-serif";

const IDLE_COLOR: RGBColor = RGBColor(150, 150, 150);
const GOAL_COLORS: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
    RGBColor(127, 127, 127),
];
const AXIS_COLORS: [RGBColor; 3] = [
    RGBColor(200, 30, 30),
    RGBColor(20, 140, 40),
    RGBColor(30, 50, 210),
];

fn label_color(l: Label) -> RGBColor {
    match l.goal_index() {
        None => IDLE_COLOR,
        Some(i) => GOAL_COLORS[(i - 1) % GOAL_COLORS.len()],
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

/// The curves of one partner, computed from the recording.
struct PartnerCurves {
    force: [Vec<f64>; 3],
    velocity: [Vec<f64>; 3],
    power: Vec<f64>,
    projected: Vec<Vec<f64>>,
}

fn curves(rec: &Recording, k: usize) -> PartnerCurves {
    let h = &rec.handles[k];
    let comp = |v: &[[f64; 3]], i: usize| v.iter().map(|a| a[i]).collect::<Vec<_>>();
    let power = h
        .force
        .iter()
        .zip(&h.velocity)
        .map(|(f, v)| f[0] * v[0] + f[1] * v[1] + f[2] * v[2])
        .collect();
    let projected = rec
        .goals
        .iter()
        .map(|g| {
            (0..rec.len())
                .map(|s| {
                    let p = h.position[s];
                    let (dx, dy) = (g.position[0] - p[0], g.position[1] - p[1]);
                    let n = (dx * dx + dy * dy).sqrt();
                    if n < 1e-9 {
                        return 0.0;
                    }
                    let (ux, uy) = (dx / n, dy / n);
                    let f = h.force[s];
                    let v = h.velocity[s];
                    (f[0] * ux + f[1] * uy) * (v[0] * ux + v[1] * uy)
                })
                .collect()
        })
        .collect();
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

/// Min/max over several series, padded, never empty.
fn y_range<'a>(series: impl IntoIterator<Item = &'a [f64]>) -> Range<f64> {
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
    // Leave room at the top for the phase band.
    (lo - pad)..(hi + 2.5 * pad)
}

fn describe(meta: &TrialMeta, rec: &Recording) -> String {
    let who = |k: usize| {
        let p = meta.partners[k];
        let imp = match p.importance {
            recording::Importance::Hard => "hard",
            recording::Importance::Soft => "soft",
            recording::Importance::Follower => "follower",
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

type DrawResult<T> = Result<T, String>;

fn err<E: std::fmt::Debug>(e: E) -> String {
    format!("{e:?}")
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel<'_>,
    time: &[f64],
    beep: f64,
    truth: Option<(&[Label], &[Phase])>,
    show_x_label: bool,
) -> DrawResult<()> {
    let t0 = time.first().copied().unwrap_or(0.0);
    let t1 = time.last().copied().unwrap_or(1.0).max(t0 + 1e-3);
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, (FONT_NAME, 20))
        .margin(6)
        .x_label_area_size(if show_x_label { 38 } else { 24 })
        .y_label_area_size(62)
        .build_cartesian_2d(t0..t1, panel.y.clone())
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
    chart
        .configure_mesh()
        .x_desc(if show_x_label { "t (s)" } else { "" })
        .y_desc(panel.unit)
        .label_style((FONT_NAME, 15))
        .axis_desc_style((FONT_NAME, 16))
        .light_line_style(WHITE.mix(0.0))
        .bold_line_style(BLACK.mix(0.08))
        .draw()
        .map_err(err)?;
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
    // The beep: a dashed vertical line.
    let n = 24;
    let seg = (yhi - ylo) / f64::from(n);
    chart
        .draw_series((0..n).step_by(2).map(|i| {
            let y = ylo + seg * f64::from(i);
            PathElement::new([(beep, y), (beep, y + seg)], BLACK.stroke_width(2))
        }))
        .map_err(err)?;
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .label_font((FONT_NAME, 14))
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
    let style = (FONT_NAME, 17).into_font().color(&BLACK);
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
        item("idle".into(), Some(IDLE_COLOR.mix(0.45).into_rgb()), &mut x)?;
        for i in 1..=n_goals {
            item(
                format!("g{i}"),
                Some(label_color(Label::goal(i)).mix(0.45).into_rgb()),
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

trait IntoRgb {
    fn into_rgb(self) -> RGBColor;
}

impl IntoRgb for RGBAColor {
    fn into_rgb(self) -> RGBColor {
        // Blend onto white, as the shading appears.
        let a = self.3;
        let mix = |c: u8| (f64::from(c) * a + 255.0 * (1.0 - a)).round() as u8;
        RGBColor(mix(self.0), mix(self.1), mix(self.2))
    }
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
        (FONT_NAME, 24).into_font().color(&BLACK),
    ))
    .map_err(err)?;
    let h = rest.dim_in_pixel().1;
    let (body, legend) = rest.split_vertically(h.saturating_sub(44));
    draw_legend(&legend, rec.n_goals(), truth.is_some())?;

    let c = [curves(rec, 0), curves(rec, 1)];
    let both =
        |f: &dyn Fn(&PartnerCurves) -> Vec<&[f64]>| -> Range<f64> { y_range(c.iter().flat_map(f)) };
    let fr = both(&|pc| pc.force.iter().map(Vec::as_slice).collect());
    let vr = both(&|pc| pc.velocity.iter().map(Vec::as_slice).collect());
    let pr = both(&|pc| vec![pc.power.as_slice()]);
    let ppr = both(&|pc| pc.projected.iter().map(Vec::as_slice).collect());
    let cells = body.split_evenly((4, 2));
    for (k, pc) in c.iter().enumerate() {
        let p = k + 1;
        let axes = ["x", "y", "z"];
        let panels = [
            Panel {
                title: format!("partner {p}: handle force F{p}"),
                unit: "N",
                series: (0..3)
                    .map(|i| {
                        (
                            format!("F{p} {}", axes[i]),
                            AXIS_COLORS[i],
                            pc.force[i].as_slice(),
                        )
                    })
                    .collect(),
                y: fr.clone(),
            },
            Panel {
                title: format!("partner {p}: handle velocity v{p}"),
                unit: "m/s",
                series: (0..3)
                    .map(|i| {
                        (
                            format!("v{p} {}", axes[i]),
                            AXIS_COLORS[i],
                            pc.velocity[i].as_slice(),
                        )
                    })
                    .collect(),
                y: vr.clone(),
            },
            Panel {
                title: format!("partner {p}: raw power P{p} = F{p} · v{p}"),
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
                    .map(|(i, s)| {
                        (
                            format!("P{p}^g{}", i + 1),
                            label_color(Label::goal(i + 1)),
                            s.as_slice(),
                        )
                    })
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
    root.present().map_err(err)?;
    Ok(())
}

enum Format {
    Png,
    Svg,
}

fn format_of(path: &Path) -> anyhow::Result<Format> {
    match path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .as_deref()
    {
        Some("png") => Ok(Format::Png),
        Some("svg") => Ok(Format::Svg),
        _ => bail!(
            "--out {}: expected a file name ending in .png or .svg",
            path.display()
        ),
    }
}

/// Runs the command.
pub fn run(args: Args) -> anyhow::Result<()> {
    let format = format_of(&args.out)?;
    if !(200..=8000).contains(&args.width) || !(200..=8000).contains(&args.height) {
        bail!("--width/--height: expected 200 ..= 8000 pixels");
    }
    let ds = Dataset::open(&args.data)?;
    let index = match args.trial.strip_prefix('#') {
        Some(n) => {
            let i: usize = n
                .parse()
                .with_context(|| format!("--trial {}: expected a number after #", args.trial))?;
            if i >= ds.len() {
                bail!(
                    "--trial {}: the dataset {} has {} trials (#0 ..= #{})",
                    args.trial,
                    args.data.display(),
                    ds.len(),
                    ds.len().saturating_sub(1)
                );
            }
            i
        }
        None => match ds.index_of(&args.trial) {
            Some(i) => i,
            None => {
                // load_id gives the message listing known ids.
                ds.load_id(&args.trial)?;
                unreachable!("load_id fails for an unknown id");
            }
        },
    };
    let meta = &ds.trials()[index];
    let (rec, truth) = ds.load(index)?;
    if rec.is_empty() {
        bail!("trial `{}` has no samples", meta.id);
    }

    plotters::style::register_font(FONT_NAME, FontStyle::Normal, FONT)
        .map_err(|_| anyhow::anyhow!("the bundled font DejaVuSans.ttf could not be loaded"))?;

    // Draw into a temporary file next to the output, then rename.
    let out = &args.out;
    let dir = match out.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    if !dir.is_dir() {
        bail!(
            "--out {}: the folder {} does not exist",
            out.display(),
            dir.display()
        );
    }
    let stem = out
        .file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "plot".into());
    let ext = match format {
        Format::Png => "png",
        Format::Svg => "svg",
    };
    let tmp = dir.join(format!(".{stem}.tmp-{}.{ext}", std::process::id()));
    let size = (args.width, args.height);
    let result = match format {
        Format::Png => draw(
            BitMapBackend::new(&tmp, size).into_drawing_area(),
            meta,
            &rec,
            truth.as_ref(),
        ),
        Format::Svg => draw(
            SVGBackend::new(&tmp, size).into_drawing_area(),
            meta,
            &rec,
            truth.as_ref(),
        ),
    };
    if let Err(e) = result {
        let _ = std::fs::remove_file(&tmp);
        bail!("drawing {}: {e}", out.display());
    }
    std::fs::rename(&tmp, out).with_context(|| {
        let _ = std::fs::remove_file(&tmp);
        format!("writing {}", out.display())
    })?;
    println!("wrote {}", out.display());
    Ok(())
}
