//! Gaussian-process expected-improvement optimisation of hyper-parameters.
