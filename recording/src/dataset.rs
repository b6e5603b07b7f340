//! The dataset directory: `manifest.json` plus one Parquet file per trial
//! (see `docs/dataset-format.md`). Writing goes to a temporary folder that is
//! renamed into place at the end, so no partial dataset is ever left behind.
