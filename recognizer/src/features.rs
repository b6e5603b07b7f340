//! Features (paper section 3.1.3, Table 1).
//!
//! Per sample, partner k's *base signals* of the chosen feature set are
//! computed from both handles and the goal positions ([`base_signals`]):
//!
//! | family | dim | set 1 | set 2 | set 3 |
//! |---|---|---|---|---|
//! | handle velocity `v_k` (x, y) | 2 | ✓ | | |
//! | applied force `F_k` (x, y) | 2 | ✓ | | |
//! | sum of forces `F_sum = F_1 + F_2` | 2 | ✓ | | |
//! | stretch force `F_str = F_k - F_other` | 2 | ✓ | | |
//! | raw power `P_k` | 1 | ✓ | | ✓ |
//! | projected velocity `v_k^i` | N | ✓ | ✓ | ✓ |
//! | projected force `F_k^i` | N | ✓ | ✓ | ✓ |
//! | projected sum `F_sum^i` | N | ✓ | ✓ | |
//! | projected stretch `F_str^i` | N | ✓ | ✓ | |
//! | projected power `P_k^i` | N | ✓ | ✓ | ✓ |
//!
//! Projections use partner k's goal directions `u_k^i` (from its handle to
//! goal i, horizontal). That gives 9 + 5N, 5N and 1 + 3N signals (24, 15, 10
//! for N = 3). A window of `W` samples ending at sample `e` adds the first
//! derivative of every signal (backward difference times the sample rate,
//! so the window needs `W + 1` base rows) and takes min, max, mean and
//! standard deviation (sample, `n - 1`) of each of the `2S` channels: 8S
//! features (192, 120, 80).
//!
//! Both the offline path (training, evaluation: [`features_at`]) and the
//! online recognizer compute window features with the same sliding-window
//! code, [`crate::window::WindowStream`], so they agree bit for bit; its
//! anchor windows (ends `W, 2W, …`) equal the batch [`window_features`]
//! exactly and the windows in between differ from it only by rounding.
//!
//! Feature names are stable: `fs<set>.<signal>.<d0|d1>.<min|max|mean|std>`,
//! e.g. `fs1.v_x.d0.mean`, `fs2.Fstr_g2.d1.std`.
//!
//! # The layout-free set (`relative`)
//!
//! Sets 1-3 have one column per goal, so a model is tied to the number of
//! goals and, through the values of the projections on the *other* goals, to
//! their spacing (issue 12: icmi23 → goals at ±60° drops FS2 from 0.66 to
//! 0.36). The [`FeatureSet::Relative`] set describes each *candidate* goal
//! `i` by the same [`RELATIVE_SIGNALS`] signals, whatever the layout:
//!
//! | signal | meaning |
//! |---|---|
//! | `v`, `F`, `Fsum`, `Fstr`, `P` | the projections of set 2 on goal i |
//! | `v_lead`, `F_lead`, `Fsum_lead`, `P_lead` | the same minus the largest over the *other* goals (how much goal i beats its best rival) |
//! | `speed`, `Fmag`, `Praw`, `Fstr_mag` | goal-free magnitudes (horizontal speed, force, raw power, stretch): what tells idle from acting |
//! | `v_lead2`, `F_lead2`, `Fsum_lead2`, `P_lead2` | the projection minus the *second* largest over the other goals (the best rival when there is only one) |
//!
//! The second lead tells a goal in the middle of a layout from one at its
//! edge, which the first lead cannot: moving straight at the middle of
//! three goals 40° apart leads both rivals by `1 - cos 40° = 0.23` of the
//! speed, moving at an edge goal leads its neighbour by 0.23 and the far
//! goal by `1 - cos 80° = 0.83`; a set-2 model knows this from its
//! per-goal columns. Measured (session 8, AdaBoost, no reduction, the
//! idle margins summed, default study seed 2023, macro-F1 of the goal
//! classes on its test interactions): 13 signals 0.693, 17 signals 0.698;
//! on the four-goal held-out layout 0.652 -> 0.670, the five-goal one
//! 0.622 -> 0.602. With the averaged idle margin (the rule in
//! [`crate::pipeline`]) 17 signals give 0.706, 0.686 and 0.616; 13 signals
//! were not measured with it.
//!
//! A window of a layout with N goals has `RELATIVE_SIGNALS x N` base
//! signals laid out candidate by candidate, so the `8 x 17` window features
//! of candidate i are contiguous ([`FeatureSet::model_inputs`]); one shared
//! scorer sees one candidate at a time (see [`crate::pipeline`]). The
//! goal's angle from the dyad's heading is not a signal: the heading of a
//! dyad at rest is not observable from the handles without a convention on
//! which partner stands on which side, and the cosines of the goal with the
//! velocity and the force are already in the projections. Nor is the
//! goal's angle from the other goals (tried: the cosine to the nearest
//! other goal): trained on one layout it is nearly constant, so the scaler
//! blows up its values on any other layout — on the synthetic test trials
//! a model with it scored macro-F1 0.002 on two goals 80° apart, its goal
//! labels swapped.

