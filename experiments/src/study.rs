//! The study side of an experiment: which study, and its trials simulated
//! in memory (in parallel, deterministic: each trial has its own seeded
//! world, and results are kept in study order).
//!
//! The trial metadata is built exactly as `scenarios::run_study` builds the
//! manifest entries, so an in-memory run and a dataset written by
//! `comanip simulate` give the recognizer the same trials.

use crate::run::Progress;
use crate::{Error, Result};
use rayon::prelude::*;
use recognizer::Trial;
use scenarios::Study;
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};

/// The sweep parameter that scales the gait amplitudes.
pub const GAIT_PARAM: &str = "variability.gait_scale";
/// The sweep parameter that scales the grasp-force drift.
pub const GRASP_DRIFT_PARAM: &str = "variability.grasp_drift_scale";

/// Which study to run.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum StudySource {
    /// The built-in default (`scenarios/studies/icmi23.toml`).
    Default,
    /// The built-in quick study (`scenarios/studies/quick.toml`).
    Quick,
    /// A study file.
    File(PathBuf),
}

/// A study ready to simulate, with its name.
#[derive(Debug, Clone)]
pub struct LoadedStudy {
    /// Name used in reports and in the regression reference.
    pub name: String,
    /// The study.
    pub study: Study,
}

impl LoadedStudy {
    /// The study's seed.
    #[must_use]
    pub fn seed(&self) -> u64 {
        self.study.seed
    }

    /// Number of interactions.
    #[must_use]
    pub fn n_trials(&self) -> usize {
        self.study.interactions
    }

    /// The current value of a numeric study parameter, by the same dotted
    /// name (and path syntax) that [`LoadedStudy::with_param`] takes:
    /// [`Study::param`].
    pub fn param(&self, name: &str) -> Result<f64> {
        self.study
            .param(name)
            .map_err(|e| Error::Invalid(e.to_string()))
    }

    /// A copy with one parameter overridden (validated by the study).
    pub fn with_param(&self, name: &str, value: f64) -> Result<LoadedStudy> {
        let mut s = self.study.clone();
        s.set_param(name, value)
            .map_err(|e| Error::Invalid(e.to_string()))?;
        Ok(LoadedStudy {
            name: self.name.clone(),
            study: s,
        })
    }
}

/// Loads the study.
pub fn load(src: &StudySource) -> Result<LoadedStudy> {
    let (name, study) = match src {
        StudySource::Default => ("icmi23".to_owned(), Study::default_study()),
        StudySource::Quick => (
            "quick".to_owned(),
            Study::from_toml(scenarios::QUICK_TOML, "<built-in quick.toml>")
                .map_err(|e| Error::Invalid(e.to_string()))?,
        ),
        StudySource::File(p) => {
            let s = Study::from_file(p).map_err(|e| Error::Invalid(e.to_string()))?;
            let stem = p
                .file_stem()
                .map_or_else(|| s.name.clone(), |x| x.to_string_lossy().into_owned());
            (stem, s)
        }
    };
    Ok(LoadedStudy { name, study })
}

/// Simulates every interaction of the study with `seed` (in memory).
pub fn simulate(loaded: &LoadedStudy, seed: u64, progress: &Progress) -> Result<Vec<Trial>> {
    simulate_subset(loaded, seed, None, progress)
}

/// Simulates the interactions `only` (indices in the study, all when
/// `None`); trial `i` is the same whichever subset it is simulated in.
pub fn simulate_subset(
    loaded: &LoadedStudy,
    seed: u64,
    only: Option<&[usize]>,
    progress: &Progress,
) -> Result<Vec<Trial>> {
    let mut study = loaded.study.clone();
    study
        .set_seed(seed)
        .map_err(|e| Error::Invalid(format!("--seed: {e}")))?;
    let mut specs = study.trial_specs(None);
    if let Some(only) = only {
        specs.retain(|s| only.contains(&s.index));
    }
    let n = specs.len();
    let done = AtomicUsize::new(0);
    let step = (n / 10).max(1);
    specs
        .par_iter()
        .map(|spec| {
            let out = sim::run_trial(spec)
                .map_err(|e| Error::stage(format!("simulate trial {}", spec.id), e))?;
            let i = done.fetch_add(1, Ordering::Relaxed) + 1;
            progress.count("simulating", i, n);
            if i.is_multiple_of(step) || i == n {
                progress.say(format!("simulated {i}/{n} interactions"));
            }
            let meta = out.meta(spec);
            Ok(Trial {
                meta,
                recording: out.recording,
                truth: Some(out.truth),
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `param` reads back what `with_param` sets, by the names `set_param`
    /// accepts, including the indexed and trait ones that a hand-written
    /// walk over the TOML by `.` segments did not find.
    #[test]
    fn param_reads_back_what_with_param_sets() {
        let loaded = load(&StudySource::Quick).unwrap();
        for (name, v) in [
            ("variability.gait_scale", 2.0),
            ("noise.force_sigma[2]", 0.1),
            ("traits.wrist_damping", 0.2),
            ("traits.stiffness_along.normal[0]", 350.0),
        ] {
            let at = loaded.with_param(name, v).unwrap();
            assert_eq!(at.param(name).unwrap(), v, "{name}");
        }
        let e = loaded.param("noise.mocap_sigm").unwrap_err().to_string();
        assert!(
            e.contains("unknown study parameter `noise.mocap_sigm`"),
            "{e}"
        );
    }
}
