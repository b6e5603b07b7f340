//! Random forest (not implemented yet: fitting returns an error).

use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::{Error, Result, TrainSet};

/// Hyper-parameters of the random forest.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct ForestParams {}

impl ForestParams {
    /// Validates the parameters.
    pub fn check(&self) -> Result<ForestValidParams> {
        Ok(ForestValidParams)
    }
}

/// Checked [`ForestParams`].
#[derive(Debug, Clone)]
pub struct ForestValidParams;

impl ForestValidParams {
    /// Fits a forest (not implemented yet).
    pub fn fit(&self, _data: &TrainSet, _rng: &mut ChaCha8Rng) -> Result<ForestModel> {
        Err(Error::Fit("forest not implemented yet".into()))
    }
}

/// Fitted forest model.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ForestModel {
    n_classes: usize,
    n_features: usize,
}

impl crate::Classifier for ForestModel {
    fn n_classes(&self) -> usize {
        self.n_classes
    }
    fn n_features(&self) -> usize {
        self.n_features
    }
    fn scores(&self, _x: &[f64], _out: &mut [f64]) {
        unimplemented!("forest is not implemented yet")
    }
}