use serde::{Deserialize, Serialize};

use crate::power::{goal_unit, proj, DyadSample};
use crate::window::WindowStream;
use crate::{Error, Result};

/// One of the paper's three feature sets (Table 1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum FeatureSet {
    /// All signals: spatial-frame vectors and projections (9 + 5N).
    #[serde(rename = "1")]
    One,
    /// Projected scalars only (5N): frame invariant.
    #[serde(rename = "2")]
    Two,
    /// The participant's own scalars only (1 + 3N): frame invariant and
    /// needs no sensing of the partner.
    #[serde(rename = "3")]
    Three,
    /// Layout free (not in the paper): [`RELATIVE_SIGNALS`] signals per
    /// candidate goal, scored one candidate at a time by a shared model, so
    /// one model serves any number and placement of goals.
    #[serde(rename = "relative")]
    Relative,
}

/// Base signals per candidate goal of [`FeatureSet::Relative`].
pub const RELATIVE_SIGNALS: usize = 17;

/// Names of the [`FeatureSet::Relative`] signals of one candidate, in order.
pub const RELATIVE_NAMES: [&str; RELATIVE_SIGNALS] = [
    "v",
    "F",
    "Fsum",
    "Fstr",
    "P",
    "v_lead",
    "F_lead",
    "Fsum_lead",
    "P_lead",
    "speed",
    "Fmag",
    "Praw",
    "Fstr_mag",
    "v_lead2",
    "F_lead2",
    "Fsum_lead2",
    "P_lead2",
];

impl std::str::FromStr for FeatureSet {
    type Err = Error;
    /// `1`, `2`, `3` or `relative`.
    fn from_str(s: &str) -> Result<FeatureSet> {
        match s.trim() {
            "1" => Ok(FeatureSet::One),
            "2" => Ok(FeatureSet::Two),
            "3" => Ok(FeatureSet::Three),
            "relative" | "rel" => Ok(FeatureSet::Relative),
            other => Err(Error::param(
                "feature-set",
                format!("unknown feature set `{other}`; expected 1, 2, 3 or relative"),
            )),
        }
    }
}

impl FeatureSet {
    /// Parses `1`, `2` or `3`.
    pub fn from_number(n: u32) -> Result<FeatureSet> {
        match n {
            1 => Ok(FeatureSet::One),
            2 => Ok(FeatureSet::Two),
            3 => Ok(FeatureSet::Three),
            _ => Err(Error::param(
                "feature-set",
                format!("unknown feature set {n}; expected 1, 2 or 3 (or `relative`)"),
            )),
        }
    }

    /// The paper's number of the set (1, 2, 3); 0 for [`FeatureSet::Relative`],
    /// which is not one of the paper's.
    #[must_use]
    pub fn number(self) -> u32 {
        match self {
            FeatureSet::One => 1,
            FeatureSet::Two => 2,
            FeatureSet::Three => 3,
            FeatureSet::Relative => 0,
        }
    }

    /// `true` for the layout-free set: its model does not depend on the
    /// number or placement of the goals.
    #[must_use]
    pub fn is_layout_free(self) -> bool {
        self == FeatureSet::Relative
    }

