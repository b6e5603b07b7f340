//! The one integration-test binary of the `experiments` package: each module is
//! one behaviour (formerly one test binary each; every binary linked the
//! whole dependency tree, so one binary links once).

mod cells_are_deterministic;
