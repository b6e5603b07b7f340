//! Sharded study runs: `comanip simulate --shard I/N` writes one shard of a
//! run, `comanip merge` makes the shards one dataset, equal byte for byte to
//! the run made on one machine.
//!
//! ```text
//! simulate --shard 0/4 --out S/shard-0  ─┐
//! simulate --shard 1/4 --out S/shard-1  ─┤   merge --out D S/shard-*   D == simulate --out D
//! simulate --shard 2/4 --out S/shard-2  ─┤ ─────────────────────────►  (every byte, manifest too)
//! simulate --shard 3/4 --out S/shard-3  ─┘
//! ```
//!
//! **Which trials.** Shard `I` of `N` (numbered from 0, as Slurm's
//! `SLURM_ARRAY_TASK_ID` with `--array=0-(N-1)` and Kubernetes'
//! `JOB_COMPLETION_INDEX` are) simulates the contiguous block of trial
//! indices `I*T/N .. (I+1)*T/N` (integer division) of the `T` trials the
//! unsharded run would make (`--trials T`, default the study's
//! `interactions`). Every trial's spec and seeds are derived from the study
//! seed and the trial's index alone ([`Study::trial_specs_in`]), so a trial is
//! the same bytes in whichever shard it runs; a shard builds only its own
//! specs. Blocks rather than a round-robin so that a shard is one range
//! (`shard.json` says which) and a merge is a concatenation; trials of a
//! study take about the same time, so blocks balance as well.
//!
//! **A shard is a dataset.** Its directory is an ordinary dataset (manifest
//! with its own trials, `trials/<id>.parquet`), so every reader opens it
//! directly, plus [`SHARD_FILE`] (`shard.json`: which shard of how many, of a
//! run of how many trials). Every shard's manifest carries the same header
//! (study text, seed, version, rate) as the unsharded run's.
//!
//! **The merge copies and never re-encodes.** Trial files are copied byte
//! for byte ([`DatasetWriter::copy_trial`]); the manifest is the shards'
//! header with their trial entries concatenated, printed by the writer
//! ([`DatasetWriter::finish`]) as the unsharded run prints it. That is exact
//! because every number reads back bit for bit (`recording` builds
//! serde_json with `float_roundtrip`) and the merge first checks that each
//! shard's `manifest.json` is exactly what the writer prints of what was read
//! (so nothing was edited, re-indented or added by a tool that this build
//! does not know). It then checks that every shard has the same header
//! (every field but `trials`), that the shards are all `N` of one run, each
//! once, and that each holds exactly its block of trials. The writer's
//! guarantees hold: a temporary sibling folder renamed into place, `--force`
//! replaces only a dataset. The result has no `shard.json` (it is the whole
//! run).
//!
//! **One glob.** The shard folders sit side by side (`S/shard-0`, ...,
//! `S/shard-3` in the job files of `deploy/`), so `S/*/trials/*.parquet` is
//! the whole run for Spark, DuckDB and polars, and `D/trials/*.parquet` the
//! merged one; `docs/dataset-format.md` shows the three calls.

use std::fmt;
use std::fs;
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::str::FromStr;

use dataset::{size_on_disk, Dataset, DatasetWriter, MANIFEST_FILE};
use recording::DatasetManifest;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::runner::{run_range_shard, RunOptions, RunSummary};
use crate::study::Study;

/// Name of the file that marks a dataset folder as one shard of a run.
pub const SHARD_FILE: &str = "shard.json";

/// The most shards a run can have (a study has at most 100 000 trials, and a
/// shard at least one).
pub const MAX_SHARDS: usize = 100_000;

/// Shard `index` of `count` (`I/N` on the command line, `index` from 0).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// Which shard, from 0 to `count - 1`.
    pub index: usize,
    /// How many shards the run has, at least 1.
    pub count: usize,
}

