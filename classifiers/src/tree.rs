//! CART decision trees on weighted samples, the trees of the
//! [random forest](crate::forest) (paper section 3.2.2; Breiman et al.,
//! *Classification and Regression Trees*, 1984). The once-per-fit column
//! sort ([`Presorted`]) and the split threshold (`split_threshold`) are
//! shared with the stumps of [AdaBoost.M2](crate::adaboost), which keeps its
//! own stump search.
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
//! The fitted [`DecisionTree`] is a flat array of packed nodes (threshold,
//! feature, children; 24 bytes) plus the leaf class distributions, so
//! prediction walks indices without allocating.
//! A sample goes left when `x[feature] <= threshold`.

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::{Classifier, Error, Result, TrainSet};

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

/// How many features each split considers (drawn afresh at every split).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MaxFeatures {
    /// Every feature (plain CART).
    #[default]
    All,
    /// `round(√d)`, at least 1 (Breiman's choice for classification forests).
    Sqrt,
    /// `round(log2 d)`, at least 1.
    Log2,
    /// A fixed count, at most `d`.
    Count(usize),
    /// A fraction of `d` in `(0, 1]`, at least 1.
    Fraction(f64),
}

impl MaxFeatures {
    /// Number of features per split for `d` features.
    #[must_use]
    pub fn resolve(self, d: usize) -> usize {
        let m = match self {
            MaxFeatures::All => d,
            MaxFeatures::Sqrt => (d as f64).sqrt().round() as usize,
            MaxFeatures::Log2 => (d as f64).log2().round() as usize,
            MaxFeatures::Count(c) => c,
            MaxFeatures::Fraction(f) => (f * d as f64).round() as usize,
        };
        m.clamp(1, d.max(1))
    }

    fn check(self) -> Result<()> {
        match self {
            MaxFeatures::Count(0) => Err(Error::InvalidParam {
                name: "max_features",
                message: "count must be at least 1".into(),
            }),
            MaxFeatures::Fraction(f) if !(f > 0.0 && f <= 1.0) => Err(Error::InvalidParam {
                name: "max_features",
                message: format!("fraction must be in (0, 1], got {f}"),
            }),
            _ => Ok(()),
        }
    }
}

/// Hyper-parameters of one CART tree (Gini impurity on sample weights).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TreeParams {
    /// Maximum depth (root = depth 0); `None` grows until leaves are pure or
    /// too small. A stump is `Some(1)`.
    pub max_depth: Option<usize>,
    /// A node with fewer (distinct, weight > 0) samples is not split.
    pub min_samples_split: usize,
    /// Each child of a split keeps at least this many (distinct, weight > 0)
    /// samples.
    pub min_samples_leaf: usize,
    /// Features considered at each split.
    pub max_features: MaxFeatures,
}

impl Default for TreeParams {
    /// Fully grown CART on all features (scikit-learn's defaults).
    fn default() -> Self {
        TreeParams {
            max_depth: None,
            min_samples_split: 2,
            min_samples_leaf: 1,
            max_features: MaxFeatures::All,
        }
    }
}

impl TreeParams {
    /// A decision stump (one split) on all features.
    #[must_use]
    pub fn stump() -> Self {
        TreeParams::default().max_depth(Some(1))
    }

    /// Sets the maximum depth.
    #[must_use]
    pub fn max_depth(mut self, d: Option<usize>) -> Self {
        self.max_depth = d;
        self
    }

    /// Sets the minimum samples to split a node.
    #[must_use]
    pub fn min_samples_split(mut self, n: usize) -> Self {
        self.min_samples_split = n;
        self
    }

    /// Sets the minimum samples per leaf.
    #[must_use]
    pub fn min_samples_leaf(mut self, n: usize) -> Self {
        self.min_samples_leaf = n;
        self
    }

    /// Sets the features per split.
    #[must_use]
    pub fn max_features(mut self, m: MaxFeatures) -> Self {
        self.max_features = m;
        self
    }

    /// Validates the parameters.
    pub fn check(&self) -> Result<TreeValidParams> {
        if self.min_samples_leaf == 0 {
            return Err(Error::InvalidParam {
                name: "min_samples_leaf",
                message: "must be at least 1".into(),
            });
        }
        if self.min_samples_split < 2 {
            return Err(Error::InvalidParam {
                name: "min_samples_split",
                message: format!("must be at least 2, got {}", self.min_samples_split),
            });
        }
        self.max_features.check()?;
        Ok(TreeValidParams(self.clone()))
    }
}

