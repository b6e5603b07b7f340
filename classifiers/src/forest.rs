//! forest (placeholder type until the model lands; fitting is not implemented yet).

use serde::{Deserialize, Serialize};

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