    /// Number of base signals for `n_goals` goals.
    #[must_use]
    pub fn n_signals(self, n_goals: usize) -> usize {
        match self {
            FeatureSet::One => 9 + 5 * n_goals,
            FeatureSet::Two => 5 * n_goals,
            FeatureSet::Three => 1 + 3 * n_goals,
            FeatureSet::Relative => RELATIVE_SIGNALS * n_goals,
        }
    }

    /// Names of the base signals, in [`base_signals`] order.
    #[must_use]
    pub fn signal_names(self, n_goals: usize) -> Vec<String> {
        let mut v: Vec<String> = Vec::new();
        let proj = |v: &mut Vec<String>, fam: &str| {
            for i in 1..=n_goals {
                v.push(format!("{fam}_g{i}"));
            }
        };
        match self {
            FeatureSet::One => {
                for s in [
                    "v_x", "v_y", "F_x", "F_y", "Fsum_x", "Fsum_y", "Fstr_x", "Fstr_y", "P",
                ] {
                    v.push(s.to_string());
                }
                for fam in ["v", "F", "Fsum", "Fstr", "P"] {
                    proj(&mut v, fam);
                }
            }
            FeatureSet::Two => {
                for fam in ["v", "F", "Fsum", "Fstr", "P"] {
                    proj(&mut v, fam);
                }
            }
            FeatureSet::Three => {
                v.push("P".to_string());
                for fam in ["v", "F", "P"] {
                    proj(&mut v, fam);
                }
            }
            FeatureSet::Relative => {
                for i in 1..=n_goals {
                    for s in RELATIVE_NAMES {
                        v.push(format!("g{i}.{s}"));
                    }
                }
            }
        }
        v
    }
}

impl std::fmt::Display for FeatureSet {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            FeatureSet::Relative => f.write_str("relative"),
            s => write!(f, "{}", s.number()),
        }
    }
}

/// The statistics taken per channel, in feature order.
pub const STATS: [&str; 4] = ["min", "max", "mean", "std"];

/// Feature parameters (paper sections 3.1.3-3.1.4: set 1, window 60 samples
/// = 0.3 s at 200 Hz, the paper's best).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FeatureParams {
    /// Which feature set.
    pub set: FeatureSet,
    /// Window length in samples (paper: 20, 40, 60, 80; default 60).
    pub window: usize,
}

impl Default for FeatureParams {
    fn default() -> Self {
        FeatureParams {
            set: FeatureSet::One,
            window: 60,
        }
    }
}

impl FeatureParams {
    /// Validates: the window needs at least 2 samples for a standard
    /// deviation.
    pub fn check(&self) -> Result<()> {
        if self.window < 2 {
            return Err(Error::param(
                "window",
                format!("must be at least 2 samples, found {}", self.window),
            ));
        }
        if self.window > 100_000 {
            return Err(Error::param(
                "window",
                format!("must be at most 100000 samples, found {}", self.window),
            ));
        }
        Ok(())
    }

    /// Number of features for `n_goals` goals (8 per base signal).
    #[must_use]
    pub fn n_features(&self, n_goals: usize) -> usize {
        8 * self.set.n_signals(n_goals)
    }

    /// Stable feature names, in [`window_features`] order.
    #[must_use]
    pub fn feature_names(&self, n_goals: usize) -> Vec<String> {
        let set = match self.set {
            FeatureSet::Relative => "rel".to_string(),
            s => format!("fs{}", s.number()),
        };
        let mut out = Vec::with_capacity(self.n_features(n_goals));
        for s in self.set.signal_names(n_goals) {
            for d in ["d0", "d1"] {
                for st in STATS {
                    out.push(format!("{set}.{s}.{d}.{st}"));
                }
            }
        }
        out
    }

    /// Number of inputs of the model: the window's features for sets 1-3,
    /// one candidate's (`8 x RELATIVE_SIGNALS`, whatever `n_goals`) for the
    /// layout-free set.
    #[must_use]
    pub fn model_inputs(&self, n_goals: usize) -> usize {
        match self.set {
            FeatureSet::Relative => 8 * RELATIVE_SIGNALS,
            _ => self.n_features(n_goals),
        }
    }