/// Checked [`TreeParams`], ready to fit.
#[derive(Debug, Clone, PartialEq)]
pub struct TreeValidParams(TreeParams);

impl TreeValidParams {
    /// The checked parameters.
    #[must_use]
    pub fn params(&self) -> &TreeParams {
        &self.0
    }

    /// Fits a tree on `data` with unit sample weights.
    pub fn fit(&self, data: &TrainSet, rng: &mut ChaCha8Rng) -> Result<DecisionTree> {
        data.validate()?;
        let sorted = Presorted::new(data);
        self.fit_weighted(data, &sorted, &vec![1.0; data.len()], rng)
    }

    /// Fits a tree on `data` with per-sample `weights` (bootstrap counts,
    /// boosting distributions...), reusing the columns sorted once in
    /// `sorted` (built from the same `data`). Samples of weight 0 are left
    /// out. `rng` draws the feature subsets (untouched with
    /// [`MaxFeatures::All`]).
    pub fn fit_weighted(
        &self,
        data: &TrainSet,
        sorted: &Presorted,
        weights: &[f64],
        rng: &mut ChaCha8Rng,
    ) -> Result<DecisionTree> {
        let n = data.len();
        if sorted.n_samples() != n || sorted.n_features() != data.n_features {
            return Err(Error::InvalidData(format!(
                "presorted columns are {} x {}, data is {} x {}",
                sorted.n_samples(),
                sorted.n_features(),
                n,
                data.n_features
            )));
        }
        if weights.len() != n {
            return Err(Error::InvalidData(format!(
                "{} weights for {n} samples",
                weights.len()
            )));
        }
        if let Some(i) = weights.iter().position(|w| !(w.is_finite() && *w >= 0.0)) {
            return Err(Error::InvalidData(format!(
                "weight of sample {i} is {}, expected finite and >= 0",
                weights[i]
            )));
        }
        if !weights.iter().any(|&w| w > 0.0) {
            return Err(Error::InvalidData("all sample weights are zero".into()));
        }
        if data.n_classes == 0 || data.n_classes > u32::MAX as usize {
            return Err(Error::InvalidData(format!(
                "bad class count {}",
                data.n_classes
            )));
        }
        Ok(Grower::new(&self.0, data, sorted, weights).grow(rng))
    }
}

/// Marks a leaf in [`DecisionTree`]'s `feature` array.
const LEAF: u32 = u32::MAX;

/// One node of a [`DecisionTree`], packed so that a prediction touches one
/// cache line per level.
///
/// Internal node: samples with `x[feature] <= threshold` go to node `a`, the
/// others to node `b`. Leaf (`feature == u32::MAX`): `a` indexes the leaf
/// distributions and `b` is the leaf's majority class.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
struct Node {
    threshold: f64,
    feature: u32,
    a: u32,
    b: u32,
}

/// A fitted CART tree as a flat node array (node 0 is the root) plus the leaf
/// class distributions.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DecisionTree {
    n_classes: usize,
    n_features: usize,
    nodes: Vec<Node>,
    /// Weighted class distribution of each leaf, `n_leaves x n_classes`.
    leaf_value: Vec<f64>,
    n_leaves: usize,
    depth: usize,
}

impl DecisionTree {
    /// Index of the leaf that `x` falls into.
    #[inline]
    #[must_use]
    pub fn leaf_index(&self, x: &[f64]) -> usize {
        self.leaf_node(x).a as usize
    }

    #[inline]
    fn leaf_node(&self, x: &[f64]) -> &Node {
        let mut node = &self.nodes[0];
        while node.feature != LEAF {
            let j = if x[node.feature as usize] <= node.threshold {
                node.a
            } else {
                node.b
            };
            node = &self.nodes[j as usize];
        }
        node
    }

    /// Class distribution of the leaf `x` falls into (sums to 1).
    #[inline]
    #[must_use]
    pub fn leaf_distribution(&self, x: &[f64]) -> &[f64] {
        let l = self.leaf_index(x);
        &self.leaf_value[l * self.n_classes..(l + 1) * self.n_classes]
    }

