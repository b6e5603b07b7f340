//! `comanip._core`: the Rust half of the `comanip` Python package.
//!
//! A thin binding layer over the library crates (`scenarios`, `sim`,
//! `recording`, `recognizer`, `robot`); the Python API lives in
//! `python/comanip/`. One module per concept:
//!
//! * [`data`]: studies, `simulate` (a dataset, as `comanip simulate`),
//!   `simulate_trial` (one trial's columns as numpy arrays), the manifest
//!   reader and `train_model` (as `comanip train`);
//! * [`online`]: the streaming recognizer (`comanip stream`'s code);
//! * [`env`]: the robot-partner environment core behind the Gymnasium env,
//!   and the Rust-only step loop of the benchmark.
//!
//! Errors: every Rust error becomes a `comanip.ComanipError` (a
//! `ValueError`) with the Rust message and its causes, `: `-joined, as the
//! `comanip` binary prints them. Calls into the library run under
//! [`guard`], so a panic in Rust code is a `ComanipError` too, never a
//! `PanicException` crossing into Python.

use std::panic::{catch_unwind, AssertUnwindSafe};

use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

mod data;
mod env;
mod online;

create_exception!(
    comanip,
    ComanipError,
    PyValueError,
    "An error of the comanip library (bad study, dataset, model, parameter or a failed simulation); the message is the Rust one, with file, field and line."
);

/// `e` and its causes, `: `-joined (anyhow's `{:#}`).
pub(crate) fn chain(e: &dyn std::error::Error) -> String {
    let mut s = e.to_string();
    let mut src = e.source();
    while let Some(c) = src {
        let t = c.to_string();
        if !s.contains(&t) {
            s.push_str(": ");
            s.push_str(&t);
        }
        src = c.source();
    }
    s
}

/// A `ComanipError` with `message`.
pub(crate) fn err(message: impl Into<String>) -> PyErr {
    ComanipError::new_err(message.into())
}

/// A `ComanipError` of a Rust error (with its causes).
pub(crate) fn rust_err(e: &dyn std::error::Error) -> PyErr {
    err(chain(e))
}

/// Runs `f`, turning a panic into a `ComanipError` (an internal error: the
/// library validates its input, so a panic is a bug to report).
pub(crate) fn guard<T>(what: &str, f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(r) => r,
        Err(p) => {
            let msg = p
                .downcast_ref::<&str>()
                .map(|s| (*s).to_string())
                .or_else(|| p.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "a non-string panic payload".into());
            Err(err(format!(
                "{what}: internal error (a Rust panic, please report it): {msg}"
            )))
        }
    }
}

/// The extension module.
#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("ComanipError", m.py().get_type::<ComanipError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    data::register(m)?;
    online::register(m)?;
    env::register(m)?;
    Ok(())
}
