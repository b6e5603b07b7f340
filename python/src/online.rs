//! The streaming intent recognizer, `recognizer::OnlineRecognizer` (the code
//! `comanip stream` runs), over a model file of `comanip train`.

use std::mem::ManuallyDrop;
use std::path::PathBuf;

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use recognizer::classifiers::AnyModel;
use recognizer::power::{DyadSample, HandleSample};
use recognizer::{ModelFile, OnlineRecognizer, Pipeline};
use recording::Goal;

use crate::{err, guard, rust_err};

/// Values per sample: partner 1's force, position and velocity (x, y, z
/// each), then partner 2's, in the dataset's column order
/// (`f1_x f1_y f1_z p1_x ... v2_z`).
const N_VALUES: usize = 18;

/// A streaming recognizer: one sample of both handles in, each partner's
/// voted intent out.
#[pyclass(name = "OnlineRecognizer", module = "comanip._core")]
pub struct PyOnlineRecognizer {
    // Declared (and dropped) before the pipeline it borrows; see `Drop`.
    rec: ManuallyDrop<OnlineRecognizer<'static, AnyModel>>,
    pipe: &'static Pipeline<AnyModel>,
    model: PathBuf,
    n: usize,
}

impl Drop for PyOnlineRecognizer {
    fn drop(&mut self) {
        // SAFETY: `rec` is the only borrower of `pipe`, which was leaked from
        // a `Box` in `new` and is freed exactly once, after `rec`.
        unsafe {
            ManuallyDrop::drop(&mut self.rec);
            drop(Box::from_raw(
                self.pipe as *const Pipeline<AnyModel> as *mut Pipeline<AnyModel>,
            ));
        }
    }
}

fn sample_of(v: &[f64]) -> DyadSample {
    let h = |k: usize| {
        let o = 9 * k;
        HandleSample {
            force: [v[o], v[o + 1], v[o + 2]],
            position: [v[o + 3], v[o + 4], v[o + 5]],
            velocity: [v[o + 6], v[o + 7], v[o + 8]],
        }
    };
    [h(0), h(1)]
}

fn check_finite(v: &[f64], row: Option<usize>) -> PyResult<()> {
    if let Some(i) = v.iter().position(|x| !x.is_finite()) {
        let names: Vec<String> = dataset::handle_columns(1)
            .into_iter()
            .chain(dataset::handle_columns(2))
            .collect();
        let at = row.map_or(String::new(), |r| format!("row {r}, "));
        return Err(err(format!(
            "sample {at}column `{}`: {} is not finite",
            names[i], v[i]
        )));
    }
    Ok(())
}

#[pymethods]
impl PyOnlineRecognizer {
    /// Loads the model file `model` (written by `comanip train` or
    /// `comanip.train_model`); `goals` is a list of `(x, y)` goal positions
    /// (default: the training goals stored in the model).
    #[new]
    #[pyo3(signature = (model, goals=None))]
    fn new(py: Python<'_>, model: PathBuf, goals: Option<Vec<(f64, f64)>>) -> PyResult<Self> {
        let mf = py.detach(|| {
            guard("OnlineRecognizer", || {
                ModelFile::load(&model).map_err(|e| rust_err(&e))
            })
        })?;
        let goals: Vec<Goal> = match goals {
            None => mf.pipeline.goals.clone(),
            Some(g) => {
                let mut out = Vec::with_capacity(g.len());
                for (i, (x, y)) in g.into_iter().enumerate() {
                    if !(x.is_finite() && y.is_finite()) {
                        return Err(err(format!(
                            "goals: goal {} is ({x}, {y}), expected finite metres (x, y)",
                            i + 1
                        )));
                    }
                    out.push(Goal {
                        name: format!("g{}", i + 1),
                        position: [x, y],
                    });
                }
                out
            }
        };
        let pipe: &'static Pipeline<AnyModel> = Box::leak(Box::new(mf.pipeline));
        match guard("OnlineRecognizer", || {
            OnlineRecognizer::new(pipe, &goals).map_err(|e| rust_err(&e))
        }) {
            Ok(rec) => Ok(PyOnlineRecognizer {
                rec: ManuallyDrop::new(rec),
                pipe,
                model,
                n: goals.len(),
            }),
            Err(e) => {
                // SAFETY: nothing borrows the leaked pipeline any more.
                unsafe {
                    drop(Box::from_raw(
                        pipe as *const Pipeline<AnyModel> as *mut Pipeline<AnyModel>,
                    ));
                }
                Err(e)
            }
        }
    }