    /// Majority class of the leaf `x` falls into.
    #[inline]
    #[must_use]
    pub fn leaf_class(&self, x: &[f64]) -> usize {
        self.leaf_node(x).b as usize
    }

    /// Number of nodes (internal + leaves).
    #[must_use]
    pub fn n_nodes(&self) -> usize {
        self.nodes.len()
    }

    /// Number of leaves.
    #[must_use]
    pub fn n_leaves(&self) -> usize {
        self.n_leaves
    }

    /// Depth of the deepest leaf (a single-leaf tree has depth 0).
    #[must_use]
    pub fn depth(&self) -> usize {
        self.depth
    }

    /// Checks the internal consistency of a tree read from a file (node
    /// links point forward and in range, features and classes in range,
    /// leaf table sizes), so that prediction cannot panic or loop.
    pub fn validate(&self) -> Result<()> {
        let bad = |m: String| Err(Error::InvalidData(format!("decision tree: {m}")));
        if self.n_classes == 0 || self.n_features == 0 || self.nodes.is_empty() {
            return bad(format!(
                "{} classes, {} features, {} nodes: all must be positive",
                self.n_classes,
                self.n_features,
                self.nodes.len()
            ));
        }
        if self.leaf_value.len() != self.n_leaves * self.n_classes {
            return bad(format!(
                "{} leaf values for {} leaves x {} classes",
                self.leaf_value.len(),
                self.n_leaves,
                self.n_classes
            ));
        }
        if let Some(v) = self.leaf_value.iter().find(|v| !v.is_finite()) {
            return bad(format!("non-finite leaf value {v}"));
        }
        let n = self.nodes.len();
        for (j, node) in self.nodes.iter().enumerate() {
            if node.feature == LEAF {
                if node.a as usize >= self.n_leaves || node.b as usize >= self.n_classes {
                    return bad(format!(
                        "leaf node {j}: leaf {} of {}, class {} of {}",
                        node.a, self.n_leaves, node.b, self.n_classes
                    ));
                }
            } else {
                let (a, b) = (node.a as usize, node.b as usize);
                if node.feature as usize >= self.n_features
                    || node.threshold.is_nan()
                    || a <= j
                    || b <= j
                    || a >= n
                    || b >= n
                {
                    return bad(format!(
                        "node {j}: feature {} of {}, threshold {}, children {a}, {b} of {n} \
                         (children must come after their parent)",
                        node.feature, self.n_features, node.threshold
                    ));
                }
            }
        }
        Ok(())
    }

    /// The root split `(feature, threshold)`, `None` for a single leaf.
    #[must_use]
    pub fn root_split(&self) -> Option<(usize, f64)> {
        let root = &self.nodes[0];
        (root.feature != LEAF).then_some((root.feature as usize, root.threshold))
    }
}

/// Calls `vote` with the leaf majority class of `x` in every tree, walking
/// up to 8 trees in lockstep: one level of each tree per round, so that the
/// node loads of different trees (mostly cache misses in a large forest)
/// overlap instead of waiting on each other. The classes are the same as
/// [`DecisionTree::leaf_class`] tree by tree; only the order of the calls
/// may differ.
pub(crate) fn leaf_classes_interleaved(
    trees: &[DecisionTree],
    x: &[f64],
    mut vote: impl FnMut(usize),
) {
    const W: usize = 8;
    for group in trees.chunks(W) {
        let mut node = [0u32; W];
        let mut active: u32 = (1u32 << group.len()) - 1;
        while active != 0 {
            for (t, tree) in group.iter().enumerate() {
                if active & (1 << t) == 0 {
                    continue;
                }
                let n = &tree.nodes[node[t] as usize];
                if n.feature == LEAF {
                    vote(n.b as usize);
                    active &= !(1 << t);
                } else {
                    node[t] = if x[n.feature as usize] <= n.threshold {
                        n.a
                    } else {
                        n.b
                    };
                }
            }
        }
    }
}

impl Classifier for DecisionTree {
    fn n_classes(&self) -> usize {
        self.n_classes
    }

    fn n_features(&self) -> usize {
        self.n_features
    }

    fn scores(&self, x: &[f64], out: &mut [f64]) {
        out.copy_from_slice(self.leaf_distribution(x));
    }
}

