//! Random forest (paper section 3.2.2; Breiman, "Random forests", Machine
//! Learning 2001): each tree is a CART tree ([`crate::tree`]) grown on a
//! bootstrap sample of the training set, choosing every split among a fresh
//! random subset of the features (`√d` by default); the forest predicts by
//! majority vote of the trees, and its [`Classifier::scores`] are the vote
//! fractions.
//!
//! Fitting sorts the feature columns once and shares them between the trees;
//! a bootstrap sample is a vector of integer sample weights (draw counts), so
//! no data is copied. Trees are grown in parallel with rayon, each from its
//! own `ChaCha8Rng` seeded by a seed drawn (in tree order) from the caller's
//! RNG, so the forest is the same for any number of threads. The out-of-bag
//! error (each sample voted on by the trees whose bootstrap left it out) is
//! kept on the fitted model.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::tree::{DecisionTree, MaxFeatures, Presorted, TreeParams, TreeValidParams};
use crate::{argmax, Classifier, Error, Result, TrainSet};

/// Hyper-parameters of the random forest (paper section 3.2.2).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ForestParams {
    /// Number of trees.
    pub n_trees: usize,
    /// Maximum depth of each tree; `None` grows them fully.
    pub max_depth: Option<usize>,
    /// A node with fewer samples is not split.
    pub min_samples_split: usize,
    /// Each child of a split keeps at least this many samples.
    pub min_samples_leaf: usize,
    /// Features considered at each split.
    pub max_features: MaxFeatures,
    /// Grow each tree on a bootstrap sample (`false`: on all samples, and no
    /// out-of-bag error).
    pub bootstrap: bool,
}

impl Default for ForestParams {
    /// 100 fully grown trees, `√d` features per split, bootstrap (Breiman
    /// 2001; scikit-learn's defaults).
    fn default() -> Self {
        ForestParams {
            n_trees: 100,
            max_depth: None,
            min_samples_split: 2,
            min_samples_leaf: 1,
            max_features: MaxFeatures::Sqrt,
            bootstrap: true,
        }
    }
}

/// The forest's own settings have setters; the four of its trees
/// (`max_depth`, `min_samples_split`, `min_samples_leaf`, `max_features`)
/// are [`TreeParams`]'s, set as fields (`ForestParams { max_depth: Some(8),
/// ..Default::default() }`): their setters live once, on [`TreeParams`], and
/// [`ForestParams::tree`] hands them on.
impl ForestParams {
    /// Sets the number of trees.
    #[must_use]
    pub fn n_trees(mut self, n: usize) -> Self {
        self.n_trees = n;
        self
    }

    /// Turns bootstrap sampling on or off.
    #[must_use]
    pub fn bootstrap(mut self, b: bool) -> Self {
        self.bootstrap = b;
        self
    }

    /// The parameters each tree is grown with.
    #[must_use]
    pub fn tree(&self) -> TreeParams {
        TreeParams {
            max_depth: self.max_depth,
            min_samples_split: self.min_samples_split,
            min_samples_leaf: self.min_samples_leaf,
            max_features: self.max_features,
        }
    }

    /// Validates the parameters.
    pub fn check(&self) -> Result<ForestValidParams> {
        if self.n_trees == 0 {
            return Err(Error::InvalidParam {
                name: "n_trees",
                message: "must be at least 1".into(),
            });
        }
        let tree = self.tree().check()?;
        Ok(ForestValidParams {
            params: self.clone(),
            tree,
        })
    }
}

/// Checked [`ForestParams`], ready to fit.
#[derive(Debug, Clone, PartialEq)]
pub struct ForestValidParams {
    params: ForestParams,
    tree: TreeValidParams,
}

impl ForestValidParams {
    /// The checked parameters.
    #[must_use]
    pub fn params(&self) -> &ForestParams {
        &self.params
    }