    /// Feeds one sample (18 floats: partner 1's force, position, velocity,
    /// then partner 2's, x y z each, world frame, at the model's sample
    /// rate); returns the voted intents `(partner1, partner2)` as label
    /// names (`idle`, `g1`, `g2`, ...).
    fn push(&mut self, sample: PyReadonlyArray1<'_, f64>) -> PyResult<(String, String)> {
        let v = sample.as_slice().map_err(|e| err(format!("sample: {e}")))?;
        if v.len() != N_VALUES {
            return Err(err(format!(
                "sample: {} values, expected {N_VALUES} (f1_x f1_y f1_z p1_x p1_y p1_z v1_x v1_y v1_z, then partner 2's)",
                v.len()
            )));
        }
        check_finite(v, None)?;
        let s = sample_of(v);
        let l = guard("OnlineRecognizer.push", || Ok(self.rec.push(&s)))?;
        Ok((l[0].to_string(), l[1].to_string()))
    }

    /// Feeds every row of `samples` (shape `(n, 18)`, as `push`) in order;
    /// returns the voted label codes, shape `(n, 2)` uint8 (0 = idle, `i` =
    /// goal `g_i`). Continues from the recognizer's current state.
    fn run<'py>(
        &mut self,
        py: Python<'py>,
        samples: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray2<u8>>> {
        let a = samples.as_array();
        if a.ncols() != N_VALUES {
            return Err(err(format!(
                "samples: shape ({}, {}), expected (n, {N_VALUES})",
                a.nrows(),
                a.ncols()
            )));
        }
        let n = a.nrows();
        let mut rows: Vec<f64> = Vec::with_capacity(n * N_VALUES);
        for (r, row) in a.rows().into_iter().enumerate() {
            let start = rows.len();
            rows.extend(row.iter().copied());
            check_finite(&rows[start..], Some(r))?;
        }
        let rec = &mut self.rec;
        let out = py.detach(|| {
            guard("OnlineRecognizer.run", || {
                let mut out = Array2::<u8>::zeros((n, 2));
                for (r, v) in rows.chunks_exact(N_VALUES).enumerate() {
                    let l = rec.push(&sample_of(v));
                    out[[r, 0]] = l[0].0;
                    out[[r, 1]] = l[1].0;
                }
                Ok(out)
            })
        })?;
        Ok(out.into_pyarray(py))
    }

    /// Forgets every sample seen (a new trial).
    fn reset(&mut self) {
        self.rec.reset();
    }

    /// Each partner's recognized intent strength (`hard`, `soft`, or
    /// `None` while unknown or without a strength model).
    #[getter]
    fn strength(&self) -> (Option<&'static str>, Option<&'static str>) {
        let s = self.rec.strength();
        (s[0], s[1])
    }

    /// The sample rate the model was trained at, Hz.
    #[getter]
    fn sample_rate_hz(&self) -> f64 {
        self.pipe.sample_rate_hz
    }

    /// The number of goals of the environment.
    #[getter]
    fn n_goals(&self) -> usize {
        self.n
    }

    /// The training goals stored in the model, `(name, x, y)`.
    #[getter]
    fn model_goals(&self) -> Vec<(String, f64, f64)> {
        self.pipe
            .goals
            .iter()
            .map(|g| (g.name.clone(), g.position[0], g.position[1]))
            .collect()
    }

    fn __repr__(&self) -> String {
        format!(
            "OnlineRecognizer(model={:?}, n_goals={}, sample_rate_hz={})",
            self.model.display().to_string(),
            self.n,
            self.pipe.sample_rate_hz
        )
    }
}

/// The offline path of the recognizer crate on trial `trial` of the dataset
/// at `dir`, loaded by the Rust reader: `Pipeline::predict_stream` and
/// `vote_sequence` (what evaluation and scoring run); voted label codes,
/// shape `(n, 2)` uint8, the model's training goals. The online
/// recognizer gives the same labels (the recognizer crate's own tests
/// check it); here it checks the binding's sample layout.
#[pyfunction]
fn predict_offline<'py>(
    py: Python<'py>,
    model: PathBuf,
    dir: PathBuf,
    trial: &str,
) -> PyResult<Bound<'py, PyArray2<u8>>> {
    let out = py.detach(|| {
        guard("predict_offline", || {
            let mf = ModelFile::load(&model).map_err(|e| rust_err(&e))?;
            let ds = dataset::Dataset::open(&dir).map_err(|e| rust_err(&e))?;
            let (rec, _) = ds.load_id(trial).map_err(|e| rust_err(&e))?;
            let pipe = &mf.pipeline;
            let raw = pipe.predict_stream(&rec).map_err(|e| rust_err(&e))?;
            let nc = pipe.n_outputs(pipe.goals.len());
            let vb = pipe.params.evaluation.vote_buffer;
            let v = [
                recognizer::vote::vote_sequence(&raw[0], vb, nc),
                recognizer::vote::vote_sequence(&raw[1], vb, nc),
            ];
            let n = v[0].len();
            let mut out = Array2::<u8>::zeros((n, 2));
            for i in 0..n {
                out[[i, 0]] = v[0][i].0;
                out[[i, 1]] = v[1][i].0;
            }
            Ok(out)
        })
    })?;
    Ok(out.into_pyarray(py))
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyOnlineRecognizer>()?;
    m.add_function(wrap_pyfunction!(predict_offline, m)?)?;
    Ok(())
}