/// The state of growing one tree.
struct Grower<'a> {
    p: &'a TreeParams,
    y: &'a [usize],
    weights: &'a [f64],
    d: usize,
    /// Samples of weight > 0.
    m: usize,
    /// Per feature, the active samples in sorted order, `d x m`; each node
    /// owns the same range `[start, end)` of every feature's segment.
    order: Vec<u32>,
    /// Values matching `order`.
    vals: Vec<f64>,
    /// Side of each sample in the split being applied (indexed by sample).
    goes_left: Vec<bool>,
    tmp_order: Vec<u32>,
    tmp_vals: Vec<f64>,
    features: Vec<usize>,
    left_w: Vec<f64>,
    node_w: Vec<f64>,
    out: DecisionTree,
}

/// A split found for a node.
struct Split {
    feature: usize,
    /// Last position (within the node's range) that goes left.
    pos: usize,
    threshold: f64,
}

impl<'a> Grower<'a> {
    fn new(p: &'a TreeParams, data: &'a TrainSet, sorted: &Presorted, weights: &'a [f64]) -> Self {
        let n = data.len();
        let d = data.n_features;
        let m = weights.iter().filter(|&&w| w > 0.0).count();
        let mut order = Vec::with_capacity(d * m);
        let mut vals = Vec::with_capacity(d * m);
        for f in 0..d {
            for (&i, &v) in sorted.order(f).iter().zip(sorted.values(f)) {
                if weights[i as usize] > 0.0 {
                    order.push(i);
                    vals.push(v);
                }
            }
        }
        let k = data.n_classes;
        Grower {
            p,
            y: &data.y,
            weights,
            d,
            m,
            order,
            vals,
            goes_left: vec![false; n],
            tmp_order: vec![0; m],
            tmp_vals: vec![0.0; m],
            features: (0..d).collect(),
            left_w: vec![0.0; k],
            node_w: vec![0.0; k],
            out: DecisionTree {
                n_classes: k,
                n_features: d,
                nodes: Vec::new(),
                leaf_value: Vec::new(),
                n_leaves: 0,
                depth: 0,
            },
        }
    }

    fn grow(mut self, rng: &mut ChaCha8Rng) -> DecisionTree {
        let mtry = self.p.max_features.resolve(self.d);
        self.push_node();
        // (node, start, end, depth)
        let mut stack = vec![(0usize, 0usize, self.m, 0usize)];
        while let Some((node, start, end, depth)) = stack.pop() {
            self.out.depth = self.out.depth.max(depth);
            self.node_weights(start, end);
            let n_node = end - start;
            let n_nonzero = self.node_w.iter().filter(|&&w| w > 0.0).count();
            let can_split = n_node >= self.p.min_samples_split
                && n_node >= 2 * self.p.min_samples_leaf
                && n_nonzero > 1
                && self.p.max_depth.is_none_or(|md| depth < md);
            let split = if can_split {
                self.best_split(start, end, mtry, rng)
            } else {
                None
            };
            match split {
                None => self.make_leaf(node),
                Some(s) => {
                    let mid = self.partition(start, end, &s);
                    let l = self.push_node();
                    let r = self.push_node();
                    self.out.nodes[node] = Node {
                        threshold: s.threshold,
                        feature: s.feature as u32,
                        a: l as u32,
                        b: r as u32,
                    };
                    stack.push((r, mid, end, depth + 1));
                    stack.push((l, start, mid, depth + 1));
                }
            }
        }
        self.out
    }

    fn push_node(&mut self) -> usize {
        self.out.nodes.push(Node {
            threshold: 0.0,
            feature: LEAF,
            a: 0,
            b: 0,
        });
        self.out.nodes.len() - 1
    }

    /// Class weights of the node into `node_w`.
    fn node_weights(&mut self, start: usize, end: usize) {
        self.node_w.fill(0.0);
        for &i in &self.order[start..end] {
            let i = i as usize;
            self.node_w[self.y[i]] += self.weights[i];
        }
    }

    fn make_leaf(&mut self, node: usize) {
        let leaf = self.out.n_leaves;
        let total: f64 = self.node_w.iter().sum();
        let mut best = 0;
        for (c, &w) in self.node_w.iter().enumerate() {
            if w > self.node_w[best] {
                best = c;
            }
            self.out.leaf_value.push(w / total);
        }
        self.out.n_leaves += 1;
        self.out.nodes[node] = Node {
            threshold: 0.0,
            feature: LEAF,
            a: leaf as u32,
            b: best as u32,
        };
    }

