//! Recordings of dyadic co-manipulation: the one meeting point of the
//! simulator and the recognizer. Plain types only: reading and writing them
//! (the dataset directory, CSV import, atomic writes) is the `dataset`
//! crate's, so that the crates that only build or read recordings in memory
//! (`agents`, `sim`) compile no Parquet, Arrow, CSV or TOML code.
//!
//! A [`Recording`] holds what a real rig logs for one trial (interaction) at a
//! fixed sample rate: the force each partner applies at its handle, the
//! handle's position and velocity as motion capture gives them, and (when
//! present) the tray's pose and IMU. Everything is in SI units in the world
//! frame, z up. The simulator writes recordings; the recognizer reads them; a
//! real study is imported into the same types (`dataset::import`).
//!
//! Ground truth ([`GroundTruth`]) travels *beside* a recording, never inside
//! it: only the simulator can produce it, and the recognizer reads it only to
//! score (or when asked to label from it).
//!
//! [`filter`] is the motion-capture velocity filter (and the resampling
//! filters) that the simulator's rig and the import share: pure functions on
//! `f64` series.
#![warn(missing_docs)]

mod label;
mod meta;
mod recording;
mod truth;

pub mod filter;

pub use label::Label;
pub use meta::{DatasetManifest, GoalConfig, Importance, Outcome, TrialMeta, FORMAT_VERSION};
pub use recording::{Goal, HandleSignals, Recording, TraySignals};
pub use truth::{GroundTruth, Phase};
