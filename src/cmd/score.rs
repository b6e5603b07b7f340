//! `comanip score`: the metrics of `comanip evaluate` for predictions made
//! by any recognizer (Python, MATLAB, a neural network), read from a CSV
//! file with columns `trial,t,partner,label`.
//!
//! A row says that from time `t` (seconds, the dataset's clock) on, the
//! recognizer's label for partner `partner` (1 or 2) of trial `trial` is
//! `label` (`idle`, `g1`, `g2`, ..., a goal name of the manifest, or the
//! label code 0 = idle, i = goal i). One row per sample or one per change
//! both work: a sample takes the label of the last row at or before it
//! (within half a sample period, so times written with rounding still
//! land on their sample); before a partner's first row there is no
//! prediction. Rows of one trial and partner go forward in time.
//!
//! Scoring is `recognizer::eval::score_predictions`, the code `evaluate`
//! runs: the same test windows (sampled with `--window` and `--seed`; the
//! window-level metrics take the prediction at each window's last sample,
//! idle where there is none), the same voting (`--vote-buffer`) and the
//! same signal-level metrics (successful transition rate, negotiated goal,
//! delay). Against the pipeline's labels always; against the simulator's
//! true intent too when every trial has ground truth.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context};
use recognizer::annotate::LabelSource;
use recognizer::eval::score_predictions;
use recognizer::pipeline::{sample_windows, Prepared, Split, Use};
use recognizer::{Metrics, PipelineParams, Trial};
use recording::Label;

/// Arguments of `comanip score`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Dataset directory.
    #[arg(long)]
    pub data: PathBuf,
    /// Predictions CSV: columns `trial,t,partner,label` (one row per sample
    /// or per change of label).
    #[arg(long, value_name = "FILE.csv")]
    pub predictions: PathBuf,
    /// Which trials are scored: `none` (every trial) or `seeded` (the test
    /// interactions of the seeded 85/15 split, as `train --seed` makes it).
    #[arg(long, default_value = "none", value_name = "seeded|none")]
    pub split: Split,
    /// Seed of the split and of the window sampling (as `train --seed`).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Window length in samples of the test windows (as `train --window`).
    #[arg(long, default_value_t = 60)]
    pub window: usize,
    /// Majority-voting buffer in samples applied to the predictions before
    /// the signal-level metrics (1: no voting).
    #[arg(long, default_value_t = 25)]
    pub vote_buffer: usize,
    /// Also write the metrics as JSON (`{"pipeline": ..., "truth": ...}`).
    #[arg(long)]
    pub json: Option<PathBuf>,
}

/// The predictions of one partner: `(t, label)` in file order.
type Changes = Vec<(f64, Label)>;

/// Parses a label: `idle`, `g<i>`, a goal name, or a code.
fn parse_label(text: &str, goals: &[recording::Goal]) -> Option<Label> {
    let n = goals.len();
    let ok = |c: usize| (c <= n).then_some(Label(c as u8));
    if text == "idle" {
        return Some(Label(0));
    }
    if let Some(i) = goals.iter().position(|g| g.name == text) {
        return ok(i + 1);
    }
    if let Some(c) = text.strip_prefix('g').and_then(|d| d.parse::<usize>().ok()) {
        return if c == 0 { None } else { ok(c) };
    }
    text.parse::<usize>().ok().and_then(ok)
}

/// Reads the predictions file: per trial id, both partners' changes.
fn read_predictions(
    path: &Path,
    trials: &[Trial],
) -> anyhow::Result<HashMap<String, [Changes; 2]>> {
    let file =
        std::fs::File::open(path).with_context(|| format!("cannot read {}", path.display()))?;
    let mut rdr = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(std::io::BufReader::new(file));
    let header = rdr
        .headers()
        .with_context(|| format!("{}: line 1 (header)", path.display()))?
        .clone();
    let mut idx = [0usize; 4];
    let mut missing = Vec::new();
    for (i, name) in ["trial", "t", "partner", "label"].iter().enumerate() {
        match header.iter().position(|h| h == *name) {
            Some(j) => idx[i] = j,
            None => missing.push(format!("`{name}`")),
        }
    }
    if !missing.is_empty() {
        bail!(
            "{}: line 1 (header): missing column(s) {}; expected trial,t,partner,label (found: {})",
            path.display(),
            missing.join(", "),
            header.iter().collect::<Vec<_>>().join(", ")
        );
    }
    let by_id: HashMap<&str, &Trial> = trials.iter().map(|t| (t.meta.id.as_str(), t)).collect();
    let mut out: HashMap<String, [Changes; 2]> = HashMap::new();
    let mut rec = csv::StringRecord::new();
    loop {
        match rdr.read_record(&mut rec) {
            Ok(true) => {}
            Ok(false) => break,
            Err(e) => {
                let line = e.position().map_or(0, csv::Position::line);
                bail!("{}: line {line}: {e}", path.display());
            }
        }
        let line = rec.position().map_or(0, csv::Position::line);
        let at = |what: String| anyhow::anyhow!("{}: line {line}: {what}", path.display());
        let field = |i: usize| rec.get(idx[i]).unwrap_or("");
        let id = field(0);
        let Some(trial) = by_id.get(id) else {
            let known: Vec<&str> = trials.iter().take(5).map(|t| t.meta.id.as_str()).collect();
            return Err(at(format!(
                "column `trial`: no trial `{id}` in the dataset (it has {}: {}{})",
                trials.len(),
                known.join(", "),
                if trials.len() > 5 { ", ..." } else { "" }
            )));
        };
        let t: f64 = field(1)
            .parse()
            .ok()
            .filter(|t: &f64| t.is_finite())
            .ok_or_else(|| {
                at(format!(
                    "column `t`: expected a finite number of seconds, found `{}`",
                    field(1)
                ))
            })?;
        let partner = match field(2) {
            "1" => 0,
            "2" => 1,
            p => {
                return Err(at(format!(
                    "column `partner`: expected 1 or 2, found `{p}`"
                )))
            }
        };
        let goals = &trial.recording.goals;
        let label = parse_label(field(3), goals).ok_or_else(|| {
            at(format!(
                "column `label`: `{}` is not a label of this trial (idle, g1 to g{n}, a goal name, or 0 to {n})",
                field(3),
                n = goals.len()
            ))
        })?;
        let changes = &mut out.entry(id.to_string()).or_default()[partner];
        if let Some(&(prev, _)) = changes.last() {
            if t < prev {
                return Err(at(format!(
                    "column `t`: {t} s is before the previous row of trial `{id}` partner {} ({prev} s); \
                     rows of one trial and partner go forward in time",
                    partner + 1
                )));
            }
        }
        changes.push((t, label));
    }
    Ok(out)
}

