//! The one integration-test binary of the `classifiers` package: each module is
//! one behaviour (formerly one test binary each; every binary linked the
//! whole dependency tree, so one binary links once).

mod common;
mod synthetic;

mod adaboost_m2;
mod bayesopt_minimises;
mod grouped_cv;
mod mlp_lbfgs;
mod random_forest;
mod svm_ecoc;
