//! What the commands that run a study (`comanip simulate`, `comanip
//! closed-loop`) take from their command line, checked here once for both:
//! the study (a file or the built-in default) with its `--seed` and `--set`
//! overrides, `--trials` and `--jobs`. Each error names the option.

use std::path::Path;

use crate::error::{Error, Result};
use crate::study::Study;

/// Loads the study at `path` (or the built-in default) and applies `seed`
/// (`--seed`) and each `NAME=VALUE` of `set` (`--set`), in order.
pub fn load_study(path: Option<&Path>, seed: Option<u64>, set: &[String]) -> Result<Study> {
    let mut study = match path {
        Some(p) => Study::from_file(p)?,
        None => Study::default_study(),
    };
    if let Some(s) = seed {
        study.set_seed(s).map_err(|e| Error::option("--seed", e))?;
    }
    for kv in set {
        let (name, value) = kv
            .split_once('=')
            .ok_or_else(|| Error::Options(format!("--set `{kv}`: expected NAME=VALUE")))?;
        let value: f64 = value.trim().parse().map_err(|e| {
            Error::Options(format!(
                "--set `{kv}`: `{}` is not a number: {e}",
                value.trim()
            ))
        })?;
        study
            .set_param(name.trim(), value)
            .map_err(|e| Error::option(format!("--set `{kv}`"), e))?;
    }
    Ok(study)
}

/// Checks `--trials N` against the study: 1 ..= its interactions.
pub fn check_trials(trials: Option<usize>, study: &Study) -> Result<()> {
    match trials {
        Some(n) if n == 0 || n > study.interactions => Err(Error::Options(format!(
            "--trials {n}: expected 1 ..= {} (the study `{}` has {} interactions)",
            study.interactions, study.name, study.interactions
        ))),
        _ => Ok(()),
    }
}

/// Worker threads per available core that `--jobs` may ask for. A trial is
/// compute-bound (one rapier world, no I/O wait), so more threads than cores
/// only add memory (each a stack) and contention; a few times the cores still
/// lets a user oversubscribe on purpose.
pub const MAX_JOBS_PER_CORE: usize = 4;

/// The worker count for `--jobs` (default: the cores): at least 1 and at most
/// [`MAX_JOBS_PER_CORE`] times the `cores`, else a clear error. (The runner
/// further uses no more workers than there are trials.)
pub fn check_jobs(jobs: Option<usize>, cores: usize) -> Result<usize> {
    let max = MAX_JOBS_PER_CORE * cores.max(1);
    match jobs {
        None => Ok(cores.max(1)),
        Some(0) => Err(Error::Options(
            "--jobs 0: expected at least 1 worker thread".into(),
        )),
        Some(j) if j > max => Err(Error::Options(format!(
            "--jobs {j}: expected at most {max} worker threads ({MAX_JOBS_PER_CORE} per available \
             core, {cores} here); trials are compute-bound, so more threads only cost memory"
        ))),
        Some(j) => Ok(j),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The messages `simulate` and `closed-loop` print, option first; a
    /// wrapped study error keeps its own text as its `source()`.
    #[test]
    fn study_options_are_checked_and_named() {
        let s = load_study(None, Some(7), &["noise.mocap_sigma = 2e-4".into()]).unwrap();
        assert_eq!(s.seed, 7);
        assert_eq!(s.param("noise.mocap_sigma").unwrap(), 2e-4);
        let e = |set: &str| load_study(None, None, &[set.into()]).unwrap_err();
        assert_eq!(e("x").to_string(), "--set `x`: expected NAME=VALUE");
        assert_eq!(
            e("noise.mocap_sigma=a").to_string(),
            "--set `noise.mocap_sigma=a`: `a` is not a number: invalid float literal"
        );
        let unknown = e("no.such=1");
        assert_eq!(unknown.to_string(), "--set `no.such=1`");
        let inner = std::error::Error::source(&unknown).unwrap().to_string();
        assert!(
            inner.starts_with("unknown study parameter `no.such`"),
            "{inner}"
        );
        let study = Study::default_study();
        check_trials(Some(study.interactions), &study).unwrap();
        check_trials(None, &study).unwrap();
        for n in [0, study.interactions + 1] {
            let e = check_trials(Some(n), &study).unwrap_err().to_string();
            assert!(
                e.starts_with(&format!("--trials {n}: expected 1 ..= ")),
                "{e}"
            );
        }
        assert_eq!(check_jobs(None, 3).unwrap(), 3);
        assert_eq!(check_jobs(None, 0).unwrap(), 1);
        assert_eq!(check_jobs(Some(8), 2).unwrap(), 8);
        assert!(check_jobs(Some(0), 2)
            .unwrap_err()
            .to_string()
            .contains("at least 1"));
        let e = check_jobs(Some(9), 2).unwrap_err().to_string();
        assert!(
            e.starts_with("--jobs 9: expected at most 8 worker threads"),
            "{e}"
        );
    }
}
