//! svm (placeholder type until the model lands; fitting is not implemented yet).

use serde::{Deserialize, Serialize};

/// Fitted svm model.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SvmModel {
    n_classes: usize,
    n_features: usize,
}

impl crate::Classifier for SvmModel {
    fn n_classes(&self) -> usize {
        self.n_classes
    }
    fn n_features(&self) -> usize {
        self.n_features
    }
    fn scores(&self, _x: &[f64], _out: &mut [f64]) {
        unimplemented!("svm is not implemented yet")
    }
}