impl Shard {
    /// The trial indices of this shard in a run of `trials` trials:
    /// `index*trials/count .. (index+1)*trials/count`.
    #[must_use]
    pub fn range(&self, trials: usize) -> Range<usize> {
        (self.index * trials / self.count)..((self.index + 1) * trials / self.count)
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl FromStr for Shard {
    type Err = String;

    /// Parses `I/N`; the error says what was wrong and what is expected.
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        let form = "expected I/N, shard I of N with I from 0 to N-1 (e.g. 0/4, 1/4, 2/4, 3/4)";
        let Some((i, n)) = s.split_once('/') else {
            return Err(format!("`{s}`: {form}"));
        };
        let number = |part: &str, what: &str| {
            part.trim()
                .parse::<usize>()
                .map_err(|_| format!("`{s}`: {what} `{part}` is not a whole number >= 0; {form}"))
        };
        let index = number(i, "I")?;
        let count = number(n, "N")?;
        if count == 0 {
            return Err(format!("`{s}`: N = 0; expected at least 1 shard"));
        }
        if count > MAX_SHARDS {
            return Err(format!(
                "`{s}`: N = {count}; expected at most {MAX_SHARDS} shards (a study has at most \
                 {MAX_SHARDS} trials, a shard at least one)"
            ));
        }
        if index >= count {
            return Err(format!(
                "`{s}`: there is no shard {index} of {count}: shards are numbered from 0 to {} \
                 (as SLURM_ARRAY_TASK_ID with --array=0-{} and Kubernetes' JOB_COMPLETION_INDEX)",
                count - 1,
                count - 1
            ));
        }
        Ok(Shard { index, count })
    }
}

/// The content of `shard.json`: which shard of which run a dataset folder
/// holds.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShardInfo {
    /// Which shard, from 0.
    pub shard: usize,
    /// How many shards the run has.
    pub shards: usize,
    /// How many trials the whole (unsharded) run has.
    pub run_trials: usize,
    /// The first trial index of this shard.
    pub first_index: usize,
    /// One past the last trial index of this shard.
    pub end_index: usize,
}

impl ShardInfo {
    /// The info of `shard` in a run of `run_trials` trials.
    #[must_use]
    pub fn new(shard: Shard, run_trials: usize) -> ShardInfo {
        let r = shard.range(run_trials);
        ShardInfo {
            shard: shard.index,
            shards: shard.count,
            run_trials,
            first_index: r.start,
            end_index: r.end,
        }
    }

    /// Writes `shard.json` into the folder `dir`.
    pub fn write_into(&self, dir: &Path) -> Result<()> {
        let path = dir.join(SHARD_FILE);
        let mut text = serde_json::to_string_pretty(self).map_err(|e| {
            dataset::Error::format(&path, format!("cannot serialise shard info: {e}"))
        })?;
        text.push('\n');
        fs::write(&path, text).map_err(|e| dataset::Error::io(&path, e))?;
        Ok(())
    }

    /// Reads and checks `dir/shard.json`.
    pub fn read_from(dir: &Path) -> Result<ShardInfo> {
        let path = dir.join(SHARD_FILE);
        let text = match fs::read_to_string(&path) {
            Ok(t) => t,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                return Err(format_error(
                    &path,
                    format!(
                        "missing: {} is not a shard (a shard is written by \
                         `comanip simulate --shard I/N`)",
                        dir.display()
                    ),
                ));
            }
            Err(e) => return Err(dataset::Error::io(&path, e).into()),
        };
        let info: ShardInfo = serde_json::from_str(&text).map_err(|e| {
            format_error(
                &path,
                format!("line {}, column {}: {e}", e.line(), e.column()),
            )
        })?;
        if info.shards == 0 || info.shard >= info.shards {
            return Err(format_error(
                &path,
                format!(
                    "field `shard`: {} of {} shards; expected 0 to shards - 1",
                    info.shard, info.shards
                ),
            ));
        }
        let expect = ShardInfo::new(
            Shard {
                index: info.shard,
                count: info.shards,
            },
            info.run_trials,
        );
        if (info.first_index, info.end_index) != (expect.first_index, expect.end_index) {
            return Err(format_error(
                &path,
                format!(
                    "fields `first_index`, `end_index`: {}..{}, but shard {}/{} of {} trials \
                     is {}..{}",
                    info.first_index,
                    info.end_index,
                    info.shard,
                    info.shards,
                    info.run_trials,
                    expect.first_index,
                    expect.end_index
                ),
            ));
        }
        Ok(info)
    }
}