    /// Names of the model's inputs ([`Self::model_inputs`]): for the
    /// layout-free set `rel.<signal>.<d0|d1>.<stat>` of one candidate.
    #[must_use]
    pub fn model_input_names(&self, n_goals: usize) -> Vec<String> {
        match self.set {
            FeatureSet::Relative => {
                let mut out = Vec::with_capacity(8 * RELATIVE_SIGNALS);
                for s in RELATIVE_NAMES {
                    for d in ["d0", "d1"] {
                        for st in STATS {
                            out.push(format!("rel.{s}.{d}.{st}"));
                        }
                    }
                }
                out
            }
            _ => self.feature_names(n_goals),
        }
    }
}

/// What every feature set is made of, at one sample, for partner `k`: its
/// own force and velocity, and the dyad's summed and difference forces
/// (horizontal: z = 0).
struct Raw {
    f: [f64; 3],
    v: [f64; 3],
    fsum: [f64; 3],
    fstr: [f64; 3],
}

impl Raw {
    #[inline]
    fn of(k: usize, s: &DyadSample) -> Raw {
        let (f, v, other) = (s[k].force, s[k].velocity, s[1 - k].force);
        Raw {
            f,
            v,
            fsum: [f[0] + other[0], f[1] + other[1], 0.0],
            fstr: [f[0] - other[0], f[1] - other[1], 0.0],
        }
    }
}

/// Writes partner `k`'s base signals of `set` at one sample into `out`
/// (`out.len() == set.n_signals(goals.len())`). Allocation free.
#[inline]
pub fn base_signals(
    set: FeatureSet,
    k: usize,
    s: &DyadSample,
    goals: &[[f64; 2]],
    out: &mut [f64],
) {
    if set == FeatureSet::Relative {
        relative_signals(k, s, goals, out);
        return;
    }
    let me = &s[k];
    let Raw { f, v, fsum, fstr } = Raw::of(k, s);
    let p = f[0] * v[0] + f[1] * v[1];
    let n = goals.len();
    let mut o = 0;
    if set == FeatureSet::One {
        out[..9].copy_from_slice(&[
            v[0], v[1], f[0], f[1], fsum[0], fsum[1], fstr[0], fstr[1], p,
        ]);
        o = 9;
    } else if set == FeatureSet::Three {
        out[0] = p;
        o = 1;
    }
    for (i, g) in goals.iter().enumerate() {
        let u = goal_unit(&me.position, g);
        let vi = proj(&v, &u);
        let fi = proj(&f, &u);
        match set {
            FeatureSet::One | FeatureSet::Two => {
                out[o + i] = vi;
                out[o + n + i] = fi;
                out[o + 2 * n + i] = proj(&fsum, &u);
                out[o + 3 * n + i] = proj(&fstr, &u);
                out[o + 4 * n + i] = fi * vi;
            }
            FeatureSet::Three => {
                out[o + i] = vi;
                out[o + n + i] = fi;
                out[o + 2 * n + i] = fi * vi;
            }
            // Returned above through `relative_signals`.
            FeatureSet::Relative => {}
        }
    }
}

/// Most goals [`relative_signals`] handles without allocating (the
/// recognizer refuses recordings with more than 62).
const MAX_GOALS: usize = 64;