/// The per-sample predictions of a recording from its changes.
fn stream_of(rec: &recording::Recording, changes: &Changes) -> Vec<Option<Label>> {
    let half = 0.5 / rec.sample_rate_hz;
    let mut out = Vec::with_capacity(rec.len());
    let mut j = 0;
    let mut cur = None;
    for &t in &rec.time {
        while j < changes.len() && changes[j].0 <= t + half {
            cur = Some(changes[j].1);
            j += 1;
        }
        out.push(cur);
    }
    out
}

/// Scores the predictions against `labels`.
fn score(
    trials: &[Trial],
    args: &Args,
    labels: LabelSource,
    streams: &HashMap<String, [Vec<Option<Label>>; 2]>,
) -> anyhow::Result<Metrics> {
    let mut params = PipelineParams::default();
    params.features.window = args.window;
    params.labels = labels;
    params.evaluation.vote_buffer = args.vote_buffer;
    params.check()?;
    let prep = Prepared::with_split(trials, &params, args.seed, args.split)?;
    let test = prep.positions(true);
    recognizer::pipeline::check_window_fits(trials, &test, args.window, "test")?;
    let ws = sample_windows(
        trials,
        prep.instances(),
        &test,
        &params,
        args.seed,
        Use::Test,
    )?;
    if ws.is_empty() {
        bail!(
            "no test windows were sampled from the {} test trial(s) (window {} samples): \
             no instance has an action phase and a label",
            test.len(),
            args.window
        );
    }
    let window_pred: Vec<Label> = (0..ws.len())
        .map(|i| {
            let id = &trials[ws.trial[i] as usize].meta.id;
            streams[id][ws.partner[i] as usize][ws.end[i]].unwrap_or(Label(0))
        })
        .collect();
    let m = score_predictions(
        trials,
        &prep,
        &params,
        prep.n_goals() + 1,
        &ws,
        &window_pred,
        |rec| Ok(streams[&rec.trial_id].clone()),
        0,
    )?;
    Ok(m)
}

/// Runs the command.
pub fn run(args: Args) -> anyhow::Result<()> {
    let trials = recognizer::load_dataset(&args.data)?;
    let changes = read_predictions(&args.predictions, &trials)?;
    // Every trial that can be scored needs both partners' predictions.
    let mut streams = HashMap::new();
    for t in &trials {
        let Some(c) = changes.get(&t.meta.id) else {
            continue;
        };
        streams.insert(
            t.meta.id.clone(),
            [
                stream_of(&t.recording, &c[0]),
                stream_of(&t.recording, &c[1]),
            ],
        );
    }
    let params = PipelineParams::default();
    let prep_split = Prepared::with_split(&trials, &params, args.seed, args.split)?;
    for &i in &prep_split.positions(true) {
        let id = &trials[i].meta.id;
        match changes.get(id) {
            None => bail!(
                "{}: no predictions for test trial `{id}` (every scored trial needs rows for partners 1 and 2)",
                args.predictions.display()
            ),
            Some(c) => {
                if let Some(k) = (0..2).find(|&k| c[k].is_empty()) {
                    bail!(
                        "{}: no predictions for partner {} of test trial `{id}`",
                        args.predictions.display(),
                        k + 1
                    );
                }
            }
        }
    }
    let pipeline = score(&trials, &args, LabelSource::Pipeline, &streams)?;
    outln!("scored against the pipeline's labels (the paper's annotation):")?;
    out!("{}", pipeline.table())?;
    let truth = if trials.iter().all(|t| t.truth.is_some()) {
        let m = score(&trials, &args, LabelSource::Truth, &streams)?;
        outln!("\nscored against the simulator's true intent:")?;
        out!("{}", m.table())?;
        Some(m)
    } else {
        outln!("\n(no ground truth in this dataset: truth-based metrics skipped)")?;
        None
    };
    if let Some(path) = &args.json {
        let json = serde_json::to_string_pretty(&serde_json::json!({
            "pipeline": pipeline,
            "truth": truth,
        }))?;
        dataset::atomic::write_atomic(path, json.as_bytes())
            .with_context(|| format!("cannot write {}", path.display()))?;
    }
    Ok(())
}
