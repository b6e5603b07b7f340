//! The training matrix handed to every model.

use crate::{Error, Result};

/// Row-major feature matrix with class labels and interaction groups.
///
/// `x[i * n_features .. (i + 1) * n_features]` is sample `i`; `y[i]` its class
/// in `0..n_classes`; `groups[i]` the interaction it was sampled from (grouped
/// cross-validation keeps a group within one fold).
#[derive(Debug, Clone, PartialEq)]
pub struct TrainSet {
    /// Row-major features, `n_samples * n_features` values.
    pub x: Vec<f64>,
    /// Number of features (columns).
    pub n_features: usize,
    /// Class of each sample, in `0..n_classes`.
    pub y: Vec<usize>,
    /// Number of classes (idle + N goals in the recognizer).
    pub n_classes: usize,
    /// Group (interaction) of each sample.
    pub groups: Vec<u32>,
}

impl TrainSet {
    /// Builds and validates a training set.
    pub fn new(
        x: Vec<f64>,
        n_features: usize,
        y: Vec<usize>,
        n_classes: usize,
        groups: Vec<u32>,
    ) -> Result<Self> {
        let s = TrainSet {
            x,
            n_features,
            y,
            n_classes,
            groups,
        };
        s.validate()?;
        Ok(s)
    }

    /// Checks shapes, class range and finiteness.
    pub fn validate(&self) -> Result<()> {
        if self.n_features == 0 {
            return Err(Error::InvalidData("zero features".into()));
        }
        if self.x.len() != self.y.len() * self.n_features {
            return Err(Error::InvalidData(format!(
                "x has {} values, expected {} samples x {} features",
                self.x.len(),
                self.y.len(),
                self.n_features
            )));
        }
        if self.groups.len() != self.y.len() {
            return Err(Error::InvalidData(format!(
                "{} groups for {} samples",
                self.groups.len(),
                self.y.len()
            )));
        }
        if self.y.is_empty() {
            return Err(Error::InvalidData("no samples".into()));
        }
        if let Some(&c) = self.y.iter().find(|&&c| c >= self.n_classes) {
            return Err(Error::InvalidData(format!(
                "class {c} out of range 0..{}",
                self.n_classes
            )));
        }
        if let Some(i) = self.x.iter().position(|v| !v.is_finite()) {
            return Err(Error::InvalidData(format!(
                "non-finite feature at sample {}, column {}",
                i / self.n_features,
                i % self.n_features
            )));
        }
        Ok(())
    }

    /// [`TrainSet::validate`], and that `model` (as named in the error) can
    /// fit its class count: 2 ..= `max`.
    pub fn validate_classes(&self, model: &str, max: usize) -> Result<()> {
        self.validate()?;
        if self.n_classes < 2 || self.n_classes > max {
            return Err(Error::InvalidData(format!(
                "{model} needs 2..={max} classes, got {}",
                self.n_classes
            )));
        }
        Ok(())
    }

    /// Number of samples (rows).
    #[must_use]
    pub fn len(&self) -> usize {
        self.y.len()
    }

    /// `true` when there are no samples.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.y.is_empty()
    }

    /// Row `i`.
    #[must_use]
    pub fn row(&self, i: usize) -> &[f64] {
        &self.x[i * self.n_features..(i + 1) * self.n_features]
    }

    /// The subset of rows `idx`, in that order.
    #[must_use]
    pub fn subset(&self, idx: &[usize]) -> TrainSet {
        let mut x = Vec::with_capacity(idx.len() * self.n_features);
        for &i in idx {
            x.extend_from_slice(self.row(i));
        }
        TrainSet {
            x,
            n_features: self.n_features,
            y: idx.iter().map(|&i| self.y[i]).collect(),
            n_classes: self.n_classes,
            groups: idx.iter().map(|&i| self.groups[i]).collect(),
        }
    }
}
