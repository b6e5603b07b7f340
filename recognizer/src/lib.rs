//! The ICMI'23 intent recognizer ("Recognizing Intent in Collaborative
//! Manipulation", sections 2.2, 3 and 4) on [`recording::Recording`]s,
//! offline (training, evaluation) and online (one sample at a time).
//!
//! ```text
//! Trial (Recording + TrialMeta [+ GroundTruth])
//!   ─► power        P_k, P_k^i                                (Eq. 1, 2)
//!   ─► action_phase first push-pull exchange per partner      (Alg. 1)
//!      rounds       every later round out of a stall (not in the paper)
//!   ─► annotate     idle / goal, re-annotation, opposing, weak (3.1.2)
//!   ─► sampling     uniform + half-normal window positions     (3.1.4)
//!   ─► features     sets 1/2/3, d0+d1, min/max/mean/std        (Table 1)
//!   ─► reduce       standardise, PCA | LDA (nalgebra)       (4)
//!   ─► classifiers  AdaBoost.M2 | SVM | forest | MLP           (3.2)
//!   ─► vote         majority over 25 predictions               (3.3)
//!   ─► eval         confusion, P/R/F1, transitions, delay      (3.3)
//!   strength        hard / soft / follower from the action phase (not in the paper)
//! OnlineRecognizer: the same sliding-window code (window::WindowStream), no allocation
//! ```
//!
//! The crate never depends on the simulator: ground truth is read only to
//! score or when asked to label from it ([`annotate::LabelSource::Truth`]).
#![warn(missing_docs)]

pub mod action_phase;
pub mod annotate;
mod error;
pub mod eval;
pub mod features;
pub mod model_file;
pub mod online;
pub mod pipeline;
pub mod power;
pub mod predictions;
pub mod reduce;
pub mod rounds;
pub mod sampling;
pub mod strength;
mod trial;
pub mod vote;
pub mod window;

/// The classifiers crate, re-exported so that front ends need one dependency.
pub use classifiers;
pub use error::{Error, Result};
pub use eval::Metrics;
pub use features::{FeatureParams, FeatureSet};
pub use model_file::ModelFile;
pub use online::OnlineRecognizer;
pub use pipeline::{Pipeline, PipelineParams};
pub use trial::{derive_seed, load_dataset, Purpose, Trial};