    /// Best Gini split of the node over a random subset of `mtry`
    /// non-constant features (all of them when `mtry == d`).
    fn best_split(
        &mut self,
        start: usize,
        end: usize,
        mtry: usize,
        rng: &mut ChaCha8Rng,
    ) -> Option<Split> {
        let min_leaf = self.p.min_samples_leaf;
        let total: f64 = self.node_w.iter().sum();
        let mut best: Option<Split> = None;
        let mut best_score = f64::NEG_INFINITY;
        let mut examined = 0;
        for j in 0..self.d {
            if examined == mtry {
                break;
            }
            // Partial Fisher-Yates: features[j] is a fresh uniform draw.
            if mtry < self.d {
                let r = rng.random_range(j..self.d);
                self.features.swap(j, r);
            }
            let f = self.features[j];
            let seg = f * self.m;
            let vals = &self.vals[seg + start..seg + end];
            if vals[0] == vals[vals.len() - 1] {
                continue; // constant in this node: does not count
            }
            examined += 1;
            let order = &self.order[seg + start..seg + end];
            self.left_w.fill(0.0);
            let mut wl = 0.0;
            let n_node = end - start;
            for pos in 0..n_node - 1 {
                let i = order[pos] as usize;
                let w = self.weights[i];
                self.left_w[self.y[i]] += w;
                wl += w;
                let nl = pos + 1;
                if nl < min_leaf {
                    continue;
                }
                if n_node - nl < min_leaf {
                    break;
                }
                if vals[pos] < vals[pos + 1] {
                    let wr = total - wl;
                    let (mut sl, mut sr) = (0.0, 0.0);
                    for (&l, &t) in self.left_w.iter().zip(&self.node_w) {
                        let r = t - l;
                        sl += l * l;
                        sr += r * r;
                    }
                    // Σ L²/W_L + Σ R²/W_R: larger means lower weighted Gini.
                    let score =
                        if wl > 0.0 { sl / wl } else { 0.0 } + if wr > 0.0 { sr / wr } else { 0.0 };
                    if score > best_score {
                        best_score = score;
                        best = Some(Split {
                            feature: f,
                            pos: start + pos,
                            threshold: split_threshold(vals[pos], vals[pos + 1]),
                        });
                    }
                }
            }
        }
        best
    }

