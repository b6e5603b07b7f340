//! Grouped, stratified k-fold cross-validation.
