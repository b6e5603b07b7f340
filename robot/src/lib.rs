//! A robot partner for the co-manipulation rig, its controllers, and the
//! closed loop: the study's virtual people each paired with the robot.
//!
//! * [`Robot`] ([`arm`]): an admittance-controlled arm on a mobile base at
//!   one handle, a [`sim::HandDriver`]; force, speed and torque limits, a
//!   200 Hz or 1 kHz outer loop, a sensing delay, F/T noise; it estimates
//!   the partner's force from its own wrist sensor and the tray's dynamics.
//! * [`Controller`] ([`controller`]): what decides the lead; built in:
//!   `follower` (pure admittance), `leader` (to a fixed goal: the person's,
//!   a wrong one, its own or a given one), `recognizer` (the online
//!   recognizer on the robot's own signals). Your own controller implements
//!   the trait and runs through [`closed_loop::run_with_controller`].
//! * [`closed_loop`]: one trial (person at handle 1, robot at handle 2) and
//!   its measures; [`run`]: the whole study with every controller and the
//!   human-human dyads, datasets and report; [`report`]: the tables and the
//!   issue's targets.
//!
//! Written here by hand: no crate models a pHRI admittance controller on a
//! simulated co-manipulation rig; the arithmetic is a few lines of nalgebra.
//! The recognizer crate does not depend on this one (it reads recordings);
//! this crate depends on both the simulator and the recognizer.
#![warn(missing_docs)]

pub mod arm;
pub mod closed_loop;
pub mod controller;
pub mod model;
mod params;
pub mod report;
pub mod run;

pub use arm::{ControllerLog, Robot};
pub use closed_loop::{run_robot_trial, ControllerSpec};
pub use controller::{Command, Controller, Observation};
pub use params::RobotParams;
pub use report::Report;

use std::path::PathBuf;

/// Errors of the robot crate.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A parameter (robot, controller, model) is invalid.
    #[error("`{field}`: {message}")]
    Param {
        /// The parameter, dotted path.
        field: String,
        /// What is wrong and what was expected.
        message: String,
    },
    /// The simulation failed (including a controller that failed).
    #[error(transparent)]
    Sim(#[from] sim::Error),
    /// Writing the dataset failed.
    #[error(transparent)]
    Recording(#[from] dataset::Error),
    /// A file could not be written.
    #[error("{}: {message}", path.display())]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// What failed.
        message: String,
    },
}