    /// Fits the forest; draws one seed per tree from `rng`.
    pub fn fit(&self, data: &TrainSet, rng: &mut ChaCha8Rng) -> Result<ForestModel> {
        data.validate()?;
        let k = data.n_classes;
        if !(2..=64).contains(&k) {
            return Err(Error::InvalidData(format!(
                "a forest needs 2..=64 classes, got {k}"
            )));
        }
        let n = data.len();
        let sorted = Presorted::new(data);
        let seeds: Vec<u64> = (0..self.params.n_trees).map(|_| rng.random()).collect();
        let bootstrap = self.params.bootstrap;
        let grown: Vec<Result<(DecisionTree, Vec<u32>)>> = seeds
            .par_iter()
            .map(|&seed| {
                let mut trng = ChaCha8Rng::seed_from_u64(seed);
                let mut weights = vec![0.0; n];
                if bootstrap {
                    for _ in 0..n {
                        weights[trng.random_range(0..n)] += 1.0;
                    }
                } else {
                    weights.fill(1.0);
                }
                let tree = self.tree.fit_weighted(data, &sorted, &weights, &mut trng)?;
                // Out-of-bag votes: the class for samples left out, else u32::MAX.
                let oob = (0..n)
                    .map(|i| {
                        if weights[i] == 0.0 {
                            tree.leaf_class(data.row(i)) as u32
                        } else {
                            u32::MAX
                        }
                    })
                    .collect();
                Ok((tree, oob))
            })
            .collect();

        let mut trees = Vec::with_capacity(grown.len());
        let mut votes = vec![0u32; n * k];
        for g in grown {
            let (tree, oob) = g?;
            for (i, &c) in oob.iter().enumerate() {
                if c != u32::MAX {
                    votes[i * k + c as usize] += 1;
                }
            }
            trees.push(tree);
        }
        let mut n_oob = 0usize;
        let mut wrong = 0usize;
        let mut buf = vec![0.0; k];
        for i in 0..n {
            let v = &votes[i * k..(i + 1) * k];
            if v.iter().any(|&c| c > 0) {
                n_oob += 1;
                for (b, &c) in buf.iter_mut().zip(v) {
                    *b = f64::from(c);
                }
                if argmax(&buf) != data.y[i] {
                    wrong += 1;
                }
            }
        }
        let oob_error = (n_oob > 0).then(|| wrong as f64 / n_oob as f64);
        Ok(ForestModel {
            n_classes: k,
            n_features: data.n_features,
            trees,
            oob_error,
            oob_coverage: n_oob as f64 / n as f64,
        })
    }
}

/// Fitted random forest.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ForestModel {
    n_classes: usize,
    n_features: usize,
    trees: Vec<DecisionTree>,
    oob_error: Option<f64>,
    oob_coverage: f64,
}

impl ForestModel {
    /// The trees, in growing order.
    #[must_use]
    pub fn trees(&self) -> &[DecisionTree] {
        &self.trees
    }

    /// Out-of-bag error: the fraction of samples (among those left out by
    /// at least one bootstrap) whose majority out-of-bag vote is wrong.
    /// `None` without bootstrap.
    #[must_use]
    pub fn oob_error(&self) -> Option<f64> {
        self.oob_error
    }

    /// Checks the consistency of a model read from a file (every tree valid
    /// and of the forest's shape).
    pub fn validate(&self) -> Result<()> {
        if self.trees.is_empty() || !(2..=64).contains(&self.n_classes) {
            return Err(Error::InvalidData(format!(
                "forest: {} trees, {} classes (expected >= 1 tree, 2..=64 classes)",
                self.trees.len(),
                self.n_classes
            )));
        }
        for (t, tree) in self.trees.iter().enumerate() {
            tree.validate()
                .map_err(|e| Error::InvalidData(format!("forest tree {t}: {e}")))?;
            if tree.n_classes() != self.n_classes || tree.n_features() != self.n_features {
                return Err(Error::InvalidData(format!(
                    "forest tree {t}: {} classes x {} features, forest has {} x {}",
                    tree.n_classes(),
                    tree.n_features(),
                    self.n_classes,
                    self.n_features
                )));
            }
        }
        Ok(())
    }

    /// Fraction of training samples that at least one tree left out.
    #[must_use]
    pub fn oob_coverage(&self) -> f64 {
        self.oob_coverage
    }
}

impl Classifier for ForestModel {
    fn n_classes(&self) -> usize {
        self.n_classes
    }

    fn n_features(&self) -> usize {
        self.n_features
    }

    fn scores(&self, x: &[f64], out: &mut [f64]) {
        out.fill(0.0);
        // Integer vote counts (exact in any order), then the fractions.
        crate::tree::leaf_classes_interleaved(&self.trees, x, |c| out[c] += 1.0);
        let inv = 1.0 / self.trees.len() as f64;
        for o in out.iter_mut() {
            *o *= inv;
        }
    }
}
