//! The error type of the sim crate.
//!
//! Convention (one per variant, as in the scenarios crate): a variant that
//! wraps another error prints it in its own text and returns nothing from
//! `source()`, so a chain printer (`anyhow`'s `{:#}`) shows every cause once.
//! Every variant here prints its cause: the scenarios crate embeds this
//! error's text in its own one-line messages.

/// Errors of a simulated trial.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Error {
    /// A field of the [`crate::TrialSpec`] is out of range.
    #[error("trial spec: `{field}`: {message}")]
    InvalidSpec {
        /// The field, dotted path (e.g. `rig.physics_dt`, `partners[1].goal`).
        field: String,
        /// What is wrong and what was expected.
        message: String,
    },
    /// A partner could not be built from its traits. The agents' error is
    /// printed here and not returned by `source()` (printed once).
    #[error("trial `{trial}`: partner {partner}: {error}")]
    Partner {
        /// The trial id.
        trial: String,
        /// The partner, 1-based.
        partner: usize,
        /// The underlying error (in the text, not in `source()`).
        error: agents::Error,
    },
    /// The simulated state became non-finite or exploded.
    #[error("trial `{trial}`: the simulation became unstable at t = {time:.3} s: {what}")]
    Unstable {
        /// The trial id.
        trial: String,
        /// Simulated time, s.
        time: f64,
        /// What was detected.
        what: String,
    },
    /// A handle's driver (a robot controller, an external policy) failed.
    #[error("trial `{trial}`: {driver} at handle {partner} failed at t = {time:.3} s: {message}")]
    Driver {
        /// The trial id.
        trial: String,
        /// The handle (partner), 1-based.
        partner: usize,
        /// The driver's name ([`crate::HandDriver::name`]).
        driver: String,
        /// Simulated time, s.
        time: f64,
        /// What the driver reported.
        message: String,
    },
}
