//! Predictions made by any recognizer (Python, MATLAB, a neural network),
//! read from a CSV file with columns `trial,t,partner,label` and scored with
//! the metrics of [`crate::eval::evaluate`] (`comanip score`).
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
//! Scoring is [`crate::eval::score_predictions`], the code `evaluate` runs:
//! the same test windows (sampled with the window and the seed; the
//! window-level metrics take the prediction at each window's last sample,
//! idle where there is none), the same voting (the vote buffer) and the
//! same signal-level metrics (successful transition rate, negotiated goal,
//! delay).

use std::collections::HashMap;
use std::path::Path;

use recording::Label;

use crate::annotate::LabelSource;
use crate::eval::score_predictions;
use crate::pipeline::{Prepared, Split, Use};
use crate::{Error, Metrics, PipelineParams, Result, Trial};

/// The predictions of one partner: `(t, label)` in file order.
type Changes = Vec<(f64, Label)>;

/// How predictions are scored: which trials, and the test windows' window,
/// seed and vote buffer (as `comanip train` and `evaluate` take them).
#[derive(Debug, Clone, Copy)]
pub struct ScoreOptions {
    /// Which trials are scored: every trial, or the seeded split's test trials.
    pub split: Split,
    /// Seed of the split and of the window sampling.
    pub seed: u64,
    /// Window length in samples of the test windows.
    pub window: usize,
    /// Majority-voting buffer in samples (1: no voting).
    pub vote_buffer: usize,
}

/// A predictions file read against a dataset: per trial id, both partners'
/// per-sample predictions; every trial that `split` scores has both.
#[derive(Debug, Clone)]
pub struct Predictions {
    streams: HashMap<String, [Vec<Option<Label>>; 2]>,
}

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

/// An error of the predictions file `path`.
fn bad(path: &Path, message: String) -> Error {
    Error::Predictions {
        path: path.to_path_buf(),
        message,
    }
}

/// Reads the predictions file: per trial id, both partners' changes.
fn read_changes(path: &Path, trials: &[Trial]) -> Result<HashMap<String, [Changes; 2]>> {
    let file = std::fs::File::open(path).map_err(|error| Error::CannotRead {
        path: path.to_path_buf(),
        error,
    })?;
    let mut rdr = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(std::io::BufReader::new(file));
    let header = rdr
        .headers()
        .map_err(|e| bad(path, format!("line 1 (header): {e}")))?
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
        return Err(bad(
            path,
            format!(
                "line 1 (header): missing column(s) {}; expected trial,t,partner,label (found: {})",
                missing.join(", "),
                header.iter().collect::<Vec<_>>().join(", ")
            ),
        ));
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
                return Err(bad(path, format!("line {line}: {e}")));
            }
        }
        let line = rec.position().map_or(0, csv::Position::line);
        let at = |what: String| bad(path, format!("line {line}: {what}"));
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

impl Predictions {
    /// Reads the predictions file `path` against `trials` and checks that
    /// every trial that `opts.split` scores has rows for both partners. The
    /// errors name the file, the line and the column.
    pub fn read(path: &Path, trials: &[Trial], opts: &ScoreOptions) -> Result<Predictions> {
        let changes = read_changes(path, trials)?;
        let mut streams = HashMap::new();
        for t in trials {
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
        let prep_split = Prepared::with_split(trials, &params, opts.seed, opts.split)?;
        for &i in &prep_split.positions(true) {
            let id = &trials[i].meta.id;
            match changes.get(id) {
                None => {
                    return Err(bad(
                        path,
                        format!(
                            "no predictions for test trial `{id}` (every scored trial needs rows for partners 1 and 2)"
                        ),
                    ))
                }
                Some(c) => {
                    if let Some(k) = (0..2).find(|&k| c[k].is_empty()) {
                        return Err(bad(
                            path,
                            format!("no predictions for partner {} of test trial `{id}`", k + 1),
                        ));
                    }
                }
            }
        }
        Ok(Predictions { streams })
    }

    /// Scores the predictions on `trials` (those they were read against)
    /// against `labels`: the pipeline's annotation or the simulator's truth.
    pub fn score(
        &self,
        trials: &[Trial],
        opts: &ScoreOptions,
        labels: LabelSource,
    ) -> Result<Metrics> {
        let streams = &self.streams;
        let mut params = PipelineParams::default();
        params.features.window = opts.window;
        params.labels = labels;
        params.evaluation.vote_buffer = opts.vote_buffer;
        params.check()?;
        let prep = Prepared::with_split(trials, &params, opts.seed, opts.split)?;
        let (test, ws) = prep.sample(trials, &params, opts.seed, Use::Test)?;
        if ws.is_empty() {
            return Err(Error::NoTestWindows {
                trials: test.len(),
                window: opts.window,
            });
        }
        let window_pred: Vec<Label> = (0..ws.len())
            .map(|i| {
                let id = &trials[ws.trial[i] as usize].meta.id;
                streams[id][ws.partner[i] as usize][ws.end[i]].unwrap_or(Label(0))
            })
            .collect();
        score_predictions(
            trials,
            &prep,
            &params,
            prep.n_goals() + 1,
            &ws,
            &window_pred,
            |rec| Ok(streams[&rec.trial_id].clone()),
            0,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn goals() -> Vec<recording::Goal> {
        ["left", "ahead", "right"]
            .iter()
            .map(|n| recording::Goal {
                name: (*n).to_owned(),
                position: [0.0, 0.0],
            })
            .collect()
    }

    /// `idle`, `g<i>`, a goal name and a code are labels; a goal beyond the
    /// layout, `g0` and anything else are not.
    #[test]
    fn a_label_is_idle_a_goal_name_g_i_or_a_code() {
        let g = goals();
        for (text, label) in [
            ("idle", 0),
            ("g1", 1),
            ("right", 3),
            ("0", 0),
            ("2", 2),
            ("g3", 3),
        ] {
            assert_eq!(parse_label(text, &g), Some(Label(label)), "{text}");
        }
        for text in ["g0", "g4", "4", "", "Left", "-1", "goal"] {
            assert_eq!(parse_label(text, &g), None, "{text}");
        }
    }
}