fn format_error(path: &Path, message: impl Into<String>) -> Error {
    dataset::Error::format(path, message).into()
}

/// Simulates shard `shard` of the run of the study's first `trials` trials
/// (all when `None`) into `out_dir`: the trials of [`Shard::range`], exactly
/// as the unsharded run makes them, plus `shard.json`.
pub fn run_shard(
    study: &Study,
    trials: Option<usize>,
    shard: Shard,
    out_dir: &Path,
    options: &RunOptions,
) -> Result<RunSummary> {
    let total = trials.unwrap_or(study.interactions).min(study.interactions);
    if shard.count > total {
        return Err(Error::Options(format!(
            "--shard {shard}: {} shards for a run of {total} trials; expected at most one shard \
             per trial (N <= {total})",
            shard.count
        )));
    }
    let info = ShardInfo::new(shard, total);
    run_range_shard(
        study,
        info.first_index..info.end_index,
        out_dir,
        options,
        Some(&info),
    )
}

/// One shard, read and checked on its own.
struct ShardIn {
    dir: PathBuf,
    info: ShardInfo,
    dataset: Dataset,
    /// The manifest as a JSON value without `trials` (the run's header).
    header: serde_json::Map<String, serde_json::Value>,
}

/// The text [`DatasetWriter::finish`] writes for `manifest`.
fn printed(manifest: &DatasetManifest, path: &Path) -> Result<String> {
    let mut text = serde_json::to_string_pretty(manifest)
        .map_err(|e| format_error(path, format!("cannot print the manifest: {e}")))?;
    text.push('\n');
    Ok(text)
}

impl ShardIn {
    fn manifest_path(&self) -> PathBuf {
        self.dir.join(MANIFEST_FILE)
    }

    /// Reads `dir` and checks its manifest is as the writer prints it and
    /// holds exactly the shard's block of trials.
    fn read(dir: &Path) -> Result<ShardIn> {
        let info = ShardInfo::read_from(dir)?;
        let dataset = Dataset::open(dir)?;
        let path = dir.join(MANIFEST_FILE);
        let text = fs::read_to_string(&path).map_err(|e| dataset::Error::io(&path, e))?;
        if printed(dataset.manifest(), &path)? != text {
            return Err(format_error(
                &path,
                "not as comanip writes a manifest (edited, re-indented, or with fields this                  comanip does not know?): a merge equal byte for byte to the unsharded run needs                  each shard's manifest.json as `simulate --shard` wrote it",
            ));
        }
        let block = info.first_index..info.end_index;
        let trials = dataset.trials();
        if trials.len() != block.len() {
            return Err(format_error(
                &path,
                format!(
                    "field `trials`: {} trials, but shard {}/{} of a run of {} trials holds the                      {} trials {}..{} ({SHARD_FILE})",
                    trials.len(),
                    info.shard,
                    info.shards,
                    info.run_trials,
                    block.len(),
                    block.start,
                    block.end,
                ),
            ));
        }
        for (j, t) in trials.iter().enumerate() {
            let want = block.start + j;
            if t.index != want {
                return Err(format_error(
                    &path,
                    format!(
                        "field `trials[{j}].index`: trial `{}` has index {}, but entry {j} of                          shard {}/{} must be trial index {want}",
                        t.id, t.index, info.shard, info.shards
                    ),
                ));
            }
        }
        let mut header = match serde_json::to_value(dataset.manifest()) {
            Ok(serde_json::Value::Object(m)) => m,
            _ => return Err(format_error(&path, "the manifest is not a JSON object")),
        };
        header.remove("trials");
        Ok(ShardIn {
            dir: dir.to_path_buf(),
            info,
            dataset,
            header,
        })
    }
}

/// What [`merge_shards`] did.
#[derive(Debug, Clone)]
pub struct MergeSummary {
    /// The merged manifest.
    pub manifest: DatasetManifest,
    /// Number of shards merged.
    pub shards: usize,
    /// Size of the merged dataset on disk, bytes.
    pub bytes: u64,
}

