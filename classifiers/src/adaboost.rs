//! adaboost (placeholder type until the model lands; fitting is not implemented yet).

use serde::{Deserialize, Serialize};

/// Fitted adaboost model.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct AdaBoostModel {
    n_classes: usize,
    n_features: usize,
}

impl crate::Classifier for AdaBoostModel {
    fn n_classes(&self) -> usize {
        self.n_classes
    }
    fn n_features(&self) -> usize {
        self.n_features
    }
    fn scores(&self, _x: &[f64], _out: &mut [f64]) {
        unimplemented!("adaboost is not implemented yet")
    }
}