/// Partner `k`'s [`FeatureSet::Relative`] signals: [`RELATIVE_SIGNALS`] per
/// candidate goal, candidate after candidate (see the module docs).
/// Allocation free for up to 64 goals; more are cut to 64 (the recognizer
/// refuses recordings with more than 62 goals).
#[inline]
fn relative_signals(k: usize, s: &DyadSample, goals: &[[f64; 2]], out: &mut [f64]) {
    const R: usize = RELATIVE_SIGNALS;
    let me = &s[k];
    let Raw { f, v, fsum, fstr } = Raw::of(k, s);
    let speed = v[0].hypot(v[1]);
    let fmag = f[0].hypot(f[1]);
    let praw = f[0] * v[0] + f[1] * v[1];
    let fstr_mag = fstr[0].hypot(fstr[1]);
    let n = goals.len().min(MAX_GOALS);
    // The top three (value, index) of each projected family (v, F, Fsum,
    // P), descending: the best and second best of the *other* goals of any
    // candidate in O(N).
    let mut best = [[(f64::NEG_INFINITY, usize::MAX); 3]; 4];
    for (i, g) in goals.iter().take(n).enumerate() {
        let u = goal_unit(&me.position, g);
        let vi = proj(&v, &u);
        let fi = proj(&f, &u);
        let si = proj(&fsum, &u);
        let pi = fi * vi;
        let row = &mut out[R * i..R * (i + 1)];
        row[0] = vi;
        row[1] = fi;
        row[2] = si;
        row[3] = proj(&fstr, &u);
        row[4] = pi;
        for (b, x) in best.iter_mut().zip([vi, fi, si, pi]) {
            if x > b[0].0 {
                *b = [(x, i), b[0], b[1]];
            } else if x > b[1].0 {
                *b = [b[0], (x, i), b[1]];
            } else if x > b[2].0 {
                b[2] = (x, i);
            }
        }
    }
    for i in 0..n {
        let row = &mut out[R * i..R * (i + 1)];
        for (c, b) in best.iter().enumerate() {
            let src = [0, 1, 2, 4][c];
            // The best and the second best of the *other* goals.
            let mut others = b.iter().filter(|e| e.1 != i).map(|e| e.0);
            let r1 = others.next().unwrap_or(f64::NEG_INFINITY);
            let r2 = others.next().unwrap_or(r1);
            // With a single goal there is no rival: the lead is the value.
            let r1 = if r1.is_finite() { r1 } else { 0.0 };
            let r2 = if r2.is_finite() { r2 } else { r1 };
            row[5 + c] = row[src] - r1;
            row[13 + c] = row[src] - r2;
        }
        row[9] = speed;
        row[10] = fmag;
        row[11] = praw;
        row[12] = fstr_mag;
    }
    for x in &mut out[R * n..] {
        *x = 0.0;
    }
}

/// Scratch space for [`window_features`], sized once for `n_signals`.
#[derive(Debug, Clone)]
pub struct WindowScratch {
    acc: Vec<f64>,
}

impl WindowScratch {
    /// Scratch for `n_signals` base signals.
    #[must_use]
    pub fn new(n_signals: usize) -> Self {
        WindowScratch {
            acc: vec![0.0; 10 * n_signals],
        }
    }
}

/// The features of one window, computed from scratch (the batch
/// reference; the pipeline and the online recognizer use
/// [`WindowStream`] via [`features_at`], which equals this at anchor
/// windows and differs by rounding in between).
///
/// `rows` holds `window + 1` consecutive base-signal rows, row-major with
/// `n_signals` columns, oldest first; the last `window` rows are the window,
/// the first one is only used for the first derivative. `rate_hz` scales
/// the derivative. Writes `8 * n_signals` features into `out` in
/// [`FeatureParams::feature_names`] order. Allocation free.
pub fn window_features(
    rows: &[f64],
    n_signals: usize,
    rate_hz: f64,
    scratch: &mut WindowScratch,
    out: &mut [f64],
) {
    let s = n_signals;
    debug_assert!(rows.len() >= 3 * s && rows.len().is_multiple_of(s));
    debug_assert_eq!(out.len(), 8 * s);
    let w = rows.len() / s - 1;
    let acc = &mut scratch.acc[..10 * s];
    let (mn0, rest) = acc.split_at_mut(s);
    let (mx0, rest) = rest.split_at_mut(s);
    let (sm0, rest) = rest.split_at_mut(s);
    let (sq0, rest) = rest.split_at_mut(s);
    let (mn1, rest) = rest.split_at_mut(s);
    let (mx1, rest) = rest.split_at_mut(s);
    let (sm1, rest) = rest.split_at_mut(s);
    let (sq1, rest) = rest.split_at_mut(s);
    let (sh0, sh1) = rest.split_at_mut(s);
    // Shifted sums (shift = first value of the window) keep the variance
    // accurate when the mean is large compared with the spread.
    let r0 = &rows[..s];
    let r1 = &rows[s..2 * s];
    for j in 0..s {
        let d = (r1[j] - r0[j]) * rate_hz;
        sh0[j] = r1[j];
        sh1[j] = d;
        mn0[j] = r1[j];
        mx0[j] = r1[j];
        mn1[j] = d;
        mx1[j] = d;
        sm0[j] = 0.0;
        sq0[j] = 0.0;
        sm1[j] = 0.0;
        sq1[j] = 0.0;
    }
    for t in 2..=w {
        let prev = &rows[(t - 1) * s..t * s];
        let cur = &rows[t * s..(t + 1) * s];
        for j in 0..s {
            let x = cur[j];
            let d = (x - prev[j]) * rate_hz;
            mn0[j] = mn0[j].min(x);
            mx0[j] = mx0[j].max(x);
            let a = x - sh0[j];
            sm0[j] += a;
            sq0[j] += a * a;
            mn1[j] = mn1[j].min(d);
            mx1[j] = mx1[j].max(d);
            let b = d - sh1[j];
            sm1[j] += b;
            sq1[j] += b * b;
        }
    }
    let n = w as f64;
    let inv_dof = 1.0 / (n - 1.0);
    for j in 0..s {
        let o = &mut out[8 * j..8 * j + 8];
        let m0 = sm0[j] / n;
        let v0 = ((sq0[j] - sm0[j] * m0) * inv_dof).max(0.0);
        let m1 = sm1[j] / n;
        let v1 = ((sq1[j] - sm1[j] * m1) * inv_dof).max(0.0);
        o[0] = mn0[j];
        o[1] = mx0[j];
        o[2] = sh0[j] + m0;
        o[3] = v0.sqrt();
        o[4] = mn1[j];
        o[5] = mx1[j];
        o[6] = sh1[j] + m1;
        o[7] = v1.sqrt();
    }
}