/// Short form of a manifest value for a message.
fn shown(v: Option<&serde_json::Value>) -> String {
    let t = v.map_or_else(|| "missing".to_string(), |v| v.to_string());
    if t.len() <= 40 {
        format!("`{t}`")
    } else {
        "a different value".into()
    }
}

/// Paths compared as the file system resolves them (`out` need not exist).
fn resolved(p: &Path) -> PathBuf {
    if let Ok(c) = fs::canonicalize(p) {
        return c;
    }
    match (p.parent(), p.file_name()) {
        (Some(parent), Some(name)) => {
            let parent = if parent.as_os_str().is_empty() {
                Path::new(".")
            } else {
                parent
            };
            fs::canonicalize(parent)
                .map(|c| c.join(name))
                .unwrap_or_else(|_| p.to_path_buf())
        }
        _ => p.to_path_buf(),
    }
}

/// Merges the shard folders `dirs` (all `N` shards of one run, in any order)
/// into the dataset `out`, equal byte for byte to the unsharded run. See the
/// [module docs](self) for what is checked.
pub fn merge_shards(dirs: &[PathBuf], out: &Path, force: bool) -> Result<MergeSummary> {
    if dirs.is_empty() {
        return Err(Error::Options(
            "no shard folders given; expected every shard of one run (e.g. S/shard-*)".into(),
        ));
    }
    let out_resolved = resolved(out);
    for d in dirs {
        let r = resolved(d);
        if r == out_resolved || r.starts_with(&out_resolved) || out_resolved.starts_with(&r) {
            return Err(Error::Options(format!(
                "--out {}: the output folder must lie outside every shard folder (and hold \
                 none of them), but {} is the same or nested",
                out.display(),
                d.display()
            )));
        }
    }
    let mut shards = dirs
        .iter()
        .map(|d| ShardIn::read(d))
        .collect::<Result<Vec<_>>>()?;
    let first = &shards[0];
    let (count, run_trials) = (first.info.shards, first.info.run_trials);
    for s in &shards[1..] {
        if (s.info.shards, s.info.run_trials) != (count, run_trials) {
            return Err(format_error(
                &s.dir.join(SHARD_FILE),
                format!(
                    "shard {}/{} of a run of {} trials, but {} is a shard of {} of a run of {} \
                     trials: the shards must come from one run",
                    s.info.shard,
                    s.info.shards,
                    s.info.run_trials,
                    first.dir.display(),
                    count,
                    run_trials
                ),
            ));
        }
    }
    shards.sort_by_key(|s| s.info.shard);
    for w in shards.windows(2) {
        if w[0].info.shard == w[1].info.shard {
            return Err(Error::Options(format!(
                "shard {}/{count} given twice: {} and {}",
                w[0].info.shard,
                w[0].dir.display(),
                w[1].dir.display()
            )));
        }
    }
    if shards.len() != count {
        let have: std::collections::BTreeSet<usize> = shards.iter().map(|s| s.info.shard).collect();
        let missing: Vec<String> = (0..count)
            .filter(|i| !have.contains(i))
            .take(10)
            .map(|i| i.to_string())
            .collect();
        let more = if count - have.len() > missing.len() {
            ", ..."
        } else {
            ""
        };
        return Err(Error::Options(format!(
            "{} of {count} shards given; missing shard {}{more} (a merge needs every shard of \
             the run)",
            shards.len(),
            missing.join(", ")
        )));
    }
    // Every field but `trials` is the run's header: the same in every shard.
    let head = &shards[0];
    for s in &shards[1..] {
        let keys = head.header.keys().chain(s.header.keys());
        if let Some(key) = keys
            .into_iter()
            .find(|k| head.header.get(*k) != s.header.get(*k))
        {
            return Err(format_error(
                &s.manifest_path(),
                format!(
                    "field `{key}` is {}, but {} in {}: the shards must come from one run \
                     (same study, seed, --set, and comanip version)",
                    shown(s.header.get(key)),
                    shown(head.header.get(key)),
                    head.manifest_path().display()
                ),
            ));
        }
    }
    let mut manifest = head.dataset.manifest().clone();
    manifest.trials = shards
        .iter()
        .flat_map(|s| s.dataset.trials().iter().cloned())
        .collect();
    let writer = DatasetWriter::create(out, force)?;
    for s in &shards {
        for (i, t) in s.dataset.trials().iter().enumerate() {
            writer.copy_trial(&t.id, &s.dataset.trial_path(i))?;
        }
    }
    let manifest = writer.finish(manifest)?;
    Ok(MergeSummary {
        manifest,
        shards: shards.len(),
        bytes: size_on_disk(out)?,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shard_specs_parse_and_bad_ones_say_what_is_expected() {
        assert_eq!("0/4".parse(), Ok(Shard { index: 0, count: 4 }));
        assert_eq!("3/4".parse(), Ok(Shard { index: 3, count: 4 }));
        assert_eq!("0/1".parse(), Ok(Shard { index: 0, count: 1 }));
        let err = |s: &str| s.parse::<Shard>().unwrap_err();
        assert!(err("4/4").contains("no shard 4 of 4: shards are numbered from 0 to 3"));
        assert!(err("1/0").contains("N = 0"));
        assert!(err("3").contains("expected I/N"));
        assert!(err("a/4").contains("I `a` is not a whole number"));
        assert!(err("-1/4").contains("I `-1` is not a whole number"));
        assert!(err("1/4/2").contains("N `4/2` is not a whole number"));
        assert!(err("0/100001").contains("at most 100000 shards"));
        assert!(err("").contains("expected I/N"));
    }

    #[test]
    fn shards_cover_every_trial_once_in_order_and_none_is_empty() {
        for total in [1usize, 2, 7, 150, 619, 1000] {
            for count in 1..=total.min(13) {
                let mut next = 0;
                for index in 0..count {
                    let r = Shard { index, count }.range(total);
                    assert_eq!(r.start, next, "{index}/{count} of {total}");
                    assert!(!r.is_empty(), "{index}/{count} of {total} is empty");
                    // Blocks differ by at most one trial.
                    assert!(r.len() == total / count || r.len() == total / count + 1);
                    next = r.end;
                }
                assert_eq!(next, total);
            }
        }
    }

    #[test]
    fn a_manifest_reads_back_to_the_same_printed_bytes() {
        // What the merge relies on: numbers (17 significant digits, tiny,
        // huge) read back bit for bit, so the writer prints the same text.
        let study = Study::from_toml(crate::QUICK_TOML, "quick.toml").unwrap();
        let spec = &study.trial_specs(Some(1))[0];
        let mut goals = spec.goals.clone();
        goals[0].position = [0.919_253_331_742_758_8, -1.234_567_890_123_456_7e-7];
        goals[1].position = [2.225_073_858_507_201_4e-308, 1.797_693_134_862_315_7e308];
        let trial = recording::TrialMeta {
            id: spec.id.clone(),
            index: 0,
            dyad: spec.dyad.clone(),
            partners: spec.partners,
            beep_time: 0.1 + 0.2,
            n_samples: 10,
            goals,
            outcome: recording::Outcome {
                reached_goal: Some(1),
                timed_out: false,
                conceded_at: [Some(1.0 / 3.0), None],
            },
            has_truth: true,
        };
        let manifest = DatasetManifest {
            format_version: recording::FORMAT_VERSION,
            comanip_version: "0".into(),
            source: "simulate".into(),
            seed: Some(u64::MAX),
            study: Some(study.to_toml().unwrap()),
            sample_rate_hz: 200.0,
            trials: vec![trial],
        };
        let text = printed(&manifest, Path::new("m.json")).unwrap();
        let back: DatasetManifest = serde_json::from_str(&text).unwrap();
        assert_eq!(printed(&back, Path::new("m.json")).unwrap(), text);
        assert_eq!(
            back.trials[0].goals[0].position[0].to_bits(),
            0.919_253_331_742_758_8f64.to_bits()
        );
    }
}
