//! Recordings of dyadic co-manipulation: the one meeting point of the
//! simulator and the recognizer.
//!
//! A [`Recording`] holds what a real rig logs for one trial (interaction) at a
//! fixed sample rate: the force each partner applies at its handle, the
//! handle's position and velocity as motion capture gives them, and (when
//! present) the tray's pose and IMU. Everything is in SI units in the world
//! frame, z up. The simulator writes recordings; the recognizer reads them; a
//! real study is imported into the same types (see `import`).
//!
//! Ground truth ([`GroundTruth`]) travels *beside* a recording, never inside
//! it: only the simulator can produce it, and the recognizer reads it only to
//! score (or when asked to label from it).
//!
//! Data flow:
//! ```text
//! simulator ──► (Recording, GroundTruth, TrialMeta) ──► dataset::DatasetWriter ──► DIR/
//! real CSV + mapping.toml ──► import ──► (Recording, TrialMeta) ──► DatasetWriter ──► DIR/
//! DIR/ ──► dataset::Dataset::open ──► Recording (+ Option<GroundTruth>) ──► recognizer
//! ```
//!
//! The on-disk format is documented in `docs/dataset-format.md`.
#![warn(missing_docs)]

mod error;
mod label;
mod meta;
mod recording;
mod truth;

pub mod atomic;
pub mod dataset;
pub mod filter;
pub mod import;

pub use error::{Error, Result};
pub use label::Label;
pub use meta::{DatasetManifest, GoalConfig, Importance, Outcome, TrialMeta, FORMAT_VERSION};
pub use recording::{Goal, HandleSignals, Recording, TraySignals};
pub use truth::{GroundTruth, Phase};