/// Partner `k`'s base signals of a whole recording, row-major
/// (`rec.len()` rows of `set.n_signals(N)` columns).
#[must_use]
pub fn signal_matrix(rec: &recording::Recording, k: usize, set: FeatureSet) -> Vec<f64> {
    let goals = crate::power::goal_positions(&rec.goals);
    let s = set.n_signals(goals.len());
    let mut m = vec![0.0; rec.len() * s];
    for (i, row) in m.chunks_exact_mut(s).enumerate() {
        base_signals(set, k, &crate::power::dyad_sample(rec, i), &goals, row);
    }
    m
}

/// Features of the window ending at sample `end` (inclusive) of a signal
/// matrix (row-major, `stream.n_signals()` columns), computed as the online
/// recognizer computes them: `stream` is reset and fed the rows from the
/// last anchor window before `end` (see [`crate::window`]) up to `end`, at
/// most `2 W` rows. `None` when the window does not fit (`end < window`) or
/// the matrix is too short.
pub fn features_at(
    matrix: &[f64],
    end: usize,
    stream: &mut WindowStream,
    out: &mut [f64],
) -> Option<()> {
    let (s, w) = (stream.n_signals(), stream.window());
    if end < w || (end + 1) * s > matrix.len() {
        return None;
    }
    let anchor = w + (end - w) / w * w;
    stream.reset();
    for row in matrix[(anchor - w) * s..(end + 1) * s].chunks_exact(s) {
        stream.push(row);
    }
    stream.features(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::power::HandleSample;

    #[test]
    fn feature_counts_match_table_1() {
        for (set, base, deriv, stats) in [
            (FeatureSet::One, 24, 48, 192),
            (FeatureSet::Two, 15, 30, 120),
            (FeatureSet::Three, 10, 20, 80),
        ] {
            assert_eq!(set.n_signals(3), base);
            assert_eq!(2 * set.n_signals(3), deriv);
            let p = FeatureParams { set, window: 60 };
            assert_eq!(p.n_features(3), stats);
            let names = p.feature_names(3);
            assert_eq!(names.len(), stats);
            let uniq: std::collections::HashSet<_> = names.iter().collect();
            assert_eq!(uniq.len(), stats, "names are unique");
        }
        let names = FeatureParams::default().feature_names(3);
        assert_eq!(names[0], "fs1.v_x.d0.min");
        assert_eq!(names[2], "fs1.v_x.d0.mean");
        assert!(names.contains(&"fs1.Fstr_g2.d1.std".to_string()));
    }

    #[test]
    fn base_signals_on_known_sample() {
        let s: DyadSample = [
            HandleSample {
                force: [2.0, 1.0, 10.3],
                position: [0.0, 0.0, 0.8],
                velocity: [0.5, 0.0, 0.0],
            },
            HandleSample {
                force: [1.0, -1.0, 10.3],
                position: [-1.0, 0.0, 0.8],
                velocity: [0.5, 0.0, 0.0],
            },
        ];
        let goals = [[2.0, 0.0], [0.0, 2.0]];
        let mut out = vec![0.0; FeatureSet::One.n_signals(2)];
        base_signals(FeatureSet::One, 0, &s, &goals, &mut out);
        // v, F, Fsum, Fstr, P
        assert_eq!(&out[..9], &[0.5, 0.0, 2.0, 1.0, 3.0, 0.0, 1.0, 2.0, 1.0]);
        // projections on g1 (+x) and g2 (+y)
        assert_eq!(&out[9..11], &[0.5, 0.0]); // v^i
        assert_eq!(&out[11..13], &[2.0, 1.0]); // F^i
        assert_eq!(&out[13..15], &[3.0, 0.0]); // Fsum^i
        assert_eq!(&out[15..17], &[1.0, 2.0]); // Fstr^i
        assert_eq!(&out[17..19], &[1.0, 0.0]); // P^i
        let mut o3 = vec![0.0; FeatureSet::Three.n_signals(2)];
        base_signals(FeatureSet::Three, 0, &s, &goals, &mut o3);
        assert_eq!(o3, vec![1.0, 0.5, 0.0, 2.0, 1.0, 1.0, 0.0]);
        // Partner 2's stretch is the opposite.
        base_signals(FeatureSet::One, 1, &s, &goals, &mut out);
        assert_eq!(&out[6..8], &[-1.0, -2.0]);
    }

    #[test]
    fn window_stats_against_direct_computation() {
        let s = 2;
        let w = 5;
        // rows: signal 0 = t², signal 1 = 100 + t (large mean)
        let rows: Vec<f64> = (0..=w)
            .flat_map(|t| [(t * t) as f64, 100.0 + t as f64])
            .collect();
        let mut out = vec![0.0; 8 * s];
        window_features(&rows, s, 2.0, &mut WindowScratch::new(s), &mut out);
        // signal 0 over t=1..5: 1,4,9,16,25
        let x = [1.0, 4.0, 9.0, 16.0, 25.0];
        let mean = 11.0;
        let var = x.iter().map(|v: &f64| (v - mean).powi(2)).sum::<f64>() / 4.0;
        assert_eq!(out[0], 1.0);
        assert_eq!(out[1], 25.0);
        assert!((out[2] - mean).abs() < 1e-12);
        assert!((out[3] - var.sqrt()).abs() < 1e-12);
        // derivative of t² at 200 Hz-like rate 2: (2t-1)*2 for t=1..5 -> 2,6,10,14,18
        assert_eq!(out[4], 2.0);
        assert_eq!(out[5], 18.0);
        assert!((out[6] - 10.0).abs() < 1e-12);
        let dvar: f64 = [2.0f64, 6.0, 10.0, 14.0, 18.0]
            .iter()
            .map(|d| (d - 10.0).powi(2))
            .sum::<f64>()
            / 4.0;
        assert!((out[7] - dvar.sqrt()).abs() < 1e-12);
        // signal 1: 101..105, derivative constant 2
        assert_eq!(&out[8..10], &[101.0, 105.0]);
        assert!((out[10] - 103.0).abs() < 1e-12);
        assert!((out[11] - 2.5f64.sqrt()).abs() < 1e-12);
        assert_eq!(&out[12..14], &[2.0, 2.0]);
        assert!(out[15].abs() < 1e-12);
    }

    #[test]
    fn window_below_two_is_refused() {
        let p = FeatureParams {
            window: 1,
            ..FeatureParams::default()
        };
        assert!(matches!(
            p.check(),
            Err(Error::InvalidParam { name: "window", .. })
        ));
        assert!(FeatureSet::from_number(4).is_err());
    }
}
