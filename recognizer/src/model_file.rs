//! The versioned model file: JSON with the file-format version, the comanip
//! version that wrote it, a checksum of the payload, every parameter, the
//! seed, the training goals, the fitted scaler, reducer and classifier. A
//! file of another format version or comanip version, or a damaged one, is
//! refused with a clear error. Writes go to a temporary file in the same
//! folder that is renamed into place.
//!
//! The checksum is CRC-32 (the `crc32fast` crate) of the compact JSON of
//! `model_params` followed by that of `pipeline`, as serde_json writes a
//! parsed value back: float text round-trips exactly (`float_roundtrip`),
//! so the bytes hashed on load are the bytes hashed on save. It catches a
//! changed digit that would still parse (a scaler mean edited by hand, a bit
//! flipped on disk); it is not a signature. After the checksum, the payload
//! is checked for meaning: shapes that fit together, finite numbers,
//! positive scales, valid parameters.

use std::path::Path;

use classifiers::{AnyModel, ModelParams};
use serde::{Deserialize, Serialize};

use crate::pipeline::Pipeline;
use crate::{Error, Result};

/// Version of the model file format written by this crate.
pub const MODEL_FORMAT_VERSION: u32 = 2;

/// The comanip version compiled into this build.
pub const COMANIP_VERSION: &str = env!("CARGO_PKG_VERSION");

/// The on-disk model file.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ModelFile {
    /// [`MODEL_FORMAT_VERSION`] of the writer.
    pub format_version: u32,
    /// comanip version of the writer.
    pub comanip_version: String,
    /// The classifier's hyper-parameters used in training.
    #[serde(default)]
    pub model_params: ModelParams,
    /// The trained recognizer.
    pub pipeline: Pipeline<AnyModel>,
}

/// Name of the checksum field at the top level of a model file.
const CHECKSUM_FIELD: &str = "checksum";

/// `crc32:<8 hex digits>` of the compact JSON of `model_params` and
/// `pipeline` in `v` (see the [module docs](self)).
fn payload_checksum(v: &serde_json::Value) -> serde_json::Result<String> {
    let mut h = crc32fast::Hasher::new();
    for key in ["model_params", "pipeline"] {
        let part = v.get(key).unwrap_or(&serde_json::Value::Null);
        h.update(&serde_json::to_vec(part)?);
    }
    Ok(format!("crc32:{:08x}", h.finalize()))
}

impl ModelFile {
    /// Wraps a pipeline with the current versions.
    #[must_use]
    pub fn new(pipeline: Pipeline<AnyModel>, model_params: ModelParams) -> ModelFile {
        ModelFile {
            format_version: MODEL_FORMAT_VERSION,
            comanip_version: COMANIP_VERSION.to_string(),
            model_params,
            pipeline,
        }
    }

    /// Writes the file atomically (temp file + rename).
    pub fn save(&self, path: &Path) -> Result<()> {
        let io = |error: std::io::Error| Error::Io {
            path: path.to_path_buf(),
            error,
        };
        let ser = |e: serde_json::Error| Error::ModelFile {
            path: path.to_path_buf(),
            message: format!("cannot serialise: {e}"),
        };
        let mut v = serde_json::to_value(self).map_err(ser)?;
        let sum = payload_checksum(&v).map_err(ser)?;
        v[CHECKSUM_FIELD] = sum.into();
        let json = serde_json::to_vec(&v).map_err(ser)?;
        dataset::atomic::write_atomic(path, &json).map_err(io)
    }

    /// Sets the `checksum` of a model file's JSON value to that of its
    /// payload, for tools (and tests) that edit a model file on purpose: the
    /// edited file then reaches the checks for meaning.
    pub fn seal(v: &mut serde_json::Value) -> serde_json::Result<()> {
        let sum = payload_checksum(v)?;
        if let Some(o) = v.as_object_mut() {
            o.insert(CHECKSUM_FIELD.into(), sum.into());
        }
        Ok(())
    }

    /// Reads and checks a model file.
    pub fn load(path: &Path) -> Result<ModelFile> {
        let text = std::fs::read_to_string(path).map_err(|error| Error::Io {
            path: path.to_path_buf(),
            error,
        })?;
        Self::from_json(&text, path)
    }

    /// Parses and checks a model file's text (`path` names it in errors).
    pub fn from_json(text: &str, path: &Path) -> Result<ModelFile> {
        let err = |m: String| Error::ModelFile {
            path: path.to_path_buf(),
            message: m,
        };
        let v: serde_json::Value = serde_json::from_str(text).map_err(|e| {
            err(format!(
                "not a valid model file (damaged JSON at line {}, column {}: {e})",
                e.line(),
                e.column()
            ))
        })?;
        let obj = v
            .as_object()
            .ok_or_else(|| err("not a model file: the top level is not a JSON object".into()))?;
        let fv = obj
            .get("format_version")
            .and_then(|x| x.as_u64())
            .ok_or_else(|| err("not a model file: no `format_version` field".into()))?;
        if fv != u64::from(MODEL_FORMAT_VERSION) {
            return Err(err(format!(
                "model file format version {fv}, this build reads version {MODEL_FORMAT_VERSION}; retrain the model"
            )));
        }
        let cv = obj
            .get("comanip_version")
            .and_then(|x| x.as_str())
            .ok_or_else(|| err("not a model file: no `comanip_version` field".into()))?;
        if cv != COMANIP_VERSION {
            return Err(err(format!(
                "written by comanip {cv}, this is comanip {COMANIP_VERSION}; retrain the model"
            )));
        }
        let stored = obj
            .get(CHECKSUM_FIELD)
            .and_then(|x| x.as_str())
            .ok_or_else(|| err(format!("not a model file: no `{CHECKSUM_FIELD}` field")))?
            .to_string();
        let sum = payload_checksum(&v).map_err(|e| err(format!("damaged model file: {e}")))?;
        if sum != stored {
            return Err(err(format!(
                "damaged model file: the payload's checksum is {sum}, the file says {stored} \
                 (the file was changed after it was written; retrain the model)"
            )));
        }
        let mf: ModelFile =
            serde_json::from_value(v).map_err(|e| err(format!("damaged model file: {e}")))?;
        mf.pipeline
            .model
            .validate()
            .map_err(|e| err(format!("damaged classifier in model file: {e}")))?;
        mf.pipeline
            .check_consistency()
            .map_err(|m| err(format!("inconsistent model file: {m}")))?;
        mf.pipeline
            .params
            .check()
            .map_err(|e| err(format!("invalid parameters in model file: {e}")))?;
        Ok(mf)
    }
}
