//! CART decision trees on weighted samples, shared by the stumps of
//! [AdaBoost.M2](crate::adaboost) and the [random forest](crate::forest)
//! (paper section 3.2.2; Breiman et al., *Classification and Regression
//! Trees*, 1984).
//!
//! Written here rather than taken from linfa-trees: linfa's default
//! `min_weight_leaf = 1.0` blocks every split once the sample weights sum to
//! one (as AdaBoost's distributions do), its random forest draws the feature
//! subset once per tree instead of at each split, and neither it nor
//! smartcore lets us reuse one pre-sorted index across many fits, which is
//! the hot path of boosting and of a forest.
//!
//! How a tree is grown:
//! * [`Presorted`] sorts every feature column once per data set (`O(d n log n)`);
//!   boosting rounds and forest trees reuse it.
//! * A tree keeps, per feature, the node's samples in sorted order as one
//!   contiguous segment; the best split of a node is one linear scan per
//!   candidate feature (weighted class counts to the left, Gini impurity on
//!   sample weights), and splitting a node stably partitions every feature's
//!   segment, so no node ever re-sorts (`O(d m)` per node of `m` samples).
//! * The candidate features of each split are a fresh random subset
//!   ([`MaxFeatures`]); as in scikit-learn, constant features do not count
//!   towards the subset and drawing continues until enough non-constant
//!   features were examined.
//! * Samples of weight zero (not drawn in a bootstrap) take no part in the
//!   fit.
//!
//! The fitted [`DecisionTree`] is flat arrays (feature, threshold, children,
//! leaf class distribution), so prediction walks indices without allocating.
//! A sample goes left when `x[feature] <= threshold`.

use crate::TrainSet;

/// Every feature column of a data set sorted once, reused by many fits.
///
/// For feature `f`, `order(f)` lists the sample indices by increasing
/// `x[i][f]` (ties by index) and `values(f)` the matching feature values.
#[derive(Debug, Clone)]
pub struct Presorted {
    n_samples: usize,
    n_features: usize,
    order: Vec<u32>,
    values: Vec<f64>,
}

impl Presorted {
    /// Sorts every feature column of `data`.
    ///
    /// # Panics
    /// If `data` has more than `u32::MAX` samples.
    #[must_use]
    pub fn new(data: &TrainSet) -> Self {
        let n = data.len();
        let d = data.n_features;
        assert!(u32::try_from(n).is_ok(), "at most u32::MAX samples");
        let mut order = Vec::with_capacity(n * d);
        let mut values = Vec::with_capacity(n * d);
        let mut idx: Vec<u32> = Vec::with_capacity(n);
        for f in 0..d {
            idx.clear();
            idx.extend(0..n as u32);
            idx.sort_unstable_by(|&a, &b| {
                let va = data.x[a as usize * d + f];
                let vb = data.x[b as usize * d + f];
                va.total_cmp(&vb).then(a.cmp(&b))
            });
            order.extend_from_slice(&idx);
            values.extend(idx.iter().map(|&i| data.x[i as usize * d + f]));
        }
        Presorted {
            n_samples: n,
            n_features: d,
            order,
            values,
        }
    }

    /// Number of samples sorted.
    #[must_use]
    pub fn n_samples(&self) -> usize {
        self.n_samples
    }

    /// Number of features sorted.
    #[must_use]
    pub fn n_features(&self) -> usize {
        self.n_features
    }

    /// Sample indices of feature `f`, by increasing value.
    #[must_use]
    pub fn order(&self, f: usize) -> &[u32] {
        &self.order[f * self.n_samples..(f + 1) * self.n_samples]
    }

    /// Values of feature `f`, increasing (matching [`Presorted::order`]).
    #[must_use]
    pub fn values(&self, f: usize) -> &[f64] {
        &self.values[f * self.n_samples..(f + 1) * self.n_samples]
    }
}

/// The threshold between two consecutive distinct sorted values: their
/// midpoint, or the lower one when rounding would put the midpoint on the
/// upper value (so that `lo <= t < hi` always holds).
#[inline]
#[must_use]
pub(crate) fn split_threshold(lo: f64, hi: f64) -> f64 {
    let t = lo + (hi - lo) * 0.5;
    if t >= hi || !t.is_finite() {
        lo
    } else {
        t
    }
}