    /// Stably partitions every feature's segment of the node; returns the
    /// start of the right child.
    fn partition(&mut self, start: usize, end: usize, s: &Split) -> usize {
        let seg = s.feature * self.m;
        for pos in start..end {
            let i = self.order[seg + pos] as usize;
            self.goes_left[i] = pos <= s.pos;
        }
        let mid = s.pos + 1;
        for f in 0..self.d {
            let seg = f * self.m;
            if f == s.feature {
                continue; // already split at `mid`
            }
            let mut w = seg + start;
            let mut r = 0;
            for pos in seg + start..seg + end {
                let i = self.order[pos];
                let v = self.vals[pos];
                if self.goes_left[i as usize] {
                    self.order[w] = i;
                    self.vals[w] = v;
                    w += 1;
                } else {
                    self.tmp_order[r] = i;
                    self.tmp_vals[r] = v;
                    r += 1;
                }
            }
            debug_assert_eq!(w, seg + mid);
            self.order[w..w + r].copy_from_slice(&self.tmp_order[..r]);
            self.vals[w..w + r].copy_from_slice(&self.tmp_vals[..r]);
        }
        mid
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    fn set(x: Vec<f64>, d: usize, y: Vec<usize>, k: usize) -> TrainSet {
        let n = y.len();
        TrainSet::new(x, d, y, k, vec![0; n]).unwrap()
    }

    fn rng() -> ChaCha8Rng {
        ChaCha8Rng::seed_from_u64(3)
    }

    #[test]
    fn presorted_orders_each_column() {
        let data = set(vec![3.0, 0.0, 1.0, 2.0, 2.0, 1.0], 2, vec![0, 1, 0], 2);
        let s = Presorted::new(&data);
        assert_eq!(s.order(0), &[1, 2, 0]);
        assert_eq!(s.values(0), &[1.0, 2.0, 3.0]);
        assert_eq!(s.order(1), &[0, 2, 1]);
        assert_eq!(s.values(1), &[0.0, 1.0, 2.0]);
    }

    #[test]
    fn weights_move_the_best_stump_split() {
        // Unweighted the best Gini split is 1.5 (pure left {0, 0});
        // a heavy class-0 sample at x = 4 moves it to 3.5.
        let data = set(vec![0.0, 1.0, 2.0, 3.0, 4.0], 1, vec![0, 0, 1, 1, 0], 2);
        let sorted = Presorted::new(&data);
        let p = TreeParams::stump().check().unwrap();
        let plain = p
            .fit_weighted(&data, &sorted, &[1.0; 5], &mut rng())
            .unwrap();
        assert_eq!(plain.root_split(), Some((0, 1.5)));
        let heavy = p
            .fit_weighted(&data, &sorted, &[1.0, 1.0, 1.0, 1.0, 10.0], &mut rng())
            .unwrap();
        assert_eq!(heavy.root_split(), Some((0, 3.5)));
        assert_eq!(heavy.n_leaves(), 2);
        // Left leaf {0, 0, 1, 1}, right leaf {0 (w = 10)}.
        assert_eq!(heavy.leaf_distribution(&[0.0]), &[0.5, 0.5]);
        assert_eq!(heavy.leaf_distribution(&[4.0]), &[1.0, 0.0]);
    }

    #[test]
    fn weights_summing_to_one_still_split() {
        // linfa-trees' min_weight_leaf = 1 would refuse this split.
        let data = set(vec![0.0, 1.0, 2.0, 3.0], 1, vec![0, 0, 1, 1], 2);
        let sorted = Presorted::new(&data);
        let t = TreeParams::stump()
            .check()
            .unwrap()
            .fit_weighted(&data, &sorted, &[0.25; 4], &mut rng())
            .unwrap();
        assert_eq!(t.root_split(), Some((0, 1.5)));
    }

    #[test]
    fn full_tree_fits_distinct_points_exactly() {
        // XOR on a 4 x 4 grid needs depth 2 (the root split has zero gain).
        let mut x = Vec::new();
        let mut y = Vec::new();
        for a in 0..4 {
            for b in 0..4 {
                x.extend([f64::from(a), f64::from(b)]);
                y.push(usize::from((a < 2) != (b < 2)));
            }
        }
        let data = set(x, 2, y, 2);
        let t = TreeParams::default()
            .check()
            .unwrap()
            .fit(&data, &mut rng())
            .unwrap();
        for i in 0..data.len() {
            assert_eq!(t.leaf_class(data.row(i)), data.y[i]);
        }
        // Every root split ties at zero gain; it must still be taken.
        assert!(t.depth() >= 2 && t.n_leaves() >= 4);
    }

    #[test]
    fn depth_and_leaf_size_limits_hold() {
        let x: Vec<f64> = (0..40)
            .map(|i| f64::from(i % 7) + f64::from(i) * 0.01)
            .collect();
        let y: Vec<usize> = (0..40).map(|i| (i * 7 % 3) as usize).collect();
        let data = set(x, 1, y, 3);
        let t = TreeParams::default()
            .max_depth(Some(3))
            .check()
            .unwrap()
            .fit(&data, &mut rng())
            .unwrap();
        assert!(t.depth() <= 3 && t.n_leaves() <= 8);
        let t = TreeParams::default()
            .min_samples_leaf(6)
            .check()
            .unwrap()
            .fit(&data, &mut rng())
            .unwrap();
        let mut counts = vec![0; t.n_leaves()];
        for i in 0..data.len() {
            counts[t.leaf_index(data.row(i))] += 1;
        }
        assert!(counts.iter().all(|&c| c >= 6), "{counts:?}");
    }

    #[test]
    fn bad_params_and_weights_are_errors() {
        assert!(TreeParams::default().min_samples_leaf(0).check().is_err());
        assert!(TreeParams::default().min_samples_split(1).check().is_err());
        assert!(TreeParams::default()
            .max_features(MaxFeatures::Fraction(0.0))
            .check()
            .is_err());
        assert!(TreeParams::default()
            .max_features(MaxFeatures::Count(0))
            .check()
            .is_err());
        let data = set(vec![0.0, 1.0], 1, vec![0, 1], 2);
        let sorted = Presorted::new(&data);
        let p = TreeParams::default().check().unwrap();
        assert!(p
            .fit_weighted(&data, &sorted, &[0.0, 0.0], &mut rng())
            .is_err());
        assert!(p
            .fit_weighted(&data, &sorted, &[1.0, -1.0], &mut rng())
            .is_err());
        assert!(p.fit_weighted(&data, &sorted, &[1.0], &mut rng()).is_err());
    }

    use proptest::prelude::*;

    /// Rows of `d` small-integer features (many ties) with labels in 0..3.
    fn rows(d: usize) -> impl Strategy<Value = Vec<(Vec<i8>, usize)>> {
        proptest::collection::vec((proptest::collection::vec(-3i8..4, d), 0usize..3), 2..60)
    }

    fn to_set(rows: &[(Vec<i8>, usize)], d: usize) -> TrainSet {
        let x = rows
            .iter()
            .flat_map(|r| r.0.iter().map(|&v| f64::from(v)))
            .collect();
        let y = rows.iter().map(|r| r.1).collect();
        set(x, d, y, 3)
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]

        #[test]
        fn zero_weights_equal_fitting_the_subset(
            rows in rows(3),
            keep in proptest::collection::vec(any::<bool>(), 60),
            mtry in 1usize..4,
            seed in any::<u64>(),
        ) {
            let keep = &keep[..rows.len()];
            prop_assume!(keep.iter().any(|&k| k));
            let data = to_set(&rows, 3);
            let idx: Vec<usize> = (0..rows.len()).filter(|&i| keep[i]).collect();
            let sub = data.subset(&idx);
            let p = TreeParams::default().max_features(MaxFeatures::Count(mtry)).check().unwrap();
            let w: Vec<f64> = keep.iter().map(|&k| if k { 1.0 } else { 0.0 }).collect();
            let a = p
                .fit_weighted(&data, &Presorted::new(&data), &w, &mut ChaCha8Rng::seed_from_u64(seed))
                .unwrap();
            let b = p.fit(&sub, &mut ChaCha8Rng::seed_from_u64(seed)).unwrap();
            prop_assert_eq!(a, b);
        }

        #[test]
        fn full_tree_separates_distinct_rows(rows in rows(2), seed in any::<u64>()) {
            // Keep the first label of each distinct row.
            let mut seen = std::collections::HashSet::new();
            let rows: Vec<_> = rows.into_iter().filter(|r| seen.insert(r.0.clone())).collect();
            let data = to_set(&rows, 2);
            let t = TreeParams::default()
                .max_features(MaxFeatures::Count(1))
                .check()
                .unwrap()
                .fit(&data, &mut ChaCha8Rng::seed_from_u64(seed))
                .unwrap();
            for i in 0..data.len() {
                prop_assert_eq!(t.leaf_class(data.row(i)), data.y[i]);
                let s: f64 = t.leaf_distribution(data.row(i)).iter().sum();
                prop_assert!((s - 1.0).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn validate_rejects_a_cyclic_tree() {
        let data = set(vec![0.0, 1.0, 2.0, 3.0], 1, vec![0, 0, 1, 1], 2);
        let t = TreeParams::default()
            .check()
            .unwrap()
            .fit(&data, &mut rng())
            .unwrap();
        t.validate().unwrap();
        let json = serde_json::to_string(&t).unwrap();
        let cyclic = json.replacen("\"a\":1,", "\"a\":0,", 1);
        assert_ne!(cyclic, json);
        let cyclic: DecisionTree = serde_json::from_str(&cyclic).unwrap();
        let err = cyclic.validate().unwrap_err().to_string();
        assert!(err.contains("node 0"), "{err}");
    }

    #[test]
    fn max_features_resolves() {
        assert_eq!(MaxFeatures::Sqrt.resolve(10), 3);
        assert_eq!(MaxFeatures::Sqrt.resolve(1), 1);
        assert_eq!(MaxFeatures::Log2.resolve(2), 1);
        assert_eq!(MaxFeatures::Count(50).resolve(4), 4);
        assert_eq!(MaxFeatures::Fraction(0.5).resolve(9), 5);
        assert_eq!(MaxFeatures::All.resolve(7), 7);
    }
}
