//! One interaction as the recognizer sees it, and seed derivation.

use std::path::Path;

use rayon::prelude::*;
use recording::{GroundTruth, Recording, TrialMeta};

use crate::{Error, Result};

/// One interaction: its metadata (goal configurations, outcome), its
/// recording and, for simulated data, the ground truth beside it.
#[derive(Debug, Clone, PartialEq)]
pub struct Trial {
    /// Manifest entry of the trial.
    pub meta: TrialMeta,
    /// The signals.
    pub recording: Recording,
    /// Simulator ground truth, when the dataset has it.
    pub truth: Option<GroundTruth>,
}

/// Loads every trial of a dataset directory (manifest + one Parquet file
/// per trial), in manifest order, reading the trials in parallel. The tray
/// signals are dropped: the recognizer does not use them. The one loader of
/// the command-line front ends (`train`, `evaluate`, `features`).
pub fn load_dataset(dir: &Path) -> Result<Vec<Trial>> {
    let ds = dataset::Dataset::open(dir).map_err(|e| Error::Dataset {
        context: format!("cannot open dataset {}", dir.display()),
        error: Some(e),
    })?;
    let metas = ds.trials().to_vec();
    if metas.is_empty() {
        return Err(Error::Dataset {
            context: format!("dataset {} has no trials", dir.display()),
            error: None,
        });
    }
    metas
        .par_iter()
        .enumerate()
        .map(|(i, m)| {
            let (mut recording, truth) = ds.load(i).map_err(|e| Error::Dataset {
                context: format!("cannot load trial `{}` of {}", m.id, dir.display()),
                error: Some(e),
            })?;
            recording.tray = None;
            Ok(Trial {
                meta: m.clone(),
                recording,
                truth,
            })
        })
        .collect()
}

/// Purposes of derived seeds (so that two stages never share a stream).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u64)]
pub enum Purpose {
    /// The train/test split.
    Split = 1,
    /// Neighborhood sampling of training windows.
    SampleTrain = 2,
    /// Neighborhood sampling of test windows.
    SampleTest = 3,
    /// Classifier fitting.
    Fit = 4,
    /// Fitting the intent-strength classifier.
    Strength = 5,
}

/// A seed derived from (study/run seed, trial index, purpose) with the
/// SplitMix64 finaliser, so that every trial's random choices are the same
/// whatever the thread count or subset.
#[must_use]
pub fn derive_seed(seed: u64, index: u64, purpose: Purpose) -> u64 {
    let mut z = seed
        ^ index.wrapping_mul(0x9E37_79B9_7F4A_7C15)
        ^ (purpose as u64).wrapping_mul(0xD1B5_4A32_D192_ED03);
    for _ in 0..2 {
        z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
    }
    z
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derived_seeds_differ_by_index_and_purpose() {
        let a = derive_seed(7, 0, Purpose::SampleTrain);
        assert_eq!(a, derive_seed(7, 0, Purpose::SampleTrain));
        assert_ne!(a, derive_seed(7, 1, Purpose::SampleTrain));
        assert_ne!(a, derive_seed(7, 0, Purpose::SampleTest));
        assert_ne!(a, derive_seed(8, 0, Purpose::SampleTrain));
    }
}
